//! Cholesky factorisation that never panics, with a jitter ladder.
//!
//! GP covariances are positive definite in exact arithmetic but can be
//! numerically semidefinite (nearly repeated inputs, tiny noise). We first
//! try `A` itself, then `A + ε I` with `ε = 1e-10 · mean(diag A)`, growing by
//! ×10 up to `1e-2 · mean(diag A)`. The jitter used is reported so callers
//! can show it, and `ln_det` / solves refer to the jittered matrix that was
//! actually factored.
//!
//! The factor is computed column by column (right-looking `A = L Lᵀ`), which
//! walks nalgebra's column-major storage contiguously.

use crate::motion::math::Libm;
use crate::motion::simd::avx2_dispatch;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::error::GpError;

/// First nonzero rung, relative to the mean diagonal.
const JITTER_FIRST_REL: f64 = 1e-10;
/// Last rung, relative to the mean diagonal.
const JITTER_LAST_REL: f64 = 1e-2;

/// The lower-triangular factor `L` with `A (+ jitter I) = L Lᵀ`.
#[derive(Clone, Debug, PartialEq)]
pub struct Cholesky {
    l: DMatrix<f64>,
}

/// How much diagonal jitter the factorisation needed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JitterReport {
    /// Absolute amount added to every diagonal entry (0 when none).
    pub jitter_added: f64,
    /// Factorisations tried, the successful one included (1 = no jitter).
    pub attempts: u32,
}

/// Factors a symmetric matrix (only its lower triangle is read), adding
/// diagonal jitter from the ladder when the plain factorisation fails.
pub fn cholesky_with_jitter(a: &DMatrix<f64>) -> Result<(Cholesky, JitterReport), GpError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(GpError::Shape {
            what: "cholesky: square matrix (columns)",
            expected: n,
            found: a.ncols(),
        });
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(GpError::NonFinite {
            what: "cholesky input matrix",
        });
    }
    let mut l = a.clone();
    let mut attempts = 1;
    if factor_lower_in_place(&mut l) {
        return Ok((
            Cholesky { l },
            JitterReport {
                jitter_added: 0.0,
                attempts,
            },
        ));
    }
    let mean_diag = if n == 0 {
        0.0
    } else {
        a.diagonal().sum() / n as f64
    };
    let mut max_jitter = 0.0;
    if mean_diag > 0.0 && mean_diag.is_finite() {
        let mut rel = JITTER_FIRST_REL;
        // Rungs are compared with a small slack so that 1e-10·10^8 counts.
        while rel <= JITTER_LAST_REL * (1.0 + 1e-9) {
            let jitter = rel * mean_diag;
            l.copy_from(a);
            for i in 0..n {
                l[(i, i)] += jitter;
            }
            attempts += 1;
            max_jitter = jitter;
            if factor_lower_in_place(&mut l) {
                return Ok((
                    Cholesky { l },
                    JitterReport {
                        jitter_added: jitter,
                        attempts,
                    },
                ));
            }
            rel *= 10.0;
        }
    }
    Err(GpError::NotPositiveDefinite { n, max_jitter })
}

/// Overwrites the lower triangle of `m` with `L` and zeroes the upper one.
/// Returns false when a pivot is not positive and finite.
///
/// Works on the column-major slice: column `j` is `a[j n .. (j + 1) n]`,
/// so the trailing update is an axpy per column. Every entry receives its
/// updates `− L_ij L_kj` one at a time in ascending `j`, whatever the
/// loop blocking ([`factor_columns`]), so the factor is the same bits as
/// the plain right-looking loop's; natively the loops are compiled for
/// AVX2 when the CPU has it (no FMA: each product and difference still
/// rounds on its own).
pub(crate) fn factor_lower_in_place(m: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    if n == 0 {
        return true;
    }
    factor_columns_dispatched(m.as_mut_slice(), n)
}

avx2_dispatch! {
    fn factor_columns_dispatched(a: &mut [f64], n: usize) -> bool {
        portable: factor_columns(a, n),
        avx2: factor_columns(a, n),
    }
}

/// Columns of one panel: the trailing columns are updated by a whole
/// panel at once, so each of their entries is loaded and stored once per
/// panel instead of once per column.
const PANEL: usize = 4;

/// Right-looking factorisation by panels of [`PANEL`] columns. Inside a
/// panel the columns are finished one after another exactly as the
/// unblocked loop does; then every column to the right takes the panel's
/// updates in ascending column order, entry by entry.
#[inline(always)]
fn factor_columns(a: &mut [f64], n: usize) -> bool {
    let mut j0 = 0;
    while j0 < n {
        let width = PANEL.min(n - j0);
        let (left, right) = a.split_at_mut((j0 + width) * n);
        let panel = &mut left[j0 * n..];
        // Finish the panel's columns (updates from inside the panel only;
        // columns left of the panel were applied before).
        for c in 0..width {
            let j = j0 + c;
            let (done, rest) = panel.split_at_mut((c + 1) * n);
            let col_j = &mut done[c * n..];
            let pivot = col_j[j];
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            let d = pivot.sqrt();
            col_j[j] = d;
            for v in &mut col_j[j + 1..] {
                *v /= d;
            }
            for (cc, col_k) in rest.chunks_exact_mut(n).enumerate() {
                let k = j + 1 + cc;
                let l_kj = col_j[k];
                if l_kj == 0.0 {
                    continue;
                }
                for (x, l) in col_k[k..].iter_mut().zip(&col_j[k..]) {
                    *x -= l * l_kj;
                }
            }
        }
        let panel: &[f64] = panel;
        for (cc, col_k) in right.chunks_exact_mut(n).enumerate() {
            let k = j0 + width + cc;
            if width == PANEL {
                update_by_full_panel(col_k, panel, n, k);
            } else {
                for c in 0..width {
                    update_by_column(col_k, &panel[c * n..(c + 1) * n], k);
                }
            }
        }
        j0 += width;
    }
    for j in 1..n {
        for v in &mut a[j * n..j * n + j] {
            *v = 0.0;
        }
    }
    true
}

/// `col_k[i] -= L_ij L_kj` for i ≥ k, one source column.
#[inline(always)]
fn update_by_column(col_k: &mut [f64], col_j: &[f64], k: usize) {
    let l_kj = col_j[k];
    if l_kj == 0.0 {
        return;
    }
    for (x, l) in col_k[k..].iter_mut().zip(&col_j[k..]) {
        *x -= l * l_kj;
    }
}

/// The four columns of a full panel applied to `col_k` in column order.
/// A zero `L_kj` is skipped as the unblocked loop skips it (subtracting
/// `l · 0` could turn −0 into +0, and the bits must match).
#[inline(always)]
fn update_by_full_panel(col_k: &mut [f64], panel: &[f64], n: usize, k: usize) {
    let cols: [&[f64]; PANEL] = std::array::from_fn(|c| &panel[c * n + k..(c + 1) * n]);
    let l_k: [f64; PANEL] = std::array::from_fn(|c| cols[c][0]);
    if l_k.contains(&0.0) {
        for col in &cols {
            let l_kj = col[0];
            if l_kj != 0.0 {
                for (x, l) in col_k[k..].iter_mut().zip(*col) {
                    *x -= l * l_kj;
                }
            }
        }
        return;
    }
    let x = &mut col_k[k..];
    let len = x.len();
    let (c0, c1, c2, c3) = (
        &cols[0][..len],
        &cols[1][..len],
        &cols[2][..len],
        &cols[3][..len],
    );
    for i in 0..len {
        x[i] = (((x[i] - c0[i] * l_k[0]) - c1[i] * l_k[1]) - c2[i] * l_k[2]) - c3[i] * l_k[3];
    }
}

/// `Σ a_i b_i` with four partial sums, which the compiler can vectorise.
/// Inlined so that AVX2-compiled callers vectorise it too.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0; 4];
    let mut chunks_a = a.chunks_exact(4);
    let mut chunks_b = b.chunks_exact(4);
    for (ca, cb) in (&mut chunks_a).zip(&mut chunks_b) {
        for r in 0..4 {
            acc[r] += ca[r] * cb[r];
        }
    }
    let tail: f64 = chunks_a
        .remainder()
        .iter()
        .zip(chunks_b.remainder())
        .map(|(x, y)| x * y)
        .sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

impl Cholesky {
    /// The lower factor.
    pub fn l(&self) -> &DMatrix<f64> {
        &self.l
    }

    pub fn dim(&self) -> usize {
        self.l.nrows()
    }

    /// `ln |A| = 2 Σ ln L_ii`.
    pub fn ln_det(&self) -> f64 {
        2.0 * (0..self.dim())
            .map(|i| self.l[(i, i)].ln_libm())
            .sum::<f64>()
    }

    /// Replaces each column `b` of `bs` by `A⁻¹ b`.
    ///
    /// # Panics
    /// If `bs` has a row count other than `self.dim()` (a programming
    /// error inside the crate, never data-driven).
    pub fn solve_in_place(&self, bs: &mut DMatrix<f64>) {
        assert_eq!(bs.nrows(), self.dim(), "cholesky solve: row count");
        for c in 0..bs.ncols() {
            let mut col = bs.column_mut(c);
            self.solve_slice(col.as_mut_slice());
        }
    }

    /// `A⁻¹ b`.
    pub fn solve_vec(&self, b: &DVector<f64>) -> DVector<f64> {
        let mut x = b.clone();
        self.solve_slice(x.as_mut_slice());
        x
    }

    /// Forward substitution only: replaces `b` by `L⁻¹ b`, so that
    /// `bᵀ A⁻¹ b = ‖L⁻¹ b‖²` (a predictive variance) costs one triangle.
    pub fn solve_lower_slice(&self, x: &mut [f64]) {
        let n = self.dim();
        assert_eq!(x.len(), n, "cholesky solve: length");
        for j in 0..n {
            let col = self.l.column(j);
            let y = x[j] / col[j];
            x[j] = y;
            for i in j + 1..n {
                x[i] -= col[i] * y;
            }
        }
    }

    /// Solves in place on a plain slice: forward `L y = b`, back `Lᵀ x = y`.
    pub fn solve_slice(&self, x: &mut [f64]) {
        let n = self.dim();
        self.solve_lower_slice(x);
        for j in (0..n).rev() {
            let col = self.l.column(j);
            let mut s = x[j];
            for i in j + 1..n {
                s -= col[i] * x[i];
            }
            x[j] = s / col[j];
        }
    }

    /// `A⁻¹` (symmetric), as `L⁻ᵀ L⁻¹`.
    pub fn inverse(&self) -> DMatrix<f64> {
        let n = self.dim();
        if n == 0 {
            return DMatrix::zeros(0, 0);
        }
        let l = self.l.as_slice();
        // Column j of L⁻¹ solves L x = e_j; it is zero above row j.
        let mut l_inv = vec![0.0; n * n];
        for (j, col) in l_inv.chunks_exact_mut(n).enumerate() {
            col[j] = 1.0;
            for k in j..n {
                let lk = &l[k * n..(k + 1) * n];
                let y = col[k] / lk[k];
                col[k] = y;
                for (x, lv) in col[k + 1..].iter_mut().zip(&lk[k + 1..]) {
                    *x -= lv * y;
                }
            }
        }
        // Q_ij = Σ_k L⁻¹_ki L⁻¹_kj over rows k >= max(i, j).
        let mut q = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            let cj = &l_inv[j * n..(j + 1) * n];
            for i in j..n {
                let ci = &l_inv[i * n..(i + 1) * n];
                let s = dot(&ci[i..], &cj[i..]);
                q[(i, j)] = s;
                q[(j, i)] = s;
            }
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic SPD matrix: B Bᵀ + n I with B from a seeded draw.
    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = crate::motion::rng::SplitMix64::new(seed);
        let b = DMatrix::from_fn(n, n, |_, _| rng.uniform() - 0.5);
        &b * b.transpose() + DMatrix::identity(n, n) * (n as f64)
    }

    /// The plain right-looking loop the panel form must reproduce bit for
    /// bit (the filters are pinned to its rounding).
    fn unblocked(m: &mut DMatrix<f64>) -> bool {
        let n = m.nrows();
        let a = m.as_mut_slice();
        for j in 0..n {
            let (left, right) = a.split_at_mut((j + 1) * n);
            let col_j = &mut left[j * n..];
            let pivot = col_j[j];
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            let d = pivot.sqrt();
            col_j[j] = d;
            for v in &mut col_j[j + 1..] {
                *v /= d;
            }
            for (c, col_k) in right.chunks_exact_mut(n).enumerate() {
                let k = j + 1 + c;
                let l_kj = col_j[k];
                if l_kj == 0.0 {
                    continue;
                }
                for (x, l) in col_k[k..].iter_mut().zip(&col_j[k..]) {
                    *x -= l * l_kj;
                }
            }
        }
        for j in 1..n {
            for v in &mut a[j * n..j * n + j] {
                *v = 0.0;
            }
        }
        true
    }

    #[test]
    fn panel_factor_is_bit_identical_to_the_unblocked_loop() {
        for n in [1, 2, 3, 4, 5, 7, 8, 9, 16, 31, 64, 181] {
            let mut a = spd(n, n as u64 + 3);
            // Exact zeros off the diagonal (block-diagonal parts) take the
            // skip path.
            for j in 0..n {
                for i in j + 1..n {
                    if (i + 2 * j) % 5 == 0 {
                        a[(i, j)] = 0.0;
                        a[(j, i)] = 0.0;
                    }
                }
            }
            a += DMatrix::identity(n, n) * n as f64;
            let (mut ours, mut reference) = (a.clone(), a.clone());
            assert!(factor_lower_in_place(&mut ours));
            assert!(unblocked(&mut reference));
            let same = ours
                .iter()
                .zip(reference.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "n = {n}");
        }
        let mut indefinite = spd(9, 4);
        indefinite[(6, 6)] = -1.0;
        assert!(!factor_lower_in_place(&mut indefinite));
    }

    #[test]
    fn factor_reproduces_matrix_without_jitter() {
        let a = spd(12, 7);
        let (c, report) = cholesky_with_jitter(&a).unwrap();
        assert_eq!(report.jitter_added, 0.0);
        assert_eq!(report.attempts, 1);
        let back = c.l() * c.l().transpose();
        assert!((back - &a).amax() < 1e-12 * a.amax());
        for j in 1..12 {
            for i in 0..j {
                assert_eq!(c.l()[(i, j)], 0.0);
            }
        }
    }

    #[test]
    fn ln_det_solve_and_inverse_agree_with_nalgebra() {
        let a = spd(20, 3);
        let (c, _) = cholesky_with_jitter(&a).unwrap();
        let reference = a.clone().cholesky().unwrap();
        let ln_det_ref = reference.determinant().ln_libm();
        assert!((c.ln_det() - ln_det_ref).abs() < 1e-12 * ln_det_ref.abs());
        let b = DVector::from_fn(20, |i, _| (i as f64).sin_libm());
        let x = c.solve_vec(&b);
        assert!((&a * &x - &b).amax() < 1e-12);
        let q = c.inverse();
        let eye = &a * &q;
        assert!((eye - DMatrix::<f64>::identity(20, 20)).amax() < 1e-12);
        assert_eq!(q.transpose(), q);
        let mut bs = DMatrix::from_fn(20, 3, |i, j| (i * 3 + j) as f64);
        let bs0 = bs.clone();
        c.solve_in_place(&mut bs);
        assert!((&a * bs - bs0).amax() < 1e-10);
    }

    #[test]
    fn semidefinite_matrix_gets_reported_jitter() {
        // Rank one: ones(5,5), mean diagonal 1.
        let a = DMatrix::from_element(5, 5, 1.0);
        let (c, report) = cholesky_with_jitter(&a).unwrap();
        assert!(report.jitter_added > 0.0);
        assert!(report.attempts >= 2);
        let jittered = &a + DMatrix::identity(5, 5) * report.jitter_added;
        let back = c.l() * c.l().transpose();
        assert!((back - jittered).amax() < 1e-12);
    }

    #[test]
    fn indefinite_matrix_is_an_error_after_full_ladder() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        let err = cholesky_with_jitter(&a).unwrap_err();
        match err {
            GpError::NotPositiveDefinite { n, max_jitter } => {
                assert_eq!(n, 2);
                // mean diag is 0: no relative rung exists.
                assert_eq!(max_jitter, 0.0);
            }
            other => panic!("unexpected {other:?}"),
        }
        let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -0.5]);
        match cholesky_with_jitter(&b).unwrap_err() {
            GpError::NotPositiveDefinite { max_jitter, .. } => {
                assert!((max_jitter - 1e-2 * 0.25).abs() < 1e-15);
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn non_finite_and_non_square_inputs_are_errors() {
        let mut a = spd(3, 1);
        a[(1, 0)] = f64::NAN;
        assert_eq!(
            cholesky_with_jitter(&a).unwrap_err().code(),
            "gp.non_finite"
        );
        a[(1, 0)] = f64::INFINITY;
        assert_eq!(
            cholesky_with_jitter(&a).unwrap_err().code(),
            "gp.non_finite"
        );
        let r = DMatrix::<f64>::zeros(2, 3);
        assert_eq!(cholesky_with_jitter(&r).unwrap_err().code(), "gp.shape");
    }

    #[test]
    fn empty_matrix_factors_trivially() {
        let (c, _) = cholesky_with_jitter(&DMatrix::<f64>::zeros(0, 0)).unwrap();
        assert_eq!(c.ln_det(), 0.0);
        assert_eq!(c.inverse().nrows(), 0);
    }
}
