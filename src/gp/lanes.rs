//! The single-output GP's error and gradient for [`LANES`] GPs at once
//! over the same training inputs, one GP per SIMD lane (`gp::lockstep`).
//!
//! Why lanes: per GP the work is many short loops (a 35-point Cholesky's
//! columns, 63-long dot products with four partial sums), which keep the
//! core waiting on loop overhead and add latency. With every scalar of the
//! per-GP algorithm widened to a `[f64; LANES]`, each operation becomes one
//! contiguous vector operation across GPs with no dependence between
//! lanes, written in `lanes::isa`'s explicit operations (one AVX register
//! natively when the CPU has AVX2, two simd128 registers in wasm, plain
//! arrays otherwise): the kernels are generic over the operation set.
//!
//! Bit-identical by construction: each lane performs exactly the
//! operations of the scalar path (`TrainingInputs::covariance`,
//! `cholesky::factor_lower_in_place`, `Cholesky::solve_slice`,
//! `Cholesky::inverse`, `DataFit::data_gradient`) in the same order,
//! including `cholesky::dot`'s four partial sums and its tail, and Rust
//! never fuses a multiply and an add. The tests compare bits.
//!
//! A lane whose plain factorisation fails is not handled here: the caller
//! reruns that GP through the scalar path, whose jitter ladder starts with
//! the same failed factorisation.

use super::cholesky::JitterReport;
use super::sqexp::{Natural, TrainingInputs, MIN_NOISE};
use crate::motion::math::Libm;
use crate::motion::simd::avx2_dispatch;
use isa::Simd;

pub(crate) mod isa;

/// GPs per batch. Four f64s are two SSE2 / simd128 registers per value, so
/// a dot product's four partial sums take eight of the sixteen registers
/// (eight independent add chains hide the add latency) with room for the
/// operands; eight lanes would spill them.
pub(crate) const LANES: usize = 4;

pub(crate) type Lane = [f64; LANES];

const ZERO: Lane = [0.0; LANES];

/// What the batched fit produced for one lane (`DataFit`'s contents).
#[derive(Clone, Debug)]
pub(crate) struct LaneFit {
    pub e_data: f64,
    pub jitter: JitterReport,
    /// The Cholesky factor, column-major `n × n`; only the lower triangle
    /// (diagonal included) is read.
    pub l: Vec<f64>,
    /// `C⁻¹ t`.
    pub alpha: Vec<f64>,
    /// Function part `c` of each off-diagonal pair.
    pub cf: Vec<f64>,
    pub nat: Natural,
}

/// Reusable lane buffers, so the training loop does not allocate.
#[derive(Default)]
pub(crate) struct LaneScratch {
    a: Vec<Lane>,
    b: Vec<Lane>,
    pairs: Vec<Lane>,
    vec: Vec<Lane>,
}

#[inline(always)]
fn resize(v: &mut Vec<Lane>, len: usize) {
    v.clear();
    v.resize(len, ZERO);
}

/// `[v(0), …, v(LANES − 1)]`, lanes past `count` repeating lane 0 so that
/// padding computes something harmless.
#[inline(always)]
fn lane(count: usize, v: impl Fn(usize) -> f64) -> Lane {
    std::array::from_fn(|k| v(if k < count { k } else { 0 }))
}

avx2_dispatch! {
    /// Fits up to [`LANES`] GPs: `nats[k]` and `targets[k]` (length `n`) of
    /// lane `k`. Returns `None` for a lane whose plain factorisation failed or
    /// whose covariance was not finite (rerun it through `regression::fit_data`,
    /// which reports or jitters it); a non-finite `e_data` is the caller's to
    /// report, as `fit_data` does.
    ///
    /// Under AVX2 a lane is one 256-bit register.
    pub(crate) fn fit(
        inputs: &TrainingInputs,
        nats: &[&Natural],
        targets: &[&[f64]],
        scratch: &mut LaneScratch,
    ) -> Vec<Option<LaneFit>> {
        portable: fit_lanes::<isa::Native>(inputs, nats, targets, scratch),
        avx2: fit_lanes::<isa::Avx>(inputs, nats, targets, scratch),
    }
}

/// `Σ_l d_l s_l` as `cholesky::dot` sums it (four partial sums over
/// `l ≡ r mod 4`, then the tail from −0.0), for a scalar row `d` against
/// lane values `s`: the ARD exponent's and the width gradient's dot.
#[inline(always)]
fn dot_scalar_lanes<S: Simd>(d: &[f64], s: &[Lane]) -> S::V {
    let len = d.len().min(s.len());
    let full = len / 4 * 4;
    let mut acc = [S::splat(0.0); 4];
    for (dc, sc) in d[..full].chunks_exact(4).zip(s[..full].chunks_exact(4)) {
        for r in 0..4 {
            acc[r] = S::add(acc[r], S::mul(S::splat(dc[r]), S::load(&sc[r])));
        }
    }
    let mut tail = S::splat(-0.0);
    for (dv, sv) in d[full..len].iter().zip(&s[full..len]) {
        tail = S::add(tail, S::mul(S::splat(*dv), S::load(sv)));
    }
    S::add(S::add(S::add(acc[0], acc[1]), S::add(acc[2], acc[3])), tail)
}

#[inline(always)]
fn fit_lanes<S: Simd>(
    inputs: &TrainingInputs,
    nats: &[&Natural],
    targets: &[&[f64]],
    scratch: &mut LaneScratch,
) -> Vec<Option<LaneFit>> {
    let count = nats.len();
    assert!(
        (1..=LANES).contains(&count) && targets.len() == count,
        "lanes: batch size"
    );
    let n = inputs.n();
    let nin = inputs.nin();
    let pairs = n * n.saturating_sub(1) / 2;
    let tied = nats[0].scales.len() == 1;

    // Exponents ln_fpar − ½ Σ_l s_l d_l per pair, as weighted_sq_dist's dot.
    let ln_fpar = S::load(&lane(count, |k| nats[k].ln_fpar));
    let half = S::splat(0.5);
    let cf = &mut scratch.pairs;
    resize(cf, pairs);
    if tied {
        let s = S::load(&lane(count, |k| nats[k].scales[0]));
        for (p, z) in cf.iter_mut().enumerate() {
            let dist = S::splat(inputs.pair_sq_dist(p));
            S::store(z, S::sub(ln_fpar, S::mul(half, S::mul(s, dist))));
        }
    } else {
        let scales = &mut scratch.vec;
        resize(scales, nin);
        for (l, s) in scales.iter_mut().enumerate() {
            *s = lane(count, |k| nats[k].scales[l]);
        }
        for (p, z) in cf.iter_mut().enumerate() {
            let dot = dot_scalar_lanes::<S>(inputs.pair_sq_diffs(p), scales);
            S::store(z, S::sub(ln_fpar, S::mul(half, dot)));
        }
    }
    // fastexp::exp_in_place's loop, inlined so it gets this function's ISA.
    for v in cf.as_flattened_mut() {
        *v = crate::motion::fastexp::exp(*v);
    }

    // The covariance's lower triangle, column-major, then its factor.
    let bias = S::load(&lane(count, |k| nats[k].bias));
    let diag = lane(count, |k| {
        nats[k].fpar + nats[k].bias + (MIN_NOISE + nats[k].noise)
    });
    let a = &mut scratch.a;
    resize(a, n * n);
    let mut p = 0;
    for j in 0..n {
        a[j * n + j] = diag;
        for i in j + 1..n {
            S::store(&mut a[j * n + i], S::add(S::load(&cf[p]), bias));
            p += 1;
        }
    }
    let factored = factor_lower::<S>(a, n);

    // ln|C|, C⁻¹ t and the error, lane by lane in the scalar order.
    let b = &mut scratch.b;
    resize(b, n);
    for (i, v) in b.iter_mut().enumerate() {
        *v = lane(count, |k| targets[k][i]);
    }
    solve::<S>(a, n, b);
    (0..count)
        .map(|k| {
            if !factored[k] {
                return None;
            }
            let ln_det = 2.0 * (0..n).map(|i| a[i * n + i][k].ln_libm()).sum::<f64>();
            let alpha: Vec<f64> = b.iter().map(|v| v[k]).collect();
            let quad: f64 = targets[k].iter().zip(&alpha).map(|(t, a)| t * a).sum();
            Some(LaneFit {
                e_data: 0.5 * (1.0 * ln_det + quad),
                jitter: JitterReport {
                    jitter_added: 0.0,
                    attempts: 1,
                },
                l: a.iter().map(|v| v[k]).collect(),
                alpha,
                cf: cf.iter().map(|v| v[k]).collect(),
                nat: nats[k].clone(),
            })
        })
        .collect()
}

/// `factor_lower_in_place` per lane on the lower triangle of `a`; a lane is
/// false where a pivot was not positive and finite (or any entry was not
/// finite, which the scalar path reports first).
#[inline(always)]
fn factor_lower<S: Simd>(a: &mut [Lane], n: usize) -> [bool; LANES] {
    let mut ok = [true; LANES];
    for j in 0..n {
        for v in &a[j * n + j..(j + 1) * n] {
            for k in 0..LANES {
                ok[k] &= v[k].is_finite();
            }
        }
    }
    for j in 0..n {
        let (left, right) = a.split_at_mut((j + 1) * n);
        let col_j = &mut left[j * n..];
        let pivot = col_j[j];
        for k in 0..LANES {
            ok[k] &= pivot[k] > 0.0 && pivot[k].is_finite();
        }
        let d = S::sqrt(S::load(&pivot));
        S::store(&mut col_j[j], d);
        for v in &mut col_j[j + 1..] {
            S::store(v, S::div(S::load(v), d));
        }
        for (c, col_k) in right.chunks_exact_mut(n).enumerate() {
            let kk = j + 1 + c;
            let l_kj = S::load(&col_j[kk]);
            // The scalar path skips a column whose multiplier is zero; here
            // `x − l·0` is computed instead, which is the same bits: `x`
            // is never −0.0 (the entries start as sums of non-negative
            // kernel and bias values, and IEEE subtraction of equal values
            // gives +0.0), and a non-finite `l` fails this lane's pivot in
            // both paths. A per-lane select would not vectorise.
            for (x, l) in col_k[kk..].iter_mut().zip(&col_j[kk..]) {
                S::store(x, S::sub(S::load(x), S::mul(S::load(l), l_kj)));
            }
        }
    }
    ok
}

/// `Cholesky::solve_slice` per lane: forward `L y = b`, back `Lᵀ x = y`.
#[inline(always)]
fn solve<S: Simd>(l: &[Lane], n: usize, x: &mut [Lane]) {
    for j in 0..n {
        let col = &l[j * n..(j + 1) * n];
        let y = S::div(S::load(&x[j]), S::load(&col[j]));
        S::store(&mut x[j], y);
        for (xi, ci) in x[j + 1..n].iter_mut().zip(&col[j + 1..]) {
            S::store(xi, S::sub(S::load(xi), S::mul(S::load(ci), y)));
        }
    }
    for j in (0..n).rev() {
        let col = &l[j * n..(j + 1) * n];
        let mut s = S::load(&x[j]);
        for (ci, xi) in col[j + 1..].iter().zip(&x[j + 1..n]) {
            s = S::sub(s, S::mul(S::load(ci), S::load(xi)));
        }
        S::store(&mut x[j], S::div(s, S::load(&col[j])));
    }
}

/// `Σ a_i b_i` per lane exactly as `cholesky::dot` sums it.
#[inline(always)]
fn lane_dot<S: Simd>(a: &[Lane], b: &[Lane]) -> S::V {
    let len = a.len().min(b.len());
    let full = len / 4 * 4;
    let mut acc = [S::splat(0.0); 4];
    for (ac, bc) in a[..full].chunks_exact(4).zip(b[..full].chunks_exact(4)) {
        for r in 0..4 {
            acc[r] = S::add(acc[r], S::mul(S::load(&ac[r]), S::load(&bc[r])));
        }
    }
    let mut tail = S::splat(-0.0);
    for (av, bv) in a[full..len].iter().zip(&b[full..len]) {
        tail = S::add(tail, S::mul(S::load(av), S::load(bv)));
    }
    S::add(S::add(S::add(acc[0], acc[1]), S::add(acc[2], acc[3])), tail)
}

avx2_dispatch! {
    /// `∂E_data/∂w` (packing order) of up to [`LANES`] fitted GPs into
    /// `out[k]`, as `DataFit::data_gradient` computes it for one output.
    pub(crate) fn gradient(
        inputs: &TrainingInputs,
        fits: &[&LaneFit],
        out: &mut [&mut [f64]],
        scratch: &mut LaneScratch,
    ) {
        portable: gradient_lanes::<isa::Native>(inputs, fits, out, scratch),
        avx2: gradient_lanes::<isa::Avx>(inputs, fits, out, scratch),
    }
}

#[inline(always)]
fn gradient_lanes<S: Simd>(
    inputs: &TrainingInputs,
    fits: &[&LaneFit],
    out: &mut [&mut [f64]],
    scratch: &mut LaneScratch,
) {
    let count = fits.len();
    assert!(
        (1..=LANES).contains(&count) && out.len() == count,
        "lanes: batch size"
    );
    let n = inputs.n();
    let pairs = n * n.saturating_sub(1) / 2;
    let scales_len = fits[0].nat.scales.len();
    let tied = scales_len == 1;

    // L, then L⁻¹ column by column (`Cholesky::inverse`).
    let l = &mut scratch.a;
    resize(l, n * n);
    for j in 0..n {
        for i in j..n {
            let idx = j * n + i;
            l[idx] = lane(count, |k| fits[k].l[idx]);
        }
    }
    let l_inv = &mut scratch.b;
    resize(l_inv, n * n);
    for (j, col) in l_inv.chunks_exact_mut(n).enumerate() {
        col[j] = [1.0; LANES];
        for kk in j..n {
            let lk = &l[kk * n..(kk + 1) * n];
            let y = S::div(S::load(&col[kk]), S::load(&lk[kk]));
            S::store(&mut col[kk], y);
            for (x, lv) in col[kk + 1..].iter_mut().zip(&lk[kk + 1..]) {
                S::store(x, S::sub(S::load(x), S::mul(S::load(lv), y)));
            }
        }
    }
    // Q's lower triangle into `l` (L is no longer needed): Q_ij, i >= j.
    for j in 0..n {
        let cj = &l_inv[j * n..(j + 1) * n];
        for i in j..n {
            let ci = &l_inv[i * n..(i + 1) * n];
            S::store(&mut l[j * n + i], lane_dot::<S>(&ci[i..], &cj[i..]));
        }
    }
    let q = &*l;

    let alpha = &mut scratch.vec;
    resize(alpha, n);
    for (i, v) in alpha.iter_mut().enumerate() {
        *v = lane(count, |k| fits[k].alpha[i]);
    }
    let one = S::splat(1.0);
    let mut sum_diag = S::splat(0.0);
    for i in 0..n {
        let (qi, ai) = (S::load(&q[i * n + i]), S::load(&alpha[i]));
        sum_diag = S::add(sum_diag, S::sub(S::mul(one, qi), S::mul(ai, ai)));
    }
    let weights = &mut scratch.pairs;
    resize(weights, pairs);
    let zero = S::splat(0.0);
    let (mut sum_off, mut sum_off_cf, mut acc_tied) = (zero, zero, zero);
    let mut p = 0;
    for j in 0..n {
        let aj = S::load(&alpha[j]);
        for i in j + 1..n {
            let cf = S::load(&lane(count, |k| fits[k].cf[p]));
            let r = S::sub(
                S::mul(one, S::load(&q[j * n + i])),
                S::mul(S::load(&alpha[i]), aj),
            );
            let w = S::mul(r, cf);
            S::store(&mut weights[p], w);
            sum_off = S::add(sum_off, r);
            sum_off_cf = S::add(sum_off_cf, w);
            if tied {
                acc_tied = S::add(acc_tied, S::mul(w, S::splat(inputs.pair_sq_dist(p))));
            }
            p += 1;
        }
    }
    let lanes_of = |v: S::V| {
        let mut l = ZERO;
        S::store(&mut l, v);
        l
    };
    let (sum_diag, sum_off, sum_off_cf) =
        (lanes_of(sum_diag), lanes_of(sum_off), lanes_of(sum_off_cf));
    for (k, g) in out.iter_mut().enumerate() {
        let nat = &fits[k].nat;
        let last = g.len() - 1;
        g[0] = 0.5 * nat.bias * (sum_diag[k] + 2.0 * sum_off[k]);
        g[1] = 0.5 * nat.noise * sum_diag[k];
        g[last] = 0.5 * (nat.fpar * sum_diag[k] + 2.0 * sum_off_cf[k]);
    }
    if tied {
        let acc_tied = lanes_of(acc_tied);
        for (k, g) in out.iter_mut().enumerate() {
            g[2] = -0.5 * fits[k].nat.scales[0] * acc_tied[k];
        }
        return;
    }
    // One dot per input over the pairs, four partial sums as `dot`.
    for l_in in 0..scales_len {
        let a = lanes_of(dot_scalar_lanes::<S>(inputs.input_sq_diffs(l_in), weights));
        for (k, g) in out.iter_mut().enumerate() {
            g[2 + l_in] = -0.5 * fits[k].nat.scales[l_in] * a[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gp::fit::fit_data;
    use crate::gp::sqexp::{GpParams, Widths};
    use crate::motion::rng::symmetric_draws as lcg;
    use nalgebra::DMatrix;

    /// `n × nin` inputs, `outputs` target columns and one parameter point
    /// per output (a spread of widths, noise and scale).
    fn case(
        n: usize,
        nin: usize,
        outputs: usize,
        widths: Widths,
        seed: u64,
    ) -> (TrainingInputs, Vec<Vec<f64>>, Vec<GpParams>) {
        let mut r = lcg(seed);
        let x = DMatrix::from_fn(n, nin, |_, _| r());
        let targets = (0..outputs)
            .map(|d| {
                (0..n)
                    .map(|i| (x[(i, d % nin)] * (1.0 + d as f64)).sin_libm() + 0.1 * r())
                    .collect()
            })
            .collect();
        let params = (0..outputs)
            .map(|_| {
                let w: Vec<f64> = (0..widths.packed_len(nin)).map(|_| r() - 0.5).collect();
                GpParams::from_packed(&w, nin, widths).unwrap()
            })
            .collect();
        (TrainingInputs::new(x).unwrap(), targets, params)
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Every lane's error, factor, C⁻¹t, kernel values and gradient equal
    /// the single-GP path's bit for bit (ARD and tied; full batches and a
    /// padded one; nin not a multiple of four, so `dot`'s tail is used).
    #[test]
    fn lanes_equal_the_single_gp_path_bit_for_bit() {
        for (widths, seed) in [(Widths::Ard, 1), (Widths::Tied, 2)] {
            let outputs = LANES + 2;
            let (inputs, targets, params) = case(13, 7, outputs, widths, seed);
            let mut scratch = LaneScratch::default();
            let nats: Vec<Natural> = params.iter().map(|p| p.natural().unwrap()).collect();
            for start in (0..outputs).step_by(LANES) {
                let end = (start + LANES).min(outputs);
                let nat_refs: Vec<&Natural> = nats[start..end].iter().collect();
                let t_refs: Vec<&[f64]> = targets[start..end].iter().map(Vec::as_slice).collect();
                let fits = fit(&inputs, &nat_refs, &t_refs, &mut scratch);
                let fits: Vec<LaneFit> = fits.into_iter().map(Option::unwrap).collect();
                let fit_refs: Vec<&LaneFit> = fits.iter().collect();
                let len = widths.packed_len(7);
                let mut grads = vec![vec![0.0; len]; end - start];
                let mut outs: Vec<&mut [f64]> = grads.iter_mut().map(Vec::as_mut_slice).collect();
                gradient(&inputs, &fit_refs, &mut outs, &mut scratch);
                for (k, d) in (start..end).enumerate() {
                    let t = DMatrix::from_column_slice(13, 1, &targets[d]);
                    let single = fit_data(&inputs, &t, &params[d]).unwrap();
                    assert_eq!(fits[k].e_data.to_bits(), single.e_data.to_bits(), "{d}");
                    assert_eq!(bits(&fits[k].alpha), bits(single.alpha.as_slice()));
                    assert_eq!(bits(&fits[k].cf), bits(&single.cf_pairs));
                    let l = single.chol.l();
                    for j in 0..13 {
                        for i in j..13 {
                            assert_eq!(fits[k].l[j * 13 + i].to_bits(), l[(i, j)].to_bits());
                        }
                    }
                    let mut g = vec![0.0; len];
                    single.data_gradient(&inputs, &mut g);
                    assert_eq!(bits(&grads[k]), bits(&g), "{widths:?} output {d} gradient");
                }
            }
        }
    }

    /// The plain-array kernels (the fallback, and wasm's without simd128)
    /// give the dispatched kernels' bits (AVX2 here when the CPU has it),
    /// so a filter trained on any of them is the same file.
    #[test]
    fn portable_kernels_equal_the_dispatched_ones_bit_for_bit() {
        for (widths, seed) in [(Widths::Ard, 3), (Widths::Tied, 4)] {
            let (inputs, targets, params) = case(11, 9, LANES, widths, seed);
            let nats: Vec<Natural> = params.iter().map(|p| p.natural().unwrap()).collect();
            let nat_refs: Vec<&Natural> = nats.iter().collect();
            let t_refs: Vec<&[f64]> = targets.iter().map(Vec::as_slice).collect();
            let mut scratch = LaneScratch::default();
            let fast = fit(&inputs, &nat_refs, &t_refs, &mut scratch);
            let plain = fit_lanes::<isa::Portable>(&inputs, &nat_refs, &t_refs, &mut scratch);
            let fast: Vec<LaneFit> = fast.into_iter().map(Option::unwrap).collect();
            let plain: Vec<LaneFit> = plain.into_iter().map(Option::unwrap).collect();
            let len = widths.packed_len(9);
            let mut g_fast = vec![vec![0.0; len]; LANES];
            let mut g_plain = vec![vec![0.0; len]; LANES];
            let refs: Vec<&LaneFit> = fast.iter().collect();
            let mut outs: Vec<&mut [f64]> = g_fast.iter_mut().map(Vec::as_mut_slice).collect();
            gradient(&inputs, &refs, &mut outs, &mut scratch);
            let mut outs: Vec<&mut [f64]> = g_plain.iter_mut().map(Vec::as_mut_slice).collect();
            gradient_lanes::<isa::Portable>(&inputs, &refs, &mut outs, &mut scratch);
            for k in 0..LANES {
                assert_eq!(fast[k].e_data.to_bits(), plain[k].e_data.to_bits());
                assert_eq!(bits(&fast[k].l), bits(&plain[k].l), "{widths:?} lane {k}");
                assert_eq!(bits(&fast[k].alpha), bits(&plain[k].alpha));
                assert_eq!(bits(&g_fast[k]), bits(&g_plain[k]), "{widths:?} lane {k}");
            }
        }
    }

    /// A lane whose covariance is not positive definite without jitter is
    /// handed back (None) and does not disturb its neighbours.
    #[test]
    fn a_lane_needing_jitter_is_handed_back_alone() {
        // Repeated inputs and a bias whose rounding swallows the noise
        // make C singular in floating point.
        let x = DMatrix::from_fn(6, 2, |i, l| ((i % 3) as f64) * 0.5 + l as f64);
        let inputs = TrainingInputs::new(x).unwrap();
        let t: Vec<f64> = (0..6).map(|i| (i as f64).cos_libm()).collect();
        let good = GpParams::from_packed(&[0.0, -1.0, 0.0, 0.0, 0.0], 2, Widths::Ard).unwrap();
        let bad = GpParams::from_packed(&[60.0, -60.0, -5.0, -5.0, 0.0], 2, Widths::Ard).unwrap();
        let t_mat = DMatrix::from_column_slice(6, 1, &t);
        let single = fit_data(&inputs, &t_mat, &bad).unwrap();
        assert!(
            single.jitter.jitter_added > 0.0,
            "the case must need jitter"
        );
        let (ng, nb) = (good.natural().unwrap(), bad.natural().unwrap());
        let mut scratch = LaneScratch::default();
        let fits = fit(&inputs, &[&ng, &nb, &ng], &[&t, &t, &t], &mut scratch);
        assert!(fits[1].is_none());
        let expect = fit_data(&inputs, &t_mat, &good).unwrap().e_data;
        for k in [0, 2] {
            assert_eq!(fits[k].as_ref().unwrap().e_data.to_bits(), expect.to_bits());
        }
    }
}
