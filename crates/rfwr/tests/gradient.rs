//! `gradient` is the exact Jacobian of `predict`: it matches central finite differences, for
//! diagonal and full metrics, 2-D and 4-D inputs, 1- and 2-D outputs, near and far from centres.

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test

mod common;

use rfwr::{Metric, Rfwr};

fn check_against_finite_differences(model: &Rfwr, points: &[Vec<f64>]) {
    let (n_in, n_out) = (model.n_in(), model.n_out());
    let step = 1e-6;
    for x in points {
        let mut jacobian = vec![0.0; n_out * n_in];
        model.gradient(x, &mut jacobian).unwrap();
        let mut value = vec![0.0; n_out];
        let mut jacobian_again = vec![0.0; n_out * n_in];
        model
            .predict_with_gradient(x, &mut value, &mut jacobian_again)
            .unwrap();
        assert_eq!(jacobian, jacobian_again);
        let mut predicted = vec![0.0; n_out];
        model.predict(x, &mut predicted).unwrap();
        assert_eq!(value, predicted, "value must be bit-identical to predict");

        let scale = jacobian.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n_in {
            let (mut plus, mut minus) = (x.clone(), x.clone());
            plus[i] += step;
            minus[i] -= step;
            let (mut y_plus, mut y_minus) = (vec![0.0; n_out], vec![0.0; n_out]);
            model.predict(&plus, &mut y_plus).unwrap();
            model.predict(&minus, &mut y_minus).unwrap();
            for o in 0..n_out {
                let numeric = (y_plus[o] - y_minus[o]) / (2.0 * step);
                let exact = jacobian[o * n_in + i];
                assert!(
                    (numeric - exact).abs() <= 1e-6 * scale,
                    "d out{o}/d x{i} at {x:?}: exact {exact}, finite difference {numeric}"
                );
            }
        }
    }
}

fn test_points(n_in: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = common::rng(seed);
    let mut points: Vec<Vec<f64>> = (0..40)
        .map(|_| common::uniform(&mut rng, &vec![-1.2; n_in], &vec![1.2; n_in]))
        .collect();
    points.push(vec![3.0; n_in]);
    points
}

#[test]
fn two_inputs_one_output_diagonal_metric() {
    let model = common::trained(2, 1, Metric::Diagonal(vec![25.0, 9.0]), 3000, 1);
    assert!(model.n_rf() > 10);
    check_against_finite_differences(&model, &test_points(2, 2));
}

#[test]
fn two_inputs_two_outputs_full_metric() {
    let metric = Metric::Full(vec![20.0, 6.0, 6.0, 12.0]);
    let model = common::trained(2, 2, metric, 3000, 3);
    check_against_finite_differences(&model, &test_points(2, 4));
}

#[test]
fn four_inputs_two_outputs_full_metric() {
    let model = common::trained(4, 2, common::full_metric_4d(), 4000, 5);
    assert!(model.n_rf() > 10);
    check_against_finite_differences(&model, &test_points(4, 6));
}

#[test]
fn empty_model_has_zero_value_and_gradient() {
    let model = rfwr::RfwrBuilder::new(2, 1, Metric::Diagonal(vec![1.0, 1.0]))
        .build()
        .unwrap();
    let mut jacobian = [1.0; 2];
    model.gradient(&[0.5, 0.5], &mut jacobian).unwrap();
    assert_eq!(jacobian, [0.0, 0.0]);
}
