"""Smoke tests of the `pmrl` command line (the README's main command)."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pmrl.cli import main
from pmrl.config import load_config


def test_demo_prints_a_falling_test_error_and_the_field_count():
    result = subprocess.run(
        [sys.executable, "-m", "pmrl", "demo", "--samples", "4000"],
        capture_output=True, text=True, check=True, timeout=120,
    )
    rows = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.]+)$", result.stdout, flags=re.MULTILINE)
    assert len(rows) == 5, result.stdout
    samples, fields, errors = zip(*((int(s), int(f), float(e)) for s, f, e in rows), strict=True)
    assert samples[-1] == 4000
    assert fields[-1] > 100
    assert errors[-1] < errors[0] and errors[-1] < 0.05, result.stdout


def test_demo_is_deterministic(capsys):
    main(["demo", "--samples", "500", "--seed", "3"])
    first = capsys.readouterr().out
    main(["demo", "--samples", "500", "--seed", "3"])
    second = capsys.readouterr().out
    strip_timing = re.compile(r"trained in .*$", flags=re.MULTILINE)
    assert strip_timing.sub("", first) == strip_timing.sub("", second)


def short_config_file(tmp_path: Path, preset: str = "sim") -> Path:
    """A TOML override with a tiny budget: 2 trials of at most 2 s."""
    path = tmp_path / "short.toml"
    path.write_text("[trial]\nn_trials = 2\n[walker]\ntime_limit_s = 2.0\n")
    return path


def test_train_writes_a_run_and_ends_with_the_curve_and_a_verdict(tmp_path, capsys):
    config = short_config_file(tmp_path)
    argv = ["train", "--config", str(config), "--seed", "3", "--out", str(tmp_path / "runs")]
    assert main(argv) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    (run_dir,) = (tmp_path / "runs").iterdir()
    assert run_dir.name.startswith("sim-seed3-")
    assert lines[-2] == f"learning curve: {run_dir / 'learning_curve.png'}"
    assert (run_dir / "learning_curve.png").is_file()
    assert re.fullmatch(
        r"(walked 2 s first at trial \d|no 2 s walk in 2 trials); "
        r"the final greedy policy walks \d+\.\d s",
        lines[-1],
    ), lines[-1]
    config_written = load_config("sim", run_dir / "config.toml")
    assert (config_written.trial.seed, config_written.trial.n_trials) == (3, 2)


def test_train_trials_option_overrides_the_config_file(tmp_path):
    config = short_config_file(tmp_path)
    out = tmp_path / "runs"
    main(["train", "--config", str(config), "--trials", "1", "--out", str(out), "--run-name", "1"])
    with open(out / "1" / "trials.csv") as file:
        assert len(file.read().strip().splitlines()) == 2


def test_train_resume_refuses_configuration_options(tmp_path):
    with pytest.raises(SystemExit, match="--resume takes no --seed"):
        main(["train", "--resume", str(tmp_path), "--seed", "1"])


def test_robot_train_resume_refuses_configuration_options(tmp_path):
    with pytest.raises(SystemExit, match="--resume takes no --trials"):
        main(["robot-train", "--robot", "udp://127.0.0.1:9", "--resume", str(tmp_path),
              "--trials", "2"])


def test_robot_train_needs_a_robot():
    with pytest.raises(SystemExit):
        main(["robot-train", "--auto-reset"])


def test_reproduce_runs_seeds_in_parallel_and_writes_the_summary(tmp_path):
    config = short_config_file(tmp_path)
    out = tmp_path / "repro"
    result = subprocess.run(
        [sys.executable, "-m", "pmrl", "reproduce", "--config", str(config), "--seeds", "2",
         "--trials", "2", "--jobs", "2", "--out", str(out)],
        capture_output=True, text=True, check=True, timeout=120,
    )
    summary = json.loads((out / "summary.json").read_text())
    assert [s["seed"] for s in summary] == [0, 1]
    for entry in summary:
        assert set(entry) >= {"seed", "first_success_trial", "final_walk_s", "rf_counts", "wall_s"}
        assert set(entry["rf_counts"]) == {"value", "policy", "map1", "map2"}
        with open(out / f"seed-{entry['seed']}" / "trials.csv", newline="") as file:
            rows = list(csv.DictReader(file))
        assert len(rows) == 2
        assert entry["rf_counts"]["map1"] == int(rows[-1]["rf_map1"])
        successes = [int(r["trial"]) for r in rows if r["success"] == "True"]
        assert entry["first_success_trial"] == (successes[0] if successes else None)
    with open(out / "summary.csv", newline="") as file:
        assert [int(r["seed"]) for r in csv.DictReader(file)] == [0, 1]
    assert (out / "curves.png").is_file() and (out / "curves.csv").is_file()
    table = [line.split() for line in result.stdout.splitlines() if re.match(r"^\s+[01] ", line)]
    assert [row[0] for row in table] == ["0", "1"]
    assert f"summary: {out}/summary.json" in result.stdout
