//! An [`Applied`] in parts that cross to another thread and rebuild it
//! there exactly: the page's α slider computes each output on the page's
//! own thread instead of asking the Worker (issue 5: redrawn within one
//! frame), while the Worker keeps the model and computes the deltas.
//!
//! The parts are the clip itself (its channels, skeleton and frame time),
//! the filter's [`OutputSpec`] (everything of the filter `prepare` reads
//! but the model) and the model's per-frame deltas `f_A(q_in(t))`: the
//! only costly part of `prepare`. [`Applied::from_parts`] runs the rest of
//! `prepare` (features, the model's inputs, the planned inverse) on them
//! with the same code, so the rebuilt `Applied` gives the same f64 outputs
//! at every α, bit for bit, in the same build (tested below, through the
//! JSON header as the page gets it). Numbers cross as one f64 buffer (a
//! transferred Float64Array), the small rest as a JSON header.

use super::{Applied, FilterError, StyleFilter};
use crate::features::{FeatureOptions, Features};
use crate::filter::reference::to_relative;
use crate::filter::{PartStrengths, Shaping, Strengths};
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use crate::Error;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// What `prepare` reads of a filter besides its model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct OutputSpec {
    pub up_axis: [f64; 3],
    pub include_root_tilt: bool,
    /// The filter's motion root by name: a clip's features use it, so the
    /// root-tilt slot is the same joint's in training and use. Absent
    /// (specs written before it): the clip's own (`PoseLayout::for_clip`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion_root: Option<String>,
    /// The filter's joints by name, in its pose order.
    pub joints: Vec<String>,
    /// Per filter slot, `[w, x, y, z]` (empty: absolute poses).
    pub reference_rotations: Vec<[f64; 4]>,
    pub step_ratio: f64,
    /// The α an apply without one uses.
    pub default_alpha: f64,
    /// The strengths and parts an apply without its own uses
    /// (`StyleFilter::default_shaping`); absent: all 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_strengths: Option<Strengths>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_parts: Option<PartStrengths>,
}

impl OutputSpec {
    pub fn of(filter: &StyleFilter) -> OutputSpec {
        OutputSpec {
            up_axis: filter.up_axis,
            include_root_tilt: filter.include_root_tilt,
            motion_root: Some(filter.motion_root.clone()),
            joints: filter.joints.clone(),
            reference_rotations: filter.reference_rotations.clone(),
            step_ratio: filter.step_ratio,
            default_alpha: filter.default_alpha,
            default_strengths: filter.default_strengths,
            default_parts: filter.default_parts,
        }
    }

    /// The shaping an apply without its own uses (contacts off), as
    /// [`StyleFilter::default_shaping`] gives it.
    pub fn default_shaping(&self) -> Shaping {
        Shaping::stored(self.default_strengths, self.default_parts)
    }

    /// Pose dimensions the model maps (`StyleFilter::dim`).
    pub fn dim(&self) -> usize {
        3 * (self.joints.len() + usize::from(self.include_root_tilt))
    }

    /// The clip's features, where each filter dimension sits in its pose
    /// vector, and the model's inputs `q_in(t)` (`frames × dim()`, relative
    /// to the reference rotations when the filter has them).
    pub(super) fn model_inputs(
        &self,
        clip: &Clip,
    ) -> Result<(Features, Vec<usize>, Vec<f64>), Error> {
        let options = FeatureOptions {
            up_axis: Vector3::from(self.up_axis),
            include_root_tilt: self.include_root_tilt,
            // A skeleton without the filter's root joint falls back to its
            // own, so the mismatch is reported as the joints it lacks.
            motion_root: self
                .motion_root
                .clone()
                .filter(|root| clip.skeleton.joints.iter().any(|j| j.name == *root)),
        };
        let features = Features::from_clip(clip, &options)?;
        let dim_map =
            crate::filter::dim_map(&features, clip, &self.joints, self.include_root_tilt)?;
        let filter_dim = self.dim();
        let clip_dim = features.layout.dim();
        let frames = features.frame_count;
        let mut inputs = vec![0.0; frames * filter_dim];
        for f in 0..frames {
            let pose = &features.poses[f * clip_dim..(f + 1) * clip_dim];
            for (k, &c) in dim_map.iter().enumerate() {
                inputs[f * filter_dim + k] = pose[c];
            }
        }
        to_relative(&mut inputs, &self.reference_rotations);
        Ok((features, dim_map, inputs))
    }
}

/// The small part of [`AppliedParts`]: JSON beside the numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PartsHeader {
    pub spec: OutputSpec,
    pub clip_name: String,
    pub skeleton: Skeleton,
    pub frame_time_secs: f64,
    pub frame_count: usize,
}

impl PartsHeader {
    /// Length of [`AppliedParts::values`]: the clip's channels, then the
    /// deltas.
    /// `None` where that count overflows (a hostile header).
    pub fn values_len(&self) -> Option<usize> {
        self.skeleton
            .channel_count()
            .checked_add(self.spec.dim())?
            .checked_mul(self.frame_count)
    }
}

/// An [`Applied`] as plain data: see the module docs.
#[derive(Clone, Debug, PartialEq)]
pub struct AppliedParts {
    pub header: PartsHeader,
    /// `frame_count × channel_count` channel values of the clip (radians
    /// for rotations), then `frame_count × spec.dim()` deltas.
    pub values: Vec<f64>,
}

impl AppliedParts {
    /// The parts of `applied`, which `filter` prepared (the caller keeps
    /// the pair: the workspace caches each `Applied` under its filter).
    pub fn new(filter: &StyleFilter, applied: &Applied) -> AppliedParts {
        let clip = &applied.template;
        let mut values = Vec::with_capacity(clip.values.len() + applied.deltas.len());
        values.extend_from_slice(&clip.values);
        values.extend_from_slice(&applied.deltas);
        AppliedParts {
            header: PartsHeader {
                spec: OutputSpec::of(filter),
                clip_name: clip.name.clone(),
                skeleton: clip.skeleton.clone(),
                frame_time_secs: clip.frame_time_secs,
                frame_count: clip.frame_count(),
            },
            values,
        }
    }

    pub fn rebuild(&self) -> Result<Applied, Error> {
        Applied::from_parts(&self.header, &self.values)
    }
}

impl Applied {
    /// Rebuilds what `FilterPredictor::prepare` made from [`AppliedParts`]
    /// (the header and its values): `prepare`'s own steps with the deltas
    /// given. Values of the wrong length, a skeleton lacking the filter's
    /// joints or a bad frame time are errors, as in `prepare`.
    pub fn from_parts(header: &PartsHeader, values: &[f64]) -> Result<Applied, Error> {
        if let Some(reason) = header.skeleton.layout_error() {
            return Err(FilterError::Param {
                name: "parts",
                reason: format!("skeleton: {reason}"),
            }
            .into());
        }
        let expected = header.values_len();
        if expected != Some(values.len()) {
            let expected = expected.map_or("more than fit".to_string(), |n| n.to_string());
            return Err(FilterError::Param {
                name: "parts",
                reason: format!(
                    "{} values, expected {expected} ({} frames x ({} channels + {} filter dimensions))",
                    values.len(),
                    header.frame_count,
                    header.skeleton.channel_count(),
                    header.spec.dim()
                ),
            }
            .into());
        }
        let channel_values = header.frame_count * header.skeleton.channel_count();
        let (channels, deltas) = values.split_at(channel_values);
        let clip = Clip {
            name: header.clip_name.clone(),
            skeleton: header.skeleton.clone(),
            frame_time_secs: header.frame_time_secs,
            values: channels.to_vec(),
        };
        let spec = &header.spec;
        let (features, dim_map, inputs) = spec.model_inputs(&clip)?;
        Applied::assemble(spec, &clip, features, dim_map, inputs, deltas.to_vec())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
    use crate::filter::{ApplyOptions, FilterPredictor, LearnParams, Preset, SpeedMode};

    /// The header as the page gets it: JSON text and back.
    fn through_json(parts: &AppliedParts) -> AppliedParts {
        let json = serde_json::to_string(&parts.header).unwrap();
        AppliedParts {
            header: serde_json::from_str(&json).unwrap(),
            values: parts.values.clone(),
        }
    }

    fn bits(values: &[f64]) -> Vec<u64> {
        values.iter().map(|v| v.to_bits()).collect()
    }

    /// The rebuilt `Applied` gives exactly the original's outputs (same
    /// f64 bits and frame time, every speed mode, α inside and outside
    /// [0, 1]).
    fn assert_rebuilt_outputs_identical(filter: &StyleFilter, clip: &Clip) {
        let predictor = FilterPredictor::new(filter).unwrap();
        let applied = predictor.prepare(clip).unwrap();
        let parts = through_json(&AppliedParts::new(filter, &applied));
        assert_eq!(parts.values.len(), parts.header.values_len().unwrap());
        let rebuilt = parts.rebuild().unwrap();
        assert_eq!(rebuilt.frame_count(), applied.frame_count());
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for speed in [SpeedMode::FrameTime, SpeedMode::Resample, SpeedMode::Keep] {
            for alpha in [0.0, 0.35, 1.0, 2.0, -1.5] {
                let options = ApplyOptions {
                    alpha,
                    speed,
                    ..Default::default()
                };
                let ta = applied.output_into(&options, &mut a).unwrap();
                let tb = rebuilt.output_into(&options, &mut b).unwrap();
                assert_eq!(
                    ta.to_bits(),
                    tb.to_bits(),
                    "{speed:?} α {alpha}: frame time"
                );
                assert!(
                    bits(&a) == bits(&b),
                    "{speed:?} α {alpha}: the same f64 channels"
                );
            }
        }
        // The outputs move with α: the comparison is not of constants.
        applied.output_values_into(0.0, &mut a).unwrap();
        applied.output_values_into(1.0, &mut b).unwrap();
        assert!(bits(&a) != bits(&b), "α changes the output");
    }

    #[test]
    fn rebuilt_from_parts_outputs_the_same_bits_for_both_presets() {
        // Paper: absolute exp-map poses; unified: relative to reference
        // rotations (the parts carry them).
        let run = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
        let walk = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
        for preset in Preset::ALL {
            // The paper preset uses the relative chart too now; the
            // absolute case is kept by turning it off there.
            let params = LearnParams {
                relative_to_reference: preset != Preset::Paper,
                ..LearnParams::preset(preset)
            };
            let filter = demo_walk_filter("elderish", params);
            assert_eq!(
                filter.reference_rotations.is_empty(),
                preset == Preset::Paper,
                "{preset:?}: the case this test means"
            );
            for clip in [&run, &walk] {
                assert_rebuilt_outputs_identical(&filter, clip);
            }
        }
    }

    #[test]
    fn rebuilt_from_parts_outputs_the_same_bits_on_a_dataset_walk() {
        let Some(dir) = crate::app::dataset::local_data_dir() else {
            return;
        };
        let clip = |name: &str| {
            let bytes = std::fs::read(format!("{dir}/{name}")).expect("a dataset clip");
            crate::motion::bvh::parse_bytes(name, &bytes).unwrap().clip
        };
        let walks = crate::app::dataset::BENCH_WALKS
            .iter()
            .map(|n| clip(n))
            .collect();
        let training = crate::app::bench_suite::walk_training_clips(walks).unwrap();
        // A quick fit: the parts carry whatever the filter's numbers are.
        let mut params = LearnParams::preset(Preset::Unified);
        params.gp_cycles = 3;
        params.max_gp_rows = 60;
        params.mgpm.stage1_cycles = 5;
        params.mgpm.cycles = 10;
        let mut learner = crate::filter::Learner::new(&training, params).unwrap();
        learner.run().unwrap();
        let filter = learner.finish().unwrap();
        assert_rebuilt_outputs_identical(&filter, &clip("dataset-1_run_normal_001.bvh"));
    }

    #[test]
    fn parts_of_the_wrong_length_or_skeleton_are_errors() {
        let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Paper));
        let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
        let applied = FilterPredictor::new(&filter)
            .unwrap()
            .prepare(&clip)
            .unwrap();
        let mut parts = AppliedParts::new(&filter, &applied);
        parts.values.pop();
        let e = parts.rebuild().unwrap_err();
        assert_eq!(e.code(), "filter.param");
        assert!(e.to_string().contains("expected"), "{e}");
        let mut parts = AppliedParts::new(&filter, &applied);
        parts.header.spec.joints[1] = "NoSuchJoint".into();
        let e = parts.rebuild().unwrap_err();
        assert_eq!(e.code(), "filter.skeleton_mismatch", "{e}");
        assert!(e.to_string().contains("NoSuchJoint"), "{e}");
        // A hostile header: a row layout the parser never makes, or a
        // frame count whose value count overflows.
        let mut parts = AppliedParts::new(&filter, &applied);
        parts.header.skeleton.joints[2].first_channel += 1;
        let e = parts.rebuild().unwrap_err();
        assert_eq!(e.code(), "filter.param");
        assert!(e.to_string().contains("starts at channel"), "{e}");
        let mut parts = AppliedParts::new(&filter, &applied);
        parts.header.skeleton.joints[1].parent = Some(5);
        assert!(parts.rebuild().unwrap_err().to_string().contains("precede"));
        let mut parts = AppliedParts::new(&filter, &applied);
        parts.header.frame_count = usize::MAX / 2;
        let e = parts.rebuild().unwrap_err();
        assert!(e.to_string().contains("more than fit"), "{e}");
    }
}
