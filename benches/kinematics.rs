//! Forward-kinematics throughput: frames per second of `pose_into` on a
//! 22-joint, 132-channel skeleton shaped like the Bandai Namco files
//! (seeded values, 1000 frames) and on a real walk when `../shared` is
//! there, plus `Features::from_clip` on the same clips. The workloads are
//! `stylefilter::app::bench::motion_workloads`, the ones `stylefilter bench` and
//! the browser run; setup is excluded from the timings.
//!
//! Run: `cargo bench --bench kinematics_22_joints`.

use std::time::Instant;
use stylefilter::app::bench;
use stylefilter::motion::bvh;
use stylefilter::{Channel, Clip, Joint, Skeleton};

const FRAMES: usize = 1000;
const JOINTS: usize = 22;

/// The crate's seeded generator, in [0, 1).
fn next(rng: &mut stylefilter::motion::rng::SplitMix64) -> f64 {
    rng.uniform()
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
    let mut state = stylefilter::motion::rng::SplitMix64::new(42);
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
    let mut clips = vec![clip()];
    let walk = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data/dataset-1_walk_normal_001.bvh"
    );
    match std::fs::read(walk) {
        Ok(bytes) => clips.push(
            bvh::parse_bytes("walk_normal_001.bvh", &bytes)
                .expect("parses")
                .clip,
        ),
        Err(e) => eprintln!("note: {walk}: {e}; synthetic clip only"),
    }
    for clip in &clips {
        let frames = clip.frame_count() as f64;
        let mut workloads = bench::motion_workloads(clip);
        let start = Instant::now();
        for r in bench::run(&mut workloads, &mut || start.elapsed().as_secs_f64()) {
            assert!(r.error.is_none(), "{}: {:?}", r.name, r.error);
            println!(
                "{} ({}): {:.3} ms/iter, {:.0} frames/s",
                r.name,
                clip.name,
                r.secs_per_iter * 1e3,
                frames / r.secs_per_iter
            );
        }
    }
}
