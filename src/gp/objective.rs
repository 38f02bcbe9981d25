//! The GP error as an SCG [`Objective`], with a one-point cache and a
//! record of numerical trouble, and the report of one SCG run.

use nalgebra::DMatrix;

use super::error::GpError;
use super::fit::{fit_data, DataFit};
use super::prior::Prior;
use super::scg::{Objective, Scg, ScgStop};
use super::sqexp::{GpParams, TrainingInputs, Widths};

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
