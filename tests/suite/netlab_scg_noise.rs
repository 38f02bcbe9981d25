//! Why `tests/netlab_gp.rs` holds SCG's first 20 cycles to 1e-8 (f) and
//! 1e-6 (point) rather than method.md's suggested 1e-9: the trajectory is
//! as sensitive to one ulp of gradient rounding as our port is far from
//! NETLAB's. Each case is run again with every gradient component moved by
//! a pseudo-random −1, 0 or +1 ulp at every evaluation (what any other
//! summation order does), and compared with the unmoved run over the same
//! 20 cycles. If these moves stayed below 1e-9, the 1e-9 goal would be a
//! matter of our arithmetic and this test would fail, pointing back at it.
//!
//! Measured (worst of 8 seeds): case A f 5.8e-9, point 2.3e-8; case B
//! f 5.5e-9, point 3.3e-9; case C f 1.3e-9, point 3.6e-8. Our port against
//! NETLAB over the same cycles: A f 5.0e-9, point 9.7e-8; B 3.6e-9, 2.2e-9;
//! C 1.2e-9, 3.7e-8.

use crate::netlab_fixtures;

use netlab_fixtures::*;
use stylefilter::gp::{Objective, Scg};
use stylefilter::motion::rng::SplitMix64;

/// An objective whose gradients are moved by −`ulps`, 0 or +`ulps` ulps.
struct UlpNoise<O: Objective> {
    inner: O,
    ulps: u64,
    seed: u64,
    calls: u64,
}

impl<O: Objective> Objective for UlpNoise<O> {
    fn value(&mut self, x: &[f64]) -> f64 {
        self.inner.value(x)
    }

    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) {
        self.inner.gradient(x, grad);
        self.calls += 1;
        for (i, g) in grad.iter_mut().enumerate() {
            // One draw seeded by (seed, call, component): reproducible noise.
            let h = SplitMix64::new(self.seed ^ (self.calls << 20) ^ i as u64).next_u64();
            for _ in 0..self.ulps {
                *g = match h % 3 {
                    0 => ulp_step(*g, false),
                    1 => *g,
                    _ => ulp_step(*g, true),
                };
            }
        }
    }
}

/// The neighbouring float of a finite `g` towards +inf (`up`) or -inf
/// (f64::next_up is newer than this crate's MSRV); a zero moves to the
/// smallest subnormal, never to a NaN.
fn ulp_step(g: f64, up: bool) -> f64 {
    if g == 0.0 {
        let tiny = f64::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let away_from_zero = (g > 0.0) == up;
    let bits = g.to_bits();
    f64::from_bits(if away_from_zero { bits + 1 } else { bits - 1 })
}

/// (f, β, point) of each of the first 20 logged cycles.
type Trajectory = Vec<(f64, f64, Vec<f64>)>;

fn trajectory(f: &Fixtures, name: &str, ulps: u64, seed: u64) -> Trajectory {
    let c = case(f, name);
    let w_init = floats(&c["w_init"]);
    let m = model(f, &w_init, prior_of(name));
    let mut objective = UlpNoise {
        inner: m.objective(),
        ulps,
        seed,
        calls: 0,
    };
    let mut scg = Scg::new(&mut objective, w_init, scg_options(c)).with_log();
    scg.run(&mut objective);
    scg.log
        .expect("log requested")
        .into_iter()
        .take(20)
        .map(|cycle| {
            // f64::max would pass over a NaN deviation unseen.
            assert!(
                cycle.f_now.is_finite() && cycle.x.iter().all(|v| v.is_finite()),
                "{name}: a non-finite cycle"
            );
            (cycle.f_now, cycle.beta, cycle.x)
        })
        .collect()
}

/// Largest relative deviation (absolute below magnitude 1) of f and of
/// any point component.
fn deviation(a: &Trajectory, b: &Trajectory) -> (f64, f64) {
    assert_eq!(a.len(), b.len(), "both runs log 20 cycles");
    a.iter().zip(b).fold((0.0f64, 0.0f64), |(df, dx), (p, q)| {
        let dx_here = p.2.iter().zip(&q.2).map(|(u, v)| rel_dev(*u, *v));
        (df.max(rel_dev(p.0, q.0)), dx_here.fold(dx, f64::max))
    })
}

#[test]
fn one_ulp_of_gradient_noise_moves_the_first_20_scg_cycles_past_1e9() {
    let Some(f) = load() else { return };
    for name in [
        "gpA_noprior_zeros",
        "gpB_prior1_zeros",
        "gpC_noprior_start2_tight",
    ] {
        let clean = trajectory(&f, name, 0, 0);
        assert_eq!(clean, trajectory(&f, name, 0, 0), "{name}: deterministic");
        let (mut worst_f, mut worst_x) = (0.0f64, 0.0f64);
        for seed in 1..=8 {
            let (df, dx) = deviation(&trajectory(&f, name, 1, seed), &clean);
            worst_f = worst_f.max(df);
            worst_x = worst_x.max(dx);
        }
        eprintln!(
            "{name}: ±1 ulp gradient noise moves f by {worst_f:.1e}, the point by {worst_x:.1e}"
        );
        assert!(
            worst_f > 1e-9 || worst_x > 1e-9,
            "{name}: 1-ulp noise stays within 1e-9 (f {worst_f:e}, x {worst_x:e}); \
             the 1e-9 trajectory goal may be reachable after all"
        );
    }
}
