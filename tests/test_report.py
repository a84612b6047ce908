"""Report figures: files exist, the CSV beside each holds the plotted numbers, writes are atomic."""

import csv
import os
from pathlib import Path

import numpy as np
import pytest

from pmrl import LearnerConfig, PoincareLearner
from pmrl._atomic import atomic_open
from pmrl.report import learning_curve, moving_average, multi_seed_curves, value_function

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def read_rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as file:
        return list(csv.DictReader(file))


def reference_moving_average(values: list[float], window: int) -> list[float]:
    return [float(np.mean(values[max(0, i + 1 - window) : i + 1])) for i in range(len(values))]


def assert_png(path: Path) -> None:
    assert path.read_bytes()[:8] == PNG_MAGIC
    assert path.stat().st_size > 10_000


def only_final_files(folder: Path) -> set[str]:
    names = set(os.listdir(folder))
    assert not [n for n in names if n.startswith(".") or n.endswith(".tmp")], names
    return names


def test_moving_average_is_the_trailing_mean() -> None:
    values = np.random.default_rng(0).normal(size=57)
    np.testing.assert_allclose(
        moving_average(values, 20), reference_moving_average(list(values), 20)
    )
    np.testing.assert_array_equal(moving_average(values, 1), values)
    with pytest.raises(ValueError, match="window = 0"):
        moving_average(values, 0)


def test_learning_curve_from_returns(tmp_path: Path) -> None:
    returns = list(np.random.default_rng(1).normal(size=120).cumsum() * 0.1)
    files = learning_curve(returns, tmp_path / "learning_curve.png")
    assert files.png == tmp_path / "learning_curve.png"
    assert files.csv == tmp_path / "learning_curve.csv"
    assert_png(files.png)
    rows = read_rows(files.csv)
    assert [int(r["trial"]) for r in rows] == list(range(1, 121))
    assert [float(r["return"]) for r in rows] == returns
    np.testing.assert_allclose(
        [float(r["moving_average"]) for r in rows],
        reference_moving_average(returns, 20),
        rtol=1e-12,
    )
    assert only_final_files(tmp_path) == {"learning_curve.png", "learning_curve.csv"}


def test_learning_curve_from_a_trial_csv_and_from_rows(tmp_path: Path) -> None:
    trial_csv = tmp_path / "trials.csv"
    trial_csv.write_text("trial,return,duration_s,fell\n1,-1.5,2.0,True\n2,0.25,15.0,False\n")
    from_csv = learning_curve(trial_csv, tmp_path / "from_csv.png", window=2)
    from_rows = learning_curve(
        [{"trial": 1, "return": -1.5}, {"trial": 2, "return": 0.25}],
        tmp_path / "rows.png",
        window=2,
    )
    assert read_rows(from_csv.csv) == read_rows(from_rows.csv)
    assert [float(r["moving_average"]) for r in read_rows(from_csv.csv)] == [-1.5, -0.625]
    bad = tmp_path / "bad.csv"
    bad.write_text("episode,score\n1,2\n")
    with pytest.raises(ValueError, match="'trial' and 'return'"):
        learning_curve(bad, tmp_path / "bad.png")
    with pytest.raises(ValueError, match="finite"):
        learning_curve([0.0, float("nan")], tmp_path / "nan.png")


def test_multi_seed_curves_statistics(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    runs = {seed: list(rng.normal(size=60).cumsum()) for seed in (0, 1, 2)}
    runs[3] = list(rng.normal(size=45))
    files = multi_seed_curves(runs, tmp_path / "seeds.png")
    assert_png(files.png)
    rows = read_rows(files.csv)
    assert len(rows) == 60
    smoothed = {seed: reference_moving_average(values, 20) for seed, values in runs.items()}
    for i, row in enumerate(rows):
        present = [smoothed[s][i] for s in runs if i < len(smoothed[s])]
        assert int(row["n_runs"]) == len(present)
        assert float(row["mean"]) == pytest.approx(np.mean(present), rel=1e-12)
        assert float(row["std"]) == pytest.approx(np.std(present), rel=1e-12, abs=1e-15)
        assert float(row["min"]) == pytest.approx(min(present), rel=1e-12)
        assert float(row["max"]) == pytest.approx(max(present), rel=1e-12)
        for seed in runs:
            cell = row[f"run_{seed}"]
            if i < len(runs[seed]):
                assert float(cell) == pytest.approx(smoothed[seed][i], rel=1e-12)
            else:
                assert cell == ""
    assert only_final_files(tmp_path) == {"seeds.png", "seeds.csv"}
    with pytest.raises(ValueError, match="empty"):
        multi_seed_curves({}, tmp_path / "none.png")


def test_value_function_map_holds_the_learners_values(tmp_path: Path) -> None:
    learner = PoincareLearner()
    for x in np.random.default_rng(3).uniform([-0.2, -1.0], [0.2, 1.0], size=(2000, 2)):
        learner.value_model.update(x, [x[1] - 20 * x[0] ** 2])
    files = value_function(learner, tmp_path / "value.png", resolution=(21, 11))
    assert_png(files.png)
    rows = read_rows(files.csv)
    assert len(rows) == 21 * 11
    points = np.array([[float(r["d_m"]), float(r["d_dot_m_per_s"])] for r in rows])
    assert points[:, 0].min() == -0.2 and points[:, 0].max() == 0.2
    assert points[:, 1].min() == -1.0 and points[:, 1].max() == 1.0
    assert len(np.unique(points, axis=0)) == 21 * 11
    for point, row in zip(points[::17], rows[::17], strict=True):
        assert float(row["value"]) == learner.value(point)
    bare = value_function(learner.value_model, tmp_path / "bare.png", resolution=(21, 11))
    assert read_rows(bare.csv) == rows
    assert only_final_files(tmp_path) == {"value.png", "value.csv", "bare.png", "bare.csv"}


def test_value_function_ranges_follow_the_learner_and_reject_bad_models(tmp_path: Path) -> None:
    learner = PoincareLearner(LearnerConfig(state_low=(-0.1, -0.5), state_high=(0.1, 0.5)))
    rows = read_rows(value_function(learner, tmp_path / "v.png", resolution=(5, 5)).csv)
    assert {float(r["d_m"]) for r in rows} == set(np.linspace(-0.1, 0.1, 5))
    with pytest.raises(ValueError, match="2-input, 1-output"):
        value_function(learner.policy_model, tmp_path / "policy.png")
    with pytest.raises(ValueError, match="resolution"):
        value_function(learner, tmp_path / "v1.png", resolution=(1, 5))


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "figure.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError, match="disk full"), atomic_open(target, "wb") as file:
        file.write(b"half")
        raise RuntimeError("disk full")
    assert target.read_bytes() == b"old"
    assert only_final_files(tmp_path) == {"figure.png"}
    with atomic_open(target, "wb") as file:
        file.write(b"new")
    assert target.read_bytes() == b"new"
    assert only_final_files(tmp_path) == {"figure.png"}


def test_reports_create_missing_folders(tmp_path: Path) -> None:
    files = learning_curve([1.0, 2.0, 3.0], tmp_path / "runs" / "a" / "curve.png")
    assert files.png.is_file() and files.csv.is_file()
