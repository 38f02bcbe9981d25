//! The dense products of the MGPM gradient (model.rs): K⁻¹ from the
//! Cholesky factor, B = K⁻¹ Ŷ and G = (D/2) K⁻¹ − ½ B Bᵀ, in three forms.
//!
//! Why several: natively, matrixmultiply's AVX2/FMA gemm does the full
//! products (N³ + 2 N²D flops) in fewer cycles than the triangular loops
//! below do their half (N³/3 + N²D); measured on the four bench walks the
//! triangular form made phase matching 0.45 -> 0.61 s native (user time).
//! In wasm matrixmultiply has only its portable kernel, and the triangular
//! loops (plain slices, four partial sums) vectorise with simd128; the
//! browser now runs their sums in 4 × 4 register tiles (`Tiled`,
//! products/tiled.rs, with wasm's Cholesky and L⁻¹ Ŷ), which took the
//! bench walks' phase stage from about 1.19 to 0.82 s of CPU in node.
//! All three forms are tested natively against each other.

use crate::gp::cholesky::dot;
use crate::gp::lanes::isa::Native;
use crate::motion::math::Libm;
use crate::motion::simd::avx2_dispatch;
use nalgebra::DMatrix;
pub(crate) use tiled::TileScratch;

mod tiled;

/// How the gradient's products are formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ProductForm {
    /// Full products through nalgebra's gemm (matrixmultiply).
    Gemm,
    /// Lower triangles only, from L⁻¹ and the kept L⁻¹ Ŷ by substitution.
    /// The reference for `Tiled` (tests), and wasm's form before it.
    #[cfg_attr(not(test), allow(dead_code))]
    Triangular,
    /// `Triangular`'s sums in 4 × 4 register tiles on padded copies
    /// (`tiled.rs`): the wasm form.
    #[cfg_attr(not(any(test, target_arch = "wasm32")), allow(dead_code))]
    Tiled,
}

impl ProductForm {
    /// The faster form on the target being built (module notes).
    pub(crate) const FOR_TARGET: ProductForm = if cfg!(target_arch = "wasm32") {
        ProductForm::Tiled
    } else {
        ProductForm::Gemm
    };
}

/// `e^v` for every kernel exponent. In wasm, [`crate::motion::fastexp`] (libm is
/// software there, a call per value; fastexp vectorises with simd128).
/// Natively glibc's `exp`, so the native fit stays bit-identical to the
/// one before fastexp: the fixture's 400-cycle free run
/// (`tests/mgpm_fixture.rs`) ends at a point that rounding decides, and
/// with fastexp's last-ulp differences it drifted past its pinned
/// tolerance (synthesised gap 0.0997 vs 5e-2).
pub(crate) fn kernel_exp_in_place(values: &mut [f64]) {
    if cfg!(target_arch = "wasm32") {
        crate::motion::fastexp::exp_in_place(values);
    } else {
        values.iter_mut().for_each(|v| *v = v.exp_libm());
    }
}

/// The gradient's products and their scratch, kept between evaluations
/// so that SCG's hundreds of gradients allocate nothing (the buffers are
/// N × N and N × D).
#[derive(Clone, Debug)]
pub(crate) struct ProductScratch {
    /// G = (D/2) K⁻¹ − ½ B Bᵀ: lower triangle and diagonal valid in both
    /// forms (`Gemm` fills the upper too).
    pub g: DMatrix<f64>,
    /// B = K⁻¹ Ŷ.
    pub b: DMatrix<f64>,
    l_inv: DMatrix<f64>,
    l_inv_t: DMatrix<f64>,
    a: DMatrix<f64>,
    b_t: DMatrix<f64>,
    tiles: TileScratch,
}

impl Default for ProductScratch {
    fn default() -> Self {
        let empty = DMatrix::zeros(0, 0);
        ProductScratch {
            g: empty.clone(),
            b: empty.clone(),
            l_inv: empty.clone(),
            l_inv_t: empty.clone(),
            a: empty.clone(),
            b_t: empty,
            tiles: TileScratch::default(),
        }
    }
}

/// `m` as a zero `rows × cols` matrix unless it has that shape already
/// (then its contents are left for the caller to overwrite).
pub(crate) fn ensure_shape(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if m.shape() != (rows, cols) {
        *m = DMatrix::zeros(rows, cols);
    }
}

avx2_dispatch! {
    /// Fills `scratch.g` and `scratch.b` (see [`ProductScratch`]) given K's
    /// factor `l`, `l_inv_yhat` = L⁻¹ Ŷ and `yhat` = Ŷ. The `Gemm` form makes
    /// the same nalgebra/matrixmultiply calls as products formed with `*`, so
    /// its bits do not depend on the buffers being reused.
    ///
    /// Under AVX2 only its own loops change (matrixmultiply picks its own kernel).
    pub(crate) fn g_and_b_into(
        l: &DMatrix<f64>,
        l_inv_yhat: &DMatrix<f64>,
        yhat: &DMatrix<f64>,
        dims: f64,
        form: ProductForm,
        scratch: &mut ProductScratch,
    ) {
        let n = l.nrows();
        let d = yhat.ncols();
        let s = scratch;
        if n == 0 {
            // No rows (the fitter never builds such data): empty products, and
            // no kernel below has to handle a zero-sized panel.
            ensure_shape(&mut s.g, 0, 0);
            ensure_shape(&mut s.b, 0, d);
            return;
        }
        if form == ProductForm::Tiled {
            // Its own padded buffers; g and b shaped there.
            tiled::g_and_b::<Native>(l, l_inv_yhat, dims, &mut s.g, &mut s.b, &mut s.tiles);
            return;
        }
        ensure_shape(&mut s.g, n, n);
        ensure_shape(&mut s.b, n, d);
        ensure_shape(&mut s.l_inv, n, n);
        ensure_shape(&mut s.b_t, d, n);
        match form {
            ProductForm::Gemm => {
                ensure_shape(&mut s.l_inv_t, n, n);
                ensure_shape(&mut s.a, n, n);
                lower_inverse_into(l, s.l_inv.as_mut_slice());
                s.l_inv.transpose_to(&mut s.l_inv_t);
                s.a.gemm(1.0, &s.l_inv_t, &s.l_inv, 0.0);
                s.b.gemm(1.0, &s.a, yhat, 0.0);
                let half_dims = 0.5 * dims;
                for (g, a) in s.g.as_mut_slice().iter_mut().zip(s.a.as_slice()) {
                    *g = a * half_dims;
                }
                s.b.transpose_to(&mut s.b_t);
                s.g.gemm(-0.5, &s.b, &s.b_t, 1.0);
            }
            ProductForm::Triangular => {
                s.b.copy_from(l_inv_yhat);
                solve_upper_transposed_in_place(l, &mut s.b);
                lower_inverse_into(l, s.l_inv.as_mut_slice());
                inverse_lower_into(s.l_inv.as_slice(), n, s.g.as_mut_slice());
                // Rows of B contiguous, so each (B Bᵀ)_ij is one dot; four
                // rows i at a time share the loads of row j.
                s.b.transpose_to(&mut s.b_t);
                let br = s.b_t.as_slice();
                let half_dims = 0.5 * dims;
                let gs = s.g.as_mut_slice();
                let row = |i: usize| &br[i * d..(i + 1) * d];
                for j in 0..n {
                    let bj = row(j);
                    let g_col = &mut gs[j * n..(j + 1) * n];
                    let mut i = j;
                    while i + 4 <= n {
                        let sums = dots4(bj, [row(i), row(i + 1), row(i + 2), row(i + 3)]);
                        for (v, s) in g_col[i..i + 4].iter_mut().zip(sums) {
                            *v = half_dims * *v - 0.5 * s;
                        }
                        i += 4;
                    }
                    for (i, v) in g_col.iter_mut().enumerate().skip(i) {
                        *v = half_dims * *v - 0.5 * dot(row(i), bj);
                    }
                }
            }
            ProductForm::Tiled => {}
        }
    }
}

/// Four dots against one shared vector, each exactly as [`dot`] forms it
/// (the same four partial sums, the same tail and final additions, and
/// `x·y = y·x`), so the results are [`dot`]'s bits; `a` is loaded once
/// for the four.
#[inline(always)]
fn dots4(a: &[f64], bs: [&[f64]; 4]) -> [f64; 4] {
    let len = bs.iter().fold(a.len(), |len, b| len.min(b.len()));
    let a = &a[..len];
    let (b0, b1, b2, b3) = (&bs[0][..len], &bs[1][..len], &bs[2][..len], &bs[3][..len]);
    let (mut s0, mut s1, mut s2, mut s3) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
    let chunks = a
        .chunks_exact(4)
        .zip(b0.chunks_exact(4))
        .zip(b1.chunks_exact(4))
        .zip(b2.chunks_exact(4))
        .zip(b3.chunks_exact(4));
    for ((((ca, c0), c1), c2), c3) in chunks {
        for r in 0..4 {
            s0[r] += ca[r] * c0[r];
            s1[r] += ca[r] * c1[r];
            s2[r] += ca[r] * c2[r];
            s3[r] += ca[r] * c3[r];
        }
    }
    let whole = len - len % 4;
    let finish = |acc: [f64; 4], b: &[f64]| {
        let tail: f64 = a[whole..].iter().zip(&b[whole..]).map(|(x, y)| x * y).sum();
        (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
    };
    [
        finish(s0, b0),
        finish(s1, b1),
        finish(s2, b2),
        finish(s3, b3),
    ]
}

/// Factors K in place (lower triangle read; L below, zeros above; false
/// where a pivot is not positive and finite): `cholesky`'s factor
/// natively, the register tiles of `tiled.rs` in wasm (the same bits but
/// for signed zeros, see there).
pub(crate) fn factor_for_target(k: &mut DMatrix<f64>, tiles: &mut TileScratch) -> bool {
    if cfg!(target_arch = "wasm32") {
        tiled::factor_lower::<Native>(k, tiles)
    } else {
        crate::gp::cholesky::factor_lower_in_place(k)
    }
}

/// Solves L X = B in place: [`solve_lower_in_place`] natively, the
/// register tiles of `tiled.rs` in wasm (the same bits but for signed
/// zeros, see there).
pub(crate) fn solve_lower_for_target(
    l: &DMatrix<f64>,
    rhs: &mut DMatrix<f64>,
    tiles: &mut TileScratch,
) {
    if cfg!(target_arch = "wasm32") {
        tiled::solve_lower::<Native>(l, rhs, tiles);
    } else {
        solve_lower_in_place(l, rhs);
    }
}

avx2_dispatch! {
    /// Solves L X = B in place by column-wise forward substitution on the
    /// raw column-major slices (contiguous axpy updates, no bounds checks in the
    /// inner loop; reads only the lower triangle). About 3x faster here than
    /// nalgebra's generic triangular solve.
    pub(crate) fn solve_lower_in_place(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
        let n = l.nrows();
        let ls = l.as_slice();
        if n == 0 {
            return;
        }
        let mut groups = rhs.as_mut_slice().chunks_exact_mut(4 * n);
        for four in &mut groups {
            forward_substitute4::<true>(ls, n, four, 0);
        }
        for column in groups.into_remainder().chunks_exact_mut(n) {
            forward_substitute::<true>(ls, n, column, 0);
        }
    }
}

/// L⁻¹ into `l_inv` (column-major, N × N). Column j solves L x = e_j and
/// is zero above row j, so its forward substitution starts at row j
/// (N³/6 flops). Every entry is written, so a reused buffer is fine.
#[inline(always)]
fn lower_inverse_into(l: &DMatrix<f64>, l_inv: &mut [f64]) {
    let n = l.nrows();
    let ls = l.as_slice();
    let mut j = 0;
    // Four columns at a time from the first one's row j: the others'
    // rows j.. above their own start are +0 and stay +0 (x = +0/d, and
    // +0 − (±0) = +0), so each column takes exactly its own operations.
    while j + 4 <= n {
        let four = &mut l_inv[j * n..(j + 4) * n];
        four.fill(0.0);
        for c in 0..4 {
            four[c * n + j + c] = 1.0;
        }
        forward_substitute4::<false>(ls, n, four, j);
        j += 4;
    }
    for (j, column) in l_inv.chunks_exact_mut(n).enumerate().skip(j) {
        column.fill(0.0);
        column[j] = 1.0;
        forward_substitute::<false>(ls, n, column, j);
    }
}

/// [`forward_substitute`] (plain, row by row) on four columns at once
/// (`cols` holds them one after another, N each): their four divisions
/// per row overlap and each L entry is loaded once for the four. Every
/// column takes the same operations in the same order as alone. With
/// `SKIP_ZERO` a row where some unknown is exactly 0 goes column by
/// column, so the skip is the plain loop's.
#[inline(always)]
fn forward_substitute4<const SKIP_ZERO: bool>(
    ls: &[f64],
    n: usize,
    cols: &mut [f64],
    start: usize,
) {
    let (c0, rest) = cols.split_at_mut(n);
    let (c1, rest) = rest.split_at_mut(n);
    let (c2, c3) = rest.split_at_mut(n);
    let c3 = &mut c3[..n];
    for k in start..n {
        let d = ls[k * n + k];
        let x = [c0[k] / d, c1[k] / d, c2[k] / d, c3[k] / d];
        c0[k] = x[0];
        c1[k] = x[1];
        c2[k] = x[2];
        c3[k] = x[3];
        let below = &ls[k * n + k + 1..(k + 1) * n];
        if SKIP_ZERO && x.contains(&0.0) {
            for (c, x_k) in [&mut *c0, &mut *c1, &mut *c2, &mut *c3].into_iter().zip(x) {
                if x_k != 0.0 {
                    for (ci, l_ik) in c[k + 1..].iter_mut().zip(below) {
                        *ci -= x_k * l_ik;
                    }
                }
            }
            continue;
        }
        let len = below.len();
        let (t0, t1) = (&mut c0[k + 1..k + 1 + len], &mut c1[k + 1..k + 1 + len]);
        let (t2, t3) = (&mut c2[k + 1..k + 1 + len], &mut c3[k + 1..k + 1 + len]);
        for i in 0..len {
            let l_ik = below[i];
            t0[i] -= x[0] * l_ik;
            t1[i] -= x[1] * l_ik;
            t2[i] -= x[2] * l_ik;
            t3[i] -= x[3] * l_ik;
        }
    }
}

/// Forward substitution L x = c in place from row `start` (rows above are
/// left alone), by panels of four rows: the panel's unknowns are solved
/// one after another, then every row below takes the four updates
/// `− x_k L_ik` in ascending k in one pass, so each entry is loaded and
/// stored once per panel. Every entry takes the same operations in the
/// same order as the plain row-by-row loop, so the bits are the same.
/// `SKIP_ZERO`: skip the updates of an unknown that is exactly 0, as the
/// right-hand-side solve always did (subtracting `0 · l` can turn −0
/// into +0); the inverse never skipped.
#[inline(always)]
fn forward_substitute<const SKIP_ZERO: bool>(ls: &[f64], n: usize, c: &mut [f64], start: usize) {
    let mut k0 = start;
    while k0 < n {
        let width = 4.min(n - k0);
        let mut xs = [0.0; 4];
        for (p, x_slot) in xs.iter_mut().enumerate().take(width) {
            let k = k0 + p;
            let x_k = c[k] / ls[k * n + k];
            c[k] = x_k;
            *x_slot = x_k;
            if SKIP_ZERO && x_k == 0.0 {
                continue;
            }
            let below = &ls[k * n + k + 1..k * n + k0 + width];
            for (ci, l_ik) in c[k + 1..k0 + width].iter_mut().zip(below) {
                *ci -= x_k * l_ik;
            }
        }
        let rest = k0 + width;
        if width == 4 && !(SKIP_ZERO && xs.contains(&0.0)) {
            let l0 = &ls[k0 * n + rest..(k0 + 1) * n];
            let l1 = &ls[(k0 + 1) * n + rest..(k0 + 2) * n];
            let l2 = &ls[(k0 + 2) * n + rest..(k0 + 3) * n];
            let l3 = &ls[(k0 + 3) * n + rest..(k0 + 4) * n];
            let tail = &mut c[rest..n];
            let len = tail.len();
            let (l0, l1, l2, l3) = (&l0[..len], &l1[..len], &l2[..len], &l3[..len]);
            for i in 0..len {
                tail[i] =
                    (((tail[i] - xs[0] * l0[i]) - xs[1] * l1[i]) - xs[2] * l2[i]) - xs[3] * l3[i];
            }
        } else {
            for (p, &x_k) in xs.iter().enumerate().take(width) {
                if SKIP_ZERO && x_k == 0.0 {
                    continue;
                }
                let k = k0 + p;
                let below = &ls[k * n + rest..(k + 1) * n];
                for (ci, l_ik) in c[rest..n].iter_mut().zip(below) {
                    *ci -= x_k * l_ik;
                }
            }
        }
        k0 = rest;
    }
}

/// The lower triangle of K⁻¹ = L⁻ᵀ L⁻¹ into `out` (entries above the
/// diagonal are left as they are: the gradient reads only i ≥ j):
/// (K⁻¹)_ij for i ≥ j is one dot of columns i and j of L⁻¹ over rows
/// k ≥ i, so N³/6 + N³/6 flops with the inverse.
#[inline(always)]
fn inverse_lower_into(l_inv: &[f64], n: usize, out: &mut [f64]) {
    let col = |i: usize| &l_inv[i * n..(i + 1) * n];
    // Four columns j at a time share the loads of column i (every dot of
    // row i starts at row i, so each keeps [`dot`]'s chunking).
    let mut j = 0;
    while j + 4 <= n {
        for i in j..n {
            let ci = &col(i)[i..];
            if i < j + 3 {
                // Row i is above the diagonal of columns i+1.. of the four.
                for jj in j..=i {
                    out[jj * n + i] = dot(ci, &col(jj)[i..]);
                }
                continue;
            }
            let sums = dots4(
                ci,
                [
                    &col(j)[i..],
                    &col(j + 1)[i..],
                    &col(j + 2)[i..],
                    &col(j + 3)[i..],
                ],
            );
            for (k, s) in sums.into_iter().enumerate() {
                out[(j + k) * n + i] = s;
            }
        }
        j += 4;
    }
    for j in j..n {
        let cj = col(j);
        for i in j..n {
            out[j * n + i] = dot(&col(i)[i..], &cj[i..]);
        }
    }
}

/// Solves Lᵀ X = B in place (back substitution per column; row j of Lᵀ
/// is column j of L below the diagonal, contiguous).
#[inline(always)]
fn solve_upper_transposed_in_place(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    for column in rhs.as_mut_slice().chunks_exact_mut(n) {
        for j in (0..n).rev() {
            let below = &ls[j * n + j + 1..(j + 1) * n];
            let s = column[j] - dot(below, &column[j + 1..]);
            column[j] = s / ls[j * n + j];
        }
    }
}

#[cfg(test)]
mod tests;
