"""pmrl.NominalPattern: the bundled human gait, CSV loading, via-point selection."""

from pathlib import Path

import numpy as np
import pytest

import pmrl

HUMAN_CSV = Path(__file__).parents[1] / "crates" / "biped_sim" / "data" / "human_gait_hip_knee.csv"
TOL_DEG = 1.0


def at_percent(traj: pmrl.MinJerk, percent: float) -> float:
    return float(np.degrees(traj(percent / 100 * 2 * np.pi)))


@pytest.mark.parametrize(
    ("joint", "percent", "degrees"),
    [
        ("hip", 0, 21.6),
        ("hip", 55, -9.8),
        ("hip", 88, 27.9),
        ("knee", 0, 3.0),
        ("knee", 17, 17.5),
        ("knee", 45, 8.2),
        ("knee", 76, 68.0),
    ],
)
def test_human_pattern_matches_the_data_sanity_figures_scaled_by_0_7(joint, percent, degrees):
    pattern = pmrl.NominalPattern.human()
    traj = pattern.hip if joint == "hip" else pattern.knee
    # Within the 1° detection tolerance plus the figures' rounding to 0.1°.
    assert at_percent(traj, percent) == pytest.approx(0.7 * degrees, abs=TOL_DEG + 0.035)


def test_extremes_of_the_human_pattern_lie_where_the_data_has_them():
    pattern = pmrl.NominalPattern.human()
    percent = np.linspace(0, 100, 1001)[:-1]
    hip = np.degrees(pattern.hip(percent / 100 * 2 * np.pi))
    knee = np.degrees(pattern.knee(percent / 100 * 2 * np.pi))
    assert abs(percent[hip.argmin()] - 55) <= 2 and abs(percent[hip.argmax()] - 88) <= 2
    assert abs(percent[knee.argmax()] - 76) <= 2


def test_default_selection_is_the_late_swing_foot_placement_via_points():
    pattern = pmrl.NominalPattern.human()
    hip_phases, hip_values = pattern.via_points("hip")
    knee_phases, _ = pattern.via_points("knee")
    assert (len(hip_phases), len(knee_phases)) == (8, 10)
    hip = pattern.selected("hip")
    knee = pattern.selected("knee")
    assert len(hip) == 1 and len(knee) == 2
    late_swing = hip_phases > 1.5 * np.pi
    assert hip_values[hip[0]] == hip_values[late_swing].max()
    assert list(np.round(knee_phases[knee] / (2 * np.pi) * 100)) == [83, 89]


def test_from_csv_of_the_bundled_file_equals_human():
    from_file = pmrl.NominalPattern.from_csv(HUMAN_CSV, scale=0.7)
    human = pmrl.NominalPattern.human(0.7)
    phase = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    np.testing.assert_array_equal(from_file.desired(phase), human.desired(phase))


def test_from_csv_reads_a_time_column_in_radians(tmp_path):
    phase = np.linspace(0, 2 * np.pi, 41)
    hip = 0.3 * np.sin(phase)
    knee = 0.5 + 0.4 * np.cos(phase)
    path = tmp_path / "gait.csv"
    lines = ["# a synthetic cycle", "time,h,k"]
    rows = zip(0.8 * phase / (2 * np.pi), hip, knee, strict=True)
    lines += [f"{float(t)!r},{float(a)!r},{float(b)!r}" for t, a, b in rows]
    path.write_text("\n".join(lines))
    pattern = pmrl.NominalPattern.from_csv(
        path, hip_column="h", knee_column="k", degrees=False, tolerance=1e-3
    )
    np.testing.assert_allclose(pattern.hip(phase[:-1]), hip[:-1], atol=1e-3)
    np.testing.assert_allclose(pattern.knee(phase[:-1]), knee[:-1], atol=1e-3)
    same = pmrl.NominalPattern.from_samples(phase[:-1], hip[:-1], knee[:-1], tolerance=1e-3)
    np.testing.assert_allclose(same.desired(phase[:-1]), pattern.desired(phase[:-1]), atol=1e-12)


def test_desired_puts_the_right_leg_half_a_cycle_behind():
    pattern = pmrl.NominalPattern.human()
    phase = np.linspace(0, np.pi, 50, endpoint=False)
    desired = pattern.desired(phase)
    assert desired.shape == (50, 4)
    assert pattern.desired(0.3).shape == (4,)
    np.testing.assert_allclose(desired[:, 2], pattern.hip(phase + np.pi), atol=1e-15)
    np.testing.assert_allclose(desired[:, 3], pattern.knee(phase + np.pi), atol=1e-15)
    np.testing.assert_array_equal(desired[:, 0], pattern.hip(phase))


def test_modulated_via_points_shift_only_the_selected():
    pattern = pmrl.NominalPattern.human()
    phases, values = pattern.via_points("knee")
    shifted_phases, shifted = pattern.modulated_via_points("knee", 0.1)
    np.testing.assert_array_equal(phases, shifted_phases)
    expected = values.copy()
    expected[pattern.selected("knee")] += 0.1
    np.testing.assert_array_equal(shifted, expected)


def test_with_selection_validates_the_window():
    pattern = pmrl.NominalPattern.human()
    last = len(pattern.via_points("hip")[0]) - 1
    assert pattern.with_selection([last], []).selected("hip") == [last]
    with pytest.raises(ValueError, match="hip"):
        pattern.with_selection([3], [])
    with pytest.raises(ValueError, match="knee"):
        pattern.with_selection([], [99])


def test_bad_input_raises_value_error_naming_the_argument(tmp_path):
    with pytest.raises(ValueError, match="hip_column"):
        pmrl.NominalPattern.from_csv(HUMAN_CSV, hip_column="nope")
    with pytest.raises(ValueError, match="path"):
        pmrl.NominalPattern.from_csv(tmp_path / "missing.csv")
    with pytest.raises(ValueError, match="scale"):
        pmrl.NominalPattern.human(-1.0)
    with pytest.raises(ValueError, match="joint"):
        pmrl.NominalPattern.human().via_points("ankle")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="phase"):
        pmrl.NominalPattern.human().desired(7.0)
