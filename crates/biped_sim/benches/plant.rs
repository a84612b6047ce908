//! Plant throughput: 1 ms steps per second, single thread, with eq. 11 PD torques computed in
//! the loop (`cargo bench -p biped_sim --bench plant`). Inputs are deterministic (no RNG needed).

use std::hint::black_box;

use biped_sim::pd::pd_torque;
use biped_sim::plant::{BipedParams, BipedPlant};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// The allocator of the Python extension (crates/pmrl_py), so that the bench measures the rate
/// that Python gets: Rapier allocates and frees scratch buffers on every step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Steps per measured iteration.
const STEPS: u64 = 1000;

/// Targets that swing the legs back and forth at the paper's gait frequency (ω = 7 rad/s), so
/// that feet make and break contact.
fn swinging_target(step: u64) -> [f64; 4] {
    let phase = 7.0 * step as f64 * 1e-3;
    [
        0.1 + 0.3 * phase.sin(),
        0.4 + 0.3 * phase.cos(),
        0.1 - 0.3 * phase.sin(),
        0.4 - 0.3 * phase.cos(),
    ]
}

/// Position gains k (N·m/rad): the paper's 4, and its stance-knee 9 on both knees.
const KP: [f64; 4] = [4.0, 9.0, 4.0, 9.0];
/// Velocity gain b (N·m·s/rad).
const KD: f64 = 0.1;

fn run(plant: &mut BipedPlant, target: impl Fn(u64) -> [f64; 4], start: u64) {
    for step in start..start + STEPS {
        let reading = plant.sense();
        let goal = target(step);
        let torques: [f64; 4] = std::array::from_fn(|j| {
            pd_torque(
                KP[j],
                KD,
                goal[j],
                reading.joint_angles_rad[j],
                reading.joint_velocities_rad_s[j],
            )
        });
        if plant.step(black_box(&torques)).is_err() {
            // A bench that silently skipped steps would report a false rate.
            std::process::abort();
        }
    }
}

fn bench_plant(c: &mut Criterion) {
    let mut group = c.benchmark_group("plant");
    group.throughput(Throughput::Elements(STEPS));
    for (name, hanging) in [
        ("standing_pd_1000_steps", false),
        ("hanging_pd_1000_steps", true),
    ] {
        let Ok(mut plant) = BipedPlant::new(BipedParams::default(), hanging) else {
            std::process::abort();
        };
        let (q0, _) = plant.state();
        let hold = [q0[2], q0[3], q0[4], q0[5]];
        let target = move |step: u64| if hanging { swinging_target(step) } else { hold };
        let mut start = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                run(&mut plant, target, start);
                start += STEPS;
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_plant);
criterion_main!(benches);
