//! The MGPM's two O(N²) passes over row pairs, on plain slices and by
//! motion block: building the kernel (K and R, lower triangles) and the
//! gradient's pair sums (∂L/∂ln γ, the style sums P, ∂L/∂φ), method.md
//! §1.6.
//!
//! Why blocks: rows are grouped by motion (`MgpmData` pushes them motion
//! by motion), so in column j the rows of one motion are a contiguous run
//! sharing one style-gram value ξ_m(i)ᵀ ξ_m(j). Per run the loops read
//! contiguous slices with no index lookups or bounds checks, and the
//! elementwise parts vectorise (natively compiled for AVX2 when the CPU
//! has it; in wasm with simd128).
//!
//! Why the sums keep their order: the real-walk fits are sensitive to
//! rounding (tests/filter_real_walks.rs, tests/mgpm_fixture.rs), so every
//! value here is formed by the same operations in the same order as the
//! plain pair loop (column j ascending, row i ascending, the same
//! expression trees): ∂L/∂ln γ, each P entry and each ∂L/∂φ_j are running
//! sums in that order. The results are the same bits; the unit tests
//! compare them with that plain loop.

use crate::motion::simd::avx2_dispatch;
use nalgebra::DMatrix;

/// Runs of consecutive rows of one motion, in row order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct MotionRuns {
    /// (first row, one past the last row, motion).
    runs: Vec<(usize, usize, usize)>,
}

impl MotionRuns {
    pub fn of(motion_of_row: &[usize]) -> MotionRuns {
        let mut runs: Vec<(usize, usize, usize)> = Vec::new();
        for (row, &m) in motion_of_row.iter().enumerate() {
            match runs.last_mut() {
                Some(last) if last.2 == m => last.1 = row + 1,
                _ => runs.push((row, row + 1, m)),
            }
        }
        MotionRuns { runs }
    }

    /// The runs' parts at or below row `from`: (first, end, motion).
    fn from(&self, from: usize) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.runs
            .iter()
            .filter(move |r| r.1 > from)
            .map(move |&(start, end, m)| (start.max(from), end, m))
    }
}

/// Phase inputs of one evaluation: per-row cos φ and sin φ, and γ.
pub(crate) struct Phases<'a> {
    pub cos_phi: &'a [f64],
    pub sin_phi: &'a [f64],
    pub gamma: f64,
}

avx2_dispatch! {
    /// Fills the lower triangles (diagonal included) of `r` with
    /// R_ij = exp(−γ(1 − cos(φ_i − φ_j))) and of `k` with
    /// K_ij = ξ_m(i)ᵀ ξ_m(j) R_ij + β⁻¹[i = j]; both N × N column-major.
    /// Entries above the diagonal are not touched.
    pub(crate) fn build_kernel(
        runs: &MotionRuns,
        motion_of_row: &[usize],
        phases: &Phases,
        inv_beta: f64,
        gram: &DMatrix<f64>,
        r: &mut [f64],
        k: &mut [f64],
    ) {
        let n = motion_of_row.len();
        let (cos_phi, sin_phi, gamma) = (phases.cos_phi, phases.sin_phi, phases.gamma);
        for j in 0..n {
            let mj = motion_of_row[j];
            let (cj, sj) = (cos_phi[j], sin_phi[j]);
            let r_col = &mut r[j * n + j..(j + 1) * n];
            // cos(φ_i − φ_j) from per-row cos and sin: N² products, N trig
            // calls. Then one exp pass over the column (`kernel_exp_in_place`:
            // fastexp in wasm, libm natively).
            for ((r_ij, c), s) in r_col.iter_mut().zip(&cos_phi[j..]).zip(&sin_phi[j..]) {
                *r_ij = -gamma * (1.0 - (c * cj + s * sj));
            }
            super::products::kernel_exp_in_place(r_col);
            let r_col = &r[j * n..(j + 1) * n];
            let k_col = &mut k[j * n..(j + 1) * n];
            for (first, end, mi) in runs.from(j) {
                let style = gram[(mi, mj)];
                for (k_ij, r_ij) in k_col[first..end].iter_mut().zip(&r_col[first..end]) {
                    *k_ij = style * r_ij;
                }
            }
            k_col[j] += inv_beta;
        }
    }
}

/// What the pair pass adds up: ∂L/∂ln γ before its prior term, the style
/// sums P_ab = Σ_{m(i)=a, m(j)=b} G_ij R_ij (M × M, symmetric) and
/// ∂L/∂φ_n per row.
pub(crate) struct PairSums<'a> {
    pub d_ln_gamma: f64,
    pub p: &'a mut DMatrix<f64>,
    pub d_phi: &'a mut [f64],
}

avx2_dispatch! {
    /// Adds the pair sums over the lower triangles of `g` (∂L/∂K) and `r`
    /// (N × N column-major) to `out`, whose `p` and `d_phi` start at zero.
    /// Each off-diagonal pair stands for itself and its mirror image.
    pub(crate) fn pair_sums(
        runs: &MotionRuns,
        motion_of_row: &[usize],
        phases: &Phases,
        gram: &DMatrix<f64>,
        g: &[f64],
        r: &[f64],
        out: &mut PairSums,
    ) {
        let n = motion_of_row.len();
        let (cos_phi, sin_phi, gamma) = (phases.cos_phi, phases.sin_phi, phases.gamma);
        let mut d_ln_gamma = out.d_ln_gamma;
        for j in 0..n {
            let mj = motion_of_row[j];
            out.p[(mj, mj)] += g[j * n + j] * r[j * n + j];
            let (cj, sj) = (cos_phi[j], sin_phi[j]);
            let (head, tail) = out.d_phi.split_at_mut(j + 1);
            let mut d_phi_j = head[j];
            let g_col = &g[j * n..(j + 1) * n];
            let r_col = &r[j * n..(j + 1) * n];
            for (first, end, mi) in runs.from(j + 1) {
                let style = gram[(mi, mj)];
                // P_ab and P_ba take the same terms in the same order, so one
                // running sum serves both; a diagonal block takes each term
                // twice (pair and mirror).
                let mut p_acc = out.p[(mi, mj)];
                let same = mi == mj;
                let rows = first..end;
                let pairs = g_col[rows.clone()]
                    .iter()
                    .zip(&r_col[rows.clone()])
                    .zip(cos_phi[rows.clone()].iter().zip(&sin_phi[rows.clone()]))
                    .zip(&mut tail[first - j - 1..end - j - 1]);
                for (((&g_ij, &r_ij), (&ci, &si)), d_phi_i) in pairs {
                    let kf = style * r_ij;
                    let cos_diff = ci * cj + si * sj;
                    let sin_diff = si * cj - ci * sj;
                    d_ln_gamma += 2.0 * g_ij * kf * (-gamma * (1.0 - cos_diff));
                    let gr = g_ij * r_ij;
                    p_acc += gr;
                    if same {
                        p_acc += gr;
                    }
                    let dphi = 2.0 * g_ij * kf * (-gamma * sin_diff);
                    *d_phi_i += dphi;
                    d_phi_j -= dphi;
                }
                out.p[(mi, mj)] = p_acc;
                if !same {
                    out.p[(mj, mi)] = p_acc;
                }
            }
            head[j] = d_phi_j;
        }
        out.d_ln_gamma = d_ln_gamma;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::rng::SplitMix64;

    /// The plain pair loop (as model.rs had it) the blocked pass must
    /// reproduce bit for bit.
    fn plain(
        motion_of_row: &[usize],
        phases: &Phases,
        gram: &DMatrix<f64>,
        g: &DMatrix<f64>,
        r: &DMatrix<f64>,
    ) -> (f64, DMatrix<f64>, Vec<f64>) {
        let n = motion_of_row.len();
        let (c, s, gamma) = (phases.cos_phi, phases.sin_phi, phases.gamma);
        let mut d_ln_gamma = 0.0;
        let mut p = DMatrix::<f64>::zeros(gram.nrows(), gram.nrows());
        let mut d_phi = vec![0.0; n];
        for j in 0..n {
            let mj = motion_of_row[j];
            p[(mj, mj)] += g[(j, j)] * r[(j, j)];
            for i in (j + 1)..n {
                let mi = motion_of_row[i];
                let kf = gram[(mi, mj)] * r[(i, j)];
                let cos_diff = c[i] * c[j] + s[i] * s[j];
                let sin_diff = s[i] * c[j] - c[i] * s[j];
                d_ln_gamma += 2.0 * g[(i, j)] * kf * (-gamma * (1.0 - cos_diff));
                let gr = g[(i, j)] * r[(i, j)];
                p[(mi, mj)] += gr;
                p[(mj, mi)] += gr;
                let dphi = 2.0 * g[(i, j)] * kf * (-gamma * sin_diff);
                d_phi[i] += dphi;
                d_phi[j] -= dphi;
            }
        }
        (d_ln_gamma, p, d_phi)
    }

    fn bits(values: &[f64]) -> Vec<u64> {
        values.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn blocked_passes_match_the_plain_loops_bit_for_bit() {
        let mut rng = SplitMix64::new(17);
        // Runs of several lengths; motion 1 appears twice (a run split).
        let motion_of_row: Vec<usize> = [(0usize, 13usize), (1, 7), (2, 1), (1, 9), (3, 22)]
            .iter()
            .flat_map(|&(m, len)| std::iter::repeat_n(m, len))
            .collect();
        let n = motion_of_row.len();
        let phi: Vec<f64> = (0..n).map(|_| 3.0 * rng.symmetric()).collect();
        let cos_phi: Vec<f64> = phi.iter().map(|p| p.cos()).collect();
        let sin_phi: Vec<f64> = phi.iter().map(|p| p.sin()).collect();
        let phases = Phases {
            cos_phi: &cos_phi,
            sin_phi: &sin_phi,
            gamma: 1.7,
        };
        let xi = DMatrix::from_fn(4, 2, |_, _| rng.symmetric());
        let gram = &xi * xi.transpose();
        let runs = MotionRuns::of(&motion_of_row);
        let (mut r, mut k) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        build_kernel(
            &runs,
            &motion_of_row,
            &phases,
            0.25,
            &gram,
            r.as_mut_slice(),
            k.as_mut_slice(),
        );
        for j in 0..n {
            for i in j..n {
                let e = -phases.gamma * (1.0 - (cos_phi[i] * cos_phi[j] + sin_phi[i] * sin_phi[j]));
                let mut want_r = [e];
                crate::align::mgpm::products::kernel_exp_in_place(&mut want_r);
                let want_r = want_r[0];
                let mut want_k = gram[(motion_of_row[i], motion_of_row[j])] * want_r;
                if i == j {
                    want_k += 0.25;
                }
                assert_eq!(r[(i, j)].to_bits(), want_r.to_bits(), "R ({i}, {j})");
                assert_eq!(k[(i, j)].to_bits(), want_k.to_bits(), "K ({i}, {j})");
            }
        }
        let g = DMatrix::from_fn(n, n, |_, _| rng.symmetric());
        let (want_gamma, want_p, want_phi) = plain(&motion_of_row, &phases, &gram, &g, &r);
        let mut p = DMatrix::zeros(4, 4);
        let mut d_phi = vec![0.0; n];
        let mut out = PairSums {
            d_ln_gamma: 0.0,
            p: &mut p,
            d_phi: &mut d_phi,
        };
        pair_sums(
            &runs,
            &motion_of_row,
            &phases,
            &gram,
            g.as_slice(),
            r.as_slice(),
            &mut out,
        );
        assert_eq!(out.d_ln_gamma.to_bits(), want_gamma.to_bits());
        assert_eq!(bits(p.as_slice()), bits(want_p.as_slice()));
        assert_eq!(bits(&d_phi), bits(&want_phi));
    }

    #[test]
    fn runs_split_where_the_motion_changes() {
        let runs = MotionRuns::of(&[0, 0, 1, 1, 1, 0, 2]);
        assert_eq!(runs.runs, vec![(0, 2, 0), (2, 5, 1), (5, 6, 0), (6, 7, 2)]);
        let tail: Vec<_> = runs.from(3).collect();
        assert_eq!(tail, vec![(3, 5, 1), (5, 6, 0), (6, 7, 2)]);
        assert!(MotionRuns::of(&[]).runs.is_empty());
    }
}
