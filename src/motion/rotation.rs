//! Rotations: Grassia's exponential map, its inverse, track continuity, and
//! Euler angles for any rotation-channel sequence a BVH joint declares.
//!
//! Conventions (method.md section 3): `v = angle_rad * axis`, right-hand
//! rule, column vectors (`p' = R p`). Quaternions are `(w, x, y, z)` with
//! `q = (cos(angle/2), sin(angle/2) axis)`. Axes are indices 0 = X, 1 = Y,
//! 2 = Z. Euler angles are intrinsic in declared order: axes `[2, 0, 1]`
//! means `R = Rz(a0) Rx(a1) Ry(a2)`.
//!
//! exp and log are written out here rather than taken from nalgebra so the
//! small-angle series and the branch at pi are exactly the ones method.md
//! specifies (nalgebra's conventions differ at those edges).

use crate::motion::math::Libm;
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::{PI, TAU};

pub use crate::motion::trig::atan2_rad;

/// `eps^(1/4) = 2^-13`: below it the series `sin(t/2)/t = 1/2 - t^2/48` is
/// exact to working precision (the next term, `t^4/3840`, is below rounding).
pub const SERIES_THRESHOLD: f64 = 1.220_703_125e-4;

/// Exponential map to a unit quaternion (Grassia 1998, method.md 3.2):
/// `q = (cos(t/2), sin(t/2)/t * v)`, `t = |v|`; the series uses `-1/48`
/// (Grassia prints `+`, the Taylor coefficient is negative).
pub fn exp_to_quaternion(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle_rad = v.norm();
    let (w, s) = if angle_rad < SERIES_THRESHOLD {
        let t2 = angle_rad * angle_rad;
        (1.0 - t2 / 8.0, 0.5 - t2 / 48.0)
    } else {
        let half = 0.5 * angle_rad;
        (half.cos_libm(), half.sin_libm() / angle_rad)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(w, s * v.x, s * v.y, s * v.z))
}

/// [`exp_to_quaternion`] with `sin`/`cos` from [`crate::motion::trig`] instead of
/// libm, for the filter's per-α output: the same quaternion within 1e-15
/// per component (tested).
#[inline]
pub fn exp_to_quaternion_fast(v: &Vector3<f64>) -> UnitQuaternion<f64> {
    let angle_rad = v.norm();
    let (sin_half, cos_half) = crate::motion::trig::sin_cos(0.5 * angle_rad);
    exp_from_parts(v, angle_rad, sin_half, cos_half)
}

/// [`exp_to_quaternion_fast`] given `|v|` and `sin`, `cos` of `|v|/2`
/// (computed by the caller, e.g. for many vectors in one pass); below the
/// series threshold the trig values are not used.
#[inline]
pub fn exp_from_parts(
    v: &Vector3<f64>,
    angle_rad: f64,
    sin_half: f64,
    cos_half: f64,
) -> UnitQuaternion<f64> {
    let (w, s) = if angle_rad < SERIES_THRESHOLD {
        let t2 = angle_rad * angle_rad;
        (1.0 - t2 / 8.0, 0.5 - t2 / 48.0)
    } else {
        (cos_half, sin_half / angle_rad)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(w, s * v.x, s * v.y, s * v.z))
}

/// Exponential map to a rotation matrix (Rodrigues, method.md 3.2):
/// `R = I + a [v]x + b [v]x^2`, `a = sin t / t`, `b = (1 - cos t) / t^2`,
/// with series `a = 1 - t^2/6`, `b = 1/2 - t^2/24` below the threshold.
/// `b` is computed as `2 sin^2(t/2) / t^2` to avoid cancellation in `1 - cos t`.
pub fn exp_to_matrix(v: &Vector3<f64>) -> Rotation3<f64> {
    let angle_rad = v.norm();
    let (a, b) = if angle_rad < SERIES_THRESHOLD {
        let t2 = angle_rad * angle_rad;
        (1.0 - t2 / 6.0, 0.5 - t2 / 24.0)
    } else {
        let s = (0.5 * angle_rad).sin_libm() / angle_rad;
        (angle_rad.sin_libm() / angle_rad, 2.0 * s * s)
    };
    let k = v.cross_matrix();
    Rotation3::from_matrix_unchecked(Matrix3::identity() + k * a + k * k * b)
}

/// Log map from a unit quaternion (method.md 3.3): flip to `w >= 0`, then
/// `v = (2 atan2(s, w) / s) q_v` with `s = |q_v|`, and the series
/// `(2/w)(1 - s^2/(3 w^2))` for `s` below the threshold. Returns `|v| <= pi`.
pub fn log_from_quaternion(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, qv) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = qv.norm();
    let factor = if s < SERIES_THRESHOLD {
        (2.0 / w) * (1.0 - s * s / (3.0 * w * w))
    } else {
        2.0 * s.atan2_libm(w) / s
    };
    qv * factor
}

/// Rotation matrix to quaternion by Shepperd's method: branch on the largest
/// of the trace and the diagonal so the square root is never of a small
/// number. The input need only be close to a rotation; the result is
/// renormalised.
pub fn quaternion_from_matrix(m: &Matrix3<f64>) -> UnitQuaternion<f64> {
    let trace = m[(0, 0)] + m[(1, 1)] + m[(2, 2)];
    let (w, x, y, z);
    if trace >= m[(0, 0)] && trace >= m[(1, 1)] && trace >= m[(2, 2)] {
        let r = 0.5 * (1.0 + trace).sqrt();
        let f = 0.25 / r;
        w = r;
        x = (m[(2, 1)] - m[(1, 2)]) * f;
        y = (m[(0, 2)] - m[(2, 0)]) * f;
        z = (m[(1, 0)] - m[(0, 1)]) * f;
    } else if m[(0, 0)] >= m[(1, 1)] && m[(0, 0)] >= m[(2, 2)] {
        let r = 0.5 * (1.0 + m[(0, 0)] - m[(1, 1)] - m[(2, 2)]).sqrt();
        let f = 0.25 / r;
        x = r;
        w = (m[(2, 1)] - m[(1, 2)]) * f;
        y = (m[(0, 1)] + m[(1, 0)]) * f;
        z = (m[(0, 2)] + m[(2, 0)]) * f;
    } else if m[(1, 1)] >= m[(2, 2)] {
        let r = 0.5 * (1.0 - m[(0, 0)] + m[(1, 1)] - m[(2, 2)]).sqrt();
        let f = 0.25 / r;
        y = r;
        w = (m[(0, 2)] - m[(2, 0)]) * f;
        x = (m[(0, 1)] + m[(1, 0)]) * f;
        z = (m[(1, 2)] + m[(2, 1)]) * f;
    } else {
        let r = 0.5 * (1.0 - m[(0, 0)] - m[(1, 1)] + m[(2, 2)]).sqrt();
        let f = 0.25 / r;
        z = r;
        w = (m[(1, 0)] - m[(0, 1)]) * f;
        x = (m[(0, 2)] + m[(2, 0)]) * f;
        y = (m[(1, 2)] + m[(2, 1)]) * f;
    }
    UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
}

/// Log map from a rotation matrix, through [`quaternion_from_matrix`].
pub fn log_from_matrix(m: &Matrix3<f64>) -> Vector3<f64> {
    log_from_quaternion(&quaternion_from_matrix(m))
}

/// Grassia's dynamic reparameterisation (method.md 3.4): for `|v| > pi`
/// the same rotation is `(1 - 2 pi/|v|) v`, of magnitude `2 pi - |v|`.
pub fn reparameterize(v: &Vector3<f64>) -> Vector3<f64> {
    let angle_rad = v.norm();
    if angle_rad > PI {
        v * (1.0 - TAU / angle_rad)
    } else {
        *v
    }
}

/// The exp-map vector for the rotation `u` closest to `previous`
/// (method.md 3.4). All vectors `u (1 + 2 pi k / |u|)`, `k` integer, are the
/// same rotation; they lie on the line through `u`'s axis at distances
/// `|u| + 2 pi k`, so the nearest to `previous` is the lattice point nearest
/// its projection `axis . previous`. The identity (`u = 0`) is also
/// `2 pi k` along any axis, so there the candidates follow `previous`'s axis.
pub fn unwrap_near(previous: &Vector3<f64>, u: &Vector3<f64>) -> Vector3<f64> {
    let angle_rad = u.norm();
    if angle_rad == 0.0 {
        let prev_norm = previous.norm();
        if prev_norm == 0.0 {
            return *u;
        }
        let k = (prev_norm / TAU).round();
        return previous * (TAU * k / prev_norm);
    }
    let axis = u / angle_rad;
    let k = ((axis.dot(previous) - angle_rad) / TAU).round();
    if k == 0.0 {
        *u
    } else {
        axis * (angle_rad + TAU * k)
    }
}

/// Makes a track continuous in place: each frame takes the equivalent
/// vector nearest the (already unwrapped) frame before it. The first frame
/// is kept as it is.
pub fn unwrap_track(track: &mut [Vector3<f64>]) {
    for i in 1..track.len() {
        track[i] = unwrap_near(&track[i - 1], &track[i]);
    }
}

/// Rotation angle in `[0, pi]` of a unit quaternion, accurate near 0 and pi.
pub fn rotation_angle(q: &UnitQuaternion<f64>) -> f64 {
    2.0 * q.imag().norm().atan2_libm(q.w.abs())
}

/// `R(axis, angle)` as a quaternion.
pub fn axis_quaternion(axis: usize, angle_rad: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * angle_rad).sin_cos_libm();
    let mut v = [0.0; 3];
    v[axis] = s;
    UnitQuaternion::new_unchecked(Quaternion::new(c, v[0], v[1], v[2]))
}

/// `R(a0) R(a1) ...` about `axes` in order (intrinsic). Extra angles beyond
/// `axes.len()` are ignored.
pub fn euler_to_quaternion(axes: &[usize], angles_rad: &[f64]) -> UnitQuaternion<f64> {
    axes.iter()
        .zip(angles_rad)
        .fold(UnitQuaternion::identity(), |q, (&axis, &angle)| {
            q * axis_quaternion(axis, angle)
        })
}

/// The angle about `axis` whose rotation is nearest `q` (the twist in a
/// swing-twist split): maximising `|<q, R(axis, t)>| = |w cos(t/2) + q_axis sin(t/2)|`
/// gives `t = 2 atan2(q_axis, w)`. Result in `(-pi, pi]`.
pub fn twist_angle(q: &UnitQuaternion<f64>, axis: usize) -> f64 {
    wrap_angle(2.0 * q.imag()[axis].atan2_libm(q.w))
}

/// Wraps to `(-pi, pi]`.
pub fn wrap_angle(angle_rad: f64) -> f64 {
    let wrapped = angle_rad - TAU * (angle_rad / TAU).round();
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

fn is_cyclic(i: usize, j: usize, k: usize) -> bool {
    (i, j, k) == (0, 1, 2) || (i, j, k) == (1, 2, 0) || (i, j, k) == (2, 0, 1)
}

/// Euler angles for `q` in the channel sequence `axes`, written to
/// `angles_rad[..axes.len()]`; returns the residual, the angle in radians
/// between `q` and the rotation the angles encode.
///
/// - Three distinct axes (the six Tait-Bryan orders) and `i j i` orders:
///   closed form, exact (residual at rounding level). Principal branch:
///   first and last angle in `(-pi, pi]`, the middle in `[-pi/2, pi/2]`
///   (Tait-Bryan) or `[0, pi]` (`i j i`). At gimbal lock the first angle is
///   taken from the matrix entries as they are and the last one absorbs the
///   rest, so the angles still reproduce `q`.
/// - One axis: the twist about it, the nearest such rotation.
/// - Two axes, or a degenerate sequence such as `X X Y`: a rotation may not
///   be expressible. Start from the closed form for the sequence completed by
///   its missing axis (exact whenever `q` is expressible), then coordinate
///   ascent on `|<q, R(angles)>|`, each step the exact twist optimum for one
///   angle with the others fixed. The result is the nearest rotation in the
///   reduced set (a local optimum of the ascent), and the residual says how
///   far it is.
/// - No axes: nothing written; the residual is `q`'s own angle.
///
/// `angles_rad` must be at least `axes.len()` long (it is the caller's buffer).
pub fn euler_from_quaternion(
    axes: &[usize],
    q: &UnitQuaternion<f64>,
    angles_rad: &mut [f64],
) -> f64 {
    let out = &mut angles_rad[..axes.len()];
    match *axes {
        [] => return rotation_angle(q),
        [a] => out[0] = twist_angle(q, a),
        [i, j, k] if i != j && j != k && i != k => tait_bryan(i, j, k, q, out),
        [i, j, k] if i == k && i != j => proper_euler(i, j, q, out),
        _ => coordinate_ascent(axes, q, out),
    }
    rotation_angle(&(euler_to_quaternion(axes, out).inverse() * q))
}

/// [`euler_from_quaternion`]'s angles without its residual, for callers
/// that only write channels (the filter's output on every α change). Three
/// distinct axes away from gimbal lock take every angle from the matrix in
/// closed form (three [`atan2_rad`], within 4e-15 rad of libm's, no
/// quaternion products):
/// `c = atan2(-e R[i][j], R[i][i])`; that last angle loses about
/// `eps / cos b`, so below `cos b = 1e-6` (and for every other sequence)
/// this is `euler_from_quaternion`, whose angles it matches to rounding.
pub fn euler_angles_from_quaternion(
    axes: &[usize],
    q: &UnitQuaternion<f64>,
    angles_rad: &mut [f64],
) {
    if let [i, j, k] = *axes {
        if i != j && j != k && i != k {
            let m = q.to_rotation_matrix().into_inner();
            let cos_b_sq = m[(i, i)] * m[(i, i)] + m[(i, j)] * m[(i, j)];
            if cos_b_sq > 1e-12 {
                let e = if is_cyclic(i, j, k) { 1.0 } else { -1.0 };
                angles_rad[0] = atan2_rad(-e * m[(j, k)], m[(k, k)]);
                angles_rad[1] = atan2_rad(e * m[(i, k)], cos_b_sq.sqrt());
                angles_rad[2] = atan2_rad(-e * m[(i, j)], m[(i, i)]);
                return;
            }
        }
    }
    euler_from_quaternion(axes, q, angles_rad);
}

/// `R = Ri(a) Rj(b) Rk(c)`, `e = +1` for cyclic `(i, j, k)`, else `-1`:
/// `R[i][k] = e sin b`, `(R[j][k], R[k][k]) = cos b (-e sin a, cos a)`;
/// `c` is then the twist of `Rj(b)^-1 Ri(a)^-1 R` about `k`, which keeps the
/// angles exact at gimbal lock, where `a` alone is arbitrary.
fn tait_bryan(i: usize, j: usize, k: usize, q: &UnitQuaternion<f64>, out: &mut [f64]) {
    let m = q.to_rotation_matrix().into_inner();
    let e = if is_cyclic(i, j, k) { 1.0 } else { -1.0 };
    let cos_b = m[(i, i)].hypot_libm(m[(i, j)]);
    let b = (e * m[(i, k)]).atan2_libm(cos_b);
    let a = (-e * m[(j, k)]).atan2_libm(m[(k, k)]);
    let rest = axis_quaternion(j, b).inverse() * axis_quaternion(i, a).inverse() * q;
    out[0] = a;
    out[1] = b;
    out[2] = twist_angle(&rest, k);
}

/// `R = Ri(a) Rj(b) Ri(c)`, `k` the third axis, `e = +1` for cyclic
/// `(i, j, k)`: column `i` of `R` is `(cos b, sin a sin b, -e cos a sin b)`
/// in components `(i, j, k)`.
fn proper_euler(i: usize, j: usize, q: &UnitQuaternion<f64>, out: &mut [f64]) {
    let k = 3 - i - j;
    let m = q.to_rotation_matrix().into_inner();
    let e = if is_cyclic(i, j, k) { 1.0 } else { -1.0 };
    let sin_b = m[(j, i)].hypot_libm(m[(k, i)]);
    let b = sin_b.atan2_libm(m[(i, i)]);
    let a = m[(j, i)].atan2_libm(-e * m[(k, i)]);
    let rest = axis_quaternion(j, b).inverse() * axis_quaternion(i, a).inverse() * q;
    out[0] = a;
    out[1] = b;
    out[2] = twist_angle(&rest, i);
}

/// Runs the ascent from the completed-sequence closed form (two distinct
/// axes only) and from all zeros, keeping the better; the zero start makes
/// the residual never exceed `q`'s own angle.
fn coordinate_ascent(axes: &[usize], q: &UnitQuaternion<f64>, out: &mut [f64]) {
    out.iter_mut().for_each(|a| *a = 0.0);
    ascend(axes, q, out);
    if let [a, b] = *axes {
        if a != b {
            let mut full = [0.0; 3];
            tait_bryan(a, b, 3 - a - b, q, &mut full);
            let mut seeded = [full[0], full[1]];
            ascend(axes, q, &mut seeded);
            let fit =
                |angles: &[f64]| rotation_angle(&(euler_to_quaternion(axes, angles).inverse() * q));
            if fit(&seeded) <= fit(out) {
                out.copy_from_slice(&seeded);
            }
        }
    }
}

/// Coordinate ascent on `|<q, R(angles)>|`; each step sets one angle to its
/// exact optimum with the others fixed, so the fit never gets worse.
fn ascend(axes: &[usize], q: &UnitQuaternion<f64>, out: &mut [f64]) {
    const MAX_SWEEPS: usize = 200;
    for _ in 0..MAX_SWEEPS {
        let mut largest_change = 0.0f64;
        for m in 0..axes.len() {
            let before = euler_to_quaternion(&axes[..m], &out[..m]);
            let after = euler_to_quaternion(&axes[m + 1..], &out[m + 1..]);
            let target = before.inverse() * q * after.inverse();
            let angle = twist_angle(&target, axes[m]);
            largest_change = largest_change.max(wrap_angle(angle - out[m]).abs());
            out[m] = angle;
        }
        if largest_change < 1e-15 {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TAIT_BRYAN: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];

    #[test]
    fn exp_quaternion_and_matrix_agree() {
        for v in [
            Vector3::new(0.3, -0.2, 0.5),
            Vector3::new(1e-6, 2e-6, 0.0),
            Vector3::new(3.0, 0.1, -0.2),
        ] {
            let from_q = exp_to_quaternion(&v).to_rotation_matrix().into_inner();
            let direct = exp_to_matrix(&v).into_inner();
            assert!((from_q - direct).amax() < 1e-15, "{v:?}");
        }
    }

    #[test]
    fn fast_exp_matches_the_libm_exp_within_1e_15() {
        let mut r = crate::motion::rng::symmetric_draws(0xe4b);
        for i in 0..50_000 {
            // Angles from the series branch up to several turns.
            let scale = 10f64.powf_libm(-5.0 + 6.3 * (i as f64 / 50_000.0));
            let v = Vector3::new(r(), r(), r()) * scale;
            let (a, b) = (exp_to_quaternion_fast(&v), exp_to_quaternion(&v));
            assert!(
                (a.coords - b.coords).amax() <= 1e-15,
                "{v:?}: {a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn series_branch_is_continuous_at_threshold() {
        let axis = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let below = exp_to_quaternion(&(axis * (SERIES_THRESHOLD * (1.0 - 1e-12))));
        let above = exp_to_quaternion(&(axis * SERIES_THRESHOLD));
        assert!((below.coords - above.coords).amax() < 1e-15);
        let vb = log_from_quaternion(&below);
        let va = log_from_quaternion(&above);
        assert!((vb - va).amax() < 1e-15);
    }

    #[test]
    fn shepperd_recovers_quaternion_in_every_branch() {
        // Angles near pi about each axis force the three diagonal branches.
        for v in [
            Vector3::new(0.1, 0.2, 0.3),
            Vector3::new(3.1, 0.01, 0.02),
            Vector3::new(0.01, 3.1, 0.02),
            Vector3::new(0.01, 0.02, 3.1),
        ] {
            let m = exp_to_matrix(&v).into_inner();
            let back = log_from_matrix(&m);
            assert!((back - v).amax() < 1e-12, "{v:?} -> {back:?}");
        }
    }

    #[test]
    fn unwrap_near_picks_the_equivalent_nearest_previous() {
        let axis = Vector3::new(0.0, 0.0, 1.0);
        let u = axis * (-3.0);
        let prev = axis * 3.2;
        let got = unwrap_near(&prev, &u);
        assert!((got - axis * (TAU - 3.0)).amax() < 1e-15);
        // Two turns away too.
        let far = unwrap_near(&(axis * (3.0 * TAU)), &(axis * 0.1));
        assert!((far - axis * (0.1 + 3.0 * TAU)).amax() < 1e-12);
        // Identity next to a vector near the 2 pi shell.
        let id = unwrap_near(&(axis * 6.0), &Vector3::zeros());
        assert!((id - axis * TAU).amax() < 1e-15);
    }

    #[test]
    fn closed_form_angles_match_the_exact_ones_and_reproduce_q_near_gimbal_lock() {
        let samples = [
            [0.3, -0.7, 1.1],
            [-2.9, 1.2, 3.0],
            [1.0, std::f64::consts::FRAC_PI_2 - 1e-5, -0.4],
            [1.0, std::f64::consts::FRAC_PI_2 - 1e-7, 2.0],
            [-0.2, -std::f64::consts::FRAC_PI_2, 0.7],
        ];
        for axes in TAIT_BRYAN {
            for angles in samples {
                let q = euler_to_quaternion(&axes, &angles);
                let (mut fast, mut exact) = ([0.0; 3], [0.0; 3]);
                euler_angles_from_quaternion(&axes, &q, &mut fast);
                euler_from_quaternion(&axes, &q, &mut exact);
                let back = euler_to_quaternion(&axes, &fast);
                let residual = rotation_angle(&(back.inverse() * q));
                // eps / cos b at cos b = 1e-5, the closest the closed form runs.
                assert!(residual < 1e-10, "{axes:?} {angles:?}: residual {residual}");
                if angles[1].abs() < 1.5 {
                    for (a, b) in fast.iter().zip(exact) {
                        assert!(
                            (a - b).abs() < 1e-12,
                            "{axes:?} {angles:?}: {fast:?} vs {exact:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn tait_bryan_orders_round_trip_including_gimbal_lock() {
        let samples = [
            [0.3, -0.7, 1.1],
            [-2.9, 1.2, 3.0],
            [0.5, std::f64::consts::FRAC_PI_2, -0.4],
            [1.0, -std::f64::consts::FRAC_PI_2, 2.0],
        ];
        for axes in TAIT_BRYAN {
            for angles in samples {
                let q = euler_to_quaternion(&axes, &angles);
                let mut out = [0.0; 3];
                let residual = euler_from_quaternion(&axes, &q, &mut out);
                assert!(residual < 1e-12, "{axes:?} {angles:?}: residual {residual}");
                if angles[1].abs() < 1.5 {
                    for (a, b) in out.iter().zip(angles) {
                        assert!(
                            wrap_angle(a - b).abs() < 1e-12,
                            "{axes:?} {angles:?} -> {out:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn proper_euler_orders_round_trip() {
        for axes in [
            [0, 1, 0],
            [0, 2, 0],
            [1, 0, 1],
            [1, 2, 1],
            [2, 0, 2],
            [2, 1, 2],
        ] {
            let angles = [0.4, 1.3, -2.2];
            let q = euler_to_quaternion(&axes, &angles);
            let mut out = [0.0; 3];
            assert!(
                euler_from_quaternion(&axes, &q, &mut out) < 1e-12,
                "{axes:?}"
            );
            for (a, b) in out.iter().zip(angles) {
                assert!(wrap_angle(a - b).abs() < 1e-12, "{axes:?} -> {out:?}");
            }
        }
    }

    #[test]
    fn reduced_channel_sets_fit_exactly_when_expressible_and_report_residual_otherwise() {
        let mut out = [0.0; 3];
        let q = euler_to_quaternion(&[2, 0], &[0.7, -0.4]);
        assert!(euler_from_quaternion(&[2, 0], &q, &mut out) < 1e-12);
        assert!((out[0] - 0.7).abs() < 1e-12 && (out[1] + 0.4).abs() < 1e-12);

        // A pure Y rotation of 0.5 rad cannot be made from Z then X; it is
        // 0.5 rad from the identity, which bounds the nearest residual.
        let y = axis_quaternion(1, 0.5);
        let residual = euler_from_quaternion(&[2, 0], &y, &mut out);
        assert!(
            residual > 0.1 && residual <= 0.5 + 1e-12,
            "residual {residual}"
        );

        let residual = euler_from_quaternion(&[0], &y, &mut out);
        assert!((residual - 0.5).abs() < 1e-12 && out[0].abs() < 1e-12);
        let x = axis_quaternion(0, -1.25);
        assert!(euler_from_quaternion(&[0], &x, &mut out) < 1e-12);
        assert!((out[0] + 1.25).abs() < 1e-12);
    }
}
