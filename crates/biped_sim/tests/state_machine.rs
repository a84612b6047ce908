//! The state-machine walking controller: it walks the simulated robot, and its recorded gait
//! becomes a nominal pattern through detected via-points.

#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use biped_sim::plant::{BipedParams, BipedPlant, STANDING_KNEE_RAD, STANDING_SPREAD_RAD};
use biped_sim::state_machine::{
    record_gait, LegState, RecordingOptions, StateMachineController, StateMachineParams,
};
use biped_sim::walker::FALL_HEIGHT_M;
use biped_sim::{Error, JointKind, Leg};

/// Runs the state machine from the standing start pushed at `push` m/s for `seconds`; returns
/// (touchdown legs in order, final hip x, whether it fell).
fn walk(push: f64, seconds: f64) -> (Vec<Leg>, f64, bool) {
    let params = BipedParams::default();
    let mut plant = BipedPlant::new(params, false).unwrap();
    let (q, mut qd) = BipedPlant::standing_state(&params, STANDING_KNEE_RAD, STANDING_SPREAD_RAD);
    qd[0] = push;
    plant.set_state(&q, &qd).unwrap();
    let mut machine =
        StateMachineController::new(StateMachineParams::default(), Leg::Left, 0.0).unwrap();
    let mut legs = Vec::new();
    for _ in 0..(seconds / params.timestep_s) as usize {
        let (torques, touchdown) = machine.tick(&plant.sense()).unwrap();
        if touchdown {
            legs.push(machine.stance());
        }
        plant.step(&torques).unwrap();
        if plant.hip_height_m() < FALL_HEIGHT_M {
            return (legs, plant.hip_position_m()[0], true);
        }
    }
    (legs, plant.hip_position_m()[0], false)
}

#[test]
fn the_state_machine_walks_forward_from_the_pushed_standing_start() {
    let (legs, x, fell) = walk(0.35, 10.0);
    println!("{} touchdowns in 10 s, hip at x = {x:.2} m", legs.len());
    assert!(!fell);
    assert!(legs.len() >= 20, "{} touchdowns", legs.len());
    assert!(legs.windows(2).all(|w| w[0] != w[1]), "legs alternate");
    assert!(x > 3.0, "walked forward to {x} m");
}

#[test]
fn without_a_push_it_falls_back() {
    let (_, x, fell) = walk(0.0, 5.0);
    assert!(fell && x < 0.0);
    let err = record_gait(
        &BipedParams::default(),
        &StateMachineParams::default(),
        &RecordingOptions {
            initial_hip_velocity_m_s: 0.0,
            ..RecordingOptions::default()
        },
        FALL_HEIGHT_M,
    )
    .unwrap_err();
    assert!(matches!(err, Error::GaitFailed(_)), "{err}");
}

#[test]
fn leg_states_follow_contacts_and_angles() {
    let params = StateMachineParams::default();
    let mut machine = StateMachineController::new(params, Leg::Left, 0.0).unwrap();
    let mut reading = biped_sim::SensorReading {
        foot_contact: [true, false],
        ..Default::default()
    };
    assert_eq!(machine.leg_state(Leg::Right), LegState::Swing);
    // Swing hip below the threshold: still swinging; a contact now is not a touchdown.
    reading.joint_angles_rad[2] = params.extend_hip_threshold_rad - 0.01;
    reading.time_s = 0.2;
    let (_, touchdown) = machine.tick(&reading).unwrap();
    assert!(!touchdown && machine.leg_state(Leg::Right) == LegState::Swing);
    // Past the threshold: extend; targets are the extend targets.
    reading.joint_angles_rad[2] = params.extend_hip_threshold_rad + 0.01;
    machine.tick(&reading).unwrap();
    assert_eq!(machine.leg_state(Leg::Right), LegState::Extend);
    assert_eq!(machine.targets()[3], params.extend_knee_rad);
    assert_eq!(machine.targets()[0], params.stance_hip_rad);
    // The right foot lands: the right leg is the stance leg, the left swings.
    reading.foot_contact = [true, true];
    let (torques, touchdown) = machine.tick(&reading).unwrap();
    assert!(touchdown && machine.stance() == Leg::Right);
    assert_eq!(machine.leg_state(Leg::Left), LegState::Swing);
    // Eq. 11 toward the new targets, stance knee gain 9 on the right knee.
    let targets = machine.targets();
    let expected: [f64; 4] = std::array::from_fn(|j| {
        let k = if j == 3 { 9.0 } else { 4.0 };
        k * (targets[j] - reading.joint_angles_rad[j]) - 0.1 * reading.joint_velocities_rad_s[j]
    });
    assert_eq!(torques, expected);
    reading.time_s = f64::NAN;
    assert!(machine.tick(&reading).is_err());
}

#[test]
fn the_recorded_gait_becomes_a_nominal_pattern_through_its_via_points() {
    let recording = record_gait(
        &BipedParams::default(),
        &StateMachineParams::default(),
        &RecordingOptions::default(),
        FALL_HEIGHT_M,
    )
    .unwrap();
    println!("stride {:.3} s", recording.stride_time_s);
    assert!((0.4..1.2).contains(&recording.stride_time_s));
    let tolerance = 0.05;
    let pattern = recording.pattern(tolerance).unwrap();
    for (kind, samples) in [
        (JointKind::Hip, &recording.hip),
        (JointKind::Knee, &recording.knee),
    ] {
        let count = pattern.joint(kind).via_points().times.len();
        assert!(
            count >= 4 && count < samples.len() / 2,
            "{kind:?}: {count} via-points"
        );
        assert!(!pattern.joint(kind).selected().is_empty());
        for (phase, sample) in recording.phases.iter().zip(samples.iter()) {
            let error = (pattern.evaluate(kind, *phase, 0) - sample).abs();
            assert!(error <= tolerance + 1e-9, "{kind:?} at {phase}: {error}");
        }
    }
    // Stance then swing: the knee flexes most in the second half of the stride.
    let (peak, _) = recording
        .knee
        .iter()
        .enumerate()
        .fold(
            (0, f64::MIN),
            |best, (i, &k)| if k > best.1 { (i, k) } else { best },
        );
    assert!(recording.phases[peak] > std::f64::consts::PI);
}

#[test]
fn invalid_parameters_are_named() {
    let params = StateMachineParams {
        swing_hip_rad: f64::NAN,
        ..StateMachineParams::default()
    };
    let err = StateMachineController::new(params, Leg::Left, 0.0).unwrap_err();
    assert!(err.to_string().contains("swing_hip_rad"));
    let mut params = StateMachineParams::default();
    assert!(params.set("nope", 1.0).is_err());
    params.set("min_swing_time_s", -1.0).unwrap();
    assert!(params
        .validate()
        .unwrap_err()
        .to_string()
        .contains("min_swing_time_s"));
}

/// A reading at `time_s` with the right (swing) hip at `right_hip_rad` and the right foot's
/// contact switch `right_contact`; the left foot is on the ground.
fn swing_reading(time_s: f64, right_hip_rad: f64, right_contact: bool) -> biped_sim::SensorReading {
    biped_sim::SensorReading {
        time_s,
        joint_angles_rad: [0.0, 0.1, right_hip_rad, 0.3],
        joint_velocities_rad_s: [0.0; 4],
        foot_contact: [true, right_contact],
        hip_position_m: [0.0, 0.4],
        hip_velocity_m_s: [0.3, 0.0],
    }
}

#[test]
fn an_extending_foot_already_on_the_ground_is_a_touchdown_once_it_swung_long_enough() {
    let params = StateMachineParams::default();
    let past = params.extend_hip_threshold_rad + 0.05;
    let mut machine = StateMachineController::new(params, Leg::Left, 0.0).unwrap();
    // The right foot lands while still swinging (hip below the threshold): no touchdown yet.
    assert!(!machine.tick(&swing_reading(0.05, 0.2, true)).unwrap().1);
    assert_eq!(machine.leg_state(Leg::Right), LegState::Swing);
    // Its hip passes the threshold with the foot down, before the minimum swing time: extend.
    assert!(!machine.tick(&swing_reading(0.10, past, true)).unwrap().1);
    assert_eq!(machine.leg_state(Leg::Right), LegState::Extend);
    // No new rising edge ever comes; the closed contact after the minimum swing time counts.
    let (_, touchdown) = machine.tick(&swing_reading(0.15, past, true)).unwrap();
    assert!(touchdown && machine.stance() == Leg::Right && machine.touchdowns() == 1);
}
