//! Seeded randomness: one ChaCha8 stream per (seed, purpose, index), so the noise of frame k
//! never depends on what other frames drew, and plain conversions (uniform, Gaussian by
//! Box–Muller) written here so no library's sampling algorithm can change our bytes.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a random stream is for; the discriminant is part of the stream's seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    SceneLayout = 1,
    SensorNoise = 2,
}

/// The stream for `purpose` and `index` (a frame index, or 0) under `seed`.
pub fn stream(seed: u64, purpose: Purpose, index: u64) -> Rng {
    let mut state = 0x6169_7266_6172_0000; // "airfar"
    let mut key = [0u8; 32];
    for (chunk, word) in key
        .chunks_exact_mut(8)
        .zip([seed, purpose as u64, index, 0x5eed])
    {
        // An odd multiplier is a bijection, so distinct words always give distinct states.
        state = splitmix64(state ^ word.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        chunk.copy_from_slice(&state.to_le_bytes());
    }
    Rng(ChaCha8Rng::from_seed(key))
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A seeded generator with the few draws the simulator needs.
pub struct Rng(ChaCha8Rng);

impl Rng {
    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn between(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform integer in [0, n); n must be positive.
    pub fn below(&mut self, n: u64) -> u64 {
        // Multiply-shift: bias below 2^-64 · n, irrelevant for scene layout.
        ((u128::from(self.0.next_u64()) * u128::from(n)) >> 64) as u64
    }

    /// True with probability p.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A standard normal sample by Box–Muller (two uniforms, the cosine branch).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.unit(); // (0, 1]: ln stays finite
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_by_seed_purpose_and_index_and_repeat_exactly() {
        let first = |(s, p, i)| stream(s, p, i).unit();
        let base = (1, Purpose::SensorNoise, 7);
        assert_eq!(first(base), first(base));
        for other in [
            (1, Purpose::SensorNoise, 8),
            (2, Purpose::SensorNoise, 7),
            (1, Purpose::SceneLayout, 7),
        ] {
            assert_ne!(first(base), first(other), "{other:?}");
        }
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let mut rng = stream(3, Purpose::SensorNoise, 0);
        let n = 20_000;
        let samples: Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.05, "variance {var}");
    }

    #[test]
    fn below_stays_in_range() {
        let mut rng = stream(0, Purpose::SceneLayout, 0);
        assert!((0..1000).all(|_| rng.below(7) < 7));
    }
}
