//! Prediction with a factored training covariance (`gpfwd`, method.md §4.5):
//!
//! ```text
//! mean:      y*_d = k*ᵀ C⁻¹ t_d,            k*_n = c(x*, x_n) + exp(bias)
//! variance:  σ*²  = exp(fpar) + exp(bias) − k*ᵀ C⁻¹ k*   (no noise term)
//! ```
//!
//! Targets are not centred: the `exp(bias)` kernel stands for the offset.
//! The variance uses `‖L⁻¹ k*‖²`, one triangular solve per test point.

use nalgebra::{DMatrix, DVector};

use super::cholesky::{Cholesky, JitterReport};
use super::error::GpError;
use super::fit::fit_data;
use super::sqexp::{cross_covariance, GpParams, Natural, TrainingInputs};

/// A trained GP (or several outputs sharing one covariance) ready to
/// predict: `C` factored once, `C⁻¹ T` kept.
#[derive(Clone, Debug)]
pub struct GpPredictor {
    x_train: DMatrix<f64>,
    nat: Natural,
    chol: Cholesky,
    alpha: DMatrix<f64>,
    jitter: JitterReport,
}

impl GpPredictor {
    pub(crate) fn new(
        inputs: &TrainingInputs,
        targets: &DMatrix<f64>,
        params: &GpParams,
    ) -> Result<GpPredictor, GpError> {
        let fit = fit_data(inputs, targets, params)?;
        Ok(GpPredictor {
            x_train: inputs.x().clone(),
            nat: fit.nat,
            chol: fit.chol,
            alpha: fit.alpha,
            jitter: fit.jitter,
        })
    }

    pub fn nin(&self) -> usize {
        self.x_train.ncols()
    }

    /// Outputs predicted together (1 for a single NETLAB GP).
    pub fn outputs(&self) -> usize {
        self.alpha.ncols()
    }

    /// Training inputs, `n × nin`.
    pub(crate) fn x_train(&self) -> &DMatrix<f64> {
        &self.x_train
    }

    /// The hyperparameters out of log space.
    pub(crate) fn natural(&self) -> &Natural {
        &self.nat
    }

    /// `C⁻¹ T`, `n × outputs`.
    pub(crate) fn alpha(&self) -> &DMatrix<f64> {
        &self.alpha
    }

    /// The jitter the training covariance needed.
    pub fn jitter(&self) -> JitterReport {
        self.jitter
    }

    fn check_input(&self, x_star: &[f64]) -> Result<(), GpError> {
        if x_star.len() != self.nin() {
            return Err(GpError::Shape {
                what: "GP test input (dimension)",
                expected: self.nin(),
                found: x_star.len(),
            });
        }
        if x_star.iter().any(|v| !v.is_finite()) {
            return Err(GpError::NonFinite {
                what: "GP test input",
            });
        }
        Ok(())
    }

    fn check_out(&self, out: &[f64]) -> Result<(), GpError> {
        if out.len() != self.outputs() {
            return Err(GpError::Shape {
                what: "GP prediction output buffer",
                expected: self.outputs(),
                found: out.len(),
            });
        }
        Ok(())
    }

    fn k_star(&self, x_star: &[f64]) -> Vec<f64> {
        let mut k = vec![0.0; self.x_train.nrows()];
        cross_covariance(&self.x_train, &self.nat, x_star, &mut k);
        k
    }

    fn means_from_k(&self, k: &[f64], out: &mut [f64]) {
        for (d, o) in out.iter_mut().enumerate() {
            *o = self.alpha.column(d).iter().zip(k).map(|(a, k)| a * k).sum();
        }
    }

    /// Predictive means at one input, one per output.
    pub fn mean_into(&self, x_star: &[f64], out: &mut [f64]) -> Result<(), GpError> {
        self.check_input(x_star)?;
        self.check_out(out)?;
        let k = self.k_star(x_star);
        self.means_from_k(&k, out);
        Ok(())
    }

    /// Predictive means into `out` and the (shared) predictive variance.
    pub fn mean_var_into(&self, x_star: &[f64], out: &mut [f64]) -> Result<f64, GpError> {
        self.check_input(x_star)?;
        self.check_out(out)?;
        let mut k = self.k_star(x_star);
        self.means_from_k(&k, out);
        self.chol.solve_lower_slice(&mut k);
        let explained: f64 = k.iter().map(|v| v * v).sum();
        Ok(self.nat.fpar + self.nat.bias - explained)
    }

    /// Means (`rows × outputs`) and variances at the rows of `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> Result<(DMatrix<f64>, DVector<f64>), GpError> {
        let rows = x.nrows();
        let mut mean = DMatrix::zeros(rows, self.outputs());
        let mut var = DVector::zeros(rows);
        let mut x_star = vec![0.0; x.ncols()];
        let mut out = vec![0.0; self.outputs()];
        for r in 0..rows {
            for (c, v) in x_star.iter_mut().enumerate() {
                *v = x[(r, c)];
            }
            var[r] = self.mean_var_into(&x_star, &mut out)?;
            for (d, o) in out.iter().enumerate() {
                mean[(r, d)] = *o;
            }
        }
        Ok((mean, var))
    }
}
