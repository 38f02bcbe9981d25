//! `cargo bench --bench bvh`: parse and write throughput on the largest
//! shared BVH file, through the same workloads as `stylefilter bench` and
//! the browser bench page (`stylefilter::app::bench`), timed with `Instant`.

use std::path::PathBuf;
use std::time::Instant;
use stylefilter::app::bench;

fn main() {
    let data = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    let Some(largest) = largest_bvh(&data) else {
        if std::env::var_os("CI").is_some() {
            panic!("no .bvh files under {}", data.display());
        }
        eprintln!(
            "note: no .bvh files under {}; nothing to bench",
            data.display()
        );
        return;
    };
    let bytes = std::fs::read(&largest).expect("read the largest file");
    let name = largest.file_name().unwrap().to_string_lossy().into_owned();
    let mut workloads = bench::bvh_workloads(&name, &bytes).expect("the largest file parses");
    let start = Instant::now();
    let results = bench::run(&mut workloads, &mut || start.elapsed().as_secs_f64());
    println!("input: {name} ({} bytes)", bytes.len());
    for r in results {
        assert!(r.error.is_none(), "{}: {:?}", r.name, r.error);
        let mbps = r
            .throughput_mb_per_s
            .map_or(String::new(), |t| format!("  {t:.1} MB/s"));
        println!(
            "{:<24} {:>6} iters  {:>9.3} ms/iter{mbps}",
            r.name,
            r.iterations,
            r.secs_per_iter * 1e3
        );
    }
}

fn largest_bvh(dir: &std::path::Path) -> Option<PathBuf> {
    let mut best: Option<(u64, PathBuf)> = None;
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).ok()?.flatten() {
            let path = entry.path();
            if path.is_dir() {
                dirs.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                let size = entry.metadata().map_or(0, |m| m.len());
                if best
                    .as_ref()
                    .is_none_or(|(s, p)| size > *s || (size == *s && path < *p))
                {
                    best = Some((size, path));
                }
            }
        }
    }
    best.map(|(_, p)| p)
}
