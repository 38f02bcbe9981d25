//! Property tests for the rotation conversions and the pose-feature round
//! trip. Tolerances: 1e-12 (times the vector size where it grows) on
//! conversions that are exact up to a few roundings; 1e-9 on the feature
//! round trip, which chains FK, exp/log and Euler conversions.

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use stylefilter::features::{FeatureOptions, Features};
use stylefilter::motion::rotation::*;
use stylefilter::{Channel, Clip, Joint, Skeleton};

const ORDERS: [[usize; 3]; 6] = [
    [0, 1, 2],
    [0, 2, 1],
    [1, 0, 2],
    [1, 2, 0],
    [2, 0, 1],
    [2, 1, 0],
];

fn vector(max_norm: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0.0..max_norm).prop_filter_map(
        "nonzero",
        |(x, y, z, n)| {
            let v = Vector3::new(x, y, z);
            (v.norm() > 1e-3).then(|| v.normalize() * n)
        },
    )
}

fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    rotation_angle(&(a.inverse() * b))
}

proptest! {
    #[test]
    fn log_inverts_exp_inside_the_pi_ball(v in vector(PI - 1e-6)) {
        let back = log_from_quaternion(&exp_to_quaternion(&v));
        prop_assert!((back - v).amax() < 1e-12, "{v:?} -> {back:?}");
        let via_matrix = log_from_matrix(exp_to_matrix(&v).matrix());
        prop_assert!((via_matrix - v).amax() < 1e-9, "{v:?} -> {via_matrix:?}");
    }

    #[test]
    fn log_of_any_exp_is_the_same_rotation_within_pi(v in vector(4.0 * PI)) {
        let q = exp_to_quaternion(&v);
        let back = log_from_quaternion(&q);
        prop_assert!(back.norm() <= PI + 1e-12);
        prop_assert!(angle_between(&q, &exp_to_quaternion(&back)) < 1e-12 * v.norm().max(1.0));
        let m = exp_to_matrix(&v).into_inner();
        prop_assert!((m - q.to_rotation_matrix().into_inner()).amax() < 1e-12 * v.norm().max(1.0));
    }

    #[test]
    fn reparameterize_keeps_rotation_and_stays_within_pi(v in vector(2.0 * PI - 1e-3)) {
        let r = reparameterize(&v);
        prop_assert!(r.norm() <= PI + 1e-12);
        prop_assert!(angle_between(&exp_to_quaternion(&v), &exp_to_quaternion(&r)) < 1e-12);
    }

    #[test]
    fn unwrap_near_is_the_same_rotation_and_nearest_candidate(prev in vector(3.0 * TAU), u in vector(PI)) {
        let got = unwrap_near(&prev, &u);
        prop_assert!(angle_between(&exp_to_quaternion(&u), &exp_to_quaternion(&got)) < 1e-9);
        let axis = u.normalize();
        for k in -4..=4 {
            let candidate = axis * (u.norm() + TAU * k as f64);
            prop_assert!((got - prev).norm() <= (candidate - prev).norm() + 1e-9);
        }
    }

    #[test]
    fn tait_bryan_angles_round_trip_in_every_order(
        order in 0..6usize,
        a in -PI..PI, b in -FRAC_PI_2 + 1e-6..FRAC_PI_2 - 1e-6, c in -PI..PI,
    ) {
        let axes = ORDERS[order];
        let q = euler_to_quaternion(&axes, &[a, b, c]);
        let mut out = [0.0; 3];
        prop_assert!(euler_from_quaternion(&axes, &q, &mut out) < 1e-12);
        // Unique away from gimbal lock; near it only the rotation is pinned.
        if b.abs() < FRAC_PI_2 - 1e-3 {
            for (x, y) in out.iter().zip([a, b, c]) {
                prop_assert!(wrap_angle(x - y).abs() < 1e-9, "{axes:?} {:?} -> {out:?}", [a, b, c]);
            }
        }
    }

    #[test]
    fn any_rotation_fits_any_order_exactly(order in 0..6usize, v in vector(PI)) {
        let q = exp_to_quaternion(&v);
        let mut out = [0.0; 3];
        prop_assert!(euler_from_quaternion(&ORDERS[order], &q, &mut out) < 1e-12);
    }

    #[test]
    fn reduced_channel_fit_is_never_worse_than_identity(order in 0..6usize, v in vector(PI), one in any::<bool>()) {
        let q = exp_to_quaternion(&v);
        let axes = if one { &ORDERS[order][..1] } else { &ORDERS[order][..2] };
        let mut out = [0.0; 3];
        let residual = euler_from_quaternion(axes, &q, &mut out);
        let direct = angle_between(&q, &euler_to_quaternion(axes, &out));
        prop_assert!((residual - direct).abs() < 1e-12);
        prop_assert!(residual <= rotation_angle(&q) + 1e-12);
    }

    #[test]
    fn features_round_trip_to_channels(
        seed_angles in proptest::collection::vec(-PI..PI, 6 * 5 * 3),
        orders in proptest::collection::vec(0..6usize, 5),
        up in 0..3usize,
        include_root_tilt in any::<bool>(),
    ) {
        let clip = random_clip(&seed_angles, &orders);
        let mut up_axis = Vector3::zeros();
        up_axis[up] = 1.0;
        let options = FeatureOptions { up_axis, include_root_tilt, motion_root: None };
        let features = Features::from_clip(&clip, &options).unwrap();
        let (back, residual) = features.to_clip_with_residual(&features.poses, &clip).unwrap();
        prop_assert!(residual < 1e-9);
        for joint in &clip.skeleton.joints {
            for (i, c) in joint.channels.iter().enumerate() {
                for f in 0..clip.frame_count() {
                    let k = joint.first_channel + i;
                    let d = clip.frame(f)[k] - back.frame(f)[k];
                    let err = if c.is_rotation() { wrap_angle(d).abs() } else { d.abs() };
                    prop_assert!(err < 1e-9, "{} {c:?} frame {f}: {d}", joint.name);
                }
            }
        }
    }
}

/// Five joints (root with six channels, then a chain and a branch), six
/// frames; three-channel joints get the order `orders[j]`, the last joint has
/// two rotation channels. Middle Euler angles are squeezed into
/// `(-pi/2, pi/2)` so the principal branch is the generated one.
fn random_clip(angles: &[f64], orders: &[usize]) -> Clip {
    let rot = |axis: usize| [Channel::Xrotation, Channel::Yrotation, Channel::Zrotation][axis];
    let pos = [Channel::Xposition, Channel::Yposition, Channel::Zposition];
    let mut joints = Vec::new();
    let mut first = 0;
    let parents = [None, Some(0), Some(1), Some(0), Some(3)];
    for (j, parent) in parents.into_iter().enumerate() {
        let order = ORDERS[orders[j]];
        let mut channels: Vec<Channel> = if j == 0 { pos.to_vec() } else { Vec::new() };
        let n_rot = if j == 4 { 2 } else { 3 };
        channels.extend(order[..n_rot].iter().map(|&a| rot(a)));
        let n = channels.len();
        joints.push(Joint {
            name: format!("j{j}"),
            parent,
            offset: [1.0, 2.0 + j as f64, -0.5],
            channels,
            first_channel: first,
            end_site: None,
        });
        first += n;
    }
    let skeleton = Skeleton { joints };
    let mut values = Vec::new();
    for f in 0..6 {
        for (j, joint) in skeleton.joints.iter().enumerate() {
            let base = (f * 5 + j) * 3;
            let mut r = 0;
            for (i, c) in joint.channels.iter().enumerate() {
                if c.is_rotation() {
                    let a = angles[base + r];
                    values.push(if r == 1 { 0.49 * a } else { a });
                    r += 1;
                } else {
                    values.push(10.0 * angles[(base + i + 1) % angles.len()]);
                }
            }
        }
    }
    Clip {
        name: "random".into(),
        skeleton,
        frame_time_secs: 1.0 / 30.0,
        values,
    }
}
