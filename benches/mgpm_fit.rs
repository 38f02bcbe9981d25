//! Seeded timing of the MGPM fit and synthesis on walk-sized synthetic
//! data: 4 clips (2 neutral, 2 attribute) of 31-195 frames, D = 63. Run:
//! `cargo bench --bench mgpm_fit`. Prints the wall time per stage.

use nalgebra::DMatrix;
use std::f64::consts::PI;
use std::time::Instant;
use stylefilter::align::mgpm::{synthesize, MgpmFitter, MgpmObjective, MgpmOptions, Priors};

struct Lcg(stylefilter::motion::rng::SplitMix64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0.symmetric()
    }
}

/// A walk-like clip: per-joint phases and amplitudes shared by everyone, a
/// second harmonic, a style offset and amplitude change for the attribute.
fn clip(
    frames: usize,
    period: f64,
    phase0: f64,
    attribute: bool,
    dims: usize,
    seed: u64,
) -> DMatrix<f64> {
    let mut rng = Lcg(stylefilter::motion::rng::SplitMix64::new(seed));
    DMatrix::from_fn(frames, dims, |t, d| {
        let phi = phase0 + 2.0 * PI * t as f64 / period;
        let amp = 0.3 + 0.2 * ((d * 7) % 5) as f64 / 5.0;
        let lag = 0.37 * d as f64;
        let style = if attribute {
            0.15 * ((d % 3) as f64 - 1.0)
        } else {
            0.0
        };
        let gain = if attribute { 0.7 } else { 1.0 };
        style + gain * amp * (phi + lag).sin() + 0.1 * (2.0 * phi + lag).cos() + 0.01 * rng.next()
    })
}

fn main() {
    let dims = 63;
    let specs = [
        (195, 32.0, 0.0, false),
        (31, 31.0, 1.0, false),
        (146, 37.0, 2.0, true),
        (285, 36.0, -1.0, true),
    ];
    let motions: Vec<DMatrix<f64>> = specs
        .iter()
        .enumerate()
        .map(|(i, &(frames, period, phase0, attr))| {
            clip(frames, period, phase0, attr, dims, i as u64 + 1)
        })
        .collect();
    let groups = [0, 0, 1, 1];
    for (label, options) in [
        ("default", MgpmOptions::default()),
        (
            "restarts2",
            MgpmOptions {
                restarts: 2,
                ..MgpmOptions::default()
            },
        ),
    ] {
        let start = Instant::now();
        let mut fitter = MgpmFitter::new(&motions, &groups, options).unwrap();
        if label == "default" {
            let mut objective = MgpmObjective::new(
                fitter.data().clone(),
                fitter.layout().style_dim,
                Priors::default(),
            );
            let mut params = fitter.initial_params().to_vec();
            let mut grad = vec![0.0; params.len()];
            let reps = 40;
            let t = Instant::now();
            for r in 0..reps {
                params[0] = 1.0 + 1e-9 * r as f64;
                objective.value(&params);
            }
            let value_ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
            let t = Instant::now();
            for r in 0..reps {
                params[0] = 1.0 + 1e-9 * r as f64;
                objective.gradient(&params, &mut grad);
            }
            let grad_ms = t.elapsed().as_secs_f64() * 1e3 / reps as f64;
            println!(
                "mgpm_eval_rows{}_d63: value {value_ms:.3} ms, value+gradient {grad_ms:.3} ms",
                fitter.data().rows()
            );
        }
        let init = start.elapsed();
        let progress = fitter.run();
        let fitted = start.elapsed();
        let model = fitter.model().unwrap();
        let means = synthesize(&model, 0, 1).unwrap();
        let total = start.elapsed();
        println!(
            "mgpm_fit_4clips_657frames_d63 [{label}]: rows {} (stride {}), init {:.1} ms, fit {:.1} ms, total {:.1} ms; L = {:.3}, restart {}",
            model.data.rows(),
            model.data.stride,
            init.as_secs_f64() * 1e3,
            (fitted - init).as_secs_f64() * 1e3,
            total.as_secs_f64() * 1e3,
            progress.best_objective,
            progress.restart
        );
        for (m, spec) in specs.iter().enumerate() {
            println!(
                "  motion {m}: cycle est {:.2} true {:.1}; fitted 2π/Δθ {:.2}",
                fitter.cycle_lengths_frames()[m],
                spec.1,
                2.0 * PI / model.dtheta_rad(m)
            );
        }
        println!(
            "  T_syn {}, step ratio {:.4} (true {:.4})",
            means.phase_rad.len(),
            means.step_ratio,
            (32.0 + 31.0) / 2.0 / ((37.0 + 36.0) / 2.0)
        );
    }
}
