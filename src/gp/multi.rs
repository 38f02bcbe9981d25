//! Many outputs over the same training inputs (method.md §4.7, §8.2).
//!
//! - [`OutputCoupling::Independent`]: one NETLAB GP per output, each with
//!   its own hyperparameters and its own SCG run (the paper: 63 GPs).
//! - [`OutputCoupling::SharedHyperparameters`]: one parameter vector for
//!   all outputs; `E = Σ_d E_d` (the prior counted once), `∂E = Σ_d ∂E_d`,
//!   and one Cholesky of the common `C` serves every output.
//!
//! Training is a stepper: [`MultiGpTrainer::step`] runs a budget of SCG
//! cycles and reports where it is. Independent outputs train in lockstep
//! (`gp::lockstep`: all outputs' SCGs advance together, their evaluations
//! batched; each output's result is bit-identical to its own run); shared
//! hyperparameters are one SCG run.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::error::GpError;
use super::fit::fit_data;
use super::lockstep::Lockstep;
use super::objective::{EvalStats, GpObjective, TrainReport};
use super::predict::GpPredictor;
use super::prior::Prior;
use super::regression::{check_params, check_training, StoredMatrix};
use super::scg::{Scg, ScgOptions};
use super::sqexp::{GpParams, TrainingInputs, Widths};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum OutputCoupling {
    Independent,
    SharedHyperparameters,
}

/// How to train: kernel widths, coupling, prior, SCG settings, start point.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiGpConfig {
    pub widths: Widths,
    pub coupling: OutputCoupling,
    pub prior: Prior,
    pub scg: ScgOptions,
    /// Packed start point for every run; `None` is NETLAB's all zeros.
    pub init: Option<Vec<f64>>,
}

impl Default for MultiGpConfig {
    /// method.md §8.11: ARD, independent, no prior, zeros, 100 cycles, 1e-4.
    fn default() -> Self {
        MultiGpConfig {
            widths: Widths::Ard,
            coupling: OutputCoupling::Independent,
            prior: Prior::None,
            scg: ScgOptions::default(),
            init: None,
        }
    }
}

/// Where training stands after a [`MultiGpTrainer::step`].
///
/// `run + cycle / max_cycles` is the runs' worth of work done: with
/// lockstep training every run advances at once, so `run` counts the whole
/// runs' worth of cycles done so far and `cycle` the rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiProgress {
    /// The SCG run in progress (0-based; equals `runs` when finished).
    pub run: usize,
    /// Runs in all: the number of outputs, or 1 when shared.
    pub runs: usize,
    /// Cycles done in the current run.
    pub cycle: usize,
    /// Its objective now (NaN before the run starts).
    pub f_now: f64,
    pub finished: bool,
}

/// Trains every output's GP, a budget of SCG cycles per call.
pub struct MultiGpTrainer {
    inputs: TrainingInputs,
    t_train: DMatrix<f64>,
    /// SCG runs in all: one per output column, or one when shared.
    runs: usize,
    config: MultiGpConfig,
    x0: GpParams,
    current: Option<(Scg, EvalStats)>,
    /// Independent outputs: every run's SCG, once started.
    lockstep: Option<Lockstep>,
    finished: Vec<(GpParams, TrainReport)>,
}

impl MultiGpTrainer {
    /// `x_train`: `n × nin` inputs; `t_train`: `n × D` targets.
    pub fn new(
        x_train: DMatrix<f64>,
        t_train: DMatrix<f64>,
        config: MultiGpConfig,
    ) -> Result<MultiGpTrainer, GpError> {
        check_training(&x_train, t_train.nrows(), t_train.as_slice())?;
        let nin = x_train.ncols();
        let x0 = match &config.init {
            Some(w) => GpParams::from_packed(w, nin, config.widths)?,
            None => GpParams::zeros(nin, config.widths),
        };
        check_params(&x0, nin, &config.prior)?;
        let runs = match config.coupling {
            OutputCoupling::Independent => t_train.ncols(),
            OutputCoupling::SharedHyperparameters => usize::from(t_train.ncols() > 0),
        };
        Ok(MultiGpTrainer {
            inputs: TrainingInputs::new(x_train)?,
            t_train,
            runs,
            config,
            x0,
            current: None,
            lockstep: None,
            finished: Vec::new(),
        })
    }

    pub fn is_finished(&self) -> bool {
        self.finished.len() == self.runs
    }

    pub fn progress(&self) -> MultiProgress {
        if let (Some(lockstep), false) = (&self.lockstep, self.is_finished()) {
            return lockstep_progress(lockstep);
        }
        let (cycle, f_now) = match &self.current {
            Some((scg, _)) => (scg.cycles(), scg.f_now()),
            None => (0, f64::NAN),
        };
        MultiProgress {
            run: self.finished.len(),
            runs: self.runs,
            cycle,
            f_now,
            finished: self.is_finished(),
        }
    }

    /// Runs about `budget_cycles` SCG cycles in all. Independent outputs
    /// run in lockstep rounds of one cycle per running output, so a step
    /// ends after the round that reaches the budget and may exceed it by
    /// up to one round (outputs − 1 cycles); a shared run stops at the
    /// budget.
    pub fn step(&mut self, budget_cycles: usize) -> MultiProgress {
        if self.config.coupling == OutputCoupling::Independent {
            return self.step_lockstep(budget_cycles);
        }
        self.step_shared(budget_cycles)
    }

    /// Shared hyperparameters: the one SCG run over every output column,
    /// `budget_cycles` more cycles of it (it stops early only at its end).
    fn step_shared(&mut self, budget_cycles: usize) -> MultiProgress {
        if budget_cycles == 0 || self.is_finished() {
            return self.progress();
        }
        let mut objective = GpObjective::new(
            &self.inputs,
            &self.t_train,
            self.config.widths,
            &self.config.prior,
        );
        let (mut scg, mut stats) = self.current.take().unwrap_or_else(|| {
            (
                Scg::new(&mut objective, self.x0.packed().to_vec(), self.config.scg),
                EvalStats::default(),
            )
        });
        let stop = scg.step(&mut objective, budget_cycles);
        stats.absorb(&objective.stats);
        if stop.is_some() {
            let report = TrainReport::from_scg(&scg, stats);
            // SCG only moves to accepted (finite) points, so this holds
            // unless the start itself failed; finish() reports that.
            let params = GpParams::from_packed(scg.x(), self.inputs.nin(), self.config.widths)
                .unwrap_or_else(|_| self.x0.clone());
            self.finished.push((params, report));
        } else {
            self.current = Some((scg, stats));
        }
        self.progress()
    }

    /// Independent outputs: rounds of one cycle per running output until
    /// `budget_cycles` cycles (at least one round) have run.
    fn step_lockstep(&mut self, budget_cycles: usize) -> MultiProgress {
        if self.is_finished() {
            return self.progress();
        }
        let (inputs, prior) = (&self.inputs, &self.config.prior);
        let lockstep = self.lockstep.get_or_insert_with(|| {
            Lockstep::new(inputs, &self.t_train, &self.x0, prior, self.config.scg)
        });
        lockstep.step(inputs, prior, budget_cycles.max(1));
        if lockstep.all_done() {
            for d in 0..lockstep.len() {
                let report = lockstep.report(d);
                // As in the single-run path: only a failed start is not finite.
                let params =
                    GpParams::from_packed(lockstep.scg(d).x(), inputs.nin(), self.config.widths)
                        .unwrap_or_else(|_| self.x0.clone());
                self.finished.push((params, report));
            }
        }
        self.progress()
    }

    /// The trained model and one report per SCG run.
    pub fn finish(self) -> Result<(MultiGpModel, Vec<TrainReport>), GpError> {
        if !self.is_finished() {
            return Err(GpError::Invalid {
                name: "trainer",
                reason: format!(
                    "training has not finished ({} of {} runs done)",
                    self.finished.len(),
                    self.runs
                ),
            });
        }
        if let Some((output, (_, report))) = self
            .finished
            .iter()
            .enumerate()
            .find(|(_, (_, r))| !r.f_final.is_finite())
        {
            let cause = report
                .stats
                .last_failure
                .as_ref()
                .map_or_else(|| "objective not finite".to_string(), |e| e.to_string());
            return Err(GpError::TrainingFailed {
                output,
                reason: cause,
            });
        }
        let (params, reports): (Vec<_>, Vec<_>) = self.finished.into_iter().unzip();
        let model = MultiGpModel {
            inputs: self.inputs,
            t_train: self.t_train,
            coupling: self.config.coupling,
            params,
            prior: self.config.prior,
        };
        Ok((model, reports))
    }
}

/// Progress of lockstep runs: whole runs' worth of cycles done, and the rest.
fn lockstep_progress(lockstep: &Lockstep) -> MultiProgress {
    let runs = lockstep.len();
    let mut worth = 0.0;
    let mut f_now = f64::NAN;
    let mut max_cycles = 1;
    for d in 0..runs {
        let scg = lockstep.scg(d);
        max_cycles = scg.max_cycles().max(1);
        if lockstep.is_done(d) {
            worth += 1.0;
        } else {
            worth += (scg.cycles() as f64 / max_cycles as f64).min(1.0);
            if f_now.is_nan() {
                f_now = scg.f_now();
            }
        }
    }
    let run = (worth.floor() as usize).min(runs.saturating_sub(1));
    MultiProgress {
        run,
        runs,
        cycle: ((worth - run as f64) * max_cycles as f64).round() as usize,
        f_now,
        finished: false,
    }
}

/// Trained GPs for every output over shared training inputs.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "MultiGpModelRepr", into = "MultiGpModelRepr")]
pub struct MultiGpModel {
    inputs: TrainingInputs,
    t_train: DMatrix<f64>,
    coupling: OutputCoupling,
    /// One per output (independent) or a single shared vector.
    params: Vec<GpParams>,
    prior: Prior,
}

#[derive(Serialize, Deserialize)]
struct MultiGpModelRepr {
    x_train: StoredMatrix,
    t_train: StoredMatrix,
    coupling: OutputCoupling,
    params: Vec<GpParams>,
    prior: Prior,
}

impl TryFrom<MultiGpModelRepr> for MultiGpModel {
    type Error = GpError;
    fn try_from(r: MultiGpModelRepr) -> Result<MultiGpModel, GpError> {
        MultiGpModel::new(
            r.x_train.into_matrix()?,
            r.t_train.into_matrix()?,
            r.coupling,
            r.params,
            r.prior,
        )
    }
}

impl From<MultiGpModel> for MultiGpModelRepr {
    fn from(m: MultiGpModel) -> Self {
        MultiGpModelRepr {
            x_train: StoredMatrix::from_matrix(m.inputs.x()),
            t_train: StoredMatrix::from_matrix(&m.t_train),
            coupling: m.coupling,
            params: m.params,
            prior: m.prior,
        }
    }
}

impl MultiGpModel {
    /// Checks shapes: `params` has one entry per output, or one when shared.
    pub fn new(
        x_train: DMatrix<f64>,
        t_train: DMatrix<f64>,
        coupling: OutputCoupling,
        params: Vec<GpParams>,
        prior: Prior,
    ) -> Result<MultiGpModel, GpError> {
        check_training(&x_train, t_train.nrows(), t_train.as_slice())?;
        let expected = match coupling {
            OutputCoupling::Independent => t_train.ncols(),
            OutputCoupling::SharedHyperparameters => usize::from(t_train.ncols() > 0),
        };
        if params.len() != expected {
            return Err(GpError::Shape {
                what: "GP parameter sets (one per output, or one shared)",
                expected,
                found: params.len(),
            });
        }
        for p in &params {
            check_params(p, x_train.ncols(), &prior)?;
        }
        Ok(MultiGpModel {
            inputs: TrainingInputs::new(x_train)?,
            t_train,
            coupling,
            params,
            prior,
        })
    }

    pub fn outputs(&self) -> usize {
        self.t_train.ncols()
    }

    pub fn nin(&self) -> usize {
        self.inputs.nin()
    }

    pub fn coupling(&self) -> OutputCoupling {
        self.coupling
    }

    pub fn params(&self) -> &[GpParams] {
        &self.params
    }

    pub fn x_train(&self) -> &DMatrix<f64> {
        self.inputs.x()
    }

    pub fn t_train(&self) -> &DMatrix<f64> {
        &self.t_train
    }

    /// The hyperparameter prior it was trained with (the share codec does
    /// not carry it: predictions do not depend on it).
    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    /// The total objective: the sum of the per-run errors.
    pub fn error(&self) -> Result<f64, GpError> {
        Ok(self.errors()?.iter().sum())
    }

    /// Each run's objective (one per output when independent, NETLAB's
    /// `gperr` of each GP; one in all when the outputs share
    /// hyperparameters).
    pub fn errors(&self) -> Result<Vec<f64>, GpError> {
        self.run_targets()
            .iter()
            .zip(&self.params)
            .map(|(targets, params)| {
                Ok(fit_data(&self.inputs, targets, params)?.e_data
                    + self.prior.error(params.packed()))
            })
            .collect()
    }

    fn run_targets(&self) -> Vec<DMatrix<f64>> {
        match self.coupling {
            OutputCoupling::Independent => (0..self.outputs())
                .map(|d| self.t_train.columns(d, 1).into_owned())
                .collect(),
            OutputCoupling::SharedHyperparameters => vec![self.t_train.clone()],
        }
    }

    /// Factors each covariance once for many predictions.
    pub fn predictor(&self) -> Result<MultiGpPredictor, GpError> {
        let parts = self
            .run_targets()
            .iter()
            .zip(&self.params)
            .map(|(t, p)| GpPredictor::new(&self.inputs, t, p))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MultiGpPredictor {
            parts,
            outputs: self.outputs(),
        })
    }

    /// Means and variances (`rows × outputs` each) at the rows of `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), GpError> {
        self.predictor()?.predict(x)
    }
}

/// Every output's predictor; outputs come out in training-column order.
#[derive(Clone, Debug)]
pub struct MultiGpPredictor {
    parts: Vec<GpPredictor>,
    outputs: usize,
}

impl MultiGpPredictor {
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    pub fn parts(&self) -> &[GpPredictor] {
        &self.parts
    }

    /// All outputs' means at one input.
    pub fn mean_into(&self, x_star: &[f64], out: &mut [f64]) -> Result<(), GpError> {
        if out.len() != self.outputs {
            return Err(GpError::Shape {
                what: "multi-output GP prediction buffer",
                expected: self.outputs,
                found: out.len(),
            });
        }
        let mut start = 0;
        for part in &self.parts {
            let end = start + part.outputs();
            part.mean_into(x_star, &mut out[start..end])?;
            start = end;
        }
        Ok(())
    }

    /// Means and variances (`rows × outputs` each) at the rows of `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), GpError> {
        let mut mean = DMatrix::zeros(x.nrows(), self.outputs);
        let mut var = DMatrix::zeros(x.nrows(), self.outputs);
        let mut start = 0;
        for part in &self.parts {
            let (m, v) = part.predict(x)?;
            for d in 0..part.outputs() {
                mean.set_column(start + d, &m.column(d));
                var.set_column(start + d, &v);
            }
            start += part.outputs();
        }
        Ok((mean, var))
    }
}

#[cfg(test)]
mod tests;
