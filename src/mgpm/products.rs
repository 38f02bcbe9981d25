//! The dense products of the MGPM gradient (model.rs): K⁻¹ from the
//! Cholesky factor, B = K⁻¹ Ŷ and G = (D/2) K⁻¹ − ½ B Bᵀ, in two forms.
//!
//! Why two: natively, matrixmultiply's AVX2/FMA gemm does the full
//! products (N³ + 2 N²D flops) in fewer cycles than the triangular loops
//! below do their half (N³/3 + N²D); measured on the four bench walks the
//! triangular form made phase matching 0.45 -> 0.61 s native (user time).
//! In wasm matrixmultiply has only its portable kernel, and the triangular
//! loops (plain slices, four partial sums) vectorise with simd128, so the
//! browser uses them. Both forms are tested natively against each other.

use crate::gp::cholesky::dot;
use nalgebra::DMatrix;

/// How the gradient's products are formed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ProductForm {
    /// Full products through nalgebra's gemm (matrixmultiply).
    Gemm,
    /// Lower triangles only, from L⁻¹ and the kept L⁻¹ Ŷ by substitution.
    Triangular,
}

impl ProductForm {
    /// The faster form on the target being built (module notes).
    pub(crate) const FOR_TARGET: ProductForm = if cfg!(target_arch = "wasm32") {
        ProductForm::Triangular
    } else {
        ProductForm::Gemm
    };
}

/// `e^v` for every kernel exponent. In wasm, [`crate::fastexp`] (libm is
/// software there, a call per value; fastexp vectorises with simd128).
/// Natively glibc's `exp`, so the native fit stays bit-identical to the
/// one before fastexp: the fixture's 400-cycle free run
/// (`tests/mgpm_fixture.rs`) ends at a point that rounding decides, and
/// with fastexp's last-ulp differences it drifted past its pinned
/// tolerance (synthesised gap 0.0997 vs 5e-2).
pub(crate) fn kernel_exp_in_place(values: &mut [f64]) {
    if cfg!(target_arch = "wasm32") {
        crate::fastexp::exp_in_place(values);
    } else {
        values.iter_mut().for_each(|v| *v = v.exp());
    }
}

/// `(G, B)`: G = (D/2) K⁻¹ − ½ B Bᵀ (its lower triangle and diagonal are
/// valid in both forms; `Gemm` fills the upper too) and B = K⁻¹ Ŷ, given
/// K's factor `l`, `l_inv_yhat` = L⁻¹ Ŷ and `yhat` = Ŷ.
pub(crate) fn g_and_b(
    l: &DMatrix<f64>,
    l_inv_yhat: &DMatrix<f64>,
    yhat: &DMatrix<f64>,
    dims: f64,
    form: ProductForm,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = l.nrows();
    match form {
        ProductForm::Gemm => {
            let l_inv = DMatrix::from_vec(n, n, lower_inverse(l));
            let a = l_inv.transpose() * &l_inv;
            let b = &a * yhat;
            let mut g = a * (0.5 * dims);
            g.gemm(-0.5, &b, &b.transpose(), 1.0);
            (g, b)
        }
        ProductForm::Triangular => {
            let mut b = l_inv_yhat.clone();
            solve_upper_transposed_in_place(l, &mut b);
            let mut g = inverse_lower_from_factor(l);
            // Rows of B contiguous, so each (B Bᵀ)_ij is one dot.
            let d = b.ncols();
            let b_rows = b.transpose();
            let br = b_rows.as_slice();
            let half_dims = 0.5 * dims;
            let gs = g.as_mut_slice();
            for j in 0..n {
                let bj = &br[j * d..(j + 1) * d];
                for i in j..n {
                    let bi = &br[i * d..(i + 1) * d];
                    let v = &mut gs[j * n + i];
                    *v = half_dims * *v - 0.5 * dot(bi, bj);
                }
            }
            (g, b)
        }
    }
}

/// Solves L X = B in place by column-wise forward substitution on the
/// raw column-major slices (contiguous axpy updates, no bounds checks in the
/// inner loop; reads only the lower triangle). About 3x faster here than
/// nalgebra's generic triangular solve.
pub(crate) fn solve_lower_in_place(l: &DMatrix<f64>, rhs: &mut DMatrix<f64>) {
    let n = l.nrows();
    let ls = l.as_slice();
    for column in rhs.as_mut_slice().chunks_exact_mut(n) {
        for k in 0..n {
            let x_k = column[k] / ls[k * n + k];
            column[k] = x_k;
            if x_k != 0.0 {
                let below = &ls[k * n + k + 1..(k + 1) * n];
                for (c, l_ik) in column[k + 1..].iter_mut().zip(below) {
                    *c -= x_k * l_ik;
                }
            }
        }
    }
}

/// L⁻¹, column-major. Column j solves L x = e_j and is zero above row j,
/// so its forward substitution starts at row j (N³/6 flops).
fn lower_inverse(l: &DMatrix<f64>) -> Vec<f64> {
    let n = l.nrows();
    let ls = l.as_slice();
    let mut l_inv = vec![0.0; n * n];
    for (j, column) in l_inv.chunks_exact_mut(n).enumerate() {
        column[j] = 1.0;
        for k in j..n {
            let x_k = column[k] / ls[k * n + k];
            column[k] = x_k;
            let below = &ls[k * n + k + 1..(k + 1) * n];
            for (c, l_ik) in column[k + 1..].iter_mut().zip(below) {
                *c -= x_k * l_ik;
            }
        }
    }
    l_inv
}

/// The lower triangle of K⁻¹ = L⁻ᵀ L⁻¹ (the upper is left zero: the
/// gradient reads only i ≥ j): (K⁻¹)_ij for i ≥ j is one dot of columns
/// i and j of L⁻¹ over rows k ≥ i, so N³/6 + N³/6 flops in all.
fn inverse_lower_from_factor(l: &DMatrix<f64>) -> DMatrix<f64> {
    let n = l.nrows();
    let l_inv = lower_inverse(l);
    let mut a = DMatrix::<f64>::zeros(n, n);
    let out = a.as_mut_slice();
    for j in 0..n {
        let cj = &l_inv[j * n..(j + 1) * n];
        for i in j..n {
            let ci = &l_inv[i * n..(i + 1) * n];
            out[j * n + i] = dot(&ci[i..], &cj[i..]);
        }
    }
    a
}

/// Solves Lᵀ X = B in place (back substitution per column; row j of Lᵀ
/// is column j of L below the diagonal, contiguous).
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
mod tests {
    use super::*;
    use crate::mgpm::model::factor_spd;

    use crate::mgpm::cycle::tests::Lcg;

    fn spd(n: usize, rng: &mut Lcg) -> DMatrix<f64> {
        let m = DMatrix::from_fn(n, n, |_, _| rng.next());
        &m * m.transpose() + DMatrix::identity(n, n) * n as f64
    }

    /// The lower-triangle inverse and the transposed solve agree with
    /// nalgebra's dense forms within 1e-12 (relative to the largest entry).
    #[test]
    fn lower_inverse_and_transposed_solve_match_dense_forms() {
        let mut rng = Lcg(21);
        let n = 23;
        let k = spd(n, &mut rng);
        let chol = factor_spd(&k).unwrap();
        let dense = k.clone().try_inverse().unwrap();
        let lower = inverse_lower_from_factor(chol.l());
        let scale = dense.amax();
        for j in 0..n {
            for i in 0..n {
                let want = if i >= j { dense[(i, j)] } else { 0.0 };
                assert!((lower[(i, j)] - want).abs() <= 1e-12 * scale, "({i}, {j})");
            }
        }
        let rhs = DMatrix::from_fn(n, 5, |_, _| rng.next());
        let mut x = rhs.clone();
        solve_lower_in_place(chol.l(), &mut x);
        solve_upper_transposed_in_place(chol.l(), &mut x);
        let want = &dense * &rhs;
        assert!((x - &want).amax() <= 1e-12 * want.amax());
    }

    /// The wasm form (`Triangular`) gives the native form's G (lower
    /// triangle) and B within 1e-12 of their largest entries, so the
    /// native gradient tests vouch for both.
    #[test]
    fn triangular_and_gemm_forms_agree() {
        let mut rng = Lcg(5);
        let (n, d) = (31, 7);
        let k = spd(n, &mut rng);
        let chol = factor_spd(&k).unwrap();
        let yhat = DMatrix::from_fn(n, d, |_, _| rng.next());
        let mut l_inv_yhat = yhat.clone();
        solve_lower_in_place(chol.l(), &mut l_inv_yhat);
        let (g_gemm, b_gemm) = g_and_b(chol.l(), &l_inv_yhat, &yhat, d as f64, ProductForm::Gemm);
        let (g_tri, b_tri) = g_and_b(
            chol.l(),
            &l_inv_yhat,
            &yhat,
            d as f64,
            ProductForm::Triangular,
        );
        assert!((&b_gemm - &b_tri).amax() <= 1e-12 * b_gemm.amax());
        let scale = g_gemm.amax();
        for j in 0..n {
            for i in j..n {
                let gap = (g_gemm[(i, j)] - g_tri[(i, j)]).abs();
                assert!(gap <= 1e-12 * scale, "({i}, {j}): {gap:e}");
            }
        }
    }
}
