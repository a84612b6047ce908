//! Pushes: a horizontal impulse on the hip changes the robot's horizontal momentum by exactly
//! that impulse and then stops acting; the walker applies configured pushes at their tick and,
//! with no push, runs exactly as without the feature.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use biped_sim::plant::{BipedParams, BipedPlant, Coordinates};
use biped_sim::walker::{ConfigValue, SectionResult, Walker, WalkerConfig};
use biped_sim::Error;

/// Horizontal momentum of the five links (and the boom's horizontal mass), kg·m/s, from
/// `(q, qd)` by the kinematics of the plant's documentation (independent of its code).
fn horizontal_momentum(params: &BipedParams, q: &Coordinates, qd: &Coordinates) -> f64 {
    let mut momentum = (params.trunk_mass_kg + params.boom_horizontal_mass_kg) * qd[0];
    for column in [2, 4] {
        let (hip, knee) = (q[column], q[column + 1]);
        let (hip_rate, knee_rate) = (qd[column], qd[column + 1]);
        // x of a point at distance l along a link at absolute angle a: l sin a.
        let thigh_com = qd[0] + params.thigh_com_from_hip_m * hip.cos() * hip_rate;
        let knee_x = qd[0] + params.thigh_length_m * hip.cos() * hip_rate;
        let shin_com =
            knee_x + params.shin_com_from_knee_m * (hip - knee).cos() * (hip_rate - knee_rate);
        momentum += params.thigh_mass_kg * thigh_com + params.shin_mass_kg * shin_com;
    }
    momentum
}

#[test]
fn an_impulse_in_the_air_changes_the_horizontal_momentum_by_itself_and_then_stops() {
    let params = BipedParams::default();
    let mut plant = BipedPlant::new(params, false).unwrap();
    let q = [0.0, 1.5, 0.3, 0.4, -0.2, 0.1];
    plant.set_state(&q, &[0.0; 6]).unwrap();
    let impulse = 0.5;
    plant.step_with_hip_impulse(&[0.0; 4], impulse).unwrap();
    let (q1, qd1) = plant.state();
    let after = horizontal_momentum(&params, &q1, &qd1);
    assert!(
        (after - impulse).abs() < 1e-3 * impulse,
        "momentum {after} after {impulse} N·s"
    );
    assert!(qd1[0] > 0.0, "a forward push moves the hip forward");
    for _ in 0..100 {
        plant.step(&[0.0; 4]).unwrap();
    }
    let (q2, qd2) = plant.state();
    let later = horizontal_momentum(&params, &q2, &qd2);
    assert!(
        (later - impulse).abs() < 2e-3 * impulse,
        "momentum {later} 0.1 s later"
    );
}

#[test]
fn bad_impulses_are_refused_and_nothing_moves() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).unwrap();
    let before = plant.state();
    for bad in [f64::NAN, f64::INFINITY, 10.5, -11.0] {
        let error = plant.step_with_hip_impulse(&[0.0; 4], bad).unwrap_err();
        assert!(matches!(error, Error::InvalidParameter { .. }), "{error}");
    }
    assert_eq!(plant.state(), before);
    assert_eq!(plant.time_s(), 0.0);
}

fn trial(config: WalkerConfig, u: [f64; 2], options: usize) -> Vec<SectionResult> {
    let mut walker = Walker::new(config).unwrap();
    let mut results = vec![walker.reset(7).unwrap()];
    for _ in 0..options {
        if results.last().unwrap().done() {
            break;
        }
        results.push(walker.run_option(&u, true).unwrap());
    }
    results
}

fn with(pairs: &[(&str, f64)]) -> WalkerConfig {
    WalkerConfig::default()
        .with_overrides(pairs.iter().map(|(k, v)| (*k, ConfigValue::Number(*v))))
        .unwrap()
}

#[test]
fn without_an_impulse_the_walker_runs_exactly_as_before() {
    let plain = trial(WalkerConfig::default(), [0.1, 0.05], 6);
    let zero = trial(
        with(&[("push1_time_s", 1.0), ("push3_time_s", 2.0)]),
        [0.1, 0.05],
        6,
    );
    assert_eq!(plain, zero);
}

#[test]
fn a_push_acts_at_its_tick_and_not_before() {
    let plain = trial(WalkerConfig::default(), [0.1, 0.05], 6);
    let pushed = trial(
        with(&[("push2_time_s", 1.2), ("push2_impulse_n_s", 0.3)]),
        [0.1, 0.05],
        6,
    );
    let (plain_trace, pushed_trace): (Vec<_>, Vec<_>) = plain
        .iter()
        .zip(&pushed)
        .filter_map(|(a, b)| Some((a.trace.as_ref()?, b.trace.as_ref()?)))
        .unzip();
    let mut compared = 0;
    for (a, b) in plain_trace.iter().zip(&pushed_trace) {
        for (tick, (time, q)) in a.time_s.iter().zip(&a.q).enumerate() {
            let Some(other) = b.q.get(tick) else { break };
            if *time <= 1.2 {
                assert_eq!(q, other, "identical before the push at t = {time}");
                compared += 1;
            } else if (*time - 1.201).abs() < 1e-9 {
                assert!(
                    b.qd[tick][0] - a.qd[tick][0] > 0.05,
                    "the push speeds the hip up"
                );
            }
        }
    }
    assert!(compared > 500);
}

#[test]
fn push_keys_are_listed_and_validated() {
    let keys: Vec<String> = WalkerConfig::default()
        .entries()
        .into_iter()
        .map(|e| e.key)
        .collect();
    for slot in 1..=4 {
        assert!(keys.contains(&format!("push{slot}_time_s")));
        assert!(keys.contains(&format!("push{slot}_impulse_n_s")));
    }
    for (key, value) in [("push1_time_s", -1.0), ("push4_impulse_n_s", 12.0)] {
        let error = WalkerConfig::default()
            .with_overrides([(key, ConfigValue::Number(value))])
            .unwrap_err();
        assert!(error.to_string().contains(key), "{error}");
    }
}
