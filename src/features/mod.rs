//! Pose features (method.md section 3): each joint's local rotation as a
//! continuous exponential-map track, the root's rotation split into a
//! heading about the up axis and the rest, the root path, root velocity in
//! the heading frame, and angular velocities; plus the exact inverse back to
//! BVH channels in each joint's own Euler order.
//!
//! The motion root (the joint that carries heading and path) is data-driven:
//! start at the skeleton's first root and step to its only child while the
//! joint's rotation stays within `layout::STILL_ROTATION_DEG` (0.01°) of the
//! identity in every frame (a magnitude, so capture noise on a fixed root
//! does not change the choice). Training clips agree on one motion root by
//! name and a filter applies with its own (`FeatureOptions::motion_root`). In the Bandai Namco files
//! `joint_Root` never rotates (it is all zeros, or in a few takes translates
//! along Z) and `Hips`, its child, carries the motion, so `Hips` is picked.
//! The skipped ancestors are pure translations; the root path is the motion
//! root's *world* position, so their translation is kept in the path, and
//! the inverse takes their channels from the template.
//!
//! Heading: with `q` the motion root's world rotation and `n` the up axis,
//! `heading = 2 atan2(q_v . n, q_w)`, the nearest rotation about `n`, and
//! `q = R(n, heading) * tilt`; `tilt`'s axis is perpendicular to `n`, so a
//! motion turned about the up axis changes only the heading (see
//! `rotation::twist_angle`).

mod inverse;
mod layout;
mod plan;
#[cfg(test)]
mod tests;

use crate::motion::math::Libm;
pub use layout::{PoseLayout, STILL_ROTATION_DEG};
pub use plan::InversePlan;

use crate::motion::kinematics::local_transform;
use crate::motion::rotation::{exp_to_quaternion, log_from_quaternion, unwrap_track, wrap_angle};
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use std::f64::consts::{PI, TAU};
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum FeatureError {
    #[error("{clip}: the skeleton has no joints")]
    EmptySkeleton { clip: String },
    #[error("up axis {up_axis:?} must be finite and non-zero")]
    UpAxis { up_axis: [f64; 3] },
    #[error("{clip}: frame time {frame_time_secs} s must be finite and positive")]
    FrameTime { clip: String, frame_time_secs: f64 },
    #[error("{clip}: frame {frame}, channel {channel} is not finite")]
    NonFiniteChannel {
        clip: String,
        frame: usize,
        channel: usize,
    },
    #[error("pose array has {actual} values, expected {expected} ({frames} frames x {dim})")]
    PoseLength {
        expected: usize,
        actual: usize,
        frames: usize,
        dim: usize,
    },
    #[error("pose value at frame {frame}, dimension {dim} is not finite")]
    NonFinitePose { frame: usize, dim: usize },
    #[error("template {clip}: {reason}")]
    TemplateMismatch { clip: String, reason: String },
    #[error("{clip}: no joint {root:?} on the chain of only children from the skeleton's root")]
    MotionRoot { clip: String, root: String },
}

impl FeatureError {
    pub fn code(&self) -> &'static str {
        match self {
            FeatureError::EmptySkeleton { .. } => "features.empty_skeleton",
            FeatureError::UpAxis { .. } => "features.up_axis",
            FeatureError::FrameTime { .. } => "features.frame_time",
            FeatureError::NonFiniteChannel { .. } => "features.non_finite_channel",
            FeatureError::PoseLength { .. } => "features.pose_length",
            FeatureError::NonFinitePose { .. } => "features.non_finite_pose",
            FeatureError::TemplateMismatch { .. } => "features.template_mismatch",
            FeatureError::MotionRoot { .. } => "features.motion_root",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct FeatureOptions {
    /// World up direction (need not be unit length); +Y for every file in
    /// `../shared/data`, as `metadata` guesses.
    pub up_axis: Vector3<f64>,
    /// Put the motion root's non-heading rotation (tilt) in the pose vector,
    /// as its first three dimensions. With it the Bandai Namco skeleton has
    /// 63 dimensions (21 joints x 3), the paper's count.
    pub include_root_tilt: bool,
    /// The motion root by name (a filter's, or the one its training clips
    /// agreed on); `None` picks it from the clip (`PoseLayout::for_clip`).
    pub motion_root: Option<String>,
}

impl Default for FeatureOptions {
    fn default() -> Self {
        FeatureOptions {
            up_axis: Vector3::y(),
            include_root_tilt: true,
            motion_root: None,
        }
    }
}

/// Per-frame features of one clip. Per-frame vectors have `frame_count`
/// entries; `poses` and `angular_velocities` are `frame_count x layout.dim()`
/// row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Features {
    pub layout: PoseLayout,
    /// Unit up axis.
    pub up_axis: Vector3<f64>,
    pub frame_time_secs: f64,
    pub frame_count: usize,
    /// Exp-map vectors (radians), each joint track unwrapped (method.md 3.4).
    pub poses: Vec<f64>,
    /// Heading about the up axis, unwrapped across frames (not limited to +-pi).
    pub heading_rad: Vec<f64>,
    /// Motion root tilt as an unwrapped exp-map track, whether or not the
    /// layout puts it in the pose vector.
    pub root_tilt: Vec<Vector3<f64>>,
    /// Motion root world position, file units.
    pub root_positions: Vec<Point3<f64>>,
    /// Root velocity (file units per second) in the heading frame
    /// (`R(up, -heading) * world velocity`); central differences, one-sided
    /// at the ends, zero for a one-frame clip.
    pub root_velocity_heading: Vec<Vector3<f64>>,
    /// Heading rate, radians per second, same differences.
    pub heading_rate_rad_per_sec: Vec<f64>,
    /// Per pose slot, the angular velocity in the joint's own frame
    /// (rad/s): `log(q[t-1]^-1 q[t+1]) / (2 dt)`, one-sided at the ends.
    pub angular_velocities: Vec<f64>,
    /// The skeleton the features came from; `to_clip` checks templates
    /// against its structure (names, parents, channels).
    skeleton: Skeleton,
}

impl Features {
    pub fn from_clip(clip: &Clip, options: &FeatureOptions) -> Result<Features, FeatureError> {
        let up_axis = checked_up_axis(&options.up_axis)?;
        if !(clip.frame_time_secs.is_finite() && clip.frame_time_secs > 0.0) {
            return Err(FeatureError::FrameTime {
                clip: clip.name.clone(),
                frame_time_secs: clip.frame_time_secs,
            });
        }
        if let Some(i) = clip.values.iter().position(|v| !v.is_finite()) {
            let width = clip.channel_count().max(1);
            return Err(FeatureError::NonFiniteChannel {
                clip: clip.name.clone(),
                frame: i / width,
                channel: i % width,
            });
        }
        let layout = match &options.motion_root {
            Some(name) => PoseLayout::with_motion_root(clip, options.include_root_tilt, name)?,
            None => PoseLayout::for_clip(clip, options.include_root_tilt)?,
        };
        let skeleton = &clip.skeleton;
        let frames = clip.frame_count();
        let dim = layout.dim();

        let up = nalgebra::Unit::new_unchecked(up_axis);
        let mut heading_rad = Vec::with_capacity(frames);
        let mut root_tilt = Vec::with_capacity(frames);
        let mut root_positions = Vec::with_capacity(frames);
        let mut joint_tracks = vec![Vec::with_capacity(frames); layout.joints.len()];
        for f in 0..frames {
            let row = clip.frame(f);
            let world_from_root = world_from_parent(skeleton, &layout, row)
                * joint_local(skeleton, layout.motion_root, row);
            let q = world_from_root.rotation;
            let heading = twist_angle_about(&q, &up_axis);
            let tilt = UnitQuaternion::from_axis_angle(&up, -heading) * q;
            heading_rad.push(heading);
            root_tilt.push(log_from_quaternion(&tilt));
            root_positions.push(Point3::from(world_from_root.translation.vector));
            for (track, &j) in joint_tracks.iter_mut().zip(&layout.joints) {
                track.push(log_from_quaternion(&joint_local(skeleton, j, row).rotation));
            }
        }
        unwrap_angles(&mut heading_rad);
        unwrap_track(&mut root_tilt);
        joint_tracks.iter_mut().for_each(|t| unwrap_track(t));

        let mut poses = vec![0.0; frames * dim];
        for f in 0..frames {
            let pose = &mut poses[f * dim..(f + 1) * dim];
            if layout.include_root_tilt {
                pose[..3].copy_from_slice(root_tilt[f].as_slice());
            }
            for (slot, track) in joint_tracks.iter().enumerate() {
                let o = layout.joint_offset(slot);
                pose[o..o + 3].copy_from_slice(track[f].as_slice());
            }
        }

        let dt = clip.frame_time_secs;
        let root_velocity_heading = (0..frames)
            .map(|f| {
                let (a, b, span) = central(f, frames);
                if span == 0.0 {
                    return Vector3::zeros();
                }
                let world_velocity = (root_positions[b] - root_positions[a]) / (span * dt);
                UnitQuaternion::from_axis_angle(&up, -heading_rad[f]) * world_velocity
            })
            .collect();
        let heading_rate_rad_per_sec = (0..frames)
            .map(|f| {
                let (a, b, span) = central(f, frames);
                if span == 0.0 {
                    0.0
                } else {
                    (heading_rad[b] - heading_rad[a]) / (span * dt)
                }
            })
            .collect();
        let mut angular_velocities = vec![0.0; frames * dim];
        for f in 0..frames {
            let (a, b, span) = central(f, frames);
            if span == 0.0 {
                continue;
            }
            let mut write = |offset: usize, qa: UnitQuaternion<f64>, qb: UnitQuaternion<f64>| {
                let w = log_from_quaternion(&(qa.inverse() * qb)) / (span * dt);
                angular_velocities[f * dim + offset..f * dim + offset + 3]
                    .copy_from_slice(w.as_slice());
            };
            if layout.include_root_tilt {
                write(
                    0,
                    exp_to_quaternion(&root_tilt[a]),
                    exp_to_quaternion(&root_tilt[b]),
                );
            }
            for (slot, track) in joint_tracks.iter().enumerate() {
                write(
                    layout.joint_offset(slot),
                    exp_to_quaternion(&track[a]),
                    exp_to_quaternion(&track[b]),
                );
            }
        }

        Ok(Features {
            layout,
            up_axis,
            frame_time_secs: dt,
            frame_count: frames,
            poses,
            heading_rad,
            root_tilt,
            root_positions,
            root_velocity_heading,
            heading_rate_rad_per_sec,
            angular_velocities,
            skeleton: skeleton.clone(),
        })
    }

    /// Pose vector of frame `f`.
    pub fn pose(&self, f: usize) -> &[f64] {
        let dim = self.layout.dim();
        &self.poses[f * dim..(f + 1) * dim]
    }
}

fn joint_local(skeleton: &Skeleton, joint: usize, row: &[f64]) -> Isometry3<f64> {
    let j = &skeleton.joints[joint];
    let values = row
        .get(j.first_channel..j.first_channel + j.channels.len())
        .unwrap_or(&[]);
    local_transform(j, values)
}

/// `world_from_parent` of the motion root: its ancestors composed outermost first.
fn world_from_parent(skeleton: &Skeleton, layout: &PoseLayout, row: &[f64]) -> Isometry3<f64> {
    layout
        .root_ancestors
        .iter()
        .fold(Isometry3::identity(), |acc, &a| {
            acc * joint_local(skeleton, a, row)
        })
}

fn checked_up_axis(up: &Vector3<f64>) -> Result<Vector3<f64>, FeatureError> {
    let norm = up.norm();
    if norm.is_finite() && norm > 0.0 {
        Ok(up / norm)
    } else {
        Err(FeatureError::UpAxis {
            up_axis: [up.x, up.y, up.z],
        })
    }
}

/// `2 atan2(q_v . n, q_w)` wrapped to `(-pi, pi]`: the angle of the rotation
/// about unit `n` nearest `q` (see `rotation::twist_angle`, which is this for
/// a coordinate axis).
fn twist_angle_about(q: &UnitQuaternion<f64>, n: &Vector3<f64>) -> f64 {
    wrap_angle(2.0 * q.imag().dot(n).atan2_libm(q.w))
}

/// Makes every three-dimension slot of a `frames x dim` pose array a
/// continuous exp-map track (method.md 3.4); the filter applies this to its
/// output poses, as `from_clip` does to its own. `dim` must be a multiple of
/// 3 (a [`PoseLayout::dim`]); a trailing partial row is left alone.
pub fn unwrap_poses(poses: &mut [f64], dim: usize) {
    if dim == 0 {
        return;
    }
    let frames = poses.len() / dim;
    for slot in (0..dim / 3).map(|s| 3 * s) {
        let mut previous: Option<Vector3<f64>> = None;
        for f in 0..frames {
            let at = f * dim + slot;
            let u = Vector3::new(poses[at], poses[at + 1], poses[at + 2]);
            let v = match previous {
                Some(p) => crate::motion::rotation::unwrap_near(&p, &u),
                None => u,
            };
            poses[at..at + 3].copy_from_slice(v.as_slice());
            previous = Some(v);
        }
    }
}

/// Adds multiples of 2 pi so consecutive angles differ by at most pi.
fn unwrap_angles(angles_rad: &mut [f64]) {
    for i in 1..angles_rad.len() {
        let step = angles_rad[i] - angles_rad[i - 1];
        angles_rad[i] -= TAU * ((step + PI) / TAU).floor();
    }
}

/// Neighbour frames and their distance for a central difference at `f`.
fn central(f: usize, frames: usize) -> (usize, usize, f64) {
    if frames < 2 {
        return (f, f, 0.0);
    }
    let a = f.saturating_sub(1);
    let b = (f + 1).min(frames - 1);
    (a, b, (b - a) as f64)
}
