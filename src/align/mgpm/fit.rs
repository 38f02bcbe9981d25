//! Fitting the MGPM: initialisation, an optional first stage with the phase
//! steps held, restarts, all driven as a stepper (method.md §1.7).
//!
//! Initialisation, per motion m:
//!   Δθ_m = 2π / (cycle length of m in frames)            (cycle.rs)
//!   θ0_m = circular cross-correlation against the gauge motion
//!   ξ: `StyleInit::Shared` gives B = e0 and attribute k = e0 + e_k, so
//!      every motion shares a component (never start A and B orthogonal);
//!      `StyleInit::OneHot` gives ξ_m = e_m (the classic multilinear start).
//!   γ = 1, β = e, w = 1 (the GPDM example's start).
//! Rows: each clip's steady part (`steady.rs`, with `steady_only`), every
//! stride-th frame. SCG moves the phases in centred, scaled coordinates
//! (`coords.rs`, `PhaseCoordinates::Centred`).
//! The gauge (a common shift of every θ0) is fixed by holding θ0 of the
//! first motion of the neutral group at 0. Restarts shift the other
//! groups' θ0 by ±0.5, ±1.0, ... rad, because the offset between groups is
//! the weakly identified direction; the lowest objective wins.

use super::coords::{
    held_centres, params_at, regauge, to_scale_optimum, Masked, PhaseCoordinates, PhaseFrame,
};
use super::cycle::{circular_phase_offset_rad, cycle_lengths_frames, wrap_rad};
use super::data::validate_motions;
use super::data::MgpmData;
use super::model::{Layout, MgpmModel, MgpmObjective};
use super::options::{MgpmOptions, StyleInit, Subsample};
use super::steady::steady_span;
use super::MgpmError;
use crate::gp::{Scg, ScgOptions};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FitStage {
    /// Δθ held at its start.
    FixedStep,
    /// Every parameter but the gauge free.
    Full,
    Done,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitProgress {
    pub stage: FitStage,
    /// 0 for the first start.
    pub restart: usize,
    /// SCG cycles run in this stage of this start.
    pub cycle: usize,
    /// Objective at the current point of this start.
    pub objective: f64,
    /// Lowest objective of the finished starts (+inf before the first).
    pub best_objective: f64,
}

/// The MGPM fit as a stepper: `step(budget)` runs at most `budget` SCG
/// cycles and returns, so a Worker can report and cancel in between.
#[derive(Clone, Debug)]
pub struct MgpmFitter {
    objective: MgpmObjective,
    options: MgpmOptions,
    cycle_lengths: Vec<f64>,
    start: Vec<f64>,
    restart: usize,
    stage: FitStage,
    current: Vec<f64>,
    free: Vec<usize>,
    scg: Option<Scg>,
    best: Option<(f64, Vec<f64>)>,
    /// Some in centred phase coordinates (coords.rs).
    phase_frame: Option<PhaseFrame>,
    /// c of every motion at the start of the running stage (centred).
    held_centre: Vec<f64>,
    /// Every stage that stopped at its cycle cap: (restart, stage).
    capped: Vec<(usize, FitStage)>,
}

impl MgpmFitter {
    pub fn new(
        motions: &[DMatrix<f64>],
        groups: &[usize],
        options: MgpmOptions,
    ) -> Result<MgpmFitter, MgpmError> {
        validate_motions(motions, groups)?;
        options.check(motions.len())?;
        let plan = RowPlan::new(motions, &options)?;
        MgpmFitter::with_plan(motions, groups, options, plan)
    }

    /// As [`MgpmFitter::new`] with the rows already planned (by
    /// [`RowPlan::new`] on the same motions and options), so a caller that
    /// sized the fit beforehand does not estimate the cycles twice.
    pub fn with_plan(
        motions: &[DMatrix<f64>],
        groups: &[usize],
        options: MgpmOptions,
        plan: RowPlan,
    ) -> Result<MgpmFitter, MgpmError> {
        validate_motions(motions, groups)?;
        options.check(motions.len())?;
        let RowPlan {
            cycle_lengths,
            spans,
            strides,
        } = plan;
        if cycle_lengths.len() != motions.len() {
            return Err(MgpmError::Shape(format!(
                "a row plan for {} motions, given {}",
                cycle_lengths.len(),
                motions.len()
            )));
        }
        let data = MgpmData::with_spans(motions, groups, &strides, &spans)?;

        let labels = distinct_labels(groups);
        let style_dim = match options.style_init {
            StyleInit::Shared => labels.len(),
            StyleInit::OneHot => motions.len(),
        };
        let objective = MgpmObjective::new(data, style_dim, options.priors);
        let layout = objective.layout;
        let gauge = objective.data().gauge_motion();

        let mut start = vec![0.0; layout.len()];
        for (m, &group) in groups.iter().enumerate() {
            match options.style_init {
                StyleInit::Shared => {
                    start[layout.xi(m, 0)] = 1.0;
                    let rank = labels.iter().position(|&l| l == group).unwrap_or(0);
                    if rank > 0 {
                        start[layout.xi(m, rank)] = 1.0;
                    }
                }
                StyleInit::OneHot => start[layout.xi(m, m)] = 1.0,
            }
            start[layout.dtheta(m)] = 2.0 * PI / cycle_lengths[m];
        }
        // Offsets between the fitted spans, then θ0 at frame 0 of each clip.
        let span_of = |m: usize| {
            let (first, end) = spans[m];
            motions[m].rows(first, end - first).into_owned()
        };
        let gauge_span = span_of(gauge);
        let gauge_start = spans[gauge].0 as f64 * start[layout.dtheta(gauge)];
        for m in 0..motions.len() {
            if m != gauge {
                let dtheta = start[layout.dtheta(m)];
                let offset = circular_phase_offset_rad(
                    &gauge_span,
                    start[layout.dtheta(gauge)],
                    &span_of(m),
                    dtheta,
                )?;
                start[layout.theta0(m)] = match spans[m].0 == 0 && spans[gauge].0 == 0 {
                    true => offset,
                    false => wrap_rad(offset + gauge_start - spans[m].0 as f64 * dtheta),
                };
            }
        }
        start[layout.ln_beta()] = 1.0;

        let phase_frame = match options.phase_coordinates {
            PhaseCoordinates::Raw => None,
            PhaseCoordinates::Centred => Some(PhaseFrame::of(objective.data())),
        };
        let mut fitter = MgpmFitter {
            phase_frame,
            held_centre: Vec::new(),
            objective,
            options,
            cycle_lengths,
            current: start.clone(),
            start,
            restart: 0,
            stage: FitStage::Done,
            free: Vec::new(),
            scg: None,
            best: None,
            capped: Vec::new(),
        };
        fitter.begin_restart(0);
        Ok(fitter)
    }

    pub fn layout(&self) -> Layout {
        self.objective.layout
    }
    pub fn data(&self) -> &MgpmData {
        self.objective.data()
    }
    /// The cycle lengths (frames) used to initialise Δθ.
    pub fn cycle_lengths_frames(&self) -> &[f64] {
        &self.cycle_lengths
    }
    /// The first start's parameters.
    pub fn initial_params(&self) -> &[f64] {
        &self.start
    }
    pub fn is_done(&self) -> bool {
        self.stage == FitStage::Done
    }

    /// The stages that stopped at their cycle cap instead of converging,
    /// as (restart, stage): a fit with any is not a converged optimum.
    pub fn capped_stages(&self) -> &[(usize, FitStage)] {
        &self.capped
    }

    /// Runs up to `budget` SCG cycles.
    pub fn step(&mut self, budget: usize) -> FitProgress {
        let mut remaining = budget;
        while remaining > 0 && self.stage != FitStage::Done {
            let limit = match self.stage {
                FitStage::FixedStep => self.options.stage1_cycles,
                _ => self.options.cycles,
            };
            let layout = self.objective.layout;
            let frame = self.phase_frame.as_ref();
            let starting = self.scg.is_none();
            if starting {
                self.held_centre = held_centres(layout, &self.current, frame);
            }
            // One view of the objective per pass serves both the start
            // (SCG's first value and gradient) and the cycles.
            let mut masked = Masked::new(
                &mut self.objective,
                &mut self.current,
                &self.free,
                frame,
                &self.held_centre,
            )
            .profiling_scale(self.options.profile_scale);
            if starting {
                let options = ScgOptions {
                    tol_x: self.options.tol_x,
                    tol_f: self.options.tol_f,
                    max_cycles: limit.max(1),
                    rel_tol_f: match self.stage {
                        FitStage::FixedStep => self.options.stage1_rel_tol_f,
                        _ => self.options.rel_tol_f,
                    },
                };
                let x0 = masked.gather();
                self.scg = Some(Scg::new(&mut masked, x0, options));
            }
            let Some(scg) = self.scg.as_mut() else { break };
            let before = scg.cycles();
            let stopped = scg.step(&mut masked, remaining);
            remaining = remaining.saturating_sub((scg.cycles() - before).max(1));
            if let Some(stop) = stopped {
                if stop == crate::gp::ScgStop::MaxCycles {
                    self.capped.push((self.restart, self.stage));
                }
                let x = scg.x().to_vec();
                masked.scatter(&x);
                if self.options.profile_scale {
                    let priors = self.objective.priors;
                    to_scale_optimum(layout, &priors, &mut self.current);
                }
                if frame.is_some() {
                    regauge(
                        layout,
                        &mut self.current,
                        self.objective.data().gauge_motion(),
                    );
                }
                self.scg = None;
                self.advance();
            }
        }
        self.progress()
    }

    /// Runs to the end.
    pub fn run(&mut self) -> FitProgress {
        while !self.is_done() {
            self.step(usize::MAX);
        }
        self.progress()
    }

    /// The best parameters found so far (the current start counts), as a
    /// model. Errors when no start gave a finite objective.
    pub fn model(&mut self) -> Result<MgpmModel, MgpmError> {
        let mut candidate = self.best.clone();
        if self.stage != FitStage::Done {
            let layout = self.objective.layout;
            let mut current = match &self.scg {
                Some(scg) => params_at(
                    layout,
                    &self.current,
                    &self.free,
                    self.phase_frame.as_ref(),
                    &self.held_centre,
                    scg.x(),
                ),
                None => self.current.clone(),
            };
            if self.phase_frame.is_some() {
                regauge(layout, &mut current, self.objective.data().gauge_motion());
            }
            if self.options.profile_scale {
                to_scale_optimum(layout, &self.objective.priors, &mut current);
            }
            let value = self.objective.value(&current);
            if candidate.as_ref().is_none_or(|(best, _)| value < *best) {
                candidate = Some((value, current));
            }
        }
        match candidate {
            Some((objective, params)) if objective.is_finite() => Ok(MgpmModel {
                data: self.objective.data().clone(),
                layout: self.objective.layout,
                priors: self.objective.priors,
                params,
                objective,
            }),
            _ => Err(MgpmError::NotPositiveDefinite),
        }
    }

    pub fn progress(&self) -> FitProgress {
        let objective = match &self.scg {
            Some(scg) => scg.f_now(),
            None => self.best.as_ref().map_or(f64::INFINITY, |b| b.0),
        };
        FitProgress {
            stage: self.stage,
            restart: self.restart,
            cycle: self.scg.as_ref().map_or(0, |s| s.cycles()),
            objective,
            best_objective: self.best.as_ref().map_or(f64::INFINITY, |b| b.0),
        }
    }

    fn begin_restart(&mut self, restart: usize) {
        self.restart = restart;
        self.current = self.start.clone();
        if restart > 0 {
            let layout = self.objective.layout;
            let data = self.objective.data();
            let gauge = data.gauge_motion();
            let gauge_group = data.groups[gauge];
            let single_group = data.groups.iter().all(|&g| g == gauge_group);
            // ±0.5, ±1.0, ±1.5, ... rad.
            let magnitude = 0.5 * restart.div_ceil(2) as f64;
            let shift = if restart % 2 == 1 {
                magnitude
            } else {
                -magnitude
            };
            for m in 0..layout.motions {
                if m != gauge && (single_group || data.groups[m] != gauge_group) {
                    self.current[layout.theta0(m)] += shift;
                }
            }
        }
        self.stage = if self.options.stage1_cycles > 0 {
            FitStage::FixedStep
        } else {
            FitStage::Full
        };
        self.set_free();
    }

    fn set_free(&mut self) {
        let layout = self.objective.layout;
        let gauge = self.objective.data().gauge_motion();
        self.free = (0..layout.len())
            .filter(|&i| {
                let gauge_held = self.options.fix_gauge && i == layout.theta0(gauge);
                let step_held = self.stage == FitStage::FixedStep
                    && (layout.dtheta(0)..layout.dtheta(0) + layout.motions).contains(&i);
                !gauge_held && !step_held
            })
            .collect();
    }

    fn advance(&mut self) {
        match self.stage {
            FitStage::FixedStep => {
                self.stage = FitStage::Full;
                self.set_free();
            }
            FitStage::Full => {
                // A later start wins only by a clear margin, so a near-tie
                // (rounding, 1e-9 of the objective) keeps the earlier one.
                let value = self.objective.value(&self.current);
                let margin = |best: f64| 1e-7 * best.abs().max(1.0);
                if self
                    .best
                    .as_ref()
                    .is_none_or(|(best, _)| value < *best - margin(*best))
                {
                    self.best = Some((value, self.current.clone()));
                }
                if self.restart < self.options.restarts {
                    self.begin_restart(self.restart + 1);
                } else {
                    self.stage = FitStage::Done;
                }
            }
            FitStage::Done => {}
        }
    }
}

/// Which frames of each motion the fit uses: the cycle lengths (frames)
/// that start Δθ, each clip's fitted span and its stride. Known before the
/// fit runs, so the cost of the fit (cubic in the rows) is too.
#[derive(Clone, Debug, PartialEq)]
pub struct RowPlan {
    cycle_lengths: Vec<f64>,
    spans: Vec<(usize, usize)>,
    strides: Vec<usize>,
}

impl RowPlan {
    pub fn new(motions: &[DMatrix<f64>], options: &MgpmOptions) -> Result<RowPlan, MgpmError> {
        options.check(motions.len())?;
        let cycle_lengths = match &options.cycle_lengths_frames {
            Some(lengths) => lengths.clone(),
            None => cycle_lengths_frames(motions)?,
        };
        let mut spans: Vec<(usize, usize)> = motions
            .iter()
            .zip(&cycle_lengths)
            .map(|(m, &cycle)| match options.steady_only {
                true => steady_span(m, cycle),
                false => (0, m.nrows()),
            })
            .collect();
        let total: usize = spans.iter().map(|(start, end)| end - start).sum();
        let strides: Vec<usize> = match options.subsample {
            Subsample::Shared => {
                let shortest_cycle = cycle_lengths.iter().copied().fold(f64::INFINITY, f64::min);
                let stride = subsample_stride(
                    total,
                    options.max_frames,
                    shortest_cycle,
                    options.min_samples_per_cycle,
                );
                vec![stride; motions.len()]
            }
            Subsample::PerMotion if options.max_frames == 0 || total <= options.max_frames => {
                vec![1; motions.len()]
            }
            Subsample::PerMotion => {
                let share = (options.max_frames / motions.len()).max(1);
                let strides: Vec<usize> = spans
                    .iter()
                    .zip(&cycle_lengths)
                    .map(|(&(start, end), &cycle)| {
                        subsample_stride(end - start, share, cycle, options.min_samples_per_cycle)
                    })
                    .collect();
                // The alias cap can leave a long clip more rows than its
                // share (a 600-frame walk at stride 5 keeps 120): keep the
                // middle `share · stride` frames of its span instead, still
                // several whole cycles, so `max_frames` bounds the fit.
                for (span, &stride) in spans.iter_mut().zip(&strides) {
                    if !options.bound_rows {
                        break;
                    }
                    let (start, end) = *span;
                    let window = share * stride;
                    if end - start > window {
                        let first = start + (end - start - window) / 2;
                        *span = (first, first + window);
                    }
                }
                strides
            }
        };
        Ok(RowPlan {
            cycle_lengths,
            spans,
            strides,
        })
    }

    /// Training rows N: every stride-th frame of each span
    /// (`MgpmData::with_spans` keeps exactly these).
    pub fn rows(&self) -> usize {
        self.spans
            .iter()
            .zip(&self.strides)
            .map(|(&(start, end), &stride)| (end - start).div_ceil(stride.max(1)))
            .sum()
    }

    /// The cycle lengths (frames) that start Δθ, one per motion.
    pub fn cycle_lengths_frames(&self) -> &[f64] {
        &self.cycle_lengths
    }
}

/// Fits to the end and returns the model.
pub fn fit(
    motions: &[DMatrix<f64>],
    groups: &[usize],
    options: MgpmOptions,
) -> Result<MgpmModel, MgpmError> {
    let mut fitter = MgpmFitter::new(motions, groups, options)?;
    fitter.run();
    fitter.model()
}

/// s = ceil(N / max_frames), but never so large that a cycle keeps fewer
/// than `min_samples` rows (phase aliasing would mislead the fit).
fn subsample_stride(
    total_frames: usize,
    max_frames: usize,
    shortest_cycle: f64,
    min_samples: usize,
) -> usize {
    if max_frames == 0 || total_frames <= max_frames {
        return 1;
    }
    let wanted = total_frames.div_ceil(max_frames);
    let alias_limit = (shortest_cycle / min_samples as f64).floor().max(1.0) as usize;
    wanted.min(alias_limit).max(1)
}

/// The distinct group labels, ascending (the first is the neutral group).
pub(crate) fn distinct_labels(groups: &[usize]) -> Vec<usize> {
    let mut labels = groups.to_vec();
    labels.sort_unstable();
    labels.dedup();
    labels
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::align::mgpm::synthesize;

    /// Walk-like clips: shared shape, attribute group with an offset, a
    /// smaller swing and a longer cycle.
    fn clip(frames: usize, period: f64, phase0: f64, attribute: bool) -> DMatrix<f64> {
        DMatrix::from_fn(frames, 5, |t, d| {
            let phi = phase0 + 2.0 * PI * t as f64 / period;
            let (offset, gain) = if attribute { (0.2, 0.7) } else { (0.0, 1.0) };
            offset * d as f64
                + gain * (phi + 0.7 * d as f64).sin()
                + 0.15 * (2.0 * phi + d as f64).cos()
        })
    }

    fn walks() -> (Vec<DMatrix<f64>>, Vec<usize>, Vec<f64>) {
        let periods = vec![30.0, 31.0, 36.0, 35.0];
        let motions = vec![
            clip(90, periods[0], 0.0, false),
            clip(31, periods[1], 1.0, false),
            clip(80, periods[2], 2.0, true),
            clip(100, periods[3], -1.0, true),
        ];
        (motions, vec![0, 0, 1, 1], periods)
    }

    fn quick() -> MgpmOptions {
        MgpmOptions {
            stage1_cycles: 10,
            cycles: 40,
            ..MgpmOptions::default()
        }
    }

    #[test]
    fn fitted_phase_steps_match_cycle_lengths_within_five_percent() {
        let (motions, groups, periods) = walks();
        let model = fit(&motions, &groups, quick()).unwrap();
        for (m, period) in periods.iter().enumerate() {
            let fitted = 2.0 * PI / model.dtheta_rad(m);
            assert!(
                (fitted - period).abs() / period < 0.05,
                "motion {m}: {fitted} vs {period}"
            );
        }
        let means = synthesize(&model, 0, 1).unwrap();
        let expected_ratio = (1.0 / 36.0 + 1.0 / 35.0) / (1.0 / 30.0 + 1.0 / 31.0);
        assert!(
            (means.step_ratio - expected_ratio).abs() < 0.03,
            "ratio {}",
            means.step_ratio
        );
    }

    #[test]
    fn synthesised_difference_recovers_the_style_offset_within_0_1() {
        let (motions, groups, _) = walks();
        let model = fit(&motions, &groups, quick()).unwrap();
        let means = synthesize(&model, 0, 1).unwrap();
        // The attribute adds 0.2·d to every pose and shrinks the swing, so
        // the cycle-mean of Δq in column d is 0.2·d.
        for d in 0..5 {
            let mean_dq = means.dq.column(d).mean();
            assert!(
                (mean_dq - 0.2 * d as f64).abs() < 0.1,
                "column {d}: {mean_dq}"
            );
        }
    }

    #[test]
    fn gauge_motion_keeps_theta0_zero_and_stage_one_holds_the_steps() {
        let (motions, groups, _) = walks();
        let mut fitter = MgpmFitter::new(&motions, &groups, quick()).unwrap();
        let layout = fitter.layout();
        let start = fitter.initial_params().to_vec();
        assert_eq!(start[layout.theta0(0)], 0.0);
        let progress = fitter.step(10);
        assert_eq!(
            progress.stage,
            FitStage::Full,
            "stage 1 spent its 10 cycles"
        );
        let after_stage1 = fitter.model().unwrap();
        for m in 0..layout.motions {
            assert_eq!(after_stage1.dtheta_rad(m), start[layout.dtheta(m)]);
        }
        fitter.run();
        let model = fitter.model().unwrap();
        assert_eq!(model.theta0_rad(0), 0.0);
        assert!(model.objective < after_stage1.objective);
    }

    #[test]
    fn step_respects_its_budget_and_restarts_keep_the_lowest_objective() {
        let (motions, groups, _) = walks();
        let options = MgpmOptions {
            restarts: 2,
            ..quick()
        };
        let mut fitter = MgpmFitter::new(&motions, &groups, options).unwrap();
        let progress = fitter.step(3);
        assert_eq!(
            (progress.stage, progress.cycle, progress.restart),
            (FitStage::FixedStep, 3, 0)
        );
        let mut finished = Vec::new();
        let mut last_restart = 0;
        while !fitter.is_done() {
            let p = fitter.step(7);
            if p.restart != last_restart {
                finished.push(p.best_objective);
                last_restart = p.restart;
            }
        }
        let progress = fitter.step(5);
        assert_eq!(progress.stage, FitStage::Done);
        assert_eq!(progress.restart, 2);
        let model = fitter.model().unwrap();
        assert_eq!(model.objective, progress.best_objective);
        assert!(finished.iter().all(|&f| model.objective <= f));
    }

    #[test]
    fn fitter_rejects_bad_options_and_inputs() {
        let (motions, groups, _) = walks();
        let bad = MgpmOptions {
            cycles: 0,
            ..MgpmOptions::default()
        };
        assert_eq!(
            MgpmFitter::new(&motions, &groups, bad).unwrap_err().code(),
            "mgpm.option"
        );
        let lengths = MgpmOptions {
            cycle_lengths_frames: Some(vec![30.0]),
            ..MgpmOptions::default()
        };
        assert_eq!(
            MgpmFitter::new(&motions, &groups, lengths)
                .unwrap_err()
                .code(),
            "mgpm.option"
        );
        let flat = vec![
            DMatrix::from_element(40, 3, 1.0),
            DMatrix::from_element(40, 3, 2.0),
        ];
        let err = MgpmFitter::new(&flat, &[0, 1], MgpmOptions::default()).unwrap_err();
        assert_eq!(err.code(), "mgpm.no_cycle");
        assert!(err.to_string().contains("motion 0"), "{err}");
    }

    /// The plan's row count is the fitter's N (the cost model reads it),
    /// for every way of thinning, and a plan made beforehand gives the
    /// same fit as planning inside `new`.
    #[test]
    fn planned_rows_are_the_fit_rows_and_a_given_plan_fits_the_same() {
        let (motions, groups, _) = walks();
        for (max_frames, subsample) in [
            (0, Subsample::PerMotion),
            (150, Subsample::PerMotion),
            (120, Subsample::PerMotion),
            (120, Subsample::Shared),
        ] {
            let options = MgpmOptions {
                max_frames,
                subsample,
                ..quick()
            };
            let plan = RowPlan::new(&motions, &options).unwrap();
            let mut planned =
                MgpmFitter::with_plan(&motions, &groups, options.clone(), plan.clone()).unwrap();
            let mut own = MgpmFitter::new(&motions, &groups, options).unwrap();
            assert_eq!(plan.rows(), own.data().rows(), "{max_frames} {subsample:?}");
            planned.step(12);
            own.step(12);
            assert_eq!(planned.model().unwrap().params, own.model().unwrap().params);
        }
        let plan = RowPlan::new(&motions[..3], &quick()).unwrap();
        let err = MgpmFitter::with_plan(&motions, &groups, quick(), plan).unwrap_err();
        assert_eq!(err.code(), "mgpm.shape");
    }

    #[test]
    fn subsampling_stride_respects_the_frame_cap_and_the_alias_limit() {
        assert_eq!(subsample_stride(600, 150, 32.0, 6), 4);
        assert_eq!(subsample_stride(600, 0, 32.0, 6), 1);
        assert_eq!(subsample_stride(100, 150, 32.0, 6), 1);
        // 2000 frames would want stride 14; a 30-frame cycle allows 5.
        assert_eq!(subsample_stride(2000, 150, 30.0, 6), 5);
    }
}
