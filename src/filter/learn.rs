//! Learning a filter (the paper's §III-A, method.md §0-§2, §4.7):
//!
//! 1. pose features of every clip, in one joint layout (matched by name);
//! 2. per content `g`, phase matching of its neutral and styled clips (MGPM
//!    or DTW) into mean motions `q_B(t)`, `q_A(t)` on one phase sequence;
//! 3. `Δq = q_A − q_B`, unified over contents;
//! 4. GP regression `q_B → Δq` trained by SCG;
//! 5. the step-size ratio `mean_A Δθ / mean_B Δθ` over all contents.
//!
//! [`Learner`] is a stepper: `step(budget)` runs at most `budget` optimiser
//! cycles and returns where it is, so a Worker can report and cancel.

use super::carry::CarryModel;
use super::model::{FilterModel, ModelPart};
use super::reference::{mean_rotations, to_relative};
use super::{FilterError, Provenance, StyleFilter, FILTER_FORMAT_VERSION};
use crate::align::mgpm::dtw_means::dtw_mean_motions;
use crate::align::mgpm::{
    cycle_length_frames, synthesize, MeanMotions, MgpmFitter, MgpmOptions, RowPlan,
};
use crate::features::FeatureOptions;
use crate::filter::roles::Role;
use crate::gp::{MultiGpConfig, MultiGpTrainer, OutputCoupling, Prior, ScgOptions, Widths};
use crate::motion::Clip;
use crate::Error;
use nalgebra::{DMatrix, Vector3};
use serde::{Deserialize, Serialize};

mod noise_floor;
mod parts;
mod prepare;
mod progress;

pub use noise_floor::NoiseFloor;
pub use parts::{part_of, BodyParts, Part};
use prepare::{prepare_groups, ContentGroup};
pub use progress::{WorkPlan, WorkUnit};

/// The paper preset's relative SCG tolerances: a run stops after two
/// successful steps in a row that change the objective by less than this
/// fraction of it (`ScgOptions::rel_tol_f`). The GPs (3 hyperparameters
/// each) converge well inside it. The MGPM's full stage must go further:
/// its objective is ~1e4 and the phase steps still move in their fifth
/// digit at 1e-9; at 1e-11 (with the scale profiled out) it stops in about
/// 60 cycles, where tightening it further changes nothing the filter uses.
/// Its first stage (Δθ held) only prepares the start and stops at 1e-6.
pub const PAPER_GP_REL_TOL: f64 = 1e-9;
pub const PAPER_MGPM_REL_TOL: f64 = 1e-11;
pub const PAPER_MGPM_STAGE1_REL_TOL: f64 = 1e-6;
/// Rows the paper preset's MGPM fits (20 per clip for 2+2 walks, each
/// clip's middle stretch of about three cycles at 6 rows a cycle): its
/// cost is cubic in them; 150 fitted the same phase steps to 1e-4 rad per
/// frame at 3.5x the time.
pub const PAPER_MGPM_MAX_FRAMES: usize = 80;
/// Cycle caps of the paper preset: safety nets far above what the
/// tolerance needs; a run that reaches one is named in `Provenance.notes`.
pub const PAPER_GP_CYCLE_CAP: usize = 2000;
pub const PAPER_MGPM_STAGE1_CAP: usize = 1000;
pub const PAPER_MGPM_CYCLE_CAP: usize = 3000;

/// Named parameter sets. `Paper` is the paper's method exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Preset {
    /// MGPM phase matching per content; one ARD GP per pose dimension over
    /// the whole pose (63 NETLAB GPs), zero offset.
    Paper,
    /// Built to carry style to unseen contents: DTW phase matching per
    /// content (no MGPM), a constant mean offset, and per-body-part GPs
    /// with tied widths on the residual (see `parts`), in the relative
    /// chart (`reference`).
    Unified,
    /// The default: only what carries to contents unlike the training
    /// ones (`carry`): per joint, the mean posture change in the joint's
    /// own frame, right-multiplied onto the input clip's own mean, shrunk
    /// by its sampling uncertainty (the amplitude gain is there too, off:
    /// `carry_amplitude`). No pose-dependent regression; DTW matching for
    /// the step-size ratio only.
    Carry,
}

impl Preset {
    /// Every preset, the default first.
    pub const ALL: [Preset; 3] = [Preset::Carry, Preset::Paper, Preset::Unified];

    /// The preset the CLI and a plain `LearnParams` use.
    pub const DEFAULT: Preset = Preset::Carry;

    pub fn name(self) -> &'static str {
        match self {
            Preset::Paper => "paper",
            Preset::Unified => "unified",
            Preset::Carry => "carry",
        }
    }

    pub fn from_name(name: &str) -> Option<Preset> {
        Preset::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// How neutral and styled clips of one content are put in phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum PhaseMatcher {
    /// The paper: a multifactor GP with circle dynamics per content.
    Mgpm,
    /// Dynamic time warping against one cycle of the first neutral clip:
    /// fast, and also defined for contents that are not cyclic (a bow).
    Dtw,
}

/// The pose-dependent regression of the delta.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Regression {
    /// One GP block over the whole pose (the paper).
    WholePose,
    /// One GP block per body part, each reading its own joints.
    BodyParts,
    /// No GP: the constant offset alone (needs `mean_offset`).
    None,
}

/// A clip with the part it plays.
#[derive(Clone, Debug)]
pub struct TrainingClip {
    pub clip: Clip,
    /// The kind of motion: clips are phase-matched within a content.
    pub content: String,
    pub role: Role,
}

/// Training parameters. Build with [`LearnParams::preset`], adjust, and
/// the learner checks them once.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnParams {
    pub preset: Preset,
    pub up_axis: [f64; 3],
    pub include_root_tilt: bool,
    pub phase_matcher: PhaseMatcher,
    pub mgpm: MgpmOptions,
    /// GP kernel widths: one per input (ARD, NETLAB) or tied (the paper's μ).
    pub widths: Widths,
    pub coupling: OutputCoupling,
    pub gp_cycles: usize,
    /// Relative objective tolerance of every GP's SCG
    /// (`ScgOptions::rel_tol_f`; 0: NETLAB's absolute tolerances only).
    pub gp_rel_tol: f64,
    /// Learn the mean pose difference as a constant and regress the rest.
    pub mean_offset: bool,
    /// How the pose-dependent part of the delta is regressed.
    pub regression: Regression,
    /// Express poses relative to the neutral clips' mean rotations
    /// (`reference`) instead of the paper's absolute exp-maps.
    pub relative_to_reference: bool,
    /// Most rows the GP trains on (evenly thinned beyond it).
    pub max_gp_rows: usize,
    pub default_alpha: f64,
    /// A noise floor for every regression GP: NETLAB's Gaussian prior on
    /// its log noise variance (`noise_floor`). `None`: no prior (NETLAB's
    /// `gp(nin, 'sqexp')`, the paper).
    pub noise_floor: Option<NoiseFloor>,
    /// Learn the transferable posture change (`carry`).
    pub carry: bool,
    /// With `carry`, also the per-joint amplitude gain about the clip's
    /// own mean. Off in the preset: on dataset 1 it lowered the mean and
    /// the worst pair in every split tried (walks, leave one content out,
    /// held-out takes; see the `carry` preset's report in issue 17).
    pub carry_amplitude: bool,
}

impl LearnParams {
    pub fn preset(preset: Preset) -> LearnParams {
        let base = LearnParams {
            preset,
            up_axis: [0.0, 1.0, 0.0],
            include_root_tilt: true,
            phase_matcher: PhaseMatcher::Mgpm,
            mgpm: MgpmOptions::default(),
            widths: Widths::Ard,
            coupling: OutputCoupling::Independent,
            gp_cycles: 100,
            gp_rel_tol: 0.0,
            mean_offset: false,
            regression: Regression::WholePose,
            relative_to_reference: false,
            max_gp_rows: 400,
            default_alpha: 1.0,
            noise_floor: None,
            carry: false,
            carry_amplitude: false,
        };
        match preset {
            // The paper's method made a well-posed function of its data:
            // one chart for every clip (the relative chart, so a joint near
            // 180° is not split over the ±π branches), the paper's kernel
            // with one width μ (tied widths: 3 hyperparameters per GP, not
            // 66 on ~30 rows) and a noise floor bounding cond(C), and every
            // SCG run stopped by a relative tolerance, not a cycle count.
            Preset::Paper => LearnParams {
                widths: Widths::Tied,
                relative_to_reference: true,
                noise_floor: Some(NoiseFloor::PAPER),
                gp_cycles: PAPER_GP_CYCLE_CAP,
                gp_rel_tol: PAPER_GP_REL_TOL,
                mgpm: MgpmOptions {
                    rel_tol_f: PAPER_MGPM_REL_TOL,
                    stage1_rel_tol_f: PAPER_MGPM_STAGE1_REL_TOL,
                    // Only the relative tolerances stop a stage: NETLAB's
                    // absolute 1e-4 stopped the full fit early, mid-valley.
                    tol_x: 0.0,
                    tol_f: 0.0,
                    max_frames: PAPER_MGPM_MAX_FRAMES,
                    profile_scale: true,
                    bound_rows: true,
                    stage1_cycles: PAPER_MGPM_STAGE1_CAP,
                    cycles: PAPER_MGPM_CYCLE_CAP,
                    ..MgpmOptions::default()
                },
                ..base
            },
            Preset::Unified => LearnParams {
                widths: Widths::Tied,
                mean_offset: true,
                regression: Regression::BodyParts,
                relative_to_reference: true,
                phase_matcher: PhaseMatcher::Dtw,
                // Several contents give hundreds of aligned frames; the GP
                // cost is cubic in them and neighbouring frames add little.
                max_gp_rows: 150,
                noise_floor: Some(NoiseFloor::UNIFIED),
                ..base
            },
            Preset::Carry => LearnParams {
                relative_to_reference: true,
                phase_matcher: PhaseMatcher::Dtw,
                regression: Regression::None,
                carry: true,
                ..base
            },
        }
    }

    fn check(&self) -> Result<(), FilterError> {
        let up = Vector3::from(self.up_axis);
        if !(up.iter().all(|v| v.is_finite()) && up.norm() > 1e-9) {
            return Err(FilterError::Param {
                name: "up_axis",
                reason: "must be finite and non-zero".into(),
            });
        }
        if self.gp_cycles == 0 || self.gp_cycles > 100_000 {
            return Err(FilterError::Param {
                name: "gp_cycles",
                reason: format!("{} is outside 1..=100000", self.gp_cycles),
            });
        }
        if self.regression == Regression::None && !self.mean_offset && !self.carry {
            return Err(FilterError::Param {
                name: "regression",
                reason: "without a GP the filter needs mean_offset or carry".into(),
            });
        }
        if self.max_gp_rows < 2 {
            return Err(FilterError::Param {
                name: "max_gp_rows",
                reason: "must be at least 2".into(),
            });
        }
        if let Some(f) = self.noise_floor {
            let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
            if !(ok(f.std_rad, 1e-6, 1.0) && ok(f.log_var, 1e-6, 1e6)) {
                return Err(FilterError::Param {
                    name: "noise_floor",
                    reason: format!(
                        "std {} rad must be in [1e-6, 1], log variance {} in [1e-6, 1e6]",
                        f.std_rad, f.log_var
                    ),
                });
            }
        }
        if !(self.default_alpha.is_finite() && (0.0..=10.0).contains(&self.default_alpha)) {
            return Err(FilterError::Param {
                name: "default_alpha",
                reason: format!("{} is outside [0, 10]", self.default_alpha),
            });
        }
        Ok(())
    }
}

/// Which stage training is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum LearnStage {
    PhaseMatching,
    Regression,
    Done,
}

/// What `step` reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnProgress {
    pub stage: LearnStage,
    /// Phase matching: content index; regression: GP run index.
    pub unit: usize,
    pub units: usize,
    /// Optimiser cycle within the unit.
    pub cycle: usize,
    pub objective: f64,
    /// Fraction of the training's estimated cost done, 0 to 1: the
    /// units' costs come from the problem's sizes (`progress`), so it
    /// tracks time. Never goes back; 1 exactly at Done.
    pub fraction_done: f64,
}

/// The training stepper.
pub struct Learner {
    params: LearnParams,
    attribute: String,
    groups: Vec<ContentGroup>,
    layout_names: (String, Vec<String>),
    provenance: Provenance,
    reference_rotations: Vec<[f64; 4]>,
    stage: LearnStage,
    group: usize,
    fitter: Option<MgpmFitter>,
    /// Each content's MGPM rows, planned at build to size its cost and
    /// handed to its fitter (None with DTW, or if planning failed: the
    /// fitter then plans again and reports the error).
    row_plans: Vec<Option<RowPlan>>,
    plan: WorkPlan,
    means: Vec<MeanMotions>,
    gp: Option<GpStage>,
    step_sums: [f64; 2],
    step_counts: [usize; 2],
}

struct GpStage {
    parts: Vec<(Vec<usize>, Vec<usize>)>,
    trainers: Vec<MultiGpTrainer>,
    done: Vec<crate::gp::MultiGpModel>,
    offset: Vec<f64>,
}

impl Learner {
    /// Checks the parameters and clips and computes every clip's features.
    pub fn new(clips: &[TrainingClip], params: LearnParams) -> Result<Learner, Error> {
        params.check()?;
        let options = FeatureOptions {
            up_axis: Vector3::from(params.up_axis),
            include_root_tilt: params.include_root_tilt,
            motion_root: None,
        };
        let mut prepared = prepare_groups(clips, &options)?;
        let reference_rotations = if params.relative_to_reference {
            let neutral = prepared.groups.iter().flat_map(|g| {
                g.motions
                    .iter()
                    .zip(&g.labels)
                    .filter(|(_, &l)| l == 0)
                    .map(|(m, _)| m)
            });
            let slots = prepared.groups[0].motions[0].ncols() / 3;
            let refs = mean_rotations(neutral, slots);
            for g in &mut prepared.groups {
                for m in &mut g.motions {
                    // Row-major rows for the conversion, then back.
                    let mut rows: Vec<f64> = m.transpose().as_slice().to_vec();
                    to_relative(&mut rows, &refs);
                    *m = DMatrix::from_row_slice(m.nrows(), m.ncols(), &rows);
                }
            }
            refs
        } else {
            Vec::new()
        };
        let provenance = Provenance {
            preset: params.preset.name().to_string(),
            clips: clips
                .iter()
                .map(|c| (c.clip.name.clone(), role_label(&c.role)))
                .collect(),
            phase_steps_rad: Vec::new(),
            notes: Vec::new(),
        };
        let row_plans: Vec<Option<RowPlan>> = prepared
            .groups
            .iter()
            .map(|g| match params.phase_matcher {
                PhaseMatcher::Mgpm => RowPlan::new(&g.motions, &params.mgpm).ok(),
                PhaseMatcher::Dtw => None,
            })
            .collect();
        let plan = WorkPlan::new(
            &prepared.groups,
            &row_plans,
            &params,
            &prepared.layout_names.1,
        );
        Ok(Learner {
            params,
            attribute: prepared.attribute,
            groups: prepared.groups,
            layout_names: prepared.layout_names,
            provenance,
            reference_rotations,
            stage: LearnStage::PhaseMatching,
            group: 0,
            fitter: None,
            row_plans,
            plan,
            means: Vec::new(),
            gp: None,
            step_sums: [0.0; 2],
            step_counts: [0; 2],
        })
    }

    pub fn attribute(&self) -> &str {
        &self.attribute
    }

    /// The mean motions found so far, one per content.
    pub fn mean_motions(&self) -> &[MeanMotions] {
        &self.means
    }

    /// Runs about `budget` optimiser cycles (at least one; a GP part's
    /// lockstep round may overshoot it, see `MultiGpTrainer::step`), stopping
    /// early at the end of a content's phase matching or a GP part so the
    /// caller sees each stage change.
    pub fn step(&mut self, budget: usize) -> Result<LearnProgress, Error> {
        let budget = budget.max(1);
        match self.stage {
            LearnStage::PhaseMatching => self.step_phase(budget)?,
            LearnStage::Regression => self.step_gp(budget)?,
            LearnStage::Done => {}
        }
        Ok(self.progress())
    }

    fn step_phase(&mut self, budget: usize) -> Result<(), Error> {
        if self.group >= self.groups.len() {
            return self.start_regression();
        }
        let group = &self.groups[self.group];
        if self.params.phase_matcher == PhaseMatcher::Dtw {
            let means = dtw_means(group)?;
            self.finish_group(means, None);
            return Ok(());
        }
        let fitter = match self.fitter.as_mut() {
            Some(fitter) => fitter,
            None => {
                let options = self.params.mgpm.clone();
                let fitter = match self.row_plans.get_mut(self.group).and_then(Option::take) {
                    Some(plan) => {
                        MgpmFitter::with_plan(&group.motions, &group.labels, options, plan)?
                    }
                    None => MgpmFitter::new(&group.motions, &group.labels, options)?,
                };
                self.fitter.insert(fitter)
            }
        };
        fitter.step(budget);
        if fitter.is_done() {
            for &(restart, stage) in fitter.capped_stages() {
                let cap = match stage {
                    crate::align::mgpm::FitStage::FixedStep => self.params.mgpm.stage1_cycles,
                    _ => self.params.mgpm.cycles,
                };
                self.provenance.notes.push(format!(
                    "{}: MGPM stage {stage:?} (start {restart}) stopped at its \
                     {cap}-cycle cap, not converged",
                    group.content
                ));
            }
            let fitted = fitter.model().and_then(|model| {
                let means = synthesize(&model, 0, 1)?;
                let steps: Vec<f64> = (0..group.names.len())
                    .map(|m| model.dtheta_rad(m))
                    .collect();
                Ok((means, steps))
            });
            // The MGPM can lock onto a reflected or wrong frequency on clips
            // that are barely cyclic; DTW still gives a usable pairing.
            let (means, steps) = match fitted {
                Ok((means, steps)) if steps.iter().all(|s| *s > 0.0) => (means, Some(steps)),
                Ok(_) | Err(_) => {
                    let note = format!("{}: MGPM fit unusable, DTW used", group.content);
                    self.provenance.notes.push(note);
                    (dtw_means(group)?, None)
                }
            };
            self.fitter = None;
            self.finish_group(means, steps);
        }
        Ok(())
    }

    /// Records one content's mean motions and its clips' phase steps
    /// (the MGPM's per clip, or `2π / cycle length` from the DTW matcher).
    fn finish_group(&mut self, means: MeanMotions, steps: Option<Vec<f64>>) {
        let group = &self.groups[self.group];
        for (m, name) in group.names.iter().enumerate() {
            let g = usize::from(group.labels[m] != 0);
            let dtheta = match &steps {
                Some(steps) => steps[m],
                None if g == 0 => means.dtheta_b_rad,
                None => means.dtheta_a_rad,
            };
            self.provenance.phase_steps_rad.push((name.clone(), dtheta));
            self.step_sums[g] += dtheta;
            self.step_counts[g] += 1;
        }
        self.means.push(means);
        self.group += 1;
    }

    fn start_regression(&mut self) -> Result<(), Error> {
        let dim = self.means.first().map_or(0, |m| m.q_b.ncols());
        let rows: usize = self.means.iter().map(|m| m.q_b.nrows()).sum();
        let stride = rows.div_ceil(self.params.max_gp_rows).max(1);
        let kept: Vec<(usize, usize)> = self
            .means
            .iter()
            .enumerate()
            .flat_map(|(g, m)| (0..m.q_b.nrows()).map(move |t| (g, t)))
            .step_by(stride)
            .collect();
        let mut x = DMatrix::zeros(kept.len(), dim);
        let mut t = DMatrix::zeros(kept.len(), dim);
        for (r, &(g, row)) in kept.iter().enumerate() {
            x.set_row(r, &self.means[g].q_b.row(row));
            t.set_row(r, &self.means[g].dq.row(row));
        }
        let mut offset = vec![0.0; dim];
        if self.params.mean_offset && !kept.is_empty() {
            for (d, o) in offset.iter_mut().enumerate() {
                *o = t.column(d).mean();
            }
            for (d, o) in offset.iter().enumerate() {
                t.column_mut(d).add_scalar_mut(-o);
            }
        }
        let parts = progress::gp_parts(&self.params, &self.layout_names.1, dim);
        let config = MultiGpConfig {
            widths: self.params.widths,
            coupling: self.params.coupling,
            prior: self.params.noise_floor.map_or(Prior::None, |f| f.prior()),
            scg: ScgOptions {
                max_cycles: self.params.gp_cycles,
                rel_tol_f: self.params.gp_rel_tol,
                ..ScgOptions::default()
            },
            init: None,
        };
        let trainers = parts
            .iter()
            .map(|(inputs, outputs): &(Vec<usize>, Vec<usize>)| {
                let xs = x.select_columns(inputs.iter());
                let ts = t.select_columns(outputs.iter());
                MultiGpTrainer::new(xs, ts, config.clone())
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.gp = Some(GpStage {
            parts,
            trainers,
            done: Vec::new(),
            offset,
        });
        self.stage = LearnStage::Regression;
        Ok(())
    }

    fn step_gp(&mut self, budget: usize) -> Result<(), Error> {
        let Some(gp) = self.gp.as_mut() else {
            self.stage = LearnStage::Done;
            return Ok(());
        };
        if let Some(trainer) = gp.trainers.first_mut() {
            if trainer.step(budget).finished {
                let (model, reports) = gp.trainers.remove(0).finish()?;
                let capped = reports
                    .iter()
                    .filter(|r| r.stop == crate::gp::ScgStop::MaxCycles)
                    .count();
                if capped > 0 {
                    let part = gp.done.len();
                    self.provenance.notes.push(format!(
                        "regression part {part}: {capped} of {} GPs stopped at the \
                         {}-cycle cap, not converged",
                        reports.len(),
                        self.params.gp_cycles
                    ));
                }
                gp.done.push(model);
            }
        }
        if gp.trainers.is_empty() {
            self.stage = LearnStage::Done;
        }
        Ok(())
    }

    /// Runs to the end.
    pub fn run(&mut self) -> Result<LearnProgress, Error> {
        while self.stage != LearnStage::Done {
            self.step(usize::MAX)?;
        }
        Ok(self.progress())
    }

    /// The trained filter; errors unless training is done.
    pub fn finish(self) -> Result<StyleFilter, Error> {
        let Some(gp) = self.gp.filter(|_| self.stage == LearnStage::Done) else {
            return Err(FilterError::Param {
                name: "learner",
                reason: "training has not finished".into(),
            }
            .into());
        };
        let dim = gp.offset.len();
        let carry = self.params.carry.then(|| {
            CarryModel::learn(
                self.groups
                    .iter()
                    .map(|g| (g.motions.as_slice(), g.labels.as_slice())),
                self.params.carry_amplitude,
            )
        });
        let parts = gp
            .parts
            .into_iter()
            .zip(gp.done)
            .map(|((input_dims, output_dims), gp)| ModelPart {
                input_dims,
                output_dims,
                gp,
            })
            .collect();
        let step_b = self.step_sums[0] / self.step_counts[0].max(1) as f64;
        let step_a = self.step_sums[1] / self.step_counts[1].max(1) as f64;
        Ok(StyleFilter {
            format_version: FILTER_FORMAT_VERSION,
            attribute: self.attribute,
            motion_root: self.layout_names.0,
            joints: self.layout_names.1,
            include_root_tilt: self.params.include_root_tilt,
            up_axis: self.params.up_axis,
            reference_rotations: self.reference_rotations,
            model: FilterModel {
                dim,
                offset: gp.offset,
                parts,
                carry,
            },
            step_ratio: step_a / step_b,
            default_alpha: self.params.default_alpha,
            default_strengths: None,
            default_parts: None,
            provenance: self.provenance,
        })
    }
}

/// DTW phase matching of one content. A clip with no detectable cycle (a
/// bow, a wave) counts as one cycle of its own length.
fn dtw_means(group: &ContentGroup) -> Result<MeanMotions, Error> {
    let lengths: Vec<f64> = group
        .motions
        .iter()
        .map(|m| cycle_length_frames(m).unwrap_or(m.nrows() as f64))
        .collect();
    Ok(dtw_mean_motions(
        &group.motions,
        &group.labels,
        0,
        1,
        Some(&lengths),
    )?)
}

fn role_label(role: &Role) -> String {
    match role {
        Role::Neutral => "neutral".into(),
        Role::Styled { attribute } => format!("styled:{attribute}"),
        Role::Test => "test".into(),
    }
}
