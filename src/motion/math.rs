//! Transcendental functions that give the same bits natively and in wasm.
//!
//! `f64::sin` and its kin call the platform's math library: glibc natively,
//! the `libm` crate (a port of musl's) in wasm32. Both are accurate to an
//! ulp or so, but not to the same ulp, and training amplifies such last-bit
//! differences into different filter bytes: a recipe link retrained by the
//! page and by `stylefilter train --recipe` would then give two files.
//! The core therefore calls the `libm` crate on every target (these
//! methods, and nalgebra's `libm-force` feature for its own rotations).
//! `sqrt` and `powi` need nothing: IEEE `sqrt` is exactly rounded
//! everywhere, and `powi` is the same Rust routine on every target.

/// `x.sin_libm()` etc.: the `libm` crate's function of the same name.
pub trait Libm: Copy {
    fn sin_libm(self) -> Self;
    fn cos_libm(self) -> Self;
    fn sin_cos_libm(self) -> (Self, Self);
    fn atan2_libm(self, x: Self) -> Self;
    fn acos_libm(self) -> Self;
    fn exp_libm(self) -> Self;
    fn ln_libm(self) -> Self;
    fn ln_1p_libm(self) -> Self;
    fn powf_libm(self, e: Self) -> Self;
    fn hypot_libm(self, y: Self) -> Self;
}

impl Libm for f64 {
    #[inline]
    fn sin_libm(self) -> f64 {
        libm::sin(self)
    }
    #[inline]
    fn cos_libm(self) -> f64 {
        libm::cos(self)
    }
    #[inline]
    fn sin_cos_libm(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline]
    fn atan2_libm(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
    #[inline]
    fn acos_libm(self) -> f64 {
        libm::acos(self)
    }
    #[inline]
    fn exp_libm(self) -> f64 {
        libm::exp(self)
    }
    #[inline]
    fn ln_libm(self) -> f64 {
        libm::log(self)
    }
    #[inline]
    fn ln_1p_libm(self) -> f64 {
        libm::log1p(self)
    }
    #[inline]
    fn powf_libm(self, e: f64) -> f64 {
        libm::pow(self, e)
    }
    #[inline]
    fn hypot_libm(self, y: f64) -> f64 {
        libm::hypot(self, y)
    }
}

impl Libm for f32 {
    #[inline]
    fn sin_libm(self) -> f32 {
        libm::sinf(self)
    }
    #[inline]
    fn cos_libm(self) -> f32 {
        libm::cosf(self)
    }
    #[inline]
    fn sin_cos_libm(self) -> (f32, f32) {
        libm::sincosf(self)
    }
    #[inline]
    fn atan2_libm(self, x: f32) -> f32 {
        libm::atan2f(self, x)
    }
    #[inline]
    fn acos_libm(self) -> f32 {
        libm::acosf(self)
    }
    #[inline]
    fn exp_libm(self) -> f32 {
        libm::expf(self)
    }
    #[inline]
    fn ln_libm(self) -> f32 {
        libm::logf(self)
    }
    #[inline]
    fn ln_1p_libm(self) -> f32 {
        libm::log1pf(self)
    }
    #[inline]
    fn powf_libm(self, e: f32) -> f32 {
        libm::powf(self, e)
    }
    #[inline]
    fn hypot_libm(self, y: f32) -> f32 {
        libm::hypotf(self, y)
    }
}
