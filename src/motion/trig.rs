//! `sin` and `cos` without libm, for the filter's output: every α change
//! turns each filtered joint of every frame from an exp-map vector into a
//! quaternion (`cos(t/2)`, `sin(t/2)/t`), and libm's `sincos` was a fifth
//! of that time natively (a call per joint and frame) and is a software
//! routine in wasm. `atan2` is here too ([`atan2_rad`], `trig/atan2.rs`;
//! `rotation` re-exports it for its Euler code).
//!
//! Method: Cody-Waite reduction by `π/2`, `x = k π/2 + r`, `|r| ≤ π/4`
//! (plus rounding), with `π/2` split in three: `PIO2_HI` keeps the top 21
//! bits of `fl(π/2)` (so `k · PIO2_HI` is exact for `|k| < 2^32`),
//! `PIO2_MID = fl(π/2) − PIO2_HI` the next 32 (exact for `|k| < 2^21`),
//! and `PIO2_LO = π/2 − fl(π/2)`. With `x − k·PIO2_HI` exact (Sterbenz), `r`
//! is off by a few ulp of `π/4` plus `|k| · 2^-53 · PIO2_LO`. Below
//! [`REDUCTION_LIMIT`] that is under 1e-16 rad; past it (never in poses:
//! exp-map angles are a few turns at most) or for non-finite input, libm.
//! Then Taylor series on `|r| ≤ π/4`: `sin` to `r¹⁷/17!` (the first term
//! left out, `r¹⁹/19!`, is below 1e-19) and `cos` to `r¹⁸/18!` (below
//! 4e-21); Horner's rounding adds a few ulp. Result within 1e-15 of libm's
//! (tested on random points over the reduced range and out to the limit,
//! near every multiple of `π/4`; the requirement is 1e-12).

use crate::motion::math::Libm;
use crate::motion::simd::avx2_dispatch;
pub(crate) mod atan2;
pub use atan2::atan2_rad;

use std::f64::consts::{FRAC_2_PI, FRAC_PI_2};

/// `fl(π/2)` with its low 32 mantissa bits cleared.
const PIO2_HI: f64 = f64::from_bits(FRAC_PI_2.to_bits() & 0xffff_ffff_0000_0000);
/// The rest of `fl(π/2)`, exact in f64 (same exponent, fewer bits).
const PIO2_MID: f64 = FRAC_PI_2 - PIO2_HI;
/// `π/2 − fl(π/2)`, half of the well-known `π − fl(π) = 1.2246467991473532e-16`.
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;

/// `|x|` past which the reduction goes to libm (`k` stays below `2^20`).
pub const REDUCTION_LIMIT: f64 = 1.0e6;

/// `sin r` for `|r| ≤ π/4` (a little more is harmless): Taylor to `r¹⁷`.
#[inline(always)]
fn sin_reduced(r: f64) -> f64 {
    let z = r * r;
    let mut p = 1.0 / 355_687_428_096_000.0;
    p = p * z - 1.0 / 1_307_674_368_000.0;
    p = p * z + 1.0 / 6_227_020_800.0;
    p = p * z - 1.0 / 39_916_800.0;
    p = p * z + 1.0 / 362_880.0;
    p = p * z - 1.0 / 5_040.0;
    p = p * z + 1.0 / 120.0;
    p = p * z - 1.0 / 6.0;
    r + r * z * p
}

/// `cos r` for `|r| ≤ π/4`: Taylor to `r¹⁸`.
#[inline(always)]
fn cos_reduced(r: f64) -> f64 {
    let z = r * r;
    let mut p = -1.0 / 6_402_373_705_728_000.0;
    p = p * z + 1.0 / 20_922_789_888_000.0;
    p = p * z - 1.0 / 87_178_291_200.0;
    p = p * z + 1.0 / 479_001_600.0;
    p = p * z - 1.0 / 3_628_800.0;
    p = p * z + 1.0 / 40_320.0;
    p = p * z - 1.0 / 720.0;
    p = p * z + 1.0 / 24.0;
    // 1 − z/2 + z² p: the largest term last, so the small ones round first.
    1.0 - 0.5 * z + z * z * p
}

/// `(sin x, cos x)`, as `x.sin_cos_libm()`, within 1e-15 of libm's.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Huge and non-finite arguments (NaN, ±inf) go to libm.
    if x.abs() >= REDUCTION_LIMIT || x.is_nan() {
        return x.sin_cos_libm();
    }
    sin_cos_reduced(x)
}

/// `sin_cos` below the limit, branch-free: `k = x · 2/π` rounded by the
/// `1.5 · 2^52` shifter (`round` is a libm call below SSE4.1; ties go to
/// even, and either neighbour gives `|r| ≤ π/4`), whose low mantissa bits
/// are `k` in two's complement: `k mod 4` picks the quadrant.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let shifted = (x * FRAC_2_PI).clamp(-1e15, 1e15) + SHIFTER;
    let k = shifted - SHIFTER;
    let quadrant = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
    let r = ((x - k * PIO2_HI) - k * PIO2_MID) - k * PIO2_LO;
    let (s, c) = (sin_reduced(r), cos_reduced(r));
    // Quadrants 0..3: (s, c), (c, −s), (−s, −c), (−c, s).
    let (a, b) = if quadrant & 1 != 0 { (c, s) } else { (s, c) };
    let sin = if quadrant & 2 != 0 { -a } else { a };
    let cos = if quadrant.wrapping_add(1) & 2 != 0 {
        -b
    } else {
        b
    };
    (sin, cos)
}

avx2_dispatch! {
    /// [`sin_cos`] over slices (`sines[i], cosines[i]` of `xs[i]`; the
    /// shortest length wins), written without branches so the loop
    /// vectorises (SSE2 or AVX2 natively, wasm simd128): the same operations
    /// as `sin_cos`, so the same bits, with huge and non-finite arguments fixed
    /// up by libm after.
    ///
    /// Under AVX2, four lanes per operation.
    pub fn sin_cos_slice(xs: &[f64], sines: &mut [f64], cosines: &mut [f64]) {
        for ((&x, s_out), c_out) in xs.iter().zip(sines.iter_mut()).zip(cosines.iter_mut()) {
            (*s_out, *c_out) = sin_cos_reduced(x);
        }
        for ((&x, s_out), c_out) in xs.iter().zip(sines.iter_mut()).zip(cosines.iter_mut()) {
            if x.abs() >= REDUCTION_LIMIT || x.is_nan() {
                (*s_out, *c_out) = x.sin_cos_libm();
            }
        }
    }
}

avx2_dispatch! {
    /// [`atan2_rad`] over slices (`angles[i] = atan2(ys[i], xs[i])`; the
    /// shortest length wins), every branch computed and selected so the loop
    /// vectorises (AVX2 natively when the CPU has it, as [`sin_cos_slice`]):
    /// the same operations as `atan2_rad`, so the same bits, with `(±0, ±0)`
    /// and non-finite inputs fixed up by libm after.
    pub fn atan2_slice(ys: &[f64], xs: &[f64], angles: &mut [f64]) {
        use crate::motion::trig::atan2::{atan_small, SQRT_3, TAN_PI_12};
        use std::f64::consts::{FRAC_PI_6, PI};
        for ((&y, &x), out) in ys.iter().zip(xs).zip(angles.iter_mut()) {
            let (ay, ax) = (y.abs(), x.abs());
            let swap = ay > ax;
            let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
            let r = num / den;
            let far = r > TAN_PI_12;
            let reduced = (SQRT_3 * r - 1.0) / (SQRT_3 + r);
            let unit = if far {
                FRAC_PI_6 + atan_small(reduced)
            } else {
                atan_small(r)
            };
            let first_octant = if swap { FRAC_PI_2 - unit } else { unit };
            let upper = if x.is_sign_negative() {
                PI - first_octant
            } else {
                first_octant
            };
            *out = if y.is_sign_negative() { -upper } else { upper };
        }
        for ((&y, &x), out) in ys.iter().zip(xs).zip(angles.iter_mut()) {
            let (ay, ax) = (y.abs(), x.abs());
            if !(ay.is_finite() && ax.is_finite()) || (ay == 0.0 && ax == 0.0) {
                *out = y.atan2_libm(x);
            }
        }
    }
}

/// `sin x`, within 1e-15 of libm's.
#[inline]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// `cos x`, within 1e-15 of libm's.
#[inline]
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::rng::symmetric_draws as lcg;
    use std::f64::consts::{FRAC_PI_4, PI};

    const TOLERANCE: f64 = 1e-15;

    fn assert_close(x: f64) {
        let (s, c) = sin_cos(x);
        let (ls, lc) = x.sin_cos_libm();
        assert!(
            (s - ls).abs() <= TOLERANCE && (c - lc).abs() <= TOLERANCE,
            "sin_cos({x:e}): ({s}, {c}) vs libm ({ls}, {lc}), gaps {:e} {:e}",
            (s - ls).abs(),
            (c - lc).abs()
        );
        assert_eq!((sin(x), cos(x)), (s, c));
    }

    #[test]
    fn agrees_with_libm_within_1e_15_on_random_points_over_the_pose_range() {
        // Half-angles of exp-map vectors: a few turns either way.
        let mut r = lcg(0x51c0);
        for _ in 0..200_000 {
            assert_close(8.0 * PI * r());
        }
    }

    #[test]
    fn agrees_with_libm_out_to_the_reduction_limit_and_for_tiny_arguments() {
        let mut r = lcg(0xc05);
        for _ in 0..100_000 {
            // Magnitudes over 12 decades up to the limit.
            assert_close(r() * REDUCTION_LIMIT * 10f64.powf_libm(-12.0 * r().abs()));
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            -1e-300,
            1e-8,
            1e-4,
            REDUCTION_LIMIT * 0.999,
        ] {
            assert_close(x);
        }
    }

    #[test]
    fn agrees_with_libm_next_to_every_multiple_of_a_quarter_turn() {
        // Quadrant boundaries (odd multiples of π/4) and zeros of sin/cos.
        for m in -64..=64 {
            let centre = m as f64 * FRAC_PI_4;
            for step in -3i64..=3 {
                let mut x = centre;
                for _ in 0..step.unsigned_abs() {
                    x = if step > 0 { x.next_up() } else { x.next_down() };
                }
                assert_close(x);
                assert_close(centre + step as f64 * 1e-9);
            }
        }
    }

    #[test]
    fn slice_forms_give_the_scalar_forms_bits() {
        let mut r = lcg(0x511ce);
        let mut xs: Vec<f64> = (0..5_000).map(|_| 8.0 * PI * r()).collect();
        xs.extend([
            0.0,
            -0.0,
            1e-300,
            FRAC_PI_4,
            -FRAC_PI_4,
            3e7,
            f64::NAN,
            f64::INFINITY,
        ]);
        let (mut s, mut c) = (vec![0.0; xs.len()], vec![0.0; xs.len()]);
        sin_cos_slice(&xs, &mut s, &mut c);
        for (i, &x) in xs.iter().enumerate() {
            let (es, ec) = sin_cos(x);
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(
                same(s[i], es) && same(c[i], ec),
                "{x}: ({}, {}) vs ({es}, {ec})",
                s[i],
                c[i]
            );
        }
        // Near ties (x · 2/π halfway between integers) either k serves.
        for m in -40..40 {
            assert_close((m as f64 + 0.5) * FRAC_PI_2);
        }
        let mut ys: Vec<f64> = (0..5_000)
            .map(|_| r() * 10f64.powf_libm(3.0 * r()))
            .collect();
        let mut xs: Vec<f64> = (0..5_000)
            .map(|_| r() * 10f64.powf_libm(3.0 * r()))
            .collect();
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, -1.0),
            (0.0, -1.0),
            (1.0, 0.0),
            (f64::NAN, 1.0),
            (1.0, f64::INFINITY),
            (-1.0, -1.0),
        ] {
            ys.push(y);
            xs.push(x);
        }
        let mut angles = vec![0.0; ys.len()];
        atan2_slice(&ys, &xs, &mut angles);
        for ((&y, &x), &a) in ys.iter().zip(&xs).zip(&angles) {
            let e = atan2_rad(y, x);
            assert!(
                a.to_bits() == e.to_bits() || (a.is_nan() && e.is_nan()),
                "atan2({y}, {x}): {a} vs {e}"
            );
        }
    }

    #[test]
    fn non_finite_and_huge_inputs_are_libm_s() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -3e7] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos_libm();
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(
                same(s, ls) && same(c, lc),
                "{x}: ({s}, {c}) vs ({ls}, {lc})"
            );
        }
    }
}
