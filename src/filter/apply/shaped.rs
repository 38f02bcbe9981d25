//! The shaping steps after the filtered channels (`filter::shaping`): a
//! masked part's joints back to the input's channels, then the feet pinned
//! to their contacts. Both work on the channels the α path already made,
//! so a move of any control is an α move's cost plus, with contacts, a
//! two-bone IK on the few frames around each contact.

use super::Applied;
use crate::filter::leg_ik::{FootPlacement, FootPlan};
use crate::filter::shaping::{ContactMode, Shaping};

impl Applied {
    /// Applies the masks and the contacts of `shaping` to `values` (the
    /// filtered channels of every frame, before any retiming).
    pub(super) fn finish_shaping(&self, shaping: &Shaping, values: &mut [f64]) {
        // Masks first: the IK then sees the body as it will be drawn.
        if shaping.parts.any_masked() {
            self.restore_masked(shaping, values);
        }
        let placement = match shaping.contacts {
            ContactMode::Off => return,
            ContactMode::Keep => FootPlacement::Filtered,
            ContactMode::Input => FootPlacement::Input,
        };
        // A masked leg keeps the input's channels bit for bit, contact or
        // not.
        let legs_masked = shaping.parts.legs == 0.0;
        self.foot_plan().pin(
            &self.template.skeleton,
            &self.plan,
            values,
            placement,
            |_| legs_masked,
        );
    }

    /// Every channel of every joint of a part at strength 0 copied from
    /// the input: its rotations (never written by the α path) and, for the
    /// motion root, the translation the inverse recomputed from the root
    /// path (equal to the input's only to rounding).
    fn restore_masked(&self, shaping: &Shaping, values: &mut [f64]) {
        let skeleton = &self.template.skeleton;
        let width = skeleton.channel_count();
        if width == 0 {
            return;
        }
        let masked: Vec<std::ops::Range<usize>> = skeleton
            .joints
            .iter()
            .zip(&self.joint_regions)
            .filter(|(_, &r)| shaping.parts.get(r) == 0.0)
            .map(|(j, _)| j.first_channel..j.first_channel + j.channels.len())
            .collect();
        for (row, input) in values
            .chunks_exact_mut(width)
            .zip(self.template.values.chunks_exact(width))
        {
            for range in &masked {
                row[range.clone()].copy_from_slice(&input[range.clone()]);
            }
        }
    }

    /// `filter.dim()` values: the deltas' mean over the clip (the posture
    /// part; the dynamics part of frame `t` is `δ(t)` minus it).
    pub fn posture_deltas(&self) -> &[f64] {
        &self.posture_deltas
    }

    /// `frames × filter.dim()`: the model's deltas `f_A(q_in(t))`.
    pub fn deltas(&self) -> &[f64] {
        &self.deltas
    }

    /// The input's foot contacts as the IK uses them (found on the first
    /// call).
    pub fn foot_plan(&self) -> &FootPlan {
        self.feet.get_or_init(|| {
            FootPlan::new(
                &self.template,
                &self.features.layout,
                &self.features.up_axis,
            )
        })
    }
}

#[cfg(test)]
#[path = "shaped_tests.rs"]
mod tests;
