//! The planned output against the pose route it replaced
//! ([`Applied::output_by_poses`]: filtered poses, reference rotations
//! undone through log/exp, then `Features::to_clip` with libm trig), on
//! the bench filter's dataset walks and on the demo walks, for both presets
//! and a layout without the root tilt. Tolerance: 1e-12 rad on rotation
//! channels (compared modulo 2π: an angle at ±π may come out on either
//! side), 1e-9 file units on positions; the requirement is 1e-9 rad.

use crate::app::bench::{repeat_to_frames, APPLY_FRAMES};
use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
use crate::filter::apply::{ApplyOptions, FilterPredictor, SpeedMode};
use crate::filter::learn::{LearnParams, Learner, Preset};
use crate::filter::StyleFilter;
use crate::motion::math::Libm;
use crate::motion::rotation::wrap_angle;
use crate::motion::Clip;

const ROTATION_TOLERANCE_RAD: f64 = 1e-12;
const POSITION_TOLERANCE: f64 = 1e-9;
const ALPHAS: [f64; 6] = [0.0, 0.7, 1.0, 1.5, -2.0, 10.0];

/// Largest gaps (rotation rad, position units) between two clips of one skeleton.
fn gaps(a: &Clip, b: &Clip) -> (f64, f64) {
    assert_eq!(a.values.len(), b.values.len());
    let width = a.channel_count();
    let rotation: Vec<bool> = a
        .skeleton
        .joints
        .iter()
        .flat_map(|j| j.channels.iter().map(|c| c.is_rotation()))
        .collect();
    let (mut rot, mut pos) = (0.0f64, 0.0f64);
    for (i, (x, y)) in a.values.iter().zip(&b.values).enumerate() {
        if rotation[i % width] {
            rot = rot.max(wrap_angle(x - y).abs());
        } else {
            pos = pos.max((x - y).abs());
        }
    }
    (rot, pos)
}

fn assert_planned_equals_pose_route(filter: &StyleFilter, clip: &Clip, what: &str) {
    let applied = FilterPredictor::new(filter).unwrap().prepare(clip).unwrap();
    for alpha in ALPHAS {
        let options = ApplyOptions {
            alpha,
            speed: SpeedMode::Keep,
            ..Default::default()
        };
        let planned = applied.output(&options).unwrap();
        let by_poses = applied.output_by_poses(alpha).unwrap();
        assert_eq!(
            (&planned.name, planned.frame_time_secs),
            (&by_poses.name, by_poses.frame_time_secs)
        );
        let (rot, pos) = gaps(&planned, &by_poses);
        assert!(
            rot <= ROTATION_TOLERANCE_RAD && pos <= POSITION_TOLERANCE,
            "{what}, alpha {alpha}: rotation gap {rot:e} rad, position gap {pos:e}"
        );
    }
}

fn dataset_walks() -> Option<Vec<Clip>> {
    let dir = crate::app::dataset::local_data_dir()?;
    Some(
        crate::app::dataset::BENCH_WALKS
            .iter()
            .map(|name| {
                let bytes = std::fs::read(format!("{dir}/{name}")).expect("a bench walk");
                crate::motion::bvh::parse_bytes(name, &bytes).unwrap().clip
            })
            .collect(),
    )
}

#[test]
fn planned_output_equals_the_pose_route_on_the_bench_walks_for_both_presets() {
    let Some(walks) = dataset_walks() else {
        return;
    };
    let training = crate::app::bench_suite::walk_training_clips(walks).unwrap();
    // The bench's input (walk_normal_001 repeated to 1,000 frames) and a
    // clip the filter never saw.
    let inputs = [
        repeat_to_frames(&training[0].clip, APPLY_FRAMES),
        training[3].clip.clone(),
    ];
    for preset in Preset::ALL {
        let mut learner = Learner::new(&training, LearnParams::preset(preset)).unwrap();
        learner.run().unwrap();
        let filter = learner.finish().unwrap();
        for clip in &inputs {
            assert_planned_equals_pose_route(&filter, clip, &format!("{preset:?} {}", clip.name));
        }
    }
}

#[test]
fn planned_output_equals_the_pose_route_on_the_demo_with_and_without_root_tilt() {
    let run = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
    let walk = demo_clip(DemoContent::Walk, DemoStyle::Happy, 2);
    for (preset, tilt) in [
        (Preset::Paper, true),
        (Preset::Unified, true),
        (Preset::Carry, true),
        (Preset::Paper, false),
        (Preset::Carry, false),
    ] {
        let params = LearnParams {
            include_root_tilt: tilt,
            ..LearnParams::preset(preset)
        };
        let filter = demo_walk_filter("elderish", params);
        assert_eq!(filter.include_root_tilt, tilt);
        for clip in [&run, &walk] {
            let what = format!("demo {preset:?} tilt {tilt} {}", clip.name);
            assert_planned_equals_pose_route(&filter, clip, &what);
        }
    }
}

#[test]
fn output_values_reuse_the_buffer_and_match_output_and_its_retiming() {
    let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Paper));
    let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    let applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&clip)
        .unwrap();
    let mut values = Vec::new();
    applied.output_values_into(0.5, &mut values).unwrap();
    assert_eq!(values.len(), clip.values.len());
    assert_eq!(applied.channel_count(), clip.channel_count());
    let at = values.as_ptr();
    applied.output_values_into(1.25, &mut values).unwrap();
    assert_eq!(
        values.as_ptr(),
        at,
        "a sized buffer is reused, not reallocated"
    );
    for speed in [SpeedMode::Keep, SpeedMode::FrameTime] {
        let out = applied
            .output(&ApplyOptions {
                alpha: 1.25,
                speed,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(
            out.values, values,
            "{speed:?}: same values, only the frame time differs"
        );
    }
    let frame_time = applied
        .output(&ApplyOptions {
            alpha: 1.25,
            speed: SpeedMode::FrameTime,
            ..Default::default()
        })
        .unwrap()
        .frame_time_secs;
    // Timing follows the strength: ratio^α.
    assert!((frame_time - clip.frame_time_secs / filter.step_ratio.powf_libm(1.25)).abs() < 1e-15);
}

#[test]
fn a_non_finite_filtered_pose_is_an_error_naming_frame_and_dimension() {
    let filter = demo_walk_filter("elderish", LearnParams::preset(Preset::Paper));
    let clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
    let mut applied = FilterPredictor::new(&filter)
        .unwrap()
        .prepare(&clip)
        .unwrap();
    let dim = 3 * applied.slots.len();
    applied.deltas[2 * dim + 4] = f64::NAN;
    let mut values = Vec::new();
    let err = applied.output_values_into(1.0, &mut values).unwrap_err();
    assert_eq!(
        err,
        crate::features::FeatureError::NonFinitePose {
            frame: 2,
            dim: applied.dim_map[4]
        }
    );
    // α = 0 still adds 0 · NaN: the same error, not a silent NaN channel.
    assert!(applied.output_values_into(0.0, &mut values).is_err());
    // Output runs in chunks of frames: a bad frame in a later chunk, and
    // in the last (partial) one, is still named by its own frame number.
    let long = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 3);
    let frames = long.frame_count();
    assert!(frames > 40 && frames % 32 != 0, "{frames} frames");
    for (frame, k) in [(33, 7), (frames - 1, 4)] {
        let mut applied = FilterPredictor::new(&filter)
            .unwrap()
            .prepare(&long)
            .unwrap();
        applied.deltas[frame * dim + k] = f64::NAN;
        let err = applied.output_values_into(1.0, &mut values).unwrap_err();
        assert_eq!(
            err,
            crate::features::FeatureError::NonFinitePose {
                frame,
                dim: applied.dim_map[k]
            }
        );
    }
}
