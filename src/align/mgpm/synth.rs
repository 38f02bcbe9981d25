//! Mean motions from a fitted MGPM (method.md §1.8, §2; seed paper eqs.
//! 2-8): average each group's style vectors, synthesise both groups on one
//! shared phase sequence, take per-frame pose differences and the ratio of
//! the groups' mean phase steps.
//!
//!   ξ̄_g  = mean_{m∈g} ξ_m,      Δθ_syn = mean_{m∈B} Δθ_m
//!   φ*_t = t · Δθ_syn,           t = 0 … T_syn − 1, T_syn = round(2π/Δθ_syn)
//!   q_g(t) = k*(ξ̄_g, φ*_t)ᵀ K⁻¹ Y + ȳ
//!   k*_n  = (ξ̄_gᵀ ξ_m(n)) exp(−γ(1 − cos(φ*_t − φ_n)))
//!   Δq_t = q_A(t) − q_B(t),     δθ_A = mean_A Δθ / mean_B Δθ
//!
//! W cancels in the posterior mean, and the mean is linear in ξ*, so the
//! mean-style motion is the average of the per-motion reconstructions.

use super::data::matrix_rows;
use super::model::{clamped_exp, factor_spd, MgpmModel};
use super::MgpmError;
use crate::motion::math::Libm;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The pair of mean motions the filter learns from: q_B → Δq.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeanMotions {
    /// φ*_t, one cycle.
    pub phase_rad: Vec<f64>,
    /// T_syn × D mean neutral motion.
    #[serde(with = "matrix_rows")]
    pub q_b: DMatrix<f64>,
    /// T_syn × D mean attribute motion on the same phases.
    #[serde(with = "matrix_rows")]
    pub q_a: DMatrix<f64>,
    /// q_a − q_b.
    #[serde(with = "matrix_rows")]
    pub dq: DMatrix<f64>,
    pub dtheta_b_rad: f64,
    pub dtheta_a_rad: f64,
    /// δθ_A = dtheta_a / dtheta_b: multiply the playback fps by it.
    pub step_ratio: f64,
}

impl MeanMotions {
    /// Assembles the result from the two mean motions on shared phases.
    pub fn new(
        phase_rad: Vec<f64>,
        q_b: DMatrix<f64>,
        q_a: DMatrix<f64>,
        dtheta_b_rad: f64,
        dtheta_a_rad: f64,
    ) -> MeanMotions {
        let dq = &q_a - &q_b;
        MeanMotions {
            phase_rad,
            q_b,
            q_a,
            dq,
            dtheta_b_rad,
            dtheta_a_rad,
            step_ratio: dtheta_a_rad / dtheta_b_rad,
        }
    }
}

fn group_motions(model: &MgpmModel, group: usize) -> Result<Vec<usize>, MgpmError> {
    let members: Vec<usize> = (0..model.layout.motions)
        .filter(|&m| model.data.groups[m] == group)
        .collect();
    if members.is_empty() {
        Err(MgpmError::EmptyGroup(group))
    } else {
        Ok(members)
    }
}

/// ξ̄ of a group.
pub fn mean_style(model: &MgpmModel, group: usize) -> Result<Vec<f64>, MgpmError> {
    let members = group_motions(model, group)?;
    let mut mean = vec![0.0; model.layout.style_dim];
    for &m in &members {
        for (acc, x) in mean.iter_mut().zip(model.xi(m)) {
            *acc += x;
        }
    }
    mean.iter_mut().for_each(|v| *v /= members.len() as f64);
    Ok(mean)
}

/// Mean Δθ of a group (seed paper eqs. 6-7).
pub fn mean_dtheta_rad(model: &MgpmModel, group: usize) -> Result<f64, MgpmError> {
    let members = group_motions(model, group)?;
    Ok(members.iter().map(|&m| model.dtheta_rad(m)).sum::<f64>() / members.len() as f64)
}

/// φ*_t = t·Δθ for one cycle, T = round(2π/Δθ) frames (at least 2).
pub fn shared_phase_sequence(dtheta_rad: f64) -> Result<Vec<f64>, MgpmError> {
    if !(dtheta_rad.is_finite() && dtheta_rad > 0.0 && dtheta_rad < PI) {
        return Err(MgpmError::NoCycle(format!(
            "the neutral phase step {dtheta_rad} rad does not give a cycle of at least 2 frames"
        )));
    }
    let frames = ((2.0 * PI / dtheta_rad).round() as usize).max(2);
    Ok((0..frames).map(|t| t as f64 * dtheta_rad).collect())
}

/// Posterior mean poses (data mean added back) at style ξ* and phases φ*.
pub fn predict_poses(
    model: &MgpmModel,
    xi_star: &[f64],
    phases_rad: &[f64],
) -> Result<DMatrix<f64>, MgpmError> {
    let layout = model.layout;
    if xi_star.len() != layout.style_dim || model.params.len() != layout.len() {
        return Err(MgpmError::Shape(format!(
            "style vector has {} entries, the model {}",
            xi_star.len(),
            layout.style_dim
        )));
    }
    let data = &model.data;
    let n = data.rows();
    let gamma = model.gamma();
    let beta = clamped_exp(model.params[layout.ln_beta()]);
    let phi: Vec<f64> = (0..n)
        .map(|row| {
            let m = data.motion_of_row[row];
            model.theta0_rad(m) + data.frame_of_row[row] as f64 * model.dtheta_rad(m)
        })
        .collect();
    let style = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut k = DMatrix::from_fn(n, n, |i, j| {
        style(
            model.xi(data.motion_of_row[i]),
            model.xi(data.motion_of_row[j]),
        ) * (-gamma * (1.0 - (phi[i] - phi[j]).cos_libm())).exp_libm()
    });
    for i in 0..n {
        k[(i, i)] += 1.0 / beta;
    }
    let chol = factor_spd(&k).ok_or(MgpmError::NotPositiveDefinite)?;
    let mut alpha = data.y.clone();
    chol.solve_in_place(&mut alpha);
    let style_star: Vec<f64> = (0..layout.motions)
        .map(|m| style(xi_star, model.xi(m)))
        .collect();
    let k_star = DMatrix::from_fn(phases_rad.len(), n, |t, j| {
        style_star[data.motion_of_row[j]]
            * (-gamma * (1.0 - (phases_rad[t] - phi[j]).cos_libm())).exp_libm()
    });
    let mut poses = k_star * alpha;
    for mut row in poses.row_iter_mut() {
        for (v, mean) in row.iter_mut().zip(&data.mean) {
            *v += mean;
        }
    }
    if poses.iter().any(|v| !v.is_finite()) {
        return Err(MgpmError::NotPositiveDefinite);
    }
    Ok(poses)
}

/// Mean motions of `neutral` and `attribute` on the neutral group's phase
/// sequence, their differences and the step-size ratio.
pub fn synthesize(
    model: &MgpmModel,
    neutral: usize,
    attribute: usize,
) -> Result<MeanMotions, MgpmError> {
    let dtheta_b = mean_dtheta_rad(model, neutral)?;
    let dtheta_a = mean_dtheta_rad(model, attribute)?;
    let phases = shared_phase_sequence(dtheta_b)?;
    let q_b = predict_poses(model, &mean_style(model, neutral)?, &phases)?;
    let q_a = predict_poses(model, &mean_style(model, attribute)?, &phases)?;
    Ok(MeanMotions::new(phases, q_b, q_a, dtheta_b, dtheta_a))
}
