//! Forward kinematics: world transforms of every joint and end site.
//!
//! BVH conventions (checked against the Bandai Namco and dialect files in
//! `../shared/data`, see `tests/motion_data.rs`):
//! - Column vectors; `world_from_joint = world_from_parent * parent_from_joint`.
//! - `parent_from_joint = T(t) * R(c0) * R(c1) * R(c2)`, the rotation channels
//!   applied in declared order as intrinsic rotations (`Zrotation Xrotation
//!   Yrotation` gives `Rz * Rx * Ry`).
//! - `t` is the `OFFSET`, with each declared position channel *replacing* its
//!   component. In the Bandai Namco files every joint has six channels whose
//!   position values equal the offsets, so adding would double every bone;
//!   for roots (offset usually zero) replace and add agree.
//! - A joint without channels uses its offset and the identity rotation.
//! - End sites hang off their joint at the `End Site` offset, unrotated.

use crate::motion::rotation::euler_to_quaternion;
use crate::motion::skeleton::{Joint, Skeleton};
use crate::motion::Clip;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Joint and end-site placement for one frame, indexed like `skeleton.joints`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub world_from_joint: Vec<Isometry3<f64>>,
    /// World position of each joint's `End Site`, `None` for joints without one.
    pub end_site_positions: Vec<Option<Point3<f64>>>,
}

impl Pose {
    /// A pose sized for `skeleton`, every transform the identity; meant as the
    /// reusable buffer for [`pose_into`].
    pub fn with_capacity_for(skeleton: &Skeleton) -> Pose {
        Pose {
            world_from_joint: vec![Isometry3::identity(); skeleton.joints.len()],
            end_site_positions: vec![None; skeleton.joints.len()],
        }
    }

    /// World positions of the joint origins.
    pub fn joint_positions(&self) -> impl Iterator<Item = Point3<f64>> + '_ {
        self.world_from_joint
            .iter()
            .map(|t| Point3::from(t.translation.vector))
    }
}

/// `parent_from_joint` for one joint given its channel values (`channel_values`
/// holds exactly the joint's channels in declared order). Rotation channels in
/// radians.
pub fn local_transform(joint: &Joint, channel_values: &[f64]) -> Isometry3<f64> {
    let mut t = joint.offset;
    let mut angles_rad = [0.0; 6];
    let mut axes = [0usize; 6];
    let mut n_rot = 0;
    for (&channel, &value) in joint.channels.iter().zip(channel_values) {
        if channel.is_rotation() {
            if n_rot < angles_rad.len() {
                angles_rad[n_rot] = value;
                axes[n_rot] = channel.axis();
                n_rot += 1;
            }
        } else {
            t[channel.axis()] = value;
        }
    }
    let rotation = euler_to_quaternion(&axes[..n_rot], &angles_rad[..n_rot]);
    Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), rotation)
}

/// The skeleton's rest pose: offsets only, every rotation the identity.
pub fn rest_pose(skeleton: &Skeleton) -> Pose {
    let mut pose = Pose::with_capacity_for(skeleton);
    fill_pose(skeleton, &mut pose, |joint, _| {
        let o = joint.offset;
        Isometry3::from_parts(
            Translation3::new(o[0], o[1], o[2]),
            UnitQuaternion::identity(),
        )
    });
    pose
}

/// The pose at `frame`, clamped to the clip's range; an empty clip gives the
/// rest pose.
pub fn pose_at(clip: &Clip, frame: usize) -> Pose {
    let mut pose = Pose::with_capacity_for(&clip.skeleton);
    pose_into(clip, frame, &mut pose);
    pose
}

/// [`pose_at`] into a caller-owned buffer: no allocation once `pose` has been
/// sized for this skeleton (e.g. by [`Pose::with_capacity_for`]).
pub fn pose_into(clip: &Clip, frame: usize, pose: &mut Pose) {
    let frames = clip.frame_count();
    if frames == 0 {
        *pose = rest_pose(&clip.skeleton);
        return;
    }
    let row = clip.frame(frame.min(frames - 1));
    fill_pose(&clip.skeleton, pose, |joint, _| {
        let first = joint.first_channel;
        let values = row.get(first..first + joint.channels.len()).unwrap_or(&[]);
        local_transform(joint, values)
    });
}

/// World positions of every joint for every frame, frame-major:
/// entry `frame * joint_count + joint`.
pub fn clip_joint_positions(clip: &Clip) -> Vec<Point3<f64>> {
    let joints = clip.skeleton.joints.len();
    let mut out = Vec::with_capacity(clip.frame_count() * joints);
    let mut pose = Pose::with_capacity_for(&clip.skeleton);
    for frame in 0..clip.frame_count() {
        pose_into(clip, frame, &mut pose);
        out.extend(pose.joint_positions());
    }
    out
}

/// Walks the joints in file order (parents first) composing local transforms.
/// A parent index that does not precede its child (impossible from the BVH
/// parser) is treated as a root rather than read out of order.
fn fill_pose(
    skeleton: &Skeleton,
    pose: &mut Pose,
    mut parent_from_joint: impl FnMut(&Joint, usize) -> Isometry3<f64>,
) {
    let n = skeleton.joints.len();
    pose.world_from_joint.resize(n, Isometry3::identity());
    pose.end_site_positions.resize(n, None);
    for (i, joint) in skeleton.joints.iter().enumerate() {
        let local = parent_from_joint(joint, i);
        let world = match joint.parent.filter(|&p| p < i) {
            Some(p) => pose.world_from_joint[p] * local,
            None => local,
        };
        pose.world_from_joint[i] = world;
        pose.end_site_positions[i] = joint
            .end_site
            .map(|e| world * Point3::from(Vector3::new(e[0], e[1], e[2])));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::skeleton::Channel;
    use std::f64::consts::FRAC_PI_2;

    fn joint(
        name: &str,
        parent: Option<usize>,
        offset: [f64; 3],
        channels: Vec<Channel>,
        first: usize,
    ) -> Joint {
        Joint {
            name: name.into(),
            parent,
            offset,
            channels,
            first_channel: first,
            end_site: None,
        }
    }

    /// Root with 6 channels (Z X Y rotation order), a child 10 units along +X,
    /// with 3 rotation channels and an end site 5 units further along +X.
    fn two_bone() -> Skeleton {
        use Channel::*;
        let mut child = joint(
            "arm",
            Some(0),
            [10.0, 0.0, 0.0],
            vec![Zrotation, Xrotation, Yrotation],
            6,
        );
        child.end_site = Some([5.0, 0.0, 0.0]);
        Skeleton {
            joints: vec![
                joint(
                    "root",
                    None,
                    [0.0, 0.0, 0.0],
                    vec![
                        Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
                    ],
                    0,
                ),
                child,
            ],
        }
    }

    fn clip(values: Vec<f64>) -> Clip {
        Clip {
            name: "synthetic".into(),
            skeleton: two_bone(),
            frame_time_secs: 1.0 / 30.0,
            values,
        }
    }

    fn assert_point(p: Point3<f64>, expected: [f64; 3]) {
        let err = (p - Point3::from(expected)).norm();
        assert!(err < 1e-12, "got {p:?}, expected {expected:?}");
    }

    #[test]
    fn rest_pose_places_joints_at_summed_offsets() {
        let pose = rest_pose(&two_bone());
        assert_point(pose.joint_positions().nth(1).unwrap(), [10.0, 0.0, 0.0]);
        assert_point(pose.end_site_positions[1].unwrap(), [15.0, 0.0, 0.0]);
        assert!(pose.end_site_positions[0].is_none());
    }

    #[test]
    fn position_channels_replace_the_offset() {
        let mut skeleton = two_bone();
        skeleton.joints[0].offset = [100.0, 100.0, 100.0];
        let c = Clip {
            skeleton,
            ..clip(vec![1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        };
        let pose = pose_at(&c, 0);
        assert_point(pose.joint_positions().next().unwrap(), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn root_yaw_rotates_children_about_up_axis() {
        // Yrotation +90 degrees maps +X to -Z (right-hand rule about +Y).
        let c = clip(vec![0.0, 0.0, 0.0, 0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0]);
        let pose = pose_at(&c, 0);
        assert_point(pose.joint_positions().nth(1).unwrap(), [0.0, 0.0, -10.0]);
        assert_point(pose.end_site_positions[1].unwrap(), [0.0, 0.0, -15.0]);
    }

    #[test]
    fn rotation_channels_compose_intrinsically_in_declared_order() {
        // Root Zrotation Xrotation: Rz(90) Rx(90) sends the child's +X offset
        // to +Y (Rx(90) Rz(90) would send it to +Z). The child's Y(90) then
        // sends its end site's +X to -Z, Rx(90) to +Y, Rz(90) to -X.
        let c = clip(vec![
            0.0, 0.0, 0.0, FRAC_PI_2, FRAC_PI_2, 0.0, 0.0, 0.0, FRAC_PI_2,
        ]);
        let pose = pose_at(&c, 0);
        assert_point(pose.joint_positions().nth(1).unwrap(), [0.0, 10.0, 0.0]);
        assert_point(pose.end_site_positions[1].unwrap(), [-5.0, 10.0, 0.0]);
    }

    #[test]
    fn pose_at_clamps_frame_and_empty_clip_gives_rest_pose() {
        let c = clip(vec![
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            7.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        assert_point(
            pose_at(&c, 99).joint_positions().next().unwrap(),
            [7.0, 0.0, 0.0],
        );
        let empty = clip(vec![]);
        assert_eq!(pose_at(&empty, 3), rest_pose(&empty.skeleton));
    }

    #[test]
    fn clip_joint_positions_is_frame_major() {
        let c = clip(vec![
            1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, //
            2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        let p = clip_joint_positions(&c);
        assert_eq!(p.len(), 4);
        assert_point(p[2], [2.0, 0.0, 0.0]);
        assert_point(p[3], [12.0, 0.0, 0.0]);
    }
}
