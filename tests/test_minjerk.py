"""pmrl.MinJerk and pmrl.detect_via_points against scipy, closed forms and optimality."""

from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

import pmrl

HUMAN_CSV = Path(__file__).parents[1] / "crates" / "biped_sim" / "data" / "human_gait_hip_knee.csv"


def random_via_points(rng: np.random.Generator, count: int, span: float):
    gaps = rng.uniform(0.2, 1.0, count)
    gaps *= span / gaps.sum()
    times = rng.uniform(-1, 1) + np.concatenate([[0.0], np.cumsum(gaps[:-1])])
    return times, rng.uniform(-1, 1, count)


@pytest.mark.parametrize("count", [3, 6, 12])
def test_periodic_agrees_with_scipy_periodic_quintic_spline(count):
    rng = np.random.default_rng(count)
    times, values = random_via_points(rng, count, 2.0)
    period = 2.4
    traj = pmrl.MinJerk(times, values, period=period)
    x = np.append(times, times[0] + period)
    y = np.append(values, values[0])
    reference = make_interp_spline(x, y, k=5, bc_type="periodic")
    t = np.linspace(x[0], x[-1], 2001)[:-1]
    for deriv in range(4):
        ours = traj(t, deriv)
        theirs = reference(t, deriv)
        scale = np.abs(theirs).max()
        assert np.abs(ours - theirs).max() <= 1e-9 * scale, deriv


@pytest.mark.parametrize("count", [2, 3, 7, 15])
def test_rest_to_rest_agrees_with_scipy_clamped_quintic_spline(count):
    rng = np.random.default_rng(100 + count)
    times, values = random_via_points(rng, count, 1.5)
    traj = pmrl.MinJerk(times, values)
    rest = [(1, 0.0), (2, 0.0)]
    reference = make_interp_spline(times, values, k=5, bc_type=(rest, rest))
    t = np.linspace(times[0], times[-1], 2001)
    for deriv in range(4):
        ours = traj(t, deriv)
        theirs = reference(t, deriv)
        scale = np.abs(theirs).max()
        assert np.abs(ours - theirs).max() <= 1e-9 * scale, deriv


def test_single_rest_to_rest_segment_is_10s3_15s4_6s5():
    traj = pmrl.MinJerk([0.5, 2.5], [1.0, -2.0])
    t = np.linspace(0.5, 2.5, 101)
    s = (t - 0.5) / 2.0
    np.testing.assert_allclose(
        traj(t), 1.0 - 3.0 * (10 * s**3 - 15 * s**4 + 6 * s**5), rtol=0, atol=1e-14
    )


def test_passes_through_its_via_points_and_evaluates_scalars_and_arrays():
    times = np.array([0.0, 0.3, 0.8, 1.1])
    values = np.array([0.2, -0.4, 0.9, 0.1])
    for traj in (pmrl.MinJerk(times, values), pmrl.MinJerk(times, values, period=1.5)):
        assert [traj(float(t)) for t in times[:-1]] == list(values[:-1])
        assert traj(times[-1]) == pytest.approx(values[-1], abs=1e-14)
        assert isinstance(traj(0.5), float)
        assert traj(np.zeros((2, 3))).shape == (2, 3)
        np.testing.assert_array_equal(traj.times, times)
        np.testing.assert_array_equal(traj.values, values)
    assert pmrl.MinJerk(times, values).period is None
    assert pmrl.MinJerk(times, values, period=1.5).period == 1.5


def test_c4_at_interior_via_points_and_c2_rest_at_the_ends():
    rng = np.random.default_rng(3)
    times, values = random_via_points(rng, 8, 2.0)
    for period in (None, 2.5):
        traj = pmrl.MinJerk(times, values, period=period)
        interior = times[1:] if period else times[1:-1]
        h = 1e-7
        for deriv in range(5):
            scale = np.abs(traj(np.linspace(times[0], times[-1], 500), deriv)).max()
            jump = np.abs(traj(interior - h, deriv) - traj(interior + h, deriv)).max()
            # A smooth function changes by O(h · next derivative) across 2h.
            assert jump <= 1e-4 * scale, (period, deriv, jump)
    rest = pmrl.MinJerk(times, values)
    for end in (times[0], times[-1]):
        assert abs(rest(end, 1)) < 1e-9 and abs(rest(end, 2)) < 1e-7


def bump(s):
    """s³(1−s)³ and its third derivative in s: zero with two derivatives at both ends."""
    value = s**3 * (1 - s) ** 3
    third = 6 - 72 * s + 180 * s**2 - 120 * s**3
    return value, third


def jerk_integral_numerically(traj, breaks, amplitudes):
    total = 0.0
    for (a, b), amplitude in zip(
        zip(breaks[:-1], breaks[1:], strict=True), amplitudes, strict=True
    ):
        s = np.linspace(0.0, 1.0, 4001)
        h = b - a
        jerk = traj(a + s[1:-1] * h, 3)
        jerk = np.concatenate([[traj(a, 3)], jerk, [traj(b - 1e-12 * h, 3)]])
        jerk = jerk + amplitude * bump(s)[1] / h**3
        # Simpson's rule (exact for the degree-8 integrand up to rounding).
        weights = np.ones_like(s)
        weights[1:-1:2] = 4
        weights[2:-1:2] = 2
        total += h / (3 * (len(s) - 1)) * np.sum(weights * jerk**2)
    return total


def test_random_perturbations_keeping_the_via_points_never_lower_the_jerk_integral():
    rng = np.random.default_rng(5)
    for trial in range(30):
        times, values = random_via_points(rng, int(rng.integers(2, 8)), 1.0)
        period = 1.3 if trial % 2 else None
        traj = pmrl.MinJerk(times, values, period=period)
        breaks = np.append(times, times[0] + period) if period else times
        zero = np.zeros(len(breaks) - 1)
        optimum = jerk_integral_numerically(traj, breaks, zero)
        assert optimum == pytest.approx(traj.jerk_integral(), rel=1e-8)
        for _ in range(5):
            amplitudes = rng.uniform(-0.3, 0.3, len(breaks) - 1)
            assert jerk_integral_numerically(traj, breaks, amplitudes) >= optimum


def human_column(name: str):
    lines = [line for line in HUMAN_CSV.read_text().splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    phases = data[:-1, header.index("pct")] / 100 * 2 * np.pi
    return phases, np.radians(0.7 * data[:-1, header.index(name)])


@pytest.mark.parametrize("joint", ["hip_mean", "knee_mean"])
def test_detection_meets_its_tolerance_on_the_human_gait_deterministically(joint):
    phases, angles = human_column(joint)
    tol = np.radians(1.0)
    times, values = pmrl.detect_via_points(phases, angles, tol=tol, period=2 * np.pi)
    again = pmrl.detect_via_points(phases, angles, tol=tol, period=2 * np.pi)
    np.testing.assert_array_equal(times, again[0])
    np.testing.assert_array_equal(values, again[1])
    fit = pmrl.MinJerk(times, values, period=2 * np.pi)
    assert np.abs(fit(phases) - angles).max() <= tol
    assert set(times) <= set(phases)
    assert 3 <= len(times) <= 15


def test_rest_to_rest_detection_keeps_the_end_samples():
    t = np.linspace(0.0, 1.0, 101)
    y = 10 * t**3 - 15 * t**4 + 6 * t**5 + 0.2 * np.sin(np.pi * t) ** 4
    times, values = pmrl.detect_via_points(t, y, tol=1e-3)
    assert times[0] == 0.0 and times[-1] == 1.0
    assert np.abs(pmrl.MinJerk(times, values)(t) - y).max() <= 1e-3


@pytest.mark.parametrize(
    ("call", "argument"),
    [
        (lambda: pmrl.MinJerk([0.0, 0.0], [1.0, 2.0]), "times"),
        (lambda: pmrl.MinJerk([0.0, 1.0], [1.0, np.nan]), "values"),
        (lambda: pmrl.MinJerk([0.0, 1.0], [1.0]), "values"),
        (lambda: pmrl.MinJerk([0.0, 1.0], [1.0, 2.0], period=1.0), "period"),
        (lambda: pmrl.MinJerk([[0.0, 1.0]], [1.0, 2.0]), "times"),
        (lambda: pmrl.MinJerk([0.0, 1.0], [1.0, 2.0])(0.5, 6), "deriv"),
        (lambda: pmrl.MinJerk([0.0, 1.0], [1.0, 2.0])(np.inf), "t"),
        (lambda: pmrl.detect_via_points([0.0, 1.0], [0.0, 1.0], tol=-1.0), "tolerance"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, argument):
    with pytest.raises(ValueError, match=argument):
        call()
