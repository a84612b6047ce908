//! Issue 15: a walker call that never returned and ignored Ctrl-C
//! (`period_s = 1e9, gravity 0, time_limit_s = 1e9`), torques of 1000 N·m that drove the state
//! to 1e239 without an error, and a failed rollout that left the plant advanced. Now such
//! configurations are refused, long loops poll an interrupt hook, a diverging step is an
//! error, and a failed rollout is undone.

// Tests fail by panicking; expect() names what was expected.
#![allow(clippy::expect_used)]

use biped_sim::interrupt::POLL_TICKS;
use biped_sim::plant::{pd_rollout, BipedParams, BipedPlant};
use biped_sim::walker::{ConfigValue, Walker, WalkerConfig};
use biped_sim::Error;

#[test]
fn a_configuration_whose_trial_could_not_end_is_refused() {
    let err = WalkerConfig::default()
        .with_overrides([
            ("period_s", ConfigValue::Number(1e9)),
            ("plant.gravity_m_s2", ConfigValue::Number(0.0)),
            ("time_limit_s", ConfigValue::Number(1e9)),
        ])
        .and_then(Walker::new)
        .err()
        .expect("refused");
    assert!(
        matches!(err, Error::InvalidParameter { ref name, .. } if name == "period_s"),
        "{err}"
    );
}

#[test]
fn an_interrupted_walker_stops_at_a_poll_and_ends_the_trial() {
    let mut walker = Walker::new(WalkerConfig::default()).expect("valid");
    walker.reset(0).expect("first section");
    let mut interrupted = false;
    for _ in 0..10 {
        match walker.run_option_interruptible(&[0.5, 0.0], false, &mut || true) {
            Ok(result) => assert!(!result.done(), "the walking action walks"),
            Err(Error::Interrupted) => {
                interrupted = true;
                break;
            }
            Err(other) => panic!("expected an interrupt, got {other}"),
        }
    }
    assert!(interrupted && walker.done());
    // Polled before the step of every POLL_TICKS-th tick: it stopped just before one.
    let ticks = (walker.plant().time_s() * 1e3).round() as u64;
    assert_eq!(ticks % POLL_TICKS, POLL_TICKS - 1);
    assert!(matches!(
        walker.run_option(&[0.5, 0.0], false),
        Err(Error::TrialOver(_))
    ));
}

#[test]
fn huge_torques_end_in_an_error_and_the_state_stays_finite() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let before = plant.state();
    let err = plant.step(&[1000.0, -1000.0, 1000.0, -1000.0]).err();
    assert!(
        matches!(err, Some(Error::PhysicalBoundExceeded { .. })),
        "{err:?}"
    );
    assert_eq!(plant.state(), before);
    assert!(plant.mechanical_energy_j().is_finite());
}

#[test]
fn a_failed_or_interrupted_rollout_leaves_the_plant_where_it_was() {
    let mut plant = BipedPlant::new(BipedParams::default(), false).expect("valid");
    let (q, _) = plant.state();
    let hold = [q[2], q[3], q[4], q[5]];
    let mut targets = vec![hold; 300];
    pd_rollout(
        &mut plant,
        &targets[..50],
        &[4.0; 4],
        &[0.1; 4],
        &mut || false,
    )
    .expect("holds its posture");
    let (before, time) = (plant.state(), plant.time_s());
    targets[200] = [50.0; 4];
    let err = pd_rollout(&mut plant, &targets, &[100.0; 4], &[0.1; 4], &mut || false).err();
    assert!(matches!(err, Some(Error::InvalidParameter { ref name, .. }) if name == "targets"));
    assert_eq!((plant.state(), plant.time_s()), (before, time));
    let long = vec![hold; 3 * POLL_TICKS as usize];
    let err = pd_rollout(&mut plant, &long, &[4.0; 4], &[0.1; 4], &mut || true).err();
    assert!(matches!(err, Some(Error::Interrupted)));
    assert_eq!((plant.state(), plant.time_s()), (before, time));
}
