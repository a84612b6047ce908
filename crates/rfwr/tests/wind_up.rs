//! Covariance wind-up: with λ < 1, eq. 7 alone multiplies `P` by 1/λ in every direction a
//! sample does not excite; after 10⁶ updates at one repeated input that is e¹⁰⁰⁰ (overflow).
//! The guard keeps `trace(P_k) ≤ p0·(n_in + 1)`, so the model stays finite and predicts the target.

#![allow(clippy::unwrap_used)] // helpers outside #[test] fns: a failed unwrap is a failed test

use rfwr::{Metric, RfwrBuilder};

#[test]
fn one_million_updates_at_one_input_stay_bounded_and_predict_the_target() {
    let p0 = 1e4;
    let mut model = RfwrBuilder::new(2, 1, Metric::Diagonal(vec![4.0, 4.0]))
        .forgetting(0.999)
        .p0(p0)
        .update_cutoff(0.0)
        .build()
        .unwrap();
    // Neighbours at 1 and 3 widths: barely excited fields are the ones that wind up.
    model.add_grid(&[-1.5, -1.5], &[1.5, 1.5], &[3, 3]).unwrap();
    let x = [0.1, -0.2];
    let target = [0.7];
    let mut before = [0.0];
    for _ in 0..1_000_000 {
        model.update(&x, &target, &mut before).unwrap();
    }
    let mut y = [0.0];
    model.predict(&x, &mut y).unwrap();
    assert!((y[0] - target[0]).abs() < 1e-9, "prediction {y:?}");
    let bound = p0 * 3.0 * (1.0 + 1e-12);
    for k in 0..model.n_rf() {
        let p = model.field_p(k).unwrap();
        assert!(p.iter().all(|v| v.is_finite()), "field {k}: P = {p:?}");
        let trace = p[0] + p[4] + p[8];
        assert!(trace <= bound, "field {k}: trace(P) = {trace}");
        assert!(model
            .field_weights(k)
            .unwrap()
            .iter()
            .all(|v| v.is_finite()));
    }
    let mut jacobian = [0.0; 2];
    model.gradient(&x, &mut jacobian).unwrap();
    assert!(jacobian.iter().all(|v| v.is_finite()));
}
