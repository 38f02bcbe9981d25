//! The one benchmark suite both doors run, so wasm/native ratios compare
//! the same work: `stylefilter bench` (native, `Instant`) and the browser
//! bench page (`www/bench.js` in a Worker, `performance.now()`) build their
//! workloads here from the same inputs, then time them with
//! [`crate::app::bench::run_one`].
//!
//! Inputs: the largest BVH file (parse, write), its clip (forward
//! kinematics, features), and the four walks of [`crate::app::dataset::BENCH_WALKS`]
//! (training one filter per stage, applying it to 1,000 frames). Every
//! workload owns its inputs (`'static`), so a wasm object can hold them
//! between messages.

use crate::app::bench::{self, BenchConfig, BenchResult, Workload};
use crate::filter::roles::Role;
use crate::filter::{LearnParams, Preset, TrainingClip};
use crate::motion::bvh;
use crate::motion::Clip;
use crate::Error;
use std::hint::black_box;

/// The attribute the suite's filter learns: the walks are normal and old.
pub const SUITE_ATTRIBUTE: &str = "elderish";

/// Parsing `bytes` with the workload owning them; the same name and
/// throughput as [`bench::bvh_parse_workload`].
pub fn owned_bvh_parse_workload(file_name: String, bytes: Vec<u8>) -> Workload<'static> {
    Workload {
        name: format!("bvh_parse_{:.2}MB", bytes.len() as f64 / 1e6),
        bytes_per_iter: Some(bytes.len() as u64),
        body: Box::new(move || {
            bvh::parse_bytes(&file_name, black_box(&bytes))
                .map(|parsed| drop(black_box(parsed)))
                .map_err(|e| e.to_string())
        }),
    }
}

/// The four walks as training clips: the first two neutral, the last two
/// styled [`SUITE_ATTRIBUTE`], all content `walk` (the order of
/// [`crate::app::dataset::BENCH_WALKS`]).
pub fn walk_training_clips(walks: Vec<Clip>) -> Result<Vec<TrainingClip>, Error> {
    if walks.len() != 4 {
        return Err(Error::Param {
            name: "walks",
            reason: format!(
                "the bench suite trains on 4 walks (2 neutral, 2 styled), got {}",
                walks.len()
            ),
        });
    }
    Ok(walks
        .into_iter()
        .enumerate()
        .map(|(i, clip)| TrainingClip {
            clip,
            content: "walk".into(),
            role: if i < 2 {
                Role::Neutral
            } else {
                Role::Styled {
                    attribute: SUITE_ATTRIBUTE.into(),
                }
            },
        })
        .collect())
}

/// Parse, write, kinematics and features on the largest file (`largest_*`).
pub fn motion_suite(
    largest_name: String,
    largest_bytes: Vec<u8>,
) -> Result<Vec<Workload<'static>>, Error> {
    let clip = bvh::parse_bytes(&largest_name, &largest_bytes)?.clip;
    let mut workloads = vec![
        owned_bvh_parse_workload(largest_name, largest_bytes),
        bench::bvh_write_workload(clip.clone()),
    ];
    workloads.extend(bench::motion_workloads(&clip));
    Ok(workloads)
}

/// Training a filter (paper preset) on the four walks, per stage, and
/// applying it to the first walk repeated to 1,000 frames: see
/// [`bench::filter_workloads`]. Trains once, untimed, to build the apply
/// workloads, so this call itself takes one training's time.
pub fn filter_suite(walks: Vec<Clip>) -> Result<Vec<Workload<'static>>, Error> {
    let training = walk_training_clips(walks)?;
    let apply_to = training[0].clip.clone();
    let mut workloads = bench::filter_workloads(training.clone(), Preset::Paper, &apply_to)?;
    // The default preset and the one it replaced as the page's default,
    // trained in full on the same walks: their ratio is the speed figure.
    for preset in [Preset::Carry, Preset::Unified] {
        let clips = training.clone();
        workloads.push(Workload {
            name: format!("filter_learn_{}_{}clips", preset.name(), clips.len()),
            bytes_per_iter: None,
            body: Box::new(move || {
                let filter =
                    crate::app::experiment::train(black_box(&clips), LearnParams::preset(preset))
                        .map_err(|e| e.to_string())?;
                black_box(filter);
                Ok(())
            }),
        });
    }
    Ok(workloads)
}

/// Times `workload` as [`bench::run_one`] does, or, with `cold_calls:
/// Some(n)`, as `n` separately timed calls with no untimed warm-up run
/// (the first call is cold; the later ones are warmed by it), reporting the
/// fastest (and the slowest in `slowest_secs`): the quick mode CI uses,
/// where each training workload takes about a second per call. The fastest
/// of a few calls is the figure a shared, noisy machine disturbs least;
/// with `n = 1` it is the first, cold call. A failing call is reported in
/// `error`, untimed.
pub fn time_workload(
    workload: &mut Workload<'_>,
    config: &BenchConfig,
    cold_calls: Option<u32>,
    now_secs: &mut dyn FnMut() -> f64,
) -> BenchResult {
    let Some(calls) = cold_calls else {
        return bench::run_one(workload, config, now_secs);
    };
    let mut fastest = f64::INFINITY;
    let mut slowest = 0.0_f64;
    let mut error = None;
    let mut timed = 0_u64;
    for _ in 0..calls.max(1) {
        let start = now_secs();
        let outcome = (workload.body)();
        let secs = now_secs() - start;
        if let Err(e) = outcome {
            error = Some(e);
            break;
        }
        timed += 1;
        fastest = fastest.min(secs);
        slowest = slowest.max(secs);
    }
    let ok = error.is_none();
    BenchResult {
        name: workload.name.clone(),
        iterations: if ok { timed } else { 0 },
        secs_per_iter: if ok { fastest } else { f64::NAN },
        throughput_mb_per_s: workload
            .bytes_per_iter
            .filter(|_| ok && fastest > 0.0)
            .map(|b| b as f64 / 1e6 / fastest),
        error,
        slowest_secs: (ok && timed > 1).then_some(slowest),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::bench::{run_one, BenchConfig};

    const TINY: &str = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n5 0 0\n6 0 0\n";

    #[test]
    fn motion_suite_names_match_the_borrowing_workloads_and_run() {
        let mut owned = motion_suite("a.bvh".into(), TINY.as_bytes().to_vec()).unwrap();
        let borrowed = bench::bvh_workloads("a.bvh", TINY.as_bytes()).unwrap();
        let names: Vec<&str> = owned.iter().map(|w| w.name.as_str()).collect();
        assert_eq!(
            names,
            [
                borrowed[0].name.as_str(),
                borrowed[1].name.as_str(),
                "kinematics_pose_into_2x1",
                "features_from_clip_2x1",
                "preview_track_2x1"
            ]
        );
        assert_eq!(owned[0].bytes_per_iter, Some(TINY.len() as u64));
        let config = BenchConfig {
            min_secs: 0.0,
            max_iterations: 1,
        };
        for w in &mut owned {
            let r = run_one(w, &config, &mut || 0.0);
            assert_eq!((r.iterations, r.error), (1, None), "{}", r.name);
        }
    }

    #[test]
    fn cold_timing_calls_once_without_warm_up() {
        let calls = std::cell::Cell::new(0);
        let clock = std::cell::Cell::new(0.0);
        let mut workload = Workload {
            name: "tick".into(),
            bytes_per_iter: Some(2_000_000),
            body: Box::new(|| {
                calls.set(calls.get() + 1);
                clock.set(clock.get() + 0.5);
                Ok(())
            }),
        };
        let r = time_workload(&mut workload, &BenchConfig::default(), Some(1), &mut || {
            clock.get()
        });
        assert_eq!((calls.get(), r.iterations), (1, 1));
        assert!((r.secs_per_iter - 0.5).abs() < 1e-12);
        assert!((r.throughput_mb_per_s.unwrap() - 4.0).abs() < 1e-9);
        assert_eq!(r.slowest_secs, None);
        let mut failing = Workload {
            name: "bad".into(),
            bytes_per_iter: None,
            body: Box::new(|| Err("broken".into())),
        };
        let r = time_workload(&mut failing, &BenchConfig::default(), Some(3), &mut || 0.0);
        assert_eq!((r.iterations, r.error.as_deref()), (0, Some("broken")));
    }

    #[test]
    fn several_cold_calls_report_the_fastest_and_the_slowest() {
        // Calls take 0.5, 0.3 and 0.4 s on the fake clock.
        let durations = [0.5, 0.3, 0.4];
        let calls = std::cell::Cell::new(0);
        let clock = std::cell::Cell::new(0.0);
        let mut workload = Workload {
            name: "varying".into(),
            bytes_per_iter: Some(3_000_000),
            body: Box::new(|| {
                clock.set(clock.get() + durations[calls.get()]);
                calls.set(calls.get() + 1);
                Ok(())
            }),
        };
        let r = time_workload(&mut workload, &BenchConfig::default(), Some(3), &mut || {
            clock.get()
        });
        assert_eq!((calls.get(), r.iterations), (3, 3));
        assert!((r.secs_per_iter - 0.3).abs() < 1e-12, "{}", r.secs_per_iter);
        assert!((r.slowest_secs.unwrap() - 0.5).abs() < 1e-12);
        assert!((r.throughput_mb_per_s.unwrap() - 10.0).abs() < 1e-9);
    }

    #[test]
    fn a_broken_largest_file_is_an_error_not_a_panic() {
        let err = motion_suite("bad.bvh".into(), b"HIERARCHY\nROOT".to_vec())
            .err()
            .expect("a truncated file must fail");
        assert!(err.to_string().contains("bad.bvh"), "{err}");
    }

    #[test]
    fn walk_training_clips_wants_four_walks_two_neutral_two_styled() {
        let clip = bvh::parse("a.bvh", TINY).unwrap().clip;
        assert!(walk_training_clips(vec![clip.clone(); 3]).is_err());
        let clips = walk_training_clips(vec![clip; 4]).unwrap();
        let roles: Vec<bool> = clips.iter().map(|c| c.role == Role::Neutral).collect();
        assert_eq!(roles, [true, true, false, false]);
        assert!(clips.iter().all(|c| c.content == "walk"));
    }
}
