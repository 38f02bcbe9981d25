//! Tests of the MGPM gradient products (bit identity of the fast paths
//! with the plain loops, and the two forms against each other).
use super::*;
use crate::align::mgpm::model::factor_spd;

use crate::motion::rng::SplitMix64;

fn spd(n: usize, rng: &mut SplitMix64) -> DMatrix<f64> {
    let m = DMatrix::from_fn(n, n, |_, _| rng.symmetric());
    &m * m.transpose() + DMatrix::identity(n, n) * n as f64
}

/// The lower-triangle inverse and the transposed solve agree with
/// nalgebra's dense forms within 1e-12 (relative to the largest entry).
#[test]
fn lower_inverse_and_transposed_solve_match_dense_forms() {
    let mut rng = SplitMix64::new(21);
    let n = 23;
    let k = spd(n, &mut rng);
    let chol = factor_spd(&k).unwrap();
    let dense = k.clone().try_inverse().unwrap();
    let mut l_inv = vec![0.0; n * n];
    lower_inverse_into(chol.l(), &mut l_inv);
    let mut lower = DMatrix::<f64>::zeros(n, n);
    inverse_lower_into(&l_inv, n, lower.as_mut_slice());
    let scale = dense.amax();
    for j in 0..n {
        for i in 0..n {
            let want = if i >= j { dense[(i, j)] } else { 0.0 };
            assert!((lower[(i, j)] - want).abs() <= 1e-12 * scale, "({i}, {j})");
        }
    }
    let rhs = DMatrix::from_fn(n, 5, |_, _| rng.symmetric());
    let mut x = rhs.clone();
    solve_lower_in_place(chol.l(), &mut x);
    solve_upper_transposed_in_place(chol.l(), &mut x);
    let want = &dense * &rhs;
    assert!((x - &want).amax() <= 1e-12 * want.amax());
}

/// The panel forward substitution gives the plain row-by-row loop's
/// bits, with and without the zero skip (zero right-hand sides and a
/// zero start exercise it).
#[test]
fn panel_forward_substitution_matches_the_plain_loop_bit_for_bit() {
    let mut rng = SplitMix64::new(29);
    for n in [1, 2, 3, 4, 5, 8, 11, 33] {
        let k = spd(n, &mut rng);
        let chol = factor_spd(&k).unwrap();
        let ls = chol.l().as_slice();
        for start in [0, n / 2, n - 1] {
            let mut rhs: Vec<f64> = (0..n).map(|_| rng.symmetric()).collect();
            for (i, v) in rhs.iter_mut().enumerate() {
                if i % 3 == 1 || i < start + 2 {
                    *v = 0.0;
                }
            }
            for skip in [true, false] {
                let mut want = rhs.clone();
                for k in start..n {
                    let x_k = want[k] / ls[k * n + k];
                    want[k] = x_k;
                    if skip && x_k == 0.0 {
                        continue;
                    }
                    for i in k + 1..n {
                        want[i] -= x_k * ls[k * n + i];
                    }
                }
                let mut got = rhs.clone();
                if skip {
                    forward_substitute::<true>(ls, n, &mut got, start);
                } else {
                    forward_substitute::<false>(ls, n, &mut got, start);
                }
                let same = got
                    .iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "n {n}, start {start}, skip {skip}");
                // Four columns at once: this one, a sign-flipped copy,
                // an all-zero one and this one again.
                let flipped: Vec<f64> = rhs.iter().map(|v| -v).collect();
                let mut four = [rhs.clone(), flipped, vec![0.0; n], rhs.clone()].concat();
                let mut wants = Vec::new();
                for c in 0..4 {
                    let mut w = four[c * n..(c + 1) * n].to_vec();
                    if skip {
                        forward_substitute::<true>(ls, n, &mut w, start);
                    } else {
                        forward_substitute::<false>(ls, n, &mut w, start);
                    }
                    wants.extend(w);
                }
                if skip {
                    forward_substitute4::<true>(ls, n, &mut four, start);
                } else {
                    forward_substitute4::<false>(ls, n, &mut four, start);
                }
                let same = four
                    .iter()
                    .zip(&wants)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "four columns: n {n}, start {start}, skip {skip}");
            }
        }
    }
}

#[test]
fn lower_inverse_by_four_columns_matches_one_by_one_bit_for_bit() {
    let mut rng = SplitMix64::new(31);
    for n in [1, 3, 4, 6, 9, 17] {
        let chol = factor_spd(&spd(n, &mut rng)).unwrap();
        let ls = chol.l().as_slice();
        let mut got = vec![7.0; n * n];
        lower_inverse_into(chol.l(), &mut got);
        let mut want = vec![0.0; n * n];
        for (j, column) in want.chunks_exact_mut(n).enumerate() {
            column[j] = 1.0;
            forward_substitute::<false>(ls, n, column, j);
        }
        let same = got
            .iter()
            .zip(&want)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "n {n}");
    }
}

#[test]
fn dots4_gives_dot_bits_for_every_length() {
    let mut rng = SplitMix64::new(8);
    for len in 0..23 {
        let a: Vec<f64> = (0..len).map(|_| rng.symmetric()).collect();
        let bs: Vec<Vec<f64>> = (0..4)
            .map(|_| (0..len).map(|_| rng.symmetric()).collect())
            .collect();
        let got = dots4(&a, [&bs[0], &bs[1], &bs[2], &bs[3]]);
        for k in 0..4 {
            assert_eq!(got[k].to_bits(), dot(&bs[k], &a).to_bits(), "len {len}");
        }
    }
}

/// The blocked triangular products give the plain loops' bits (one
/// dot per entry, as the wasm build had them).
#[test]
fn blocked_triangular_products_match_the_plain_loops_bit_for_bit() {
    let mut rng = SplitMix64::new(13);
    for (n, d) in [(1, 1), (3, 2), (4, 5), (9, 7), (17, 4), (30, 11)] {
        let k = spd(n, &mut rng);
        let chol = factor_spd(&k).unwrap();
        let yhat = DMatrix::from_fn(n, d, |_, _| rng.symmetric());
        let mut l_inv_yhat = yhat.clone();
        solve_lower_in_place(chol.l(), &mut l_inv_yhat);
        let mut tri = ProductScratch::default();
        g_and_b_into(
            chol.l(),
            &l_inv_yhat,
            &yhat,
            d as f64,
            ProductForm::Triangular,
            &mut tri,
        );
        let mut l_inv = vec![0.0; n * n];
        lower_inverse_into(chol.l(), &mut l_inv);
        let mut b = l_inv_yhat.clone();
        solve_upper_transposed_in_place(chol.l(), &mut b);
        let b_rows = b.transpose();
        let br = b_rows.as_slice();
        for j in 0..n {
            for i in j..n {
                let ci = &l_inv[i * n..(i + 1) * n];
                let cj = &l_inv[j * n..(j + 1) * n];
                let a_ij = dot(&ci[i..], &cj[i..]);
                let bb = dot(&br[i * d..(i + 1) * d], &br[j * d..(j + 1) * d]);
                let want = 0.5 * d as f64 * a_ij - 0.5 * bb;
                assert_eq!(tri.g[(i, j)].to_bits(), want.to_bits(), "n {n} ({i}, {j})");
            }
        }
    }
}

/// The wasm form (`Triangular`) gives the native form's G (lower
/// triangle) and B within 1e-12 of their largest entries, so the
/// native gradient tests vouch for both.
#[test]
fn triangular_and_gemm_forms_agree() {
    let mut rng = SplitMix64::new(5);
    let (n, d) = (31, 7);
    let k = spd(n, &mut rng);
    let chol = factor_spd(&k).unwrap();
    let yhat = DMatrix::from_fn(n, d, |_, _| rng.symmetric());
    let mut l_inv_yhat = yhat.clone();
    solve_lower_in_place(chol.l(), &mut l_inv_yhat);
    let mut gemm = ProductScratch::default();
    g_and_b_into(
        chol.l(),
        &l_inv_yhat,
        &yhat,
        d as f64,
        ProductForm::Gemm,
        &mut gemm,
    );
    let (g_gemm, b_gemm) = (&gemm.g, &gemm.b);
    let mut tri = ProductScratch::default();
    // A reused buffer with stale contents gives the same products.
    for _ in 0..2 {
        g_and_b_into(
            chol.l(),
            &l_inv_yhat,
            &yhat,
            d as f64,
            ProductForm::Triangular,
            &mut tri,
        );
    }
    let (g_tri, b_tri) = (&tri.g, &tri.b);
    assert!((b_gemm - b_tri).amax() <= 1e-12 * b_gemm.amax());
    let scale = g_gemm.amax();
    for j in 0..n {
        for i in j..n {
            let gap = (g_gemm[(i, j)] - g_tri[(i, j)]).abs();
            assert!(gap <= 1e-12 * scale, "({i}, {j}): {gap:e}");
        }
    }
}
