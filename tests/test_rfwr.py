"""pmrl.RFWR against an independent numpy implementation of eq. 3-8 and against closed forms.

The reference below is written straight from the paper (eq. 3 with raw activations, eq. 6-7,
eq. 8) plus the wind-up guard documented in crates/rfwr/src/update.rs (a step whose forgetting
would make trace(P_k) exceed p0·(n_in + 1) is taken with λ = 1). The guard is implemented in
the reference, not switched off: with λ < 1 and update_cutoff = 0 it is active for the barely
excited fields of a grid, so the comparison covers it too.
"""

from __future__ import annotations

import copy
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import pmrl

RTOL = 1e-9
A_MIN = math.exp(-0.5)


class ReferenceRFWR:
    """Eq. 3-8 in plain numpy, one field at a time."""

    def __init__(self, n_in, n_out, D, forgetting=0.999, a_min=A_MIN, p0=1e4,
                 update_cutoff=0.0):
        D = np.asarray(D, dtype=float)
        self.D = np.diag(D) if D.ndim == 1 else D
        self.n_in, self.n_out = n_in, n_out
        self.lam, self.a_min, self.p0, self.cutoff = forgetting, a_min, p0, update_cutoff
        self.c: list[np.ndarray] = []
        self.W: list[np.ndarray] = []
        self.P: list[np.ndarray] = []

    def add_rf(self, center):
        center = np.asarray(center, dtype=float)
        intercept = self.predict(center)
        W = np.zeros((self.n_in + 1, self.n_out))
        W[-1] = intercept
        self.c.append(center.copy())
        self.W.append(W)
        self.P.append(self.p0 * np.eye(self.n_in + 1))

    def activations(self, x):
        return np.array([np.exp(-0.5 * (x - c) @ self.D @ (x - c)) for c in self.c])

    def predict(self, x):
        if not self.c:
            return np.zeros(self.n_out)
        a = self.activations(x)
        h = np.array([W.T @ np.append(x - c, 1.0) for c, W in zip(self.c, self.W, strict=True)])
        return (a[:, None] * h).sum(0) / a.sum()

    def gradient(self, x):
        a = self.activations(x)
        g_hat = self.predict(x)
        jac = np.zeros((self.n_out, self.n_in))
        for a_k, c, W in zip(a, self.c, self.W, strict=True):
            h = W.T @ np.append(x - c, 1.0)
            dlog_a = -self.D @ (x - c)
            jac += a_k * (W[:-1].T + np.outer(h - g_hat, dlog_a))
        return jac / a.sum()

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
            if np.trace(new_P) > self.p0 * (self.n_in + 1):
                new_P = P - np.outer(Px, Px) / (1.0 / a[k] + xt @ Px)
            self.P[k] = new_P
            self.W[k] = self.W[k] + a[k] * np.outer(new_P @ xt, e)
        return before


def assert_close(actual, expected):
    """Relative agreement RTOL, with values near zero judged on the scale of the whole array."""
    expected = np.asarray(expected)
    scale = max(float(np.abs(expected).max()), 1e-12)
    np.testing.assert_allclose(actual, expected, rtol=RTOL, atol=RTOL * scale)


def smooth_target(x, n_out):
    return np.array([np.sin((o + 1) * x).sum() + 0.3 * (x**2).sum() for o in range(n_out)])


# (n_in, n_out, D, how the model starts, input box half-widths)
CASES = {
    "2d->1d paper grid": (2, 1, [2500.0, 90.0], "grid", [0.25, 1.2]),
    "2d->2d paper grid": (2, 2, [2500.0, 90.0], "grid", [0.25, 1.2]),
    "4d->1d one field": (4, 1, [400.0, 100.0, 200.0, 200.0], "origin", [0.2, 0.4, 0.3, 0.3]),
    "4d->2d full D": (4, 2, [[30.0, 4.0, 0.0, 1.0], [4.0, 20.0, 2.0, 0.0],
                             [0.0, 2.0, 25.0, -3.0], [1.0, 0.0, -3.0, 40.0]], "origin",
                      [0.5, 0.5, 0.5, 0.5]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_matches_reference_implementation(case):
    n_in, n_out, D, start, half_width = CASES[case]
    model = pmrl.RFWR(n_in, n_out, D, update_cutoff=0.0)
    reference = ReferenceRFWR(n_in, n_out, D)
    if start == "grid":
        model.add_grid([-0.2, -1.0], [0.2, 1.0], [20, 20])
        for point in model.centers:
            reference.add_rf(point)
        np.testing.assert_array_equal(
            model.centers,
            np.stack(np.meshgrid(np.linspace(-0.2, 0.2, 20), np.linspace(-1, 1, 20),
                                 indexing="ij"), -1).reshape(-1, 2))
    else:
        assert model.add_rf(np.zeros(n_in)) == 0
        reference.add_rf(np.zeros(n_in))
    rng = np.random.default_rng(7)
    half_width = np.asarray(half_width)
    for _ in range(600):
        x = rng.uniform(-half_width, half_width)
        y = smooth_target(x, n_out) + rng.normal(0.0, 0.05, n_out)
        assert_close(model.update(x, y), reference.update(x, y))
        assert model.n_rf == len(reference.c)
    assert model.n_rf > (400 if start == "grid" else 5)
    for x in rng.uniform(-half_width, half_width, size=(30, n_in)):
        assert_close(model.predict(x), reference.predict(x))
        assert_close(model.gradient(x), reference.gradient(x))
    np.testing.assert_array_equal(model.centers, np.array(reference.c))


@pytest.mark.parametrize("forgetting", [1.0, 0.98])
def test_one_field_equals_batch_weighted_least_squares(forgetting):
    center, D, p0 = np.array([0.2, -0.1]), np.array([3.0, 5.0]), 1e4
    model = pmrl.RFWR(2, 2, D, forgetting=forgetting, p0=p0, update_cutoff=0.0)
    model.add_rf(center)
    rng = np.random.default_rng(3)
    xs, ys = [], []
    while len(xs) < 300:
        x = rng.uniform([-0.3, -0.5], [0.7, 0.3])
        if D @ (x - center) ** 2 > 0.95:  # stay inside the field: no second allocation
            continue
        y = np.array([1.5 * x[0] - 0.4 * x[1] + 0.1, np.sin(3 * x[0]) + x[1] ** 2])
        model.update(x, y)
        xs.append(x)
        ys.append(y)
    assert model.n_rf == 1
    n = len(xs)
    xt = np.hstack([np.array(xs) - center, np.ones((n, 1))])
    a = np.exp(-0.5 * ((np.array(xs) - center) ** 2 @ D))
    weight = a * forgetting ** (n - 1 - np.arange(n))
    information = forgetting**n * np.eye(3) / p0 + (xt * weight[:, None]).T @ xt
    W = np.linalg.solve(information, (xt * weight[:, None]).T @ np.array(ys))
    # One field: the prediction is its local model exactly, W^T [x - c; 1].
    for x in rng.uniform(-1, 1, size=(10, 2)):
        assert_close(model.predict(x), W.T @ np.append(x - center, 1.0))


def test_gradient_matches_central_finite_differences():
    model = pmrl.RFWR(2, 2, [[20.0, 6.0], [6.0, 12.0]], forgetting=0.995)
    rng = np.random.default_rng(1)
    for x in rng.uniform(-1, 1, size=(2000, 2)):
        model.update(x, [np.sin(2 * x[0]) * x[1], x[0] ** 2 - x[1]])
    step = 1e-6
    for x in np.vstack([rng.uniform(-1.2, 1.2, size=(40, 2)), [[4.0, -3.0]]]):
        jac = model.gradient(x)
        assert jac.shape == (2, 2)
        numeric = np.column_stack([
            (model.predict(x + step * e) - model.predict(x - step * e)) / (2 * step)
            for e in np.eye(2)
        ])
        np.testing.assert_allclose(jac, numeric, rtol=1e-6, atol=1e-6 * np.abs(jac).max())


def test_allocation_follows_eq_8_on_a_stream_that_revisits_and_leaves():
    D = [40.0, 10.0]
    model = pmrl.RFWR(2, 1, D)
    reference = ReferenceRFWR(2, 1, D, update_cutoff=1e-3)
    rng = np.random.default_rng(21)
    counts = []
    for low, high in [([-0.1, -0.1], [0.1, 0.1]), ([2.0, 2.0], [2.5, 3.0]),
                      ([-0.1, -0.1], [0.1, 0.1]), ([-1.0, -1.0], [3.0, 3.0])]:
        for x in rng.uniform(low, high, size=(200, 2)):
            model.update(x, [x.sum()])
            reference.update(x, [x.sum()])
            counts.append(model.n_rf)
            assert model.n_rf == len(reference.c)
    assert counts[399] == counts[599], "returning to a covered region allocates nothing"
    assert counts[0] == 1 and counts[199] < counts[399] < counts[-1]
    np.testing.assert_array_equal(model.centers, np.array(reference.c))


def cross(x, y):
    return np.maximum.reduce([np.exp(-10 * x**2), np.exp(-50 * y**2),
                              1.25 * np.exp(-5 * (x**2 + y**2))])


def test_learns_the_cross_function_from_noisy_samples():
    """2·10⁴ samples in [-1, 1]², noise σ = 0.1, tested on a 41 × 41 grid without noise.

    The noise alone is nMSE 0.1²/var(cross) = 0.07 per sample. With the paper's λ and a_min and
    an isotropic D = 200 (field width 0.07, narrow enough for the exp(-50 y²) ridge, chosen
    without looking at the axes of the function), ~520 fields each average many samples:
    measured nMSE 0.0072, asserted < 0.015 (a wider D = 50 gives 0.059: the fixed metric, not
    the regression, limits the fit, since this RFWR does not adapt D).
    """
    rng = np.random.default_rng(0)
    model = pmrl.RFWR(2, 1, [200.0, 200.0])
    xs = rng.uniform(-1, 1, size=(20_000, 2))
    ys = cross(xs[:, 0], xs[:, 1]) + rng.normal(0, 0.1, 20_000)
    for x, y in zip(xs, ys, strict=True):
        model.update(x, [y])
    grid = np.stack(np.meshgrid(np.linspace(-1, 1, 41), np.linspace(-1, 1, 41)), -1).reshape(-1, 2)
    truth = cross(grid[:, 0], grid[:, 1])
    nmse = np.mean((model.predict(grid)[:, 0] - truth) ** 2) / np.var(truth)
    assert nmse < 0.015, f"nMSE {nmse:.4f} with {model.n_rf} fields"


def poincare_like(x):
    """A smooth 4-D → 2-D map shaped like a Poincaré map: (d, ḋ, u1, u2) → next (d, ḋ)."""
    d, d_dot, u1, u2 = x.T
    return np.stack([0.6 * d + 0.1 * d_dot + 0.3 * u1 - 0.2 * d * d_dot,
                     0.8 * d_dot - 0.5 * d + 0.4 * np.sin(2 * u2) + 0.2 * u1 * d], -1)


def test_learns_a_smooth_4d_to_2d_map():
    """2·10⁴ samples in [-1, 1]⁴ with noise σ = 0.01, from one field at the origin (as the paper
    starts its Poincaré maps), paper λ and a_min, D = 8·I (field width 0.35); tested on 2000
    fresh points. ~790 locally linear fields leave only the curvature within each field:
    measured nMSE 0.0003 and 0.0039 per output, asserted < 0.01 (D = 2·I: 0.008 and 0.013)."""
    rng = np.random.default_rng(1)
    model = pmrl.RFWR(4, 2, [8.0, 8.0, 8.0, 8.0])
    model.add_rf(np.zeros(4))
    xs = rng.uniform(-1, 1, size=(20_000, 4))
    ys = poincare_like(xs) + rng.normal(0, 0.01, size=(20_000, 2))
    for x, y in zip(xs, ys, strict=True):
        model.update(x, y)
    test = rng.uniform(-1, 1, size=(2000, 4))
    truth = poincare_like(test)
    nmse = np.mean((model.predict(test) - truth) ** 2, axis=0) / np.var(truth, axis=0)
    assert np.all(nmse < 0.01), f"nMSE {nmse} with {model.n_rf} fields"


def trained_model():
    model = pmrl.RFWR(2, 2, [[30.0, 4.0], [4.0, 20.0]], forgetting=0.99, p0=100.0,
                      update_cutoff=0.01)
    rng = np.random.default_rng(5)
    for x in rng.uniform(-1, 1, size=(300, 2)):
        model.update(x, [x[0] * x[1], x[0] - x[1]])
    return model


def assert_identical(a, b):
    assert a.to_bytes() == b.to_bytes()
    x = np.array([0.3, -0.2])
    np.testing.assert_array_equal(a.predict(x), b.predict(x))
    np.testing.assert_array_equal(a.gradient(x), b.gradient(x))
    for name in ["n_in", "n_out", "n_rf", "forgetting", "a_min", "p0", "update_cutoff"]:
        assert getattr(a, name) == getattr(b, name)
    np.testing.assert_array_equal(a.centers, b.centers)
    np.testing.assert_array_equal(a.D, b.D)


def test_bytes_file_pickle_and_copy_round_trip_exactly(tmp_path: Path):
    model = trained_model()
    assert_identical(pmrl.RFWR.from_bytes(model.to_bytes()), model)
    model.save(tmp_path / "model.rfwr")
    model.save(str(tmp_path / "model.rfwr"))
    assert_identical(pmrl.RFWR.load(tmp_path / "model.rfwr"), model)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.rfwr"]
    assert_identical(pickle.loads(pickle.dumps(model)), model)
    for clone in (copy.copy(model), copy.deepcopy(model)):
        assert_identical(clone, model)
        clone.update([0.1, 0.1], [5.0, 5.0])
        assert clone.to_bytes() != model.to_bytes(), "a copy is independent"


def test_old_format_version_and_garbage_fail_clearly(tmp_path: Path):
    data = bytearray(trained_model().to_bytes())
    data[8:12] = (0).to_bytes(4, "little")
    with pytest.raises(ValueError, match="format version 0 is not supported"):
        pmrl.RFWR.from_bytes(bytes(data))
    with pytest.raises(ValueError, match="not a valid serialised RFWR model"):
        pmrl.RFWR.from_bytes(b"definitely not a model")
    with pytest.raises(OSError, match="cannot read"):
        pmrl.RFWR.load(tmp_path / "missing.rfwr")


def test_same_sequence_gives_bit_identical_models():
    assert trained_model().to_bytes() == trained_model().to_bytes()


def test_far_from_every_centre_prediction_is_finite_and_nearest_wins():
    model = pmrl.RFWR(2, 1, [100.0, 1.0])
    model.add_rf([2.0, 0.0])
    model.add_rf([0.0, 5.0])
    for _ in range(50):
        model.update([2.0, 0.0], [-1.0])
        model.update([0.0, 5.0], [4.0])
    far = model.predict([0.0, 1500.0])
    assert np.isfinite(far).all()
    np.testing.assert_allclose(far, model.predict([0.0, 5.0]), rtol=1e-6)


def test_batch_predict_matches_single_calls_and_shapes():
    model = trained_model()
    xs = np.random.default_rng(2).uniform(-1, 1, size=(100, 2))
    batch = model.predict(xs)
    assert batch.shape == (100, 2)
    np.testing.assert_array_equal(batch, np.array([model.predict(x) for x in xs]))
    assert model.predict(xs[:3].tolist()).shape == (3, 2)
    assert model.gradient((0.1, 0.2)).shape == (2, 2)
    assert model.update(np.float32([0.1, 0.2]), [1, 2]).shape == (2,)
    scalar_model = pmrl.RFWR(1, 1, 4.0)
    assert scalar_model.update(0.5, 1.0).shape == (1,)
    assert scalar_model.predict(0.5).shape == (1,)


def test_parameters_repr_and_defaults():
    model = pmrl.RFWR(2, 1, [2500.0, 90.0])
    assert model.forgetting == 0.999
    assert model.a_min == math.exp(-0.5)
    assert model.p0 == 1e4 and model.update_cutoff == 1e-3
    assert (model.n_in, model.n_out, model.n_rf) == (2, 1, 0)
    assert model.centers.shape == (0, 2)
    np.testing.assert_array_equal(model.D, np.diag([2500.0, 90.0]))
    assert repr(model).startswith("RFWR(n_in=2, n_out=1, n_rf=0, forgetting=0.999")
    np.testing.assert_array_equal(model.predict([0.0, 0.0]), [0.0])
    assert "Receptive Field Weighted Regression" in (pmrl.RFWR.__doc__ or "")


BAD_CONSTRUCTORS = [
    (dict(n_in=0), "invalid n_in: got 0"),
    (dict(n_in=-3), "invalid n_in: got -3"),
    (dict(n_out=0), "invalid n_out: got 0"),
    (dict(D=[1.0, -1.0]), "invalid D: got -1"),
    (dict(D=[1.0, np.nan]), "invalid D: got NaN"),
    (dict(D=[1.0, 2.0, 3.0]), r"invalid D: got shape \(3,\)"),
    (dict(D=[[1.0, 2.0], [2.0, 1.0]]), "invalid D: .*positive definite"),
    (dict(D=[[1.0, 0.5], [0.0, 1.0]]), "invalid D: .*symmetric"),
    (dict(D="abc"), "invalid D"),
    (dict(forgetting=0.0), "invalid forgetting: got 0, expected a value in \\(0, 1\\]"),
    (dict(forgetting=1.01), "invalid forgetting: got 1.01"),
    (dict(forgetting=math.nan), "invalid forgetting: got NaN"),
    (dict(a_min=1.0), "invalid a_min: got 1, expected a value in \\(0, 1\\)"),
    (dict(a_min=0.0), "invalid a_min: got 0"),
    (dict(p0=0.0), "invalid p0: got 0, expected a finite value > 0"),
    (dict(p0=math.inf), "invalid p0: got inf"),
    (dict(update_cutoff=1.0), "invalid update_cutoff: got 1, expected a value in \\[0, 1\\)"),
    (dict(update_cutoff=-0.5), "invalid update_cutoff: got -0.5"),
]


@pytest.mark.parametrize(("override", "message"), BAD_CONSTRUCTORS)
def test_invalid_constructor_arguments_raise_value_error(override, message):
    kwargs = dict(n_in=2, n_out=1, D=[1.0, 1.0]) | override
    n_in, n_out, D = kwargs.pop("n_in"), kwargs.pop("n_out"), kwargs.pop("D")
    with pytest.raises(ValueError, match=message):
        pmrl.RFWR(n_in, n_out, D, **kwargs)


BAD_CALLS = [
    ("predict", ([1.0, 2.0, 3.0],),
     r"invalid x: got shape \(3,\), expected shape \(2,\) or \(N, 2\)"),
    ("predict", ([np.inf, 0.0],), "invalid x: got inf"),
    ("predict", (np.zeros((2, 3)),), r"invalid x: got shape \(2, 3\)"),
    ("predict", ("ab",), "invalid x"),
    ("gradient", ([np.nan, 0.0],), "invalid x: got NaN"),
    ("gradient", (np.zeros((3, 2)),), r"invalid x: got shape \(3, 2\), expected shape \(2,\)"),
    ("update", ([0.0, 0.0], [np.nan, 1.0]), "invalid y: got NaN"),
    ("update", ([0.0, 0.0], [1.0]), r"invalid y: got shape \(1,\), expected shape \(2,\)"),
    ("update", ([0.0], [1.0, 1.0]), r"invalid x: got shape \(1,\)"),
    ("update", ([0.0, np.inf], [1.0, 1.0]), "invalid x: got inf"),
    ("add_rf", ([0.0, np.nan],), "invalid center: got NaN"),
    ("add_rf", ([0.0],), r"invalid center: got shape \(1,\)"),
    ("add_grid", ([0, 0], [1, 1], [2, 0]), "invalid counts: got 0, expected integers >= 1"),
    ("add_grid", ([0, 0], [1, 1], [2, 2.5]), "invalid counts: got 2.5"),
    ("add_grid", ([0, 0], [1, np.nan], [2, 2]), "invalid high: got NaN"),
    ("add_grid", ([0], [1, 1], [2, 2]), r"invalid low: got shape \(1,\)"),
    ("add_grid", ([0, 0], [1, 1], [10**6, 10**6]), "invalid counts"),
]


@pytest.mark.parametrize(("method", "args", "message"), BAD_CALLS)
def test_invalid_calls_raise_value_error_and_leave_the_model_unchanged(method, args, message):
    model = trained_model()
    before = model.to_bytes()
    with pytest.raises(ValueError, match=message):
        getattr(model, method)(*args)
    assert model.to_bytes() == before


def paper_value_function() -> pmrl.RFWR:
    """The paper's value function: a 20 × 20 grid of fields over (d, ḋ), D = diag(2500, 90),
    trained a little so that every field has its own local model."""
    model = pmrl.RFWR(2, 1, [2500.0, 90.0])
    model.add_grid([-0.2, -1.0], [0.2, 1.0], [20, 20])
    rng = np.random.default_rng(5)
    for x in rng.uniform([-0.2, -1.0], [0.2, 1.0], size=(3000, 2)):
        model.update(x, [np.sin(10 * x[0]) + x[1] ** 2])
    return model


def test_predict_with_gradient_equals_predict_and_gradient_and_finite_differences():
    model = paper_value_function()
    assert model.n_rf >= 400
    rng = np.random.default_rng(6)
    step = 1e-7
    for x in np.vstack([rng.uniform([-0.25, -1.2], [0.25, 1.2], size=(50, 2)), [[3.0, -4.0]]]):
        value, jacobian = model.predict_with_gradient(x)
        assert value.shape == (1,) and jacobian.shape == (1, 2)
        np.testing.assert_array_equal(value, model.predict(x))
        np.testing.assert_array_equal(jacobian, model.gradient(x))
        numeric = np.column_stack([
            (model.predict(x + step * e) - model.predict(x - step * e)) / (2 * step)
            for e in np.eye(2)
        ])
        np.testing.assert_allclose(jacobian, numeric, rtol=1e-5, atol=1e-6 * np.abs(jacobian).max())


def test_predict_with_gradient_validates_like_predict():
    model = paper_value_function()
    for bad, message in (([0.0], "shape"), ([0.0, math.nan], "finite"), ("ab", "x")):
        with pytest.raises(ValueError, match=message):
            model.predict_with_gradient(bad)
    empty_value, empty_jacobian = pmrl.RFWR(2, 3, [1.0, 1.0]).predict_with_gradient([0.5, 0.5])
    np.testing.assert_array_equal(empty_value, np.zeros(3))
    np.testing.assert_array_equal(empty_jacobian, np.zeros((3, 2)))


@pytest.mark.parametrize("scale", [1e50, 1e100, 1e154, 1e300, 1.7e308])
def test_issue_15_huge_targets_never_make_the_model_nan_and_it_always_reloads(scale):
    """Issue 15: RFWR went NaN silently for |y| ≳ 1e154 and could then not be reloaded. Targets
    beyond 1e100, and updates that would push a field beyond 1e150, are now refused with
    ValueError and undone, so the model, its predictions and gradients stay finite and it
    reloads, whatever the targets."""
    rng = np.random.default_rng(7)
    model = pmrl.RFWR(2, 1, [25.0, 25.0], forgetting=0.9)
    refused = 0
    for _ in range(200):
        x = rng.normal(0.0, 0.5, 2)
        y = [rng.choice([-1.0, 1.0]) * scale * rng.uniform(0.1, 1.0)]
        before = model.to_bytes()
        try:
            model.update(x, y)
        except ValueError as error:
            assert "y" in str(error)
            assert model.to_bytes() == before
            refused += 1
        prediction, jacobian = model.predict_with_gradient(x)
        assert np.all(np.isfinite(prediction)) and np.all(np.isfinite(jacobian))
    reloaded = pmrl.RFWR.from_bytes(model.to_bytes())
    np.testing.assert_array_equal(reloaded.predict([0.1, 0.2]), model.predict([0.1, 0.2]))
    if scale <= 1e50:
        assert refused == 0, "representable targets are learned, not refused"
    if scale > 1e100:
        assert refused == 200


@pytest.mark.parametrize(
    ("args", "error"),
    [((-1, 1, [1.0]), ValueError), ((2**70, 1, [1.0]), ValueError), ((1.5, 1, [1.0]), TypeError)],
)
def test_issue_15_bad_sizes_raise_value_or_type_error_not_overflow_error(args, error):
    with pytest.raises(error, match="n_in"):
        pmrl.RFWR(*args)
    with pytest.raises(ValueError, match="representable"):
        pmrl.RFWR(1, 1, [1.0], p0=10**400)


def test_inputs_beyond_1e100_are_refused_not_overflowed():
    model = paper_value_function()
    for method in (model.predict, model.gradient, model.predict_with_gradient):
        with pytest.raises(ValueError, match="1e100"):
            method([1e101, 0.0])
    with pytest.raises(ValueError, match="1e100"):
        model.predict(np.array([[0.0, 0.0], [0.0, -1e200]]))


def test_a_field_centre_beyond_the_value_bound_is_refused():
    """The fuzz suite found it: a field added at 2e306 (finite, but past the 1e100 bound that
    inputs and targets already had) made ``gradient`` return NaN. Centres and grid corners are
    bounded like inputs now, and the model is left as it was."""
    model = pmrl.RFWR(2, 2, [1.0, 2.0])
    with pytest.raises(ValueError, match="center"):
        model.add_rf([0.0, 1.9974368165136844e306])
    with pytest.raises(ValueError, match="high"):
        model.add_grid([0.0, 0.0], [1.0, 1e200], [2, 2])
    assert model.n_rf == 0
    model.add_rf([0.0, 0.0])
    assert np.all(np.isfinite(model.gradient([0.0, 0.0])))
