//! Training clips -> pose matrices grouped by content, in one layout.

use super::TrainingClip;
use crate::features::{FeatureOptions, Features, PoseLayout};
use crate::filter::roles::Role;
use crate::filter::{dim_map, FilterError};
use crate::Error;
use nalgebra::DMatrix;

/// The neutral and styled clips of one content, as pose matrices.
pub(super) struct ContentGroup {
    pub content: String,
    pub names: Vec<String>,
    /// `frames × dim` per clip, in the reference layout.
    pub motions: Vec<DMatrix<f64>>,
    /// 0 neutral, 1 styled (the MGPM's groups).
    pub labels: Vec<usize>,
}

pub(super) struct Prepared {
    pub attribute: String,
    pub groups: Vec<ContentGroup>,
    /// Motion root name and the joint names of the pose layout.
    pub layout_names: (String, Vec<String>),
}

/// Relative frame-time mismatch tolerated between training clips: phase
/// steps are per frame, so clips must share a frame rate.
const FRAME_TIME_TOLERANCE: f64 = 0.01;

pub(super) fn prepare_groups(
    clips: &[TrainingClip],
    options: &FeatureOptions,
) -> Result<Prepared, Error> {
    let training: Vec<&TrainingClip> = clips.iter().filter(|c| c.role != Role::Test).collect();
    let mut attributes: Vec<&str> = training
        .iter()
        .filter_map(|c| match &c.role {
            Role::Styled { attribute } => Some(attribute.as_str()),
            _ => None,
        })
        .collect();
    attributes.sort_unstable();
    attributes.dedup();
    let attribute = match attributes.as_slice() {
        [one] => one.to_string(),
        [] => {
            return Err(FilterError::NotEnoughClips {
                what: "at least one styled clip".into(),
            }
            .into())
        }
        many => {
            return Err(FilterError::Param {
                name: "clips",
                reason: format!(
                    "one filter learns one attribute, but the styled clips have {}",
                    many.join(", ")
                ),
            }
            .into())
        }
    };

    let Some(first) = training.first() else {
        return Err(FilterError::NotEnoughClips {
            what: "neutral and styled clips".into(),
        }
        .into());
    };
    let options = &FeatureOptions {
        motion_root: Some(agreed_motion_root(&training, options.include_root_tilt)?),
        ..options.clone()
    };
    let reference = Features::from_clip(&first.clip, options)?;
    let skeleton = &first.clip.skeleton;
    let root_name = skeleton.joints[reference.layout.motion_root].name.clone();
    let joint_names: Vec<String> = reference
        .layout
        .joints
        .iter()
        .map(|&j| skeleton.joints[j].name.clone())
        .collect();
    let frame_time = first.clip.frame_time_secs;

    let mut groups: Vec<ContentGroup> = Vec::new();
    for c in &training {
        let clip = &c.clip;
        if ((clip.frame_time_secs - frame_time) / frame_time).abs() > FRAME_TIME_TOLERANCE {
            return Err(FilterError::BadClip {
                clip: clip.name.clone(),
                reason: format!(
                    "frame time {} s differs from {} s of {}; resample the clips to one frame rate",
                    clip.frame_time_secs, frame_time, first.clip.name
                ),
            }
            .into());
        }
        let features = Features::from_clip(clip, options)?;
        let motion = in_reference_layout(&features, clip, &joint_names, options.include_root_tilt)?;
        let label = usize::from(c.role != Role::Neutral);
        match groups.iter_mut().find(|g| g.content == c.content) {
            Some(g) => {
                g.names.push(clip.name.clone());
                g.motions.push(motion);
                g.labels.push(label);
            }
            None => groups.push(ContentGroup {
                content: c.content.clone(),
                names: vec![clip.name.clone()],
                motions: vec![motion],
                labels: vec![label],
            }),
        }
    }
    // A content teaches the filter only when both groups perform it.
    let unpaired = unpaired_summary(&groups);
    groups.retain(|g| g.labels.contains(&0) && g.labels.contains(&1));
    if groups.is_empty() {
        return Err(FilterError::NotEnoughClips {
            what: format!(
                "a neutral and a styled clip of the same content, but {unpaired}; \
                 give them one content (the clip row's content field, or --content)"
            ),
        }
        .into());
    }
    for g in &mut groups {
        sort_neutral_first(g);
    }
    Ok(Prepared {
        attribute,
        groups,
        layout_names: (root_name, joint_names),
    })
}

/// The one motion root every training clip uses, by name: the shallowest
/// of the clips' own (`PoseLayout::for_clip`, first clip first on a tie).
/// A joint that rotates in any clip cannot be skipped in that clip, while
/// skipping fewer joints is exact for every clip (the skipped joints'
/// rotation stays in the root's world transform), so the shallowest root
/// fits all; a clip whose chain lacks it fails in `Features::from_clip`.
fn agreed_motion_root(
    training: &[&TrainingClip],
    include_root_tilt: bool,
) -> Result<String, Error> {
    let mut best: Option<(usize, String)> = None;
    for c in training {
        let layout = PoseLayout::for_clip(&c.clip, include_root_tilt)?;
        let depth = layout.root_ancestors.len();
        if best.as_ref().is_none_or(|(d, _)| depth < *d) {
            let name = c.clip.skeleton.joints[layout.motion_root].name.clone();
            best = Some((depth, name));
        }
    }
    best.map(|(_, name)| name).ok_or_else(|| {
        FilterError::NotEnoughClips {
            what: "neutral and styled clips".into(),
        }
        .into()
    })
}

/// What each content has, in a user's words: `content "walk" has only
/// neutral clips (a.bvh, b.bvh); content "run" has only styled clips (c.bvh)`.
fn unpaired_summary(groups: &[ContentGroup]) -> String {
    let lonely: Vec<String> = groups
        .iter()
        .filter(|g| !(g.labels.contains(&0) && g.labels.contains(&1)))
        .map(|g| {
            let kind = if g.labels.contains(&0) {
                "neutral"
            } else {
                "styled"
            };
            format!(
                "content \"{}\" has only {kind} clips ({})",
                g.content,
                g.names.join(", ")
            )
        })
        .collect();
    lonely.join("; ")
}

/// The MGPM holds the gauge on the first neutral motion; putting neutral
/// clips first keeps that choice independent of the order clips came in.
fn sort_neutral_first(g: &mut ContentGroup) {
    let mut order: Vec<usize> = (0..g.labels.len()).collect();
    order.sort_by_key(|&i| g.labels[i]);
    g.names = order.iter().map(|&i| g.names[i].clone()).collect();
    g.motions = order.iter().map(|&i| g.motions[i].clone()).collect();
    g.labels = order.iter().map(|&i| g.labels[i]).collect();
}

/// A clip's poses as a `frames × dim` matrix in the reference joint order.
fn in_reference_layout(
    features: &Features,
    clip: &crate::motion::Clip,
    joint_names: &[String],
    include_root_tilt: bool,
) -> Result<DMatrix<f64>, Error> {
    let map = dim_map(features, clip, joint_names, include_root_tilt)?;
    let dim = features.layout.dim();
    Ok(DMatrix::from_fn(features.frame_count, map.len(), |f, k| {
        features.poses[f * dim + map[k]]
    }))
}
