//! The style translation filter: learned from neutral and styled clips,
//! applied to any clip frame by frame (method.md §0, §6; the paper's eq. 9):
//!
//! `q_out(t) = q_in(t) + α f_A(q_in(t))`
//!
//! with `q` the exp-map pose vector of [`crate::features`] and `f_A` a
//! regression of the pose difference between phase-matched mean motions on
//! the neutral pose. Speed changes by the ratio of mean phase steps
//! `δθ_A = mean_A Δθ / mean_B Δθ` (eq. 8).
//!
//! - [`learn`]: parameters, the training stepper, presets.
//! - [`apply`]: deltas once per clip, then any α cheaply (the UI slider).

pub mod apply;
pub mod carry;
pub mod contacts;
pub mod evaluate;
pub mod file;
pub mod learn;
pub mod leg_ik;
mod model;
pub mod reference;
pub mod roles;
pub mod shaping;

pub use apply::{
    Applied, AppliedParts, ApplyOptions, FilterPredictor, OutputSpec, PartsHeader, SpeedMode,
};
pub use learn::{
    LearnParams, LearnProgress, LearnStage, Learner, NoiseFloor, Preset, Regression, TrainingClip,
    WorkPlan, WorkUnit,
};
pub use model::{FilterModel, ModelPart};
pub use shaping::{BodyRegion, ContactMode, PartStrengths, Shaping, Strengths};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Format version of [`StyleFilter`] files. Bump on any change of meaning.
pub const FILTER_FORMAT_VERSION: u32 = 1;

/// A trained filter: everything needed to apply it to a clip.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StyleFilter {
    pub format_version: u32,
    /// What the filter adds, e.g. `elderish`.
    pub attribute: String,
    /// The pose layout the model expects, by joint name: the motion root
    /// (whose tilt fills dims 0..3 when `include_root_tilt`), then one
    /// joint per three dims.
    pub motion_root: String,
    pub joints: Vec<String>,
    pub include_root_tilt: bool,
    /// World up axis the features were computed with.
    pub up_axis: [f64; 3],
    /// Per pose slot (3 dims), the reference rotation `[w, x, y, z]` the
    /// model's poses are relative to (see `reference`); empty for the
    /// paper's absolute exp-map poses.
    #[serde(default)]
    pub reference_rotations: Vec<[f64; 4]>,
    pub model: FilterModel,
    /// `mean_A Δθ / mean_B Δθ`: below 1 the styled motion is slower.
    pub step_ratio: f64,
    pub default_alpha: f64,
    /// Posture and dynamics strengths an apply without its own uses
    /// (`filter::shaping`); absent (every file written before them, and
    /// any written without them, byte for byte) means 1 and 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_strengths: Option<Strengths>,
    /// Body-part strengths an apply without its own uses; absent (as in
    /// every file written before them) means every part at 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_parts: Option<PartStrengths>,
    pub provenance: Provenance,
}

/// Where a filter came from, shown next to it and carried in share links.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Preset name (`paper`, `unified`, ...).
    pub preset: String,
    /// Training clip names with their roles (`neutral`, `styled:elderish`).
    pub clips: Vec<(String, String)>,
    /// Per-clip phase steps (radians per frame) from the phase matcher.
    pub phase_steps_rad: Vec<(String, f64)>,
    /// What training had to work around (a content matched by DTW after
    /// its MGPM fit failed, ...).
    #[serde(default)]
    pub notes: Vec<String>,
}

impl StyleFilter {
    /// Pose dimensions the model reads and writes.
    pub fn dim(&self) -> usize {
        3 * (self.joints.len() + usize::from(self.include_root_tilt))
    }

    /// The shaping an apply without its own uses: the stored strengths and
    /// parts (1 where absent), contacts off (a per-apply choice).
    pub fn default_shaping(&self) -> Shaping {
        Shaping::stored(self.default_strengths, self.default_parts)
    }

    /// Stores `shaping`'s strengths and parts as this filter's defaults;
    /// plain ones are stored as absent, so the file stays byte for byte
    /// what it was without them.
    pub fn set_default_shaping(&mut self, shaping: &Shaping) {
        let plain = Shaping::default();
        self.default_strengths =
            (shaping.strengths != plain.strengths).then_some(shaping.strengths);
        self.default_parts = (shaping.parts != plain.parts).then_some(shaping.parts);
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum FilterError {
    #[error("{clip}: the filter needs joints this skeleton lacks: {}", missing.join(", "))]
    SkeletonMismatch { clip: String, missing: Vec<String> },
    #[error("training needs {what}")]
    NotEnoughClips { what: String },
    #[error("{clip}: {reason}")]
    BadClip { clip: String, reason: String },
    #[error("invalid parameter {name}: {reason}")]
    Param { name: &'static str, reason: String },
    #[error("filter format version {found} is newer than this program reads ({supported})")]
    Version { found: u32, supported: u32 },
    #[error("training was cancelled")]
    Cancelled,
    /// A filter file that does not read (or a filter that does not write).
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
}

impl FilterError {
    pub fn code(&self) -> &'static str {
        match self {
            FilterError::SkeletonMismatch { .. } => "filter.skeleton_mismatch",
            FilterError::NotEnoughClips { .. } => "filter.not_enough_clips",
            FilterError::BadClip { .. } => "filter.bad_clip",
            FilterError::Param { .. } => "filter.param",
            FilterError::Version { .. } => "filter.version",
            FilterError::Cancelled => "filter.cancelled",
            FilterError::File { .. } => "filter.file",
        }
    }
}

/// For each dimension of a layout given by joint names (after the root
/// tilt, when included), the dimension of `features` holding it. Joints are
/// matched by name; any missing joint is an error that lists them all.
pub(crate) fn dim_map(
    features: &crate::features::Features,
    clip: &crate::motion::Clip,
    joint_names: &[String],
    include_root_tilt: bool,
) -> Result<Vec<usize>, FilterError> {
    let layout = &features.layout;
    let skeleton = &clip.skeleton;
    let tilt = usize::from(include_root_tilt);
    let mut map: Vec<usize> = (0..3 * tilt).collect();
    let mut missing = Vec::new();
    for name in joint_names {
        match layout
            .joints
            .iter()
            .position(|&j| skeleton.joints[j].name == *name)
        {
            Some(slot) => map.extend((0..3).map(|a| 3 * (slot + tilt) + a)),
            None => missing.push(name.clone()),
        }
    }
    if missing.is_empty() {
        Ok(map)
    } else {
        Err(FilterError::SkeletonMismatch {
            clip: clip.name.clone(),
            missing,
        })
    }
}
