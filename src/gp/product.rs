//! Dense `A · B` for the batched predictive means (`gp::batch`), where
//! wasm needs its own kernel: `matrixmultiply` has only a portable one
//! there, which left the filter's `prepare` ~3.5× slower in the browser than
//! natively. This one is a 4 × 4 register tile (four rows of `A` as one
//! [`Lane`], four columns of `B`) over the whole inner dimension, written in
//! `gp::lanes`'s lane operations: two simd128 registers per lane in wasm,
//! plain arrays in the native tests (the same sums in the same order).
//!
//! Natively [`product`] is nalgebra's (`matrixmultiply`'s AVX-512 / FMA
//! kernels, several times this tile's peak without FMA); the two agree to
//! rounding (tested), which is all `prepare` needs (its output is checked
//! against the pose route within 1e-9).

#[cfg(test)]
use super::lanes::isa::Portable;
use super::lanes::isa::Simd;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
use super::lanes::isa::Wasm;
use super::lanes::Lane;

/// `out = A · B`, all column-major: `a` is `rows × depth` with `rows` a
/// multiple of four (pad with zero rows), `b` is `depth × cols`, `out`
/// (resized) `rows × cols`.
pub(crate) fn product(
    a: &[f64],
    rows: usize,
    b: &[f64],
    depth: usize,
    cols: usize,
    out: &mut Vec<f64>,
) {
    assert!(
        rows % 4 == 0 && a.len() == rows * depth && b.len() == depth * cols,
        "product: shapes"
    );
    out.clear();
    out.resize(rows * cols, 0.0);
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    product_with::<Wasm>(a, rows, b, depth, cols, out);
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    {
        use nalgebra::{DMatrixView, DMatrixViewMut};
        let (a, b) = (
            DMatrixView::from_slice(a, rows, depth),
            DMatrixView::from_slice(b, depth, cols),
        );
        DMatrixViewMut::from_slice(out, rows, cols).gemm(1.0, &a, &b, 0.0);
    }
}

#[inline(always)]
fn lane_at(v: &[f64], at: usize) -> &Lane {
    v[at..at + 4].try_into().expect("four values")
}

#[inline(always)]
fn lane_at_mut(v: &mut [f64], at: usize) -> &mut Lane {
    (&mut v[at..at + 4]).try_into().expect("four values")
}

/// Every output value is `Σ_l a_rl b_lc` summed from +0.0 in `l` order.
#[cfg_attr(
    not(any(test, all(target_arch = "wasm32", target_feature = "simd128"))),
    allow(dead_code)
)]
#[inline(always)]
fn product_with<S: Simd>(
    a: &[f64],
    rows: usize,
    b: &[f64],
    depth: usize,
    cols: usize,
    out: &mut [f64],
) {
    if rows == 0 {
        return;
    }
    let full = cols / 4 * 4;
    for c0 in (0..full).step_by(4) {
        let bc: [&[f64]; 4] = std::array::from_fn(|c| &b[(c0 + c) * depth..(c0 + c + 1) * depth]);
        for r0 in (0..rows).step_by(4) {
            let mut acc = [S::splat(0.0); 4];
            for (l, a_col) in a.chunks_exact(rows).enumerate() {
                let av = S::load(lane_at(a_col, r0));
                for c in 0..4 {
                    acc[c] = S::add(acc[c], S::mul(av, S::splat(bc[c][l])));
                }
            }
            for (c, v) in acc.into_iter().enumerate() {
                S::store(lane_at_mut(out, (c0 + c) * rows + r0), v);
            }
        }
    }
    for c in full..cols {
        let bc = &b[c * depth..(c + 1) * depth];
        for r0 in (0..rows).step_by(4) {
            let mut acc = S::splat(0.0);
            for (l, &bl) in bc.iter().enumerate() {
                acc = S::add(
                    acc,
                    S::mul(S::load(lane_at(a, l * rows + r0)), S::splat(bl)),
                );
            }
            S::store(lane_at_mut(out, c * rows + r0), acc);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::rng::symmetric_draws as lcg;
    use nalgebra::DMatrix;

    /// The tile equals nalgebra's product to rounding (1e-13 relative to
    /// Σ|a||b|) for shapes with and without column tails; [`product`]
    /// (nalgebra natively) does too.
    #[test]
    fn tile_and_product_match_nalgebra_to_rounding() {
        let mut r = lcg(5);
        for (rows, depth, cols) in [(4, 1, 1), (8, 7, 9), (12, 63, 66), (64, 5, 4)] {
            let a = DMatrix::from_fn(rows, depth, |_, _| r() - 0.5);
            let b = DMatrix::from_fn(depth, cols, |_, _| r() - 0.5);
            let expect = &a * &b;
            let bound = a.abs() * b.abs();
            let mut out = Vec::new();
            product(a.as_slice(), rows, b.as_slice(), depth, cols, &mut out);
            let mut tile = vec![0.0; rows * cols];
            product_with::<Portable>(a.as_slice(), rows, b.as_slice(), depth, cols, &mut tile);
            for (i, want) in expect.iter().enumerate() {
                for (what, got) in [("product", out[i]), ("tile", tile[i])] {
                    assert!(
                        (got - want).abs() <= 1e-13 * bound.as_slice()[i],
                        "{what} {rows}x{depth}x{cols} at {i}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
