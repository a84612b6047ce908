//! Touchdown from geometry, sign conventions and the sensor reading.

// Tests fail by panicking; expect() names what was expected.
#![allow(clippy::expect_used)]

use biped_sim::plant::{BipedParams, BipedPlant};
use biped_sim::Leg;

/// Height of a foot's lowest point from q alone, by an independent forward kinematics:
/// y_hip − l1 cos a1 − l2 cos a2 − r with a1 = hip, a2 = hip − knee.
fn lowest_point_height(params: &BipedParams, q: &[f64; 6], hip_index: usize) -> f64 {
    let (a1, a2) = (q[hip_index], q[hip_index] - q[hip_index + 1]);
    q[1] - params.thigh_length_m * a1.cos() - params.shin_length_m * a2.cos() - params.foot_radius_m
}

/// Drops the robot from `drop_m` above touchdown with the legs held in the standing posture,
/// and returns (first step of geometric contact, first step with the sensed contact, speed of
/// the foot at contact) for the left foot.
fn drop_test(drop_m: f64) -> (usize, usize, f64) {
    let params = BipedParams::default();
    let mut plant = BipedPlant::new(params, false).expect("valid");
    let (mut q, qd) = plant.state();
    let target = [q[2], q[3], q[4], q[5]];
    q[1] += drop_m;
    plant.set_state(&q, &qd).expect("finite");
    let (mut geometric, mut sensed, mut speed) = (None, None, 0.0);
    for step in 1..2000 {
        let reading = plant.sense();
        let torques: [f64; 4] = std::array::from_fn(|j| {
            let k = if j % 2 == 1 { 9.0 } else { 4.0 };
            k * (target[j] - reading.joint_angles_rad[j]) - 0.1 * reading.joint_velocities_rad_s[j]
        });
        let before = plant.foot_centre_velocity_m_s(Leg::Left)[1];
        plant.step(&torques).expect("finite");
        let (q, _) = plant.state();
        if geometric.is_none() && lowest_point_height(&params, &q, 2) <= 0.0 {
            geometric = Some(step);
            speed = -before;
        }
        if sensed.is_none() && plant.sense().foot_contact[0] {
            sensed = Some(step);
        }
        if geometric.is_some() && sensed.is_some() {
            break;
        }
    }
    (
        geometric.expect("touched down"),
        sensed.expect("sensed"),
        speed,
    )
}

#[test]
fn touchdown_is_detected_within_one_control_step_of_geometric_contact() {
    for drop in [0.002, 0.01, 0.05] {
        let (geometric, sensed, speed) = drop_test(drop);
        println!("drop {drop} m: contact at step {geometric}, sensed at {sensed}, {speed:.2} m/s");
        assert!(
            geometric.abs_diff(sensed) <= 1,
            "drop {drop}: {geometric} vs {sensed}"
        );
    }
}

/// Rapier's contact events start at its prediction distance (2 cm): a touchdown read from them
/// would come many steps early. The geometric flag is off while the foot is a few millimetres up.
#[test]
fn no_contact_is_sensed_while_the_foot_is_above_the_tolerance() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let (mut q, qd) = plant.state();
    q[1] += 0.005;
    plant.set_state(&q, &qd).expect("finite");
    assert_eq!(plant.foot_contacts(), [false, false]);
    assert!((plant.foot_height_m(Leg::Left) - 0.005).abs() < 1e-12);
}

#[test]
fn positive_hip_torque_flexes_the_hip_and_swings_the_foot_forward() {
    let mut plant = BipedPlant::new(BipedParams::default(), true).expect("valid");
    for _ in 0..100 {
        // The knee is held straight by a stiff PD so that the leg swings as one piece.
        let (q, qd) = plant.state();
        let knee = -20.0 * q[3] - 0.5 * qd[3];
        plant.step(&[0.5, knee, 0.0, 0.0]).expect("finite");
    }
    let (q, _) = plant.state();
    assert!(q[2] > 0.05, "hip_L = {}", q[2]);
    assert!(plant.foot_centre_m(Leg::Left)[0] > 0.0);
    assert!(q[4].abs() < 1e-12, "the right leg must not move: {}", q[4]);
}

#[test]
fn positive_knee_torque_flexes_the_knee_and_swings_the_shin_backward() {
    let mut plant = BipedPlant::new(BipedParams::default(), true).expect("valid");
    for _ in 0..100 {
        plant.step(&[0.0, 0.0, 0.0, 0.2]).expect("finite");
    }
    let (q, _) = plant.state();
    assert!(q[5] > 0.05, "knee_R = {}", q[5]);
    assert!(plant.foot_centre_m(Leg::Right)[0] < -0.005);
}

#[test]
fn sensor_reading_matches_the_state_and_queries() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    for _ in 0..50 {
        plant.step(&[0.1, 0.3, -0.1, 0.3]).expect("finite");
    }
    let reading = plant.sense();
    let (q, qd) = plant.state();
    assert_eq!(reading.joint_angles_rad, [q[2], q[3], q[4], q[5]]);
    assert_eq!(reading.joint_velocities_rad_s, [qd[2], qd[3], qd[4], qd[5]]);
    assert_eq!(reading.hip_position_m, [q[0], q[1]]);
    assert_eq!(reading.hip_velocity_m_s, [qd[0], qd[1]]);
    assert_eq!(reading.foot_contact, plant.foot_contacts());
    assert!((reading.time_s - 0.05).abs() < 1e-12);
    let params = plant.params();
    let height = lowest_point_height(params, &q, 4);
    assert!((plant.foot_height_m(Leg::Right) - height).abs() < 1e-12);
}

#[test]
fn d_is_hip_minus_stance_contact_point_and_d_dot_its_rate() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let (mut q, mut qd) = plant.state();
    q[0] = 0.1;
    qd[0] = 0.3;
    plant.set_state(&q, &qd).expect("finite");
    // Standing with the left foot ahead: the hip is behind it, d < 0; a rigid translation
    // moves foot and hip together, ḋ = 0.
    let (d, d_dot) = plant.stance_state(Leg::Left);
    let contact_x = plant.foot_lowest_point_m(Leg::Left)[0];
    assert!((d - (0.1 - contact_x)).abs() < 1e-15);
    assert!(d < 0.0, "{d}");
    assert!(d_dot.abs() < 1e-15, "{d_dot}");
    assert!(plant.stance_state(Leg::Right).0 > 0.0);
    // Moving: ḋ is the rate of d (central difference over two steps).
    qd[2..].copy_from_slice(&[1.0, -0.5, -0.8, 0.4]);
    plant.set_state(&q, &qd).expect("finite");
    let dt = plant.params().timestep_s;
    let mut history = Vec::new();
    for _ in 0..3 {
        history.push(plant.stance_state(Leg::Left));
        plant.step(&[0.0; 4]).expect("finite");
    }
    let rate = (history[2].0 - history[0].0) / (2.0 * dt);
    assert!(
        (rate - history[1].1).abs() < 1e-3 * history[1].1.abs().max(0.1),
        "{rate} vs {}",
        history[1].1
    );
}
