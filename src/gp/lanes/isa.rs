//! The vector operations `gp::lanes` is written in: one [`Lane`] (four
//! f64s, one per GP) per value, as AVX registers natively (runtime
//! detected), two simd128 registers in wasm, or plain arrays elsewhere.
//!
//! Why explicit: written as `for k in 0..LANES` loops, LLVM vectorised the
//! Cholesky's short column updates across consecutive lanes behind an alias
//! check and ran the columns under twenty entries (most of a 31-point
//! factor) in scalar code. Spelled as whole-lane operations every update is
//! one vector operation whatever the length.
//!
//! Bit-identical across the three: every operation is a lane-wise IEEE
//! add, subtract, multiply, divide or square root (correctly rounded, no
//! fused multiply-add), so each lane gets exactly the scalar path's bits.

use super::{Lane, LANES};

/// One lane-wise operation set. Implementations are zero-sized; the
/// kernels are generic over it and inlined into a function compiled for
/// the instruction set (the `avx2:` arm of `fit` and `gradient`, see
/// `crate::motion::simd`), so each operation is one instruction.
pub(crate) trait Simd {
    type V: Copy;
    fn splat(x: f64) -> Self::V;
    fn load(l: &Lane) -> Self::V;
    fn store(l: &mut Lane, v: Self::V);
    fn add(a: Self::V, b: Self::V) -> Self::V;
    fn sub(a: Self::V, b: Self::V) -> Self::V;
    fn mul(a: Self::V, b: Self::V) -> Self::V;
    fn div(a: Self::V, b: Self::V) -> Self::V;
    fn sqrt(a: Self::V) -> Self::V;
}

/// Plain arrays: the fallback, and what LLVM vectorises as it can (in the
/// simd128 wasm build only the tests use it).
#[cfg_attr(
    all(target_arch = "wasm32", target_feature = "simd128"),
    allow(dead_code)
)]
pub(crate) struct Portable;

impl Simd for Portable {
    type V = Lane;
    #[inline(always)]
    fn splat(x: f64) -> Lane {
        [x; LANES]
    }
    #[inline(always)]
    fn load(l: &Lane) -> Lane {
        *l
    }
    #[inline(always)]
    fn store(l: &mut Lane, v: Lane) {
        *l = v;
    }
    #[inline(always)]
    fn add(a: Lane, b: Lane) -> Lane {
        std::array::from_fn(|k| a[k] + b[k])
    }
    #[inline(always)]
    fn sub(a: Lane, b: Lane) -> Lane {
        std::array::from_fn(|k| a[k] - b[k])
    }
    #[inline(always)]
    fn mul(a: Lane, b: Lane) -> Lane {
        std::array::from_fn(|k| a[k] * b[k])
    }
    #[inline(always)]
    fn div(a: Lane, b: Lane) -> Lane {
        std::array::from_fn(|k| a[k] / b[k])
    }
    #[inline(always)]
    fn sqrt(a: Lane) -> Lane {
        std::array::from_fn(|k| a[k].sqrt())
    }
}

/// One 256-bit AVX register per lane. Only instantiated inside functions
/// compiled with `target_feature(enable = "avx2")` that run after
/// `is_x86_feature_detected!("avx2")`; these helpers are always inlined
/// there, so the intrinsics meet a caller with the feature. Private to
/// `lanes`: code elsewhere cannot name it and so cannot run AVX2
/// instructions without the detection.
#[cfg(target_arch = "x86_64")]
pub(in crate::gp::lanes) struct Avx;

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Avx, Lane, Simd};
    use std::arch::x86_64::*;

    // SAFETY (every block below): `Avx` is used only on CPUs with AVX2
    // (see the type's note); loads and stores are unaligned ones of a
    // whole `[f64; 4]`.
    impl Simd for Avx {
        type V = __m256d;
        #[inline(always)]
        fn splat(x: f64) -> __m256d {
            unsafe { _mm256_set1_pd(x) }
        }
        #[inline(always)]
        fn load(l: &Lane) -> __m256d {
            unsafe { _mm256_loadu_pd(l.as_ptr()) }
        }
        #[inline(always)]
        fn store(l: &mut Lane, v: __m256d) {
            unsafe { _mm256_storeu_pd(l.as_mut_ptr(), v) }
        }
        #[inline(always)]
        fn add(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_add_pd(a, b) }
        }
        #[inline(always)]
        fn sub(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_sub_pd(a, b) }
        }
        #[inline(always)]
        fn mul(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_mul_pd(a, b) }
        }
        #[inline(always)]
        fn div(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_div_pd(a, b) }
        }
        #[inline(always)]
        fn sqrt(a: __m256d) -> __m256d {
            unsafe { _mm256_sqrt_pd(a) }
        }
    }
}

/// Two simd128 registers per lane (the wasm build enables simd128).
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
pub(crate) struct Wasm;

#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod wasm {
    use super::{Lane, Simd, Wasm};
    use std::arch::wasm32::*;

    impl Simd for Wasm {
        type V = [v128; 2];
        #[inline(always)]
        fn splat(x: f64) -> [v128; 2] {
            [f64x2_splat(x); 2]
        }
        #[inline(always)]
        fn load(l: &Lane) -> [v128; 2] {
            // SAFETY: two unaligned 16-byte loads inside the 32-byte lane.
            let p = l.as_ptr() as *const v128;
            unsafe { [v128_load(p), v128_load(p.add(1))] }
        }
        #[inline(always)]
        fn store(l: &mut Lane, v: [v128; 2]) {
            // SAFETY: two unaligned 16-byte stores inside the 32-byte lane.
            let p = l.as_mut_ptr() as *mut v128;
            unsafe {
                v128_store(p, v[0]);
                v128_store(p.add(1), v[1]);
            }
        }
        #[inline(always)]
        fn add(a: [v128; 2], b: [v128; 2]) -> [v128; 2] {
            [f64x2_add(a[0], b[0]), f64x2_add(a[1], b[1])]
        }
        #[inline(always)]
        fn sub(a: [v128; 2], b: [v128; 2]) -> [v128; 2] {
            [f64x2_sub(a[0], b[0]), f64x2_sub(a[1], b[1])]
        }
        #[inline(always)]
        fn mul(a: [v128; 2], b: [v128; 2]) -> [v128; 2] {
            [f64x2_mul(a[0], b[0]), f64x2_mul(a[1], b[1])]
        }
        #[inline(always)]
        fn div(a: [v128; 2], b: [v128; 2]) -> [v128; 2] {
            [f64x2_div(a[0], b[0]), f64x2_div(a[1], b[1])]
        }
        #[inline(always)]
        fn sqrt(a: [v128; 2]) -> [v128; 2] {
            [f64x2_sqrt(a[0]), f64x2_sqrt(a[1])]
        }
    }
}

/// The operation set this build uses where no runtime choice is made.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
pub(crate) type Native = Wasm;
#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
pub(crate) type Native = Portable;
