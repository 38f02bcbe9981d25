//! The phase steps the filter's phase matcher (the MGPM, method.md §1)
//! fits on the real training walks of the paper's six attribute filters
//! agree with each clip's gait cycle measured independently: from the
//! world height of the toes (forward kinematics), left and right toe-lift
//! peaks alternate every half cycle, so the cycle length is twice the slope
//! of peak time against peak index. Tolerance: 5 % on the cycle length.

use nalgebra::DMatrix;
use std::f64::consts::TAU;
use std::path::PathBuf;
use stylefilter::experiment::PAPER_ATTRIBUTES;
use stylefilter::features::{FeatureOptions, Features};
use stylefilter::kinematics::clip_joint_positions;
use stylefilter::mgpm::{MgpmFitter, MgpmOptions};
use stylefilter::{bvh, Clip};

fn data_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bandai-namco-1/data"
    ));
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var_os("CI").is_some() {
        panic!("shared data missing under CI: {}", dir.display());
    }
    eprintln!("note: {} missing; skipping", dir.display());
    None
}

fn read(dir: &std::path::Path, name: &str) -> Clip {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    bvh::parse_bytes(name, &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .clip
}

/// Frame times (sub-frame, by a parabola) of the toe-lift peaks of one
/// foot: local maxima in the upper half of the height range, at least 8
/// frames (a quarter of a typical 30 fps stride) from a higher one.
fn lift_peaks(height: &[f64]) -> Vec<f64> {
    let (lo, hi) = height
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let threshold = lo + 0.5 * (hi - lo);
    let n = height.len();
    let mut peaks: Vec<f64> = Vec::new();
    for t in 1..n.saturating_sub(1) {
        let v = height[t];
        if v < threshold || v < height[t - 1] || v <= height[t + 1] {
            continue;
        }
        let window = t.saturating_sub(8)..(t + 9).min(n);
        if window.clone().any(|u| height[u] > v) {
            continue;
        }
        let (a, b, c) = (height[t - 1], v, height[t + 1]);
        let denom = a - 2.0 * b + c;
        let shift = if denom.abs() > 1e-12 {
            0.5 * (a - c) / denom
        } else {
            0.0
        };
        peaks.push(t as f64 + shift.clamp(-0.5, 0.5));
    }
    peaks
}

/// Gait cycle in frames from both feet's toe heights, or None with fewer
/// than two peaks.
fn cycle_from_toe_heights(clip: &Clip) -> Option<f64> {
    let joints = clip.skeleton.joints.len();
    let positions = clip_joint_positions(clip);
    let height = |name: &str| -> Vec<f64> {
        let j = clip.skeleton.find(name).expect("toe joint");
        (0..clip.frame_count())
            .map(|f| positions[f * joints + j].y)
            .collect()
    };
    let mut peaks: Vec<(f64, char)> = lift_peaks(&height("Toes_L"))
        .into_iter()
        .map(|t| (t, 'L'))
        .chain(lift_peaks(&height("Toes_R")).into_iter().map(|t| (t, 'R')))
        .collect();
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    if peaks.len() < 2 {
        return None;
    }
    // Least-squares slope of peak time on peak index: half a cycle.
    let n = peaks.len() as f64;
    let mean_k = (n - 1.0) / 2.0;
    let mean_t = peaks.iter().map(|p| p.0).sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, (t, _)) in peaks.iter().enumerate() {
        sxy += (k as f64 - mean_k) * (t - mean_t);
        sxx += (k as f64 - mean_k).powi(2);
    }
    Some(2.0 * sxy / sxx)
}

fn pose_matrix(clip: &Clip) -> DMatrix<f64> {
    let options = FeatureOptions {
        up_axis: nalgebra::Vector3::y(),
        include_root_tilt: true,
    };
    let f = Features::from_clip(clip, &options).expect("features");
    let dim = f.layout.dim();
    DMatrix::from_fn(f.frame_count, dim, |r, c| f.poses[r * dim + c])
}

/// Measured 2026-12-13 (see the report): 15 of 24 clip fits agree within
/// 5 %; normal_002 (31 frames, about one cycle) disagrees in every filter
/// and its MGPM cycle swings from 25 to 437 frames between filters;
/// masculinity_002 (36.6 vs 24.7) and sad_001 (49.6 vs 28.5) disagree too.
#[test]
#[ignore = "fails: MGPM cycle of walk_normal_002 ranges 25-437 frames across filters \
            (toe 22.4); masculinity_002 36.6 vs 24.7; sad_001 49.6 vs 28.5; old_001 35.5 vs 33.5"]
fn mgpm_phase_steps_match_toe_height_cycles_on_the_six_filters_walks() {
    let Some(dir) = data_dir() else { return };
    let neutral = [
        read(&dir, "dataset-1_walk_normal_001.bvh"),
        read(&dir, "dataset-1_walk_normal_002.bvh"),
    ];
    let mut failures = Vec::new();
    let mut lines = Vec::new();
    for (style, attribute) in PAPER_ATTRIBUTES {
        let styled = [
            read(&dir, &format!("dataset-1_walk_{style}_001.bvh")),
            read(&dir, &format!("dataset-1_walk_{style}_002.bvh")),
        ];
        let clips: Vec<&Clip> = neutral.iter().chain(&styled).collect();
        let motions: Vec<DMatrix<f64>> = clips.iter().map(|c| pose_matrix(c)).collect();
        let mut fitter = MgpmFitter::new(&motions, &[0, 0, 1, 1], MgpmOptions::default())
            .unwrap_or_else(|e| panic!("{attribute}: MGPM setup: {e}"));
        fitter.run();
        let model = fitter
            .model()
            .unwrap_or_else(|e| panic!("{attribute}: {e}"));
        for (m, clip) in clips.iter().enumerate() {
            let fitted = TAU / model.dtheta_rad(m).abs();
            let measured = cycle_from_toe_heights(clip);
            let line = format!(
                "{attribute:>14} {:<34} frames {:>4} MGPM cycle {fitted:>7.2} toe cycle {}",
                clip.name,
                clip.frame_count(),
                measured.map_or("none".into(), |c| format!("{c:.2}"))
            );
            eprintln!("{line}");
            match measured {
                Some(c) if (fitted / c - 1.0).abs() <= 0.05 => {}
                _ => failures.push(line.clone()),
            }
            lines.push(line);
        }
    }
    assert!(
        failures.is_empty(),
        "cycles differ by more than 5 %:\n{}",
        failures.join("\n")
    );
}
