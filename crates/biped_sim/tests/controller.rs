//! The walking controller fed synthetic sensor streams: phase, resets, stance, eq. 11 torques,
//! sections, and input validation.

#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use biped_sim::gait::wrap_phase;
use biped_sim::pattern::HUMAN_AMPLITUDE_SCALE;
use biped_sim::{
    Action, ControllerParams, Error, Leg, NominalPattern, PdGains, Section, SensorReading,
    WalkingController,
};

const DT: f64 = 0.001;

fn controller(params: ControllerParams) -> WalkingController {
    WalkingController::new(
        NominalPattern::human(HUMAN_AMPLITUDE_SCALE).unwrap(),
        params,
    )
    .unwrap()
}

/// A reading with joint values that vary per tick (so the PD terms are not trivial).
fn reading(tick: usize, contact: [bool; 2]) -> SensorReading {
    let x = tick as f64;
    SensorReading {
        time_s: x * DT,
        joint_angles_rad: [0.1 * (0.01 * x).sin(), 0.3, -0.2 + 1e-4 * x, 0.05],
        joint_velocities_rad_s: [0.5, -0.25 * (0.02 * x).cos(), 1.5, -0.7],
        foot_contact: contact,
        hip_position_m: [0.01 * x, 0.45],
        hip_velocity_m_s: [0.3, 0.0],
    }
}

/// Eq. 11 written out independently: τ_j = k_j (θ_d − θ) − b θ̇ with k = 9 on the stance knee.
fn expected_torques(
    pattern: &NominalPattern,
    phase: f64,
    stance: Leg,
    r: &SensorReading,
) -> [f64; 4] {
    let desired = pattern.desired(phase, 0);
    let stance_knee = match stance {
        Leg::Left => 1,
        Leg::Right => 3,
    };
    std::array::from_fn(|j| {
        let k = if j == stance_knee { 9.0 } else { 4.0 };
        k * (desired[j] - r.joint_angles_rad[j]) - 0.1 * r.joint_velocities_rad_s[j]
    })
}

#[test]
fn phase_advances_at_omega_and_torques_are_eq_11_bit_for_bit() {
    let mut c = controller(ControllerParams::simulation());
    let omega = TAU / 0.9;
    let mut phase = 0.7;
    for tick in 1..2000 {
        let r = reading(tick, [true, false]);
        let torques = c.tick(&r, DT).unwrap();
        phase += omega * DT;
        if phase >= TAU {
            phase -= TAU;
        }
        assert_eq!(c.phase_rad(), phase, "tick {tick}");
        assert_eq!(c.stance(), Leg::Left);
        assert_eq!(torques, expected_torques(c.pattern(), phase, Leg::Left, &r));
    }
}

#[test]
fn touchdowns_reset_the_phase_exactly_and_switch_the_stance_knee_gain() {
    let mut c = controller(ControllerParams::simulation());
    let pattern = c.pattern().clone();
    // Left stance; right foot in the air from tick 1, lands at tick 300; left lifts at 350 and
    // lands at 700; the stance foot bounces in between (ignored), and so does the swinging left
    // foot at tick 360 (60 ms after the right touchdown, inside the 0.15 s debounce).
    let contacts = |tick: usize| -> [bool; 2] {
        let left = !(350..700).contains(&tick) || tick == 360;
        let right = tick >= 300 || tick == 0;
        [left, right]
    };
    let mut stance_changes = Vec::new();
    for tick in 1..1000 {
        let r = reading(tick, contacts(tick));
        let before = c.stance();
        let torques = c.tick(&r, DT).unwrap();
        if c.stance() != before {
            stance_changes.push((tick, c.stance(), c.phase_rad()));
        }
        assert_eq!(
            torques,
            expected_torques(&pattern, c.phase_rad(), c.stance(), &r),
            "tick {tick}"
        );
    }
    assert_eq!(
        stance_changes,
        vec![(300, Leg::Right, PI + 0.7), (700, Leg::Left, 0.7)]
    );
}

#[test]
fn stance_foot_contact_changes_are_ignored() {
    let mut c = controller(ControllerParams::simulation());
    for tick in 1..200 {
        // Left (stance) foot flickers; right foot stays up.
        c.tick(&reading(tick, [tick % 3 == 0, false]), DT).unwrap();
        assert_eq!(c.stance(), Leg::Left);
    }
    // A right foot that starts on the ground must lift before its touchdown counts.
    let mut c = controller(ControllerParams::simulation());
    c.tick(&reading(1, [true, true]), DT).unwrap();
    assert_eq!(c.stance(), Leg::Left);
}

#[test]
fn sections_are_reported_in_the_crossing_tick_and_alternate() {
    let mut c = controller(ControllerParams::simulation());
    let omega = TAU / 0.9;
    let mut crossings = Vec::new();
    for tick in 1..1200 {
        let before = c.phase_rad();
        c.tick(&reading(tick, [true, false]), DT).unwrap();
        if let Some(section) = c.section_crossed() {
            let after = c.phase_rad();
            // The section lies in (before, after] along the forward motion.
            let ahead = wrap_phase(section.phase_rad() - before);
            assert!(ahead > 0.0 && ahead <= omega * DT + 1e-15);
            assert!(wrap_phase(after - section.phase_rad()) < omega * DT + 1e-12);
            assert_eq!(c.last_section().unwrap().time_s, tick as f64 * DT);
            crossings.push(section);
        }
    }
    // 1.2 s at T = 0.9 s from φ = 0.7: π/2, 3π/2, π/2 (wrapped), 3π/2 is at 0.7 + ω·t.
    assert_eq!(
        crossings,
        vec![Section::HalfPi, Section::ThreeHalvesPi, Section::HalfPi]
    );
}

#[test]
fn a_backward_reset_does_not_report_the_same_section_twice() {
    let mut c = controller(ControllerParams::simulation());
    // Right stance just before π/2, left foot in the air.
    c.reset_to(FRAC_PI_2 - 0.003, Leg::Right).unwrap();
    let mut seen = Vec::new();
    for tick in 1..10 {
        c.tick(&reading(tick, [false, true]), DT).unwrap();
        seen.extend(c.section_crossed());
    }
    assert_eq!(seen, vec![Section::HalfPi]);
    // A late left touchdown: back from ≈ 1.6 to 0.7; re-crossing π/2 is not reported again,
    // the next section is 3π/2.
    seen.clear();
    for tick in 10..700 {
        c.tick(&reading(tick, [true, false]), DT).unwrap();
        if tick == 10 {
            assert_eq!(c.phase_rad(), 0.7);
        }
        seen.extend(c.section_crossed());
    }
    assert_eq!(seen, vec![Section::ThreeHalvesPi]);
}

#[test]
fn an_early_touchdown_that_jumps_over_a_section_reports_it() {
    // 0.09 s after the right touchdown: only without the debounce is this a touchdown.
    let mut c = controller(ControllerParams {
        min_swing_s: 0.0,
        ..ControllerParams::simulation()
    });
    c.reset_to(4.5, Leg::Right).unwrap();
    c.tick(&reading(1, [false, true]), DT).unwrap();
    c.tick(&reading(2, [true, true]), DT).unwrap();
    assert_eq!(c.phase_rad(), 0.7);
    assert_eq!(c.section_crossed(), Some(Section::ThreeHalvesPi));
}

#[test]
fn an_action_at_a_section_modulates_the_swing_leg_only_and_expires_at_the_next() {
    let mut c = controller(ControllerParams::simulation());
    let nominal = c.pattern().clone();
    let mut tick = 1;
    while c.section_crossed().is_none() {
        c.tick(&reading(tick, [true, false]), DT).unwrap();
        tick += 1;
    }
    assert_eq!(c.section_crossed(), Some(Section::HalfPi));
    let before = c.snapshot();
    c.set_action(Action {
        hip_rad: 0.1,
        knee_rad: 0.1,
    })
    .unwrap();
    let after = c.snapshot();
    assert_eq!(after.modulation.unwrap().0, Leg::Right);
    for j in 0..4 {
        assert!((before.desired_angles_rad[j] - after.desired_angles_rad[j]).abs() < 1e-15);
        assert!(
            (before.desired_velocities_rad_s[j] - after.desired_velocities_rad_s[j]).abs() < 1e-12
        );
        assert!(
            (before.desired_accelerations_rad_s2[j] - after.desired_accelerations_rad_s2[j]).abs()
                < 1e-9
        );
    }
    let mut deviated = false;
    loop {
        let r = reading(tick, [true, false]);
        c.tick(&r, DT).unwrap();
        tick += 1;
        if c.section_crossed().is_some() {
            break;
        }
        let phase = c.phase_rad();
        let d = c.desired(phase, 0);
        let n = nominal.desired(phase, 0);
        assert_eq!(
            (d[0], d[1]),
            (n[0], n[1]),
            "the stance leg follows the nominal"
        );
        deviated |= d[2] != n[2] && d[3] != n[3];
    }
    assert!(deviated);
    assert!(c.modulation().is_none());
    let phase = c.phase_rad();
    assert_eq!(c.desired(phase, 0), nominal.desired(phase, 0));
}

#[test]
fn zero_actions_reproduce_the_nominal_bit_for_bit() {
    let mut c = controller(ControllerParams::simulation());
    let mut plain = controller(ControllerParams::simulation());
    for tick in 1..2000 {
        let r = reading(tick, [true, false]);
        let a = c.tick(&r, DT).unwrap();
        if c.section_crossed().is_some() {
            c.set_action(Action::default()).unwrap();
        }
        assert_eq!(a, plain.tick(&r, DT).unwrap());
    }
}

#[test]
fn bad_inputs_are_rejected_and_leave_the_state_unchanged() {
    let mut c = controller(ControllerParams::simulation());
    for tick in 1..200 {
        c.tick(&reading(tick, [true, false]), DT).unwrap();
    }
    let before = c.snapshot();
    let name = |err: Error| match err {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("unexpected {other:?}"),
    };
    let mut r = reading(200, [true, true]);
    r.joint_angles_rad[2] = f64::NAN;
    assert_eq!(name(c.tick(&r, DT).unwrap_err()), "joint_angles");
    let mut r = reading(200, [true, true]);
    r.hip_velocity_m_s[0] = f64::INFINITY;
    assert_eq!(name(c.tick(&r, DT).unwrap_err()), "hip_velocity");
    assert_eq!(
        name(c.tick(&reading(200, [true, true]), -DT).unwrap_err()),
        "dt"
    );
    assert_eq!(
        name(c.tick(&reading(200, [true, true]), 0.45).unwrap_err()),
        "dt"
    );
    assert_eq!(
        name(
            c.set_action(Action {
                hip_rad: 0.0,
                knee_rad: f64::NAN
            })
            .unwrap_err()
        ),
        "knee action"
    );
    assert_eq!(name(c.reset_to(TAU, Leg::Left).unwrap_err()), "phase");
    assert_eq!(c.snapshot(), before);
    // The rejected readings (right foot down) were not recorded: the next accepted one is the
    // right touchdown (0.2 s into the swing, past the debounce).
    c.tick(&reading(200, [true, true]), DT).unwrap();
    assert_eq!(c.stance(), Leg::Right);
    assert_eq!(c.phase_rad(), PI + 0.7);
}

#[test]
fn parameters_are_validated_at_construction() {
    let pattern = NominalPattern::human(HUMAN_AMPLITUDE_SCALE).unwrap();
    let name = |params: ControllerParams| match WalkingController::new(pattern.clone(), params) {
        Err(Error::InvalidParameter { name, .. }) => name,
        other => panic!("unexpected {other:?}"),
    };
    let mut p = ControllerParams::simulation();
    p.pd.stance_knee_position_gain_n_m_per_rad = -1.0;
    assert_eq!(name(p), "stance_knee_position_gain");
    let mut p = ControllerParams::simulation();
    p.pd.torque_limit_n_m = Some(0.0);
    assert_eq!(name(p), "torque_limit_n_m");
    let mut p = ControllerParams::simulation();
    p.oscillator.phase_reset_rad = PI;
    assert_eq!(name(p), "phase_reset_rad");
    let mut p = ControllerParams::simulation();
    p.oscillator.frequency_rad_s = f64::NAN;
    assert_eq!(name(p), "frequency_rad_s");
    let mut p = ControllerParams::simulation();
    p.initial_phase_rad = -0.1;
    assert_eq!(name(p), "initial_phase_rad");
    for bad in [-0.01, 0.45, f64::NAN] {
        let mut p = ControllerParams::simulation();
        p.min_swing_s = bad;
        assert_eq!(name(p), "min_swing_s", "{bad}");
    }
}

#[test]
fn the_torque_limit_clamps_symmetrically() {
    let mut params = ControllerParams::simulation();
    params.pd = PdGains {
        torque_limit_n_m: Some(0.2),
        ..PdGains::paper()
    };
    let mut c = controller(params);
    let mut r = reading(1, [true, false]);
    r.joint_angles_rad = [3.0, -3.0, 0.0, 0.0];
    r.joint_velocities_rad_s = [0.0; 4];
    let torques = c.tick(&r, DT).unwrap();
    assert_eq!(torques[0], -0.2);
    assert_eq!(torques[1], 0.2);
    assert!(torques[2].abs() <= 0.2);
}

#[test]
fn reset_restores_the_initial_state() {
    let mut c = controller(ControllerParams::robot());
    let fresh = c.snapshot();
    for tick in 1..400 {
        c.tick(&reading(tick, [tick < 100, tick > 200]), DT)
            .unwrap();
        if c.section_crossed().is_some() {
            c.set_action(Action {
                hip_rad: 0.0,
                knee_rad: 0.05,
            })
            .unwrap();
        }
    }
    assert_ne!(c.snapshot(), fresh);
    c.reset();
    assert_eq!(c.snapshot(), fresh);
    assert_eq!(c.phase_rad(), 0.3);
}
