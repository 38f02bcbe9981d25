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

use super::blocks::{build_kernel, pair_sums, MotionRuns, PairSums, Phases};
use super::data::MgpmData;
use super::products::{
    ensure_shape, factor_for_target, g_and_b_into, solve_lower_for_target, ProductForm,
    ProductScratch, TileScratch,
};
use crate::gp::{cholesky_with_jitter, Cholesky};
use crate::motion::math::Libm;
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
            .map(|d| self.params[self.layout.ln_w(d)].exp_libm())
            .collect()
    }
}

pub(crate) fn clamped_exp(ln_value: f64) -> f64 {
    ln_value.clamp(LN_HYPER_MIN, LN_HYPER_MAX).exp_libm()
}

/// What one factorisation of K leaves for the gradient at the same point.
/// The buffers are kept between evaluations (SCG asks for hundreds), so
/// an evaluation allocates nothing once the shapes are set.
#[derive(Clone, Debug)]
struct Factored {
    /// The point the rest describes (meaningful when `valid`).
    params: Vec<f64>,
    valid: bool,
    value: f64,
    /// Whether `l` holds K's Cholesky factor (K was positive definite).
    factored: bool,
    /// K's lower triangle, then its factor L (N × N).
    l: DMatrix<f64>,
    /// R_nn' = exp(−γ(1 − cos(φ_n − φ_n'))), N × N, lower triangle.
    r: DMatrix<f64>,
    /// ξ_mᵀ ξ_m', M × M.
    style_gram: DMatrix<f64>,
    cos_phi: Vec<f64>,
    sin_phi: Vec<f64>,
    /// L⁻¹ Ŷ from the value (N × D), so the gradient gets B = K⁻¹ Ŷ by
    /// one back substitution instead of a product with K⁻¹.
    l_inv_yhat: DMatrix<f64>,
    /// The wasm factor's and forward substitution's padded copies
    /// (products/tiled.rs).
    tiles: TileScratch,
}

impl Factored {
    fn empty() -> Factored {
        Factored {
            params: Vec::new(),
            valid: false,
            value: f64::INFINITY,
            factored: false,
            l: DMatrix::zeros(0, 0),
            r: DMatrix::zeros(0, 0),
            style_gram: DMatrix::zeros(0, 0),
            cos_phi: Vec::new(),
            sin_phi: Vec::new(),
            l_inv_yhat: DMatrix::zeros(0, 0),
            tiles: TileScratch::default(),
        }
    }
}

/// The gradient's own buffers, kept between evaluations.
#[derive(Clone, Debug)]
struct GradientScratch {
    yhat: DMatrix<f64>,
    products: ProductScratch,
    p: DMatrix<f64>,
    d_phi: Vec<f64>,
}

/// The objective over the full parameter vector. It remembers the last
/// factorisation, so SCG's gradient at an accepted point reuses the
/// Cholesky from its value.
#[derive(Clone, Debug)]
pub struct MgpmObjective {
    /// Private: `runs` is built from it once, in `new`.
    data: MgpmData,
    pub layout: Layout,
    pub priors: Priors,
    runs: MotionRuns,
    last: Factored,
    scratch: GradientScratch,
}

impl MgpmObjective {
    pub fn new(data: MgpmData, style_dim: usize, priors: Priors) -> MgpmObjective {
        // Every row needs its motion: the kernel blocks and the gradient's
        // pair sums index both by row.
        assert_eq!(
            data.motion_of_row.len(),
            data.y.nrows(),
            "MgpmData: one motion per row"
        );
        let layout = Layout {
            motions: data.motions(),
            style_dim,
            dims: data.dims(),
        };
        MgpmObjective {
            runs: MotionRuns::of(&data.motion_of_row),
            data,
            layout,
            priors,
            last: Factored::empty(),
            scratch: GradientScratch {
                yhat: DMatrix::zeros(0, 0),
                products: ProductScratch::default(),
                p: DMatrix::zeros(0, 0),
                d_phi: Vec::new(),
            },
        }
    }

    /// The training rows the objective was built on.
    pub fn data(&self) -> &MgpmData {
        &self.data
    }

    /// L at `params`; +inf where K is not positive definite or L is not
    /// finite.
    pub fn value(&mut self, params: &[f64]) -> f64 {
        self.cached(params);
        self.last.value
    }

    /// ∂L/∂params (zeros where L is +inf). Returns L.
    pub fn gradient(&mut self, params: &[f64], grad: &mut [f64]) -> f64 {
        self.cached(params);
        grad.iter_mut().for_each(|g| *g = 0.0);
        let f = &self.last;
        if f.factored
            && f.value.is_finite()
            && !gradient_from(
                &self.data,
                &self.layout,
                &self.priors,
                &self.runs,
                params,
                f,
                &mut self.scratch,
                grad,
            )
        {
            grad.iter_mut().for_each(|g| *g = 0.0);
        }
        f.value
    }

    /// Makes `last` describe `params`, factoring K unless it already does.
    fn cached(&mut self, params: &[f64]) {
        if !(self.last.valid && self.last.params == params) {
            factor_into(
                &mut self.last,
                &self.data,
                &self.layout,
                &self.priors,
                &self.runs,
                params,
            );
        }
    }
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

fn phases_into(
    data: &MgpmData,
    layout: &Layout,
    params: &[f64],
    cos_phi: &mut Vec<f64>,
    sin_phi: &mut Vec<f64>,
) {
    cos_phi.clear();
    sin_phi.clear();
    for row in 0..data.rows() {
        let m = data.motion_of_row[row];
        let phi =
            params[layout.theta0(m)] + data.frame_of_row[row] as f64 * params[layout.dtheta(m)];
        cos_phi.push(phi.cos_libm());
        sin_phi.push(phi.sin_libm());
    }
}

/// ξ_mᵀ ξ_m' for every pair of motions, into `gram` (reused, like the
/// evaluation's other buffers).
fn style_gram_into(layout: &Layout, params: &[f64], gram: &mut DMatrix<f64>) {
    ensure_shape(gram, layout.motions, layout.motions);
    for b in 0..layout.motions {
        for a in 0..layout.motions {
            gram[(a, b)] = (0..layout.style_dim)
                .map(|k| params[layout.xi(a, k)] * params[layout.xi(b, k)])
                .sum();
        }
    }
}

/// Evaluates L at `params` into `f`'s buffers. K is factored in place
/// without the jitter ladder: a factor that needs jitter counts as a
/// failure here anyway ([`factor_spd`]), and a non-finite entry of K's
/// lower triangle always reaches a pivot and fails it.
fn factor_into(
    f: &mut Factored,
    data: &MgpmData,
    layout: &Layout,
    priors: &Priors,
    runs: &MotionRuns,
    params: &[f64],
) {
    let n = data.rows();
    let dims = data.dims() as f64;
    let ln_gamma = params[layout.ln_gamma()].clamp(LN_HYPER_MIN, LN_HYPER_MAX);
    let ln_beta = params[layout.ln_beta()].clamp(LN_HYPER_MIN, LN_HYPER_MAX);
    let gamma = ln_gamma.exp_libm();
    let beta = ln_beta.exp_libm();
    f.valid = false;
    phases_into(data, layout, params, &mut f.cos_phi, &mut f.sin_phi);
    style_gram_into(layout, params, &mut f.style_gram);

    ensure_shape(&mut f.r, n, n);
    ensure_shape(&mut f.l, n, n);
    // Lower triangles only (the factorisation and the gradient read
    // nothing else); blocks.rs builds them column by column.
    build_kernel(
        runs,
        &data.motion_of_row,
        &Phases {
            cos_phi: &f.cos_phi,
            sin_phi: &f.sin_phi,
            gamma,
        },
        1.0 / beta,
        &f.style_gram,
        f.r.as_mut_slice(),
        f.l.as_mut_slice(),
    );

    let prior = ln_gamma
        + ln_beta
        + 0.5
            * priors.style_weight
            * (0..layout.motions * layout.style_dim)
                .map(|i| params[i] * params[i])
                .sum::<f64>()
        + (0..layout.dims)
            .map(|d| params[layout.ln_w(d)].exp_libm().powi(2))
            .sum::<f64>()
            / (2.0 * priors.kappa2);

    f.factored = factor_for_target(&mut f.l, &mut f.tiles);
    let value = if f.factored {
        let l = &f.l;
        let ln_det: f64 = 2.0 * l.diagonal().iter().map(|v| v.ln_libm()).sum::<f64>();
        scaled_data_into(data, layout, params, &mut f.l_inv_yhat);
        let yhat = &mut f.l_inv_yhat;
        // tr(Ŷᵀ K⁻¹ Ŷ) = ‖L⁻¹ Ŷ‖².
        solve_lower_for_target(l, yhat, &mut f.tiles);
        let quad = yhat.norm_squared();
        let sum_ln_w: f64 = (0..layout.dims).map(|d| params[layout.ln_w(d)]).sum();
        let data_term = 0.5 * dims * ln_det + 0.5 * quad - n as f64 * sum_ln_w
            + 0.5 * n as f64 * dims * (2.0 * std::f64::consts::PI).ln_libm();
        data_term + prior
    } else {
        f64::INFINITY
    };
    f.value = if value.is_finite() {
        value
    } else {
        f64::INFINITY
    };
    f.params.clear();
    f.params.extend_from_slice(params);
    f.valid = true;
}

/// Ŷ = Y W into `out`.
fn scaled_data_into(data: &MgpmData, layout: &Layout, params: &[f64], out: &mut DMatrix<f64>) {
    ensure_shape(out, data.y.nrows(), data.y.ncols());
    let rows = data.y.nrows().max(1);
    let columns = out.as_mut_slice().chunks_exact_mut(rows);
    for (d, (column, y)) in columns
        .zip(data.y.as_slice().chunks_exact(rows))
        .enumerate()
    {
        let w = params[layout.ln_w(d)].exp_libm();
        for (v, y) in column.iter_mut().zip(y) {
            *v = y * w;
        }
    }
}

/// Fills `grad` (method.md §1.6). Returns false if a number went bad.
#[allow(clippy::too_many_arguments)]
fn gradient_from(
    data: &MgpmData,
    layout: &Layout,
    priors: &Priors,
    runs: &MotionRuns,
    params: &[f64],
    f: &Factored,
    scratch: &mut GradientScratch,
    grad: &mut [f64],
) -> bool {
    let n = data.rows();
    let m_count = layout.motions;
    let dims = data.dims() as f64;
    let raw_ln_gamma = params[layout.ln_gamma()];
    let raw_ln_beta = params[layout.ln_beta()];
    let gamma = clamped_exp(raw_ln_gamma);
    let beta = clamped_exp(raw_ln_beta);

    scaled_data_into(data, layout, params, &mut scratch.yhat);
    let yhat = &scratch.yhat;
    if f.l_inv_yhat.shape() != yhat.shape() {
        return false;
    }
    g_and_b_into(
        &f.l,
        &f.l_inv_yhat,
        yhat,
        dims,
        ProductForm::FOR_TARGET,
        &mut scratch.products,
    );
    let (g, b) = (&scratch.products.g, &scratch.products.b);

    ensure_shape(&mut scratch.p, m_count, m_count);
    scratch.p.fill(0.0);
    scratch.d_phi.clear();
    scratch.d_phi.resize(n, 0.0);
    let mut sums = PairSums {
        d_ln_gamma: 0.0,
        p: &mut scratch.p,
        d_phi: &mut scratch.d_phi,
    };
    pair_sums(
        runs,
        &data.motion_of_row,
        &Phases {
            cos_phi: &f.cos_phi,
            sin_phi: &f.sin_phi,
            gamma,
        },
        &f.style_gram,
        g.as_slice(),
        f.r.as_slice(),
        &mut sums,
    );
    let d_ln_gamma = sums.d_ln_gamma;
    let p = &scratch.p;
    let d_phi = &scratch.d_phi;

    for mj in 0..m_count {
        for k in 0..layout.style_dim {
            let mut s = 0.0;
            for mk in 0..m_count {
                s += p[(mj, mk)] * params[layout.xi(mk, k)];
            }
            grad[layout.xi(mj, k)] = 2.0 * s + priors.style_weight * params[layout.xi(mj, k)];
        }
    }
    for ((&m, &t), &dphi) in data.motion_of_row.iter().zip(&data.frame_of_row).zip(d_phi) {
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
        let w = params[layout.ln_w(d)].exp_libm();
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

    use crate::motion::rng::SplitMix64;

    /// Three noisy periodic motions in two groups, D = 4.
    fn toy_data(stride: usize) -> MgpmData {
        let mut rng = SplitMix64::new(11);
        let specs = [(17usize, 0, 0.0), (15, 0, 0.6), (19, 1, -0.5)];
        let motions: Vec<DMatrix<f64>> = specs
            .iter()
            .map(|&(frames, group, phase0)| {
                DMatrix::from_fn(frames, 4, |t, d| {
                    let phi = phase0 + 2.0 * PI * t as f64 / frames as f64;
                    (phi + d as f64).sin_libm()
                        + 0.3 * group as f64 * (d as f64)
                        + 0.05 * rng.symmetric()
                })
            })
            .collect();
        let groups: Vec<usize> = specs.iter().map(|s| s.1).collect();
        MgpmData::new(&motions, &groups, stride).unwrap()
    }

    fn generic_params(layout: &Layout, seed: u64) -> Vec<f64> {
        let mut rng = SplitMix64::new(seed);
        let mut p = vec![0.0; layout.len()];
        for m in 0..layout.motions {
            for k in 0..layout.style_dim {
                p[layout.xi(m, k)] = if k == 0 { 1.0 } else { 0.0 } + 0.3 * rng.symmetric();
            }
            p[layout.theta0(m)] = 0.5 * rng.symmetric();
            p[layout.dtheta(m)] = 0.35 + 0.05 * rng.symmetric();
        }
        p[layout.ln_gamma()] = 0.2 * rng.symmetric();
        p[layout.ln_beta()] = 2.0 + 0.2 * rng.symmetric();
        for d in 0..layout.dims {
            p[layout.ln_w(d)] = 0.3 * rng.symmetric();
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
