//! The phase steps the filter's phase matcher (the MGPM, method.md §1)
//! fits on the real training walks of the paper's six attribute filters
//! agree with each clip's gait cycle measured independently: from the
//! world height of the toes (forward kinematics): the left toe's trace
//! matches the right one's half a cycle later and earlier, so the distance
//! between those two lags is the cycle. Tolerance: 5 % on the cycle length.

use nalgebra::DMatrix;
use std::f64::consts::TAU;
use stylefilter::align::mgpm::{MgpmFitter, MgpmOptions};
use stylefilter::app::experiment::PAPER_ATTRIBUTES;
use stylefilter::features::{FeatureOptions, Features};
use stylefilter::motion::bvh;
use stylefilter::motion::kinematics::clip_joint_positions;
use stylefilter::Clip;

fn read(dir: &std::path::Path, name: &str) -> Clip {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    bvh::parse_bytes(name, &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .clip
}

/// Mean squared difference between the left toe's height at `t` and the
/// right toe's at `t + lag`, over the frames where both exist.
fn left_right_mismatch(left: &[f64], right: &[f64], lag: isize) -> f64 {
    let n = left.len() as isize;
    let (mut sum, mut count) = (0.0, 0usize);
    for t in 0.max(-lag)..n.min(n - lag) {
        let d = left[t as usize] - right[(t + lag) as usize];
        sum += d * d;
        count += 1;
    }
    sum / count.max(1) as f64
}

/// The lag (sub-frame, by a parabola) of the first dip of `mismatch` on
/// one side of 0: the first local minimum at least 4 frames out that
/// falls below a quarter of the highest mismatch at the lags before it.
/// At lag 0 the feet are in antiphase, so the mismatch starts near its
/// maximum and the first real dip (the half cycle) falls far below it; a
/// wiggle on the way (sad_002 at lag −4: 9.88 after 10.0) does not.
/// Later dips (the cycle and a half, ...) are not compared with this one:
/// when the swing height drifts over a clip they can be deeper
/// (childish_002: the right toe's swing peak grows from 12.6 to 18.1 cm
/// while the left one's stays near 18, so pairing early left swings with
/// late right ones at lag 76 matches better, 0.51, than the half cycle at
/// lag 15, 1.31; the older rule "first dip within 1.5 × the deepest"
/// took lag 76 and measured three cycles, 90.8 frames).
fn first_dip(mismatch: impl Fn(isize) -> f64, sign: isize, max_lag: isize) -> Option<f64> {
    let values: Vec<f64> = (0..=max_lag + 1).map(|k| mismatch(sign * k)).collect();
    let mut highest_before = values[0];
    let mut found = None;
    for k in 1..=max_lag as usize {
        if k >= 4
            && values[k] <= values[k - 1]
            && values[k] <= values[k + 1]
            && values[k] <= 0.25 * highest_before
        {
            found = Some(k);
            break;
        }
        highest_before = highest_before.max(values[k]);
    }
    let k = found?;
    let (a, b, c) = (values[k - 1], values[k], values[k + 1]);
    let curvature = a - 2.0 * b + c;
    let shift = if curvature > 1e-12 {
        (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Some(sign as f64 * (k as f64 + shift))
}

/// Gait cycle in frames from both feet's toe heights (forward
/// kinematics): the left toe's trace matches the right one's half a cycle
/// later and half a cycle earlier, so the cycle is the distance between
/// the first dips of their mismatch on either side of lag 0. This holds
/// for an asymmetric gait too (the two dips move together), and needs only
/// half a cycle of overlap, so it measures a 31-frame clip holding about
/// one cycle. Peak picking on the toe heights does not work here: the
/// trace is double-humped (a bump at toe-off, the swing peak about 10
/// frames later), and counting both humps shortened the cycle of walks
/// like masculinity_002 (24.7 for 36.6 frames) and sad_001 (28.5 for 49.7).
/// None when a side has no dip (overlaps of at least 12 frames, lags up
/// to 90 frames).
fn cycle_from_toe_heights(clip: &Clip) -> Option<f64> {
    let joints = clip.skeleton.joints.len();
    let positions = clip_joint_positions(clip);
    let height = |name: &str| -> Vec<f64> {
        let j = clip.skeleton.find(name).expect("toe joint");
        (0..clip.frame_count())
            .map(|f| positions[f * joints + j].y)
            .collect()
    };
    let (left, right) = (height("Toes_L"), height("Toes_R"));
    let max_lag = (left.len() as isize - 13).min(90);
    if max_lag < 5 {
        return None;
    }
    let mismatch = |lag: isize| left_right_mismatch(&left, &right, lag);
    let later = first_dip(mismatch, 1, max_lag)?;
    let earlier = first_dip(mismatch, -1, max_lag)?;
    Some(later - earlier)
}

fn pose_matrix(clip: &Clip) -> DMatrix<f64> {
    let options = FeatureOptions {
        up_axis: nalgebra::Vector3::y(),
        include_root_tilt: true,
        motion_root: None,
    };
    let f = Features::from_clip(clip, &options).expect("features");
    let dim = f.layout.dim();
    DMatrix::from_fn(f.frame_count, dim, |r, c| f.poses[r * dim + c])
}

/// All 24 clip fits (the six filters' four walks each) within 5 % of the
/// toe-height cycle; measured worst 1.1 % (normal_002 in the elderish
/// filter, 30.69 vs 30.36; masculinity_001, 31.52 vs 31.86). What it took
/// (each measured on this test): centred, scaled phase coordinates for
/// SCG (`mgpm::coords`: old_002 had drifted to 34.11 for 36.58), fitting
/// each clip's steady part only (`mgpm::steady`: sad_002 starts from
/// standing and was fitted at 49-53 for 55.8), 40 + 120 SCG cycles
/// instead of 15 + 60 (not converged before), and a toe measure that
/// takes the first real dip (childish_002 measured 90.8 before, three
/// cycles).
#[test]
fn mgpm_phase_steps_match_toe_height_cycles_on_the_six_filters_walks() {
    let Some(dir) = crate::common::dataset_dir() else {
        return;
    };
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

/// The two independent cycle measures agree on walks whose toe traces are
/// double-humped (masculinity_002, sad_001) or hold about one cycle
/// (normal_002, 31 frames): the toe-height lag measure above and the YIN
/// estimate on the pose vectors that initialises the MGPM's Δθ. Measured
/// gaps are at most 1.2 % (normal_002: 30.36 vs 30.00); tolerance 2 %.
#[test]
fn toe_height_and_pose_yin_cycle_measures_agree_within_two_percent() {
    let Some(dir) = crate::common::dataset_dir() else {
        return;
    };
    for style in [
        "normal_001",
        "normal_002",
        "masculinity_001",
        "masculinity_002",
        "sad_001",
        "sad_002",
        "old_001",
        "old_002",
        "feminine_001",
        "feminine_002",
        "childish_001",
        "childish_002",
        "happy_001",
        "happy_002",
    ] {
        let clip = read(&dir, &format!("dataset-1_walk_{style}.bvh"));
        let toe = cycle_from_toe_heights(&clip).expect("toe cycle");
        let yin = stylefilter::align::mgpm::cycle_length_frames(&pose_matrix(&clip)).expect("yin");
        eprintln!("{style}: toe {toe:.2} pose YIN {yin:.2}");
        assert!(
            (toe / yin - 1.0).abs() <= 0.02,
            "{style}: toe {toe:.2} vs pose YIN {yin:.2}"
        );
    }
}
