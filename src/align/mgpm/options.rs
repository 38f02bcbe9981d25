//! Checked settings of the MGPM fit (method.md §1.7, §8 items 3-6).

use super::coords::PhaseCoordinates;
use super::model::Priors;
use super::MgpmError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StyleInit {
    /// d_s = number of groups; ξ_B = e0, ξ of the k-th other group e0 + e_k.
    Shared,
    /// d_s = M, ξ_m = e_m.
    OneHot,
}

/// How training rows are thinned when there are more than `max_frames`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Subsample {
    /// One stride for every motion (`ceil(N / max_frames)`, alias-capped
    /// by the shortest cycle): a short clip is thinned as much as a long
    /// one and keeps only a handful of rows.
    Shared,
    /// Each motion gets an equal share `max_frames / M` of the rows: its
    /// own stride `ceil(T_m / share)`, capped so its own cycle keeps
    /// `min_samples_per_cycle` rows. A short clip keeps every frame (its
    /// Δθ and θ0 are as much parameters as a long clip's), long clips lose
    /// redundant repeats of their cycle, and N (the cubic cost) drops.
    PerMotion,
}

fn shared_subsample() -> Subsample {
    Subsample::Shared
}

fn raw_coordinates() -> PhaseCoordinates {
    PhaseCoordinates::Raw
}

/// Fit settings. Check them with [`MgpmOptions::check`] (the fitter does).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MgpmOptions {
    pub style_init: StyleInit,
    /// Keep every s-th frame so that at most this many rows remain (0: all
    /// frames). The cost is O(N³) per objective.
    pub max_frames: usize,
    /// The stride never leaves fewer samples than this per cycle.
    pub min_samples_per_cycle: usize,
    /// How rows are thinned (options stored before this field: `Shared`).
    /// Default `PerMotion`: under `Shared` the 31-frame walk_normal_002
    /// kept 6 rows and its fitted cycle swung from 25 to 437 frames between
    /// filters; whole, it fits 30-33 frames (toe-height measure 30.4).
    #[serde(default = "shared_subsample")]
    pub subsample: Subsample,
    /// SCG cycles with Δθ held at its start (0 skips the stage). Default
    /// 40 (was 15): at 15 the kernel width, noise and styles were still
    /// moving fast when Δθ was released, and the steps took the shock.
    pub stage1_cycles: usize,
    /// SCG cycles of the full fit. Default 120 (was 60): after 60 the
    /// real walks' fits had not converged (gradient w.r.t. Δθ 10³) and
    /// some clips' cycles were still wandering (sad_002: 59.8 frames
    /// after 60 cycles, 55.7 after 120; toe height 55.8).
    pub cycles: usize,
    /// Extra starts after the first.
    pub restarts: usize,
    pub tol_x: f64,
    pub tol_f: f64,
    /// Relative objective tolerance of each SCG stage (`ScgOptions::
    /// rel_tol_f`; 0: off, the stage stops at `tol_x`/`tol_f` or its cap).
    /// Options stored before this field: 0.
    #[serde(default)]
    pub rel_tol_f: f64,
    /// The same for the first stage (Δθ held), which only prepares the
    /// start of the full fit and can stop earlier: where it stops moves
    /// the full fit's start, not the optimum the full fit converges to.
    /// Options stored before this field: 0.
    #[serde(default)]
    pub stage1_rel_tol_f: f64,
    /// Fit the objective profiled over the likelihood's scale symmetry
    /// (`coords::to_scale_optimum`): the same optimum, without SCG
    /// crawling along the symmetry. Options stored before this field: false.
    #[serde(default)]
    pub profile_scale: bool,
    /// Keep `max_frames` even where the alias cap (`min_samples_per_cycle`)
    /// would leave a long clip more rows than its share: fit the middle
    /// `share · stride` frames of its span instead (several whole cycles).
    /// Off (options stored before this field), the cap overrides
    /// `max_frames` (a 600-frame walk at stride 5 keeps 120 rows).
    #[serde(default)]
    pub bound_rows: bool,
    /// Hold θ0 of the gauge motion at 0.
    pub fix_gauge: bool,
    pub priors: Priors,
    /// Cycle lengths in frames, one per motion, instead of estimating them.
    pub cycle_lengths_frames: Option<Vec<f64>>,
    /// The coordinates SCG moves each motion's phase in (options stored
    /// before this field: `Raw`). Default `Centred`: in raw coordinates the
    /// long real walks' fits drifted off their cycle (coords.rs).
    #[serde(default = "raw_coordinates")]
    pub phase_coordinates: PhaseCoordinates,
    /// Fit only each clip's steady part (`steady.rs`): leading and
    /// trailing frames that do not repeat a cycle later or earlier (a
    /// walk starting from standing) are left out of the rows. Options
    /// stored before this field: false.
    #[serde(default)]
    pub steady_only: bool,
}

impl Default for MgpmOptions {
    fn default() -> Self {
        MgpmOptions {
            style_init: StyleInit::Shared,
            max_frames: 150,
            min_samples_per_cycle: 6,
            subsample: Subsample::PerMotion,
            stage1_cycles: 40,
            cycles: 120,
            restarts: 0,
            tol_x: 1e-4,
            tol_f: 1e-4,
            rel_tol_f: 0.0,
            stage1_rel_tol_f: 0.0,
            profile_scale: false,
            bound_rows: false,
            fix_gauge: true,
            priors: Priors::default(),
            cycle_lengths_frames: None,
            phase_coordinates: PhaseCoordinates::Centred,
            steady_only: true,
        }
    }
}

impl MgpmOptions {
    pub fn check(&self, motions: usize) -> Result<(), MgpmError> {
        let bad = |name: &'static str, reason: &str| {
            Err(MgpmError::Option {
                name,
                reason: reason.to_string(),
            })
        };
        if self.cycles == 0 {
            return bad("cycles", "must be at least 1");
        }
        if self.min_samples_per_cycle == 0 {
            return bad("min_samples_per_cycle", "must be at least 1");
        }
        if !(self.tol_x.is_finite()
            && self.tol_x >= 0.0
            && self.tol_f.is_finite()
            && self.tol_f >= 0.0
            && self.rel_tol_f.is_finite()
            && self.rel_tol_f >= 0.0
            && self.stage1_rel_tol_f.is_finite()
            && self.stage1_rel_tol_f >= 0.0)
        {
            return bad("tol_x/tol_f/rel_tol_f", "must be finite and non-negative");
        }
        if !(self.priors.kappa2.is_finite() && self.priors.kappa2 > 0.0) {
            return bad("priors.kappa2", "must be positive and finite");
        }
        if !(self.priors.style_weight.is_finite() && self.priors.style_weight >= 0.0) {
            return bad("priors.style_weight", "must be finite and non-negative");
        }
        if let Some(lengths) = &self.cycle_lengths_frames {
            if lengths.len() != motions {
                return bad("cycle_lengths_frames", "needs one length per motion");
            }
            if lengths.iter().any(|l| !(l.is_finite() && *l > 1.0)) {
                return bad(
                    "cycle_lengths_frames",
                    "lengths must be finite and above 1 frame",
                );
            }
        }
        Ok(())
    }
}
