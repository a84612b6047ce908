//! Same update sequence, same model, bit for bit; a clone or a reloaded copy continues
//! identically; far from every centre the prediction stays finite and tends to the nearest field.

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test

mod common;

use rfwr::{Metric, Rfwr, RfwrBuilder};

#[test]
fn same_sequence_gives_bit_identical_models() {
    let a = common::trained(4, 2, common::full_metric_4d(), 2000, 9);
    let b = common::trained(4, 2, common::full_metric_4d(), 2000, 9);
    assert_eq!(a, b);
    assert_eq!(a.to_bytes().unwrap(), b.to_bytes().unwrap());
}

#[test]
fn reloaded_model_continues_identically() {
    let mut original = common::trained(2, 1, Metric::Diagonal(vec![25.0, 9.0]), 500, 3);
    let mut reloaded = Rfwr::from_bytes(&original.to_bytes().unwrap()).unwrap();
    let mut rng = common::rng(4);
    let (mut before_a, mut before_b) = ([0.0], [0.0]);
    for _ in 0..500 {
        let x = common::uniform(&mut rng, &[-1.0, -1.0], &[1.0, 1.0]);
        let y = common::target(&x, 1);
        original.update(&x, &y, &mut before_a).unwrap();
        reloaded.update(&x, &y, &mut before_b).unwrap();
        assert_eq!(before_a, before_b);
    }
    assert_eq!(original, reloaded);
}

#[test]
fn far_from_every_centre_the_nearest_field_in_the_metric_wins() {
    // D = diag(100, 1): the field at (0, 5) is 5 units from (0, 0) but only q = 25 away in the
    // metric along y, while (2, 0) is q = 400 away along x.
    let mut model = RfwrBuilder::new(2, 1, Metric::Diagonal(vec![100.0, 1.0]))
        .build()
        .unwrap();
    model.add_rf(&[2.0, 0.0]).unwrap();
    model.add_rf(&[0.0, 5.0]).unwrap();
    let mut before = [0.0];
    for _ in 0..50 {
        model.update(&[2.0, 0.0], &[-1.0], &mut before).unwrap();
        model.update(&[0.0, 5.0], &[4.0], &mut before).unwrap();
    }
    let mut y = [0.0];
    // exp(−½·q) underflows for both fields here (q ≈ 1e6 and 1e8), eq. 3 would give 0/0.
    model.predict(&[0.0, 1500.0], &mut y).unwrap();
    assert!(y[0].is_finite());
    let mut nearest = [0.0];
    model.predict(&[0.0, 5.0], &mut nearest).unwrap();
    assert!(
        (y[0] - nearest[0]).abs() < 1e-6 * nearest[0].abs(),
        "{y:?} vs {nearest:?}"
    );
}
