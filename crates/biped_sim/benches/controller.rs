//! Per-tick cost of the walking controller (phase, stance, modulated pattern, PD) on a seeded
//! synthetic sensor stream, with and without an active modulation; and one interpolant
//! evaluation.

#![allow(clippy::expect_used)] // a bench on fixed valid inputs: failing loudly is right

use std::hint::black_box;

use biped_sim::pattern::HUMAN_AMPLITUDE_SCALE;
use biped_sim::{Action, ControllerParams, NominalPattern, SensorReading, WalkingController};
use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DT: f64 = 0.001;
/// Readings per stream: a bit over one gait cycle at 1 kHz.
const STREAM_LENGTH: usize = 1024;

/// Seeded readings with random joint states and a left/right contact pattern that produces
/// touchdowns every 450 ticks.
fn stream() -> Vec<SensorReading> {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    (0..STREAM_LENGTH)
        .map(|k| SensorReading {
            time_s: k as f64 * DT,
            joint_angles_rad: std::array::from_fn(|_| rng.random_range(-0.5..0.5)),
            joint_velocities_rad_s: std::array::from_fn(|_| rng.random_range(-3.0..3.0)),
            foot_contact: [k % 900 < 500, (k + 450) % 900 < 500],
            hip_position_m: [k as f64 * 3e-4, 0.42],
            hip_velocity_m_s: [0.3, 0.0],
        })
        .collect()
}

fn bench_tick(c: &mut Criterion) {
    let pattern = NominalPattern::human(HUMAN_AMPLITUDE_SCALE).expect("bundled pattern loads");
    let readings = stream();
    for (name, action) in [
        ("controller_tick_nominal", None),
        (
            "controller_tick_modulated",
            Some(Action {
                hip_rad: 0.05,
                knee_rad: -0.1,
            }),
        ),
    ] {
        let mut controller =
            WalkingController::new(pattern.clone(), ControllerParams::simulation())
                .expect("valid parameters");
        let mut index = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                let reading = &readings[index % STREAM_LENGTH];
                index += 1;
                let torques = controller.tick(black_box(reading), DT);
                if let (Some(action), Some(_)) = (action, controller.section_crossed()) {
                    controller.set_action(action).expect("finite action");
                }
                black_box(torques)
            })
        });
    }
    let hip = pattern
        .joint(biped_sim::JointKind::Hip)
        .trajectory()
        .clone();
    let mut phase = 0.0;
    c.bench_function("minjerk_position", |b| {
        b.iter(|| {
            phase = (phase + 0.0137) % std::f64::consts::TAU;
            black_box(hip.position(black_box(phase)))
        })
    });
}

criterion_group!(benches, bench_tick);
criterion_main!(benches);
