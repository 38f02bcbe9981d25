//! A DTW phase matcher: a fast alternative to the MGPM fit that gives the
//! same outputs (q_B, q_A on one phase sequence, Δq and the step-size
//! ratio).
//!
//! It cuts one cycle of the first neutral clip as the reference, finds each
//! clip's best-matching stretch by subsequence DTW (clips shorter than two
//! cycles are extended periodically at their cycle length so a cycle
//! starting anywhere fits), fits a straight line through the matched frame
//! indices and samples the clip along it, then averages the aligned cycles
//! per group. Cycle lengths come from
//! [`crate::align::mgpm::cycle_length_frames`]; Δθ_m = 2π / cycle length.

use crate::align::dtw::{dtw, DtwEnds};
use crate::align::mgpm::cycle::pose_at;
use crate::align::mgpm::{shared_phase_sequence, MeanMotions, MgpmError};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Squared Euclidean distance between row i of `a` and row j of `b`.
fn row_distance2(a: &DMatrix<f64>, i: usize, b: &DMatrix<f64>, j: usize) -> f64 {
    (0..a.ncols())
        .map(|d| (a[(i, d)] - b[(j, d)]).powi(2))
        .sum()
}

fn centred(poses: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = poses.clone();
    for mut column in out.column_iter_mut() {
        let mean = column.mean();
        column.iter_mut().for_each(|v| *v -= mean);
    }
    out
}

/// Mean motions of `neutral` and `attribute` by DTW phase matching.
/// `cycle_lengths_frames`, when given, replaces the estimate per motion.
pub fn dtw_mean_motions(
    motions: &[DMatrix<f64>],
    groups: &[usize],
    neutral: usize,
    attribute: usize,
    cycle_lengths_frames: Option<&[f64]>,
) -> Result<MeanMotions, MgpmError> {
    crate::align::mgpm::data::validate_motions(motions, groups)?;
    let lengths: Vec<f64> = match cycle_lengths_frames {
        Some(lengths) if lengths.len() == motions.len() => lengths.to_vec(),
        Some(lengths) => {
            return Err(MgpmError::Shape(format!(
                "{} cycle lengths for {} motions",
                lengths.len(),
                motions.len()
            )))
        }
        None => crate::align::mgpm::cycle_lengths_frames(motions)?,
    };
    let members = |g: usize| -> Result<Vec<usize>, MgpmError> {
        let list: Vec<usize> = (0..motions.len()).filter(|&m| groups[m] == g).collect();
        if list.is_empty() {
            Err(MgpmError::EmptyGroup(g))
        } else {
            Ok(list)
        }
    };
    let (b_members, a_members) = (members(neutral)?, members(attribute)?);
    let reference_motion = b_members[0];
    let reference = &motions[reference_motion];
    let cycle_frames = (lengths[reference_motion].round() as usize).clamp(2, reference.nrows());
    let reference_cycle = centred(&reference.rows(0, cycle_frames).into_owned());

    let aligned_cycle = |m: usize| -> Result<DMatrix<f64>, MgpmError> {
        let poses = &motions[m];
        // Periodic extension at the clip's own cycle length, so the seam
        // continues the phase instead of jumping back to frame 0.
        let needed = (2.0 * lengths[m]).ceil() as usize + 1;
        let extended = if poses.nrows() >= needed {
            poses.clone()
        } else {
            let mut pose = vec![0.0; poses.ncols()];
            let mut out = DMatrix::zeros(needed, poses.ncols());
            for t in 0..needed {
                let source = if t < poses.nrows() {
                    t as f64
                } else {
                    (t as f64).rem_euclid(lengths[m])
                };
                pose_at(poses, source, &mut pose);
                for (d, v) in pose.iter().enumerate() {
                    out[(t, d)] = *v;
                }
            }
            out
        };
        let extended_centred = centred(&extended);
        let path = dtw(
            cycle_frames,
            extended.nrows(),
            DtwEnds::Subsequence,
            |i, j| row_distance2(&reference_cycle, i, &extended_centred, j),
        )
        .ok_or_else(|| MgpmError::NoCycle(format!("motion {m}: no finite DTW path")))?;
        // Mean matched frame per reference frame, then a straight line
        // through them: the staircase of a discrete path between cycles of
        // different lengths would otherwise jitter the phase by half a
        // frame. Like the MGPM's circle dynamics, this assumes a steady
        // pace within the cycle.
        let mut matched = vec![(0.0, 0usize); cycle_frames];
        for &(i, j) in &path.pairs {
            matched[i].0 += j as f64;
            matched[i].1 += 1;
        }
        let j_hat: Vec<f64> = matched
            .iter()
            .map(|&(sum, count)| sum / count.max(1) as f64)
            .collect();
        let i_mean = (cycle_frames as f64 - 1.0) / 2.0;
        let j_mean = j_hat.iter().sum::<f64>() / cycle_frames as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, &j) in j_hat.iter().enumerate() {
            sxy += (i as f64 - i_mean) * (j - j_mean);
            sxx += (i as f64 - i_mean).powi(2);
        }
        let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
        let mut aligned = DMatrix::<f64>::zeros(cycle_frames, poses.ncols());
        let mut pose = vec![0.0; poses.ncols()];
        for (i, &j) in j_hat.iter().enumerate() {
            let position = if slope > 0.0 {
                j_mean + slope * (i as f64 - i_mean)
            } else {
                j
            };
            pose_at(&extended, position, &mut pose);
            for (d, v) in pose.iter().enumerate() {
                aligned[(i, d)] = *v;
            }
        }
        Ok(aligned)
    };
    let group_mean = |list: &[usize]| -> Result<DMatrix<f64>, MgpmError> {
        let mut mean = DMatrix::<f64>::zeros(cycle_frames, reference.ncols());
        for &m in list {
            mean += aligned_cycle(m)?;
        }
        Ok(mean / list.len() as f64)
    };
    let cycle_b = group_mean(&b_members)?;
    let cycle_a = group_mean(&a_members)?;

    let mean_dtheta = |list: &[usize]| {
        list.iter().map(|&m| 2.0 * PI / lengths[m]).sum::<f64>() / list.len() as f64
    };
    let dtheta_b = mean_dtheta(&b_members);
    let dtheta_a = mean_dtheta(&a_members);
    let phases = shared_phase_sequence(dtheta_b)?;
    let q_b = resample_cycle(&cycle_b, &phases);
    let q_a = resample_cycle(&cycle_a, &phases);
    Ok(MeanMotions::new(phases, q_b, q_a, dtheta_b, dtheta_a))
}

/// Samples a one-cycle sequence (frame k at phase 2πk/K) at `phases_rad`,
/// linearly and periodically (frame K is frame 0).
fn resample_cycle(cycle: &DMatrix<f64>, phases_rad: &[f64]) -> DMatrix<f64> {
    let frames = cycle.nrows();
    // One extra row closing the loop, so interpolation past the last frame
    // heads back to the first.
    let closed = DMatrix::from_fn(frames + 1, cycle.ncols(), |t, d| cycle[(t % frames, d)]);
    let mut out = DMatrix::zeros(phases_rad.len(), cycle.ncols());
    let mut pose = vec![0.0; cycle.ncols()];
    for (t, phase) in phases_rad.iter().enumerate() {
        let position = phase.rem_euclid(2.0 * PI) / (2.0 * PI) * frames as f64;
        pose_at(&closed, position, &mut pose);
        for (d, v) in pose.iter().enumerate() {
            out[(t, d)] = *v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(frames: usize, period: f64, phase0: f64, style: f64, gain: f64) -> DMatrix<f64> {
        DMatrix::from_fn(frames, 4, |t, d| {
            let phi = phase0 + 2.0 * PI * t as f64 / period;
            style * d as f64
                + gain * (phi + 0.8 * d as f64).sin()
                + 0.2 * (2.0 * phi + d as f64).cos()
        })
    }

    /// Clips of the same shape at other start phases and speeds: the
    /// matched means must be the shape itself on the reference's phases.
    #[test]
    fn dtw_mean_motions_recover_a_known_style_difference_within_0_05() {
        let motions = vec![
            walk(100, 30.0, 0.0, 0.0, 1.0),
            walk(31, 30.0, 1.2, 0.0, 1.0),
            walk(120, 36.0, -0.7, 0.1, 0.8),
            walk(90, 36.0, 2.0, 0.1, 0.8),
        ];
        let groups = [0, 0, 1, 1];
        let means =
            dtw_mean_motions(&motions, &groups, 0, 1, Some(&[30.0, 30.0, 36.0, 36.0])).unwrap();
        assert_eq!(means.phase_rad.len(), 30);
        assert!((means.step_ratio - 30.0 / 36.0).abs() < 1e-12);
        let truth_b = walk(30, 30.0, 0.0, 0.0, 1.0);
        let truth_a = walk(30, 30.0, 0.0, 0.1, 0.8);
        let gap_b = (&means.q_b - &truth_b).amax();
        let gap_a = (&means.q_a - &truth_a).amax();
        assert!(gap_b < 0.05, "q_B gap {gap_b}");
        assert!(gap_a < 0.05, "q_A gap {gap_a}");
        assert!((&means.dq - (truth_a - truth_b)).amax() < 0.1);
    }

    #[test]
    fn dtw_mean_motions_reject_an_empty_group() {
        let motions = vec![walk(60, 30.0, 0.0, 0.0, 1.0)];
        let err = dtw_mean_motions(&motions, &[0], 0, 1, None).unwrap_err();
        assert_eq!(err, MgpmError::EmptyGroup(1));
    }
}
