//! One receptive field: the recursive update (eq. 6-7) equals the batch weighted least-squares
//! solution with the prior `P0 = p0·I` (λ = 1), and the exponentially weighted one (λ < 1).

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test

mod common;

use nalgebra::{DMatrix, DVector};
use rfwr::{Metric, RfwrBuilder};

/// Batch solution of `min Σ_i λ^(n−i) a_i |y_i − Wᵀ x̃_i|² + λⁿ tr(Wᵀ P0⁻¹ W)` (the prior mean
/// is `W0 = 0` for a first field) and the matching `P = (λⁿ P0⁻¹ + Σ λ^(n−i) a_i x̃ x̃ᵀ)⁻¹`.
fn batch_solution(
    samples: &[(Vec<f64>, Vec<f64>)],
    center: &[f64],
    metric_diag: &[f64],
    forgetting: f64,
    p0: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n_aug = center.len() + 1;
    let n_out = samples[0].1.len();
    let n = samples.len() as i32;
    let mut information = DMatrix::<f64>::identity(n_aug, n_aug) * (forgetting.powi(n) / p0);
    let mut moment = DMatrix::<f64>::zeros(n_aug, n_out);
    for (i, (x, y)) in samples.iter().enumerate() {
        let d: Vec<f64> = x.iter().zip(center).map(|(xi, ci)| xi - ci).collect();
        let q: f64 = d.iter().zip(metric_diag).map(|(di, m)| m * di * di).sum();
        let a = (-0.5 * q).exp();
        let discount = forgetting.powi(n - 1 - i as i32);
        let mut x_aug = DVector::from_vec(d);
        x_aug = x_aug.push(1.0);
        information += &x_aug * x_aug.transpose() * (a * discount);
        moment += &x_aug * DVector::from_vec(y.clone()).transpose() * (a * discount);
    }
    let p = information.try_inverse().unwrap();
    (&p * moment, p)
}

fn check_recursive_equals_batch(forgetting: f64) {
    let center = [0.2, -0.1];
    let metric = [3.0, 5.0];
    let p0 = 1e4;
    let mut model = RfwrBuilder::new(2, 2, Metric::Diagonal(metric.to_vec()))
        .forgetting(forgetting)
        .p0(p0)
        .update_cutoff(0.0)
        .build()
        .unwrap();
    model.add_rf(&center).unwrap();
    let mut rng = common::rng(11);
    let mut samples = Vec::new();
    let mut before = [0.0; 2];
    while samples.len() < 300 {
        // Stay where the field is active above a_min, so eq. 8 never allocates a second field.
        let x = common::uniform(&mut rng, &[-0.3, -0.5], &[0.7, 0.3]);
        let q: f64 = (0..2).map(|i| metric[i] * (x[i] - center[i]).powi(2)).sum();
        if q > 0.95 {
            continue;
        }
        let y = vec![
            1.5 * x[0] - 0.4 * x[1] + 0.1,
            (3.0 * x[0]).sin() + x[1] * x[1],
        ];
        model.update(&x, &y, &mut before).unwrap();
        samples.push((x, y));
    }
    assert_eq!(model.n_rf(), 1);
    let (w_batch, p_batch) = batch_solution(&samples, &center, &metric, forgetting, p0);
    let w = model.field_weights(0).unwrap();
    for (got, want) in w.iter().zip(w_batch.iter_row_major()) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "W: recursive {got} vs batch {want}"
        );
    }
    let p = model.field_p(0).unwrap();
    for (got, want) in p.iter().zip(p_batch.iter_row_major()) {
        assert!(
            (got - want).abs() <= 1e-9 * p_batch.amax(),
            "P: recursive {got} vs batch {want}"
        );
    }
}

/// Row-major iteration over an nalgebra matrix (its storage is column-major).
trait RowMajor {
    fn iter_row_major(&self) -> Vec<f64>;
}

impl RowMajor for DMatrix<f64> {
    fn iter_row_major(&self) -> Vec<f64> {
        self.transpose().iter().copied().collect()
    }
}

#[test]
fn without_forgetting_recursive_equals_batch_weighted_least_squares() {
    check_recursive_equals_batch(1.0);
}

#[test]
fn with_forgetting_recursive_equals_exponentially_weighted_least_squares() {
    check_recursive_equals_batch(0.98);
}
