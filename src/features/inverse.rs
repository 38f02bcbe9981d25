//! Pose vectors back to BVH channels: the exact inverse of `from_clip`.

use super::{world_from_parent, FeatureError, Features};
use crate::motion::rotation::{
    euler_angles_from_quaternion, euler_from_quaternion, exp_to_quaternion,
};
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

impl Features {
    /// The exact inverse of [`Features::from_clip`]: `poses` (this clip's
    /// layout, `frame_count` frames, e.g. filtered) plus this clip's heading
    /// and root path back to channels. `template` supplies the skeleton and
    /// offsets, the motion root's ancestors' channels and every non-root
    /// position channel, frame by frame (its last frame repeats if it is
    /// shorter; an empty template gives offsets). Euler angles come out on
    /// the principal branch (see `rotation::euler_from_quaternion`).
    pub fn to_clip(&self, poses: &[f64], template: &Clip) -> Result<Clip, FeatureError> {
        self.invert(poses, template, false, &[])
            .map(|(clip, _)| clip)
    }

    /// [`Features::to_clip`] and the largest Euler residual (radians): non-zero
    /// only where a joint with fewer than three rotation channels is given a
    /// rotation its channels cannot express.
    pub fn to_clip_with_residual(
        &self,
        poses: &[f64],
        template: &Clip,
    ) -> Result<(Clip, f64), FeatureError> {
        self.invert(poses, template, true, &[])
    }

    /// The inverse; `with_residual: false` skips measuring the Euler
    /// residual (a quaternion product and an angle per joint and frame) and
    /// takes the closed-form angles, which `to_clip` on every α change
    /// wants fast. Pose slots marked in `skip_slots` (indices below its
    /// length) keep the template's rotation channels: the inverse plan
    /// overwrites them anyway.
    pub(super) fn invert(
        &self,
        poses: &[f64],
        template: &Clip,
        with_residual: bool,
        skip_slots: &[bool],
    ) -> Result<(Clip, f64), FeatureError> {
        let skipped = |slot: usize| skip_slots.get(slot).copied().unwrap_or(false);
        let tilt_slots = usize::from(self.layout.include_root_tilt);
        let dim = self.layout.dim();
        let frames = self.frame_count;
        if poses.len() != frames * dim {
            return Err(FeatureError::PoseLength {
                expected: frames * dim,
                actual: poses.len(),
                frames,
                dim,
            });
        }
        if let Some(i) = poses.iter().position(|v| !v.is_finite()) {
            return Err(FeatureError::NonFinitePose {
                frame: i / dim.max(1),
                dim: i % dim.max(1),
            });
        }
        self.check_template(template)?;
        let skeleton = &template.skeleton;
        let width = skeleton.channel_count();
        let template_frames = template.frame_count();
        let up = nalgebra::Unit::new_unchecked(self.up_axis);
        let root_channels = RotationChannels::of(skeleton, self.layout.motion_root);
        let joint_channels: Vec<(usize, RotationChannels)> = self
            .layout
            .joints
            .iter()
            .enumerate()
            .map(|(slot, &j)| {
                (
                    self.layout.joint_offset(slot),
                    RotationChannels::of(skeleton, j),
                )
            })
            .collect();
        let mut values = vec![0.0; frames * width];
        let mut max_residual = 0.0f64;
        for f in 0..frames {
            let row = &mut values[f * width..(f + 1) * width];
            if template_frames > 0 {
                row.copy_from_slice(template.frame(f.min(template_frames - 1)));
            } else {
                fill_offsets(skeleton, row);
            }
            let pose = &poses[f * dim..(f + 1) * dim];

            let tilt = if self.layout.include_root_tilt {
                Vector3::new(pose[0], pose[1], pose[2])
            } else {
                self.root_tilt[f]
            };
            let world_rotation = UnitQuaternion::from_axis_angle(&up, self.heading_rad[f])
                * exp_to_quaternion(&tilt);
            let world_from_root = Isometry3::from_parts(
                Translation3::from(self.root_positions[f].coords),
                world_rotation,
            );
            let parent_from_root =
                world_from_parent(skeleton, &self.layout, row).inverse() * world_from_root;
            let root = &skeleton.joints[self.layout.motion_root];
            for (i, c) in root.channels.iter().enumerate() {
                if !c.is_rotation() {
                    row[root.first_channel + i] = parent_from_root.translation.vector[c.axis()];
                }
            }
            if !(tilt_slots == 1 && skipped(0)) {
                let residual = root_channels.write(&parent_from_root.rotation, row, with_residual);
                max_residual = max_residual.max(residual);
            }

            for (slot, (o, channels)) in joint_channels.iter().enumerate() {
                if skipped(slot + tilt_slots) {
                    continue;
                }
                let q = exp_to_quaternion(&Vector3::new(pose[*o], pose[o + 1], pose[o + 2]));
                max_residual = max_residual.max(channels.write(&q, row, with_residual));
            }
        }
        let clip = Clip {
            name: template.name.clone(),
            skeleton: skeleton.clone(),
            frame_time_secs: self.frame_time_secs,
            values,
        };
        Ok((clip, max_residual))
    }

    fn check_template(&self, template: &Clip) -> Result<(), FeatureError> {
        let mismatch = |reason: String| FeatureError::TemplateMismatch {
            clip: template.name.clone(),
            reason,
        };
        let ours = &self.skeleton.joints;
        let theirs = &template.skeleton.joints;
        if ours.len() != theirs.len() {
            return Err(mismatch(format!(
                "{} joints, features have {}",
                theirs.len(),
                ours.len()
            )));
        }
        for (a, b) in ours.iter().zip(theirs) {
            if a.name != b.name
                || a.parent != b.parent
                || a.channels != b.channels
                || a.first_channel != b.first_channel
            {
                return Err(mismatch(format!(
                    "joint {} differs in name, parent or channels",
                    b.name
                )));
            }
        }
        Ok(())
    }
}

/// Where a joint's rotation channels sit in a frame row, and their axes
/// (the first six, as `kinematics::local_transform` reads them).
#[derive(Clone, Debug)]
pub(super) struct RotationChannels {
    at: [usize; 6],
    axes: [usize; 6],
    n: usize,
}

impl RotationChannels {
    pub(super) fn of(skeleton: &Skeleton, joint: usize) -> RotationChannels {
        let j = &skeleton.joints[joint];
        let mut plan = RotationChannels {
            at: [0; 6],
            axes: [0; 6],
            n: 0,
        };
        for (i, c) in j.channels.iter().enumerate() {
            if c.is_rotation() && plan.n < 6 {
                plan.at[plan.n] = j.first_channel + i;
                plan.axes[plan.n] = c.axis();
                plan.n += 1;
            }
        }
        plan
    }

    /// The Tait-Bryan axes `(i, j, k)` and channel positions when the joint
    /// has exactly three distinct rotation axes (the closed form of
    /// `rotation::euler_angles_from_quaternion` applies), else None.
    pub(super) fn tait_bryan(&self) -> Option<([usize; 3], [usize; 3])> {
        let [i, j, k, ..] = self.axes;
        (self.n == 3 && i != j && j != k && i != k).then(|| {
            let [a, b, c, ..] = self.at;
            ([i, j, k], [a, b, c])
        })
    }

    /// Writes `q` as these channels into a frame row; returns the Euler
    /// residual when asked for it (else 0).
    pub(super) fn write(
        &self,
        q: &UnitQuaternion<f64>,
        row: &mut [f64],
        with_residual: bool,
    ) -> f64 {
        let mut angles = [0.0; 6];
        let axes = &self.axes[..self.n];
        let residual = if with_residual {
            euler_from_quaternion(axes, q, &mut angles)
        } else {
            euler_angles_from_quaternion(axes, q, &mut angles);
            0.0
        };
        for (&at, &angle) in self.at[..self.n].iter().zip(&angles) {
            row[at] = angle;
        }
        residual
    }
}

fn fill_offsets(skeleton: &Skeleton, row: &mut [f64]) {
    for j in &skeleton.joints {
        for (i, c) in j.channels.iter().enumerate() {
            row[j.first_channel + i] = if c.is_rotation() {
                0.0
            } else {
                j.offset[c.axis()]
            };
        }
    }
}
