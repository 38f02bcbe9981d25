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
use super::lockstep::Lockstep;
use super::objective::{EvalStats, GpObjective, TrainReport};
use super::predict::GpPredictor;
use super::prior::Prior;
use super::regression::{check_params, check_training, fit_data, StoredMatrix};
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
        let mut total = 0.0;
        for (targets, params) in self.run_targets().iter().zip(&self.params) {
            total +=
                fit_data(&self.inputs, targets, params)?.e_data + self.prior.error(params.packed());
        }
        Ok(total)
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
mod tests {
    use super::*;
    use crate::gp::regression::tests::lcg;
    use crate::gp::regression::GpModel;
    use crate::gp::scg::Objective;
    use nalgebra::DVector;

    /// `n × nin` inputs and `n × outputs` smooth targets with a little noise.
    fn data(n: usize, nin: usize, outputs: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut r = lcg(seed);
        let x = DMatrix::from_fn(n, nin, |_, _| r());
        let t = DMatrix::from_fn(n, outputs, |i, d| {
            (1.5 * x[(i, d % nin)] + d as f64).sin() + 0.2 * x[(i, 0)] * d as f64 + 0.02 * r()
        });
        (x, t)
    }

    #[test]
    fn shared_gradient_matches_central_differences() {
        let (x, t) = data(10, 3, 4, 1);
        let inputs = TrainingInputs::new(x).unwrap();
        let prior = Prior::Gaussian {
            mean: 0.0,
            var: 2.0,
        };
        for widths in [Widths::Ard, Widths::Tied] {
            let mut r = lcg(7);
            let w: Vec<f64> = (0..widths.packed_len(3)).map(|_| 0.5 * r()).collect();
            let mut obj = GpObjective::new(&inputs, &t, widths, &prior);
            let mut g = vec![0.0; w.len()];
            obj.gradient(&w, &mut g);
            let h = 1e-6;
            for i in 0..w.len() {
                let (mut wp, mut wm) = (w.clone(), w.clone());
                wp[i] += h;
                wm[i] -= h;
                let fd = (obj.value(&wp) - obj.value(&wm)) / (2.0 * h);
                assert!(
                    (g[i] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                    "{widths:?} param {i}: {} vs {fd}",
                    g[i]
                );
            }
        }
    }

    #[test]
    fn shared_error_is_the_sum_of_single_output_data_errors_plus_one_prior() {
        let (x, t) = data(9, 2, 3, 2);
        let w = [-0.5, -1.5, 0.2, -0.1, 0.3];
        let prior = Prior::Gaussian {
            mean: 0.0,
            var: 1.0,
        };
        let params = GpParams::from_packed(&w, 2, Widths::Ard).unwrap();
        let inputs = TrainingInputs::new(x.clone()).unwrap();
        let shared = GpObjective::new(&inputs, &t, Widths::Ard, &prior).value(&w);
        let singles: f64 = (0..3)
            .map(|d| {
                let td = DVector::from_column_slice(t.column(d).as_slice());
                let m = GpModel::new(x.clone(), td, params.clone(), Prior::None).unwrap();
                m.error().unwrap()
            })
            .sum();
        let expect = singles + prior.error(&w);
        assert!((shared - expect).abs() < 1e-12 * expect.abs());
    }

    #[test]
    fn independent_training_equals_one_netlab_gp_per_output() {
        let (x, t) = data(12, 3, 3, 3);
        let config = MultiGpConfig::default();
        let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config).unwrap();
        trainer.step(usize::MAX);
        let (model, reports) = trainer.finish().unwrap();
        assert_eq!((model.params().len(), reports.len()), (3, 3));
        for (d, report_d) in reports.iter().enumerate() {
            let td = DVector::from_column_slice(t.column(d).as_slice());
            let mut single =
                GpModel::new(x.clone(), td, GpParams::zeros(3, Widths::Ard), Prior::None).unwrap();
            let report = single.train(ScgOptions::default()).unwrap();
            assert_eq!(single.params(), &model.params()[d], "output {d}");
            assert_eq!(&report, report_d);
        }
        let (mean, var) = model.predict(&x).unwrap();
        assert_eq!(mean.shape(), (12, 3));
        assert!((mean - &t).amax() < 0.2);
        assert!(var.iter().all(|v| *v > -1e-9));
    }

    /// More outputs than one lane batch, with a prior, ARD and tied: each
    /// output's parameters and report equal its own NETLAB run exactly.
    #[test]
    fn lockstep_outputs_equal_their_own_runs_across_batches() {
        let (x, t) = data(11, 5, 10, 8);
        for widths in [Widths::Ard, Widths::Tied] {
            let config = MultiGpConfig {
                widths,
                prior: Prior::Gaussian {
                    mean: 0.0,
                    var: 3.0,
                },
                scg: ScgOptions {
                    max_cycles: 40,
                    ..ScgOptions::default()
                },
                ..MultiGpConfig::default()
            };
            let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
            while !trainer.step(13).finished {}
            let (model, reports) = trainer.finish().unwrap();
            for (d, report_d) in reports.iter().enumerate() {
                let td = DVector::from_column_slice(t.column(d).as_slice());
                let p0 = GpParams::zeros(5, widths);
                let mut single = GpModel::new(x.clone(), td, p0, config.prior.clone()).unwrap();
                let report = single.train(config.scg).unwrap();
                assert_eq!(single.params(), &model.params()[d], "{widths:?} output {d}");
                assert_eq!(report.cycles, report_d.cycles);
                assert_eq!(report.f_final.to_bits(), report_d.f_final.to_bits());
            }
        }
    }

    #[test]
    fn stepper_reports_run_and_cycle_and_resumes_where_it_stopped() {
        let (x, t) = data(10, 2, 3, 4);
        let config = MultiGpConfig {
            scg: ScgOptions {
                max_cycles: 15,
                ..ScgOptions::default()
            },
            ..MultiGpConfig::default()
        };
        let mut stepped = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
        // Lockstep rounds: one cycle per output each, until 7 cycles in
        // all have run: three rounds, 9 cycles, 0.6 runs' worth of 15.
        let p = stepped.step(7);
        assert_eq!((p.run, p.runs, p.cycle, p.finished), (0, 3, 9, false));
        assert!(p.f_now.is_finite());
        let early = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
        assert_eq!(early.finish().unwrap_err().code(), "gp.invalid");
        let mut budgets = 0;
        while !stepped.step(4).finished {
            budgets += 1;
            assert!(budgets < 100, "stepper must finish");
        }
        let p = stepped.progress();
        assert_eq!((p.run, p.finished), (3, true));
        let mut at_once = MultiGpTrainer::new(x, t, config).unwrap();
        at_once.step(usize::MAX);
        let (a, _) = stepped.finish().unwrap();
        let (b, _) = at_once.finish().unwrap();
        assert_eq!(
            a.params(),
            b.params(),
            "stepping must not change the result"
        );
    }

    #[test]
    fn shared_training_uses_one_parameter_vector_and_predicts_every_output() {
        let (x, t) = data(12, 3, 4, 5);
        let config = MultiGpConfig {
            coupling: OutputCoupling::SharedHyperparameters,
            widths: Widths::Tied,
            ..MultiGpConfig::default()
        };
        let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config).unwrap();
        let start = trainer.progress();
        assert_eq!(start.runs, 1);
        trainer.step(usize::MAX);
        let (model, reports) = trainer.finish().unwrap();
        assert_eq!((model.params().len(), model.outputs()), (1, 4));
        assert!((model.error().unwrap() - reports[0].f_final).abs() < 1e-9);
        let p = model.predictor().unwrap();
        let mut out = vec![0.0; 4];
        let row: Vec<f64> = x.row(3).iter().copied().collect();
        p.mean_into(&row, &mut out).unwrap();
        let (mean, _) = model.predict(&x).unwrap();
        for d in 0..4 {
            assert!((out[d] - mean[(3, d)]).abs() < 1e-12);
        }
    }

    #[test]
    fn multi_model_round_trips_through_json_and_checks_on_load() {
        let (x, t) = data(8, 2, 2, 6);
        let mut trainer = MultiGpTrainer::new(x.clone(), t, MultiGpConfig::default()).unwrap();
        trainer.step(usize::MAX);
        let (model, _) = trainer.finish().unwrap();
        let json = serde_json::to_string(&model).unwrap();
        let back: MultiGpModel = serde_json::from_str(&json).unwrap();
        assert_eq!(back.coupling(), OutputCoupling::Independent);
        let (m1, _) = model.predict(&x).unwrap();
        let (m2, _) = back.predict(&x).unwrap();
        assert!((m1 - m2).amax() < 1e-12);
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        let mut one_param = value.clone();
        one_param["params"].as_array_mut().unwrap().pop();
        assert!(serde_json::from_value::<MultiGpModel>(one_param).is_err());
    }

    #[test]
    fn trainer_rejects_bad_shapes_and_start_points() {
        let (x, t) = data(6, 2, 2, 7);
        let short = DMatrix::zeros(5, 2);
        assert_eq!(
            MultiGpTrainer::new(x.clone(), short, MultiGpConfig::default())
                .err()
                .unwrap()
                .code(),
            "gp.shape"
        );
        let config = MultiGpConfig {
            init: Some(vec![0.0; 3]),
            ..MultiGpConfig::default()
        };
        assert_eq!(
            MultiGpTrainer::new(x.clone(), t.clone(), config)
                .err()
                .unwrap()
                .code(),
            "gp.shape"
        );
        // A start whose objective overflows cannot train.
        let config = MultiGpConfig {
            init: Some(vec![0.0, 0.0, 0.0, 0.0, 800.0]),
            ..MultiGpConfig::default()
        };
        let mut trainer = MultiGpTrainer::new(x, t, config).unwrap();
        trainer.step(usize::MAX);
        let err = trainer.finish().unwrap_err();
        assert_eq!(err.code(), "gp.training_failed");
    }
}
