//! [`Features::to_clip`] planned once per clip, for outputs that change only
//! some pose slots many times (the filter's α slider): everything that does
//! not depend on the changing slots is computed once.
//!
//! Of the inverse's work per frame, only the changing slots' Euler angles
//! depend on the poses. The template's channels, every other slot's angles
//! and the motion root's translation (the root path expressed in the
//! parent's frame, which needs no pose) are a base row, made by running the
//! inverse itself on the features' own poses; the root's rotation is
//! `parent_from_world · R(up, heading) · exp(tilt)`, whose first two factors
//! are one quaternion per frame. Writing a slot is then one quaternion
//! product (the root only) and one Euler conversion: the same channels as
//! `to_clip` to rounding (the product is regrouped; tested in
//! `filter::output`).

use super::inverse::RotationChannels;
use super::{world_from_parent, FeatureError, Features};
use crate::motion::Clip;
use nalgebra::UnitQuaternion;

#[derive(Clone, Debug)]
pub struct InversePlan {
    /// Channels per frame.
    width: usize,
    /// `frames × width`: the inverse of the features' own poses.
    base: Vec<f64>,
    /// Per frame, `parent_from_world · R(up, heading)` for the motion root
    /// (empty when the layout has no tilt slot: the root is then in `base`).
    root_from_tilt: Vec<UnitQuaternion<f64>>,
    /// Per pose slot (the tilt first when the layout has it), where its
    /// Euler channels go.
    slots: Vec<RotationChannels>,
}

impl Features {
    /// Plans the inverse against `template` (see [`Features::to_clip`]; the
    /// same template checks and errors). `changing_slots` are the pose
    /// slots the caller will write with [`InversePlan::write_slot`] for
    /// every output: the base skips their Euler angles.
    pub fn inverse_plan(
        &self,
        template: &Clip,
        changing_slots: &[usize],
    ) -> Result<InversePlan, FeatureError> {
        let mut skip = vec![false; self.layout.dim() / 3];
        for &s in changing_slots {
            if let Some(k) = skip.get_mut(s) {
                *k = true;
            }
        }
        let base = self.invert(&self.poses, template, false, &skip)?.0.values;
        let skeleton = &template.skeleton;
        let width = skeleton.channel_count();
        let up = nalgebra::Unit::new_unchecked(self.up_axis);
        let mut slots = Vec::with_capacity(self.layout.dim() / 3);
        let mut root_from_tilt = Vec::new();
        if self.layout.include_root_tilt {
            slots.push(RotationChannels::of(skeleton, self.layout.motion_root));
            root_from_tilt = (0..self.frame_count)
                .map(|f| {
                    let row = &base[f * width..(f + 1) * width];
                    let parent_from_world =
                        world_from_parent(skeleton, &self.layout, row).inverse();
                    parent_from_world.rotation
                        * UnitQuaternion::from_axis_angle(&up, self.heading_rad[f])
                })
                .collect();
        }
        slots.extend(
            self.layout
                .joints
                .iter()
                .map(|&j| RotationChannels::of(skeleton, j)),
        );
        Ok(InversePlan {
            width,
            base,
            root_from_tilt,
            slots,
        })
    }
}

impl InversePlan {
    /// Channels per frame.
    pub fn width(&self) -> usize {
        self.width
    }

    pub fn frame_count(&self) -> usize {
        self.base.len() / self.width.max(1)
    }

    /// Every channel of every frame for the features' own poses
    /// (`frames × width`), the changing slots' rotation channels left at
    /// the template's: copy it, then [`InversePlan::write_slot`] those
    /// slots.
    pub fn base(&self) -> &[f64] {
        &self.base
    }

    /// Writes pose slot `slot` of `frame` into that frame's `row`, its
    /// rotation given as the quaternion of the slot's exp-map vector (for
    /// the tilt slot, the tilt). `slot` must be below the layout's
    /// `dim() / 3`.
    #[inline]
    pub fn write_slot(&self, frame: usize, slot: usize, q: &UnitQuaternion<f64>, row: &mut [f64]) {
        if slot == 0 && !self.root_from_tilt.is_empty() {
            self.slots[0].write(&(self.root_from_tilt[frame] * q), row, false);
        } else {
            self.slots[slot].write(q, row, false);
        }
    }
}
