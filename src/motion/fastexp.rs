//! A libm-free `exp` that vectorises, for kernel matrices (GP covariances,
//! the MGPM's circle kernel, batched GP means).
//!
//! Why: `f64::exp` is a call per value. Natively that call is glibc's
//! (fast, but it keeps the surrounding loop scalar); in wasm it is Rust's
//! software libm port, several times slower again, and the kernel loops
//! call it N² times per objective. Written as straight-line arithmetic it
//! inlines, and a loop over a slice becomes SIMD (SSE2/AVX natively,
//! simd128 in the browser build).
//!
//! Method: `x = k ln 2 + r`, `|r| ≤ ln 2 / 2`, with `k` rounded by the
//! 1.5·2^52 shifter, `ln 2` split in two (Cody-Waite) so `r` is exact to
//! rounding (the high part ends in 21 zero bits, so `k · LN2_HI` is exact),
//! `exp(r)` by its Taylor series to `r^13/13!` (truncation below 2e-17
//! relative), and `2^k` built in the exponent bits. Within 4 ulp of
//! `f64::exp` on [−708, 709] (tested over the whole range and densely over
//! [−50, 1], where kernel arguments live); below −708 it returns 0
//! (subnormal results are flushed: a kernel value there is far below the
//! bias or noise it is added to), above 709 +inf, and NaN stays NaN.

/// `e^x` within 4 ulp (see the module notes for the edges).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    const LOG2_E: f64 = std::f64::consts::LOG2_E;
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const SHIFTER: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    let clamped = x.clamp(-708.0, 709.0);
    let shifted = clamped * LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    let r = (clamped - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 6_227_020_800.0;
    for c in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + c;
    }
    // The shifter's low mantissa bits hold k (two's complement).
    let k_bits = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
    let scale = f64::from_bits(k_bits.wrapping_add(1023) << 52);
    let y = p * scale;
    if x < -708.0 {
        0.0
    } else if x > 709.0 {
        f64::INFINITY
    } else {
        y
    }
}

/// Replaces every value by its [`exp`]; one loop the compiler vectorises.
pub fn exp_in_place(values: &mut [f64]) {
    for v in values.iter_mut() {
        *v = exp(*v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulp_error(v: f64) -> f64 {
        let (got, want) = (exp(v), v.exp());
        (got - want).abs() / (want * f64::EPSILON)
    }

    #[test]
    fn exp_is_within_4_ulp_of_libm_over_the_whole_range() {
        let mut worst = 0.0f64;
        let mut x = -707.9;
        while x < 709.0 {
            for v in [x, x * 1e-3, x * 1e-9, -x * 1e-3] {
                worst = worst.max(ulp_error(v));
            }
            x += 0.0137;
        }
        assert!(worst <= 4.0, "worst {worst} ulp");
    }

    /// Kernel arguments: `ln_fpar − z/2` and `−γ(1 − cos Δφ)` lie in
    /// about [−50, 1]; 10^6 points there, plus the range-reduction seams
    /// at (k + ½) ln 2 where `r` is largest.
    #[test]
    fn exp_is_within_4_ulp_of_libm_densely_over_the_kernel_range() {
        let mut worst = 0.0f64;
        let count = 1_000_000;
        for i in 0..=count {
            let v = -50.0 + 51.0 * i as f64 / count as f64;
            worst = worst.max(ulp_error(v));
        }
        for k in -75..2 {
            let seam = (k as f64 + 0.5) * std::f64::consts::LN_2;
            for v in [seam.next_down(), seam, seam.next_up()] {
                worst = worst.max(ulp_error(v));
            }
        }
        assert!(worst <= 4.0, "worst {worst} ulp");
    }

    #[test]
    fn exp_edges_are_exact_near_flushed_or_infinite() {
        assert_eq!(exp(0.0), 1.0);
        assert!((exp(1.0) - std::f64::consts::E).abs() <= 4.0 * f64::EPSILON * std::f64::consts::E);
        assert_eq!(exp(-800.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
    }

    #[test]
    fn exp_in_place_matches_the_scalar_form() {
        let mut values: Vec<f64> = (0..37).map(|i| -3.0 + 0.17 * i as f64).collect();
        let want: Vec<f64> = values.iter().map(|&v| exp(v)).collect();
        exp_in_place(&mut values);
        assert_eq!(values, want);
    }
}
