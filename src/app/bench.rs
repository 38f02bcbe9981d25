//! A small bench runner whose clock is injected, so the CLI (`Instant`),
//! `benches/*.rs` and the browser bench page (`performance.now()`) time the
//! same workloads. The core reads no clock itself.
//!
//! Method: one untimed warm-up call (which also surfaces a failing
//! workload), then batches of 1, 2, 4, ... calls until the timed total
//! reaches `min_secs` or `max_iterations`; the result is total time over
//! total calls. Setup (reading files, building inputs) happens before a
//! workload is made, so it is never timed. Names carry the input size.

use crate::filter::{
    ApplyOptions, FilterPredictor, LearnParams, LearnStage, Learner, Preset, SpeedMode,
    TrainingClip,
};
use crate::gp;
use crate::motion::bvh;
use crate::motion::math::Libm;
use crate::motion::Clip;
use crate::Error;
use serde::Serialize;
use std::hint::black_box;

/// One thing to time: `body` is called repeatedly.
pub struct Workload<'a> {
    pub name: String,
    /// Input bytes handled per call, for MB/s (10^6 bytes per second).
    pub bytes_per_iter: Option<u64>,
    pub body: Box<dyn FnMut() -> Result<(), String> + 'a>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchResult {
    pub name: String,
    pub iterations: u64,
    pub secs_per_iter: f64,
    /// MB/s (10^6 bytes), when the workload declares its bytes.
    pub throughput_mb_per_s: Option<f64>,
    /// Set when the workload failed; then nothing was timed.
    pub error: Option<String>,
    /// Cold timing with several calls: the slowest call's seconds
    /// (`secs_per_iter` is then the fastest), so a reader sees the spread
    /// a loaded machine put between them.
    pub slowest_secs: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct BenchConfig {
    pub min_secs: f64,
    pub max_iterations: u64,
}

impl Default for BenchConfig {
    fn default() -> Self {
        BenchConfig {
            min_secs: 1.0,
            max_iterations: 1_000_000,
        }
    }
}

/// Runs every workload with [`BenchConfig::default`].
pub fn run(workloads: &mut [Workload<'_>], now_secs: &mut dyn FnMut() -> f64) -> Vec<BenchResult> {
    let config = BenchConfig::default();
    workloads
        .iter_mut()
        .map(|w| run_one(w, &config, now_secs))
        .collect()
}

/// Times one workload. The browser calls this once per message so the
/// Worker stays responsive between workloads.
pub fn run_one(
    workload: &mut Workload<'_>,
    config: &BenchConfig,
    now_secs: &mut dyn FnMut() -> f64,
) -> BenchResult {
    let mut result = BenchResult {
        name: workload.name.clone(),
        iterations: 0,
        secs_per_iter: f64::NAN,
        throughput_mb_per_s: None,
        error: None,
        slowest_secs: None,
    };
    if let Err(e) = (workload.body)() {
        result.error = Some(e);
        return result;
    }
    let mut total_secs = 0.0;
    let mut batch: u64 = 1;
    // At least one timed batch, even with `min_secs: 0`.
    while result.iterations == 0
        || (total_secs < config.min_secs && result.iterations < config.max_iterations)
    {
        let batch_now = batch.min(
            config
                .max_iterations
                .saturating_sub(result.iterations)
                .max(1),
        );
        let start = now_secs();
        for _ in 0..batch_now {
            if let Err(e) = (workload.body)() {
                result.error = Some(e);
                return result;
            }
        }
        total_secs += now_secs() - start;
        result.iterations += batch_now;
        batch = batch.saturating_mul(2);
    }
    result.secs_per_iter = total_secs / result.iterations.max(1) as f64;
    result.throughput_mb_per_s = workload
        .bytes_per_iter
        .filter(|_| result.secs_per_iter > 0.0)
        .map(|b| b as f64 / 1e6 / result.secs_per_iter);
    result
}

/// Parsing `bytes` (a whole BVH file). Named `bvh_parse_<size>MB`.
pub fn bvh_parse_workload<'a>(file_name: &'a str, bytes: &'a [u8]) -> Workload<'a> {
    Workload {
        name: format!("bvh_parse_{:.2}MB", bytes.len() as f64 / 1e6),
        bytes_per_iter: Some(bytes.len() as u64),
        body: Box::new(move || {
            bvh::parse_bytes(file_name, black_box(bytes))
                .map(|parsed| drop(black_box(parsed)))
                .map_err(|e| e.to_string())
        }),
    }
}

/// Writing `clip` back to text; throughput counts the bytes written.
/// Named `bvh_write_<frames>x<channels>`.
pub fn bvh_write_workload(clip: Clip) -> Workload<'static> {
    let written = bvh::write(&clip).len() as u64;
    Workload {
        name: format!("bvh_write_{}x{}", clip.frame_count(), clip.channel_count()),
        bytes_per_iter: Some(written),
        body: Box::new(move || {
            black_box(bvh::write(black_box(&clip)));
            Ok(())
        }),
    }
}

/// The BVH workloads on one file (the largest the caller has): parse and write.
pub fn bvh_workloads<'a>(
    file_name: &'a str,
    bytes: &'a [u8],
) -> Result<Vec<Workload<'a>>, bvh::BvhError> {
    let clip = bvh::parse_bytes(file_name, bytes)?.clip;
    Ok(vec![
        bvh_parse_workload(file_name, bytes),
        bvh_write_workload(clip),
    ])
}

/// Forward kinematics over every frame of `clip` with one reused pose
/// buffer (`kinematics::pose_into`). Frames per second is
/// `frames / secs_per_iter`. Named `kinematics_pose_into_<frames>x<joints>`.
pub fn kinematics_workload(clip: Clip) -> Workload<'static> {
    let mut pose = crate::motion::kinematics::Pose::with_capacity_for(&clip.skeleton);
    Workload {
        name: format!(
            "kinematics_pose_into_{}x{}",
            clip.frame_count(),
            clip.skeleton.joints.len()
        ),
        bytes_per_iter: None,
        body: Box::new(move || {
            for f in 0..clip.frame_count() {
                crate::motion::kinematics::pose_into(black_box(&clip), f, &mut pose);
                black_box(&pose);
            }
            Ok(())
        }),
    }
}

/// Training the filter's GP stage: `outputs` GPs over `points` training
/// poses of `dims` dimensions, `cycles` SCG cycles each (tolerances 0, so
/// every run does all of them). Named `gp_train_<outputs>x<points>x<dims>_<widths>_<cycles>cyc`.
///
/// The seeded inputs trace one smooth closed loop, like one synthesised
/// gait cycle; the targets are smooth functions of phase plus 1% noise.
pub fn gp_train_workload(
    outputs: usize,
    points: usize,
    dims: usize,
    cycles: usize,
    widths: gp::Widths,
) -> Workload<'static> {
    let (x, t) = gait_like_training_set(points, dims, outputs, 0x5eed);
    let config = gp::MultiGpConfig {
        widths,
        scg: gp::ScgOptions {
            tol_x: 0.0,
            tol_f: 0.0,
            max_cycles: cycles,
            rel_tol_f: 0.0,
        },
        ..gp::MultiGpConfig::default()
    };
    let label = match widths {
        gp::Widths::Ard => "ard",
        gp::Widths::Tied => "tied",
    };
    Workload {
        name: format!("gp_train_{outputs}x{points}x{dims}_{label}_{cycles}cyc"),
        bytes_per_iter: None,
        body: Box::new(move || {
            let mut trainer = gp::MultiGpTrainer::new(x.clone(), t.clone(), config.clone())
                .map_err(|e| e.to_string())?;
            trainer.step(usize::MAX);
            let (model, _) = trainer.finish().map_err(|e| e.to_string())?;
            black_box(model);
            Ok(())
        }),
    }
}

/// Pose features of the whole clip (`Features::from_clip`, +Y up).
/// Named `features_from_clip_<frames>x<joints>`.
pub fn features_workload(clip: Clip) -> Workload<'static> {
    use crate::features::{FeatureOptions, Features};
    Workload {
        name: format!(
            "features_from_clip_{}x{}",
            clip.frame_count(),
            clip.skeleton.joints.len()
        ),
        bytes_per_iter: None,
        body: Box::new(move || {
            Features::from_clip(black_box(&clip), &FeatureOptions::default())
                .map(|f| drop(black_box(f)))
                .map_err(|e| e.to_string())
        }),
    }
}

/// The preview's per-clip work (`render::track::PoseTrack::from_clip`):
/// FK of every frame into flat arrays plus bounds, what `Player.setOutput`
/// does on each α change. Named `preview_track_<frames>x<joints>`; the goal
/// is well under a 16.7 ms display frame at 1,000 frames.
pub fn preview_track_workload(clip: Clip) -> Workload<'static> {
    Workload {
        name: format!(
            "preview_track_{}x{}",
            clip.frame_count(),
            clip.skeleton.joints.len()
        ),
        bytes_per_iter: None,
        body: Box::new(move || {
            black_box(crate::render::track::PoseTrack::from_clip(black_box(&clip)));
            Ok(())
        }),
    }
}

/// The motion workloads on one clip: forward kinematics, pose features and
/// the preview's pose track.
pub fn motion_workloads(clip: &Clip) -> Vec<Workload<'static>> {
    vec![
        kinematics_workload(clip.clone()),
        features_workload(clip.clone()),
        preview_track_workload(clip.clone()),
    ]
}

/// The filter-sized GP workloads: 63 outputs, 35 points, 63 dims, 100 cycles.
pub fn gp_workloads() -> Vec<Workload<'static>> {
    vec![
        gp_train_workload(63, 35, 63, 100, gp::Widths::Ard),
        gp_train_workload(63, 35, 63, 100, gp::Widths::Tied),
    ]
}

fn gait_like_training_set(
    points: usize,
    dims: usize,
    outputs: usize,
    seed: u64,
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let mut rng = crate::motion::rng::SplitMix64::new(seed);
    let mut uniform = move || rng.uniform();
    let tau = std::f64::consts::TAU;
    let phases: Vec<(f64, f64)> = (0..dims.max(outputs))
        .map(|_| (tau * uniform(), tau * uniform()))
        .collect();
    let phase = |i: usize| tau * i as f64 / points as f64;
    let x = nalgebra::DMatrix::from_fn(points, dims, |i, l| {
        let (a, b) = phases[l];
        0.5 * (phase(i) + a).sin_libm() + 0.2 * (2.0 * phase(i) + b).sin_libm()
    });
    let noise: Vec<f64> = (0..points * outputs).map(|_| uniform() - 0.5).collect();
    let t = nalgebra::DMatrix::from_fn(points, outputs, |i, d| {
        let (a, b) = phases[d];
        0.1 * (phase(i) + b).sin_libm()
            + 0.05 * (2.0 * phase(i) + a).cos_libm()
            + 0.002 * noise[i * outputs + d]
    });
    (x, t)
}

/// A clip of exactly `frames` frames, `clip`'s frames repeated in order:
/// the apply workloads' fixed size from any source clip.
pub fn repeat_to_frames(clip: &Clip, frames: usize) -> Clip {
    let channels = clip.channel_count();
    let source = clip.frame_count().max(1);
    let mut out = clip.clone();
    out.values = (0..frames)
        .flat_map(|f| {
            clip.values[(f % source) * channels..][..channels]
                .iter()
                .copied()
        })
        .collect();
    out
}

/// Frames the apply workloads filter per call.
pub const APPLY_FRAMES: usize = 1000;

/// The style filter's workloads (method.md §1-§2, §6): training on
/// `training` (typically the four walks normal 001/002 and old 001/002)
/// timed per stage, then applying the trained filter to `apply_to`
/// repeated to [`APPLY_FRAMES`] frames, split as the UI uses it: `prepare`
/// (features and GP deltas, once per clip) and `output` (a new α).
///
/// - `filter_learn_phase_<n>clips`: `Learner::new` plus phase matching;
/// - `filter_learn_full_<n>clips`: the whole training (the regression
///   stage's cost is full minus phase);
/// - `filter_prepare_<frames>f`, `filter_output_<frames>f`;
/// - `filter_alpha_<frames>f`: what one α slider move computes on both
///   threads, buffers reused as the Worker and the Player keep them: the
///   output's channels ([`crate::filter::Applied::output_into`]), their f32
///   copy (what crosses to the page), and the preview track's forward
///   kinematics ([`crate::render::track::PoseTrack::refill`]).
///
/// The filter for the apply workloads is trained here, untimed.
pub fn filter_workloads(
    training: Vec<TrainingClip>,
    preset: Preset,
    apply_to: &Clip,
) -> Result<Vec<Workload<'static>>, Error> {
    let mut learner = Learner::new(&training, LearnParams::preset(preset))?;
    learner.run()?;
    let filter = learner.finish()?;
    let predictor = FilterPredictor::new(&filter)?;
    let input = repeat_to_frames(apply_to, APPLY_FRAMES);
    let applied = predictor.prepare(&input)?;
    let clips = training.len();
    let phase_clips = training.clone();
    let full_clips = training;
    let options = ApplyOptions {
        alpha: 0.7,
        speed: SpeedMode::Keep,
        ..Default::default()
    };
    let alpha = alpha_workload(applied.clone(), input.clone(), options);
    Ok(vec![
        Workload {
            name: format!("filter_learn_phase_{clips}clips"),
            bytes_per_iter: None,
            body: Box::new(move || {
                let mut learner =
                    Learner::new(black_box(&phase_clips), LearnParams::preset(preset))
                        .map_err(|e| e.to_string())?;
                while learner.progress().stage == LearnStage::PhaseMatching {
                    learner.step(usize::MAX).map_err(|e| e.to_string())?;
                }
                black_box(learner.mean_motions());
                Ok(())
            }),
        },
        Workload {
            name: format!("filter_learn_full_{clips}clips"),
            bytes_per_iter: None,
            body: Box::new(move || {
                let mut learner = Learner::new(black_box(&full_clips), LearnParams::preset(preset))
                    .map_err(|e| e.to_string())?;
                learner.run().map_err(|e| e.to_string())?;
                black_box(learner.finish().map_err(|e| e.to_string())?);
                Ok(())
            }),
        },
        Workload {
            name: format!("filter_prepare_{APPLY_FRAMES}f"),
            bytes_per_iter: None,
            body: Box::new(move || {
                black_box(
                    predictor
                        .prepare(black_box(&input))
                        .map_err(|e| e.to_string())?,
                );
                Ok(())
            }),
        },
        alpha,
        Workload {
            name: format!("filter_output_{APPLY_FRAMES}f"),
            bytes_per_iter: None,
            body: Box::new(move || {
                black_box(
                    applied
                        .output(black_box(&options))
                        .map_err(|e| e.to_string())?,
                );
                Ok(())
            }),
        },
    ])
}

/// `filter_alpha_<frames>f` (see [`filter_workloads`]): each call moves α
/// a little, as the slider does.
fn alpha_workload(
    applied: crate::filter::Applied,
    input: Clip,
    options: ApplyOptions,
) -> Workload<'static> {
    let mut values = Vec::new();
    let mut frames_f32: Vec<f32> = Vec::new();
    let mut shown = Clip {
        values: Vec::new(),
        ..input
    };
    let mut pose = crate::motion::kinematics::Pose::with_capacity_for(&shown.skeleton);
    let mut track = crate::render::track::PoseTrack::from_clip(&shown);
    let mut step = 0_u32;
    Workload {
        name: format!("filter_alpha_{APPLY_FRAMES}f"),
        bytes_per_iter: None,
        body: Box::new(move || {
            step = (step + 1) % 20;
            let options = ApplyOptions {
                alpha: options.alpha + 0.01 * f64::from(step),
                ..options
            };
            shown.frame_time_secs = applied
                .output_into(black_box(&options), &mut values)
                .map_err(|e| e.to_string())?;
            crate::motion::frames_f32_into(&values, &mut frames_f32);
            shown.values.clear();
            shown
                .values
                .extend(frames_f32.iter().map(|&v| f64::from(v)));
            track.refill(&shown, &mut pose);
            black_box(&track);
            Ok(())
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_one_doubles_batches_until_min_secs_on_a_fake_clock() {
        // Each call advances the fake clock by 0.1 s: 1 + 2 + 4 + 8 = 15 calls
        // take 1.5 s, the first total at or past 1 s.
        let clock = std::cell::Cell::new(0.0);
        let mut workload = Workload {
            name: "tick".into(),
            bytes_per_iter: Some(1_000_000),
            body: Box::new(|| {
                clock.set(clock.get() + 0.1);
                Ok(())
            }),
        };
        let mut now = || clock.get();
        let r = run_one(&mut workload, &BenchConfig::default(), &mut now);
        assert_eq!(r.iterations, 15);
        assert!((r.secs_per_iter - 0.1).abs() < 1e-12);
        assert!((r.throughput_mb_per_s.unwrap() - 10.0).abs() < 1e-9);
    }

    #[test]
    fn a_failing_workload_reports_its_error_untimed() {
        let mut workload = Workload {
            name: "bad".into(),
            bytes_per_iter: None,
            body: Box::new(|| Err("broken".into())),
        };
        let r = run_one(&mut workload, &BenchConfig::default(), &mut || 0.0);
        assert_eq!((r.iterations, r.error.as_deref()), (0, Some("broken")));
    }

    #[test]
    fn repeat_to_frames_cycles_the_source_frames() {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n1\n2\n3\n";
        let clip = bvh::parse_bytes("a.bvh", text.as_bytes()).unwrap().clip;
        let long = repeat_to_frames(&clip, 7);
        assert_eq!(long.values, vec![1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 1.0]);
        assert_eq!(long.frame_time_secs, clip.frame_time_secs);
    }

    #[test]
    fn bvh_workloads_name_their_sizes_and_run() {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n5\n";
        let mut workloads = bvh_workloads("a.bvh", text.as_bytes()).unwrap();
        assert_eq!(workloads[0].name, "bvh_parse_0.00MB");
        assert_eq!(workloads[1].name, "bvh_write_1x1");
        let config = BenchConfig {
            min_secs: 0.0,
            max_iterations: 3,
        };
        let t = std::cell::Cell::new(0.0);
        let mut now = || {
            t.set(t.get() + 1.0);
            t.get()
        };
        for w in &mut workloads {
            let r = run_one(w, &config, &mut now);
            assert_eq!((r.iterations, r.error), (1, None));
        }
    }

    #[test]
    fn motion_workloads_name_their_sizes_and_run() {
        let text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n5\n6\n";
        let clip = bvh::parse("a.bvh", text).unwrap().clip;
        let mut workloads = motion_workloads(&clip);
        assert_eq!(workloads[0].name, "kinematics_pose_into_2x1");
        assert_eq!(workloads[1].name, "features_from_clip_2x1");
        let config = BenchConfig {
            min_secs: 0.0,
            max_iterations: 1,
        };
        for w in &mut workloads {
            let r = run_one(w, &config, &mut || 0.0);
            assert_eq!((r.iterations, r.error), (1, None));
        }
    }

    #[test]
    fn gp_workload_names_its_size_and_trains() {
        let mut w = gp_train_workload(2, 8, 3, 5, gp::Widths::Tied);
        assert_eq!(w.name, "gp_train_2x8x3_tied_5cyc");
        let config = BenchConfig {
            min_secs: 0.0,
            max_iterations: 1,
        };
        let r = run_one(&mut w, &config, &mut || 0.0);
        assert_eq!((r.iterations, r.error), (1, None));
    }
}
