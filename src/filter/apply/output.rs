//! [`Applied::output`] fast: what the α slider calls on every move.
//!
//! `prepare` plans the inverse once ([`InversePlan`]: the channels of every
//! slot the filter does not touch, the root path, the heading), so a new α
//! is, per frame, a few passes over the filtered slots: `v = q_in + α Δ`
//! and `|v|`; `sin`, `cos` of `|v|/2` for all slots in one vectorised loop
//! ([`crate::motion::trig::sin_cos_slice`], libm-free); the quaternion
//! ([`crate::motion::rotation::exp_to_quaternion_fast`]'s formula), composed with
//! the slot's reference rotation when the filter has one, and the closed-
//! form Euler `atan2` arguments; all `atan2` in one vectorised loop
//! ([`crate::motion::trig::atan2_slice`]); the angles into the caller's buffer.
//! The exp-map log/exp round trip of the reference rotations and the track
//! unwrapping (same rotations, so the same channels) are skipped. Equal to
//! the pose route (`Features::to_clip` of [`Applied::poses`]) within 1e-12
//! rad on the dataset walks and the demo (tested below; the requirement
//! is 1e-9).

use super::Applied;
use crate::features::{FeatureError, InversePlan};
use crate::filter::shaping::Shaping;
use crate::motion::rotation::exp_from_parts;
use crate::motion::trig::{atan2_slice, sin_cos_slice};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Frames per pass of [`Applied::output_values_into`]: long trig loops
/// (`CHUNK_FRAMES ×` the filter's slots) with scratch that stays in cache.
const CHUNK_FRAMES: usize = 32;

/// One three-dimension slot of the filter's pose vector.
#[derive(Clone, Debug)]
pub(in crate::filter) struct FilterSlot {
    /// The clip's pose slot it fills (an index for [`InversePlan::write_slot`]).
    pub clip_slot: usize,
    /// `R_ref`, when the filter's poses are relative (see `reference`).
    pub reference: Option<UnitQuaternion<f64>>,
}

/// The filter's slots in order: `dim_map` holds each slot's three clip
/// dimensions in a row.
pub(in crate::filter) fn filter_slots(
    dim_map: &[usize],
    references: &[[f64; 4]],
) -> Vec<FilterSlot> {
    dim_map
        .chunks_exact(3)
        .enumerate()
        .map(|(k, dims)| FilterSlot {
            clip_slot: dims[0] / 3,
            reference: references
                .get(k)
                .map(|r| UnitQuaternion::new_normalize(Quaternion::new(r[0], r[1], r[2], r[3]))),
        })
        .collect()
}

impl Applied {
    /// Channels per frame of [`Applied::output_values_into`].
    pub fn channel_count(&self) -> usize {
        self.plan.width()
    }

    /// The filtered channel values for strength `alpha` (frame-major,
    /// `frame_count × channel_count`, rotations in radians) into `values`,
    /// resized as needed and reused across calls (no allocation once it
    /// has the size): [`Applied::output`]'s values before any retiming.
    /// `alpha` is not range-checked here ([`Applied::output`] does); a
    /// non-finite filtered pose is an error naming its frame and dimension.
    pub fn output_values_into(
        &self,
        alpha: f64,
        values: &mut Vec<f64>,
    ) -> Result<(), FeatureError> {
        self.shaped_values_into(alpha, &Shaping::default(), values)
    }

    /// [`Applied::output_values_into`] with the posture, dynamics and part
    /// strengths of `shaping` (`filter::shaping`): each filtered dimension
    /// is `q_in + α w_part (s_p δ̄ + s_d (δ − δ̄))`, the same f64 operations
    /// as the plain output where every strength is 1. Slots of a part at
    /// strength 0 are not written (the base keeps the input's channels
    /// there); contacts are not applied here (see `Applied::output_into`).
    pub(super) fn shaped_values_into(
        &self,
        alpha: f64,
        shaping: &Shaping,
        values: &mut Vec<f64>,
    ) -> Result<(), FeatureError> {
        let plan: &InversePlan = &self.plan;
        let width = plan.width();
        values.clear();
        values.extend_from_slice(plan.base());
        let filter_dim = 3 * self.slots.len();
        if filter_dim == 0 || width == 0 {
            return Ok(());
        }
        let n = self.slots.len();
        // Scratch for a chunk of frames, allocated once per call: each pass
        // over the chunk's slots is a simple loop, and the trig ones (one
        // call per chunk, long enough to vectorise well) are branch-free.
        let chunk = CHUNK_FRAMES.min(plan.frame_count()).max(1);
        let mut vs = vec![Vector3::zeros(); chunk * n];
        let (mut norms, mut halves) = (vec![0.0; chunk * n], vec![0.0; chunk * n]);
        let (mut sines, mut cosines) = (vec![0.0; chunk * n], vec![0.0; chunk * n]);
        let mut ys = vec![0.0; 3 * chunk * n];
        let (mut xs, mut angles) = (ys.clone(), ys.clone());
        let mut closed = vec![false; chunk * n];
        let strengths = shaping.strengths;
        let weights: Vec<f64> = self
            .slot_regions
            .iter()
            .map(|&r| shaping.parts.get(r))
            .collect();
        let posture = &self.posture_deltas;
        let rows = values
            .chunks_mut(chunk * width)
            .zip(self.inputs.chunks(chunk * filter_dim))
            .zip(self.deltas.chunks(chunk * filter_dim));
        for (c, ((rows, q_in), delta)) in rows.enumerate() {
            let first = c * chunk;
            let m = rows.len() / width * n;
            for (k, ((v, norm), half)) in vs[..m]
                .iter_mut()
                .zip(&mut norms)
                .zip(&mut halves)
                .enumerate()
            {
                let d = 3 * k;
                let (w, p) = (weights[k % n], 3 * (k % n));
                // `w · shaped` is `δ` itself at strengths 1 (`Strengths::shaped`).
                let e = |a: usize| w * strengths.shaped(delta[d + a], posture[p + a]);
                *v = Vector3::new(
                    q_in[d] + alpha * e(0),
                    q_in[d + 1] + alpha * e(1),
                    q_in[d + 2] + alpha * e(2),
                );
                if let Some(a) = v.iter().position(|x| !x.is_finite()) {
                    return Err(FeatureError::NonFinitePose {
                        frame: first + k / n,
                        dim: self.dim_map[d % filter_dim + a],
                    });
                }
                *norm = v.norm();
                *half = 0.5 * *norm;
            }
            sin_cos_slice(&halves[..m], &mut sines, &mut cosines);
            for (f, row) in rows.chunks_exact_mut(width).enumerate() {
                for (s, slot) in self.slots.iter().enumerate() {
                    let k = f * n + s;
                    if weights[s] == 0.0 {
                        // A masked part: the base's (the input's) channels stay.
                        closed[k] = false;
                        continue;
                    }
                    // exp_to_quaternion_fast, its sin/cos from the pass above.
                    let q = exp_from_parts(&vs[k], norms[k], sines[k], cosines[k]);
                    let q = match &slot.reference {
                        Some(r) => r * q,
                        None => q,
                    };
                    let rotation = plan.slot_rotation(first + f, slot.clip_slot, &q);
                    let at = 3 * k..3 * k + 3;
                    closed[k] = plan.euler_inputs(
                        slot.clip_slot,
                        &rotation,
                        &mut ys[at.clone()],
                        &mut xs[at],
                        row,
                    );
                }
            }
            atan2_slice(&ys[..3 * m], &xs[..3 * m], &mut angles);
            for (f, row) in rows.chunks_exact_mut(width).enumerate() {
                for (s, slot) in self.slots.iter().enumerate() {
                    let k = f * n + s;
                    if closed[k] {
                        plan.write_angles(slot.clip_slot, &angles[3 * k..3 * k + 3], row);
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
