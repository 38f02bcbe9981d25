//! `atan2` without libm, for the filter's output: every α change turns
//! each joint of every frame into three Euler angles, and libm's `atan2`
//! was half of that time (1,000 frames × 22 joints × 3 calls).
//!
//! Method (Cephes-style): reduce to `r = min/max ∈ [0, 1]` of the absolute
//! values, then, above `tan(π/12)`, to `t = (√3 r − 1)/(√3 + r)` with
//! `atan r = π/6 + atan t`, so `|t| ≤ tan(π/12) ≈ 0.268`; there the Taylor
//! series `t − t³/3 + … − t²³/23` leaves out `t²⁵/25 < 3e-16`. Rounding
//! (two divisions, the reduction, Horner) adds a few ulp of π: the result
//! is within 4e-15 rad of libm's (tested over all four quadrants, both
//! branches, near the axes and diagonals; the requirement is 1e-9).
//! Quadrants and signed zeros follow IEEE `atan2` (`atan2(−0, −1) = −π`);
//! non-finite inputs and `(±0, ±0)` go to libm.

use crate::motion::math::Libm;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};

/// `tan(π/12) = 2 − √3`.
pub(crate) const TAN_PI_12: f64 = 0.267_949_192_431_122_7;
pub(crate) const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// `atan t` for `|t| ≤ tan(π/12)`: the Taylor series to `t²³`.
#[inline(always)]
pub(crate) fn atan_small(t: f64) -> f64 {
    let z = t * t;
    let mut p = 1.0 / 23.0;
    p = p * z - 1.0 / 21.0;
    p = p * z + 1.0 / 19.0;
    p = p * z - 1.0 / 17.0;
    p = p * z + 1.0 / 15.0;
    p = p * z - 1.0 / 13.0;
    p = p * z + 1.0 / 11.0;
    p = p * z - 1.0 / 9.0;
    p = p * z + 1.0 / 7.0;
    p = p * z - 1.0 / 5.0;
    p = p * z + 1.0 / 3.0;
    t - t * z * p
}

/// `atan r` for `r ∈ [0, 1]`.
#[inline]
fn atan_unit(r: f64) -> f64 {
    if r > TAN_PI_12 {
        FRAC_PI_6 + atan_small((SQRT_3 * r - 1.0) / (SQRT_3 + r))
    } else {
        atan_small(r)
    }
}

/// The angle of `(x, y)` in `[−π, π]`, as `y.atan2_libm(x)`, within 4e-15 rad.
#[inline]
pub fn atan2_rad(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    if !(ay.is_finite() && ax.is_finite()) || (ay == 0.0 && ax == 0.0) {
        return y.atan2_libm(x);
    }
    let first_octant = if ay <= ax {
        atan_unit(ay / ax)
    } else {
        FRAC_PI_2 - atan_unit(ax / ay)
    };
    let upper = if x.is_sign_negative() {
        PI - first_octant
    } else {
        first_octant
    };
    if y.is_sign_negative() {
        -upper
    } else {
        upper
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::rng::symmetric_draws as lcg;

    fn assert_close(y: f64, x: f64) {
        let (ours, libm) = (atan2_rad(y, x), y.atan2_libm(x));
        assert!(
            (ours - libm).abs() <= 4e-15,
            "atan2({y:e}, {x:e}): {ours} vs libm {libm} (gap {:e})",
            (ours - libm).abs()
        );
    }

    #[test]
    fn agrees_with_libm_within_4e_15_rad_on_random_points_in_every_quadrant() {
        let mut r = lcg(0x7a11);
        for _ in 0..200_000 {
            // Magnitudes over 12 decades, so ratios reach both branch ends.
            let y = r() * 10f64.powf_libm(6.0 * r());
            let x = r() * 10f64.powf_libm(6.0 * r());
            assert_close(y, x);
        }
    }

    #[test]
    fn agrees_with_libm_at_axes_diagonals_and_the_reduction_threshold() {
        let tiny = 1e-300;
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (-0.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (1.0, -0.0),
            (1.0, 1.0),
            (-1.0, -1.0),
            (1.0, -1.0),
            (tiny, 1.0),
            (1.0, tiny),
            (-tiny, -1.0),
            (TAN_PI_12, 1.0),
            (TAN_PI_12 * (1.0 + 1e-15), 1.0),
            (1.0, TAN_PI_12),
            (1.0 / SQRT_3, 1.0),
            (1.0, 1.0 + 1e-15),
            (3.0, 4.0),
        ] {
            assert_close(y, x);
        }
        // atan2(-0, -1) = -π exactly, as libm: the sign picks the branch.
        assert_eq!(atan2_rad(-0.0, -1.0), -PI);
        assert_eq!(atan2_rad(0.0, -1.0), PI);
    }

    #[test]
    fn non_finite_and_zero_inputs_are_libm_s() {
        for (y, x) in [
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (f64::INFINITY, 1.0),
            (1.0, f64::NEG_INFINITY),
            (0.0, 0.0),
            (-0.0, -0.0),
        ] {
            let (ours, libm) = (atan2_rad(y, x), y.atan2_libm(x));
            assert!(
                ours.to_bits() == libm.to_bits() || (ours.is_nan() && libm.is_nan()),
                "atan2({y}, {x}): {ours} vs {libm}"
            );
        }
    }
}
