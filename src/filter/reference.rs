//! Poses relative to a reference posture.
//!
//! The paper adds pose differences in exp-map coordinates. That is rotation
//! composition only near the identity; in files whose joints sit far from
//! it (the Bandai Namco skeleton's local rotations are often over 90°, some
//! near 180°), adding the same vector at another base rotation turns the
//! joint by a very different amount. Measured on the dataset: a constant
//! walk-derived offset added in exp-map space scores a mean rotation closure
//! of about −0.2 on the other contents, while the same offset composed as a
//! rotation scores +0.02. So presets other than `paper` express each joint
//! relative to a reference rotation (the neutral training clips' mean),
//! `q_rel = log(R_ref⁻¹ R)`, where addition is close to composition.

use crate::motion::rotation::{exp_to_quaternion, log_from_quaternion, unwrap_near};
use nalgebra::{DMatrix, Quaternion, UnitQuaternion, Vector3};

/// Per-slot mean rotation of the rows of `motions` (each `frames × 3·slots`
/// exp-map vectors): the normalised sum of sign-aligned quaternions, the
/// usual chordal mean, stored as `[w, x, y, z]`.
pub fn mean_rotations<'a>(
    motions: impl IntoIterator<Item = &'a DMatrix<f64>>,
    slots: usize,
) -> Vec<[f64; 4]> {
    let mut sums = vec![Quaternion::new(0.0, 0.0, 0.0, 0.0); slots];
    let mut anchors: Vec<Option<Quaternion<f64>>> = vec![None; slots];
    for m in motions {
        for t in 0..m.nrows() {
            for (s, (sum, anchor)) in sums.iter_mut().zip(anchors.iter_mut()).enumerate() {
                let v = Vector3::new(m[(t, 3 * s)], m[(t, 3 * s + 1)], m[(t, 3 * s + 2)]);
                let q = exp_to_quaternion(&v).into_inner();
                let a = *anchor.get_or_insert(q);
                *sum += if q.dot(&a) < 0.0 { -q } else { q };
            }
        }
    }
    sums.into_iter()
        .map(|s| {
            if s.norm() > 1e-12 {
                let q = UnitQuaternion::new_normalize(s);
                [q.w, q.i, q.j, q.k]
            } else {
                [1.0, 0.0, 0.0, 0.0]
            }
        })
        .collect()
}

fn quaternion(r: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(r[0], r[1], r[2], r[3]))
}

/// Rewrites a track of pose rows (`frames × 3·refs.len()`, row-major) as
/// `log(R_ref⁻¹ R)` per slot, each slot's track kept continuous.
pub fn to_relative(poses: &mut [f64], refs: &[[f64; 4]]) {
    convert(poses, refs, |r, q| r.inverse() * q);
}

/// The inverse of [`to_relative`]: `log(R_ref exp(q_rel))`, continuous.
pub fn from_relative(poses: &mut [f64], refs: &[[f64; 4]]) {
    convert(poses, refs, |r, q| r * q);
}

fn convert(
    poses: &mut [f64],
    refs: &[[f64; 4]],
    op: impl Fn(&UnitQuaternion<f64>, &UnitQuaternion<f64>) -> UnitQuaternion<f64>,
) {
    let dim = 3 * refs.len();
    if dim == 0 {
        return;
    }
    let refs: Vec<UnitQuaternion<f64>> = refs.iter().map(quaternion).collect();
    let mut previous: Vec<Option<Vector3<f64>>> = vec![None; refs.len()];
    for row in poses.chunks_exact_mut(dim) {
        for (s, r) in refs.iter().enumerate() {
            let v = Vector3::new(row[3 * s], row[3 * s + 1], row[3 * s + 2]);
            let mut out = log_from_quaternion(&op(r, &exp_to_quaternion(&v)));
            if let Some(p) = previous[s] {
                out = unwrap_near(&p, &out);
            }
            previous[s] = Some(out);
            row[3 * s..3 * s + 3].copy_from_slice(out.as_slice());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_round_trip_is_exact_and_small_near_the_reference() {
        let rows = 20;
        let mut poses: Vec<f64> = (0..rows * 6)
            .map(|i| 1.2 + 0.3 * ((i as f64) * 0.37).sin())
            .collect();
        let original = poses.clone();
        let m = DMatrix::from_row_slice(rows, 6, &poses);
        let refs = mean_rotations([&m], 2);
        to_relative(&mut poses, &refs);
        let largest = poses.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(largest < 0.6, "relative poses stay near zero: {largest}");
        from_relative(&mut poses, &refs);
        for (a, b) in poses.iter().zip(&original) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }
}
