//! Runs one filter workload a fixed number of times, for profilers whose
//! counts must not depend on the clock (`valgrind --tool=callgrind`,
//! `perf record`), unlike `cargo bench`, which runs for a time:
//!
//! ```text
//! cargo run --release --example filter_profile -- WHAT COUNT [paper|unified] [FILTER.stf]
//! ```
//!
//! With `FILTER.stf`, `prepare` and `output` read the filter from it if it
//! exists (else train and write it), so a profiler need not run training.
//!
//! `WHAT` is `phase` (phase matching of the four walks normal 001/002,
//! old 001/002), `learn` (the whole training), `prepare` or `output`
//! (applying the trained filter to 1,000 frames of walk_normal_001).

use std::path::PathBuf;
use stylefilter::app::bench::{repeat_to_frames, APPLY_FRAMES};
use stylefilter::app::bench_suite::walk_training_clips;
use stylefilter::app::dataset::BENCH_WALKS;
use stylefilter::filter::{
    ApplyOptions, FilterPredictor, LearnParams, LearnStage, Learner, Preset, SpeedMode, StyleFilter,
};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map_or("output", String::as_str);
    let count: usize = args.get(1).and_then(|c| c.parse().ok()).unwrap_or(1);
    let preset = args
        .get(2)
        .and_then(|p| Preset::from_name(p))
        .unwrap_or(Preset::Paper);
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data"
    ));
    let walks: Vec<_> = BENCH_WALKS
        .iter()
        .map(|name| {
            let bytes = std::fs::read(data.join(name)).expect("dataset walk");
            stylefilter::motion::bvh::parse_bytes(name, &bytes)
                .expect("parses")
                .clip
        })
        .collect();
    let clips = walk_training_clips(walks).expect("four walks");
    let params = LearnParams::preset(preset);
    match what {
        "phase" | "learn" => {
            for _ in 0..count {
                let mut learner = Learner::new(&clips, params.clone()).expect("learner");
                if what == "phase" {
                    while learner.progress().stage == LearnStage::PhaseMatching {
                        learner.step(usize::MAX).expect("steps");
                    }
                } else {
                    learner.run().expect("trains");
                    std::hint::black_box(learner.finish().expect("finishes"));
                }
            }
        }
        "prepare" | "output" => {
            let saved = args.get(3).map(PathBuf::from);
            let filter: StyleFilter = match saved.as_ref().filter(|p| p.is_file()) {
                Some(path) => {
                    serde_json::from_slice(&std::fs::read(path).expect("reads")).expect("filter")
                }
                None => {
                    let mut learner = Learner::new(&clips, params).expect("learner");
                    learner.run().expect("trains");
                    let filter = learner.finish().expect("finishes");
                    if let Some(path) = &saved {
                        std::fs::write(path, serde_json::to_vec(&filter).expect("json"))
                            .expect("writes");
                    }
                    filter
                }
            };
            let predictor = FilterPredictor::new(&filter).expect("predictor");
            let input = repeat_to_frames(&clips[0].clip, APPLY_FRAMES);
            let applied = predictor.prepare(&input).expect("prepares");
            let options = ApplyOptions {
                alpha: 0.7,
                speed: SpeedMode::Keep,
                ..Default::default()
            };
            for _ in 0..count {
                if what == "prepare" {
                    std::hint::black_box(predictor.prepare(&input).expect("prepares"));
                } else {
                    std::hint::black_box(applied.output(&options).expect("outputs"));
                }
            }
        }
        other => panic!("unknown workload {other}: phase, learn, prepare or output"),
    }
}
