//! NETLAB's `'sqexp'` covariance (`gpcovarf`, `gpcovarp`, `gpcovar`) and
//! its hyperparameters (method.md §4.1-4.2).
//!
//! All hyperparameters live in log space, packed as
//! `[bias, noise, inweights..., fpar]` (`gppak`):
//!
//! ```text
//! c(x, x') = exp(fpar − ½ Σ_l exp(inweights_l) (x_l − x'_l)²)
//! C_nn'    = c(x_n, x_n') + exp(bias) + δ_nn' (min_noise + exp(noise))
//! ```
//!
//! With [`Widths::Tied`] one inweight serves every input (the paper's
//! single-μ kernel `exp(λ − μ‖q − q'‖²/2) + b`), packed `[bias, noise, iw, fpar]`.
//!
//! NETLAB forms `(x − x')²` by expanding `x² − 2xx' + x'²`; we difference
//! directly, which is exact on the diagonal and agrees to rounding elsewhere.

use crate::motion::math::Libm;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::cholesky::dot;
use super::error::GpError;

/// NETLAB's fixed `min_noise = sqrt(eps)`, always on the diagonal.
pub const MIN_NOISE: f64 = 1.490_116_119_384_765_6e-8;

/// One inverse width per input (ARD, NETLAB) or one shared by all.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Widths {
    Ard,
    Tied,
}

impl Widths {
    /// Length of the packed parameter vector for `nin` inputs.
    pub fn packed_len(self, nin: usize) -> usize {
        match self {
            Widths::Ard => nin + 3,
            Widths::Tied => 4,
        }
    }
}

/// Checked log-space hyperparameters: the right length and all finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GpParamsRepr", into = "GpParamsRepr")]
pub struct GpParams {
    nin: usize,
    widths: Widths,
    packed: Vec<f64>,
}

/// The stored form; deserialising goes back through [`GpParams::from_packed`].
#[derive(Serialize, Deserialize)]
struct GpParamsRepr {
    nin: usize,
    widths: Widths,
    packed: Vec<f64>,
}

impl TryFrom<GpParamsRepr> for GpParams {
    type Error = GpError;
    fn try_from(r: GpParamsRepr) -> Result<Self, GpError> {
        GpParams::from_packed(&r.packed, r.nin, r.widths)
    }
}

impl From<GpParams> for GpParamsRepr {
    fn from(p: GpParams) -> Self {
        GpParamsRepr {
            nin: p.nin,
            widths: p.widths,
            packed: p.packed,
        }
    }
}

impl GpParams {
    /// All log-parameters 0, as NETLAB's `gp()` initialises them.
    pub fn zeros(nin: usize, widths: Widths) -> GpParams {
        GpParams {
            nin,
            widths,
            packed: vec![0.0; widths.packed_len(nin)],
        }
    }

    /// Unpacks `[bias, noise, inweights..., fpar]` (`gpunpak`), checking it.
    pub fn from_packed(packed: &[f64], nin: usize, widths: Widths) -> Result<GpParams, GpError> {
        let expected = widths.packed_len(nin);
        if packed.len() != expected {
            return Err(GpError::Shape {
                what: "packed GP hyperparameters",
                expected,
                found: packed.len(),
            });
        }
        if packed.iter().any(|v| !v.is_finite()) {
            return Err(GpError::NonFinite {
                what: "GP hyperparameters",
            });
        }
        Ok(GpParams {
            nin,
            widths,
            packed: packed.to_vec(),
        })
    }

    /// `gppak`: `[bias, noise, inweights..., fpar]`.
    pub fn packed(&self) -> &[f64] {
        &self.packed
    }

    pub fn nin(&self) -> usize {
        self.nin
    }

    pub fn widths(&self) -> Widths {
        self.widths
    }

    pub fn bias(&self) -> f64 {
        self.packed[0]
    }

    pub fn noise(&self) -> f64 {
        self.packed[1]
    }

    /// The stored inweights: `nin` of them (ARD) or one (tied).
    pub fn inweights(&self) -> &[f64] {
        let len = self.packed.len();
        &self.packed[2..len - 1]
    }

    pub fn fpar(&self) -> f64 {
        self.packed[self.packed.len() - 1]
    }

    /// `exp` of every log-parameter, failing when one overflows (NETLAB
    /// would go on with Inf and end in NaN).
    pub(crate) fn natural(&self) -> Result<Natural, GpError> {
        let overflow = GpError::NonFinite {
            what: "exp(GP hyperparameters)",
        };
        let bias = finite(self.bias().exp_libm()).ok_or(overflow.clone())?;
        let noise = finite(self.noise().exp_libm()).ok_or(overflow.clone())?;
        let fpar = finite(self.fpar().exp_libm()).ok_or(overflow.clone())?;
        let mut scales = Vec::with_capacity(self.inweights().len());
        for iw in self.inweights() {
            scales.push(finite(iw.exp_libm()).ok_or(overflow.clone())?);
        }
        Ok(Natural {
            bias,
            noise,
            fpar,
            ln_fpar: self.fpar(),
            scales,
        })
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Hyperparameters out of log space.
#[derive(Clone, Debug)]
pub(crate) struct Natural {
    /// `exp(bias)`.
    pub bias: f64,
    /// `exp(noise)`, without min_noise.
    pub noise: f64,
    /// `exp(fpar)`: `c(x, x)`.
    pub fpar: f64,
    /// `fpar` itself: `c = exp(fpar − ½ z)` as gpcovarf writes it.
    pub ln_fpar: f64,
    /// `exp(inweights)`: `nin` of them, or one when tied.
    pub scales: Vec<f64>,
}

/// The training inputs with every pairwise squared difference computed
/// once, so each evaluation of `C` and of its derivatives is a weighted sum.
///
/// Pairs `(i, j)`, `i > j`, run column by column of the lower triangle;
/// each pair's `nin` differences are contiguous (`sq_diffs`, read by the
/// covariance as one dot product per pair), and each input's differences
/// over all pairs are contiguous too (`sq_diffs_by_input`, read by the ARD
/// gradient as one dot product per input: accumulating per pair instead
/// reloads and stores all `nin` sums for every pair).
#[derive(Clone, Debug)]
pub struct TrainingInputs {
    x: DMatrix<f64>,
    sq_diffs: Vec<f64>,
    sq_diffs_by_input: Vec<f64>,
    sq_dists: Vec<f64>,
}

impl TrainingInputs {
    /// `x`: one row per training point. Fails on non-finite inputs.
    pub fn new(x: DMatrix<f64>) -> Result<TrainingInputs, GpError> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(GpError::NonFinite {
                what: "GP training inputs",
            });
        }
        let (n, nin) = x.shape();
        let pairs = n * n.saturating_sub(1) / 2;
        let mut sq_diffs = Vec::with_capacity(pairs * nin);
        let mut sq_dists = Vec::with_capacity(pairs);
        for j in 0..n {
            for i in j + 1..n {
                let mut total = 0.0;
                for l in 0..nin {
                    let d = x[(i, l)] - x[(j, l)];
                    sq_diffs.push(d * d);
                    total += d * d;
                }
                sq_dists.push(total);
            }
        }
        let mut sq_diffs_by_input = vec![0.0; pairs * nin];
        for (p, diffs) in sq_diffs.chunks_exact(nin.max(1)).enumerate() {
            for (l, d) in diffs.iter().enumerate() {
                sq_diffs_by_input[l * pairs + p] = *d;
            }
        }
        Ok(TrainingInputs {
            x,
            sq_diffs,
            sq_diffs_by_input,
            sq_dists,
        })
    }

    pub fn x(&self) -> &DMatrix<f64> {
        &self.x
    }

    pub fn n(&self) -> usize {
        self.x.nrows()
    }

    pub fn nin(&self) -> usize {
        self.x.ncols()
    }

    /// Squared differences of pair `p`, one per input.
    pub(crate) fn pair_sq_diffs(&self, p: usize) -> &[f64] {
        let nin = self.nin();
        &self.sq_diffs[p * nin..(p + 1) * nin]
    }

    /// Squared differences of input `l` over every pair, in pair order.
    pub(crate) fn input_sq_diffs(&self, l: usize) -> &[f64] {
        let pairs = self.sq_dists.len();
        &self.sq_diffs_by_input[l * pairs..(l + 1) * pairs]
    }

    /// `Σ_l (x_il − x_jl)²` of pair `p`.
    pub(crate) fn pair_sq_dist(&self, p: usize) -> f64 {
        self.sq_dists[p]
    }

    /// Fills `cov` with the training matrix `C` (`gpcovar`) and `cf_pairs`
    /// with the function part `c` of each off-diagonal pair, which the
    /// gradient reuses. The diagonal function part is `exp(fpar)`.
    pub(crate) fn covariance(
        &self,
        nat: &Natural,
        cov: &mut DMatrix<f64>,
        cf_pairs: &mut Vec<f64>,
    ) {
        let n = self.n();
        if cov.shape() != (n, n) {
            *cov = DMatrix::zeros(n, n);
        }
        cf_pairs.clear();
        let ln_fpar = nat.ln_fpar;
        // Exponents of every pair first, then one vectorised exp pass
        // (`fastexp`, within 4 ulp of libm; a libm call per pair kept this
        // loop scalar and is software in wasm), then the scatter into C.
        cf_pairs.extend(
            (0..self.sq_dists.len())
                .map(|p| ln_fpar - 0.5 * weighted_sq_dist(self, p, &nat.scales)),
        );
        crate::motion::fastexp::exp_in_place(cf_pairs);
        let mut p = 0;
        for j in 0..n {
            cov[(j, j)] = nat.fpar + nat.bias + (MIN_NOISE + nat.noise);
            for i in j + 1..n {
                let v = cf_pairs[p] + nat.bias;
                cov[(i, j)] = v;
                cov[(j, i)] = v;
                p += 1;
            }
        }
    }
}

/// `Σ_l exp(inweights_l) (x_il − x_jl)²` for pair `p`.
fn weighted_sq_dist(inputs: &TrainingInputs, p: usize, scales: &[f64]) -> f64 {
    if scales.len() == 1 {
        scales[0] * inputs.pair_sq_dist(p)
    } else {
        dot(inputs.pair_sq_diffs(p), scales)
    }
}

/// `k*_n = c(x*, x_n) + exp(bias)` for one test row (`gpcovarp` row).
pub(crate) fn cross_covariance(x: &DMatrix<f64>, nat: &Natural, x_star: &[f64], out: &mut [f64]) {
    let ln_fpar = nat.ln_fpar;
    for (n, k) in out.iter_mut().enumerate() {
        let mut z = 0.0;
        for (l, xs) in x_star.iter().enumerate() {
            let d = xs - x[(n, l)];
            let s = if nat.scales.len() == 1 {
                nat.scales[0]
            } else {
                nat.scales[l]
            };
            z += s * d * d;
        }
        *k = (ln_fpar - 0.5 * z).exp_libm() + nat.bias;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs() -> TrainingInputs {
        TrainingInputs::new(DMatrix::from_row_slice(
            3,
            2,
            &[0.0, 0.0, 1.0, 0.5, -0.5, 2.0],
        ))
        .unwrap()
    }

    #[test]
    fn packing_order_is_bias_noise_inweights_fpar() {
        let p = GpParams::from_packed(&[1.0, 2.0, 3.0, 4.0, 5.0], 2, Widths::Ard).unwrap();
        assert_eq!(
            (p.bias(), p.noise(), p.inweights(), p.fpar()),
            (1.0, 2.0, &[3.0, 4.0][..], 5.0)
        );
        let t = GpParams::from_packed(&[1.0, 2.0, 3.0, 5.0], 7, Widths::Tied).unwrap();
        assert_eq!((t.inweights(), t.fpar(), t.nin()), (&[3.0][..], 5.0, 7));
    }

    #[test]
    fn params_reject_wrong_length_and_non_finite() {
        let e = GpParams::from_packed(&[0.0; 4], 2, Widths::Ard).unwrap_err();
        assert_eq!(e.code(), "gp.shape");
        let e = GpParams::from_packed(&[0.0, f64::NAN, 0.0, 0.0], 2, Widths::Tied).unwrap_err();
        assert_eq!(e.code(), "gp.non_finite");
        let big = GpParams::from_packed(&[0.0, 0.0, 800.0, 0.0], 2, Widths::Tied).unwrap();
        assert_eq!(big.natural().unwrap_err().code(), "gp.non_finite");
    }

    #[test]
    fn params_round_trip_through_json_and_are_checked_on_load() {
        let p = GpParams::from_packed(&[0.1, -2.0, 0.5, 0.25, 0.3], 2, Widths::Ard).unwrap();
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<GpParams>(&json).unwrap(), p);
        let bad = r#"{"nin":2,"widths":"Ard","packed":[0.0]}"#;
        assert!(serde_json::from_str::<GpParams>(bad).is_err());
    }

    #[test]
    fn covariance_matches_the_netlab_formula() {
        let set = inputs();
        let p = GpParams::from_packed(&[-1.0, -2.0, 0.3, -0.4, 0.2], 2, Widths::Ard).unwrap();
        let nat = p.natural().unwrap();
        let mut cov = DMatrix::zeros(0, 0);
        let mut cf = Vec::new();
        set.covariance(&nat, &mut cov, &mut cf);
        let x = set.x();
        for i in 0..3 {
            for j in 0..3 {
                let z: f64 = (0..2)
                    .map(|l| p.inweights()[l].exp_libm() * (x[(i, l)] - x[(j, l)]).powi(2))
                    .sum();
                let mut expect = (p.fpar() - 0.5 * z).exp_libm() + p.bias().exp_libm();
                if i == j {
                    expect += MIN_NOISE + p.noise().exp_libm();
                }
                assert!((cov[(i, j)] - expect).abs() < 1e-15 * expect.abs());
            }
        }
        assert_eq!(cf.len(), 3);
        let mut k = vec![0.0; 3];
        cross_covariance(set.x(), &nat, &[1.0, 0.5], &mut k);
        // Test point equals training row 1: k is that row of C minus noise.
        let expect = cov[(1, 1)] - MIN_NOISE - p.noise().exp_libm();
        assert!((k[1] - expect).abs() < 1e-15);
        assert!((k[0] - cov[(1, 0)]).abs() < 1e-15);
    }

    #[test]
    fn tied_widths_equal_ard_with_all_inweights_equal() {
        let set = inputs();
        let ard = GpParams::from_packed(&[-1.0, -2.0, 0.3, 0.3, 0.2], 2, Widths::Ard).unwrap();
        let tied = GpParams::from_packed(&[-1.0, -2.0, 0.3, 0.2], 2, Widths::Tied).unwrap();
        let (mut ca, mut ct) = (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0));
        let mut cf = Vec::new();
        set.covariance(&ard.natural().unwrap(), &mut ca, &mut cf);
        set.covariance(&tied.natural().unwrap(), &mut ct, &mut cf);
        assert!((ca - ct).amax() < 1e-15);
    }

    #[test]
    fn non_finite_training_inputs_are_rejected() {
        let x = DMatrix::from_row_slice(2, 1, &[0.0, f64::INFINITY]);
        assert_eq!(TrainingInputs::new(x).unwrap_err().code(), "gp.non_finite");
    }
}
