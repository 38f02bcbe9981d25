//! Every BVH file in `../shared/data`: channels -> pose features -> channels
//! within 1e-9 (radians for rotations, modulo 2 pi; file units for
//! positions), every joint's rotation within 1e-9 rad, and forward kinematics
//! conventions checked against the data itself.

use crate::common;

use nalgebra::Vector3;
use std::f64::consts::TAU;
use stylefilter::features::{FeatureOptions, Features};
use stylefilter::motion::bvh;
use stylefilter::motion::kinematics::{local_transform, pose_into, Pose};
use stylefilter::Clip;

const ROUND_TRIP_TOLERANCE: f64 = 1e-9;

fn load(path: &std::path::Path) -> Clip {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let bytes = std::fs::read(path).unwrap();
    bvh::parse_bytes(&name, &bytes)
        .unwrap_or_else(|e| panic!("{e}"))
        .clip
}

fn wrapped(a: f64) -> f64 {
    a - TAU * (a / TAU).round()
}

#[test]
fn every_shared_bvh_file_converts_pose_to_channels_and_back_within_1e_9() {
    let files = common::all_bvh_files();
    let mut worst_channel = 0.0f64;
    let mut worst_rotation = 0.0f64;
    for path in &files {
        let clip = load(path);
        let name = clip.name.clone();
        let features = Features::from_clip(&clip, &FeatureOptions::default()).unwrap();
        if name.starts_with("dataset-1_") {
            assert_eq!(
                clip.skeleton.joints[features.layout.motion_root].name, "Hips",
                "{name}"
            );
            assert_eq!(features.layout.dim(), 63, "{name}");
        }
        let (back, residual) = features
            .to_clip_with_residual(&features.poses, &clip)
            .unwrap();
        assert!(
            residual < ROUND_TRIP_TOLERANCE,
            "{name}: Euler residual {residual}"
        );
        assert_eq!(back.values.len(), clip.values.len(), "{name}");
        for joint in &clip.skeleton.joints {
            for (i, c) in joint.channels.iter().enumerate() {
                let k = joint.first_channel + i;
                for f in 0..clip.frame_count() {
                    let (a, b) = (clip.frame(f)[k], back.frame(f)[k]);
                    let err = if c.is_rotation() {
                        wrapped(a - b).abs()
                    } else {
                        (a - b).abs()
                    };
                    worst_channel = worst_channel.max(err);
                    assert!(
                        err < ROUND_TRIP_TOLERANCE,
                        "{name} frame {f} {} {c:?}: {a} vs {b}",
                        joint.name
                    );
                }
            }
        }
        for (j, joint) in clip.skeleton.joints.iter().enumerate() {
            let range = joint.first_channel..joint.first_channel + joint.channels.len();
            for f in 0..clip.frame_count() {
                let qa = local_transform(joint, &clip.frame(f)[range.clone()]).rotation;
                let qb = local_transform(joint, &back.frame(f)[range.clone()]).rotation;
                let angle = qa.angle_to(&qb);
                worst_rotation = worst_rotation.max(angle);
                assert!(
                    angle < ROUND_TRIP_TOLERANCE,
                    "{name} frame {f} joint {j}: {angle} rad"
                );
            }
        }
    }
    eprintln!(
        "{} files: worst channel error {worst_channel:e}, worst joint rotation {worst_rotation:e} rad",
        files.len()
    );
}

/// Spread (max - min) over frames of the lowest end-site height (toes and
/// fingertips; joint origins are left out because `joint_Root` sits at the
/// origin): small when the feet touch a flat floor, as in a walk.
fn floor_spread(clip: &Clip, pose_of: impl Fn(&Clip, usize, &mut Pose)) -> f64 {
    let mut pose = Pose::with_capacity_for(&clip.skeleton);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for f in 0..clip.frame_count() {
        pose_of(clip, f, &mut pose);
        let lowest = pose
            .end_site_positions
            .iter()
            .flatten()
            .map(|p| p.y)
            .fold(f64::INFINITY, f64::min);
        lo = lo.min(lowest);
        hi = hi.max(lowest);
    }
    hi - lo
}

#[test]
fn declared_channel_order_keeps_walking_feet_on_a_flat_floor() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let path = shared.join("data/bandai-namco-1/data/dataset-1_walk_normal_001.bvh");
    let clip = load(&path);
    let declared = floor_spread(&clip, pose_into);
    // The same clip with every joint's rotation channels read in reverse
    // order: what a wrong (extrinsic) reading of the convention would give.
    let mut reversed = clip.clone();
    for joint in &mut reversed.skeleton.joints {
        let rot: Vec<_> = joint
            .channels
            .iter()
            .copied()
            .filter(|c| c.is_rotation())
            .rev()
            .collect();
        let mut it = rot.into_iter();
        for c in joint.channels.iter_mut().filter(|c| c.is_rotation()) {
            *c = it.next().unwrap();
        }
    }
    let mut swapped = clip.clone();
    for f in 0..clip.frame_count() {
        for joint in &clip.skeleton.joints {
            let idx: Vec<usize> = joint
                .channels
                .iter()
                .enumerate()
                .filter(|(_, c)| c.is_rotation())
                .map(|(i, _)| joint.first_channel + i)
                .collect();
            for (a, b) in idx.iter().zip(idx.iter().rev()) {
                swapped.frame_mut(f)[*a] = clip.frame(f)[*b];
            }
        }
    }
    swapped.skeleton = reversed.skeleton;
    let wrong = floor_spread(&swapped, pose_into);
    eprintln!("lowest-point height spread: declared order {declared:.2}, reversed {wrong:.2} (file units)");
    assert!(declared < 5.0, "declared order: floor spread {declared}");
    assert!(
        wrong > 2.0 * declared,
        "reversed order should be clearly worse: {wrong} vs {declared}"
    );
}

#[test]
fn heading_frame_velocity_of_a_straight_walk_points_one_way() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let clip = load(&shared.join("data/bandai-namco-1/data/dataset-1_walk_normal_001.bvh"));
    let f = Features::from_clip(&clip, &FeatureOptions::default()).unwrap();
    let mean: Vector3<f64> =
        f.root_velocity_heading.iter().sum::<Vector3<f64>>() / f.frame_count as f64;
    let horizontal = mean.x.hypot(mean.z);
    eprintln!("mean heading-frame root velocity {mean:?} (file units/s)");
    assert!(horizontal > 50.0, "a walk moves: {horizontal}");
}

/// Largest joint displacement between consecutive frames, file units.
fn max_step(positions: &[nalgebra::Point3<f64>], joints: usize) -> f64 {
    positions
        .chunks(joints)
        .zip(positions.chunks(joints).skip(1))
        .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).norm()))
        .fold(0.0, f64::max)
}

#[test]
fn retiming_real_files_follows_the_frame_rule_and_stays_between_input_frames() {
    use stylefilter::motion::kinematics::clip_joint_positions;
    use stylefilter::motion::retime::resample_to_fps;
    let files = common::all_bvh_files();
    let mut checked = 0;
    for path in &files {
        let clip = load(path);
        let name = clip.name.clone();
        let high_rate = clip.fps() > 60.0;
        if !high_rate && !name.ends_with("walk_normal_001.bvh") {
            continue;
        }
        // 120 fps dialects down to the paper's 30 fps; a 30 fps walk up to 60.
        let target = if high_rate { 30.0 } else { 60.0 };
        let out = resample_to_fps(&clip, target).unwrap();
        let step = clip.fps() / target;
        let expected = ((clip.frame_count() - 1) as f64 / step + 1e-9).floor() as usize + 1;
        assert_eq!(out.frame_count(), expected, "{name}");
        let joints = clip.skeleton.joints.len();
        let input = clip_joint_positions(&clip);
        let output = clip_joint_positions(&out);
        let tolerance = max_step(&input, joints) + 1e-9;
        for k in 0..out.frame_count() {
            let i = ((k as f64 * step).round() as usize).min(clip.frame_count() - 1);
            for j in 0..joints {
                let d = (output[k * joints + j] - input[i * joints + j]).norm();
                assert!(
                    d <= tolerance,
                    "{name} out frame {k} joint {j}: {d} > {tolerance}"
                );
            }
        }
        checked += 1;
    }
    if !files.is_empty() {
        assert!(
            checked >= 3,
            "expected the 120 fps dialect files, checked {checked}"
        );
    }
}
