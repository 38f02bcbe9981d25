//! The wasm build's MGPM products (`ProductForm::Tiled`) and its forward
//! substitution L⁻¹ Ŷ: register tiles of four rows × four columns.
//!
//! Why tiles: the triangular loops (products.rs) stream every operand
//! through memory once per multiply-add pair: a forward substitution
//! loads and stores the four right-hand-side entries it updates for each
//! L entry, and a dot per entry ends in a horizontal sum and a scalar
//! tail (D = 63 is not a multiple of four). With simd128's two f64 per
//! register, wasm ran those loops at a fraction of what its registers
//! allow. Here a 4 × 4 block of the result lives in eight registers for
//! the whole sum: per step one load of four L (or U, B) entries and four
//! splatted scalars feed sixteen multiply-adds.
//!
//! Everything works on copies padded to a multiple of four rows (and
//! columns where they are summed over): a padded L is block diagonal
//! `[[L, 0], [0, I]]`, so its inverse is `[[L⁻¹, 0], [0, I]]`, padded
//! right-hand sides are zero and stay zero, and the N × N / N × D corners
//! are the unpadded results.
//!
//! Exactness: the forward substitution subtracts `x_k L_ik` in ascending
//! k exactly as the plain row-by-row loop does, so it gives the plain
//! loop's bits (tested) except where an unknown is exactly zero (the
//! plain right-hand-side solve skips those updates; subtracting `0 · l`
//! can only turn a −0 entry into +0). B = K⁻¹ Ŷ is formed as L⁻ᵀ (L⁻¹ Ŷ)
//! (a product with the explicit inverse, as the native `Gemm` form does
//! with K⁻¹) and the K⁻¹ and B Bᵀ entries are single running sums, so G
//! and B differ from the other forms by rounding only (tested within
//! 1e-12 of the largest entry).

use crate::gp::lanes::isa::Simd;
use crate::gp::lanes::Lane;
use nalgebra::DMatrix;
use std::ops::Range;

/// Rows (one `Simd::V`) and columns of a register tile.
const TILE: usize = 4;

/// The padded copies, kept between evaluations.
#[derive(Clone, Debug, Default)]
pub(crate) struct TileScratch {
    /// L padded to np × np (column-major), identity on the padded diagonal.
    lp: Vec<f64>,
    /// L⁻¹, np × np.
    inv: Vec<f64>,
    /// U = L⁻ᵀ, np × np (upper triangle; zero below).
    up: Vec<f64>,
    /// Right-hand sides / L⁻¹ Ŷ, np × dp.
    zp: Vec<f64>,
    /// B = U (L⁻¹ Ŷ), np × dp.
    bp: Vec<f64>,
}

fn padded(n: usize) -> usize {
    n.div_ceil(TILE) * TILE
}

fn zeroed(v: &mut Vec<f64>, len: usize) {
    v.clear();
    v.resize(len, 0.0);
}

/// Four entries from `offset` (inside the padded buffers by construction).
#[inline(always)]
fn lane_at(a: &[f64], offset: usize) -> &Lane {
    a[offset..offset + TILE]
        .try_into()
        .expect("a tile lies inside its padded buffer")
}

/// The lower triangle of `l` into `out` as the padded np × np factor.
fn pad_lower(l: &DMatrix<f64>, np: usize, out: &mut Vec<f64>) {
    let n = l.nrows();
    zeroed(out, np * np);
    let ls = l.as_slice();
    for j in 0..n {
        out[j * np + j..j * np + n].copy_from_slice(&ls[j * n + j..(j + 1) * n]);
    }
    for j in n..np {
        out[j * np + j] = 1.0;
    }
}

/// `m` (N × D) into `out` as np × dp, zero-padded.
fn pad_columns(m: &DMatrix<f64>, np: usize, dp: usize, out: &mut Vec<f64>) {
    let n = m.nrows();
    zeroed(out, np * dp);
    for (c, column) in m.as_slice().chunks_exact(n.max(1)).enumerate() {
        out[c * np..c * np + n].copy_from_slice(column);
    }
}

/// `acc[c] ∓= Σ_{k ∈ ks} a[k·np + i0 ..][..4] · x_c[k]` in ascending k
/// (subtracting when `SUB`): rows i0..i0+4 of column k of `a` times the
/// k-th entry of each of four columns.
#[inline(always)]
fn tile_by_columns<S: Simd, const SUB: bool>(
    a: &[f64],
    np: usize,
    i0: usize,
    xs: [&[f64]; TILE],
    ks: Range<usize>,
    acc: &mut [S::V; TILE],
) {
    let x0 = &xs[0][ks.clone()];
    let len = x0.len();
    let (x1, x2, x3) = (
        &xs[1][ks.start..][..len],
        &xs[2][ks.start..][..len],
        &xs[3][ks.start..][..len],
    );
    // Columns of `a` as whole chunks, and the tile's rows checked once,
    // so the loop has no bounds checks left.
    assert!(i0 + TILE <= np, "tile rows inside the padded matrix");
    let columns = a[ks.start * np..ks.end * np].chunks_exact(np);
    let xs = x0.iter().zip(x1).zip(x2).zip(x3);
    for (column, (((&a0, &a1), &a2), &a3)) in columns.zip(xs) {
        accumulate::<S, SUB>(acc, S::load(lane_at(column, i0)), &[a0, a1, a2, a3]);
    }
}

/// `acc[c] ∓= Σ_{k ∈ ks} a[k·np + i0 ..][..4] · a[k·np + j0 + c]` in
/// ascending k (subtracting when `SUB`): the 4 × 4 block (i0, j0) of
/// A Aᵀ over columns `ks` of A.
#[inline(always)]
fn tile_by_rows<S: Simd, const SUB: bool>(
    a: &[f64],
    np: usize,
    i0: usize,
    j0: usize,
    ks: Range<usize>,
    acc: &mut [S::V; TILE],
) {
    assert!(
        i0.max(j0) + TILE <= np,
        "tile rows inside the padded matrix"
    );
    for column in a[ks.start * np..ks.end * np].chunks_exact(np) {
        accumulate::<S, SUB>(acc, S::load(lane_at(column, i0)), lane_at(column, j0));
    }
}

/// `acc[c] ∓= v · x[c]` for the tile's four columns (subtracting when
/// `SUB`): the one step both tile loops repeat per k.
#[inline(always)]
fn accumulate<S: Simd, const SUB: bool>(acc: &mut [S::V; TILE], v: S::V, x: &Lane) {
    for c in 0..TILE {
        let p = S::mul(v, S::splat(x[c]));
        acc[c] = if SUB {
            S::sub(acc[c], p)
        } else {
            S::add(acc[c], p)
        };
    }
}

/// Factors the symmetric `m` (lower triangle read) in place as
/// `cholesky::factor_lower_in_place` does: L in the lower triangle, zeros
/// above, false when a pivot is not positive and finite (a non-finite
/// entry reaches its row's pivot). Left-looking by 4 × 4 blocks: each
/// block of L takes `− L_ik L_jk` for k left of its column block in one
/// register tile, then the updates from inside the block, so every entry
/// takes the plain loop's operations in its order (ascending k), except
/// that the plain loop skips a column whose multiplier is exactly 0,
/// which the tile's sum over earlier blocks does not (a signed-zero
/// difference at most).
// The block's entries are addressed as (column, row) pairs, as the plain
// loop's are; iterators over one index would hide that.
#[allow(clippy::needless_range_loop)]
pub(crate) fn factor_lower<S: Simd>(m: &mut DMatrix<f64>, s: &mut TileScratch) -> bool {
    let n = m.nrows();
    if n == 0 {
        return true;
    }
    let np = padded(n);
    pad_lower(m, np, &mut s.lp);
    let a = &mut s.lp;
    for j0 in (0..np).step_by(TILE) {
        let mut diag = [0.0; TILE];
        for i0 in (j0..np).step_by(TILE) {
            let mut acc: [S::V; TILE] =
                std::array::from_fn(|c| S::load(lane_at(a, (j0 + c) * np + i0)));
            tile_by_rows::<S, true>(a, np, i0, j0, 0..j0, &mut acc);
            let mut t = [[0.0; TILE]; TILE];
            for (t, v) in t.iter_mut().zip(acc) {
                S::store(t, v);
            }
            if i0 == j0 {
                // The diagonal block, column by column as the plain loop.
                for c in 0..TILE {
                    let pivot = t[c][c];
                    if !(pivot > 0.0 && pivot.is_finite()) {
                        return false;
                    }
                    let d = pivot.sqrt();
                    diag[c] = d;
                    t[c][c] = d;
                    for r in c + 1..TILE {
                        t[c][r] /= d;
                    }
                    for cc in c + 1..TILE {
                        let l_kj = t[c][cc];
                        if l_kj == 0.0 {
                            continue;
                        }
                        for r in cc..TILE {
                            t[cc][r] -= t[c][r] * l_kj;
                        }
                    }
                }
            } else {
                // Rows below: divide by the pivot, then the block's later
                // columns take this column's updates.
                for c in 0..TILE {
                    for r in 0..TILE {
                        t[c][r] /= diag[c];
                    }
                    for cc in c + 1..TILE {
                        let l_kj = a[(j0 + c) * np + j0 + cc];
                        if l_kj == 0.0 {
                            continue;
                        }
                        for r in 0..TILE {
                            t[cc][r] -= t[c][r] * l_kj;
                        }
                    }
                }
            }
            for (c, t) in t.iter().enumerate() {
                a[(j0 + c) * np + i0..(j0 + c) * np + i0 + TILE].copy_from_slice(t);
            }
        }
    }
    let ms = m.as_mut_slice();
    for j in 0..n {
        ms[j * n..j * n + j].fill(0.0);
        ms[j * n + j..(j + 1) * n].copy_from_slice(&a[j * np + j..j * np + n]);
    }
    true
}

/// Solves Lp X = X in place for every np-long column of `x` (a multiple
/// of four of them), Lp the padded factor. With `INVERSE` column block c0
/// is an identity block, zero above row c0, so its rows start there (as
/// the plain inverse starts column j at row j; the rows between stay +0).
#[inline(always)]
fn forward<S: Simd, const INVERSE: bool>(lp: &[f64], np: usize, x: &mut [f64]) {
    for (block, cols) in x.chunks_exact_mut(TILE * np).enumerate() {
        let r0 = if INVERSE { block * TILE } else { 0 };
        for i0 in (r0..np).step_by(TILE) {
            let mut acc = [S::splat(0.0); TILE];
            {
                let col = |c: usize| &cols[c * np..(c + 1) * np];
                let xs = [col(0), col(1), col(2), col(3)];
                for (a, x) in acc.iter_mut().zip(xs) {
                    *a = S::load(lane_at(x, i0));
                }
                tile_by_columns::<S, true>(lp, np, i0, xs, r0..i0, &mut acc);
            }
            // The diagonal block, row by row across the four columns
            // (one vector division per row): x_r = t_r / L_rr, then the
            // rows below take − x_r L_r'r, as the plain loop orders them.
            let mut by_col = [[0.0; TILE]; TILE];
            for (t, a) in by_col.iter_mut().zip(acc) {
                S::store(t, a);
            }
            let mut rows: [S::V; TILE] =
                std::array::from_fn(|r| S::load(&std::array::from_fn(|c| by_col[c][r])));
            for r in 0..TILE {
                let d = S::splat(lp[(i0 + r) * np + i0 + r]);
                rows[r] = S::div(rows[r], d);
                for rr in r + 1..TILE {
                    let l = S::splat(lp[(i0 + r) * np + i0 + rr]);
                    rows[rr] = S::sub(rows[rr], S::mul(rows[r], l));
                }
            }
            let mut by_row = [[0.0; TILE]; TILE];
            for (t, v) in by_row.iter_mut().zip(rows) {
                S::store(t, v);
            }
            for c in 0..TILE {
                for r in 0..TILE {
                    cols[c * np + i0 + r] = by_row[r][c];
                }
            }
        }
    }
}

/// Solves L X = `rhs` in place (L lower, N × N; `rhs` N × D).
pub(crate) fn solve_lower<S: Simd>(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>, s: &mut TileScratch) {
    let (n, d) = rhs.shape();
    if n == 0 || d == 0 {
        return;
    }
    let (np, dp) = (padded(n), padded(d));
    pad_lower(l, np, &mut s.lp);
    pad_columns(rhs, np, dp, &mut s.zp);
    forward::<S, false>(&s.lp, np, &mut s.zp);
    for (c, column) in rhs.as_mut_slice().chunks_exact_mut(n).enumerate() {
        column.copy_from_slice(&s.zp[c * np..c * np + n]);
    }
}

/// G's lower triangle (diagonal included) and B as
/// `products::g_and_b_into` defines them, from L and `l_inv_yhat`.
pub(crate) fn g_and_b<S: Simd>(
    l: &DMatrix<f64>,
    l_inv_yhat: &DMatrix<f64>,
    dims: f64,
    g: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
    s: &mut TileScratch,
) {
    let (n, d) = l_inv_yhat.shape();
    if n == 0 {
        return;
    }
    let (np, dp) = (padded(n), padded(d));
    pad_lower(l, np, &mut s.lp);
    zeroed(&mut s.inv, np * np);
    for j in 0..np {
        s.inv[j * np + j] = 1.0;
    }
    forward::<S, true>(&s.lp, np, &mut s.inv);
    // U = (L⁻¹)ᵀ: column k of U is row k of L⁻¹, so the sums below read
    // four consecutive rows of U per step.
    zeroed(&mut s.up, np * np);
    for k in 0..np {
        for i in 0..=k {
            s.up[k * np + i] = s.inv[i * np + k];
        }
    }
    pad_columns(l_inv_yhat, np, dp, &mut s.zp);
    // B = U (L⁻¹ Ŷ); U's rows i0.. are zero left of column i0.
    zeroed(&mut s.bp, np * dp);
    for (block, out) in s.bp.chunks_exact_mut(TILE * np).enumerate() {
        let z = &s.zp[block * TILE * np..(block + 1) * TILE * np];
        let col = |c: usize| &z[c * np..(c + 1) * np];
        let xs = [col(0), col(1), col(2), col(3)];
        for i0 in (0..np).step_by(TILE) {
            let mut acc = [S::splat(0.0); TILE];
            tile_by_columns::<S, false>(&s.up, np, i0, xs, i0..np, &mut acc);
            for (c, a) in acc.into_iter().enumerate() {
                let mut t = [0.0; TILE];
                S::store(&mut t, a);
                out[c * np + i0..c * np + i0 + TILE].copy_from_slice(&t);
            }
        }
    }
    super::ensure_shape(b, n, d);
    for (c, column) in b.as_mut_slice().chunks_exact_mut(n).enumerate() {
        column.copy_from_slice(&s.bp[c * np..c * np + n]);
    }
    // G = (D/2) U Uᵀ − ½ B Bᵀ, lower blocks (i0 ≥ j0). (U Uᵀ)_ij sums
    // over k ≥ i only: U is zero left of its diagonal.
    super::ensure_shape(g, n, n);
    let (half_dims, half) = (S::splat(0.5 * dims), S::splat(0.5));
    let gs = g.as_mut_slice();
    for j0 in (0..n).step_by(TILE) {
        for i0 in (j0..n).step_by(TILE) {
            let mut k_inv = [S::splat(0.0); TILE];
            tile_by_rows::<S, false>(&s.up, np, i0, j0, i0..np, &mut k_inv);
            let mut bb = [S::splat(0.0); TILE];
            tile_by_rows::<S, false>(&s.bp, np, i0, j0, 0..dp, &mut bb);
            for c in 0..TILE.min(n - j0) {
                let j = j0 + c;
                let mut t = [0.0; TILE];
                S::store(
                    &mut t,
                    S::sub(S::mul(half_dims, k_inv[c]), S::mul(half, bb[c])),
                );
                for (r, v) in t.iter().enumerate().take(n - i0) {
                    let i = i0 + r;
                    if i >= j {
                        gs[j * n + i] = *v;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{
        g_and_b_into, lower_inverse_into, solve_lower_in_place, ProductForm, ProductScratch,
    };
    use super::*;
    use crate::align::mgpm::model::factor_spd;
    use crate::gp::lanes::isa::Portable;
    use crate::motion::rng::SplitMix64;

    fn spd(n: usize, rng: &mut SplitMix64) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |_, _| rng.symmetric());
        &m * m.transpose() + DMatrix::identity(n, n) * n as f64
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The tiled forward substitution gives the plain loops' bits: for a
    /// right-hand side with no zero unknown (the one case where the plain
    /// solve skips updates) and for the inverse, at sizes that are and
    /// are not multiples of the tile.
    #[test]
    fn tiled_forward_substitution_gives_the_plain_loops_bits() {
        let mut rng = SplitMix64::new(41);
        for n in [1, 2, 3, 4, 5, 7, 8, 9, 17, 33] {
            let chol = factor_spd(&spd(n, &mut rng)).unwrap();
            for d in [1, 3, 4, 6] {
                let rhs = DMatrix::from_fn(n, d, |_, _| 0.5 + rng.symmetric());
                let mut plain = rhs.clone();
                solve_lower_in_place(chol.l(), &mut plain);
                let mut tiled = rhs.clone();
                let mut scratch = TileScratch::default();
                solve_lower::<Portable>(chol.l(), &mut tiled, &mut scratch);
                assert_eq!(
                    bits(tiled.as_slice()),
                    bits(plain.as_slice()),
                    "n {n}, d {d}"
                );
            }
            let mut plain = vec![0.0; n * n];
            lower_inverse_into(chol.l(), &mut plain);
            let np = padded(n);
            let mut lp = Vec::new();
            pad_lower(chol.l(), np, &mut lp);
            let mut inv = vec![0.0; np * np];
            for j in 0..np {
                inv[j * np + j] = 1.0;
            }
            forward::<Portable, true>(&lp, np, &mut inv);
            for j in 0..n {
                let got = &inv[j * np..j * np + n];
                assert_eq!(bits(got), bits(&plain[j * n..(j + 1) * n]), "inverse n {n}");
                assert!(inv[j * np + n..(j + 1) * np].iter().all(|v| *v == 0.0));
            }
        }
    }

    /// The tiled factor gives `cholesky::factor_lower_in_place`'s bits
    /// (zeros above the diagonal included), and both refuse a matrix that
    /// is not positive definite or has a non-finite entry.
    #[test]
    fn tiled_cholesky_gives_the_plain_factor_bits() {
        use crate::gp::cholesky::factor_lower_in_place;
        let mut rng = SplitMix64::new(47);
        let mut scratch = TileScratch::default();
        for n in [1, 2, 3, 4, 5, 7, 8, 9, 13, 33, 50] {
            let a = spd(n, &mut rng);
            let mut plain = a.clone();
            assert!(factor_lower_in_place(&mut plain));
            let mut tiled = a.clone();
            assert!(factor_lower::<Portable>(&mut tiled, &mut scratch));
            assert_eq!(bits(tiled.as_slice()), bits(plain.as_slice()), "n {n}");
            let mut indefinite = a.clone();
            indefinite[(n - 1, n - 1)] = -1.0;
            assert!(!factor_lower::<Portable>(&mut indefinite, &mut scratch));
            let mut bad = a.clone();
            bad[(n - 1, 0)] = f64::NAN;
            assert!(!factor_lower::<Portable>(&mut bad, &mut scratch), "n {n}");
        }
    }

    /// G's lower triangle and B from the tiles agree with the `Gemm`
    /// (native) and `Triangular` forms within 1e-12 of their largest
    /// entries, and a scratch left from a larger problem gives the same
    /// bits as a fresh one.
    #[test]
    fn tiled_products_agree_with_the_other_forms() {
        let mut rng = SplitMix64::new(43);
        let mut reused = ProductScratch::default();
        let mut warm = ProductScratch::default();
        let chol = factor_spd(&spd(45, &mut rng)).unwrap();
        let z = DMatrix::from_fn(45, 9, |_, _| rng.symmetric());
        g_and_b_into(chol.l(), &z, &z, 9.0, ProductForm::Tiled, &mut warm);
        for (n, d) in [(1, 1), (3, 2), (4, 4), (6, 5), (9, 7), (31, 8), (37, 63)] {
            let chol = factor_spd(&spd(n, &mut rng)).unwrap();
            let yhat = DMatrix::from_fn(n, d, |_, _| rng.symmetric() - 0.5);
            let mut z = yhat.clone();
            solve_lower_in_place(chol.l(), &mut z);
            let run = |form, s: &mut ProductScratch| {
                g_and_b_into(chol.l(), &z, &yhat, d as f64, form, s);
                (s.g.clone(), s.b.clone())
            };
            let (g_tiled, b_tiled) = run(ProductForm::Tiled, &mut reused);
            let (g_warm, b_warm) = run(ProductForm::Tiled, &mut warm);
            assert_eq!(bits(b_warm.as_slice()), bits(b_tiled.as_slice()));
            for form in [ProductForm::Gemm, ProductForm::Triangular] {
                let (g, b) = run(form, &mut ProductScratch::default());
                let gap = (&b - &b_tiled).amax();
                assert!(
                    gap <= 1e-12 * b.amax(),
                    "{form:?} n {n} d {d}: B gap {gap:e}"
                );
                let scale = g.amax();
                for j in 0..n {
                    for i in j..n {
                        assert_eq!(g_warm[(i, j)].to_bits(), g_tiled[(i, j)].to_bits());
                        let gap = (g[(i, j)] - g_tiled[(i, j)]).abs();
                        assert!(
                            gap <= 1e-12 * scale,
                            "{form:?} n {n} d {d} ({i}, {j}): {gap:e}"
                        );
                    }
                }
            }
        }
    }
}
