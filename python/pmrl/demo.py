"""The RFWR demo: learn the 2-D "cross" function from noisy samples and print how it goes."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from pmrl._core import RFWR

#: Standard deviation of the noise added to every training target.
NOISE_STD = 0.1
#: Isotropic distance metric (1/width²): width 0.07, narrow enough for the exp(-50 y²) ridge.
METRIC = 200.0
#: Points per axis of the noise-free test grid over [-1, 1]².
TEST_GRID_POINTS = 41


def cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """max(exp(-10x²), exp(-50y²), 1.25·exp(-5(x² + y²))), Schaal & Atkeson's test function."""
    return np.maximum.reduce(
        [np.exp(-10 * x**2), np.exp(-50 * y**2), 1.25 * np.exp(-5 * (x**2 + y**2))]
    )


def run_demo(
    samples: int = 20_000, reports: int = 5, seed: int = 0, echo: Callable[[str], None] = print
) -> float:
    """Trains an RFWR on `samples` seeded noisy samples of :func:`cross`, printing the
    normalised mean squared error on a test grid `reports` times; returns the final nMSE."""
    rng = np.random.default_rng(seed)
    xs = rng.uniform(-1.0, 1.0, size=(samples, 2))
    ys = cross(xs[:, 0], xs[:, 1]) + rng.normal(0.0, NOISE_STD, samples)
    axis = np.linspace(-1.0, 1.0, TEST_GRID_POINTS)
    grid = np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2)
    truth = cross(grid[:, 0], grid[:, 1])
    model = RFWR(2, 1, [METRIC, METRIC])
    echo(f"RFWR learning the cross function from {samples} samples (noise sigma {NOISE_STD})")
    echo(f"{'samples':>8} {'fields':>7} {'test nMSE':>10}")
    nmse = float("nan")
    checkpoints = set(np.linspace(samples / reports, samples, reports).astype(int))
    start = time.perf_counter()
    for i, (x, y) in enumerate(zip(xs, ys, strict=True), start=1):
        model.update(x, [y])
        if i in checkpoints:
            nmse = float(np.mean((model.predict(grid)[:, 0] - truth) ** 2) / np.var(truth))
            echo(f"{i:>8} {model.n_rf:>7} {nmse:>10.4f}")
    elapsed = time.perf_counter() - start
    echo(f"noise alone would be nMSE {NOISE_STD**2 / np.var(truth):.4f}; "
         f"trained in {elapsed:.2f} s ({1e6 * elapsed / samples:.1f} us per update)")
    return nmse
