//! The one way the crate runs a hot loop compiled for AVX2: natively on
//! x86-64 when the CPU has it (checked at run time), else the portable
//! code (SSE2 natively, simd128 on wasm). Part of the lowest layer: it
//! uses nothing of the crate.
//!
//! Every AVX2 path is plain AVX2, no FMA: each lane still rounds every
//! multiply and add on its own, so both paths give the same bits, and a
//! filter trained on a machine without AVX2 (or in wasm) is the same
//! bytes.

/// Defines `fn NAME(ARGS) -> RET` that runs inside a
/// `#[target_feature(enable = "avx2")]` function when the CPU supports
/// AVX2, and as portable code otherwise (always on other targets).
///
/// Most loops are the same source on both paths (the compiler vectorises
/// them wider under AVX2): write the body once and it is compiled twice.
///
/// ```text
/// avx2_dispatch! {
///     /// Docs of the function.
///     pub(crate) fn solve(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
///         let n = l.nrows();
///         …
///     }
/// }
/// ```
///
/// Where the two paths call different code (explicit lanes per ISA), name
/// both expressions; each sees the arguments by name:
///
/// ```text
/// avx2_dispatch! {
///     pub(crate) fn fit(inputs: &[f64], out: &mut [f64]) {
///         portable: fit_lanes::<isa::Native>(inputs, out),
///         avx2: fit_lanes::<isa::Avx>(inputs, out),
///     }
/// }
/// ```
macro_rules! avx2_dispatch {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? {
            portable: $portable:expr,
            avx2: $avx2:expr $(,)?
        }
    ) => {
        $(#[$attr])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn compiled_for_avx2($($arg: $ty),*) $(-> $ret)? {
                    $avx2
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2, checked just above.
                    return unsafe { compiled_for_avx2($($arg),*) };
                }
            }
            $portable
        }
    };
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block
    ) => {
        $(#[$attr])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            // Inlined into both callers below, so the AVX2 copy is its own
            // code, not a call back into SSE2 code.
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn compiled_for_avx2($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2, checked just above.
                    return unsafe { compiled_for_avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

pub(crate) use avx2_dispatch;
