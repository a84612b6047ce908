//! The walker's reward terms and its tick-level trial (Gymnasium's `pmrl/Biped-v0`): the terms
//! add up to the reward, the tick level is the bare plant under the same torques with eq. 12
//! written out here, and bad commands change nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use biped_sim::plant::BipedPlant;
use biped_sim::walker::{ConfigValue, TickCommand, Walker, WalkerConfig};
use biped_sim::Error;

const DT: f64 = 0.001;

#[test]
fn option_reward_terms_add_up_to_the_reward() {
    let mut walker = Walker::new(WalkerConfig::default()).unwrap();
    walker.reset(0).unwrap();
    let mut result = walker.run_option(&[0.0, 0.0], false).unwrap();
    while !result.done() {
        let terms = result.reward_terms;
        assert!(terms.velocity.is_finite() && terms.torque < 0.0);
        assert_eq!((terms.survival, terms.fall), (0.0, 0.0));
        let sum = terms.velocity + terms.torque;
        assert!((sum - result.reward).abs() <= 1e-12 * result.reward.abs().max(1e-3));
        result = walker.run_option(&[0.0, 0.0], false).unwrap();
    }
    assert!(result.fell);
    assert_eq!(result.reward_terms.fall, -1.0);
}

#[test]
fn survival_reward_is_its_own_term() {
    let mut walker = Walker::new(WalkerConfig::robot()).unwrap();
    walker.reset(0).unwrap();
    let result = walker.run_option(&[0.0], false).unwrap();
    assert!(result.section.is_some());
    assert_eq!(result.reward_terms.survival, 0.1);
    assert_eq!(result.reward, 0.1);
}

#[test]
fn tick_level_is_the_plant_under_the_same_torques() {
    let config = WalkerConfig::default();
    let mut walker = Walker::new(config).unwrap();
    let start = walker.reset_ticks(4).unwrap();
    let mut plant = BipedPlant::new(config.plant, false).unwrap();
    plant.set_state(&start.q, &start.qd).unwrap();
    for k in 0..40 {
        let torques = [0.5, 1.0 - 0.05 * k as f64, -0.3, 0.8];
        let result = walker
            .step_ticks(&TickCommand::Torques(torques), 1)
            .unwrap();
        plant.step(&torques).unwrap();
        let (q, qd) = plant.state();
        assert_eq!((result.q, result.qd), (q, qd));
        let effort: f64 = torques.iter().map(|t| t * t).sum();
        let fall = if result.fell { -1.0 } else { 0.0 };
        let eq12 = (-0.1 * effort + qd[0]) * DT + fall;
        assert!((result.reward - eq12).abs() < 1e-15, "tick {k}");
        assert_eq!(result.ticks, 1);
        if result.fell {
            return;
        }
    }
}

#[test]
fn pd_targets_are_tracked_at_every_tick_and_the_frame_is_summed() {
    let targets = [0.3, 0.4, -0.2, 0.1];
    let command = TickCommand::PdTargets {
        targets_rad: targets,
        position_gain_n_m_per_rad: [4.0, 9.0, 4.0, 9.0],
        velocity_gain_n_m_s_per_rad: [0.1; 4],
    };
    let mut walker = Walker::new(WalkerConfig::default()).unwrap();
    walker.reset_ticks(0).unwrap();
    let frame = walker.step_ticks(&command, 10).unwrap();
    let mut reference = Walker::new(WalkerConfig::default()).unwrap();
    reference.reset_ticks(0).unwrap();
    let (mut reward, mut discounted, mut discount) = (0.0, 0.0, 1.0);
    for _ in 0..10 {
        let (q, qd) = reference.state();
        let one = reference.step_ticks(&command, 1).unwrap();
        let gains = [4.0, 9.0, 4.0, 9.0];
        let expected: [f64; 4] =
            std::array::from_fn(|j| gains[j] * (targets[j] - q[2 + j]) - 0.1 * qd[2 + j]);
        assert_eq!(one.torques_n_m, expected);
        reward += one.reward;
        discounted += discount * one.reward;
        discount *= 0.9995;
    }
    assert_eq!((frame.q, frame.qd), reference.state());
    assert_eq!(frame.ticks, 10);
    assert!((frame.reward - reward).abs() < 1e-15);
    assert!((frame.discounted_reward - discounted).abs() < 1e-15);
    assert!((frame.discount - discount).abs() < 1e-15);
    assert!((frame.time_s - 0.01).abs() < 1e-12);
}

#[test]
fn tick_level_errors_change_nothing() {
    let mut walker = Walker::new(WalkerConfig::default()).unwrap();
    let before = Error::TrialOver(String::new());
    let err = walker
        .step_ticks(&TickCommand::Torques([0.0; 4]), 1)
        .unwrap_err();
    assert_eq!(
        std::mem::discriminant(&err),
        std::mem::discriminant(&before)
    );
    walker.reset_ticks(0).unwrap();
    let state = walker.state();
    for bad in [
        TickCommand::Torques([0.0, f64::NAN, 0.0, 0.0]),
        TickCommand::PdTargets {
            targets_rad: [0.0; 4],
            position_gain_n_m_per_rad: [-1.0; 4],
            velocity_gain_n_m_s_per_rad: [0.1; 4],
        },
    ] {
        let err = walker.step_ticks(&bad, 1).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{err}");
    }
    let err = walker
        .step_ticks(&TickCommand::Torques([0.0; 4]), 0)
        .unwrap_err();
    assert!(matches!(err, Error::InvalidParameter { .. }));
    assert_eq!(walker.state(), state);
    let err = walker.run_option(&[0.0, 0.0], false).unwrap_err();
    assert!(matches!(err, Error::TrialOver(_)), "{err}");
    walker
        .step_ticks(&TickCommand::Torques([0.0; 4]), 1)
        .unwrap();
}

#[test]
fn tick_level_refuses_the_survival_reward_and_ends_at_the_time_limit() {
    let mut robot = Walker::new(WalkerConfig::robot()).unwrap();
    assert!(matches!(
        robot.reset_ticks(0).unwrap_err(),
        Error::InvalidParameter { .. }
    ));
    let short = WalkerConfig::default()
        .with_overrides([("time_limit_s", ConfigValue::Number(0.02))])
        .unwrap();
    let mut walker = Walker::new(short).unwrap();
    walker.reset_ticks(0).unwrap();
    let command = TickCommand::PdTargets {
        targets_rad: walker.state().0[2..].try_into().unwrap(),
        position_gain_n_m_per_rad: [9.0; 4],
        velocity_gain_n_m_s_per_rad: [0.1; 4],
    };
    let result = walker.step_ticks(&command, 50).unwrap();
    assert!(result.timed_out && !result.fell);
    assert_eq!(result.ticks, 20);
    assert!(matches!(
        walker.step_ticks(&command, 1).unwrap_err(),
        Error::TrialOver(_)
    ));
}
