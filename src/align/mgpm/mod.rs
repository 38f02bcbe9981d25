//! The multifactor GP model (MGPM, Wang, Fleet & Hertzmann 2007) with the
//! circle dynamics model, as the style translation filter uses it to
//! phase-align training motions (method.md §1, §2; seed paper §III-A-2).
//!
//! Matrices in, results out: a motion is a `DMatrix<f64>` with one row a
//! frame (T_m × D); a group label says which attribute it shows (0 is the
//! neutral group B). Nothing here knows about BVH.
//!
//! - [`data`]: checked, centred, subsampled training rows.
//! - [`model`]: parameter layout, objective and analytic gradient.
//! - [`options`]: the checked fit settings.
//! - [`fit`]: the [`MgpmFitter`] stepper (initialisation, stages, restarts).
//! - [`synth`]: mean motions on one shared phase sequence, pose differences,
//!   the step-size ratio, and the paper's two-stage multi-attribute use.
//! - [`multi`]: several attributes against one neutral set, with the phase
//!   matcher chosen: one joint MGPM, the paper's two-stage MGPM, or DTW
//!   ([`crate::align::dtw`]), as one stepper.
//! - [`coords`]: the optimiser's coordinates (free parameters; phases
//!   centred and scaled per clip).
//! - [`steady`]: the steady part of a clip (frames that repeat a cycle
//!   away), the rows the fit uses.
//! - `blocks`: the kernel build and the gradient's pair sums, by motion run.
//! - [`cycle`]: cycle length and phase-offset estimation used to initialise.

mod blocks;
pub mod coords;
pub mod cycle;
pub mod data;
pub mod dtw_means;
pub mod fit;
pub mod model;
pub mod multi;
pub mod options;
mod products;
pub mod steady;
pub mod synth;

pub use coords::PhaseCoordinates;
pub use cycle::{circular_phase_offset_rad, cycle_length_frames, cycle_lengths_frames};
pub use data::MgpmData;
pub use fit::{fit, FitProgress, FitStage, MgpmFitter, RowPlan};
pub use model::{Layout, MgpmModel, MgpmObjective, Priors};
pub use multi::{AttributeMeans, MatchPhase, MatchProgress, MeanMotionFitter, PhaseMatcher};
pub use options::{MgpmOptions, StyleInit, Subsample};
pub use steady::steady_span;
pub use synth::{
    mean_dtheta_rad, mean_style, predict_poses, shared_phase_sequence, synthesize, MeanMotions,
};

use thiserror::Error;

/// Why an MGPM could not be set up or used. Numerical trouble during the
/// fit is not an error: a failed factorisation makes the objective +inf.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MgpmError {
    /// Inputs disagree in size (columns, labels, parameter count).
    #[error("MGPM input shape: {0}")]
    Shape(String),
    /// A motion is too short to estimate a cycle or to fit.
    #[error("motion {motion} has {frames} frames; at least {needed} are needed")]
    TooFewFrames {
        motion: usize,
        frames: usize,
        needed: usize,
    },
    /// A value in the input is NaN or infinite.
    #[error("motion {motion} frame {frame} column {column} is not finite")]
    NotFinite {
        motion: usize,
        frame: usize,
        column: usize,
    },
    /// A group named for synthesis has no motion in it.
    #[error("group {0} has no motion")]
    EmptyGroup(usize),
    /// The fitted model does not give a usable kernel (its factorisation
    /// failed at the final parameters).
    #[error("the fitted MGPM kernel is not positive definite")]
    NotPositiveDefinite,
    /// A sequence shows no repeating pattern (constant, or no dip in its
    /// difference function).
    #[error("no cycle found: {0}")]
    NoCycle(String),
    /// An option is outside its valid range.
    #[error("invalid MGPM option {name}: {reason}")]
    Option { name: &'static str, reason: String },
}

impl MgpmError {
    /// Stable machine-readable code.
    pub fn code(&self) -> &'static str {
        match self {
            MgpmError::Shape(_) => "mgpm.shape",
            MgpmError::TooFewFrames { .. } => "mgpm.too_few_frames",
            MgpmError::NotFinite { .. } => "mgpm.not_finite",
            MgpmError::EmptyGroup(_) => "mgpm.empty_group",
            MgpmError::NotPositiveDefinite => "mgpm.not_positive_definite",
            MgpmError::NoCycle(_) => "mgpm.no_cycle",
            MgpmError::Option { .. } => "mgpm.option",
        }
    }
}
