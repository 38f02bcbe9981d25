//! `cargo bench --bench filter`: training one style filter (paper preset)
//! from the four walks normal 001/002 and old 001/002, per stage, and
//! applying it to 1,000 frames (`prepare`: features and GP deltas;
//! `output`: a new α), through the same workloads as `stylefilter bench`
//! (`stylefilter::app::bench::filter_workloads`), timed with `Instant`.
//! Goals: training under 1 s, applying 1,000 frames under 2 ms (native).

use std::path::PathBuf;
use std::time::Instant;
use stylefilter::app::bench;
use stylefilter::app::bench_suite::walk_training_clips;
use stylefilter::app::dataset::BENCH_WALKS;
use stylefilter::filter::Preset;

fn main() {
    let data = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data"
    ));
    if !data.is_dir() {
        if std::env::var_os("CI").is_some() {
            panic!("shared data missing: {}", data.display());
        }
        eprintln!("note: {} missing; nothing to bench", data.display());
        return;
    }
    let walks: Vec<_> = BENCH_WALKS
        .iter()
        .map(|name| {
            let path = data.join(name);
            let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            stylefilter::motion::bvh::parse_bytes(name, &bytes)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .clip
        })
        .collect();
    let clips = walk_training_clips(walks).expect("four walks");
    let apply_to = clips[0].clip.clone();
    let mut workloads =
        bench::filter_workloads(clips, Preset::Paper, &apply_to).expect("the filter trains");
    let start = Instant::now();
    let results = bench::run(&mut workloads, &mut || start.elapsed().as_secs_f64());
    for r in &results {
        assert!(r.error.is_none(), "{}: {:?}", r.name, r.error);
        println!(
            "{:<28} {:>6} iters  {:>11.3} ms/iter",
            r.name,
            r.iterations,
            r.secs_per_iter * 1e3
        );
    }
    let secs = |prefix: &str| {
        results
            .iter()
            .find(|r| r.name.starts_with(prefix))
            .map_or(f64::NAN, |r| r.secs_per_iter)
    };
    println!(
        "regression stage (full - phase): {:.3} ms",
        (secs("filter_learn_full") - secs("filter_learn_phase")) * 1e3
    );
}
