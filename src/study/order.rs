//! Trial order per participant: practice trials first in their listed
//! order, then the rest shuffled from the participant's recorded seed or
//! taken from a balanced Latin square row. Deterministic everywhere (wasm
//! and native give the same order for the same seed), so an order can be
//! rebuilt from the data alone.

use super::design::{Ordering, StudyDesign};

/// The crate's seeded generator, here because trial orders were its first
/// use (and `study::order::SplitMix64` is what analysis code names).
pub use crate::motion::rng::SplitMix64;

/// Fisher–Yates shuffle drawing `j` uniform in `0..=i` for i from the end.
pub fn shuffle<T>(items: &mut [T], rng: &mut SplitMix64) {
    for i in (1..items.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        items.swap(i, j);
    }
}

/// Row `row` of a balanced Latin square of order `n` (Williams 1949). For
/// even n the first row is 0, 1, n-1, 2, n-2, ... and row r adds r mod n:
/// each item appears once per position over n rows and each item directly
/// follows every other exactly once. For odd n no such n-row square exists;
/// rows n..2n are the first n reversed, which balances carry-over over 2n
/// rows (each ordered pair adjacent exactly twice). `row` wraps.
pub fn williams_row(n: usize, row: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let period = if n % 2 == 0 { n } else { 2 * n };
    let row = row % period;
    let first: Vec<usize> = (0..n)
        .map(|j| {
            if j % 2 == 1 {
                j.div_ceil(2)
            } else {
                (n - j / 2) % n
            }
        })
        .collect();
    let shift = row % n;
    let mut out: Vec<usize> = first.iter().map(|v| (v + shift) % n).collect();
    if row >= n {
        out.reverse();
    }
    out
}

/// Number of rows after which a Williams square of order n repeats.
pub fn williams_period(n: usize) -> usize {
    if n % 2 == 0 {
        n
    } else {
        2 * n
    }
}

/// Indices into `design.stimuli` in presentation order for one participant.
/// `seed` matters only for [`Ordering::Random`], `participant_index` only for
/// [`Ordering::LatinSquare`]; both go into every response row.
pub fn order_for_participant(
    design: &StudyDesign,
    participant_index: u32,
    seed: u32,
) -> Vec<usize> {
    let practice: Vec<usize> = (0..design.stimuli.len())
        .filter(|&i| design.stimuli[i].practice)
        .collect();
    let mut main: Vec<usize> = (0..design.stimuli.len())
        .filter(|&i| !design.stimuli[i].practice)
        .collect();
    match design.ordering {
        Ordering::Fixed => {}
        Ordering::Random => shuffle(&mut main, &mut SplitMix64::new(seed as u64)),
        Ordering::LatinSquare => {
            let row = williams_row(main.len(), participant_index as usize);
            main = row.into_iter().map(|k| main[k]).collect();
        }
    }
    practice.into_iter().chain(main).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn below_stays_in_range_and_hits_every_value() {
        let mut rng = SplitMix64::new(7);
        let mut seen = [0usize; 6];
        for _ in 0..6000 {
            seen[rng.below(6) as usize] += 1;
        }
        // Binomial(6000, 1/6): sd ~ 29; 5 sd either side of 1000.
        assert!(seen.iter().all(|&c| (855..=1145).contains(&c)), "{seen:?}");
    }

    fn carry_over_counts(n: usize) -> Vec<Vec<usize>> {
        let mut counts = vec![vec![0usize; n]; n];
        for r in 0..williams_period(n) {
            let row = williams_row(n, r);
            for w in row.windows(2) {
                counts[w[0]][w[1]] += 1;
            }
        }
        counts
    }

    #[test]
    fn williams_square_is_latin_and_carry_over_balanced() {
        for n in 2..=13 {
            let period = williams_period(n);
            for r in 0..period {
                let mut row = williams_row(n, r);
                row.sort_unstable();
                assert_eq!(
                    row,
                    (0..n).collect::<Vec<_>>(),
                    "n {n} row {r} is a permutation"
                );
            }
            for pos in 0..n {
                let mut col: Vec<usize> = (0..n).map(|r| williams_row(n, r)[pos]).collect();
                col.sort_unstable();
                assert_eq!(
                    col,
                    (0..n).collect::<Vec<_>>(),
                    "n {n} column {pos} over the first n rows"
                );
            }
            let each = if n % 2 == 0 { 1 } else { 2 };
            let counts = carry_over_counts(n);
            for (a, row) in counts.iter().enumerate() {
                for (b, &count) in row.iter().enumerate() {
                    let want = if a == b { 0 } else { each };
                    assert_eq!(count, want, "n {n}: {a} -> {b}");
                }
            }
        }
    }

    #[test]
    fn williams_first_row_for_four_is_the_textbook_one() {
        assert_eq!(williams_row(4, 0), vec![0, 1, 3, 2]);
        assert_eq!(williams_row(4, 1), vec![1, 2, 0, 3]);
        assert_eq!(williams_row(4, 4), williams_row(4, 0));
    }
}
