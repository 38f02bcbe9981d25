//! How far a filter carries a clip toward a real styled performance.
//!
//! Given an input `P`, its filtered output `F` and one or more real styled
//! takes `S_k` of the same content, each of `P` and `F` is aligned to each
//! `S_k` by dynamic time warping and
//!
//! `closure = 1 − D(F, S) / D(P, S)`,  `D(X, S) = mean_k D(X, S_k)`
//!
//! where `D(X, S_k)` is the mean over the aligned frame pairs of the mean
//! per-joint geodesic angle between local joint rotations (degrees). 1 means
//! the filter closed the whole gap, 0 that it did nothing, below 0 that it
//! moved away. The same closure is given for root-relative, heading-aligned
//! joint positions, and split into mean posture (the geodesic between each
//! clip's mean pose) and the rest (the DTW distance after removing each
//! clip's mean pose).
//!
//! Frame timing does not enter: DTW absorbs speed, so the step-size ratio is
//! judged separately. For cyclic clips, `subsequence` aligns the shorter
//! clip to the best-matching stretch of the longer one instead of forcing
//! both ends to meet.

use crate::align::dtw::{dtw, DtwEnds};
use crate::features::{FeatureOptions, Features};
use crate::filter::{dim_map, FilterError};
use crate::motion::kinematics::clip_joint_positions;
use crate::motion::rotation::exp_to_quaternion;
use crate::motion::Clip;
use crate::Error;
use nalgebra::{Point3, Rotation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalOptions {
    pub up_axis: [f64; 3],
    /// Align the shorter clip to a stretch of the longer one (cyclic clips).
    pub subsequence: bool,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            up_axis: [0.0, 1.0, 0.0],
            subsequence: false,
        }
    }
}

/// Distances (input and filtered to the styled takes) and their closure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    pub input_to_styled: f64,
    pub filtered_to_styled: f64,
    pub closure: f64,
}

impl Gap {
    fn new(input_to_styled: f64, filtered_to_styled: f64) -> Gap {
        Gap {
            input_to_styled,
            filtered_to_styled,
            closure: 1.0 - filtered_to_styled / input_to_styled,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean per-joint geodesic rotation difference, degrees.
    pub rotation_deg: Gap,
    /// Mean root-relative, heading-aligned joint position difference, file units.
    pub position: Gap,
    /// Geodesic between mean postures, degrees.
    pub posture_deg: Gap,
    /// Rotation difference after removing each clip's mean posture, degrees.
    pub dynamics_deg: Gap,
    pub styled_takes: usize,
}

/// One clip reduced to what the distances need.
struct Track {
    frames: usize,
    joints: usize,
    /// `frames × joints` local rotations (root tilt first).
    rotations: Vec<UnitQuaternion<f64>>,
    /// Same rotations with the clip's mean exp-map removed.
    centred: Vec<UnitQuaternion<f64>>,
    mean_posture: Vec<UnitQuaternion<f64>>,
    /// `frames × points` root-relative, heading-aligned positions.
    positions: Vec<Point3<f64>>,
    points: usize,
}

fn track(
    clip: &Clip,
    reference: &Clip,
    joint_names: &[String],
    options: &FeatureOptions,
) -> Result<Track, Error> {
    let features = Features::from_clip(clip, options)?;
    let map = dim_map(&features, clip, joint_names, options.include_root_tilt)?;
    let dim = features.layout.dim();
    let joints = map.len() / 3;
    let frames = features.frame_count;
    let vector = |f: usize, j: usize| {
        let i = f * dim;
        Vector3::new(
            features.poses[i + map[3 * j]],
            features.poses[i + map[3 * j + 1]],
            features.poses[i + map[3 * j + 2]],
        )
    };
    let mut mean = vec![Vector3::zeros(); joints];
    for f in 0..frames {
        for (j, m) in mean.iter_mut().enumerate() {
            *m += vector(f, j) / frames.max(1) as f64;
        }
    }
    let mut rotations = Vec::with_capacity(frames * joints);
    let mut centred = Vec::with_capacity(frames * joints);
    for f in 0..frames {
        for (j, m) in mean.iter().enumerate() {
            let v = vector(f, j);
            rotations.push(exp_to_quaternion(&v));
            centred.push(exp_to_quaternion(&(v - m)));
        }
    }
    let mean_posture = mean.iter().map(exp_to_quaternion).collect();

    // Positions of the joints both clips share, relative to the motion root
    // and turned so the heading is zero.
    let names: Vec<usize> = reference
        .skeleton
        .joints
        .iter()
        .filter_map(|rj| clip.skeleton.find(&rj.name))
        .collect();
    let all = clip_joint_positions(clip);
    let per_frame = clip.skeleton.joints.len();
    let up = Unit::new_normalize(Vector3::from(options.up_axis));
    let mut positions = Vec::with_capacity(frames * names.len());
    for f in 0..frames {
        let root = features.root_positions[f];
        let unturn = Rotation3::from_axis_angle(&up, -features.heading_rad[f]);
        for &j in &names {
            let p = all[f * per_frame + j];
            positions.push(Point3::from(unturn * (p - root)));
        }
    }
    Ok(Track {
        frames,
        joints,
        rotations,
        centred,
        mean_posture,
        points: names.len(),
        positions,
    })
}

fn mean_angle_deg(a: &[UnitQuaternion<f64>], b: &[UnitQuaternion<f64>]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(x, y)| x.angle_to(y)).sum();
    sum.to_degrees() / a.len().max(1) as f64
}

fn mean_distance(a: &[Point3<f64>], b: &[Point3<f64>]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(x, y)| (x - y).norm()).sum();
    sum / a.len().max(1) as f64
}

/// Mean frame distance along the DTW path between `x` and `s`, and the
/// path's frame pairs `(i in x, j in s)`.
fn aligned_distance<T>(
    x: &[T],
    s: &[T],
    width: usize,
    subsequence: bool,
    frame_distance: impl Fn(&[T], &[T]) -> f64,
) -> (f64, Vec<(usize, usize)>) {
    let (nx, ns) = (x.len() / width.max(1), s.len() / width.max(1));
    let cost = |i: usize, j: usize| {
        frame_distance(
            &x[i * width..(i + 1) * width],
            &s[j * width..(j + 1) * width],
        )
    };
    // Subsequence DTW matches all of its first sequence to a stretch of
    // the second, so the shorter clip goes first.
    let pairs = if !subsequence {
        dtw(nx, ns, DtwEnds::Fixed, cost).map(|p| p.pairs)
    } else if nx <= ns {
        dtw(nx, ns, DtwEnds::Subsequence, cost).map(|p| p.pairs)
    } else {
        dtw(ns, nx, DtwEnds::Subsequence, |j, i| cost(i, j))
            .map(|p| p.pairs.into_iter().map(|(j, i)| (i, j)).collect())
    };
    let pairs = pairs.unwrap_or_default();
    let total: f64 = pairs.iter().map(|&(i, j)| cost(i, j)).sum();
    (total / pairs.len().max(1) as f64, pairs)
}

/// The feature options every compared clip uses and the joints compared:
/// the pose layout of `take` (the first styled take), by name.
fn compared_joints(take: &Clip, up_axis: [f64; 3]) -> Result<(FeatureOptions, Vec<String>), Error> {
    let options = FeatureOptions {
        up_axis: Vector3::from(up_axis),
        include_root_tilt: true,
        motion_root: None,
    };
    let features = Features::from_clip(take, &options)?;
    let names = features
        .layout
        .joints
        .iter()
        .map(|&j| take.skeleton.joints[j].name.clone())
        .collect();
    Ok((options, names))
}

/// Closure of `filtered` relative to `input`, against the styled takes.
pub fn evaluate(
    input: &Clip,
    filtered: &Clip,
    styled: &[Clip],
    options: &EvalOptions,
) -> Result<Evaluation, Error> {
    Ok(evaluate_aligned(input, filtered, styled, options)?.0)
}

/// [`evaluate`], and the first styled take retimed onto `filtered`'s
/// frames by the rotation alignment the closure used: frame `i` of the
/// take is the first styled frame the path pairs with filtered frame `i`.
/// The page draws it as the "real take" ghost beside a filtered output,
/// so a user sees pose against pose how close the filter comes. Same
/// skeleton and channels as the take, `filtered`'s frame time and count.
pub fn evaluate_with_take(
    input: &Clip,
    filtered: &Clip,
    styled: &[Clip],
    options: &EvalOptions,
) -> Result<(Evaluation, Clip), Error> {
    let (evaluation, pairs) = evaluate_aligned(input, filtered, styled, options)?;
    let take = &styled[0];
    let mut picked = vec![None; filtered.frame_count()];
    for (i, j) in pairs {
        if let Some(p) = picked.get_mut(i) {
            p.get_or_insert(j);
        }
    }
    let width = take.channel_count();
    let mut values = Vec::with_capacity(picked.len() * width);
    for j in picked {
        // A path with both ends fixed visits every filtered frame; with
        // subsequence ends a frame it skipped shows the take's first.
        let j = j.unwrap_or(0);
        values.extend_from_slice(&take.values[j * width..(j + 1) * width]);
    }
    Ok((
        evaluation,
        Clip {
            name: take.name.clone(),
            skeleton: take.skeleton.clone(),
            frame_time_secs: filtered.frame_time_secs,
            values,
        },
    ))
}

/// [`evaluate`] with the rotation path from `filtered` to the first take.
fn evaluate_aligned(
    input: &Clip,
    filtered: &Clip,
    styled: &[Clip],
    options: &EvalOptions,
) -> Result<(Evaluation, Vec<(usize, usize)>), Error> {
    let Some(first) = styled.first() else {
        return Err(FilterError::NotEnoughClips {
            what: "at least one styled take to compare with".into(),
        }
        .into());
    };
    let (feature_options, joint_names) = compared_joints(first, options.up_axis)?;
    let p = track(input, first, &joint_names, &feature_options)?;
    let f = track(filtered, first, &joint_names, &feature_options)?;
    let takes = styled
        .iter()
        .map(|s| track(s, first, &joint_names, &feature_options))
        .collect::<Result<Vec<_>, _>>()?;
    for t in [&p, &f].into_iter().chain(&takes) {
        if t.frames == 0 {
            return Err(FilterError::BadClip {
                clip: input.name.clone(),
                reason: "a clip to evaluate has no frames".into(),
            }
            .into());
        }
    }
    let sub = options.subsequence;
    let mut sums = [[0.0; 2]; 4];
    let mut first_path = Vec::new();
    for (t, s) in takes.iter().enumerate() {
        for (k, x) in [&p, &f].into_iter().enumerate() {
            let (rotation, path) =
                aligned_distance(&x.rotations, &s.rotations, x.joints, sub, mean_angle_deg);
            sums[0][k] += rotation;
            if t == 0 && k == 1 {
                first_path = path;
            }
            sums[1][k] +=
                aligned_distance(&x.positions, &s.positions, x.points, sub, mean_distance).0;
            sums[2][k] += mean_angle_deg(&x.mean_posture, &s.mean_posture);
            sums[3][k] += aligned_distance(&x.centred, &s.centred, x.joints, sub, mean_angle_deg).0;
        }
    }
    let n = takes.len() as f64;
    let gap = |row: [f64; 2]| Gap::new(row[0] / n, row[1] / n);
    let evaluation = Evaluation {
        rotation_deg: gap(sums[0]),
        position: gap(sums[1]),
        posture_deg: gap(sums[2]),
        dynamics_deg: gap(sums[3]),
        styled_takes: takes.len(),
    };
    Ok((evaluation, first_path))
}
