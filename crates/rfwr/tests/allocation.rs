//! Allocation follows eq. 8 exactly: a field is added at `x` if and only if the model has none
//! or `max_k a_k(x) < a_min`, counted on a stream that revisits and leaves covered regions.

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test

mod common;

use rfwr::{Metric, RfwrBuilder};

/// Independent count of eq. 8 on a stream: allocation depends only on the centres.
fn reference_centers(stream: &[Vec<f64>], metric_diag: &[f64], a_min: f64) -> Vec<Vec<f64>> {
    let mut centers: Vec<Vec<f64>> = Vec::new();
    for x in stream {
        let max_activation = centers
            .iter()
            .map(|c| {
                let q: f64 = (0..x.len())
                    .map(|i| metric_diag[i] * (x[i] - c[i]).powi(2))
                    .sum();
                (-0.5 * q).exp()
            })
            .fold(0.0_f64, f64::max);
        if centers.is_empty() || max_activation < a_min {
            centers.push(x.clone());
        }
    }
    centers
}

#[test]
fn field_count_and_centres_follow_eq_8_on_a_revisiting_stream() {
    let metric = [40.0, 10.0];
    let mut rng = common::rng(21);
    let mut stream = Vec::new();
    // Cover a small region, leave to a far one, come back, then wander over a wide box.
    for (low, high, n) in [
        ([-0.1, -0.1], [0.1, 0.1], 200),
        ([2.0, 2.0], [2.5, 3.0], 200),
        ([-0.1, -0.1], [0.1, 0.1], 200),
        ([-1.0, -1.0], [3.0, 3.0], 400),
    ] {
        for _ in 0..n {
            stream.push(common::uniform(&mut rng, &low, &high));
        }
    }
    let a_min = (-0.5_f64).exp();
    let mut model = RfwrBuilder::new(2, 1, Metric::Diagonal(metric.to_vec()))
        .build()
        .unwrap();
    let mut before = [0.0];
    let mut counts = Vec::new();
    for x in &stream {
        model.update(x, &[x[0] + x[1]], &mut before).unwrap();
        counts.push(model.n_rf());
    }
    let expected = reference_centers(&stream, &metric, a_min);
    assert_eq!(model.n_rf(), expected.len());
    assert_eq!(model.centers(), expected.concat());
    // The return to the first region allocated nothing new.
    assert_eq!(counts[399], counts[599]);
    assert!(counts[199] < counts[399]);
}

#[test]
fn threshold_is_strict_at_a_min() {
    // With D = 1 in 1-D, a(x) = exp(−x²/2): a(1) = exp(−½) = a_min exactly, so x = 1 is covered.
    let mut model = RfwrBuilder::new(1, 1, Metric::Diagonal(vec![1.0]))
        .build()
        .unwrap();
    let mut before = [0.0];
    model.update(&[0.0], &[1.0], &mut before).unwrap();
    model.update(&[1.0], &[1.0], &mut before).unwrap();
    assert_eq!(model.n_rf(), 1);
    model.update(&[-1.000_001], &[1.0], &mut before).unwrap();
    assert_eq!(model.n_rf(), 2);
}

#[test]
fn allocated_field_starts_at_the_current_prediction() {
    let mut model = RfwrBuilder::new(1, 1, Metric::Diagonal(vec![1.0]))
        .update_cutoff(0.0)
        .build()
        .unwrap();
    let mut before = [0.0];
    for _ in 0..20 {
        model.update(&[0.0], &[3.0], &mut before).unwrap();
    }
    let mut expected = [0.0];
    model.predict(&[1.5], &mut expected).unwrap();
    model.update(&[1.5], &[3.0], &mut before).unwrap();
    assert_eq!(
        before, expected,
        "update returns the prediction before the update"
    );
    assert_eq!(model.n_rf(), 2);
    let w = model.field_weights(1).unwrap();
    assert_eq!(w[0], 0.0, "slope 0 before its own update");
    assert_eq!(model.field_p(1).unwrap().len(), 4);
}

#[test]
fn grid_centres_are_linspace_products() {
    let mut model = RfwrBuilder::new(2, 1, Metric::Diagonal(vec![2500.0, 90.0]))
        .build()
        .unwrap();
    model
        .add_grid(&[-0.2, -1.0], &[0.2, 1.0], &[20, 20])
        .unwrap();
    assert_eq!(model.n_rf(), 400);
    let d = rfwr::linspace(-0.2, 0.2, 20);
    let d_dot = rfwr::linspace(-1.0, 1.0, 20);
    assert_eq!(&model.centers()[..4], &[d[0], d_dot[0], d[0], d_dot[1]]);
    assert_eq!(&model.centers()[798..], &[d[19], d_dot[19]]);
    assert!(model.add_grid(&[0.0], &[1.0], &[3]).is_err());
    assert_eq!(model.n_rf(), 400, "a failed add_grid adds nothing");
}
