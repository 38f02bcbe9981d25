//! Dynamic time warping (the algorithm). The DTW phase matcher built on
//! it is [`crate::align::mgpm::dtw_means`]; the closure measure aligns
//! clips with it too.
//!
//! DTW (Sakoe & Chiba 1978) with steps (1,0), (0,1), (1,1):
//!   C(i, j) = d(i, j) + min(C(i−1, j), C(i, j−1), C(i−1, j−1)).
//! Ends: `Fixed` aligns both sequences whole; `OpenEnd` lets the second
//! stop anywhere; `Subsequence` matches the whole first sequence against
//! any contiguous stretch of the second (C(0, j) = d(0, j), free start and
//! end; Müller, "Information Retrieval for Music and Motion", §4.4).
//!
//! Depends on nothing else of the crate.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DtwEnds {
    Fixed,
    OpenEnd,
    Subsequence,
}

/// A warping path: pairs (i, j) in order, and its summed cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DtwPath {
    pub cost: f64,
    pub pairs: Vec<(usize, usize)>,
}

/// Aligns a sequence of length `n` with one of length `m` under the local
/// distance `dist(i, j)`. None if a sequence is empty or no finite path
/// exists (a distance was NaN or infinite everywhere).
pub fn dtw(
    n: usize,
    m: usize,
    ends: DtwEnds,
    mut dist: impl FnMut(usize, usize) -> f64,
) -> Option<DtwPath> {
    if n == 0 || m == 0 {
        return None;
    }
    let finite = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
    let mut cost = vec![f64::INFINITY; n * m];
    let at = |i: usize, j: usize| i * m + j;
    for i in 0..n {
        for j in 0..m {
            let local = finite(dist(i, j));
            let best_prev = if i == 0 && j == 0 {
                0.0
            } else if i == 0 {
                if ends == DtwEnds::Subsequence {
                    0.0
                } else {
                    cost[at(0, j - 1)]
                }
            } else if j == 0 {
                cost[at(i - 1, 0)]
            } else {
                cost[at(i - 1, j - 1)]
                    .min(cost[at(i - 1, j)])
                    .min(cost[at(i, j - 1)])
            };
            cost[at(i, j)] = local + best_prev;
        }
    }
    let end_j = match ends {
        DtwEnds::Fixed => m - 1,
        DtwEnds::OpenEnd | DtwEnds::Subsequence => (0..m)
            .min_by(|&a, &b| cost[at(n - 1, a)].total_cmp(&cost[at(n - 1, b)]))
            .unwrap_or(m - 1),
    };
    let total = cost[at(n - 1, end_j)];
    if !total.is_finite() {
        return None;
    }
    // Walk back along the cheapest predecessors; ties prefer the diagonal.
    let mut pairs = vec![(n - 1, end_j)];
    let (mut i, mut j) = (n - 1, end_j);
    while i > 0 || (j > 0 && ends != DtwEnds::Subsequence) {
        (i, j) = if i == 0 {
            (0, j - 1)
        } else if j == 0 {
            (i - 1, 0)
        } else {
            let diagonal = cost[at(i - 1, j - 1)];
            let up = cost[at(i - 1, j)];
            let left = cost[at(i, j - 1)];
            if diagonal <= up && diagonal <= left {
                (i - 1, j - 1)
            } else if up <= left {
                (i - 1, j)
            } else {
                (i, j - 1)
            }
        };
        pairs.push((i, j));
    }
    pairs.reverse();
    Some(DtwPath { cost: total, pairs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar_dtw(a: &[f64], b: &[f64], ends: DtwEnds) -> DtwPath {
        dtw(a.len(), b.len(), ends, |i, j| (a[i] - b[j]).abs()).unwrap()
    }

    #[test]
    fn dtw_of_identical_sequences_is_the_diagonal_at_zero_cost() {
        let a = [0.0, 1.0, 2.0, 1.0, 0.0];
        let path = scalar_dtw(&a, &a, DtwEnds::Fixed);
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.pairs, (0..5).map(|i| (i, i)).collect::<Vec<_>>());
    }

    #[test]
    fn dtw_absorbs_a_repeated_sample() {
        let a = [0.0, 1.0, 2.0, 3.0];
        let b = [0.0, 1.0, 1.0, 2.0, 3.0];
        let path = scalar_dtw(&a, &b, DtwEnds::Fixed);
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.pairs, vec![(0, 0), (1, 1), (1, 2), (2, 3), (3, 4)]);
    }

    #[test]
    fn subsequence_dtw_finds_the_embedded_stretch() {
        let query = [5.0, 6.0, 7.0];
        let long = [0.0, 0.0, 5.0, 6.0, 7.0, 0.0, 0.0];
        let path = scalar_dtw(&query, &long, DtwEnds::Subsequence);
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.pairs, vec![(0, 2), (1, 3), (2, 4)]);
    }

    #[test]
    fn open_end_dtw_stops_where_the_first_sequence_ends() {
        let a = [0.0, 1.0, 2.0];
        let b = [0.0, 1.0, 2.0, 9.0, 9.0];
        let path = scalar_dtw(&a, &b, DtwEnds::OpenEnd);
        assert_eq!(path.cost, 0.0);
        assert_eq!(path.pairs.last(), Some(&(2, 2)));
    }

    #[test]
    fn dtw_rejects_empty_and_all_nan_inputs() {
        assert!(dtw(0, 3, DtwEnds::Fixed, |_, _| 0.0).is_none());
        assert!(dtw(2, 3, DtwEnds::Fixed, |_, _| f64::NAN).is_none());
    }
}
