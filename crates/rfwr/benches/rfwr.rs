//! Per-call cost of predict, gradient and update for the paper's three model shapes
//! (seeded inputs): the value function (2-D → 1-D, 20 × 20 fields), the policy (2-D → 2-D,
//! 20 × 20 fields) and a Poincaré map (4-D → 2-D, 450 fields).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rfwr::{Metric, Rfwr, RfwrBuilder};

/// One benchmarked model and the box its inputs are drawn from.
struct Shape {
    name: &'static str,
    model: Rfwr,
    low: Vec<f64>,
    high: Vec<f64>,
}

fn shape(
    name: &'static str,
    n_out: usize,
    metric: Vec<f64>,
    grid: (&[f64], &[f64], &[usize]),
) -> Shape {
    let n_in = metric.len();
    let mut model = RfwrBuilder::new(n_in, n_out, Metric::Diagonal(metric))
        .build()
        .unwrap_or_else(|err| panic!("{err}"));
    let (low, high, counts) = grid;
    model
        .add_grid(low, high, counts)
        .unwrap_or_else(|err| panic!("{err}"));
    let mut shape = Shape {
        name,
        model,
        low: low.to_vec(),
        high: high.to_vec(),
    };
    // Train so that every local model is non-trivial, as in use.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut before = vec![0.0; n_out];
    for _ in 0..5000 {
        let x = shape.sample(&mut rng);
        let y: Vec<f64> = (0..n_out)
            .map(|o| x.iter().map(|v| (v * (o + 2) as f64).sin()).sum())
            .collect();
        shape
            .model
            .update(&x, &y, &mut before)
            .unwrap_or_else(|err| panic!("{err}"));
    }
    shape
}

impl Shape {
    fn sample(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        self.low
            .iter()
            .zip(&self.high)
            .map(|(l, h)| rng.random_range(*l..*h))
            .collect()
    }
}

fn shapes() -> Vec<Shape> {
    let paper_grid: (&[f64], &[f64], &[usize]) = (&[-0.2, -1.0], &[0.2, 1.0], &[20, 20]);
    vec![
        shape("value_2d_1d_400", 1, vec![2500.0, 90.0], paper_grid),
        shape("policy_2d_2d_400", 2, vec![2500.0, 90.0], paper_grid),
        shape(
            "poincare_4d_2d_450",
            2,
            vec![2500.0, 225.0, 1600.0, 1600.0],
            // Spacing 0.9 field widths (1/√D) per input, so inputs inside the box allocate nothing.
            (
                &[-0.036, -0.15, -0.045, -0.0225],
                &[0.036, 0.15, 0.045, 0.0225],
                &[5, 6, 5, 3],
            ),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    for mut shape in shapes() {
        let (n_in, n_out) = (shape.model.n_in(), shape.model.n_out());
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let inputs: Vec<Vec<f64>> = (0..1024).map(|_| shape.sample(&mut rng)).collect();
        let targets: Vec<Vec<f64>> = (0..1024).map(|_| vec![0.5; n_out]).collect();
        let mut group =
            c.benchmark_group(format!("{} ({} fields)", shape.name, shape.model.n_rf()));
        let mut out = vec![0.0; n_out];
        let mut jacobian = vec![0.0; n_out * n_in];
        let mut i = 0;
        group.bench_function("predict", |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                shape
                    .model
                    .predict(black_box(&inputs[i]), &mut out)
                    .unwrap_or(());
                black_box(&out);
            })
        });
        group.bench_function("gradient", |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                shape
                    .model
                    .gradient(black_box(&inputs[i]), &mut jacobian)
                    .unwrap_or(());
                black_box(&jacobian);
            })
        });
        group.bench_function("predict_with_gradient", |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                shape
                    .model
                    .predict_with_gradient(black_box(&inputs[i]), &mut out, &mut jacobian)
                    .unwrap_or(());
                black_box((&out, &jacobian));
            })
        });
        group.bench_function("update", |b| {
            b.iter(|| {
                i = (i + 1) % inputs.len();
                shape
                    .model
                    .update(black_box(&inputs[i]), &targets[i], &mut out)
                    .unwrap_or(());
                black_box(&out);
            })
        });
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
