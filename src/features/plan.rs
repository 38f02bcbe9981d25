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
//! `filter::apply::output`).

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
    /// Per pose slot, its closed-form Euler plan when it has one.
    closed: Vec<Option<ClosedForm>>,
}

/// `R = Ri(a) Rj(b) Rk(c)`, `e = +1` for cyclic `(i, j, k)`: the angles
/// are `atan2(−e R[j][k], R[k][k])`, `atan2(e R[i][k], cos b)` and
/// `atan2(−e R[i][j], R[i][i])` (`rotation::euler_angles_from_quaternion`).
#[derive(Clone, Copy, Debug)]
struct ClosedForm {
    axes: [usize; 3],
    e: f64,
    at: [usize; 3],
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
        let closed = slots
            .iter()
            .map(|c| {
                c.tait_bryan().map(|(axes, at)| {
                    let cyclic = matches!(axes, [0, 1, 2] | [1, 2, 0] | [2, 0, 1]);
                    ClosedForm {
                        axes,
                        e: if cyclic { 1.0 } else { -1.0 },
                        at,
                    }
                })
            })
            .collect();
        Ok(InversePlan {
            width,
            base,
            root_from_tilt,
            slots,
            closed,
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
    /// The rotation slot `slot`'s channels encode at `frame` for the
    /// slot's exp-map quaternion `q` (the tilt slot composes the root's
    /// frame and heading; other slots are `q` itself).
    #[inline]
    pub fn slot_rotation(
        &self,
        frame: usize,
        slot: usize,
        q: &UnitQuaternion<f64>,
    ) -> UnitQuaternion<f64> {
        if slot == 0 && !self.root_from_tilt.is_empty() {
            self.root_from_tilt[frame] * q
        } else {
            *q
        }
    }

    /// The split form of [`InversePlan::write_slot`], so a caller can run
    /// every slot's `atan2` in one vectorised pass: for `rotation` (from
    /// [`InversePlan::slot_rotation`]) either fills `ys`, `xs` (3 each)
    /// with the closed form's `atan2` arguments and returns true (then
    /// [`InversePlan::write_angles`] the results), or writes the slot into
    /// `row` by the general path and returns false (`ys`, `xs` get ones).
    #[inline]
    pub fn euler_inputs(
        &self,
        slot: usize,
        rotation: &UnitQuaternion<f64>,
        ys: &mut [f64],
        xs: &mut [f64],
        row: &mut [f64],
    ) -> bool {
        if let Some(cf) = &self.closed[slot] {
            let m = rotation.to_rotation_matrix().into_inner();
            let [i, j, k] = cf.axes;
            let cos_b_sq = m[(i, i)] * m[(i, i)] + m[(i, j)] * m[(i, j)];
            // Below it the closed form's last angle loses precision: the
            // general path, as in `rotation::euler_angles_from_quaternion`.
            if cos_b_sq > 1e-12 {
                ys[..3].copy_from_slice(&[-cf.e * m[(j, k)], cf.e * m[(i, k)], -cf.e * m[(i, j)]]);
                xs[..3].copy_from_slice(&[m[(k, k)], cos_b_sq.sqrt(), m[(i, i)]]);
                return true;
            }
        }
        ys[..3].fill(1.0);
        xs[..3].fill(1.0);
        self.slots[slot].write(rotation, row, false);
        false
    }

    /// Writes the three closed-form angles of a slot for which
    /// [`InversePlan::euler_inputs`] returned true.
    #[inline]
    pub fn write_angles(&self, slot: usize, angles_rad: &[f64], row: &mut [f64]) {
        if let Some(cf) = &self.closed[slot] {
            for (&at, &a) in cf.at.iter().zip(angles_rad) {
                row[at] = a;
            }
        }
    }

    #[inline]
    pub fn write_slot(&self, frame: usize, slot: usize, q: &UnitQuaternion<f64>, row: &mut [f64]) {
        if slot == 0 && !self.root_from_tilt.is_empty() {
            self.slots[0].write(&(self.root_from_tilt[frame] * q), row, false);
        } else {
            self.slots[slot].write(q, row, false);
        }
    }
}
