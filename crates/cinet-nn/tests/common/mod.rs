//! Shared fixtures for the integration tests.
#![allow(dead_code)]

use cinet_nn::rng::SplitMix64;

/// `lens.len()` random sequences of the given lengths, values uniform in [-1, 1).
pub fn sequences(input: usize, lens: &[usize], seed: u64) -> Vec<Vec<f32>> {
    let mut rng = SplitMix64::new(seed);
    lens.iter().map(|&l| (0..l * input).map(|_| rng.symmetric(1.0) as f32).collect()).collect()
}

/// Alternating labels.
pub fn labels(n: usize) -> Vec<bool> {
    (0..n).map(|i| i % 3 != 1).collect()
}
