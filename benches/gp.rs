//! `cargo bench --bench gp`: training the filter's GP stage (63 output GPs,
//! 35 points x 63 dims, 100 SCG cycles each; ARD and tied widths) through
//! the same workloads as `stylefilter::app::bench`, timed with `Instant`.
//! Seeded synthetic data: nothing is read from disk.

use std::time::Instant;
use stylefilter::app::bench::{self, BenchConfig};

fn main() {
    let mut workloads = bench::gp_workloads();
    let config = BenchConfig {
        min_secs: 3.0,
        ..BenchConfig::default()
    };
    let start = Instant::now();
    let mut now = || start.elapsed().as_secs_f64();
    for w in &mut workloads {
        let r = bench::run_one(w, &config, &mut now);
        assert!(r.error.is_none(), "{}: {:?}", r.name, r.error);
        println!(
            "{:<36} {:>4} iters  {:>9.3} ms/iter",
            r.name,
            r.iterations,
            r.secs_per_iter * 1e3
        );
    }
}
