//! Predictive means of many GPs at many test rows as matrix products (the
//! filter's `prepare`: every frame of a clip through every output's GP).
//!
//! Per GP and test row, the kernel needs `z_n = Σ_l s_l (x*_l − x_nl)²` for
//! every training row `n`. Expanded,
//!
//! ```text
//! z_n = Σ_l s_l x*_l²  −  2 Σ_l x*_l (s_l x_nl)  +  Σ_l s_l x_nl²
//! ```
//!
//! and the middle term for all test rows, GPs and training rows is one
//! product `X* · B`, `B`'s columns being `s ⊙ x_n`, which a blocked GEMM
//! does several times faster than per-row differences (the paper preset
//! asks 63 ARD GPs × 35 training rows × 63 inputs per frame). The first
//! term is `(X* ∘ X*) · S` with `S`'s columns the GPs' scales.
//!
//! Rounding: inputs are centred on the training mean first (distances do
//! not change), so the expansion cancels at the size of the pose
//! deviations, not of the poses: `z` is off by about `eps · Σ s (x − x̄)²`
//! absolute, and clamped at 0. [`BatchMeans::means`] agrees with
//! [`GpPredictor::mean_into`] to rounding: within `1e-13 Σ_n |α_n| k_max`,
//! the scale at which both forms round (tested).

use nalgebra::DMatrix;

use super::error::GpError;
use super::multi::MultiGpPredictor;
use super::predict::GpPredictor;
use super::product::product;

/// Test rows handled per block: bounds the scratch (`BLOCK_ROWS × Σ n`
/// values) and keeps it in cache.
const BLOCK_ROWS: usize = 64;

#[derive(Clone, Debug)]
struct Part {
    /// This GP's first column in `BatchMeans::b`.
    col: usize,
    /// Training rows.
    n: usize,
    /// `Σ_l s_l (x_nl − x̄_l)²` per training row.
    sq_norms: Vec<f64>,
    ln_fpar: f64,
    /// `exp(bias)`.
    bias: f64,
    /// `C⁻¹ T`, column-major `n × outputs` (as the predictor keeps it).
    alpha: DMatrix<f64>,
    /// First output column this GP writes.
    out: usize,
}

/// Several single- or multi-output GPs over the same inputs, laid out for
/// batched prediction. Outputs come in the order of the predictors given.
#[derive(Clone, Debug)]
pub struct BatchMeans {
    nin: usize,
    outputs: usize,
    /// The centre subtracted from every input (the first GP's training mean).
    centre: Vec<f64>,
    /// `nin × Σ n`: column `(part, n)` is `s_part ⊙ (x_n − x̄)`.
    b: DMatrix<f64>,
    /// `nin × parts`: each GP's per-input scales (a tied scale repeated).
    scales: DMatrix<f64>,
    parts: Vec<Part>,
}

impl BatchMeans {
    /// Lays out `predictors` (all with the same `nin`).
    pub fn new(predictors: &[GpPredictor]) -> Result<BatchMeans, GpError> {
        let nin = predictors.first().map_or(0, |p| p.nin());
        if let Some(p) = predictors.iter().find(|p| p.nin() != nin) {
            return Err(GpError::Shape {
                what: "batched GPs (input dimension)",
                expected: nin,
                found: p.nin(),
            });
        }
        let centre: Vec<f64> = predictors.first().map_or_else(Vec::new, |p| {
            p.x_train()
                .column_iter()
                .map(|c| c.mean())
                .collect::<Vec<f64>>()
        });
        let total: usize = predictors.iter().map(|p| p.x_train().nrows()).sum();
        let mut b = DMatrix::zeros(nin, total);
        let mut scales = DMatrix::zeros(nin, predictors.len());
        let mut parts = Vec::with_capacity(predictors.len());
        let (mut col, mut out) = (0, 0);
        for (k, p) in predictors.iter().enumerate() {
            let nat = p.natural();
            for l in 0..nin {
                scales[(l, k)] = if nat.scales.len() == 1 {
                    nat.scales[0]
                } else {
                    nat.scales[l]
                };
            }
            let x = p.x_train();
            let n = x.nrows();
            let mut sq_norms = vec![0.0; n];
            for (r, sq) in sq_norms.iter_mut().enumerate() {
                for l in 0..nin {
                    let d = x[(r, l)] - centre[l];
                    let s = scales[(l, k)];
                    b[(l, col + r)] = s * d;
                    *sq += s * d * d;
                }
            }
            parts.push(Part {
                col,
                n,
                sq_norms,
                ln_fpar: nat.ln_fpar,
                bias: nat.bias,
                alpha: p.alpha().clone(),
                out,
            });
            col += n;
            out += p.outputs();
        }
        Ok(BatchMeans {
            nin,
            outputs: out,
            centre,
            b,
            scales,
            parts,
        })
    }

    /// [`BatchMeans::new`] over a multi-output predictor's GPs.
    pub fn from_multi(multi: &MultiGpPredictor) -> Result<BatchMeans, GpError> {
        BatchMeans::new(multi.parts())
    }

    pub fn nin(&self) -> usize {
        self.nin
    }

    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// Predictive means at `rows` test inputs: `x` is `rows × nin`
    /// row-major, `out` is `rows × outputs` row-major.
    pub fn means(&self, x: &[f64], rows: usize, out: &mut [f64]) -> Result<(), GpError> {
        if x.len() != rows * self.nin {
            return Err(GpError::Shape {
                what: "batched GP test inputs (rows × nin)",
                expected: rows * self.nin,
                found: x.len(),
            });
        }
        if out.len() != rows * self.outputs {
            return Err(GpError::Shape {
                what: "batched GP prediction buffer (rows × outputs)",
                expected: rows * self.outputs,
                found: out.len(),
            });
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(GpError::NonFinite {
                what: "GP test input",
            });
        }
        let mut scratch = BlockScratch::default();
        let mut start = 0;
        while start < rows {
            let block = BLOCK_ROWS.min(rows - start);
            self.block_means(
                &x[start * self.nin..(start + block) * self.nin],
                block,
                &mut out[start * self.outputs..(start + block) * self.outputs],
                &mut scratch,
            );
            start += block;
        }
        Ok(())
    }

    fn block_means(&self, x: &[f64], rows: usize, out: &mut [f64], scratch: &mut BlockScratch) {
        let nin = self.nin;
        // Column-major and padded to whole lanes for `product`; the pad
        // rows are zeros and never read back.
        let stride = rows.div_ceil(4) * 4;
        let BlockScratch {
            centred,
            squares,
            cross,
            own,
        } = scratch;
        centred.clear();
        centred.resize(stride * nin, 0.0);
        for (l, column) in centred.chunks_exact_mut(stride).enumerate() {
            for (f, v) in column[..rows].iter_mut().enumerate() {
                *v = x[f * nin + l] - self.centre[l];
            }
        }
        squares.clear();
        squares.extend(centred.iter().map(|v| v * v));
        product(
            centred,
            stride,
            self.b.as_slice(),
            nin,
            self.b.ncols(),
            cross,
        );
        product(
            squares,
            stride,
            self.scales.as_slice(),
            nin,
            self.scales.ncols(),
            own,
        );
        let mut k = vec![0.0; rows];
        // Per GP, its outputs' means for the block, column by column.
        let mut acc = Vec::new();
        for (pi, part) in self.parts.iter().enumerate() {
            let outs = part.alpha.ncols();
            acc.clear();
            acc.resize(rows * outs, 0.0);
            let own = &own[pi * stride..pi * stride + rows];
            for n in 0..part.n {
                let col = part.col + n;
                let cross = &cross[col * stride..col * stride + rows];
                let sq = part.sq_norms[n];
                // Separate simple loops so each one vectorises.
                for ((k, &o), &c) in k.iter_mut().zip(own).zip(cross) {
                    *k = part.ln_fpar - 0.5 * (o - 2.0 * c + sq).max(0.0);
                }
                for k in k.iter_mut() {
                    *k = exp_vectorisable(*k) + part.bias;
                }
                for (d, column) in acc.chunks_exact_mut(rows).enumerate() {
                    let a = part.alpha[(n, d)];
                    for (m, &kf) in column.iter_mut().zip(&k) {
                        *m += a * kf;
                    }
                }
            }
            for (d, column) in acc.chunks_exact(rows).enumerate() {
                for (f, &m) in column.iter().enumerate() {
                    out[f * self.outputs + part.out + d] = m;
                }
            }
        }
    }
}

/// `block_means`'s buffers, reused across a call's blocks.
#[derive(Default)]
struct BlockScratch {
    /// The block's inputs minus the centre, column-major `stride × nin`.
    centred: Vec<f64>,
    /// Their squares, same layout.
    squares: Vec<f64>,
    /// `centred · B`, column-major `stride × Σ n`.
    cross: Vec<f64>,
    /// `squares · S`, column-major `stride × parts`.
    own: Vec<f64>,
}

/// The vectorisable `exp` now lives in [`crate::motion::fastexp`] (shared with the
/// GP and MGPM training kernels).
pub(crate) use crate::motion::fastexp::exp as exp_vectorisable;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gp::multi::{MultiGpConfig, MultiGpTrainer, OutputCoupling};
    use crate::gp::sqexp::Widths;
    use crate::motion::rng::symmetric_draws as lcg;

    fn trained(widths: Widths, coupling: OutputCoupling) -> MultiGpPredictor {
        let mut r = lcg(11);
        let (n, nin, outputs) = (14, 5, 3);
        // Offset inputs, like exp-map poses far from zero.
        let x = DMatrix::from_fn(n, nin, |_, l| 1.5 + l as f64 + 0.4 * r());
        let t = DMatrix::from_fn(n, outputs, |i, d| {
            (2.0 * x[(i, d)]).sin() + 0.1 * d as f64 + 0.01 * r()
        });
        let config = MultiGpConfig {
            widths,
            coupling,
            ..MultiGpConfig::default()
        };
        let mut trainer = MultiGpTrainer::new(x, t, config).unwrap();
        trainer.step(usize::MAX);
        trainer.finish().unwrap().0.predictor().unwrap()
    }

    #[test]
    fn batched_means_equal_per_row_means_to_rounding_of_the_weighted_sum() {
        for widths in [Widths::Ard, Widths::Tied] {
            for coupling in [
                OutputCoupling::Independent,
                OutputCoupling::SharedHyperparameters,
            ] {
                let multi = trained(widths, coupling);
                let batch = BatchMeans::from_multi(&multi).unwrap();
                let mut r = lcg(3);
                // More rows than a block, and a last block that is partial.
                let rows = BLOCK_ROWS + 37;
                let x: Vec<f64> = (0..rows * 5)
                    .map(|i| 1.5 + (i % 5) as f64 + 0.6 * r())
                    .collect();
                let mut out = vec![0.0; rows * 3];
                batch.means(&x, rows, &mut out).unwrap();
                // A mean is Σ_n α_n k_n with large α of both signs when the
                // noise is small, so rounding in k scales with Σ |α_n| k_max,
                // not with the mean: both forms round at that scale.
                let scale: Vec<f64> = (0..3)
                    .map(|d| {
                        let (p, col) = match coupling {
                            OutputCoupling::Independent => (&multi.parts()[d], 0),
                            OutputCoupling::SharedHyperparameters => (&multi.parts()[0], d),
                        };
                        let k_max = p.natural().fpar + p.natural().bias;
                        p.alpha().column(col).iter().map(|a| a.abs()).sum::<f64>() * k_max
                    })
                    .collect();
                let mut one = vec![0.0; 3];
                for f in 0..rows {
                    multi.mean_into(&x[f * 5..(f + 1) * 5], &mut one).unwrap();
                    for d in 0..3 {
                        let got = out[f * 3 + d];
                        let tol = 1e-13 * scale[d].max(1.0);
                        assert!(
                            (got - one[d]).abs() <= tol,
                            "{widths:?} {coupling:?} row {f} out {d}: {got} vs {}",
                            one[d]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn batched_means_check_shapes_and_finite_inputs() {
        let batch =
            BatchMeans::from_multi(&trained(Widths::Tied, OutputCoupling::Independent)).unwrap();
        let mut out = vec![0.0; 6];
        assert_eq!(
            batch.means(&[0.0; 9], 2, &mut out).unwrap_err().code(),
            "gp.shape"
        );
        assert_eq!(
            batch
                .means(&[0.0; 10], 2, &mut out[..5])
                .unwrap_err()
                .code(),
            "gp.shape"
        );
        let mut x = [0.0; 10];
        x[7] = f64::NAN;
        assert_eq!(
            batch.means(&x, 2, &mut out).unwrap_err().code(),
            "gp.non_finite"
        );
    }
}
