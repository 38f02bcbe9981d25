//! Applying a filter (method.md §6): deltas are computed once per clip, so
//! moving the strength α only re-adds them (the UI's live slider).

use super::model::ModelPredictor;
use super::reference::from_relative;
use super::shaping::{joint_regions, BodyRegion, Shaping};
use super::{FilterError, StyleFilter};
use crate::features::{unwrap_poses, Features, InversePlan};
use crate::motion::math::Libm;
use crate::motion::Clip;
use crate::Error;
use output::{filter_slots, FilterSlot};
use serde::{Deserialize, Serialize};

mod output;
mod parts;
mod shaped;
pub use parts::{AppliedParts, OutputSpec, PartsHeader};

/// How the output's speed follows the step-size ratio `r`. The timing
/// follows the strength as the pose does: the speed factor is `r^α`, so
/// α 0 keeps the input's timing exactly, α 1 is the filter's full ratio
/// and α 2 doubles the change on a log scale (the ratio is a rate, so it
/// scales multiplicatively, as poses scale additively).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum SpeedMode {
    /// Keep every frame and change the frame time (the paper:
    /// `fps_out = fps_in · δθ_A`).
    FrameTime,
    /// Resample to keep the input's frame rate; the clip gets longer or
    /// shorter by `1 / δθ_A`.
    Resample,
    /// Leave the timing alone.
    Keep,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ApplyOptions {
    /// Strength: 0 leaves the input, 1 the full translation, >1 exaggerates.
    pub alpha: f64,
    pub speed: SpeedMode,
    /// Posture/dynamics and body-part strengths, foot contacts
    /// (`filter::shaping`); the default is the plain filter.
    #[serde(default)]
    pub shaping: Shaping,
}

impl Default for ApplyOptions {
    /// The full filter at its paper timing, unshaped.
    fn default() -> Self {
        ApplyOptions {
            alpha: 1.0,
            speed: SpeedMode::FrameTime,
            shaping: Shaping::default(),
        }
    }
}

impl ApplyOptions {
    fn check(&self) -> Result<(), FilterError> {
        self.shaping.check()?;
        if !(self.alpha.is_finite() && (-10.0..=10.0).contains(&self.alpha)) {
            return Err(FilterError::Param {
                name: "alpha",
                reason: format!("{} is outside [-10, 10]", self.alpha),
            });
        }
        Ok(())
    }
}

/// A filter's model, factored once, for use on many clips.
#[derive(Clone, Debug)]
pub struct FilterPredictor {
    filter: StyleFilter,
    model: ModelPredictor,
}

impl FilterPredictor {
    pub fn new(filter: &StyleFilter) -> Result<FilterPredictor, Error> {
        if filter.format_version > super::FILTER_FORMAT_VERSION {
            return Err(FilterError::Version {
                found: filter.format_version,
                supported: super::FILTER_FORMAT_VERSION,
            }
            .into());
        }
        Ok(FilterPredictor {
            filter: filter.clone(),
            model: filter.model.predictor()?,
        })
    }

    pub fn filter(&self) -> &StyleFilter {
        &self.filter
    }

    /// Features and per-frame deltas of `clip`, ready for any α.
    pub fn prepare(&self, clip: &Clip) -> Result<Applied, Error> {
        // Everything but the model's deltas comes from the filter's
        // [`OutputSpec`], so [`Applied::from_parts`] rebuilds the same
        // `Applied` from the clip and the deltas alone (the page's α path).
        let spec = OutputSpec::of(&self.filter);
        let (features, dim_map, inputs) = spec.model_inputs(clip)?;
        let mut deltas = vec![0.0; inputs.len()];
        if spec.dim() > 0 {
            self.model.deltas_into(&inputs, &mut deltas)?;
        }
        Applied::assemble(&spec, clip, features, dim_map, inputs, deltas)
    }

    /// `prepare` then `output`, for one-shot use (the CLI).
    pub fn apply(&self, clip: &Clip, options: &ApplyOptions) -> Result<Clip, Error> {
        self.prepare(clip)?.output(options)
    }
}

/// A clip with its deltas computed: [`Applied::output`] is cheap.
#[derive(Clone, Debug)]
pub struct Applied {
    features: Features,
    template: Clip,
    pub(super) dim_map: Vec<usize>,
    /// `frames × filter.dim()`: the model's inputs `q_in(t)` (relative to
    /// the reference rotations when the filter has them).
    pub(super) inputs: Vec<f64>,
    /// `frames × filter.dim()`: `f_A(q_in(t))`.
    pub(super) deltas: Vec<f64>,
    reference_rotations: Vec<[f64; 4]>,
    step_ratio: f64,
    /// The inverse to channels, planned once (see `output`).
    pub(super) plan: InversePlan,
    /// Per filter slot, where it goes and its reference rotation.
    pub(super) slots: Vec<FilterSlot>,
    /// `filter.dim()`: the deltas' mean over the clip, the posture part of
    /// the split `δ = δ̄ + (δ − δ̄)` (`filter::shaping`).
    pub(super) posture_deltas: Vec<f64>,
    /// Per filter slot, the body part its joint belongs to.
    pub(super) slot_regions: Vec<BodyRegion>,
    /// Per joint of the clip's skeleton, its body part.
    joint_regions: Vec<BodyRegion>,
    /// The input's foot contacts (`filter::leg_ik`), found on first use: forward kinematics
    /// over every frame, which only an output with contacts kept needs (the
    /// page's α path and the default CLI never do).
    feet: std::cell::OnceCell<super::leg_ik::FootPlan>,
}

impl Applied {
    /// The rest of `prepare` once the deltas are known: the filter slots
    /// and the inverse, planned once.
    fn assemble(
        spec: &OutputSpec,
        clip: &Clip,
        features: Features,
        dim_map: Vec<usize>,
        inputs: Vec<f64>,
        deltas: Vec<f64>,
    ) -> Result<Applied, Error> {
        let slots = filter_slots(&dim_map, &spec.reference_rotations);
        let changing: Vec<usize> = slots.iter().map(|s| s.clip_slot).collect();
        let plan = features.inverse_plan(clip, &changing)?;
        let filter_dim = dim_map.len();
        let frames = deltas.len().checked_div(filter_dim).unwrap_or(0);
        // Summed per dimension in frame order, then divided once: the mean
        // is the same on every target.
        let mut posture_deltas = vec![0.0; filter_dim];
        for row in deltas.chunks_exact(filter_dim.max(1)) {
            for (m, d) in posture_deltas.iter_mut().zip(row) {
                *m += d;
            }
        }
        posture_deltas
            .iter_mut()
            .for_each(|m| *m /= frames.max(1) as f64);
        let joint_regions = joint_regions(&clip.skeleton);
        let layout = &features.layout;
        let tilt = usize::from(layout.include_root_tilt);
        let slot_regions = slots
            .iter()
            .map(|s| {
                let joint = match s.clip_slot.checked_sub(tilt) {
                    Some(j) => layout.joints[j],
                    None => layout.motion_root,
                };
                joint_regions[joint]
            })
            .collect();
        Ok(Applied {
            features,
            template: clip.clone(),
            dim_map,
            inputs,
            deltas,
            reference_rotations: spec.reference_rotations.clone(),
            step_ratio: spec.step_ratio,
            plan,
            slots,
            posture_deltas,
            slot_regions,
            joint_regions,
            feet: std::cell::OnceCell::new(),
        })
    }

    pub fn frame_count(&self) -> usize {
        self.features.frame_count
    }

    /// Filtered pose vectors (the clip's layout) for strength `alpha`,
    /// each joint track made continuous again (method.md §6, §3.4).
    pub fn poses(&self, alpha: f64) -> Vec<f64> {
        let mut poses = self.filtered_poses(alpha);
        unwrap_poses(&mut poses, self.features.layout.dim());
        poses
    }

    /// The filtered clip by the pose route, [`Features::to_clip`] of the
    /// filtered poses: what `output` computed before it was planned
    /// (`filter::apply::output`), kept as the reference its tests compare with.
    #[cfg(test)]
    pub(super) fn output_by_poses(&self, alpha: f64) -> Result<Clip, Error> {
        let mut clip = self
            .features
            .to_clip(&self.filtered_poses(alpha), &self.template)?;
        clip.name = self.template.name.clone();
        Ok(clip)
    }

    /// The filtered poses as they come, tracks not unwrapped: an exp-map
    /// vector and its unwrapped equivalent (`± 2π` along its axis) are the
    /// same rotation, so channels written from either agree to rounding.
    fn filtered_poses(&self, alpha: f64) -> Vec<f64> {
        let clip_dim = self.features.layout.dim();
        let filter_dim = self.dim_map.len();
        let mut filtered: Vec<f64> = self
            .inputs
            .iter()
            .zip(&self.deltas)
            .map(|(q, d)| q + alpha * d)
            .collect();
        from_relative(&mut filtered, &self.reference_rotations);
        let mut poses = self.features.poses.clone();
        if filter_dim == 0 {
            return poses;
        }
        for (pose, out) in poses
            .chunks_exact_mut(clip_dim)
            .zip(filtered.chunks_exact(filter_dim))
        {
            for (&c, v) in self.dim_map.iter().zip(out) {
                pose[c] = *v;
            }
        }
        poses
    }

    /// The speed factor at strength `alpha`: `step_ratio^alpha` (see
    /// [`SpeedMode`]); exactly 1 at α 0.
    pub fn speed_factor(&self, alpha: f64) -> f64 {
        if alpha == 0.0 {
            1.0
        } else {
            self.step_ratio.powf_libm(alpha)
        }
    }

    /// The filtered clip: same skeleton and channel layout as the input,
    /// heading and root path kept, timing per `options.speed`.
    pub fn output(&self, options: &ApplyOptions) -> Result<Clip, Error> {
        let mut values = Vec::new();
        let frame_time_secs = self.output_into(options, &mut values)?;
        Ok(Clip {
            name: self.template.name.clone(),
            skeleton: self.template.skeleton.clone(),
            frame_time_secs,
            values,
        })
    }

    /// [`Applied::output`]'s channel values into `values` (resized as
    /// needed, reused across calls), returning its frame time: what the α
    /// slider calls, so a new α allocates nothing once `values` has the
    /// size. Only [`SpeedMode::Resample`] (a new frame count) builds a clip
    /// on the way.
    pub fn output_into(&self, options: &ApplyOptions, values: &mut Vec<f64>) -> Result<f64, Error> {
        options.check()?;
        self.shaped_values_into(options.alpha, &options.shaping, values)?;
        self.finish_shaping(&options.shaping, values);
        let frame_time_secs = self.features.frame_time_secs;
        let speed = self.speed_factor(options.alpha);
        match options.speed {
            SpeedMode::Keep => Ok(frame_time_secs),
            // At α 0 the factor is exactly 1: the input's own frame time.
            SpeedMode::FrameTime => Ok(self.template.frame_time_secs / speed),
            SpeedMode::Resample if speed == 1.0 => Ok(frame_time_secs),
            SpeedMode::Resample => {
                let clip = Clip {
                    name: self.template.name.clone(),
                    skeleton: self.template.skeleton.clone(),
                    frame_time_secs,
                    values: std::mem::take(values),
                };
                let clip = crate::motion::retime::resample_by_speed(&clip, speed)?;
                *values = clip.values;
                Ok(clip.frame_time_secs)
            }
        }
    }
}
