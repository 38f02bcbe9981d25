//! The coordinates SCG moves in while fitting the MGPM: the free
//! parameters only, and each motion's phase either as stored (θ0_m, Δθ_m)
//! or centred and scaled (method.md §1.3 gives φ = θ0_m + t Δθ_m).
//!
//! Why centre and scale: ∂L/∂Δθ_m = Σ_t t ∂L/∂φ_t, so along Δθ_m the
//! objective's curvature grows like Σ t² (10⁵ and more for a 300-frame
//! clip) while along θ0_m it grows like the row count, and a small change
//! of Δθ_m also moves the clip's mean phase, which θ0_m must undo. SCG is
//! conjugate gradients: on a problem scaled this badly its steps are
//! spent on that coupling. On the real walks (filter_real_walks.rs) 60
//! full-stage cycles in raw coordinates left the gradient w.r.t. Δθ at
//! 10³-10⁴ and let old_002's cycle drift from 36.55 frames (the start) to
//! 34.11 (toe height: 36.58), at L = -15,798; the same cycles here end at
//! L = -19,914 with 36.73.
//!
//! Centred coordinates, per motion m with t̄_m the mean and τ_m the RMS
//! deviation of the frame indices of its rows:
//!
//!   c_m = θ0_m + t̄_m Δθ_m      (the phase at the clip's middle)
//!   s_m = τ_m Δθ_m             (the phase swept over one RMS deviation)
//!
//! so the phase of a row is φ = c_m + ((t − t̄_m)/τ_m) s_m: the two
//! directions are uncorrelated over the rows and both have curvature of
//! the order of the row count. The objective is the same function; only
//! the optimiser's path changes. The gauge (a common shift of every phase,
//! method.md §1.2) is held at the gauge motion's centre c instead of its
//! θ0, and [`regauge`] shifts every θ0 afterwards so the gauge
//! motion's θ0 is exactly 0 again.

use super::data::MgpmData;
use super::model::{Layout, MgpmObjective, Priors};
use crate::gp::Objective;
use crate::motion::math::Libm;
use serde::{Deserialize, Serialize};

/// How the optimiser sees each motion's phase parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PhaseCoordinates {
    /// θ0_m and Δθ_m as stored (the fixture's layout).
    Raw,
    /// The phase at each clip's middle and the scaled step (module docs).
    Centred,
}

/// Per-motion centring of the phase: mean and RMS deviation of the frame
/// indices of the motion's rows.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PhaseFrame {
    pub mean_frame: Vec<f64>,
    pub rms_frames: Vec<f64>,
}

impl PhaseFrame {
    pub fn of(data: &MgpmData) -> PhaseFrame {
        let motions = data.motions();
        let mut sum = vec![0.0; motions];
        let mut count = vec![0.0; motions];
        for (&m, &t) in data.motion_of_row.iter().zip(&data.frame_of_row) {
            sum[m] += t as f64;
            count[m] += 1.0;
        }
        let mean_frame: Vec<f64> = sum
            .iter()
            .zip(&count)
            .map(|(s, c)| if *c > 0.0 { s / c } else { 0.0 })
            .collect();
        let mut squares = vec![0.0; motions];
        for (&m, &t) in data.motion_of_row.iter().zip(&data.frame_of_row) {
            squares[m] += (t as f64 - mean_frame[m]).powi(2);
        }
        // A motion left with one row has no spread; 1 keeps s_m = Δθ_m.
        let rms_frames = squares
            .iter()
            .zip(&count)
            .map(|(s, c)| {
                if *c > 0.0 {
                    (s / c).sqrt().max(1.0)
                } else {
                    1.0
                }
            })
            .collect();
        PhaseFrame {
            mean_frame,
            rms_frames,
        }
    }
}

/// SCG sees only the free coordinates (in the chosen phase coordinates);
/// the held ones stay at `full`'s values.
pub(crate) struct Masked<'a> {
    objective: &'a mut MgpmObjective,
    full: &'a mut Vec<f64>,
    free: &'a [usize],
    centred: Option<&'a PhaseFrame>,
    /// Centred: c of every motion at the stage's start (used for the
    /// motions whose θ0 is held).
    held_centre: &'a [f64],
    grad_full: Vec<f64>,
    /// Evaluate at the scale optimum (`to_scale_optimum`) of each point.
    profile_scale: bool,
    scaled: Vec<f64>,
}

impl<'a> Masked<'a> {
    /// `held_centre`: [`held_centres`] of the stage's start point (empty
    /// in raw coordinates).
    pub fn new(
        objective: &'a mut MgpmObjective,
        full: &'a mut Vec<f64>,
        free: &'a [usize],
        centred: Option<&'a PhaseFrame>,
        held_centre: &'a [f64],
    ) -> Masked<'a> {
        let n = full.len();
        Masked {
            objective,
            full,
            free,
            centred,
            held_centre,
            grad_full: vec![0.0; n],
            profile_scale: false,
            scaled: Vec::new(),
        }
    }

    /// Minimise the objective profiled over the likelihood's exact scale
    /// symmetry (`to_scale_optimum`) instead of the objective itself.
    pub fn profiling_scale(mut self, on: bool) -> Masked<'a> {
        self.profile_scale = on;
        self
    }

    /// The optimiser's start: `full`'s free values in its coordinates.
    pub fn gather(&self) -> Vec<f64> {
        gather(self.objective.layout, self.full, self.free, self.centred)
    }

    /// Writes the optimiser's point `x` into `full`.
    pub fn scatter(&mut self, x: &[f64]) {
        scatter(
            self.objective.layout,
            self.full,
            self.free,
            self.centred,
            self.held_centre,
            x,
        );
    }
}

fn is_theta0(layout: Layout, i: usize) -> Option<usize> {
    (layout.theta0(0)..layout.theta0(0) + layout.motions)
        .contains(&i)
        .then(|| i - layout.theta0(0))
}

fn is_dtheta(layout: Layout, i: usize) -> Option<usize> {
    (layout.dtheta(0)..layout.dtheta(0) + layout.motions)
        .contains(&i)
        .then(|| i - layout.dtheta(0))
}

fn gather(layout: Layout, full: &[f64], free: &[usize], centred: Option<&PhaseFrame>) -> Vec<f64> {
    free.iter()
        .map(|&i| match centred {
            None => full[i],
            Some(frame) => {
                if let Some(m) = is_theta0(layout, i) {
                    full[i] + frame.mean_frame[m] * full[layout.dtheta(m)]
                } else if let Some(m) = is_dtheta(layout, i) {
                    frame.rms_frames[m] * full[i]
                } else {
                    full[i]
                }
            }
        })
        .collect()
}

fn scatter(
    layout: Layout,
    full: &mut [f64],
    free: &[usize],
    centred: Option<&PhaseFrame>,
    held_centre: &[f64],
    x: &[f64],
) {
    let Some(frame) = centred else {
        for (k, &i) in free.iter().enumerate() {
            full[i] = x[k];
        }
        return;
    };
    // Steps first (θ0 follows from c and the step), then the rest.
    let mut centre = held_centre.to_vec();
    for (k, &i) in free.iter().enumerate() {
        if let Some(m) = is_dtheta(layout, i) {
            full[i] = x[k] / frame.rms_frames[m];
        } else if let Some(m) = is_theta0(layout, i) {
            centre[m] = x[k];
        } else {
            full[i] = x[k];
        }
    }
    for (m, c) in centre.iter().enumerate() {
        full[layout.theta0(m)] = c - frame.mean_frame[m] * full[layout.dtheta(m)];
    }
}

impl Objective for Masked<'_> {
    fn value(&mut self, x: &[f64]) -> f64 {
        self.scatter(x);
        if self.profile_scale {
            self.scaled.clone_from(self.full);
            let (layout, priors) = (self.objective.layout, self.objective.priors);
            to_scale_optimum(layout, &priors, &mut self.scaled);
            return self.objective.value(&self.scaled);
        }
        self.objective.value(self.full)
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) {
        self.scatter(x);
        let layout = self.objective.layout;
        if self.profile_scale {
            self.scaled.clone_from(self.full);
            let priors = self.objective.priors;
            let c = to_scale_optimum(layout, &priors, &mut self.scaled);
            self.objective.gradient(&self.scaled, &mut self.grad_full);
            // Envelope theorem: at the optimal c, d/dc is 0, so only the
            // map p -> T_c(p) at fixed c carries the gradient back; it
            // scales ξ by c and shifts ln β, ln w.
            let styles = layout.motions * layout.style_dim;
            self.grad_full[..styles].iter_mut().for_each(|g| *g *= c);
        } else {
            self.objective.gradient(self.full, &mut self.grad_full);
        }
        for (k, &i) in self.free.iter().enumerate() {
            grad[k] = match (self.centred, is_dtheta(layout, i)) {
                // Δθ = s/τ and θ0 = c − t̄ Δθ, with c held or free.
                (Some(frame), Some(m)) => {
                    (self.grad_full[i] - frame.mean_frame[m] * self.grad_full[layout.theta0(m)])
                        / frame.rms_frames[m]
                }
                _ => self.grad_full[i],
            };
        }
    }
}

/// Moves `params` along the likelihood's exact symmetry to its prior's
/// optimum and returns the factor `c` used. The data term is invariant
/// under `ξ → cξ, β → β/c², w → c·w` (method.md §1.5: K → c²K), so only
/// the priors `(λ/2)c²‖ξ‖² + c²Σw²/(2κ²) + ln β − 2 ln c` depend on `c`;
/// their minimum is at `c² = 2 / (λ‖ξ‖² + Σw²/κ²)`. Fitting the objective
/// profiled over `c` removes the one direction along which SCG otherwise
/// crawls for thousands of cycles (the scale drifting by a factor of 5
/// while the objective changes in its sixth digit) and leaves the
/// posterior means, which the filter uses, unchanged.
pub(crate) fn to_scale_optimum(layout: Layout, priors: &Priors, params: &mut [f64]) -> f64 {
    let styles = layout.motions * layout.style_dim;
    let xi2: f64 = params[..styles].iter().map(|v| v * v).sum();
    let w2: f64 = (0..layout.dims)
        .map(|d| (2.0 * params[layout.ln_w(d)]).exp_libm())
        .sum();
    let denominator = priors.style_weight * xi2 + w2 / priors.kappa2;
    if !(denominator.is_finite() && denominator > 0.0) {
        return 1.0;
    }
    let c = (2.0 / denominator).sqrt();
    let ln_c = c.ln_libm();
    params[..styles].iter_mut().for_each(|v| *v *= c);
    params[layout.ln_beta()] -= 2.0 * ln_c;
    for d in 0..layout.dims {
        params[layout.ln_w(d)] += ln_c;
    }
    c
}

/// c_m = θ0_m + t̄_m Δθ_m of every motion at `full` (empty in raw
/// coordinates): what the motions with a held θ0 keep during a stage.
pub(crate) fn held_centres(layout: Layout, full: &[f64], centred: Option<&PhaseFrame>) -> Vec<f64> {
    match centred {
        Some(frame) => (0..layout.motions)
            .map(|m| full[layout.theta0(m)] + frame.mean_frame[m] * full[layout.dtheta(m)])
            .collect(),
        None => Vec::new(),
    }
}

/// The full parameters at the optimiser's point `x`: `full` with the
/// free coordinates written in.
pub(crate) fn params_at(
    layout: Layout,
    full: &[f64],
    free: &[usize],
    centred: Option<&PhaseFrame>,
    held_centre: &[f64],
    x: &[f64],
) -> Vec<f64> {
    let mut out = full.to_vec();
    scatter(layout, &mut out, free, centred, held_centre, x);
    out
}

/// Shifts every θ0 by the same amount so the gauge motion's θ0 is exactly
/// 0 (the objective depends on phase differences only, method.md §1.2).
pub(crate) fn regauge(layout: Layout, full: &mut [f64], gauge: usize) {
    let shift = full[layout.theta0(gauge)];
    if shift != 0.0 {
        for m in 0..layout.motions {
            full[layout.theta0(m)] -= shift;
        }
        full[layout.theta0(gauge)] = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::align::mgpm::model::Priors;
    use crate::motion::rng::SplitMix64;
    use nalgebra::DMatrix;
    use std::f64::consts::PI;

    fn objective() -> MgpmObjective {
        let mut rng = SplitMix64::new(5);
        let specs = [(40usize, 0usize, 13.0), (25, 0, 12.0), (33, 1, 15.0)];
        let motions: Vec<DMatrix<f64>> = specs
            .iter()
            .map(|&(frames, group, period)| {
                DMatrix::from_fn(frames, 3, |t, d| {
                    let phi = 2.0 * PI * t as f64 / period;
                    (phi + d as f64).sin_libm() + 0.2 * group as f64 + 0.05 * rng.symmetric()
                })
            })
            .collect();
        let data = MgpmData::with_strides(&motions, &[0, 0, 1], &[2, 1, 3]).unwrap();
        MgpmObjective::new(data, 2, Priors::default())
    }

    fn params(layout: Layout) -> Vec<f64> {
        let mut p = vec![0.0; layout.len()];
        for m in 0..layout.motions {
            p[layout.xi(m, 0)] = 1.0;
            p[layout.xi(m, 1)] = 0.3 * m as f64;
            p[layout.theta0(m)] = 0.4 * m as f64;
            p[layout.dtheta(m)] = 0.45 + 0.03 * m as f64;
        }
        p[layout.ln_beta()] = 2.0;
        p
    }

    /// Every index free but the gauge θ0; optionally the steps held too.
    fn free(layout: Layout, steps_free: bool) -> Vec<usize> {
        (0..layout.len())
            .filter(|&i| i != layout.theta0(0))
            .filter(|&i| steps_free || is_dtheta(layout, i).is_none())
            .collect()
    }

    #[test]
    fn centred_gradient_matches_central_differences_with_steps_free_and_held() {
        for steps_free in [true, false] {
            let mut objective = objective();
            let layout = objective.layout;
            let frame = PhaseFrame::of(objective.data());
            let mut full = params(layout);
            let free = free(layout, steps_free);
            let held = held_centres(layout, &full, Some(&frame));
            let mut masked = Masked::new(&mut objective, &mut full, &free, Some(&frame), &held);
            let x = masked.gather();
            let mut grad = vec![0.0; x.len()];
            masked.gradient(&x, &mut grad);
            let h = 1e-6;
            for k in 0..x.len() {
                let (mut plus, mut minus) = (x.clone(), x.clone());
                plus[k] += h;
                minus[k] -= h;
                let fd = (masked.value(&plus) - masked.value(&minus)) / (2.0 * h);
                // Central differences at h = 1e-6: rounding ~|L|·ε/h.
                assert!(
                    (grad[k] - fd).abs() <= 1e-5 * grad[k].abs().max(1.0),
                    "steps free {steps_free}, coordinate {k}: {} vs {fd}",
                    grad[k]
                );
            }
        }
    }

    #[test]
    fn gather_then_scatter_gives_back_the_parameters_within_1e_12() {
        let mut objective = objective();
        let layout = objective.layout;
        let frame = PhaseFrame::of(objective.data());
        let original = params(layout);
        let mut full = original.clone();
        let free = free(layout, true);
        let held = held_centres(layout, &full, Some(&frame));
        let mut masked = Masked::new(&mut objective, &mut full, &free, Some(&frame), &held);
        let x = masked.gather();
        masked.scatter(&x);
        for (a, b) in full.iter().zip(&original) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        // The gauge motion's centre is held: moving its step moves its θ0.
        let moved = params_at(layout, &original, &free, Some(&frame), &held, &{
            let mut y = x.clone();
            let k = free.iter().position(|&i| i == layout.dtheta(0)).unwrap();
            y[k] += 0.01 * frame.rms_frames[0];
            y
        });
        let expected = original[layout.theta0(0)] - frame.mean_frame[0] * 0.01;
        assert!((moved[layout.theta0(0)] - expected).abs() < 1e-12);
    }

    #[test]
    fn regauge_zeroes_the_gauge_phase_and_keeps_the_objective_within_1e_9() {
        let mut objective = objective();
        let layout = objective.layout;
        let mut p = params(layout);
        p[layout.theta0(0)] = 0.7;
        let before = objective.value(&p);
        regauge(layout, &mut p, 0);
        assert_eq!(p[layout.theta0(0)], 0.0);
        let after = objective.value(&p);
        assert!((before - after).abs() < 1e-9 * before.abs().max(1.0));
    }
}
