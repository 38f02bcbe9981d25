use super::*;
use crate::motion::math::Libm;
use crate::motion::rotation::euler_from_quaternion;
use crate::motion::skeleton::{Channel, Joint};
use std::f64::consts::FRAC_PI_2;

const SIX: [Channel; 6] = [
    Channel::Xposition,
    Channel::Yposition,
    Channel::Zposition,
    Channel::Zrotation,
    Channel::Xrotation,
    Channel::Yrotation,
];

/// Bandai-Namco-like: a static `joint_Root`, `Hips` with six channels and
/// two children (`Spine` with six, `Knee` with one `Xrotation`).
fn skeleton() -> Skeleton {
    let joint = |name: &str, parent, offset, channels: Vec<Channel>, first| Joint {
        name: String::from(name),
        parent,
        offset,
        channels,
        first_channel: first,
        end_site: None,
    };
    Skeleton {
        joints: vec![
            joint("joint_Root", None, [0.0; 3], SIX.to_vec(), 0),
            joint("Hips", Some(0), [1.0, 90.0, -4.0], SIX.to_vec(), 6),
            joint("Spine", Some(1), [0.0, 15.0, 0.0], SIX.to_vec(), 12),
            joint(
                "Knee",
                Some(1),
                [0.0, -40.0, 0.0],
                vec![Channel::Xrotation],
                18,
            ),
        ],
    }
}

/// A turning, walking clip: hips yaw sweeps through +-pi, spine bends.
fn clip(frames: usize, yaw_offset_rad: f64) -> Clip {
    let mut values = Vec::new();
    for f in 0..frames {
        let t = f as f64 / frames as f64;
        let yaw = yaw_offset_rad + 2.5 + 1.5 * t;
        let tilt = [0.2 * (7.0 * t).sin_libm(), -0.1 * (5.0 * t).cos_libm()];
        // Hips world rotation = Ry(yaw) * a tilt whose axis is horizontal,
        // written in the joint's Z X Y order.
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), yaw)
            * exp_to_quaternion(&Vector3::new(tilt[0], 0.0, tilt[1]));
        let mut zxy = [0.0; 3];
        euler_from_quaternion(&[2, 0, 1], &q, &mut zxy);
        let (s, c) = yaw_offset_rad.sin_cos_libm();
        let (x, z) = (30.0 * t, 5.0 * (3.0 * t).sin_libm());
        let pos = [c * x + s * z, 90.0 + (9.0 * t).sin_libm(), -s * x + c * z];
        values.extend([s * 20.0 * t, 0.0, c * 20.0 * t, 0.0, 0.0, 0.0]);
        values.extend(pos);
        values.extend(zxy);
        values.extend([0.0, 15.0, 0.0, 0.3 * t, FRAC_PI_2 * t, -0.4]);
        values.push(0.8 * (4.0 * t).sin_libm());
    }
    Clip {
        name: "synthetic".into(),
        skeleton: skeleton(),
        frame_time_secs: 1.0 / 30.0,
        values,
    }
}

#[test]
fn layout_skips_the_static_root_and_counts_three_dims_per_joint() {
    let layout = PoseLayout::for_clip(&clip(10, 0.0), true).unwrap();
    assert_eq!(layout.motion_root, 1);
    assert_eq!(layout.root_ancestors, vec![0]);
    assert_eq!(layout.joints, vec![2, 3]);
    assert_eq!(layout.dim(), 9);
    let names = layout.dim_names(&skeleton());
    assert_eq!(names[0], "Hips.tilt.x");
    assert_eq!(names[8], "Knee.z");
    assert_eq!(
        PoseLayout::for_clip(&clip(10, 0.0), false).unwrap().dim(),
        6
    );
}

#[test]
fn to_clip_inverts_from_clip_to_rounding() {
    let original = clip(40, 0.0);
    for include_root_tilt in [true, false] {
        let options = FeatureOptions {
            include_root_tilt,
            ..FeatureOptions::default()
        };
        let features = Features::from_clip(&original, &options).unwrap();
        let (back, residual) = features
            .to_clip_with_residual(&features.poses, &original)
            .unwrap();
        assert!(residual < 1e-12, "residual {residual}");
        for (a, b) in original.values.iter().zip(&back.values) {
            assert!(
                wrap_angle(a - b).abs() < 1e-9 || (a - b).abs() < 1e-9,
                "{a} vs {b}"
            );
        }
    }
}

#[test]
fn pose_vector_does_not_depend_on_facing_direction() {
    let options = FeatureOptions::default();
    let a = Features::from_clip(&clip(30, 0.0), &options).unwrap();
    let b = Features::from_clip(&clip(30, 1.1), &options).unwrap();
    for (x, y) in a.poses.iter().zip(&b.poses) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
    for f in 0..30 {
        assert!(wrap_angle(b.heading_rad[f] - a.heading_rad[f] - 1.1).abs() < 1e-9);
        assert!((a.root_velocity_heading[f] - b.root_velocity_heading[f]).norm() < 1e-9);
    }
}

#[test]
fn heading_and_tracks_stay_continuous_through_pi() {
    // Yaw runs 2.5 -> 4.0 rad, crossing pi where per-frame values jump.
    let f = Features::from_clip(&clip(60, 0.0), &FeatureOptions::default()).unwrap();
    for w in f.heading_rad.windows(2) {
        assert!((w[1] - w[0]).abs() < 0.1);
    }
    assert!(f.heading_rad.last().unwrap() > &PI);
    let dim = f.layout.dim();
    for t in 1..f.frame_count {
        for d in 0..dim {
            assert!((f.poses[t * dim + d] - f.poses[(t - 1) * dim + d]).abs() < 0.2);
        }
    }
    // Heading rate is 1.5 rad over 2 s of clip.
    assert!((f.heading_rate_rad_per_sec[30] - 0.75).abs() < 1e-6);
}

#[test]
fn root_path_includes_the_static_ancestors_translation() {
    let c = clip(10, 0.0);
    let f = Features::from_clip(&c, &FeatureOptions::default()).unwrap();
    let row = c.frame(9);
    assert!((f.root_positions[9].z - (row[2] + row[8])).abs() < 1e-12);
}

#[test]
fn to_clip_rejects_bad_input_with_codes() {
    let c = clip(5, 0.0);
    let f = Features::from_clip(&c, &FeatureOptions::default()).unwrap();
    let short = f.to_clip(&f.poses[1..], &c).unwrap_err();
    assert_eq!(short.code(), "features.pose_length");
    let mut nan = f.poses.clone();
    nan[10] = f64::NAN;
    assert_eq!(
        f.to_clip(&nan, &c).unwrap_err(),
        FeatureError::NonFinitePose { frame: 1, dim: 1 }
    );
    let mut other = c.clone();
    other.skeleton.joints[3].channels = vec![Channel::Zrotation];
    assert_eq!(
        f.to_clip(&f.poses, &other).unwrap_err().code(),
        "features.template_mismatch"
    );
    let zero_up = FeatureOptions {
        up_axis: Vector3::zeros(),
        ..FeatureOptions::default()
    };
    assert_eq!(
        Features::from_clip(&c, &zero_up).unwrap_err().code(),
        "features.up_axis"
    );
}

#[test]
fn reduced_channel_joint_reports_residual_for_inexpressible_pose() {
    let c = clip(3, 0.0);
    let f = Features::from_clip(&c, &FeatureOptions::default()).unwrap();
    let mut poses = f.poses.clone();
    let knee = f.layout.joint_offset(1);
    poses[knee + 1] = 0.3; // a Y component the Xrotation-only knee lacks
    let (_, residual) = f.to_clip_with_residual(&poses, &c).unwrap();
    assert!(residual > 0.1 && residual < 0.31, "residual {residual}");
}

#[test]
fn unwrap_poses_removes_jumps_at_pi_per_slot() {
    // Two slots, three frames; slot 1 flips from +3.1 to the equivalent
    // -(2 pi - 3.2) about z, which unwrapping turns back into 3.2.
    let mut poses = vec![
        0.1,
        0.0,
        0.0,
        0.0,
        0.0,
        3.1, //
        0.2,
        0.0,
        0.0,
        0.0,
        0.0,
        3.2 - TAU, //
        0.3,
        0.0,
        0.0,
        0.0,
        0.0,
        3.3 - TAU,
    ];
    unwrap_poses(&mut poses, 6);
    assert!(
        (poses[11] - 3.2).abs() < 1e-12 && (poses[17] - 3.3).abs() < 1e-12,
        "{poses:?}"
    );
    assert!((poses[12] - 0.3).abs() < 1e-15);
}

#[test]
fn a_modified_joint_slot_changes_only_that_joint_after_to_clip() {
    use crate::motion::kinematics::pose_at;
    let c = clip(4, 0.0);
    let f = Features::from_clip(&c, &FeatureOptions::default()).unwrap();
    let mut poses = f.poses.clone();
    let spine = f.layout.joint_offset(0);
    for frame in 0..4 {
        poses[frame * f.layout.dim() + spine] += 0.25;
    }
    let out = f.to_clip(&poses, &c).unwrap();
    for frame in 0..4 {
        let (before, after) = (pose_at(&c, frame), pose_at(&out, frame));
        for j in [0, 1, 3] {
            let moved = before.world_from_joint[j].inverse() * after.world_from_joint[j];
            assert!(
                moved.translation.vector.norm() < 1e-9 && moved.rotation.angle() < 1e-9,
                "joint {j}"
            );
        }
        let spine_local = |p: &crate::motion::kinematics::Pose| {
            p.world_from_joint[1].inverse() * p.world_from_joint[2]
        };
        let expected = exp_to_quaternion(&Vector3::new(
            f.poses[frame * f.layout.dim() + spine] + 0.25,
            f.poses[frame * f.layout.dim() + spine + 1],
            f.poses[frame * f.layout.dim() + spine + 2],
        ));
        assert!(spine_local(&after).rotation.angle_to(&expected) < 1e-12);
        assert!(spine_local(&before).rotation.angle_to(&expected) > 0.1);
    }
}

/// Capture noise on the static root (1e-4° rotation, 1e-4 cm translation)
/// keeps `Hips` as the motion root; a real rotation of the root (1°) does
/// not, and forcing `Hips` on that clip still inverts exactly.
#[test]
fn motion_root_is_chosen_by_rotation_magnitude_not_exact_zero() {
    let mut noisy = clip(20, 0.3);
    for f in 0..20 {
        let s = if f % 2 == 0 { 1.0 } else { -1.0 };
        for c in 0..3 {
            noisy.values[f * 19 + c] += s * 1e-4;
            noisy.values[f * 19 + 3 + c] += s * 1e-4_f64.to_radians();
        }
    }
    let clean = PoseLayout::for_clip(&clip(20, 0.3), true).unwrap();
    assert_eq!(PoseLayout::for_clip(&noisy, true).unwrap(), clean);

    let mut turned = clip(20, 0.3);
    turned.values[5 * 19 + 4] += 1f64.to_radians();
    let own = PoseLayout::for_clip(&turned, true).unwrap();
    assert_eq!(
        own.motion_root, 0,
        "a root that turns 1° is the motion root"
    );
    let forced = PoseLayout::with_motion_root(&turned, true, "Hips").unwrap();
    assert_eq!(forced, clean);
    let options = FeatureOptions {
        motion_root: Some("Hips".into()),
        ..FeatureOptions::default()
    };
    let features = Features::from_clip(&turned, &options).unwrap();
    let (back, residual) = features
        .to_clip_with_residual(&features.poses, &turned)
        .unwrap();
    assert!(residual < 1e-9, "{residual}");
    for (a, b) in back.values.iter().zip(&turned.values) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    assert!(matches!(
        PoseLayout::with_motion_root(&turned, true, "Spine"),
        Err(FeatureError::MotionRoot { .. })
    ));
}
