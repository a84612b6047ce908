//! The bundled human pattern against the data's sanity figures, CSV loading, and modulation.

#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use biped_sim::modulation::{Modulation, WINDOW_END_RAD};
use biped_sim::pattern::{CsvOptions, NominalPattern, HUMAN_AMPLITUDE_SCALE};
use biped_sim::{Action, Error, JointKind, Leg};

fn human() -> NominalPattern {
    NominalPattern::human(HUMAN_AMPLITUDE_SCALE).unwrap()
}

fn deg(pattern: &NominalPattern, kind: JointKind, percent: f64) -> f64 {
    pattern
        .evaluate(kind, percent / 100.0 * TAU, 0)
        .to_degrees()
}

/// The figures of the data README (degrees, rounded to 0.1°), scaled by 0.7, within the 1°
/// detection tolerance plus the rounding.
#[test]
fn human_pattern_matches_the_data_sanity_figures() {
    let p = human();
    let close = |got: f64, want: f64| (got - 0.7 * want).abs() <= 1.0 + 0.05 * 0.7;
    for (kind, percent, want) in [
        (JointKind::Hip, 0.0, 21.6),
        (JointKind::Hip, 55.0, -9.8),
        (JointKind::Hip, 88.0, 27.9),
        (JointKind::Knee, 0.0, 3.0),
        (JointKind::Knee, 17.0, 17.5),
        (JointKind::Knee, 45.0, 8.2),
        (JointKind::Knee, 76.0, 68.0),
    ] {
        let got = deg(&p, kind, percent);
        assert!(
            close(got, want),
            "{kind:?} at {percent}%: {got} vs 0.7·{want}"
        );
    }
    // Extremes over the cycle, and where they are.
    let grid: Vec<f64> = (0..1000).map(|k| k as f64 / 10.0).collect();
    let arg = |kind, better: fn(f64, f64) -> bool| {
        grid.iter()
            .copied()
            .fold((0.0, deg(&p, kind, 0.0)), |best, pc| {
                let v = deg(&p, kind, pc);
                if better(v, best.1) {
                    (pc, v)
                } else {
                    best
                }
            })
    };
    let (hip_min_at, hip_min) = arg(JointKind::Hip, |a, b| a < b);
    let (hip_max_at, hip_max) = arg(JointKind::Hip, |a, b| a > b);
    let (knee_max_at, knee_max) = arg(JointKind::Knee, |a, b| a > b);
    assert!(close(hip_min, -9.8) && (hip_min_at - 55.0).abs() <= 2.0);
    assert!(close(hip_max, 27.9) && (hip_max_at - 88.0).abs() <= 2.0);
    assert!(close(knee_max, 68.0) && (knee_max_at - 76.0).abs() <= 2.0);
}

#[test]
fn default_selection_is_the_documented_late_swing_via_points() {
    let p = human();
    let percent = |kind: JointKind| -> Vec<f64> {
        let joint = p.joint(kind);
        joint
            .selected()
            .iter()
            .map(|&i| (joint.via_points().times[i] / TAU * 100.0).round())
            .collect()
    };
    assert_eq!(p.joint(JointKind::Hip).via_points().times.len(), 8);
    assert_eq!(p.joint(JointKind::Knee).via_points().times.len(), 10);
    assert_eq!(percent(JointKind::Hip), vec![90.0]);
    assert_eq!(percent(JointKind::Knee), vec![83.0, 89.0]);
}

#[test]
fn csv_with_a_time_column_gives_the_same_pattern_as_percent() {
    // The bundled data with its first column rewritten as time over a 1.2 s cycle.
    let mut lines = Vec::new();
    for line in biped_sim::pattern::HUMAN_GAIT_CSV.lines() {
        if line.starts_with('#') || line.starts_with("pct") {
            lines.push(line.replacen("pct", "time", 1));
            continue;
        }
        let (first, rest) = line.split_once(',').unwrap();
        let t = first.parse::<f64>().unwrap() / 100.0 * 1.2;
        lines.push(format!("{t},{rest}"));
    }
    let from_time =
        NominalPattern::from_csv_str(&lines.join("\n"), &CsvOptions::human(0.7)).unwrap();
    let reference = human();
    for k in 0..200 {
        let phase = k as f64 / 200.0 * TAU;
        for (a, b) in from_time
            .desired(phase, 0)
            .iter()
            .zip(reference.desired(phase, 0))
        {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

#[test]
fn csv_errors_name_the_problem() {
    let name = |text: &str, options: &CsvOptions| match NominalPattern::from_csv_str(text, options)
    {
        Err(Error::InvalidParameter { name, .. }) => name,
        other => panic!("unexpected {other:?}"),
    };
    let options = CsvOptions::human(0.7);
    assert_eq!(
        name("pct,hip,knee_mean\n0,1,2\n50,1,2\n100,1,2", &options),
        "hip_column"
    );
    assert_eq!(
        name("pct,hip_mean,knee_mean\n0,1,2\n50,x,2\n100,1,2", &options),
        "csv"
    );
    assert_eq!(
        name("pct,hip_mean,knee_mean\n0,1,2\n0,1,2\n100,1,2", &options),
        "csv"
    );
    assert_eq!(
        name("pct,hip_mean,knee_mean\n0,1\n50,1,2\n100,1,2", &options),
        "csv"
    );
    let mut bad_scale = options.clone();
    bad_scale.scale = 0.0;
    assert_eq!(
        name("pct,hip_mean,knee_mean\n0,1,2\n50,1,2\n100,1,2", &bad_scale),
        "scale"
    );
}

#[test]
fn selection_outside_the_window_or_repeated_is_rejected() {
    let p = human();
    // Hip via-point 4 is at 45 %: mid stance, outside the swing window.
    let times = &p.joint(JointKind::Hip).via_points().times;
    assert!((times[3] / TAU - 0.45).abs() < 0.01);
    assert!(p.clone().with_selection(&[3], &[]).is_err());
    let last = times.len() - 1;
    assert!(p.clone().with_selection(&[last, last], &[]).is_err());
    assert!(p.clone().with_selection(&[99], &[]).is_err());
    let chosen = p.with_selection(&[last, 0], &[]).unwrap();
    assert_eq!(chosen.joint(JointKind::Hip).selected(), &[0, last]);
    assert!(chosen.joint(JointKind::Knee).selected().is_empty());
}

#[test]
fn modulated_via_points_shift_only_the_selected_ones() {
    let p = human();
    let shifted = p.modulated_via_points(JointKind::Knee, 0.1);
    let joint = p.joint(JointKind::Knee);
    for (i, (a, b)) in shifted
        .values
        .iter()
        .zip(&joint.via_points().values)
        .enumerate()
    {
        let want = if joint.selected().contains(&i) {
            b + 0.1
        } else {
            *b
        };
        assert_eq!(*a, want);
    }
}

/// Desired angle of (kind, leg) at gait phase φ under modulation `m`.
fn modulated(
    p: &NominalPattern,
    m: &Modulation,
    kind: JointKind,
    leg: Leg,
    phase: f64,
    order: usize,
) -> f64 {
    let psi = biped_sim::gait::leg_phase(phase, leg);
    p.evaluate(kind, psi, order) + m.correction(kind, leg, phase, order)
}

#[test]
fn a_section_action_moves_the_selected_via_points_and_keeps_c2() {
    let p = human();
    let action = Action {
        hip_rad: 0.08,
        knee_rad: -0.12,
    };
    // Just after the π/2 section: the right leg swings.
    let phase = FRAC_PI_2 + 0.004;
    let m = Modulation::new(&p, Leg::Right, phase, action, None).unwrap();
    for kind in [JointKind::Hip, JointKind::Knee] {
        // Continuity at the switch: the correction starts at zero with zero derivatives.
        for order in 0..=2 {
            assert_eq!(m.correction(kind, Leg::Right, phase, order), 0.0);
        }
        let joint = p.joint(kind);
        for (i, (&psi, &value)) in joint
            .via_points()
            .times
            .iter()
            .zip(&joint.via_points().values)
            .enumerate()
        {
            // Gait phase at which the right leg is at psi.
            let at = biped_sim::gait::wrap_phase(psi - PI);
            let in_window = !(FRAC_PI_2..3.0 * FRAC_PI_2).contains(&at) || at <= phase;
            if in_window {
                continue;
            }
            let got = modulated(&p, &m, kind, Leg::Right, at, 0);
            let want = if joint.selected().contains(&i) {
                value + action.offset(kind)
            } else {
                value
            };
            assert!(
                (got - want).abs() < 1e-12,
                "{kind:?} via-point {i}: {got} vs {want}"
            );
        }
        // The other leg is the nominal, bit for bit.
        for k in 0..100 {
            let at = k as f64 / 100.0 * TAU;
            let left = biped_sim::gait::leg_phase(at, Leg::Left);
            assert_eq!(m.correction(kind, Leg::Left, at, 0), 0.0);
            assert_eq!(p.evaluate(kind, left, 0) + 0.0, p.evaluate(kind, left, 0));
        }
        // The correction ends at the next section with zero position, velocity, acceleration.
        let end = WINDOW_END_RAD - PI - 1e-9;
        for order in 0..=2 {
            assert!(m.correction(kind, Leg::Right, end, order).abs() < 1e-6);
            assert_eq!(m.correction(kind, Leg::Right, end + 1e-6, order), 0.0);
        }
    }
}

#[test]
fn a_new_action_mid_window_continues_position_velocity_acceleration() {
    let p = human();
    let first = Modulation::new(
        &p,
        Leg::Left,
        3.0 * FRAC_PI_2 + 0.01,
        Action {
            hip_rad: 0.1,
            knee_rad: 0.2,
        },
        None,
    )
    .unwrap();
    // Later in the same half cycle (after the wrap), a different action.
    let now = 0.2;
    let second = Modulation::new(
        &p,
        Leg::Left,
        now,
        Action {
            hip_rad: -0.05,
            knee_rad: 0.0,
        },
        Some(&first),
    )
    .unwrap();
    for kind in [JointKind::Hip, JointKind::Knee] {
        for order in 0..=2 {
            let before = modulated(&p, &first, kind, Leg::Left, now, order);
            let after = modulated(&p, &second, kind, Leg::Left, now, order);
            assert!(
                (before - after).abs() < 1e-9 * (1.0 + before.abs()),
                "{kind:?} order {order}"
            );
        }
    }
    // A zero action from rest leaves no correction at all.
    let none = Modulation::new(&p, Leg::Left, now, Action::default(), None).unwrap();
    assert!(!none.affects(JointKind::Hip, Leg::Left) && !none.affects(JointKind::Knee, Leg::Left));
    assert!(Modulation::new(
        &p,
        Leg::Left,
        now,
        Action {
            hip_rad: f64::NAN,
            knee_rad: 0.0
        },
        None
    )
    .is_err());
}
