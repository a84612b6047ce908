//! A fingerprint and the rate of six seeded walker trials, for trying a change of the plant or
//! of Rapier's settings: the same fingerprint means bit-identical trials (every option's state,
//! hip position, rewards, ticks and fall flag hashed from their bits), and under
//! `valgrind --tool=callgrind` the instruction count compares costs on a loaded machine
//! (docs/speed.md). Trials 0-2 walk near a constant offset that walks, 3-5 take random actions
//! over the learner's ±0.6 rad box, up to 40 options each.
//!
//! Run: `cargo bench -p biped_sim --bench walker_fingerprint [-- REPEATS]` (0 repeats builds the
//! walker only: its instructions are the constant to subtract).

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::process::ExitCode;
use std::time::Instant;

use biped_sim::walker::{Walker, WalkerConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The allocator of the Python extension (crates/pmrl_py).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Walker reset seeds; the first half walk, the second take random actions.
const SEEDS: u64 = 6;
/// Options per trial at most.
const MAX_OPTIONS: usize = 40;

/// Runs the trials once; hashes them into `hasher` if given; returns (ticks, distance walked).
fn trials(
    walker: &mut Walker,
    mut hasher: Option<&mut DefaultHasher>,
) -> biped_sim::Result<(u64, f64)> {
    let (mut ticks, mut walked) = (0, 0.0);
    for seed in 0..SEEDS {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        ticks += walker.reset(seed)?.ticks;
        for _ in 0..MAX_OPTIONS {
            let offset = if seed < SEEDS / 2 {
                [
                    0.4 + rng.random_range(-0.05..0.05),
                    -0.2 + rng.random_range(-0.05..0.05),
                ]
            } else {
                [rng.random_range(-0.6..0.6), rng.random_range(-0.6..0.6)]
            };
            let result = walker.run_option(&offset, false)?;
            ticks += result.ticks;
            if let Some(hasher) = hasher.as_deref_mut() {
                let values = result.x.iter().chain(&result.hip_position_m);
                for value in values.chain(&[result.reward, result.discounted_reward]) {
                    value.to_bits().hash(hasher);
                }
                result.ticks.hash(hasher);
                result.fell.hash(hasher);
            }
            if result.done() {
                walked += result.hip_position_m[0];
                break;
            }
        }
    }
    Ok((ticks, walked))
}

fn main() -> ExitCode {
    // `cargo bench` passes `--bench`; a number among the arguments is the repeat count.
    let repeats = std::env::args()
        .skip(1)
        .find_map(|arg| arg.parse::<u32>().ok())
        .unwrap_or(1);
    let run = || -> biped_sim::Result<()> {
        let mut walker = Walker::new(WalkerConfig::default())?;
        let mut hasher = DefaultHasher::new();
        let mut best = f64::INFINITY;
        for repeat in 0..repeats {
            let started = Instant::now();
            let (ticks, walked) = trials(&mut walker, (repeat == 0).then_some(&mut hasher))?;
            best = best.min(started.elapsed().as_secs_f64() / ticks as f64);
            if repeat == 0 {
                println!(
                    "fingerprint {:016x}: {ticks} ticks, {walked:.4} m walked",
                    hasher.finish()
                );
            }
        }
        if repeats > 0 {
            println!("best of {repeats}: {:.0} ticks/s", 1.0 / best);
        }
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("walker_fingerprint: {error}");
            ExitCode::FAILURE
        }
    }
}
