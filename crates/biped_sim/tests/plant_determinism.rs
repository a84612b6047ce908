//! Identical inputs give bit-identical trajectories; `reset` restores exactly; bad inputs are
//! rejected before anything moves.

// Tests fail by panicking; expect() names what was expected.
#![allow(clippy::expect_used)]

use biped_sim::plant::{BipedParams, BipedPlant, MAX_TORQUE_N_M};
use biped_sim::Error;

/// A fixed, varied torque sequence (no randomness needed).
fn torques(step: usize) -> [f64; 4] {
    let t = step as f64 * 1e-3;
    [
        0.8 * (7.0 * t).sin(),
        1.2 * (5.0 * t).cos() + 0.4,
        -0.8 * (7.0 * t).sin(),
        1.0 * (3.0 * t).sin() + 0.4,
    ]
}

fn trajectory(plant: &mut BipedPlant, steps: usize) -> Vec<([f64; 6], [f64; 6])> {
    (0..steps)
        .map(|k| {
            plant.step(&torques(k)).expect("finite");
            plant.state()
        })
        .collect()
}

fn bits(trajectory: &[([f64; 6], [f64; 6])]) -> Vec<u64> {
    trajectory
        .iter()
        .flat_map(|(q, qd)| q.iter().chain(qd.iter()).map(|v| v.to_bits()))
        .collect()
}

#[test]
fn identical_inputs_give_bit_identical_trajectories() {
    let mut a = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let mut b = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let first = trajectory(&mut a, 3000);
    assert_eq!(bits(&first), bits(&trajectory(&mut b, 3000)));
    // The trajectory really went somewhere (contacts made and broken, legs moving).
    let (q_end, _) = first[first.len() - 1];
    assert!((q_end[2] - first[0].0[2]).abs() > 0.05);
}

#[test]
fn reset_restores_exactly() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let initial = plant.state();
    let first = trajectory(&mut plant, 2000);
    plant.reset().expect("rebuilds");
    assert_eq!(plant.state(), initial);
    assert_eq!(plant.time_s(), 0.0);
    assert_eq!(bits(&first), bits(&trajectory(&mut plant, 2000)));
}

#[test]
fn set_state_reads_back_exactly_and_replays_exactly() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let q = [0.013, 0.5, 0.31, 0.72, -0.2, 0.1];
    let qd = [0.4, -0.1, 1.5, -2.0, 0.3, 0.7];
    plant.set_state(&q, &qd).expect("finite");
    assert_eq!(plant.state(), (q, qd));
    let first = trajectory(&mut plant, 500);
    plant.set_state(&q, &qd).expect("finite");
    assert_eq!(bits(&first), bits(&trajectory(&mut plant, 500)));
}

#[test]
fn non_finite_or_huge_torques_are_rejected_before_anything_moves() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    plant.step(&[0.1; 4]).expect("finite");
    let before = (plant.state(), plant.time_s());
    for bad in [f64::NAN, f64::INFINITY, 2.0 * MAX_TORQUE_N_M] {
        let err = plant.step(&[0.0, bad, 0.0, 0.0]).expect_err("rejected");
        assert!(matches!(err, Error::InvalidParameter { ref name, .. } if name == "torques"));
        assert_eq!((plant.state(), plant.time_s()), before);
    }
}

#[test]
fn non_finite_states_and_hanging_hip_velocities_are_rejected() {
    let mut plant = BipedPlant::new(BipedParams::default(), true).expect("valid");
    let before = plant.state();
    let mut q = before.0;
    q[3] = f64::NAN;
    assert!(plant.set_state(&q, &before.1).is_err());
    let mut qd = before.1;
    qd[0] = 0.1;
    let err = plant.set_state(&before.0, &qd).expect_err("rejected");
    assert!(err.to_string().contains("hanging"), "{err}");
    assert_eq!(plant.state(), before);
}

#[test]
fn invalid_parameters_are_named() {
    let cases = [
        ("thigh_mass_kg", -0.64),
        ("foot_radius_m", -0.03),
        ("foot_radius_m", 0.5),
        ("shin_inertia_kg_m2", 0.0),
        ("ground_friction", f64::NAN),
        ("solver_iterations", 1.5),
        ("thigh_com_from_hip_m", 0.3),
    ];
    for (key, value) in cases {
        let mut params = BipedParams::default();
        params.set(key, value).expect("known key");
        match BipedPlant::new(params, false) {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, key),
            Err(other) => panic!("{key}: wrong error {other}"),
            Ok(_) => panic!("{key} = {value} accepted"),
        }
    }
    let err = BipedParams::default()
        .set("thigh_mass", 1.0)
        .expect_err("unknown");
    assert!(err.to_string().contains("thigh_mass"), "{err}");
}

#[test]
fn parameters_enumerate_with_table_i_values_and_round_trip() {
    let params = BipedParams::default();
    let entries = params.entries();
    let value = |key: &str| {
        entries
            .iter()
            .find(|e| e.key == key)
            .and_then(|e| e.value.as_number())
    };
    assert_eq!(value("trunk_mass_kg"), Some(2.0));
    assert_eq!(value("thigh_inertia_kg_m2"), Some(6.9e-4));
    assert_eq!(value("shin_length_m"), Some(0.2));
    assert_eq!(value("joint_damping_n_m_s_rad"), Some(0.0));
    let mut keys: Vec<_> = entries.iter().map(|e| e.key).collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), entries.len(), "duplicate keys");
    let mut copy = BipedParams::on_metal();
    for entry in &entries {
        assert!(
            !entry.doc.is_empty() && !entry.unit.is_empty(),
            "{}",
            entry.key
        );
        copy.set(entry.key, entry.value.clone()).expect("known key");
    }
    assert_eq!(copy, params);
    assert_eq!(BipedParams::on_metal().ground_friction, 0.3);
}
