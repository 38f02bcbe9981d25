//! The crate's one seeded generator: SplitMix64. Every seeded draw (trial
//! orders, the stability checks' perturbations, bench and test data) comes
//! from it, so a seed means the same numbers on every platform, native and
//! wasm, and in any language that reimplements these few lines. Part of the
//! lowest layer: it uses nothing of the crate.

/// SplitMix64 (Steele, Lea & Flood 2014, as in Vigna's reference code):
///
///   state += 0x9E3779B97F4A7C15
///   z = state; z = (z ^ z>>30) * 0xBF58476D1CE4E5B9
///   z = (z ^ z>>27) * 0x94D049BB133111EB; return z ^ z>>31
///
/// Chosen because it is tiny, has no bad seeds and is easy to reimplement
/// in JS (BigInt) or any analysis language to check an order.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`: the 53 high bits of the next draw.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[-1, 1)`.
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }

    /// Uniform in `0..bound` (bound > 0) by Lemire's multiply-shift with
    /// rejection, so no index is favoured.
    pub fn below(&mut self, bound: u64) -> u64 {
        let threshold = bound.wrapping_neg() % bound;
        loop {
            let product = (self.next_u64() as u128) * (bound as u128);
            if (product as u64) >= threshold {
                return (product >> 64) as u64;
            }
        }
    }
}

/// A closure of [`SplitMix64::symmetric`] draws from `seed`: the seeded
/// noise of tests and benches.
pub fn symmetric_draws(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = SplitMix64::new(seed);
    move || rng.symmetric()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // Vigna's splitmix64.c seeded with 1234567: first outputs.
        let mut rng = SplitMix64::new(1_234_567);
        let want = [
            6_457_827_717_110_365_317u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
        ];
        for w in want {
            assert_eq!(rng.next_u64(), w);
        }
    }

    #[test]
    fn uniform_draws_stay_in_their_ranges_and_spread() {
        let mut rng = SplitMix64::new(7);
        let draws: Vec<f64> = (0..10_000).map(|_| rng.symmetric()).collect();
        assert!(draws.iter().all(|&x| (-1.0..1.0).contains(&x)));
        let mean = draws.iter().sum::<f64>() / draws.len() as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!(draws.iter().any(|&x| x < -0.99) && draws.iter().any(|&x| x > 0.99));
    }
}
