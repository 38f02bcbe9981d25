//! The one-style-factor MGPM with circle dynamics: data, parameter layout,
//! the negative log posterior and its analytic gradient (method.md §1.2-1.6).
//!
//! Kernel between training frames n, n' (motions m(n), phases φ_n):
//!
//!   k_nn' = (ξ_m(n)ᵀ ξ_m(n')) · exp(−γ (1 − cos(φ_n − φ_n'))) + β⁻¹ [n = n']
//!   φ_n   = θ0_m(n) + t(n) Δθ_m(n)          (circle dynamics, t from 0)
//!
//! Objective, with A = K⁻¹, Ŷ = Y W (centred data, column d scaled by w_d):
//!
//!   L = (D/2) ln|K| + ½ tr(Ŷᵀ A Ŷ) − N Σ ln w_d + (N D / 2) ln 2π
//!       + ln γ + ln β + (λ/2) Σ_m ‖ξ_m‖² + Σ_d w_d² / (2κ²)
//!
//! Gradient through G = ∂L/∂K = (D/2) A − ½ (AŶ)(AŶ)ᵀ: one inverse plus
//! O(N²) contractions per parameter block, never a matrix product per
//! parameter (the style block goes through the M × M sums P_jk below).

use super::data::MgpmData;
use crate::gp::{cholesky_with_jitter, Cholesky};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// GPDM's `thetaConstrain` range for γ and β; it keeps K positive definite.
pub const LN_HYPER_MIN: f64 = -13.815510557964274; // ln 1e-6
pub const LN_HYPER_MAX: f64 = 13.815510557964274; // ln 1e6

/// Parameter layout, exactly as `mgpm_fixture.json`: ξ (M × d_s, row-major
/// by motion), θ0 (M), Δθ (M), ln γ, ln β, ln w (D).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    pub motions: usize,
    pub style_dim: usize,
    pub dims: usize,
}

impl Layout {
    pub fn len(&self) -> usize {
        self.motions * (self.style_dim + 2) + 2 + self.dims
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn xi(&self, motion: usize, k: usize) -> usize {
        motion * self.style_dim + k
    }
    pub fn theta0(&self, motion: usize) -> usize {
        self.motions * self.style_dim + motion
    }
    pub fn dtheta(&self, motion: usize) -> usize {
        self.motions * (self.style_dim + 1) + motion
    }
    pub fn ln_gamma(&self) -> usize {
        self.motions * (self.style_dim + 2)
    }
    pub fn ln_beta(&self) -> usize {
        self.ln_gamma() + 1
    }
    pub fn ln_w(&self, d: usize) -> usize {
        self.ln_gamma() + 2 + d
    }
}

/// Prior weights (method.md §1.5, §8 item 3). The 1/θ prior on γ and β is
/// always on, as in the GPDM code.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Priors {
    /// λ in (λ/2) Σ ‖ξ‖²: pins the scale the likelihood leaves free.
    pub style_weight: f64,
    /// κ² of the half-normal prior on w (GPDM's `W_VARIANCE`).
    pub kappa2: f64,
}

impl Default for Priors {
    fn default() -> Self {
        Priors {
            style_weight: 1.0,
            kappa2: 1e6,
        }
    }
}

/// A fitted model: the data, the layout and the parameters found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MgpmModel {
    pub data: MgpmData,
    pub layout: Layout,
    pub priors: Priors,
    pub params: Vec<f64>,
    /// L at `params`.
    pub objective: f64,
}

impl MgpmModel {
    pub fn xi(&self, motion: usize) -> &[f64] {
        let start = self.layout.xi(motion, 0);
        &self.params[start..start + self.layout.style_dim]
    }
    pub fn theta0_rad(&self, motion: usize) -> f64 {
        self.params[self.layout.theta0(motion)]
    }
    pub fn dtheta_rad(&self, motion: usize) -> f64 {
        self.params[self.layout.dtheta(motion)]
    }
    pub fn gamma(&self) -> f64 {
        clamped_exp(self.params[self.layout.ln_gamma()])
    }
    pub fn beta(&self) -> f64 {
        clamped_exp(self.params[self.layout.ln_beta()])
    }
    pub fn w(&self) -> Vec<f64> {
        (0..self.layout.dims)
            .map(|d| self.params[self.layout.ln_w(d)].exp())
            .collect()
    }
}

pub(crate) fn clamped_exp(ln_value: f64) -> f64 {
    ln_value.clamp(LN_HYPER_MIN, LN_HYPER_MAX).exp()
}

/// What one factorisation of K leaves for the gradient at the same point.
#[derive(Clone, Debug)]
struct Factored {
    params: Vec<f64>,
    value: f64,
    chol: Option<Cholesky>,
    /// R_nn' = exp(−γ(1 − cos(φ_n − φ_n'))), N × N.
    r: DMatrix<f64>,
    /// ξ_mᵀ ξ_m', M × M.
    style_gram: DMatrix<f64>,
    cos_phi: Vec<f64>,
    sin_phi: Vec<f64>,
    /// L⁻¹ Ŷ from the value (N × D), so the gradient gets B = K⁻¹ Ŷ by
    /// one back substitution instead of a product with K⁻¹. Empty when K
    /// was not factored.
    l_inv_yhat: DMatrix<f64>,
}

/// The objective over the full parameter vector. It remembers the last
/// factorisation, so SCG's gradient at an accepted point reuses the
/// Cholesky from its value.
#[derive(Clone, Debug)]
pub struct MgpmObjective {
    pub data: MgpmData,
    pub layout: Layout,
    pub priors: Priors,
    last: Option<Factored>,
}

impl MgpmObjective {
    pub fn new(data: MgpmData, style_dim: usize, priors: Priors) -> MgpmObjective {
        let layout = Layout {
            motions: data.motions(),
            style_dim,
            dims: data.dims(),
        };
        MgpmObjective {
            data,
            layout,
            priors,
            last: None,
        }
    }

    /// L at `params`; +inf where K is not positive definite or L is not
    /// finite.
    pub fn value(&mut self, params: &[f64]) -> f64 {
        cached(
            &mut self.last,
            &self.data,
            &self.layout,
            &self.priors,
            params,
        )
        .value
    }

    /// ∂L/∂params (zeros where L is +inf). Returns L.
    pub fn gradient(&mut self, params: &[f64], grad: &mut [f64]) -> f64 {
        let f = cached(
            &mut self.last,
            &self.data,
            &self.layout,
            &self.priors,
            params,
        );
        grad.iter_mut().for_each(|g| *g = 0.0);
        if let (Some(chol), true) = (f.chol.as_ref(), f.value.is_finite()) {
            if !gradient_from(
                &self.data,
                &self.layout,
                &self.priors,
                params,
                f,
                chol,
                grad,
            ) {
                grad.iter_mut().for_each(|g| *g = 0.0);
            }
        }
        f.value
    }
}

fn cached<'a>(
    last: &'a mut Option<Factored>,
    data: &MgpmData,
    layout: &Layout,
    priors: &Priors,
    params: &[f64],
) -> &'a Factored {
    if !matches!(last, Some(f) if f.params == params) {
        *last = None;
    }
    last.get_or_insert_with(|| factor_at(data, layout, priors, params))
}

/// The factor of K, or None where K is not positive definite as it
/// stands. A jittered factor counts as a failure: jitter would change L
/// at that point only, so the objective would no longer match its
/// gradient; +inf makes SCG reject the step instead (method.md §1.7).
pub(crate) fn factor_spd(k: &DMatrix<f64>) -> Option<Cholesky> {
    match cholesky_with_jitter(k) {
        Ok((chol, report)) if report.jitter_added == 0.0 => Some(chol),
        _ => None,
    }
}

/// Solves L X = B in place by column-wise forward substitution on the
/// raw column-major slices (contiguous axpy updates, no bounds checks in the
/// inner loop; reads only the lower triangle). About 3x faster here than
/// nalgebra's generic triangular solve.
fn solve_lower_in_place(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    for column in rhs.as_mut_slice().chunks_exact_mut(n) {
        for k in 0..n {
            let x_k = column[k] / ls[k * n + k];
            column[k] = x_k;
            if x_k != 0.0 {
                let below = &ls[k * n + k + 1..(k + 1) * n];
                for (c, l_ik) in column[k + 1..].iter_mut().zip(below) {
                    *c -= x_k * l_ik;
                }
            }
        }
    }
}

/// The lower triangle of K⁻¹ = L⁻ᵀ L⁻¹ (the upper is left zero: the
/// gradient reads only i ≥ j). Column j of L⁻¹ is zero above row j, so its
/// forward substitution starts at row j, and (K⁻¹)_ij for i ≥ j is one dot
/// over rows k ≥ i: N³/6 + N³/6 flops in contiguous loops that vectorise
/// (the full `L⁻ᵀ · L⁻¹` gemm was N³, and in wasm matrixmultiply has no
/// SIMD kernel).
fn inverse_lower_from_factor(l: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    let ls = l.as_slice();
    let mut l_inv = vec![0.0; n * n];
    for (j, column) in l_inv.chunks_exact_mut(n).enumerate() {
        column[j] = 1.0;
        for k in j..n {
            let x_k = column[k] / ls[k * n + k];
            column[k] = x_k;
            let below = &ls[k * n + k + 1..(k + 1) * n];
            for (c, l_ik) in column[k + 1..].iter_mut().zip(below) {
                *c -= x_k * l_ik;
            }
        }
    }
    let mut a = DMatrix::<f64>::zeros(n, n);
    let out = a.as_mut_slice();
    for j in 0..n {
        let cj = &l_inv[j * n..(j + 1) * n];
        for i in j..n {
            let ci = &l_inv[i * n..(i + 1) * n];
            out[j * n + i] = dot(&ci[i..], &cj[i..]);
        }
    }
    a
}

/// Solves Lᵀ X = B in place (back substitution per column; row j of Lᵀ
/// is column j of L below the diagonal, contiguous).
fn solve_upper_transposed_in_place(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    for column in rhs.as_mut_slice().chunks_exact_mut(n) {
        for j in (0..n).rev() {
            let below = &ls[j * n + j + 1..(j + 1) * n];
            let s = column[j] - dot(below, &column[j + 1..]);
            column[j] = s / ls[j * n + j];
        }
    }
}

/// `Σ a_i b_i` with four partial sums, which the compiler can vectorise.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0; 4];
    let mut chunks_a = a.chunks_exact(4);
    let mut chunks_b = b.chunks_exact(4);
    for (ca, cb) in (&mut chunks_a).zip(&mut chunks_b) {
        for r in 0..4 {
            acc[r] += ca[r] * cb[r];
        }
    }
    let tail: f64 = chunks_a
        .remainder()
        .iter()
        .zip(chunks_b.remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

fn phases(data: &MgpmData, layout: &Layout, params: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = data.rows();
    let mut cos_phi = Vec::with_capacity(n);
    let mut sin_phi = Vec::with_capacity(n);
    for row in 0..n {
        let m = data.motion_of_row[row];
        let phi =
            params[layout.theta0(m)] + data.frame_of_row[row] as f64 * params[layout.dtheta(m)];
        cos_phi.push(phi.cos());
        sin_phi.push(phi.sin());
    }
    (cos_phi, sin_phi)
}

fn style_gram(layout: &Layout, params: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(layout.motions, layout.motions, |a, b| {
        (0..layout.style_dim)
            .map(|k| params[layout.xi(a, k)] * params[layout.xi(b, k)])
            .sum()
    })
}

fn factor_at(data: &MgpmData, layout: &Layout, priors: &Priors, params: &[f64]) -> Factored {
    let n = data.rows();
    let dims = data.dims() as f64;
    let ln_gamma = params[layout.ln_gamma()].clamp(LN_HYPER_MIN, LN_HYPER_MAX);
    let ln_beta = params[layout.ln_beta()].clamp(LN_HYPER_MIN, LN_HYPER_MAX);
    let gamma = ln_gamma.exp();
    let beta = ln_beta.exp();
    let (cos_phi, sin_phi) = phases(data, layout, params);
    let gram = style_gram(layout, params);

    // cos(φ_n − φ_n') from per-frame cos and sin: N² products, N trig
    // calls. Lower triangles only (the factorisation and the gradient read
    // nothing else), column by column: the exponents, then one vectorised
    // exp pass (`fastexp`, within 4 ulp of libm), then K.
    let mut r = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    {
        let (rs, ks) = (r.as_mut_slice(), k.as_mut_slice());
        for j in 0..n {
            let mj = data.motion_of_row[j];
            let (cj, sj) = (cos_phi[j], sin_phi[j]);
            let r_col = &mut rs[j * n + j..(j + 1) * n];
            for ((r_ij, c), s) in r_col.iter_mut().zip(&cos_phi[j..]).zip(&sin_phi[j..]) {
                *r_ij = -gamma * (1.0 - (c * cj + s * sj));
            }
            crate::fastexp::exp_in_place(r_col);
            let k_col = &mut ks[j * n + j..(j + 1) * n];
            for ((k_ij, r_ij), mi) in k_col.iter_mut().zip(&*r_col).zip(&data.motion_of_row[j..]) {
                *k_ij = gram[(*mi, mj)] * r_ij;
            }
            k_col[0] += 1.0 / beta;
        }
    }

    let prior = ln_gamma
        + ln_beta
        + 0.5
            * priors.style_weight
            * (0..layout.motions * layout.style_dim)
                .map(|i| params[i] * params[i])
                .sum::<f64>()
        + (0..layout.dims)
            .map(|d| params[layout.ln_w(d)].exp().powi(2))
            .sum::<f64>()
            / (2.0 * priors.kappa2);

    let chol = factor_spd(&k);
    let mut l_inv_yhat = DMatrix::zeros(0, 0);
    let value = match chol.as_ref() {
        None => f64::INFINITY,
        Some(chol) => {
            let l = chol.l();
            let ln_det: f64 = 2.0 * l.diagonal().iter().map(|v| v.ln()).sum::<f64>();
            l_inv_yhat = scaled_data(data, layout, params);
            let yhat = &mut l_inv_yhat;
            // tr(Ŷᵀ K⁻¹ Ŷ) = ‖L⁻¹ Ŷ‖².
            solve_lower_in_place(l, yhat);
            let quad = yhat.norm_squared();
            let sum_ln_w: f64 = (0..layout.dims).map(|d| params[layout.ln_w(d)]).sum();
            let data_term = 0.5 * dims * ln_det + 0.5 * quad - n as f64 * sum_ln_w
                + 0.5 * n as f64 * dims * (2.0 * std::f64::consts::PI).ln();
            data_term + prior
        }
    };
    Factored {
        params: params.to_vec(),
        value: if value.is_finite() {
            value
        } else {
            f64::INFINITY
        },
        chol,
        r,
        style_gram: gram,
        cos_phi,
        sin_phi,
        l_inv_yhat,
    }
}

fn scaled_data(data: &MgpmData, layout: &Layout, params: &[f64]) -> DMatrix<f64> {
    let mut yhat = data.y.clone();
    for d in 0..layout.dims {
        let w = params[layout.ln_w(d)].exp();
        yhat.column_mut(d).iter_mut().for_each(|v| *v *= w);
    }
    yhat
}

/// Fills `grad` (method.md §1.6). Returns false if a number went bad.
fn gradient_from(
    data: &MgpmData,
    layout: &Layout,
    priors: &Priors,
    params: &[f64],
    f: &Factored,
    chol: &Cholesky,
    grad: &mut [f64],
) -> bool {
    let n = data.rows();
    let m_count = layout.motions;
    let dims = data.dims() as f64;
    let raw_ln_gamma = params[layout.ln_gamma()];
    let raw_ln_beta = params[layout.ln_beta()];
    let gamma = clamped_exp(raw_ln_gamma);
    let beta = clamped_exp(raw_ln_beta);

    let yhat = scaled_data(data, layout, params);
    // B = K⁻¹ Ŷ = L⁻ᵀ (L⁻¹ Ŷ), the inner factor kept from the value.
    let mut b = f.l_inv_yhat.clone();
    if b.shape() != yhat.shape() {
        return false;
    }
    solve_upper_transposed_in_place(chol.l(), &mut b);
    // G = (D/2) A − ½ B Bᵀ, lower triangle only; rows of B contiguous.
    let mut g = inverse_lower_from_factor(chol.l());
    {
        let b_rows = b.transpose();
        let (br, d) = (b_rows.as_slice(), layout.dims);
        let half_dims = 0.5 * dims;
        let gs = g.as_mut_slice();
        for j in 0..n {
            let bj = &br[j * d..(j + 1) * d];
            for i in j..n {
                let bi = &br[i * d..(i + 1) * d];
                let v = &mut gs[j * n + i];
                *v = half_dims * *v - 0.5 * dot(bi, bj);
            }
        }
    }

    let mut d_ln_gamma = 0.0;
    let mut p = DMatrix::<f64>::zeros(m_count, m_count);
    let mut d_phi = vec![0.0; n];
    for j in 0..n {
        let mj = data.motion_of_row[j];
        p[(mj, mj)] += g[(j, j)] * f.r[(j, j)];
        for i in (j + 1)..n {
            let mi = data.motion_of_row[i];
            let g_ij = g[(i, j)];
            let r_ij = f.r[(i, j)];
            let kf = f.style_gram[(mi, mj)] * r_ij;
            let cos_diff = f.cos_phi[i] * f.cos_phi[j] + f.sin_phi[i] * f.sin_phi[j];
            let sin_diff = f.sin_phi[i] * f.cos_phi[j] - f.cos_phi[i] * f.sin_phi[j];
            // Each off-diagonal pair appears twice in the full sums.
            d_ln_gamma += 2.0 * g_ij * kf * (-gamma * (1.0 - cos_diff));
            let gr = g_ij * r_ij;
            p[(mi, mj)] += gr;
            p[(mj, mi)] += gr;
            let dphi = 2.0 * g_ij * kf * (-gamma * sin_diff);
            d_phi[i] += dphi;
            d_phi[j] -= dphi;
        }
    }

    for mj in 0..m_count {
        for k in 0..layout.style_dim {
            let mut s = 0.0;
            for mk in 0..m_count {
                s += p[(mj, mk)] * params[layout.xi(mk, k)];
            }
            grad[layout.xi(mj, k)] = 2.0 * s + priors.style_weight * params[layout.xi(mj, k)];
        }
    }
    for ((&m, &t), &dphi) in data
        .motion_of_row
        .iter()
        .zip(&data.frame_of_row)
        .zip(&d_phi)
    {
        grad[layout.theta0(m)] += dphi;
        grad[layout.dtheta(m)] += t as f64 * dphi;
    }
    // Outside the clamp the objective is flat in that coordinate.
    grad[layout.ln_gamma()] = if (LN_HYPER_MIN..=LN_HYPER_MAX).contains(&raw_ln_gamma) {
        d_ln_gamma + 1.0
    } else {
        0.0
    };
    grad[layout.ln_beta()] = if (LN_HYPER_MIN..=LN_HYPER_MAX).contains(&raw_ln_beta) {
        -g.trace() / beta + 1.0
    } else {
        0.0
    };
    for d in 0..layout.dims {
        let w = params[layout.ln_w(d)].exp();
        grad[layout.ln_w(d)] = yhat.column(d).dot(&b.column(d)) - n as f64 + w * w / priors.kappa2;
    }
    grad.iter().all(|v| v.is_finite())
}

impl crate::gp::Objective for MgpmObjective {
    fn value(&mut self, x: &[f64]) -> f64 {
        MgpmObjective::value(self, x)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) {
        MgpmObjective::gradient(self, x, grad);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// Three noisy periodic motions in two groups, D = 4.
    fn toy_data(stride: usize) -> MgpmData {
        let mut rng = Lcg(11);
        let specs = [(17usize, 0, 0.0), (15, 0, 0.6), (19, 1, -0.5)];
        let motions: Vec<DMatrix<f64>> = specs
            .iter()
            .map(|&(frames, group, phase0)| {
                DMatrix::from_fn(frames, 4, |t, d| {
                    let phi = phase0 + 2.0 * PI * t as f64 / frames as f64;
                    (phi + d as f64).sin() + 0.3 * group as f64 * (d as f64) + 0.05 * rng.next()
                })
            })
            .collect();
        let groups: Vec<usize> = specs.iter().map(|s| s.1).collect();
        MgpmData::new(&motions, &groups, stride).unwrap()
    }

    fn generic_params(layout: &Layout, seed: u64) -> Vec<f64> {
        let mut rng = Lcg(seed);
        let mut p = vec![0.0; layout.len()];
        for m in 0..layout.motions {
            for k in 0..layout.style_dim {
                p[layout.xi(m, k)] = if k == 0 { 1.0 } else { 0.0 } + 0.3 * rng.next();
            }
            p[layout.theta0(m)] = 0.5 * rng.next();
            p[layout.dtheta(m)] = 0.35 + 0.05 * rng.next();
        }
        p[layout.ln_gamma()] = 0.2 * rng.next();
        p[layout.ln_beta()] = 2.0 + 0.2 * rng.next();
        for d in 0..layout.dims {
            p[layout.ln_w(d)] = 0.3 * rng.next();
        }
        p
    }

    /// Central differences with h = 1e-6 (NETLAB `gradchek` style).
    fn central_differences(objective: &mut MgpmObjective, params: &[f64]) -> Vec<f64> {
        let h = 1e-6;
        (0..params.len())
            .map(|i| {
                let mut plus = params.to_vec();
                let mut minus = params.to_vec();
                plus[i] += h;
                minus[i] -= h;
                (objective.value(&plus) - objective.value(&minus)) / (2.0 * h)
            })
            .collect()
    }

    /// Tolerance 1e-5 · max(1, |g|): central differences at h = 1e-6 carry
    /// about |L|·ε/h ≈ 1e-8 of rounding plus O(h²) truncation.
    fn assert_gradient_matches(objective: &mut MgpmObjective, params: &[f64]) {
        let mut grad = vec![0.0; params.len()];
        let value = objective.gradient(params, &mut grad);
        assert!(value.is_finite());
        let fd = central_differences(objective, params);
        for (i, (a, b)) in grad.iter().zip(&fd).enumerate() {
            assert!(
                (a - b).abs() <= 1e-5 * a.abs().max(1.0),
                "param {i}: analytic {a}, central {b}"
            );
        }
    }

    /// The lower-triangle inverse and the transposed solve agree with
    /// nalgebra's dense forms within 1e-12 (relative to the largest entry).
    #[test]
    fn lower_inverse_and_transposed_solve_match_dense_forms() {
        let mut rng = Lcg(21);
        let n = 23;
        let m = DMatrix::from_fn(n, n, |_, _| rng.next());
        let spd = &m * m.transpose() + DMatrix::identity(n, n) * n as f64;
        let chol = factor_spd(&spd).unwrap();
        let dense = spd.clone().try_inverse().unwrap();
        let lower = inverse_lower_from_factor(chol.l());
        let scale = dense.amax();
        for j in 0..n {
            for i in 0..n {
                let want = if i >= j { dense[(i, j)] } else { 0.0 };
                assert!((lower[(i, j)] - want).abs() <= 1e-12 * scale, "({i}, {j})");
            }
        }
        let rhs = DMatrix::from_fn(n, 5, |_, _| rng.next());
        let mut x = rhs.clone();
        solve_lower_in_place(chol.l(), &mut x);
        solve_upper_transposed_in_place(chol.l(), &mut x);
        let want = &dense * &rhs;
        assert!((x - &want).amax() <= 1e-12 * want.amax());
    }

    #[test]
    fn gradient_matches_central_differences_shared_style() {
        let mut objective = MgpmObjective::new(toy_data(1), 2, Priors::default());
        for seed in [1, 2, 3] {
            let params = generic_params(&objective.layout, seed);
            assert_gradient_matches(&mut objective, &params);
        }
    }

    #[test]
    fn gradient_matches_central_differences_subsampled_one_hot() {
        let mut objective = MgpmObjective::new(toy_data(3), 3, Priors::default());
        let params = generic_params(&objective.layout, 9);
        assert_gradient_matches(&mut objective, &params);
    }

    #[test]
    fn clamped_hyperparameters_have_flat_objective_and_zero_gradient() {
        let mut objective = MgpmObjective::new(toy_data(1), 2, Priors::default());
        let layout = objective.layout;
        let mut params = generic_params(&layout, 4);
        params[layout.ln_gamma()] = 20.0;
        params[layout.ln_beta()] = -20.0;
        let mut grad = vec![0.0; layout.len()];
        let value = objective.gradient(&params, &mut grad);
        assert_eq!(grad[layout.ln_gamma()], 0.0);
        assert_eq!(grad[layout.ln_beta()], 0.0);
        params[layout.ln_gamma()] = 25.0;
        assert_eq!(objective.value(&params), value);
        assert_gradient_matches(&mut objective, &params);
    }

    #[test]
    fn non_finite_parameters_give_infinite_objective_and_zero_gradient() {
        let mut objective = MgpmObjective::new(toy_data(1), 2, Priors::default());
        let layout = objective.layout;
        let mut params = generic_params(&layout, 5);
        params[layout.theta0(1)] = f64::NAN;
        let mut grad = vec![1.0; layout.len()];
        assert_eq!(objective.gradient(&params, &mut grad), f64::INFINITY);
        assert!(grad.iter().all(|g| *g == 0.0));
    }

    #[test]
    fn objective_is_invariant_under_a_common_phase_shift() {
        let mut objective = MgpmObjective::new(toy_data(1), 2, Priors::default());
        let layout = objective.layout;
        let params = generic_params(&layout, 6);
        let mut shifted = params.clone();
        for m in 0..layout.motions {
            shifted[layout.theta0(m)] += 0.8;
        }
        let (a, b) = (objective.value(&params), objective.value(&shifted));
        assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{a} vs {b}");
    }
}
