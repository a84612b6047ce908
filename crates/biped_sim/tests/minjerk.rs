//! Minimum-jerk interpolant and via-point detection against closed forms and the defining
//! optimality property.

#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use std::f64::consts::TAU;

use biped_sim::minjerk::{detect_via_points, Boundary, MinJerk};
use biped_sim::pattern::HUMAN_GAIT_CSV;
use biped_sim::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_via_points(rng: &mut ChaCha8Rng, count: usize, span: f64) -> (Vec<f64>, Vec<f64>) {
    let mut gaps: Vec<f64> = (0..count).map(|_| rng.random_range(0.2..1.0)).collect();
    let total: f64 = gaps.iter().sum();
    gaps.iter_mut().for_each(|g| *g *= span / total);
    let mut t = rng.random_range(-1.0..1.0);
    let times = gaps
        .iter()
        .map(|g| {
            let now = t;
            t += g;
            now
        })
        .collect();
    let values = (0..count).map(|_| rng.random_range(-1.0..1.0)).collect();
    (times, values)
}

#[test]
fn single_rest_to_rest_segment_is_the_flash_hogan_quintic() {
    let (t0, t1, y0, y1) = (0.3, 1.7, -0.4, 1.1);
    let traj = MinJerk::rest_to_rest(&[t0, t1], &[y0, y1]).unwrap();
    let (h, a) = (t1 - t0, y1 - y0);
    for k in 0..=100 {
        let s = k as f64 / 100.0;
        let t = t0 + s * h;
        let expected = [
            y0 + a * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
            a / h * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)),
            a / h.powi(2) * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)),
            a / h.powi(3) * (60.0 - 360.0 * s + 360.0 * s.powi(2)),
        ];
        for (order, want) in expected.iter().enumerate() {
            let got = traj.derivative(t, order);
            assert!(
                (got - want).abs() < 1e-12 * (1.0 + want.abs()),
                "order {order} at s={s}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn interpolates_every_via_point_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for count in [1, 2, 3, 8, 25] {
        let (times, values) = random_via_points(&mut rng, count, 3.0);
        let periodic = MinJerk::periodic(&times, &values, 3.5).unwrap();
        for (t, y) in times.iter().zip(&values) {
            assert_eq!(periodic.position(*t), *y);
            assert!((periodic.position(t + 3.5) - y).abs() < 1e-12);
            assert!((periodic.position(t - 7.0) - y).abs() < 1e-12);
        }
        if count >= 2 {
            let rest = MinJerk::rest_to_rest(&times, &values).unwrap();
            for (t, y) in times.iter().zip(&values).take(count - 1) {
                assert_eq!(rest.position(*t), *y);
            }
            assert!((rest.position(times[count - 1]) - values[count - 1]).abs() < 1e-12);
        }
    }
}

#[test]
fn one_periodic_via_point_gives_a_constant() {
    let traj = MinJerk::periodic(&[0.4], &[1.5], 2.0).unwrap();
    for t in [-3.0, 0.0, 0.9, 1.7] {
        assert!((traj.position(t) - 1.5).abs() < 1e-15);
        assert!(traj.derivative(t, 1).abs() < 1e-15);
    }
}

#[test]
fn rest_to_rest_holds_its_end_values_outside_the_span() {
    let traj = MinJerk::rest_to_rest(&[0.0, 1.0, 2.0], &[0.0, 2.0, 1.0]).unwrap();
    assert_eq!(traj.position(-1.0), 0.0);
    assert_eq!(traj.position(5.0), 1.0);
    assert_eq!(traj.derivative(5.0, 1), 0.0);
}

/// The perturbation s³(1 − s)³(1 + d·s) on one segment, as polynomial coefficients in s: it
/// vanishes with its first two derivatives at both ends, so adding it keeps the via-points, the
/// boundary conditions and C² continuity.
fn bump(d: f64) -> [f64; 8] {
    let base = [0.0, 0.0, 0.0, 1.0, -3.0, 3.0, -1.0, 0.0];
    let mut out = base;
    for k in 1..8 {
        out[k] += d * base[k - 1];
    }
    out
}

fn third_derivative(coefficients: &[f64; 8], s: f64) -> f64 {
    (3..8)
        .map(|k| (k * (k - 1) * (k - 2)) as f64 * coefficients[k] * s.powi(k as i32 - 3))
        .sum()
}

/// 8-point Gauss-Legendre nodes and weights on [0, 1] (exact up to degree 15).
fn gauss_legendre_8() -> [(f64, f64); 8] {
    let nodes = [
        (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
        (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
        (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (-0.183_434_642_495_65, 0.362_683_783_378_362),
        (0.183_434_642_495_65, 0.362_683_783_378_362),
        (0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
        (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    ];
    nodes.map(|(x, w)| (0.5 * (x + 1.0), 0.5 * w))
}

/// ∫ (d³/dt³ (traj + Σ bumps))² dt over the breaks, by quadrature.
fn perturbed_jerk_integral(traj: &MinJerk, breaks: &[f64], bumps: &[(f64, [f64; 8])]) -> f64 {
    let quadrature = gauss_legendre_8();
    breaks
        .windows(2)
        .zip(bumps)
        .map(|(b, (amplitude, coefficients))| {
            let h = b[1] - b[0];
            quadrature
                .iter()
                .map(|&(s, w)| {
                    // Evaluate the spline strictly inside the segment.
                    let jerk = traj.derivative(b[0] + s * h, 3)
                        + amplitude * third_derivative(coefficients, s) / h.powi(3);
                    w * h * jerk * jerk
                })
                .sum::<f64>()
        })
        .sum()
}

#[test]
fn perturbations_keeping_the_via_points_never_lower_the_jerk_integral() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for trial in 0..200 {
        let count = rng.random_range(2..10);
        let (times, values) = random_via_points(&mut rng, count, 2.0);
        let (traj, breaks) = if trial % 2 == 0 {
            let period = 2.5;
            let mut breaks = times.clone();
            breaks.push(times[0] + period);
            (MinJerk::periodic(&times, &values, period).unwrap(), breaks)
        } else {
            (
                MinJerk::rest_to_rest(&times, &values).unwrap(),
                times.clone(),
            )
        };
        let zero: Vec<(f64, [f64; 8])> = (1..breaks.len()).map(|_| (0.0, bump(0.0))).collect();
        let optimum = perturbed_jerk_integral(&traj, &breaks, &zero);
        assert!((optimum - traj.jerk_integral()).abs() <= 1e-9 * optimum.max(1.0));
        let bumps: Vec<(f64, [f64; 8])> = (1..breaks.len())
            .map(|_| {
                (
                    rng.random_range(-0.5..0.5),
                    bump(rng.random_range(-2.0..2.0)),
                )
            })
            .collect();
        let perturbed = perturbed_jerk_integral(&traj, &breaks, &bumps);
        let bump_only = perturbed - optimum;
        assert!(
            perturbed >= optimum,
            "trial {trial}: perturbed {perturbed} < optimum {optimum}"
        );
        // Optimality: the cross term ∫ S''' g''' vanishes, so the increase is J(g) alone.
        let j_g = {
            let empty = MinJerk::periodic(
                &[breaks[0]],
                &[0.0],
                breaks[breaks.len() - 1] - breaks[0] + 1.0,
            )
            .unwrap();
            perturbed_jerk_integral(&empty, &breaks, &bumps)
        };
        assert!(
            (bump_only - j_g).abs() <= 1e-7 * (optimum + j_g),
            "trial {trial}: cross term {} not zero",
            bump_only - j_g
        );
    }
}

#[test]
fn invalid_inputs_name_the_argument() {
    let name = |err: Error| match err {
        Error::InvalidParameter { name, .. } => name,
        other => panic!("unexpected {other:?}"),
    };
    let e = MinJerk::rest_to_rest(&[0.0, 0.0], &[1.0, 2.0]).unwrap_err();
    assert_eq!(name(e), "times");
    let e = MinJerk::rest_to_rest(&[0.0], &[1.0]).unwrap_err();
    assert_eq!(name(e), "times");
    let e = MinJerk::rest_to_rest(&[0.0, 1.0], &[1.0]).unwrap_err();
    assert_eq!(name(e), "values");
    let e = MinJerk::periodic(&[0.0, 1.0], &[1.0, f64::NAN], 2.0).unwrap_err();
    assert_eq!(name(e), "times/values");
    let e = MinJerk::periodic(&[0.0, 1.0], &[1.0, 0.0], 1.0).unwrap_err();
    assert_eq!(name(e), "period");
    let e = MinJerk::new(
        &[0.0, 1.0],
        &[1.0, 0.0],
        Boundary::Clamped {
            start: [f64::INFINITY, 0.0],
            end: [0.0, 0.0],
        },
    )
    .unwrap_err();
    assert_eq!(name(e), "start");
    let e = detect_via_points(&[0.0, 1.0], &[0.0, 1.0], -1.0, None).unwrap_err();
    assert_eq!(name(e), "tolerance");
}

fn human_column(column: usize) -> (Vec<f64>, Vec<f64>) {
    let rows: Vec<Vec<f64>> = HUMAN_GAIT_CSV
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect();
    let cycle = &rows[..rows.len() - 1];
    (
        cycle.iter().map(|r| r[0] / 100.0 * TAU).collect(),
        cycle
            .iter()
            .map(|r| (0.7 * r[column]).to_radians())
            .collect(),
    )
}

#[test]
fn detection_meets_its_tolerance_on_the_human_gait_deterministically() {
    for column in [1, 3] {
        let (phases, angles) = human_column(column);
        for tolerance_deg in [0.25, 1.0, 3.0] {
            let tolerance = f64::to_radians(tolerance_deg);
            let via = detect_via_points(&phases, &angles, tolerance, Some(TAU)).unwrap();
            let again = detect_via_points(&phases, &angles, tolerance, Some(TAU)).unwrap();
            assert_eq!(via, again);
            let fit = MinJerk::periodic(&via.times, &via.values, TAU).unwrap();
            let worst = phases
                .iter()
                .zip(&angles)
                .map(|(p, y)| (fit.position(*p) - y).abs())
                .fold(0.0, f64::max);
            assert!(worst <= tolerance, "column {column}: {worst} > {tolerance}");
            // Via-points are samples of the observation.
            for (t, y) in via.times.iter().zip(&via.values) {
                let k = phases.iter().position(|p| p == t).unwrap();
                assert_eq!(angles[k], *y);
            }
        }
    }
}

#[test]
fn rest_to_rest_detection_meets_its_tolerance() {
    let times: Vec<f64> = (0..=200).map(|k| k as f64 * 0.005).collect();
    // A reach with a bump: starts and ends at rest.
    let values: Vec<f64> = times
        .iter()
        .map(|t| {
            let s: f64 = *t;
            (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
                + 0.3 * (std::f64::consts::PI * s).sin().powi(4) * (4.0 * s).cos()
        })
        .collect();
    let via = detect_via_points(&times, &values, 1e-3, None).unwrap();
    assert_eq!(via.times[0], 0.0);
    assert_eq!(*via.times.last().unwrap(), 1.0);
    let fit = MinJerk::rest_to_rest(&via.times, &via.values).unwrap();
    for (t, y) in times.iter().zip(&values) {
        assert!((fit.position(*t) - y).abs() <= 1e-3);
    }
}
