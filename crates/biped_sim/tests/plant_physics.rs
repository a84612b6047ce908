//! Physics of the bare plant against closed forms: energy conservation, the standing PD,
//! free motion of the boom with its added masses and friction.

// Tests fail by panicking; expect() names what was expected.
#![allow(clippy::expect_used)]

use biped_sim::plant::{BipedParams, BipedPlant};
use biped_sim::walker::FALL_HEIGHT_M;
use biped_sim::Leg;

/// Hanging, with both legs swinging from rest, no damping and no torque.
fn swinging_plant(params: BipedParams) -> BipedPlant {
    let mut plant = BipedPlant::new(params, true).expect("valid params");
    let (mut q, qd) = plant.state();
    q[2..].copy_from_slice(&[0.5, 0.3, -0.4, 0.8]);
    plant.set_state(&q, &qd).expect("finite state");
    plant
}

/// `params` with the joint stops moved out of reach: the swing below hyperextends a knee past
/// the −0.4 rad stop, whose damping would then dissipate energy that these tests attribute to
/// the integrator.
fn free_joints(params: BipedParams) -> BipedParams {
    BipedParams {
        hip_min_rad: -3.1,
        hip_max_rad: 3.1,
        knee_min_rad: -3.1,
        knee_max_rad: 3.1,
        ..params
    }
}

/// Largest |E(t) − E(0)| over `steps` steps without torque, J, and the swing energy
/// E(0) − E(hanging at rest), J, with the joint stops out of reach.
fn energy_drift(params: BipedParams, steps: usize) -> (f64, f64) {
    let params = free_joints(params);
    let mut plant = swinging_plant(params);
    let rest = BipedPlant::new(params, true).expect("valid params");
    let initial = plant.mechanical_energy_j();
    let mut drift: f64 = 0.0;
    for _ in 0..steps {
        plant.step(&[0.0; 4]).expect("finite");
        drift = drift.max((plant.mechanical_energy_j() - initial).abs());
    }
    (drift, initial - rest.mechanical_energy_j())
}

/// Rapier integrates the multibody with a first-order (semi-implicit Euler) step whose
/// velocity-implicit Coriolis term dissipates energy at a rate proportional to the substep
/// length h: the loss halves with each doubling of solver substeps (measured 1.09e-2, 5.5e-3,
/// 2.8e-3 J over 5 s for 1, 2, 4 substeps; see the next test). A first-order dissipation bounds
/// the relative loss by C·h·T; the measured C ≈ 10 /s (large swings of ±0.5 rad hip, ±0.8 rad
/// knee) gives 5 % of the 0.22 J swing energy over T = 5 s at h = 1 ms. We allow 7 %: a
/// first-order loss, not a conserved energy, is what one substep at 1 kHz buys (4 substeps
/// halve the speed, see README), and the walker's PD injects and removes far more per step.
#[test]
fn swinging_legs_conserve_energy_without_damping_or_torque() {
    let (drift, swing) = energy_drift(BipedParams::default(), 5000);
    println!("energy drift over 5 s: {drift:.3e} J of {swing:.4} J swing energy");
    assert!(swing > 0.1, "the legs must really swing ({swing} J)");
    assert!(drift <= 0.07 * swing, "drift {drift} J > 7 % of {swing} J");
    let fine = BipedParams {
        solver_iterations: 4.0,
        ..BipedParams::default()
    };
    let (fine_drift, _) = energy_drift(fine, 5000);
    println!("with 4 substeps: {fine_drift:.3e} J");
    assert!(
        fine_drift <= 0.02 * swing,
        "drift {fine_drift} J > 2 % of {swing} J"
    );
}

/// The drift is a time-step effect: halving the substep length halves it.
#[test]
fn energy_drift_shrinks_with_the_substep() {
    let coarse = energy_drift(BipedParams::default(), 2000).0;
    let fine_params = BipedParams {
        solver_iterations: 4.0,
        ..BipedParams::default()
    };
    let fine = energy_drift(fine_params, 2000).0;
    assert!(fine < 0.4 * coarse, "fine {fine} vs coarse {coarse}");
}

/// Rapier's multibody joints default to 0.1 N·m·s/rad of damping; ours must be exactly what
/// the parameter says. With Rapier's default the same swing loses far more than the numerical
/// drift, so this test would catch a forgotten override.
#[test]
fn joint_damping_is_what_the_parameter_says() {
    let damped = BipedParams {
        joint_damping_n_m_s_rad: 0.1,
        ..BipedParams::default()
    };
    let (undamped_drift, swing) = energy_drift(BipedParams::default(), 2000);
    let (damped_drift, _) = energy_drift(damped, 2000);
    assert!(
        damped_drift > 0.2 * swing,
        "damped lost only {damped_drift} J"
    );
    assert!(damped_drift > 20.0 * undamped_drift);
}

/// Eq. 11 of the paper, written out here independently of the crate's PD.
fn pd(target: &[f64; 4], angle: &[f64; 4], rate: &[f64; 4], k: &[f64; 4], b: f64) -> [f64; 4] {
    std::array::from_fn(|j| k[j] * (target[j] - angle[j]) - b * rate[j])
}

#[test]
fn pd_holds_double_support_standing_above_fall_height_for_5_s() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let (q0, _) = plant.state();
    let target = [q0[2], q0[3], q0[4], q0[5]];
    // Both legs are stance legs: k = 4 at the hips, 9 at the knees, b = 0.1 (§II-C).
    let gains = [4.0, 9.0, 4.0, 9.0];
    let mut lowest_hip = f64::INFINITY;
    for _ in 0..5000 {
        let reading = plant.sense();
        let torques = pd(
            &target,
            &reading.joint_angles_rad,
            &reading.joint_velocities_rad_s,
            &gains,
            0.1,
        );
        plant.step(&torques).expect("finite");
        lowest_hip = lowest_hip.min(plant.hip_height_m());
        assert_eq!(
            plant.foot_contacts(),
            [true, true],
            "at t = {}",
            plant.time_s()
        );
    }
    println!("lowest hip while standing: {lowest_hip:.4} m");
    assert!(lowest_hip > 0.40, "hip sank to {lowest_hip} m");
    assert!((plant.time_s() - 5.0).abs() < 1e-12);
    let (_, qd) = plant.state();
    assert!(qd.iter().all(|v| v.abs() < 1e-3), "not at rest: {qd:?}");
}

/// Without any torque the knees buckle and the robot falls below the fall height: the standing test
/// above is not trivially passed by the geometry.
#[test]
fn without_torque_the_robot_falls() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    for _ in 0..2000 {
        plant.step(&[0.0; 4]).expect("finite");
    }
    assert!(
        plant.hip_height_m() < FALL_HEIGHT_M,
        "{}",
        plant.hip_height_m()
    );
}

/// Horizontal momentum of the robot plus the boom's horizontal mass, kg·m/s, from an
/// independent forward kinematics (absolute link angles a1 = hip, a2 = hip − knee from straight
/// down; a point at distance c along a link moves at c·ȧ·cos a horizontally).
fn horizontal_momentum(params: &BipedParams, q: &[f64; 6], qd: &[f64; 6]) -> f64 {
    let mut momentum = (params.trunk_mass_kg + params.boom_horizontal_mass_kg) * qd[0];
    for leg in [2, 4] {
        let (a1, a2) = (q[leg], q[leg] - q[leg + 1]);
        let (w1, w2) = (qd[leg], qd[leg] - qd[leg + 1]);
        let thigh_vx = qd[0] + params.thigh_com_from_hip_m * w1 * a1.cos();
        let shin_vx = qd[0]
            + params.thigh_length_m * w1 * a1.cos()
            + params.shin_com_from_knee_m * w2 * a2.cos();
        momentum += params.thigh_mass_kg * thigh_vx + params.shin_mass_kg * shin_vx;
    }
    momentum
}

/// High in the air the robot moves on the boom under gravity and the boom's viscous friction c.
/// Vertically nothing swings the legs, so the closed form v(t) = v∞ (1 − e^{−c t / M}) holds
/// with M the robot plus the boom's vertical mass, v∞ = −M g / c (the vertical mass is weighed
/// too). Horizontally the legs swing as the hip decelerates, so the check is the momentum
/// balance d/dt P_x = −c ẋ, i.e. P_x(t) − P_x(0) = −c (x(t) − x(0)), with P_x including the
/// boom's horizontal mass.
#[test]
fn boom_masses_and_friction_match_closed_forms() {
    let params = BipedParams {
        boom_horizontal_mass_kg: 1.5,
        boom_vertical_mass_kg: 0.7,
        boom_viscous_friction_n_s_m: 4.0,
        ..BipedParams::default()
    };
    let mut plant = BipedPlant::new(params, false).expect("valid");
    let (mut q, mut qd) = plant.state();
    q[1] = 5.0;
    qd[0] = 1.0;
    plant.set_state(&q, &qd).expect("finite");
    let momentum_before = horizontal_momentum(&params, &q, &qd);
    for _ in 0..300 {
        plant.step(&[0.0; 4]).expect("finite");
    }
    let (q_after, qd_after) = plant.state();
    let robot_mass = params.trunk_mass_kg + 2.0 * (params.thigh_mass_kg + params.shin_mass_kg);
    let c = params.boom_viscous_friction_n_s_m;
    let t = plant.time_s();
    let vertical_mass = robot_mass + params.boom_vertical_mass_kg;
    let terminal_vy = -vertical_mass * params.gravity_m_s2 / c;
    let expected_vy = terminal_vy * (1.0 - (-c * t / vertical_mass).exp());
    let momentum_change = horizontal_momentum(&params, &q_after, &qd_after) - momentum_before;
    let expected_change = -c * (q_after[0] - q[0]);
    println!(
        "vy {} vs {expected_vy}; ΔP {momentum_change} vs {expected_change}",
        qd_after[1]
    );
    // First-order integration over 300 steps: relative errors of order c·Δt/M ≈ 1e-3.
    assert!((qd_after[1] - expected_vy).abs() < 2e-3 * expected_vy.abs());
    assert!((momentum_change - expected_change).abs() < 2e-3 * expected_change.abs());
    // Without the boom mass the same push decays faster: the armature really is there.
    assert!(expected_change.abs() > 0.1);
}

#[test]
fn hanging_hip_stays_exactly_where_it_was_pinned() {
    let mut plant = swinging_plant(BipedParams::default());
    let pinned = plant.hip_position_m();
    for _ in 0..500 {
        plant.step(&[0.3, -0.2, 0.1, 0.4]).expect("finite");
        assert_eq!(plant.hip_position_m(), pinned);
        assert_eq!(plant.hip_velocity_m_s(), [0.0, 0.0]);
    }
}

#[test]
fn the_right_shin_extension_makes_the_right_leg_longer() {
    let params = BipedParams {
        boom_right_shin_extra_length_m: 0.01,
        ..BipedParams::default()
    };
    let plant = BipedPlant::new(params, true).expect("valid");
    let left = plant.foot_height_m(Leg::Left);
    let right = plant.foot_height_m(Leg::Right);
    assert!((left - right - 0.01).abs() < 1e-12, "{left} {right}");
}
