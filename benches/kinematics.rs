//! Forward-kinematics throughput: frames per second of `pose_into` on a
//! 22-joint, 132-channel skeleton shaped like the Bandai Namco files
//! (seeded values, 1000 frames), plus `Features::from_clip` on the same
//! clip for scale. Setup is excluded from the timings.
//!
//! Run: `cargo bench --bench kinematics_22_joints`.

use std::hint::black_box;
use std::time::Instant;
use stylefilter::features::{FeatureOptions, Features};
use stylefilter::kinematics::{pose_into, Pose};
use stylefilter::{Channel, Clip, Joint, Skeleton};

const FRAMES: usize = 1000;
const JOINTS: usize = 22;

/// SplitMix64, so the bench needs no RNG crate.
fn next(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

fn clip() -> Clip {
    use Channel::*;
    let channels = vec![
        Xposition, Yposition, Zposition, Zrotation, Xrotation, Yrotation,
    ];
    // A spine chain with two branches, like the Bandai skeleton's tree.
    let joints = (0..JOINTS)
        .map(|j| Joint {
            name: format!("j{j}"),
            parent: match j {
                0 => None,
                1..=6 => Some(j - 1),
                7 => Some(3),
                12 => Some(3),
                17 => Some(1),
                _ => Some(j - 1),
            },
            offset: [1.0, 10.0, 0.5],
            channels: channels.clone(),
            first_channel: 6 * j,
            end_site: matches!(j, 6 | 11 | 16 | 21).then_some([0.0, 5.0, 0.0]),
        })
        .collect();
    let skeleton = Skeleton { joints };
    let mut state = 42;
    let values = (0..FRAMES * 6 * JOINTS)
        .map(|i| {
            if i % 6 < 3 {
                10.0
            } else {
                next(&mut state) * 2.0 - 1.0
            }
        })
        .collect();
    Clip {
        name: "bench".into(),
        skeleton,
        frame_time_secs: 1.0 / 30.0,
        values,
    }
}

fn main() {
    let clip = clip();
    let mut pose = Pose::with_capacity_for(&clip.skeleton);
    // Warm-up, then the best of five passes.
    for f in 0..FRAMES {
        pose_into(&clip, f, &mut pose);
    }
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        for _ in 0..10 {
            for f in 0..FRAMES {
                pose_into(black_box(&clip), f, &mut pose);
                black_box(&pose);
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    let fk_fps = 10.0 * FRAMES as f64 / best;
    println!(
        "kinematics_pose_into_22_joints: {fk_fps:.0} frames/s ({:.2} us/frame)",
        1e6 / fk_fps
    );

    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        black_box(Features::from_clip(black_box(&clip), &FeatureOptions::default()).unwrap());
        best = best.min(start.elapsed().as_secs_f64());
    }
    println!(
        "features_from_clip_22_joints_1000_frames: {:.2} ms ({:.0} frames/s)",
        best * 1e3,
        FRAMES as f64 / best
    );
}
