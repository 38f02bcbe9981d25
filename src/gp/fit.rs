//! The data term of a NETLAB GP at one point: error (`gperr`) and gradient
//! (`gpgrad`), shared by training ([`super::objective`]), prediction
//! ([`super::predict`]) and the lockstep lanes (method.md §4.3-4.5).
//!
//! With `C` the training covariance, `T` the `n × m` targets (m = 1 for
//! NETLAB's single-output GP; m > 1 when outputs share hyperparameters and
//! so one `C`), `A = C⁻¹ T` and `Q = C⁻¹`:
//!
//! ```text
//! E      = ½ (m ln|C| + Σ_d t_dᵀ α_d) + E_prior           (no ln 2π term)
//! ∂E/∂p  = ½ Σ_ij R_ij (∂C/∂p)_ij + ∂E_prior/∂p,   R = m Q − A Aᵀ
//! ```
//!
//! which is `½ (tr(Q ∂C/∂p) − αᵀ ∂C/∂p α)` summed over outputs, taken as
//! elementwise sums so that no matrix product is formed per parameter:
//!
//! ```text
//! bias:  ½ e^bias Σ_ij R_ij          noise: ½ e^noise Σ_i R_ii
//! fpar:  ½ Σ_ij R_ij c_ij            iw_l:  −½ e^iw_l Σ_{i>j} R_ij c_ij (x_il − x_jl)²
//! ```
//!
//! (tied: the `iw` derivative is the sum of the per-input ones). One
//! Cholesky serves both `E` and `∂E` at a point.

use nalgebra::DMatrix;

use super::cholesky::{cholesky_with_jitter, dot, Cholesky, JitterReport};
use super::error::GpError;
use super::sqexp::{GpParams, Natural, TrainingInputs};

/// The data term at one point, kept so the gradient needs no refactoring.
#[derive(Clone, Debug)]
pub(crate) struct DataFit {
    pub e_data: f64,
    pub jitter: JitterReport,
    pub chol: Cholesky,
    /// `C⁻¹ T`, `n × m`.
    pub alpha: DMatrix<f64>,
    /// Function part `c` of each off-diagonal pair (see [`TrainingInputs`]).
    pub cf_pairs: Vec<f64>,
    pub nat: Natural,
}

pub(crate) fn fit_data(
    inputs: &TrainingInputs,
    targets: &DMatrix<f64>,
    params: &GpParams,
) -> Result<DataFit, GpError> {
    let nat = params.natural()?;
    let n = inputs.n();
    let mut cov = DMatrix::zeros(n, n);
    let mut cf_pairs = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    inputs.covariance(&nat, &mut cov, &mut cf_pairs);
    let (chol, jitter) = cholesky_with_jitter(&cov)?;
    let mut alpha = targets.clone();
    chol.solve_in_place(&mut alpha);
    let quad: f64 = targets.iter().zip(alpha.iter()).map(|(t, a)| t * a).sum();
    let e_data = 0.5 * (targets.ncols() as f64 * chol.ln_det() + quad);
    if !e_data.is_finite() {
        return Err(GpError::NonFinite { what: "GP error" });
    }
    Ok(DataFit {
        e_data,
        jitter,
        chol,
        alpha,
        cf_pairs,
        nat,
    })
}

impl DataFit {
    /// Writes `∂E_data/∂w` in packing order into `out`.
    pub(crate) fn data_gradient(&self, inputs: &TrainingInputs, out: &mut [f64]) {
        let q_matrix = self.chol.inverse();
        let q = q_matrix.as_slice();
        let n = inputs.n();
        let m = self.alpha.ncols();
        let mf = m as f64;
        // Rows of A = C⁻¹ T, contiguous, so (A Aᵀ)_ij is one dot product.
        let alpha_rows: Vec<f64> = self.alpha.transpose().as_slice().to_vec();
        let outer = |i: usize, j: usize| -> f64 {
            if m == 1 {
                alpha_rows[i] * alpha_rows[j]
            } else {
                dot(
                    &alpha_rows[i * m..(i + 1) * m],
                    &alpha_rows[j * m..(j + 1) * m],
                )
            }
        };
        let mut sum_diag = 0.0;
        for i in 0..n {
            sum_diag += mf * q[i * n + i] - outer(i, i);
        }
        let tied = self.nat.scales.len() == 1;
        let mut acc = vec![0.0; self.nat.scales.len()];
        let (mut sum_off, mut sum_off_cf) = (0.0, 0.0);
        // w_p = R_ij c_ij per pair, then one dot product per input (ARD).
        let mut weights = Vec::with_capacity(self.cf_pairs.len());
        let mut p = 0;
        for j in 0..n {
            for i in j + 1..n {
                let r = mf * q[j * n + i] - outer(i, j);
                let w = r * self.cf_pairs[p];
                sum_off += r;
                sum_off_cf += w;
                if tied {
                    acc[0] += w * inputs.pair_sq_dist(p);
                } else {
                    weights.push(w);
                }
                p += 1;
            }
        }
        if !tied {
            for (l, a) in acc.iter_mut().enumerate() {
                *a = dot(&weights, inputs.input_sq_diffs(l));
            }
        }
        let last = out.len() - 1;
        out[0] = 0.5 * self.nat.bias * (sum_diag + 2.0 * sum_off);
        out[1] = 0.5 * self.nat.noise * sum_diag;
        for (l, a) in acc.iter().enumerate() {
            out[2 + l] = -0.5 * self.nat.scales[l] * a;
        }
        out[last] = 0.5 * (self.nat.fpar * sum_diag + 2.0 * sum_off_cf);
    }
}
