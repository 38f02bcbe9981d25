//! `stylefilter bench`: the core's workloads timed with `Instant`.

use anyhow::Context as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use stylefilter::app::bench::{self, BenchConfig, BenchResult};
use stylefilter::app::bench_suite;
use stylefilter::app::dataset::BENCH_WALKS;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Folder searched (recursively) for the largest `.bvh` file.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"))]
    data: PathBuf,
    /// Minimum timed seconds per workload.
    #[arg(long, default_value_t = 1.0)]
    min_secs: f64,
    /// Time each workload as N separate calls, the first cold (no untimed
    /// warm-up), and report the fastest (N defaults to 1, the cold call
    /// alone): quick CI runs;
    /// the browser bench page's `cold=N`.
    #[arg(long, value_name = "N", num_args = 0..=1, default_missing_value = "1")]
    cold: Option<u32>,
}

pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let largest = largest_bvh(&args.data)?
        .with_context(|| format!("no .bvh file under {}", args.data.display()))?;
    let bytes =
        std::fs::read(&largest).with_context(|| format!("reading {}", largest.display()))?;
    let name = largest.display().to_string();
    // The same suite the browser bench page runs (src/app/bench_suite.rs).
    let mut workloads = bench_suite::motion_suite(name.clone(), bytes.clone())?;
    match filter_workloads(&args.data)? {
        Some(filter) => workloads.extend(filter),
        None => eprintln!(
            "note: walk clips {BENCH_WALKS:?} not found under {}; filter workloads skipped",
            args.data.display()
        ),
    }
    let config = BenchConfig {
        min_secs: args.min_secs,
        ..BenchConfig::default()
    };
    let start = Instant::now();
    let mut now = || start.elapsed().as_secs_f64();
    let results: Vec<BenchResult> = workloads
        .iter_mut()
        .map(|w| bench_suite::time_workload(w, &config, args.cold, &mut now))
        .collect();
    if args.json {
        let report = serde_json::json!({ "input": name, "results": results });
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("input: {name} ({} bytes)", bytes.len());
        println!(
            "{:<28} {:>10} {:>14} {:>10}",
            "workload", "iters", "ms/iter", "MB/s"
        );
        for r in &results {
            match &r.error {
                Some(e) => println!("{:<28} failed: {e}", r.name),
                None => println!(
                    "{:<28} {:>10} {:>14.3} {:>10}",
                    r.name,
                    r.iterations,
                    r.secs_per_iter * 1e3,
                    r.throughput_mb_per_s
                        .map_or("-".into(), |t| format!("{t:.1}"))
                ),
            }
        }
    }
    anyhow::ensure!(
        results.iter().all(|r| r.error.is_none()),
        "a workload failed"
    );
    Ok(())
}

/// The filter workloads (paper preset) on [`BENCH_WALKS`] found under
/// `dir`, applied to the first of them; None when a walk is missing.
fn filter_workloads(dir: &Path) -> anyhow::Result<Option<Vec<bench::Workload<'static>>>> {
    let mut walks = Vec::new();
    for name in BENCH_WALKS {
        let Some(path) = find_file(dir, name)? else {
            return Ok(None);
        };
        walks.push(crate::learning::read_clip(&path)?);
    }
    eprintln!("training the filter for the apply workloads...");
    Ok(Some(bench_suite::filter_suite(walks)?))
}

/// The first file named `name` under `dir` (recursively).
fn find_file(dir: &Path, name: &str) -> anyhow::Result<Option<PathBuf>> {
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).with_context(|| format!("listing {}", d.display()))? {
            let path = entry?.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.file_name().is_some_and(|n| n == name) {
                return Ok(Some(path));
            }
        }
    }
    Ok(None)
}

/// The largest `.bvh` under `dir`; ties go to the lexically first path.
pub fn largest_bvh(dir: &Path) -> anyhow::Result<Option<PathBuf>> {
    let mut best: Option<(u64, PathBuf)> = None;
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).with_context(|| format!("listing {}", d.display()))? {
            let path = entry?.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                let size = std::fs::metadata(&path)?.len();
                let better = best
                    .as_ref()
                    .is_none_or(|(s, p)| size > *s || (size == *s && path < *p));
                if better {
                    best = Some((size, path));
                }
            }
        }
    }
    Ok(best.map(|(_, p)| p))
}
