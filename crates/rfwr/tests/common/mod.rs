//! Helpers shared by the integration tests: seeded inputs and a trained model.

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test
#![allow(dead_code)] // each test file uses a subset

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rfwr::{Metric, Rfwr, RfwrBuilder};

/// A seeded generator, so every test sees the same inputs on every run.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A point uniform in the box `[low, high]`.
pub fn uniform(rng: &mut ChaCha8Rng, low: &[f64], high: &[f64]) -> Vec<f64> {
    low.iter()
        .zip(high)
        .map(|(l, h)| rng.random_range(*l..*h))
        .collect()
}

/// A smooth test target with `n_out` outputs.
pub fn target(x: &[f64], n_out: usize) -> Vec<f64> {
    (0..n_out)
        .map(|o| {
            x.iter()
                .enumerate()
                .map(|(i, xi)| ((i + o + 1) as f64 * xi).sin() + 0.3 * xi * xi)
                .sum()
        })
        .collect()
}

/// A model trained on `steps` seeded samples of [`target`] over `[-1, 1]^n_in`.
pub fn trained(n_in: usize, n_out: usize, metric: Metric, steps: usize, seed: u64) -> Rfwr {
    let mut model = RfwrBuilder::new(n_in, n_out, metric)
        .forgetting(0.995)
        .update_cutoff(0.0)
        .build()
        .unwrap();
    let mut rng = rng(seed);
    let mut before = vec![0.0; n_out];
    let (low, high) = (vec![-1.0; n_in], vec![1.0; n_in]);
    for _ in 0..steps {
        let x = uniform(&mut rng, &low, &high);
        model.update(&x, &target(&x, n_out), &mut before).unwrap();
    }
    model
}

/// A 4×4 full SPD metric with off-diagonal coupling.
pub fn full_metric_4d() -> Metric {
    Metric::Full(vec![
        6.0, 1.0, 0.5, 0.0, //
        1.0, 5.0, 0.0, -0.8, //
        0.5, 0.0, 4.0, 0.3, //
        0.0, -0.8, 0.3, 7.0,
    ])
}
