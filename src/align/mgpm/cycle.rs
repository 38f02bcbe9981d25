//! Cycle length and relative phase of periodic pose sequences: the MGPM
//! initialisation (Δθ_m = 2π / cycle length, θ0_m by circular
//! cross-correlation, method.md §1.7) and an independent check of the
//! fitted phase steps.

use super::MgpmError;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Bins of the phase-resampled cycle used for cross-correlation.
const PHASE_BINS: usize = 64;

/// d(τ) of [`cycle_length_frames`] for τ = 0..T (d(0) = 0): the mean
/// squared distance between the centred poses τ frames apart.
fn lag_differences(poses: &DMatrix<f64>) -> Vec<f64> {
    let t_len = poses.nrows();
    // The centred poses row-major: each lag compares whole rows, which a
    // column-major matrix holds strided (and `row(t) - row(t + τ)` built a
    // vector per pair: T²/2 allocations, 3.6 % of a native bench run's
    // samples under perf). The sums run in the same order as that code's
    // `norm_squared`, so the lengths are the same to the bit.
    let dims = poses.ncols();
    let mut centred = vec![0.0; t_len * dims];
    for (d, column) in poses.column_iter().enumerate() {
        let mean = column.mean();
        for (t, v) in column.iter().enumerate() {
            centred[t * dims + d] = v - mean;
        }
    }
    let row = |t: usize| &centred[t * dims..(t + 1) * dims];
    let mut diff = vec![0.0; t_len];
    for (tau, diff_tau) in diff.iter_mut().enumerate().skip(1) {
        let overlap = t_len - tau;
        let mut sum = 0.0;
        for t in 0..overlap {
            let mut squared = 0.0;
            for (a, b) in row(t).iter().zip(row(t + tau)) {
                let v = a - b;
                squared += v * v;
            }
            sum += squared;
        }
        *diff_tau = sum / overlap as f64;
    }
    diff
}

/// Cycle length in frames (fractional) of a T × D pose sequence.
///
/// Method: the YIN difference function (de Cheveigné & Kawahara 2002) on
/// the centred sequence, with each lag's squared difference averaged over
/// its overlap so short overlaps stay comparable:
///
///   d(τ)  = (1 / (T − τ)) Σ_{t < T−τ} ‖y_t − y_{t+τ}‖²
///   d'(τ) = d(τ) · τ / Σ_{j=1..τ} d(j)          (d'(0) = 1)
///
/// The cumulative normalisation keeps the trivially small d at short lags
/// from winning. Candidates are local minima of d' below 1. Lags whose
/// overlap is under max(3, T/8) frames are judged separately: a few
/// frames can match by chance, but a clip holding barely one cycle (a
/// 31-frame walk) only shows its period there. The answer is the first
/// candidate within twice the best one plus 0.1 (a non-integer period
/// leaves integer lags short of a perfect match), so multiples of the period lose to
/// the period itself; it is refined by a parabola through d' around it.
pub fn cycle_length_frames(poses: &DMatrix<f64>) -> Result<f64, MgpmError> {
    let t_len = poses.nrows();
    if t_len < 4 {
        return Err(MgpmError::TooFewFrames {
            motion: 0,
            frames: t_len,
            needed: 4,
        });
    }
    let diff = lag_differences(poses);
    let mut norm = vec![1.0; t_len];
    let mut cumulative = 0.0;
    for tau in 1..t_len {
        cumulative += diff[tau];
        norm[tau] = if cumulative > 0.0 {
            diff[tau] * tau as f64 / cumulative
        } else {
            1.0
        };
    }
    if !norm.iter().all(|v| v.is_finite()) {
        return Err(MgpmError::NoCycle(
            "difference function is not finite".into(),
        ));
    }
    if cumulative <= 0.0 {
        return Err(MgpmError::NoCycle("the sequence is constant".into()));
    }

    let last = t_len - 1;
    let candidates: Vec<usize> = (2..=last)
        .filter(|&tau| {
            norm[tau] < 1.0
                && norm[tau] <= norm[tau - 1]
                && (tau == last || norm[tau] <= norm[tau + 1])
        })
        .collect();
    if candidates.is_empty() {
        return Err(MgpmError::NoCycle(
            "no dip in the difference function".into(),
        ));
    }
    let min_overlap = 3.0_f64.max(t_len as f64 / 8.0);
    let is_tail = |tau: usize| ((t_len - tau) as f64) < min_overlap;
    let best_of = |tail: bool| {
        candidates
            .iter()
            .filter(|&&tau| is_tail(tau) == tail)
            .map(|&tau| norm[tau])
            .fold(f64::INFINITY, f64::min)
    };
    let (body_best, tail_best) = (best_of(false), best_of(true));
    // A tail dip counts only when it is far deeper than anything with a
    // solid overlap.
    let reference = if body_best.is_finite() && tail_best >= 0.25 * body_best {
        body_best
    } else {
        body_best.min(tail_best)
    };
    let Some(&tau) = candidates.iter().find(|&&tau| {
        norm[tau] <= 2.0 * reference + 0.1 && (!is_tail(tau) || norm[tau] <= reference)
    }) else {
        return Err(MgpmError::NoCycle(
            "no dip in the difference function".into(),
        ));
    };

    let mut refined = tau as f64;
    if tau < last {
        let (a, b, c) = (norm[tau - 1], norm[tau], norm[tau + 1]);
        let curvature = a - 2.0 * b + c;
        if curvature > 0.0 {
            refined += (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
        }
    }
    Ok(refined)
}

/// The start phase θ0 (radians, in (−π, π]) of `other` relative to
/// `reference`, given each one's phase step: frame t of `other` looks like
/// `reference` at phase θ0 + t·Δθ_other.
///
/// Each sequence is resampled over one cycle of phase (averaging all the
/// cycles it holds), centred so a style's mean pose offset does not count,
/// and the circular cross-correlation Σ_k ⟨r(ψ_k + θ0), s(ψ_k)⟩ is
/// maximised over θ0, refined by a parabola between bins.
pub fn circular_phase_offset_rad(
    reference: &DMatrix<f64>,
    reference_dtheta_rad: f64,
    other: &DMatrix<f64>,
    other_dtheta_rad: f64,
) -> Result<f64, MgpmError> {
    if reference.ncols() != other.ncols() {
        return Err(MgpmError::Shape(format!(
            "reference has {} columns, other has {}",
            reference.ncols(),
            other.ncols()
        )));
    }
    let r = phase_signature(reference, reference_dtheta_rad)?;
    let s = phase_signature(other, other_dtheta_rad)?;
    let score: Vec<f64> = (0..PHASE_BINS)
        .map(|shift| {
            (0..PHASE_BINS)
                .map(|k| r.row((k + shift) % PHASE_BINS).dot(&s.row(k)))
                .sum()
        })
        .collect();
    let best = (0..PHASE_BINS)
        .max_by(|&a, &b| score[a].total_cmp(&score[b]))
        .unwrap_or(0);
    let (a, b, c) = (
        score[(best + PHASE_BINS - 1) % PHASE_BINS],
        score[best],
        score[(best + 1) % PHASE_BINS],
    );
    let curvature = a - 2.0 * b + c;
    let delta = if curvature < 0.0 {
        (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Ok(wrap_rad(
        2.0 * PI * (best as f64 + delta) / PHASE_BINS as f64,
    ))
}

/// Wraps an angle into (−π, π].
pub(crate) fn wrap_rad(angle_rad: f64) -> f64 {
    let wrapped = angle_rad.rem_euclid(2.0 * PI);
    if wrapped > PI {
        wrapped - 2.0 * PI
    } else {
        wrapped
    }
}

/// Pose at fractional frame `t` by linear interpolation (t in [0, T−1]).
pub(crate) fn pose_at(poses: &DMatrix<f64>, t: f64, out: &mut [f64]) {
    let last = poses.nrows() - 1;
    let t = t.clamp(0.0, last as f64);
    let i = (t.floor() as usize).min(last);
    let j = (i + 1).min(last);
    let frac = t - i as f64;
    for (d, o) in out.iter_mut().enumerate() {
        *o = (1.0 - frac) * poses[(i, d)] + frac * poses[(j, d)];
    }
}

/// PHASE_BINS × D: the mean pose at phases 2πk/K over every cycle the
/// sequence covers (frames at phase ψ + 2πc), centred over bins.
fn phase_signature(poses: &DMatrix<f64>, dtheta_rad: f64) -> Result<DMatrix<f64>, MgpmError> {
    if poses.nrows() < 2 {
        return Err(MgpmError::TooFewFrames {
            motion: 0,
            frames: poses.nrows(),
            needed: 2,
        });
    }
    if !(dtheta_rad.is_finite() && dtheta_rad > 0.0) {
        return Err(MgpmError::Option {
            name: "dtheta_rad",
            reason: format!("must be positive and finite, got {dtheta_rad}"),
        });
    }
    let dims = poses.ncols();
    let last = (poses.nrows() - 1) as f64;
    let mut signature = DMatrix::zeros(PHASE_BINS, dims);
    let mut pose = vec![0.0; dims];
    for k in 0..PHASE_BINS {
        let psi = 2.0 * PI * k as f64 / PHASE_BINS as f64;
        let mut count = 0usize;
        let mut t = psi / dtheta_rad;
        // A clip shorter than one cycle clamps to its last frame.
        loop {
            pose_at(poses, t, &mut pose);
            for d in 0..dims {
                signature[(k, d)] += pose[d];
            }
            count += 1;
            t += 2.0 * PI / dtheta_rad;
            if t > last {
                break;
            }
        }
        signature
            .row_mut(k)
            .iter_mut()
            .for_each(|v| *v /= count as f64);
    }
    for mut column in signature.column_iter_mut() {
        let mean = column.mean();
        column.iter_mut().for_each(|v| *v -= mean);
    }
    Ok(signature)
}

/// [`cycle_length_frames`] of every motion, errors naming the motion.
pub fn cycle_lengths_frames(motions: &[DMatrix<f64>]) -> Result<Vec<f64>, MgpmError> {
    motions
        .iter()
        .enumerate()
        .map(|(m, poses)| {
            cycle_length_frames(poses).map_err(|e| match e {
                MgpmError::TooFewFrames { frames, needed, .. } => MgpmError::TooFewFrames {
                    motion: m,
                    frames,
                    needed,
                },
                MgpmError::NoCycle(why) => MgpmError::NoCycle(format!("motion {m}: {why}")),
                other => other,
            })
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    use crate::motion::rng::SplitMix64;

    /// A walk-like sequence: per-dimension phases, a second harmonic and
    /// noise, starting at phase `phase0_rad`.
    fn walk_like(
        frames: usize,
        period: f64,
        phase0_rad: f64,
        noise: f64,
        seed: u64,
    ) -> DMatrix<f64> {
        let mut rng = SplitMix64::new(seed);
        DMatrix::from_fn(frames, 6, |t, d| {
            let phi = phase0_rad + 2.0 * PI * t as f64 / period;
            let base = (phi + 0.9 * d as f64).sin() * (1.0 + 0.2 * d as f64)
                + 0.3 * (2.0 * phi + 0.4 * d as f64).cos();
            base + 0.1 * d as f64 + noise * rng.symmetric()
        })
    }

    #[test]
    fn lag_differences_equal_the_row_difference_norms_to_the_bit() {
        // The form the sums had before they went row-major.
        for (frames, seed) in [(31, 3), (150, 7), (257, 11)] {
            let poses = walk_like(frames, 29.5, 0.4, 0.05, seed);
            let mut centred = poses.clone();
            for mut column in centred.column_iter_mut() {
                let mean = column.mean();
                column.iter_mut().for_each(|v| *v -= mean);
            }
            let found = lag_differences(&poses);
            assert_eq!(found.len(), frames);
            assert_eq!(found[0], 0.0);
            for (tau, &d) in found.iter().enumerate().skip(1) {
                let overlap = frames - tau;
                let sum: f64 = (0..overlap)
                    .map(|t| (centred.row(t) - centred.row(t + tau)).norm_squared())
                    .fold(0.0, |acc, v| acc + v);
                assert_eq!(
                    d.to_bits(),
                    (sum / overlap as f64).to_bits(),
                    "frames {frames}, lag {tau}"
                );
            }
        }
    }

    #[test]
    fn cycle_length_recovers_sine_periods_within_one_percent() {
        for (frames, period) in [(150, 32.7), (200, 17.3), (120, 45.2), (90, 24.0)] {
            let poses = walk_like(frames, period, 0.3, 0.02, 7);
            let found = cycle_length_frames(&poses).unwrap();
            assert!(
                (found - period).abs() / period < 0.01,
                "period {period}: found {found}"
            );
        }
    }

    #[test]
    fn cycle_length_of_a_clip_holding_barely_one_cycle_is_within_five_percent() {
        // Like walk_normal_002: 31 frames of a ~30-frame cycle.
        for period in [29.0, 30.0, 30.5] {
            let poses = walk_like(31, period, 1.1, 0.01, 3);
            let found = cycle_length_frames(&poses).unwrap();
            assert!(
                (found - period).abs() / period < 0.05,
                "period {period}: found {found}"
            );
        }
    }

    #[test]
    fn cycle_length_prefers_the_period_over_its_half_and_double() {
        // Left/right antiphase dimensions: the pose nearly repeats after half
        // a cycle in the vertical-bob dimension only.
        let poses = DMatrix::from_fn(160, 3, |t, d| {
            let phi = 2.0 * PI * t as f64 / 36.0;
            match d {
                0 => phi.sin(),
                1 => -phi.sin(),
                _ => 2.0 * (2.0 * phi).cos(),
            }
        });
        let found = cycle_length_frames(&poses).unwrap();
        assert!((found - 36.0).abs() < 0.3, "found {found}");
    }

    #[test]
    fn cycle_length_rejects_constant_and_tiny_sequences() {
        let constant = DMatrix::from_element(40, 3, 0.5);
        assert_eq!(
            cycle_length_frames(&constant).unwrap_err().code(),
            "mgpm.no_cycle"
        );
        let tiny = DMatrix::from_element(3, 3, 0.5);
        assert_eq!(
            cycle_length_frames(&tiny).unwrap_err().code(),
            "mgpm.too_few_frames"
        );
    }

    #[test]
    fn phase_offset_recovers_known_shift_within_two_hundredths_rad() {
        let reference = walk_like(100, 30.0, 0.0, 0.0, 1);
        for shift in [0.9, -2.5, 3.0] {
            // A different step as well: other groups walk at other speeds.
            let other = walk_like(80, 26.0, shift, 0.0, 1);
            let found =
                circular_phase_offset_rad(&reference, 2.0 * PI / 30.0, &other, 2.0 * PI / 26.0)
                    .unwrap();
            assert!(
                wrap_rad(found - shift).abs() < 0.02,
                "shift {shift}: found {found}"
            );
        }
    }

    #[test]
    fn phase_offset_ignores_a_constant_pose_offset() {
        let reference = walk_like(100, 30.0, 0.0, 0.0, 1);
        let other = walk_like(100, 30.0, 1.3, 0.0, 1).add_scalar(5.0);
        let found = circular_phase_offset_rad(&reference, 2.0 * PI / 30.0, &other, 2.0 * PI / 30.0)
            .unwrap();
        assert!(wrap_rad(found - 1.3).abs() < 0.02, "found {found}");
    }
}
