//! NETLAB GP regression: error (`gperr`), gradient (`gpgrad`) and the
//! model type that training and prediction share (method.md §4.3-4.5).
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

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::cholesky::{cholesky_with_jitter, Cholesky, JitterReport};
use super::error::GpError;
use super::predict::GpPredictor;
use super::prior::Prior;
use super::scg::{Objective, Scg, ScgOptions, ScgStop};
use super::sqexp::{GpParams, Natural, TrainingInputs, Widths};

/// The data term at one point, kept so the gradient needs no refactoring.
#[derive(Clone, Debug)]
pub(crate) struct DataFit {
    pub e_data: f64,
    pub jitter: JitterReport,
    pub chol: Cholesky,
    /// `C⁻¹ T`, `n × m`.
    pub alpha: DMatrix<f64>,
    /// Function part `c` of each off-diagonal pair (see [`TrainingInputs`]).
    cf_pairs: Vec<f64>,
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
        let q = self.chol.inverse();
        let n = inputs.n();
        let m = self.alpha.ncols();
        let mf = m as f64;
        let alpha = &self.alpha;
        let outer = |i: usize, j: usize| -> f64 {
            if m == 1 {
                alpha[(i, 0)] * alpha[(j, 0)]
            } else {
                (0..m).map(|d| alpha[(i, d)] * alpha[(j, d)]).sum()
            }
        };
        let mut sum_diag = 0.0;
        for i in 0..n {
            sum_diag += mf * q[(i, i)] - outer(i, i);
        }
        let tied = self.nat.scales.len() == 1;
        let mut acc = vec![0.0; self.nat.scales.len()];
        let (mut sum_off, mut sum_off_cf) = (0.0, 0.0);
        let mut p = 0;
        for j in 0..n {
            for i in j + 1..n {
                let r = mf * q[(i, j)] - outer(i, j);
                let w = r * self.cf_pairs[p];
                sum_off += r;
                sum_off_cf += w;
                if tied {
                    acc[0] += w * inputs.pair_sq_dist(p);
                } else {
                    for (a, d) in acc.iter_mut().zip(inputs.pair_sq_diffs(p)) {
                        *a += w * d;
                    }
                }
                p += 1;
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

/// What the evaluations of one objective went through.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalStats {
    /// Covariance factorisations done (cache hits not counted).
    pub factorisations: usize,
    /// Points where the objective was reported as +inf.
    pub failures: usize,
    /// Factorisations that needed jitter, and the largest jitter used.
    pub jittered: usize,
    pub max_jitter: f64,
    pub last_failure: Option<GpError>,
}

impl EvalStats {
    pub(crate) fn absorb(&mut self, other: &EvalStats) {
        self.factorisations += other.factorisations;
        self.failures += other.failures;
        self.jittered += other.jittered;
        self.max_jitter = self.max_jitter.max(other.max_jitter);
        if other.last_failure.is_some() {
            self.last_failure.clone_from(&other.last_failure);
        }
    }
}

/// `E(w)` and `∂E/∂w` for SCG. The last point is cached: SCG asks for the
/// value and then the gradient at the same accepted point.
///
/// Numerical failure (overflow, an indefinite `C` after the jitter ladder)
/// makes the value +inf, so SCG rejects the step; the gradient there is
/// reported as zero, which SCG only uses for its curvature probe.
pub struct GpObjective<'a> {
    inputs: &'a TrainingInputs,
    targets: &'a DMatrix<f64>,
    widths: Widths,
    prior: &'a Prior,
    cache: Option<(Vec<f64>, Result<DataFit, GpError>)>,
    pub stats: EvalStats,
}

impl<'a> GpObjective<'a> {
    /// `targets`: `n × m`; `m > 1` shares one parameter vector across outputs.
    pub(crate) fn new(
        inputs: &'a TrainingInputs,
        targets: &'a DMatrix<f64>,
        widths: Widths,
        prior: &'a Prior,
    ) -> GpObjective<'a> {
        GpObjective {
            inputs,
            targets,
            widths,
            prior,
            cache: None,
            stats: EvalStats::default(),
        }
    }

    fn fit_at(&mut self, x: &[f64]) -> Result<&DataFit, &GpError> {
        let entry = match self.cache.take() {
            Some(entry) if entry.0.as_slice() == x => entry,
            _ => {
                let fit = GpParams::from_packed(x, self.inputs.nin(), self.widths)
                    .and_then(|params| fit_data(self.inputs, self.targets, &params));
                match &fit {
                    Ok(f) => {
                        self.stats.factorisations += 1;
                        if f.jitter.jitter_added > 0.0 {
                            self.stats.jittered += 1;
                            self.stats.max_jitter =
                                self.stats.max_jitter.max(f.jitter.jitter_added);
                        }
                    }
                    Err(e) => {
                        self.stats.failures += 1;
                        self.stats.last_failure = Some(e.clone());
                    }
                }
                (x.to_vec(), fit)
            }
        };
        self.cache.insert(entry).1.as_ref()
    }
}

impl Objective for GpObjective<'_> {
    fn value(&mut self, x: &[f64]) -> f64 {
        let prior = self.prior;
        match self.fit_at(x) {
            Ok(fit) => fit.e_data + prior.error(x),
            Err(_) => f64::INFINITY,
        }
    }

    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) {
        let (prior, inputs) = (self.prior, self.inputs);
        match self.fit_at(x) {
            Ok(fit) => {
                fit.data_gradient(inputs, grad);
                prior.add_gradient(x, grad);
            }
            Err(_) => grad.iter_mut().for_each(|g| *g = 0.0),
        }
    }
}

/// How one SCG run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainReport {
    pub stop: ScgStop,
    pub cycles: usize,
    pub f_evals: usize,
    pub g_evals: usize,
    /// NETLAB's `options(8)`.
    pub f_final: f64,
    pub stats: EvalStats,
}

impl TrainReport {
    pub(crate) fn from_scg(scg: &Scg, stats: EvalStats) -> TrainReport {
        TrainReport {
            stop: scg.stopped().unwrap_or(ScgStop::MaxCycles),
            cycles: scg.cycles(),
            f_evals: scg.f_evals,
            g_evals: scg.g_evals,
            f_final: scg.f_final(),
            stats,
        }
    }
}

/// `E` split as NETLAB's `gperr` returns it (the prior term already divided
/// by its variance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorParts {
    pub data: f64,
    pub prior: f64,
}

impl ErrorParts {
    pub fn total(&self) -> f64 {
        self.data + self.prior
    }
}

/// A single-output NETLAB GP: training data, hyperparameters and prior.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "GpModelRepr", into = "GpModelRepr")]
pub struct GpModel {
    inputs: TrainingInputs,
    targets: DMatrix<f64>,
    params: GpParams,
    prior: Prior,
}

#[derive(Serialize, Deserialize)]
struct GpModelRepr {
    x_train: StoredMatrix,
    t_train: Vec<f64>,
    params: GpParams,
    prior: Prior,
}

impl TryFrom<GpModelRepr> for GpModel {
    type Error = GpError;
    fn try_from(r: GpModelRepr) -> Result<GpModel, GpError> {
        GpModel::new(
            r.x_train.into_matrix()?,
            DVector::from_vec(r.t_train),
            r.params,
            r.prior,
        )
    }
}

impl From<GpModel> for GpModelRepr {
    fn from(m: GpModel) -> Self {
        GpModelRepr {
            x_train: StoredMatrix::from_matrix(m.inputs.x()),
            t_train: m.targets.as_slice().to_vec(),
            params: m.params,
            prior: m.prior,
        }
    }
}

/// Checks training data shapes and values shared by every GP model.
pub(crate) fn check_training(
    x_train: &DMatrix<f64>,
    t_rows: usize,
    t_train: &[f64],
) -> Result<(), GpError> {
    if x_train.nrows() == 0 {
        return Err(GpError::Invalid {
            name: "x_train",
            reason: "no training points".into(),
        });
    }
    if t_rows != x_train.nrows() {
        return Err(GpError::Shape {
            what: "GP targets (rows = training points)",
            expected: x_train.nrows(),
            found: t_rows,
        });
    }
    if t_train.iter().any(|v| !v.is_finite()) {
        return Err(GpError::NonFinite {
            what: "GP training targets",
        });
    }
    Ok(())
}

/// Checks that `params` fits inputs of width `nin` and the prior.
pub(crate) fn check_params(params: &GpParams, nin: usize, prior: &Prior) -> Result<(), GpError> {
    if params.nin() != nin {
        return Err(GpError::Shape {
            what: "GP hyperparameters (input dimension)",
            expected: nin,
            found: params.nin(),
        });
    }
    prior.check(params.packed().len())
}

impl GpModel {
    /// `x_train`: one row per point; `t_train`: one target per point.
    pub fn new(
        x_train: DMatrix<f64>,
        t_train: DVector<f64>,
        params: GpParams,
        prior: Prior,
    ) -> Result<GpModel, GpError> {
        check_training(&x_train, t_train.len(), t_train.as_slice())?;
        check_params(&params, x_train.ncols(), &prior)?;
        let n = t_train.len();
        Ok(GpModel {
            inputs: TrainingInputs::new(x_train)?,
            targets: DMatrix::from_column_slice(n, 1, t_train.as_slice()),
            params,
            prior,
        })
    }

    pub fn x_train(&self) -> &DMatrix<f64> {
        self.inputs.x()
    }

    pub fn t_train(&self) -> &[f64] {
        self.targets.as_slice()
    }

    pub fn params(&self) -> &GpParams {
        &self.params
    }

    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    pub fn set_params(&mut self, params: GpParams) -> Result<(), GpError> {
        check_params(&params, self.inputs.nin(), &self.prior)?;
        self.params = params;
        Ok(())
    }

    /// `gperr`: data and prior parts.
    pub fn error_parts(&self) -> Result<ErrorParts, GpError> {
        let fit = fit_data(&self.inputs, &self.targets, &self.params)?;
        Ok(ErrorParts {
            data: fit.e_data,
            prior: self.prior.error(self.params.packed()),
        })
    }

    /// `gperr`: the negative log posterior SCG minimises.
    pub fn error(&self) -> Result<f64, GpError> {
        self.error_parts().map(|p| p.total())
    }

    /// `gpgrad`, in packing order.
    pub fn gradient(&self) -> Result<Vec<f64>, GpError> {
        let fit = fit_data(&self.inputs, &self.targets, &self.params)?;
        let mut g = vec![0.0; self.params.packed().len()];
        fit.data_gradient(&self.inputs, &mut g);
        self.prior.add_gradient(self.params.packed(), &mut g);
        Ok(g)
    }

    /// The SCG objective over this model's data and prior.
    pub fn objective(&self) -> GpObjective<'_> {
        GpObjective::new(
            &self.inputs,
            &self.targets,
            self.params.widths(),
            &self.prior,
        )
    }

    /// `netopt(net, options, x, t, 'scg')` from the current parameters;
    /// bounded by `options.max_cycles` (use [`super::multi::MultiGpTrainer`]
    /// to step and cancel).
    pub fn train(&mut self, options: ScgOptions) -> Result<TrainReport, GpError> {
        let (scg, stats) = {
            let mut objective = self.objective();
            let mut scg = Scg::new(&mut objective, self.params.packed().to_vec(), options);
            scg.run(&mut objective);
            (scg, objective.stats)
        };
        self.params = GpParams::from_packed(scg.x(), self.inputs.nin(), self.params.widths())?;
        Ok(TrainReport::from_scg(&scg, stats))
    }

    /// Factors `C` once for many predictions.
    pub fn predictor(&self) -> Result<GpPredictor, GpError> {
        GpPredictor::new(&self.inputs, &self.targets, &self.params)
    }

    /// `gpfwd`: predictive means and variances (no noise term) at the rows of `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> Result<(DVector<f64>, DVector<f64>), GpError> {
        let (mean, var) = self.predictor()?.predict(x)?;
        Ok((mean.column(0).into_owned(), var))
    }
}

/// A matrix as stored in files: row-major, with its shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct StoredMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl StoredMatrix {
    pub(crate) fn from_matrix(m: &DMatrix<f64>) -> StoredMatrix {
        StoredMatrix {
            rows: m.nrows(),
            cols: m.ncols(),
            data: m.transpose().as_slice().to_vec(),
        }
    }

    pub(crate) fn into_matrix(self) -> Result<DMatrix<f64>, GpError> {
        let expected = self.rows.checked_mul(self.cols).ok_or(GpError::Invalid {
            name: "stored matrix",
            reason: "shape overflows".into(),
        })?;
        if self.data.len() != expected {
            return Err(GpError::Shape {
                what: "stored matrix data",
                expected,
                found: self.data.len(),
            });
        }
        Ok(DMatrix::from_row_slice(self.rows, self.cols, &self.data))
    }
}
