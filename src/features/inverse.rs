//! Pose vectors back to BVH channels: the exact inverse of `from_clip`.

use super::{world_from_parent, FeatureError, Features};
use crate::motion::Clip;
use crate::rotation::{euler_from_quaternion, exp_to_quaternion};
use crate::skeleton::Skeleton;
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
        self.to_clip_with_residual(poses, template)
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
        let mut values = vec![0.0; frames * width];
        let mut max_residual = 0.0f64;
        let mut angles = [0.0; 6];
        let mut axes = [0usize; 6];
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
            max_residual = max_residual.max(write_rotation(
                skeleton,
                self.layout.motion_root,
                &parent_from_root.rotation,
                row,
                &mut axes,
                &mut angles,
            ));

            for (slot, &j) in self.layout.joints.iter().enumerate() {
                let o = self.layout.joint_offset(slot);
                let q = exp_to_quaternion(&Vector3::new(pose[o], pose[o + 1], pose[o + 2]));
                max_residual =
                    max_residual.max(write_rotation(skeleton, j, &q, row, &mut axes, &mut angles));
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

/// Writes `q` as `joint`'s rotation channels into a frame row; returns the
/// Euler residual.
fn write_rotation(
    skeleton: &Skeleton,
    joint: usize,
    q: &UnitQuaternion<f64>,
    row: &mut [f64],
    axes: &mut [usize; 6],
    angles: &mut [f64; 6],
) -> f64 {
    let j = &skeleton.joints[joint];
    let mut n = 0;
    for c in j.channels.iter().filter(|c| c.is_rotation()).take(6) {
        axes[n] = c.axis();
        n += 1;
    }
    let residual = euler_from_quaternion(&axes[..n], q, &mut angles[..]);
    let mut k = 0;
    for (i, c) in j.channels.iter().enumerate() {
        if c.is_rotation() && k < n {
            row[j.first_channel + i] = angles[k];
            k += 1;
        }
    }
    residual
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
