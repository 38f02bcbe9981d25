//! The steady part of a clip: the frames that repeat one cycle later or
//! earlier. Circle dynamics (method.md §1.3) give every clip one constant
//! phase step, so frames where the gait is still starting or already
//! stopping do not fit it, and the fit pays for them by bending Δθ.
//!
//! Measured on the dataset's walks (filter_real_walks.rs): sad_002 (411
//! frames) starts from standing; its first cycle takes about 70 frames
//! (toe swing peaks 65 → 136), the later ones 51-57, and the pose at a
//! frame of its first ~100 differs from the pose one cycle later by 2-9
//! times the clip's median difference. With those frames the MGPM fitted
//! a cycle of 52.4 frames (toe height 55.8); with its first 70 frames left
//! out, 55.8.
//!
//! Rule: `e_t` = squared distance from the pose at t to the pose one
//! cycle later or earlier (the nearer, interpolated between frames); a
//! leading (trailing) frame is left out while the mean of `e` over the
//! cycle starting (ending) at it exceeds [`UNSTEADY_RATIO`] times the
//! clip's median `e`. At least two cycles, and at least half the clip,
//! are always kept; a clip too short to compare every frame with one a
//! cycle away is kept whole (walk_normal_002: 31 frames, one cycle).

use super::cycle::pose_at;
use nalgebra::DMatrix;

/// How much worse than the clip's median a cycle's repeat error must be
/// for its frames to count as not yet (or no longer) steady.
pub const UNSTEADY_RATIO: f64 = 2.0;

/// The half-open frame range `start..end` of the steady part of `poses`
/// given its cycle length in frames (module docs).
pub fn steady_span(poses: &DMatrix<f64>, cycle_frames: f64) -> (usize, usize) {
    let frames = poses.nrows();
    let whole = (0, frames);
    if !(cycle_frames.is_finite() && cycle_frames > 1.0) || frames < 4 {
        return whole;
    }
    let last = (frames - 1) as f64;
    let dims = poses.ncols();
    let mut other = vec![0.0; dims];
    let mut distance_to = |t: usize, u: f64| {
        pose_at(poses, u, &mut other);
        poses
            .row(t)
            .iter()
            .zip(&other)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
    };
    let mut repeat_error = Vec::with_capacity(frames);
    for t in 0..frames {
        let tf = t as f64;
        let mut best = f64::INFINITY;
        if tf + cycle_frames <= last {
            best = best.min(distance_to(t, tf + cycle_frames));
        }
        if tf - cycle_frames >= 0.0 {
            best = best.min(distance_to(t, tf - cycle_frames));
        }
        if !best.is_finite() {
            return whole;
        }
        repeat_error.push(best);
    }
    let mut sorted = repeat_error.clone();
    sorted.sort_by(f64::total_cmp);
    // A floor of 1e-3 of the pose variance, so a clip that repeats
    // exactly (median ~0) is not cut for rounding noise; the real walks'
    // medians are 0.04-0.33 rad².
    let variance: f64 = poses
        .column_iter()
        .map(|c| {
            let mean = c.mean();
            c.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / frames as f64
        })
        .sum();
    let median = sorted[sorted.len() / 2].max(1e-3 * variance);
    if median <= 0.0 {
        return whole;
    }
    let window = (cycle_frames.round() as usize).clamp(1, frames);
    let keep = ((2.0 * cycle_frames).ceil() as usize)
        .max(frames.div_ceil(2))
        .min(frames);
    let mean = |range: std::ops::Range<usize>| {
        let len = range.len().max(1) as f64;
        repeat_error[range].iter().sum::<f64>() / len
    };
    let limit = UNSTEADY_RATIO * median;
    let mut start = 0;
    while frames - start > keep && mean(start..(start + window).min(frames)) > limit {
        start += 1;
    }
    let mut end = frames;
    while end - start > keep && mean(end.saturating_sub(window).max(start)..end) > limit {
        end -= 1;
    }
    (start, end)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn walk(frames: usize, period: f64, still_frames: usize) -> DMatrix<f64> {
        DMatrix::from_fn(frames, 3, |t, d| {
            // Standing still, then walking: the start does not repeat.
            let walking = t.saturating_sub(still_frames) as f64;
            let amplitude = if t < still_frames { 0.1 } else { 1.0 };
            amplitude * (2.0 * PI * walking / period + d as f64).sin()
        })
    }

    #[test]
    fn a_steady_clip_is_kept_whole_and_a_standing_start_is_left_out() {
        assert_eq!(steady_span(&walk(200, 30.0, 0), 30.0), (0, 200));
        let (start, end) = steady_span(&walk(200, 30.0, 40), 30.0);
        // The first 40 frames stand; the window of one cycle that starts
        // within the standing part still averages their large error, so
        // the cut lands within a cycle of frame 40 (measured: 30).
        assert!((10..=70).contains(&start), "start {start}");
        assert_eq!(end, 200);
    }

    #[test]
    fn short_clips_and_bad_cycles_are_kept_whole() {
        assert_eq!(steady_span(&walk(31, 30.0, 10), 30.0), (0, 31));
        assert_eq!(steady_span(&walk(100, 30.0, 10), f64::NAN), (0, 100));
        assert_eq!(steady_span(&walk(100, 30.0, 10), 0.5), (0, 100));
    }

    #[test]
    fn at_least_two_cycles_and_half_the_clip_are_kept() {
        let (start, end) = steady_span(&walk(120, 30.0, 100), 30.0);
        assert!(end - start >= 60, "{start}..{end}");
    }
}
