//! The trial engine driven by a plant of its own (a `BipedPlant` stepped here, as any outside
//! simulator or robot would) gives the walker's results bit for bit; lost ticks repeat the
//! step's reward; bad readings change nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use biped_sim::plant::BipedPlant;
use biped_sim::walker::{Elapsed, SectionResult, TrialEngine, Walker, WalkerConfig};
use biped_sim::Error;

/// One option of `engine` on `plant`, from `torques`: returns the result and the torques to
/// apply next.
fn run_option(
    engine: &mut TrialEngine,
    plant: &mut BipedPlant,
    mut torques: [f64; 4],
) -> (SectionResult, [f64; 4]) {
    let elapsed = Elapsed {
        ticks: 1,
        dt_s: plant.params().timestep_s,
    };
    loop {
        plant.step(&torques).unwrap();
        let step = engine.tick(&plant.sense(), &torques, elapsed).unwrap();
        if let Some(next) = step.torques_n_m {
            torques = next;
        }
        if let Some(result) = step.result {
            return (result, torques);
        }
    }
}

/// The trial of `config` reset with `seed` under `u(i)`, on the walker and on an engine
/// stepped by an outside plant placed at the walker's start.
fn both(config: WalkerConfig, seed: u64, u: impl Fn(usize) -> Vec<f64>) {
    let mut walker = Walker::new(config).unwrap();
    let (q, qd) = walker.start_state(seed).unwrap();
    let mut expected = vec![walker.reset(seed).unwrap()];
    while !expected.last().unwrap().done() && expected.len() < 40 {
        expected.push(walker.run_option(&u(expected.len()), false).unwrap());
    }
    let mut plant = BipedPlant::new(config.plant, false).unwrap();
    plant.set_state(&q, &qd).unwrap();
    let mut engine = TrialEngine::new(config).unwrap();
    let torques = engine.begin(&plant.sense()).unwrap();
    let (first, mut torques) = run_option(&mut engine, &mut plant, torques);
    let mut got = vec![first];
    while got.len() < expected.len() {
        engine.act(&u(got.len()), false).unwrap();
        let (result, next) = run_option(&mut engine, &mut plant, torques);
        got.push(result);
        torques = next;
    }
    assert_eq!(got, expected);
    assert!(expected.last().unwrap().done() && expected.len() > 3);
}

#[test]
fn an_outside_plant_gives_the_walkers_results_bit_for_bit() {
    both(WalkerConfig::simulation(), 0, |_| vec![0.4, -0.2]);
    let noisy = {
        let mut config = WalkerConfig::simulation();
        config.start.initial_angle_noise_rad = 0.05;
        config
    };
    both(noisy, 2, |i| vec![0.1 * (i % 4) as f64, -0.1]);
    both(WalkerConfig::robot(), 0, |i| {
        vec![0.1 + 0.05 * (i % 3) as f64]
    });
}

fn begun() -> (TrialEngine, BipedPlant) {
    let config = {
        let mut config = WalkerConfig::simulation();
        config.reward.discount_per_step = 0.999;
        config.limits.time_limit_s = 0.005;
        config
    };
    let mut plant = BipedPlant::new(config.plant, false).unwrap();
    let mut walker = Walker::new(config).unwrap();
    let (q, qd) = walker.start_state(0).unwrap();
    plant.set_state(&q, &qd).unwrap();
    let mut engine = TrialEngine::new(config).unwrap();
    engine.begin(&plant.sense()).unwrap();
    (engine, plant)
}

#[test]
fn a_reading_for_lost_ticks_pays_each_tick_and_counts_it() {
    let (mut one_by_one, mut plant) = begun();
    let mut at_once = one_by_one.clone();
    let torques = [0.5, -0.2, 0.1, 0.3];
    plant.step(&torques).unwrap();
    let reading = plant.sense();
    for _ in 0..2 {
        let step = one_by_one
            .tick(
                &reading,
                &torques,
                Elapsed {
                    ticks: 1,
                    dt_s: 0.001,
                },
            )
            .unwrap();
        assert!(step.result.is_none());
    }
    let lost = Elapsed {
        ticks: 2,
        dt_s: 0.001,
    };
    assert!(at_once
        .tick(&reading, &torques, lost)
        .unwrap()
        .result
        .is_none());
    assert_eq!(one_by_one.ticks(), 2);
    assert_eq!(at_once.ticks(), 2);
    let three = Elapsed {
        ticks: 3,
        dt_s: 0.003,
    };
    let a = one_by_one
        .tick(&reading, &torques, three)
        .unwrap()
        .result
        .unwrap();
    let b = at_once
        .tick(&reading, &torques, three)
        .unwrap()
        .result
        .unwrap();
    let gamma_5 = (0..5).fold(1.0, |d: f64, _| d * 0.999);
    assert!(a.timed_out && a.ticks == 5 && a.discount == gamma_5);
    assert_eq!(a.discounted_reward, b.discounted_reward);
    assert_eq!((a.reward, a.discount), (b.reward, b.discount));
    let per_tick = a.reward / 5.0;
    assert!((a.discounted_reward - per_tick * (1.0 - 0.999f64.powi(5)) / 0.001).abs() < 1e-12);
}

#[test]
fn bad_readings_and_calls_out_of_order_change_nothing() {
    let (mut engine, mut plant) = begun();
    let before = format!("{engine:?}");
    let good = plant.sense();
    let one = Elapsed {
        ticks: 1,
        dt_s: 0.001,
    };
    let mut nan = good;
    nan.joint_velocities_rad_s[2] = f64::NAN;
    let mut inf = good;
    inf.hip_position_m[1] = f64::INFINITY;
    let mut overflowing = good;
    overflowing.joint_angles_rad = [1e308, -1e308, 1e308, -1e308];
    for (reading, torques, elapsed) in [
        (nan, [0.0; 4], one),
        (inf, [0.0; 4], one),
        (overflowing, [0.0; 4], one),
        (good, [f64::NAN, 0.0, 0.0, 0.0], one),
        (good, [0.0; 4], Elapsed { ticks: 0, ..one }),
        (
            good,
            [0.0; 4],
            Elapsed {
                ticks: 10_000,
                ..one
            },
        ),
        (good, [0.0; 4], Elapsed { dt_s: -1e-3, ..one }),
        (good, [0.0; 4], Elapsed { dt_s: 0.45, ..one }),
    ] {
        let err = engine.tick(&reading, &torques, elapsed).unwrap_err();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{err}");
        assert_eq!(format!("{engine:?}"), before);
    }
    assert!(matches!(
        engine.act(&[0.0, 0.0], false),
        Err(Error::TrialOver(_))
    ));
    assert!(matches!(
        engine.act(&[0.0], false),
        Err(Error::InvalidParameter { .. })
    ));
    assert_eq!(format!("{engine:?}"), before);
    plant.step(&[0.0; 4]).unwrap();
    assert!(engine.tick(&plant.sense(), &[0.0; 4], one).is_ok());
    assert_eq!(engine.ticks(), 1);
    // A trial whose first reading the controller refuses never runs.
    let mut fresh = TrialEngine::new(WalkerConfig::simulation()).unwrap();
    let refused = fresh.begin(&overflowing).unwrap_err();
    assert!(
        matches!(refused, Error::InvalidParameter { .. }),
        "{refused}"
    );
    let over = fresh.tick(&good, &[0.0; 4], one).unwrap_err();
    assert!(
        matches!(over, Error::TrialOver(_)) && !fresh.running(),
        "{over}"
    );
}
