//! Walker throughput: 1 ms ticks per second of the whole loop (controller tick, Rapier step,
//! reward, touchdown and fall checks), single thread, through `Walker::run_option` as the
//! learner calls it (`cargo bench -p biped_sim --bench walker`). Deterministic inputs: a fixed
//! constant offset that walks, from a fixed seed.

use std::hint::black_box;

use biped_sim::walker::{Walker, WalkerConfig};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

/// The allocator of the Python extension (crates/pmrl_py), so that the bench measures the rate
/// that Python gets: Rapier allocates and frees scratch buffers on every step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// Options per measured iteration (about 2 s of walking).
const OPTIONS: usize = 4;
/// A constant offset that walks the default trial (tests/test_walker.py).
const OFFSET: [f64; 2] = [0.4, -0.2];

/// Resets and runs `OPTIONS` options; returns the ticks simulated.
fn run(walker: &mut Walker, trace: bool) -> u64 {
    let Ok(first) = walker.reset(0) else {
        std::process::abort();
    };
    let mut ticks = first.ticks;
    for _ in 0..OPTIONS {
        match walker.run_option(black_box(&OFFSET), trace) {
            Ok(result) => ticks += result.ticks,
            // A bench that silently skipped ticks would report a false rate.
            Err(_) => std::process::abort(),
        }
    }
    ticks
}

fn bench_walker(c: &mut Criterion) {
    let mut group = c.benchmark_group("walker");
    for (name, trace) in [("run_option", false), ("run_option_traced", true)] {
        let Ok(mut walker) = Walker::new(WalkerConfig::default()) else {
            std::process::abort();
        };
        group.throughput(Throughput::Elements(run(&mut walker, trace)));
        group.bench_function(name, |b| b.iter(|| run(&mut walker, trace)));
    }
    group.finish();
}

criterion_group!(benches, bench_walker);
criterion_main!(benches);
