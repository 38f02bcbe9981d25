//! How far training is: a cost model of every unit of work, sized when the
//! [`Learner`] is built, so that `fraction_done` tracks time and the page's
//! "about N s left" (`protocol::estimate_remaining_secs`, a straight
//! extrapolation of elapsed / fraction) holds through the run.
//!
//! Why a model: the fraction gave phase matching a fixed half. Measured,
//! that half was about 2/3 of the time natively and 1/2 in wasm for the
//! paper preset on the four bench walks, and the unified preset's DTW
//! matching (milliseconds) took the fraction to 0.5 at once, so the page
//! said "0.4 s left" of a 3.5 s job.
//!
//! Units, in training order: one per content (its MGPM fit or its DTW
//! matching), then one per GP part. A unit's cost is its optimiser cycles
//! times the cost of one cycle from the problem's sizes:
//!
//! - MGPM (`mgpm::model`): a cycle factors the N × N kernel and forms
//!   K⁻¹ and the N × D products, twice or so: `a N³ + b N² D`, N the
//!   fit's rows ([`RowPlan`]), D the pose dims; cycles = (stage-1 cycles +
//!   cycles) × starts (the fit may stop earlier; the fraction then jumps
//!   ahead, never back).
//! - DTW (`dtw`): the cycle estimate of every clip (T² D / 2) and its DTW
//!   against the reference cycle (T × C × D).
//! - GP part (`gp::multi`): per SCG run (one per output, or one when
//!   hyperparameters are shared) and cycle, `c n³ + d n² w + e n² m`: the
//!   Cholesky and inverse, the kernel and its width gradients over w
//!   inputs (ARD; 1 when tied, the distances are summed once), the solves
//!   for m targets. n is the GP's rows: one cycle per content's mean
//!   motion, thinned to `max_gp_rows` as `start_regression` thins them.
//!
//! The `carry` preset has no GP part: its units are the contents' DTW
//! matching alone (its posture statistics, one pass over each clip's
//! frames when the learner finishes, cost a few per cent of the DTW and
//! are not a unit of their own), so its fraction is the DTW's.
//!
//! The constants are nanoseconds measured on the project's build machine
//! (`examples/progress_trace.rs --calibrate` natively, and
//! `scripts/progress-trace.mjs` in node for wasm): only their ratios
//! matter to the fraction. wasm has its own set because its products take
//! another form (`mgpm::products`: triangular tiles, no AVX2 gemm) and its
//! exp is `fastexp`; the core knows its target at compile time, so each
//! door gets its own shares with no parameter to pass.

use super::{LearnParams, LearnProgress, LearnStage, Learner, PhaseMatcher, Regression};
use crate::align::mgpm::{cycle_length_frames, FitProgress, FitStage, MgpmOptions, RowPlan};
use crate::filter::learn::parts::BodyParts;
use crate::filter::learn::prepare::ContentGroup;
use crate::gp::{OutputCoupling, Widths};

/// Per-cycle cost constants (module docs), nanoseconds per unit size.
#[derive(Clone, Copy, Debug, PartialEq)]
struct CostNs {
    mgpm_n3: f64,
    mgpm_n2d: f64,
    gp_n3: f64,
    gp_n2w: f64,
    gp_n2m: f64,
    /// Per frame pair and dim of the DTW matcher.
    dtw: f64,
}

/// Natively (x86-64, AVX2 gemm): fitted to one step per unit of the six
/// test trainings (bench walks normal/old, walks normal/sad, the page's
/// demo walks; paper and unified), thread CPU time, as ratios of sums per
/// kind with `mgpm_n2d / mgpm_n3` = 2.25 from the flop counts (2 Cholesky
/// factors and 2 gradients a cycle, gemm products N³ + 2 N² D). The
/// phase shares it gives are within 0.05 of those measured on all six
/// (0.68 / 0.31 / 0.57 / 0.43 / 0.50 / 0.08 measured). The GP constants
/// are per cycle run, so they fold in how early SCG stops on these cases
/// (tied-width runs stop sooner); on synthetic GPs run to every cycle
/// (n = 32 to 200) they come within 25 % of the time.
const NATIVE_NS: CostNs = CostNs {
    mgpm_n3: 0.85,
    mgpm_n2d: 1.9,
    gp_n3: 0.51,
    gp_n2w: 1.05,
    gp_n2m: 1.0,
    dtw: 7.1,
};

/// In wasm (node 22, simd128; after a warm-up training so V8 has tiered
/// up), the same cases and fit, `mgpm_n2d / mgpm_n3` = 3 (triangular tile
/// products: N³/3 + N² D). Phase shares within 0.05 of those measured
/// (0.56 / 0.34 / 0.45 / 0.42 / 0.37 / 0.08): the GP stage costs wasm
/// about twice what it costs natively, the MGPM fit about as much.
const WASM_NS: CostNs = CostNs {
    mgpm_n3: 0.62,
    mgpm_n2d: 1.87,
    gp_n3: 1.02,
    gp_n2w: 1.38,
    gp_n2m: 2.0,
    dtw: 15.1,
};

const COST_NS: CostNs = if cfg!(target_arch = "wasm32") {
    WASM_NS
} else {
    NATIVE_NS
};

/// One unit of training work and the sizes its cost comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WorkUnit {
    /// A content's MGPM fit: `rows` × `dims` data, `cycles` SCG cycles at most.
    Mgpm {
        rows: usize,
        dims: usize,
        cycles: usize,
    },
    /// A content's DTW matching: its clips' frames against a reference
    /// cycle of `cycle_frames`; `frames_squared` is Σ T² (cycle estimates).
    Dtw {
        frames: usize,
        frames_squared: usize,
        cycle_frames: usize,
        dims: usize,
    },
    /// A GP part: `runs` SCG runs of `cycles` over `rows`, kernel over
    /// `kernel_inputs` widths, `targets_per_run` output columns per run.
    Gp {
        rows: usize,
        kernel_inputs: usize,
        targets_per_run: usize,
        runs: usize,
        cycles: usize,
    },
}

impl WorkUnit {
    /// Estimated nanoseconds on the calibration machine (module docs).
    pub fn cost_ns(&self) -> f64 {
        self.cost_with(&COST_NS)
    }

    fn cost_with(&self, c: &CostNs) -> f64 {
        match *self {
            WorkUnit::Mgpm { rows, dims, cycles } => {
                let n = rows as f64;
                cycles as f64 * (c.mgpm_n3 * n * n * n + c.mgpm_n2d * n * n * dims as f64)
            }
            WorkUnit::Dtw {
                frames,
                frames_squared,
                cycle_frames,
                dims,
            } => {
                let pairs = 0.5 * frames_squared as f64 + (frames * cycle_frames) as f64;
                c.dtw * pairs * dims as f64
            }
            WorkUnit::Gp {
                rows,
                kernel_inputs,
                targets_per_run,
                runs,
                cycles,
            } => {
                let n = rows as f64;
                let per_cycle = c.gp_n3 * n * n * n
                    + c.gp_n2w * n * n * kernel_inputs as f64
                    + c.gp_n2m * n * n * targets_per_run as f64;
                (runs * cycles) as f64 * per_cycle
            }
        }
    }
}

/// Every unit of a training, in the order it runs.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkPlan {
    /// One per content, in content order.
    pub phase: Vec<WorkUnit>,
    /// One per GP part, in part order.
    pub regression: Vec<WorkUnit>,
}

impl WorkPlan {
    /// Sizes every unit. `row_plans[g]` is content g's MGPM row plan
    /// (None with DTW, or when the plan failed: the fit will report that).
    pub(super) fn new(
        groups: &[ContentGroup],
        row_plans: &[Option<RowPlan>],
        params: &LearnParams,
        joint_names: &[String],
    ) -> WorkPlan {
        let dims = groups.first().map_or(0, |g| g.motions[0].ncols());
        let mut gp_rows = 0;
        let phase = groups
            .iter()
            .zip(row_plans)
            .map(|(group, plan)| {
                let (unit, mean_rows) = phase_unit(group, plan.as_ref(), params, dims);
                gp_rows += mean_rows;
                unit
            })
            .collect();
        // As start_regression thins the mean motions' rows.
        let stride = gp_rows.div_ceil(params.max_gp_rows).max(1);
        let rows = gp_rows.div_ceil(stride);
        let regression = gp_parts(params, joint_names, dims)
            .iter()
            .map(|(inputs, outputs)| {
                let (runs, targets_per_run) = match params.coupling {
                    OutputCoupling::Independent => (outputs.len(), 1),
                    OutputCoupling::SharedHyperparameters => {
                        (usize::from(!outputs.is_empty()), outputs.len())
                    }
                };
                WorkUnit::Gp {
                    rows,
                    kernel_inputs: match params.widths {
                        Widths::Ard => inputs.len(),
                        Widths::Tied => 1,
                    },
                    targets_per_run,
                    runs,
                    cycles: params.gp_cycles,
                }
            })
            .collect();
        WorkPlan { phase, regression }
    }

    pub fn total_ns(&self) -> f64 {
        self.phase
            .iter()
            .chain(&self.regression)
            .map(WorkUnit::cost_ns)
            .sum()
    }

    /// Phase matching's share of the whole, 0 to 1.
    pub fn phase_share(&self) -> f64 {
        let phase: f64 = self.phase.iter().map(WorkUnit::cost_ns).sum();
        share(phase, self.total_ns())
    }

    /// The fraction done after `done_phase` whole contents and `within`
    /// (0 to 1) of the next one.
    fn phase_fraction(&self, done_phase: usize, within: f64) -> f64 {
        let done = partial_sum(&self.phase, done_phase, within);
        share(done, self.total_ns())
    }

    /// The fraction done after every content, `done_parts` whole GP parts
    /// and `within` of the next.
    fn regression_fraction(&self, done_parts: usize, within: f64) -> f64 {
        let phase: f64 = self.phase.iter().map(WorkUnit::cost_ns).sum();
        let done = phase + partial_sum(&self.regression, done_parts, within);
        share(done, self.total_ns())
    }
}

/// Σ of the first `whole` units' costs plus `within` of the next one's.
fn partial_sum(units: &[WorkUnit], whole: usize, within: f64) -> f64 {
    let whole = whole.min(units.len());
    let done: f64 = units[..whole].iter().map(WorkUnit::cost_ns).sum();
    let next = units.get(whole).map_or(0.0, WorkUnit::cost_ns);
    done + within.clamp(0.0, 1.0) * next
}

/// `part / total` in 0..=1 (0 for an empty plan); it can reach 1 on the
/// last step before Done, when the last unit's cycles are all run.
fn share(part: f64, total: f64) -> f64 {
    if total > 0.0 && part.is_finite() {
        (part / total).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// A content's phase unit and the rows of its mean motion (the GP's rows).
fn phase_unit(
    group: &ContentGroup,
    plan: Option<&RowPlan>,
    params: &LearnParams,
    dims: usize,
) -> (WorkUnit, usize) {
    let neutral: Vec<usize> = (0..group.labels.len())
        .filter(|&m| group.labels[m] == 0)
        .collect();
    let first = neutral.first().map_or(0, |&m| m);
    let first_frames = group.motions.get(first).map_or(2, |m| m.nrows());
    if params.phase_matcher == PhaseMatcher::Dtw {
        // dtw_means: one cycle of the first neutral clip.
        let cycle = group
            .motions
            .get(first)
            .and_then(|m| cycle_length_frames(m).ok())
            .map_or(first_frames, |c| {
                (c.round() as usize).clamp(2, first_frames)
            });
        let frames = group.motions.iter().map(|m| m.nrows()).sum();
        let frames_squared = group.motions.iter().map(|m| m.nrows() * m.nrows()).sum();
        let unit = WorkUnit::Dtw {
            frames,
            frames_squared,
            cycle_frames: cycle,
            dims,
        };
        return (unit, cycle);
    }
    let cycles = mgpm_cycles(&params.mgpm);
    let Some(plan) = plan else {
        // The fit will fail to start and say why; size it as if all frames.
        let frames: usize = group.motions.iter().map(|m| m.nrows()).sum();
        let rows = match params.mgpm.max_frames {
            0 => frames,
            cap => frames.min(cap),
        };
        let unit = WorkUnit::Mgpm { rows, dims, cycles };
        return (unit, first_frames);
    };
    // synthesize: one cycle at the neutral group's mean Δθ, whose start
    // is 2π / cycle length per clip (the fit moves it little).
    let lengths = plan.cycle_lengths_frames();
    let mean_step: f64 =
        neutral.iter().map(|&m| 1.0 / lengths[m]).sum::<f64>() / neutral.len().max(1) as f64;
    let mean_rows = if mean_step > 0.0 && mean_step.is_finite() {
        ((1.0 / mean_step).round() as usize).max(2)
    } else {
        first_frames
    };
    let unit = WorkUnit::Mgpm {
        rows: plan.rows(),
        dims,
        cycles,
    };
    (unit, mean_rows)
}

/// SCG cycles of one MGPM fit at most: both stages, every start.
fn mgpm_cycles(options: &MgpmOptions) -> usize {
    (options.stage1_cycles + options.cycles) * (options.restarts + 1)
}

/// The GP parts' (input dims, output dims), as `start_regression` builds them.
pub(super) fn gp_parts(
    params: &LearnParams,
    joint_names: &[String],
    dims: usize,
) -> Vec<(Vec<usize>, Vec<usize>)> {
    match params.regression {
        Regression::BodyParts => {
            BodyParts::for_layout(joint_names, params.include_root_tilt).dims()
        }
        Regression::WholePose => vec![((0..dims).collect(), (0..dims).collect())],
        Regression::None => Vec::new(),
    }
}

impl Learner {
    /// The sized units of this training (what `fraction_done` weighs).
    pub fn work_plan(&self) -> &WorkPlan {
        &self.plan
    }

    pub fn progress(&self) -> LearnProgress {
        match self.stage {
            LearnStage::PhaseMatching => {
                let (cycle, objective, within) =
                    self.fitter.as_ref().map_or((0, f64::NAN, 0.0), |f| {
                        let p = f.progress();
                        (p.cycle, p.objective, fit_fraction(&p, &self.params.mgpm))
                    });
                LearnProgress {
                    stage: self.stage,
                    unit: self.group,
                    units: self.groups.len(),
                    cycle,
                    objective,
                    fraction_done: self.plan.phase_fraction(self.group, within),
                }
            }
            LearnStage::Regression => {
                let gp = self.gp.as_ref();
                let done_parts = gp.map_or(0, |g| g.done.len());
                let p = gp.and_then(|g| g.trainers.first()).map(|t| t.progress());
                let (run, runs, cycle, f) =
                    p.map_or((0, 1, 0, f64::NAN), |p| (p.run, p.runs, p.cycle, p.f_now));
                let within = (run as f64 + (cycle as f64 / self.params.gp_cycles as f64).min(1.0))
                    / runs.max(1) as f64;
                LearnProgress {
                    stage: self.stage,
                    unit: run,
                    units: runs,
                    cycle,
                    objective: f,
                    fraction_done: self.plan.regression_fraction(done_parts, within),
                }
            }
            LearnStage::Done => LearnProgress {
                stage: self.stage,
                unit: 0,
                units: 0,
                cycle: 0,
                objective: f64::NAN,
                fraction_done: 1.0,
            },
        }
    }
}

/// How far one content's MGPM fit is, 0 to 1, over all its stages and
/// starts: the stage's own cycle count restarts at 0 when Δθ is freed, and
/// the progress bar must not go back with it.
fn fit_fraction(p: &FitProgress, options: &MgpmOptions) -> f64 {
    let per_start = options.stage1_cycles + options.cycles;
    let total = (per_start * (options.restarts + 1)).max(1);
    let before_stage = match p.stage {
        FitStage::FixedStep => 0,
        FitStage::Full => options.stage1_cycles,
        FitStage::Done => return 1.0,
    };
    let done = p.restart * per_start + before_stage + p.cycle;
    (done as f64 / total as f64).min(1.0)
}

#[cfg(test)]
#[path = "progress_tests.rs"]
mod tests;
