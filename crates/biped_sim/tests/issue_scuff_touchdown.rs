//! Regression: the stance tracker took every rising edge of the swing foot's contact as a
//! touchdown, so in the `robot` walker preset the new swing foot's scuff about 0.09 s after
//! lift-off reset the phase and switched the stance leg, and "30 steps" took 8.5 s instead of
//! about 11 s. A touchdown now counts only `min_swing_s` after the last one.

#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::f64::consts::{PI, TAU};

use biped_sim::walker::{Walker, WalkerConfig};
use biped_sim::{ControllerParams, Leg, NominalPattern, SensorReading, WalkingController};

const DT: f64 = 0.001;

fn robot_controller(min_swing_s: f64) -> WalkingController {
    let params = ControllerParams {
        min_swing_s,
        ..ControllerParams::robot()
    };
    WalkingController::new(NominalPattern::human(0.7).unwrap(), params).unwrap()
}

fn reading(tick: usize, foot_contact: [bool; 2]) -> SensorReading {
    SensorReading {
        time_s: tick as f64 * DT,
        foot_contact,
        hip_position_m: [0.0, 0.45],
        ..SensorReading::default()
    }
}

/// Right (swing) foot after a left touchdown: on the ground until it lifts at 20 ms, a 2 ms
/// contact bounce at 30 ms, a 1 ms scuff at 90 ms (where the simulated robot scuffs), then
/// the real touchdown at 340 ms.
fn right_contact(tick: usize) -> bool {
    tick < 20 || (30..32).contains(&tick) || tick == 90 || tick >= 340
}

#[test]
fn a_contact_bounce_after_lift_off_neither_resets_the_phase_nor_switches_the_stance_leg() {
    let mut c = robot_controller(0.15);
    let omega = TAU / 0.84;
    let mut phase = 0.3;
    for tick in 1..340 {
        c.tick(&reading(tick, [true, right_contact(tick)]), DT)
            .unwrap();
        phase += omega * DT;
        assert_eq!(c.phase_rad(), phase, "tick {tick}: the phase runs on at ω");
        assert_eq!(c.stance(), Leg::Left, "tick {tick}");
    }
    c.tick(&reading(340, [true, right_contact(340)]), DT)
        .unwrap();
    assert_eq!(c.stance(), Leg::Right, "the real touchdown counts");
    assert_eq!(c.phase_rad(), PI + 0.3, "and resets the phase");
}

#[test]
fn without_the_debounce_the_same_stream_takes_the_bounce_for_a_touchdown() {
    let mut c = robot_controller(0.0);
    for tick in 1..=30 {
        c.tick(&reading(tick, [true, right_contact(tick)]), DT)
            .unwrap();
    }
    assert_eq!(c.stance(), Leg::Right);
    assert_eq!(c.phase_rad(), PI + 0.3);
}

#[test]
fn the_window_is_timed_from_the_last_touchdown_not_from_the_last_contact() {
    // A touchdown one tick inside the window is ignored, one tick past it counts, however
    // recently the foot touched (here 2 ms before, which would restart a lift-off timer).
    for (landing, counts) in [(149, false), (151, true)] {
        let mut c = robot_controller(0.15);
        for tick in 1..=landing {
            let right = tick < 20 || tick == landing - 3 || tick == landing;
            c.tick(&reading(tick, [true, right]), DT).unwrap();
        }
        let expected = if counts { Leg::Right } else { Leg::Left };
        assert_eq!(c.stance(), expected, "landing at {landing} ms");
    }
}

#[test]
fn reset_to_starts_the_window_at_the_touchdown_the_phase_implies() {
    // Left stance at φ = 0.3 + ω·0.5 s: the left foot landed 0.5 s ago, so a right touchdown
    // at once counts; at φ_reset it has just landed, and the same contact is a bounce.
    let omega = TAU / 0.84;
    for (phase, counts) in [(0.3 + omega * 0.5, true), (0.3, false)] {
        let mut c = robot_controller(0.15);
        c.reset_to(phase, Leg::Left).unwrap();
        c.tick(&reading(1, [true, false]), DT).unwrap();
        c.tick(&reading(2, [true, true]), DT).unwrap();
        let expected = if counts { Leg::Right } else { Leg::Left };
        assert_eq!(c.stance(), expected, "reset at φ = {phase}");
    }
}

/// The walker-level symptom: with the robot preset, touchdowns come at the rate the period
/// allows. A step lasts about (π − φ_reset)/ω (the reset advances the phase by φ_reset), so
/// over the pattern's part of a trial there are at most 1.2 × ω/(π − φ_reset) touchdowns per
/// second (3.16/s; the scuffs made it 4.0/s), and 30 steps take at least 0.8 × 30 × that step
/// time (9.1 s; the scuffs made it 8.5 s). The learning problem stays: u = 0 falls before the
/// 30-step limit, knee +0.1 rad reaches it.
#[test]
fn robot_preset_touchdowns_come_at_the_rate_of_the_period() {
    let config = WalkerConfig::robot();
    let omega = TAU / config.controller.period_s;
    let step_time_s = (PI - config.controller.phase_reset_rad) / omega;
    let mut walker = Walker::new(config).unwrap();

    let mut last = walker.reset(0).unwrap();
    let (start_steps, start_time) = (last.steps, last.time_s);
    while !last.done() {
        last = walker.run_option(&[0.1], false).unwrap();
    }
    assert!(!last.fell && last.steps == 30, "knee +0.1 walks: {last:?}");
    let rate = f64::from(last.steps - start_steps) / (last.time_s - start_time);
    println!(
        "knee +0.1: 30 steps in {:.2} s, {rate:.2} touchdowns/s in the pattern's part",
        last.time_s
    );
    assert!(rate <= 1.2 / step_time_s, "{rate} touchdowns/s");
    assert!(last.time_s >= 0.8 * 30.0 * step_time_s, "{} s", last.time_s);

    let mut zero = walker.reset(0).unwrap();
    while !zero.done() {
        zero = walker.run_option(&[0.0], false).unwrap();
    }
    assert!(zero.fell && zero.steps < 30, "u = 0 falls: {zero:?}");
}
