"""RFWR's per-field accessors (slopes, intercepts, effective sample counts) and its prediction
with a confidence, against a plain numpy RFWR (eq. 3-8) that also counts each field's
forgetting-weighted activations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_rfwr import ReferenceRFWR

import pmrl

A_MIN = math.exp(-0.5)


class CountingReference(ReferenceRFWR):
    """The reference RFWR, also keeping n_k ← λ n_k + a_k (λ = 1 on a guarded step) from 1/p0."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.n: list[float] = []

    def add_rf(self, center) -> None:
        super().add_rf(center)
        self.n.append(1.0 / self.p0)

    def update(self, x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        before = self.predict(x)
        a = self.activations(x)
        if not self.c or a.max() < self.a_min:
            self.add_rf(x)
            a = np.append(a, 1.0)
        for k in range(len(self.c)):
            if a[k] <= self.cutoff:
                continue
            xt = np.append(x - self.c[k], 1.0)
            e = y - self.W[k].T @ xt
            P = self.P[k]
            Px = P @ xt
            new_P = (P - np.outer(Px, Px) / (self.lam / a[k] + xt @ Px)) / self.lam
            lam = self.lam
            if np.trace(new_P) > self.p0 * (self.n_in + 1):
                new_P = P - np.outer(Px, Px) / (1.0 / a[k] + xt @ Px)
                lam = 1.0
            self.P[k] = new_P
            self.n[k] = lam * self.n[k] + a[k]
            self.W[k] = self.W[k] + a[k] * np.outer(new_P @ xt, e)
        return before

    def standard_error(self, x):
        a = self.activations(x)
        leverage = np.array(
            [
                np.append(x - c, 1.0) @ P @ np.append(x - c, 1.0)
                for c, P in zip(self.c, self.P, strict=True)
            ]
        )
        return math.sqrt(np.sum(a * a * leverage)) / a.sum()


def trained(n_in: int, n_out: int, samples: int, forgetting: float, seed: int = 3):
    rng = np.random.default_rng(seed)
    metric = np.linspace(20.0, 60.0, n_in)
    model = pmrl.RFWR(n_in, n_out, metric, forgetting=forgetting, update_cutoff=0.0)
    reference = CountingReference(n_in, n_out, metric, forgetting=forgetting)
    for _ in range(samples):
        x = rng.uniform(-0.3, 0.3, n_in)
        y = np.sin(3 * x[:n_out]) + 0.5 * x.sum()
        model.update(x, y)
        reference.update(x, y)
    return model, reference, rng


@pytest.mark.parametrize(
    ("n_in", "n_out", "forgetting"), [(2, 1, 0.999), (4, 2, 0.99), (3, 3, 1.0)]
)
def test_field_views_match_the_reference(n_in: int, n_out: int, forgetting: float) -> None:
    model, reference, _ = trained(n_in, n_out, 400, forgetting)
    assert model.n_rf == len(reference.c) > 3
    slopes = model.slopes
    assert slopes.shape == (model.n_rf, n_out, n_in)
    np.testing.assert_allclose(
        slopes, np.array([W[:-1].T for W in reference.W]), rtol=1e-7, atol=1e-9
    )
    np.testing.assert_allclose(
        model.intercepts, np.array([W[-1] for W in reference.W]), rtol=1e-7, atol=1e-9
    )
    counts = model.sample_counts
    assert counts.shape == (model.n_rf,)
    np.testing.assert_allclose(counts, reference.n, rtol=1e-6)
    assert counts.sum() > 1.0


def test_sample_count_of_one_field_equals_the_sum_of_its_activations_without_forgetting() -> None:
    model = pmrl.RFWR(1, 1, [4.0], forgetting=1.0, update_cutoff=0.0, a_min=1e-6)
    model.add_rf([0.0])
    xs = np.linspace(-0.5, 0.5, 11)
    for x in xs:
        model.update([x], [2 * x])
    expected = 1 / model.p0 + np.exp(-0.5 * 4.0 * xs**2).sum()
    np.testing.assert_allclose(model.sample_counts, [expected], rtol=1e-9)
    fresh = pmrl.RFWR(2, 1, [1.0, 1.0])
    fresh.add_grid([0, 0], [1, 1], [2, 2])
    np.testing.assert_allclose(fresh.sample_counts, 1 / fresh.p0, rtol=1e-12)


def test_prediction_with_confidence_matches_the_reference_and_predict() -> None:
    model, reference, rng = trained(2, 1, 600, 0.999)
    for x in rng.uniform(-0.4, 0.4, (20, 2)):
        value, standard_error = model.predict_with_confidence(x)
        np.testing.assert_array_equal(value, model.predict(x))
        np.testing.assert_allclose(standard_error, reference.standard_error(x), rtol=1e-6)
    near, _ = model.predict_with_confidence([0.0, 0.0])
    assert (
        model.predict_with_confidence([0.0, 0.0])[1] < model.predict_with_confidence([3.0, 3.0])[1]
    )
    assert near.shape == (1,)


def test_an_empty_model_and_bad_input() -> None:
    empty = pmrl.RFWR(2, 1, [1.0, 1.0])
    value, standard_error = empty.predict_with_confidence([0.1, 0.2])
    assert value.tolist() == [0.0] and standard_error == math.inf
    assert empty.slopes.shape == (0, 1, 2) and empty.sample_counts.shape == (0,)
    with pytest.raises(ValueError, match="x"):
        empty.predict_with_confidence([0.1])
    with pytest.raises(ValueError, match="x"):
        empty.predict_with_confidence([0.1, float("nan")])
