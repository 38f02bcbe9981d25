//! Independent single-output GPs over the same inputs, trained in lockstep:
//! one SCG per output, all driven together so that every pass evaluates
//! the pending objectives and gradients of all of them in batches of
//! [`LANES`] (`gp::lanes`).
//!
//! Each SCG is the request/response machine of `gp::scg`; each output keeps
//! `GpObjective`'s one-point cache and its [`EvalStats`]. The batched
//! kernels are bit-identical to the single-GP path, so every output's
//! trajectory, result and report equal those of its own NETLAB run.
//!
//! Training goes in rounds: in a round every output still running does one
//! SCG cycle (one to three evaluations, one per pass).

use super::error::GpError;
use super::fit::{fit_data, DataFit};
use super::lanes::{self, LaneFit, LaneScratch, LANES};
use super::objective::{EvalStats, TrainReport};
use super::prior::Prior;
use super::scg::{Scg, ScgOptions, ScgRequest};
use super::sqexp::{GpParams, Natural, TrainingInputs, Widths};
use nalgebra::DMatrix;

/// What one output's last evaluated point gave (`GpObjective`'s cache).
type Cached = (Vec<f64>, Result<LaneFit, GpError>);

struct Run {
    scg: Scg,
    targets: Vec<f64>,
    cache: Option<Cached>,
    stats: EvalStats,
}

/// Every output's SCG, stepped in rounds.
pub(crate) struct Lockstep {
    runs: Vec<Run>,
    widths: Widths,
    scratch: LaneScratch,
}

/// A pending evaluation of output `run`: does it need a fit, a gradient?
struct Pending {
    run: usize,
    gradient: bool,
}

impl Lockstep {
    /// Starts one SCG per column of `targets` at `x0` and evaluates them.
    pub(crate) fn new(
        inputs: &TrainingInputs,
        targets: &DMatrix<f64>,
        x0: &GpParams,
        prior: &Prior,
        options: ScgOptions,
    ) -> Lockstep {
        let runs = (0..targets.ncols())
            .map(|d| Run {
                scg: Scg::start(x0.packed().to_vec(), options),
                targets: targets.column(d).iter().copied().collect(),
                cache: None,
                stats: EvalStats::default(),
            })
            .collect();
        let mut lockstep = Lockstep {
            runs,
            widths: x0.widths(),
            scratch: LaneScratch::default(),
        };
        lockstep.answer_all(inputs, prior);
        lockstep
    }

    pub(crate) fn len(&self) -> usize {
        self.runs.len()
    }

    /// Whether output `d`'s SCG has stopped.
    pub(crate) fn is_done(&self, d: usize) -> bool {
        self.runs[d].scg.stopped().is_some()
    }

    pub(crate) fn all_done(&self) -> bool {
        (0..self.len()).all(|d| self.is_done(d))
    }

    pub(crate) fn scg(&self, d: usize) -> &Scg {
        &self.runs[d].scg
    }

    /// Output `d`'s report (valid once it is done).
    pub(crate) fn report(&self, d: usize) -> TrainReport {
        TrainReport::from_scg(&self.runs[d].scg, self.runs[d].stats.clone())
    }

    /// Runs rounds until at least `budget` cycles (summed over outputs)
    /// have run or every output has stopped. Returns the cycles run.
    pub(crate) fn step(&mut self, inputs: &TrainingInputs, prior: &Prior, budget: usize) -> usize {
        let mut done = 0;
        while done < budget && !self.all_done() {
            for run in &mut self.runs {
                if run.scg.stopped().is_none() && run.scg.begin_cycle() {
                    done += 1;
                }
            }
            self.answer_all(inputs, prior);
            for run in &mut self.runs {
                run.scg.settle();
            }
        }
        done
    }

    /// Answers pending requests, one per output per pass, until none is left.
    fn answer_all(&mut self, inputs: &TrainingInputs, prior: &Prior) {
        loop {
            let mut pending = Vec::new();
            let mut to_fit = Vec::new();
            for (d, run) in self.runs.iter_mut().enumerate() {
                let (x, gradient) = match run.scg.request() {
                    None => continue,
                    Some(ScgRequest::Value { x }) => (x, false),
                    Some(ScgRequest::Gradient { x, .. }) => (x, true),
                };
                if !matches!(&run.cache, Some((at, _)) if at.as_slice() == x) {
                    to_fit.push((d, x.to_vec()));
                }
                pending.push(Pending { run: d, gradient });
            }
            if pending.is_empty() {
                return;
            }
            self.fit_batch(inputs, to_fit);
            self.answer(inputs, prior, &pending);
        }
    }

    /// Fits the outputs in `to_fit` at their points into their caches.
    fn fit_batch(&mut self, inputs: &TrainingInputs, to_fit: Vec<(usize, Vec<f64>)>) {
        let nin = inputs.nin();
        let mut ready: Vec<(usize, Vec<f64>, Natural)> = Vec::new();
        for (d, x) in to_fit {
            match GpParams::from_packed(&x, nin, self.widths).and_then(|p| p.natural()) {
                Ok(nat) => ready.push((d, x, nat)),
                Err(e) => self.store(d, x, Err(e)),
            }
        }
        for chunk in ready.chunks(LANES) {
            let nats: Vec<&Natural> = chunk.iter().map(|(_, _, nat)| nat).collect();
            let targets: Vec<&[f64]> = chunk
                .iter()
                .map(|(d, _, _)| self.runs[*d].targets.as_slice())
                .collect();
            let fits = lanes::fit(inputs, &nats, &targets, &mut self.scratch);
            for ((d, x, _), fit) in chunk.iter().zip(fits) {
                let result = match fit {
                    Some(f) if f.e_data.is_finite() => Ok(f),
                    Some(_) => Err(GpError::NonFinite { what: "GP error" }),
                    None => self.scalar_fit(inputs, *d, x),
                };
                self.store(*d, x.clone(), result);
            }
        }
    }

    /// The single-GP path, for a lane that needs the jitter ladder (or
    /// reports the error the ladder ends in).
    fn scalar_fit(&self, inputs: &TrainingInputs, d: usize, x: &[f64]) -> Result<LaneFit, GpError> {
        let run = &self.runs[d];
        let targets = DMatrix::from_column_slice(run.targets.len(), 1, &run.targets);
        let params = GpParams::from_packed(x, inputs.nin(), self.widths)?;
        let fit: DataFit = fit_data(inputs, &targets, &params)?;
        Ok(LaneFit {
            e_data: fit.e_data,
            jitter: fit.jitter,
            l: fit.chol.l().as_slice().to_vec(),
            alpha: fit.alpha.as_slice().to_vec(),
            cf: fit.cf_pairs,
            nat: fit.nat,
        })
    }

    /// Records a fit in output `d`'s cache and stats, as `GpObjective` does.
    fn store(&mut self, d: usize, x: Vec<f64>, result: Result<LaneFit, GpError>) {
        let stats = &mut self.runs[d].stats;
        match &result {
            Ok(f) => {
                stats.factorisations += 1;
                if f.jitter.jitter_added > 0.0 {
                    stats.jittered += 1;
                    stats.max_jitter = stats.max_jitter.max(f.jitter.jitter_added);
                }
            }
            Err(e) => {
                stats.failures += 1;
                stats.last_failure = Some(e.clone());
            }
        }
        self.runs[d].cache = Some((x, result));
    }

    /// Gives every pending request its value or gradient from the caches.
    fn answer(&mut self, inputs: &TrainingInputs, prior: &Prior, pending: &[Pending]) {
        // Gradients of the fitted outputs, LANES at a time.
        let fitted: Vec<usize> = pending
            .iter()
            .filter(|p| p.gradient)
            .map(|p| p.run)
            .filter(|&d| matches!(&self.runs[d].cache, Some((_, Ok(_)))))
            .collect();
        let len = self.widths.packed_len(inputs.nin());
        let mut grads = vec![vec![0.0; len]; fitted.len()];
        for (chunk, out) in fitted.chunks(LANES).zip(grads.chunks_mut(LANES)) {
            let fits: Vec<&LaneFit> = chunk
                .iter()
                .filter_map(|&d| match &self.runs[d].cache {
                    Some((_, Ok(f))) => Some(f),
                    _ => None,
                })
                .collect();
            let mut out: Vec<&mut [f64]> = out.iter_mut().map(Vec::as_mut_slice).collect();
            lanes::gradient(inputs, &fits, &mut out, &mut self.scratch);
        }
        let mut grads = grads.into_iter();
        for p in pending {
            let run = &mut self.runs[p.run];
            let fit = match &run.cache {
                Some((_, Ok(f))) => Some(f),
                _ => None,
            };
            if p.gradient {
                let computed = fit.map(|_| grads.next().expect("one gradient per fitted run"));
                if let Some(ScgRequest::Gradient { x, grad }) = run.scg.request() {
                    match computed {
                        Some(g) => {
                            grad.copy_from_slice(&g);
                            prior.add_gradient(x, grad);
                        }
                        None => grad.iter_mut().for_each(|g| *g = 0.0),
                    }
                }
                run.scg.answer_gradient();
            } else {
                let value = match (fit, run.scg.request()) {
                    (Some(f), Some(ScgRequest::Value { x })) => f.e_data + prior.error(x),
                    _ => f64::INFINITY,
                };
                run.scg.answer_value(value);
            }
        }
    }
}
