//! `stylefilter bench`: the core's workloads timed with `Instant`.

use anyhow::Context as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use stylefilter::bench::{self, BenchConfig, BenchResult};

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
}

pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let largest = largest_bvh(&args.data)?
        .with_context(|| format!("no .bvh file under {}", args.data.display()))?;
    let bytes =
        std::fs::read(&largest).with_context(|| format!("reading {}", largest.display()))?;
    let name = largest.display().to_string();
    let mut workloads = bench::bvh_workloads(&name, &bytes)?;
    let config = BenchConfig {
        min_secs: args.min_secs,
        ..BenchConfig::default()
    };
    let start = Instant::now();
    let mut now = || start.elapsed().as_secs_f64();
    let results: Vec<BenchResult> = workloads
        .iter_mut()
        .map(|w| bench::run_one(w, &config, &mut now))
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
