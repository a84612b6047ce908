"""A training run's checkpoint: everything needed to continue it bit-identically, as one file.

The checkpoint is JSON (readable, and loading it runs no code, unlike pickle): the resolved
configuration, the learner's models (RFWR bytes, base64), the σ schedule, the exploration
generator's ``bit_generator.state``, the number of completed trials and their records. Floats go
through ``repr`` in JSON and so read back bit-identically. It is written atomically (temporary
file in the run directory, fsync, ``os.replace``), so a run killed at any instant leaves either the
previous checkpoint or the new one, never a torn file.
"""

from __future__ import annotations

import base64
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from pmrl.learner import PoincareLearner
from pmrl.report._files import atomic_open

FORMAT = 1
"""Version of the checkpoint layout; other versions are refused on load."""

FILE_NAME = "checkpoint.json"
"""Name of the checkpoint inside a run directory."""


def save(
    run_dir: Path,
    *,
    config: dict[str, Any],
    learner: PoincareLearner,
    rng: np.random.Generator,
    completed_trials: int,
    records: list[dict[str, Any]],
    evaluations: list[dict[str, Any]],
) -> Path:
    """Write the checkpoint of a run after ``completed_trials`` trials; returns its path."""
    learner_state = learner.to_dict()
    state = {
        "format": FORMAT,
        "completed_trials": completed_trials,
        "config": config,
        "learner": {
            **learner_state,
            "models": {
                name: base64.b64encode(blob).decode("ascii")
                for name, blob in learner_state["models"].items()
            },
        },
        "rng": rng.bit_generator.state,
        "records": records,
        "evaluations": evaluations,
    }
    path = run_dir / FILE_NAME
    with atomic_open(path, "w") as file:
        json.dump(state, file, allow_nan=True)
    return path


def load(run_dir: Path) -> dict[str, Any]:
    """The checkpoint of ``run_dir`` with the learner and the generator rebuilt.

    Returns a dict with ``completed_trials`` (int), ``config`` (plain nested dict), ``learner``
    (:class:`~pmrl.PoincareLearner`), ``rng`` (:class:`numpy.random.Generator`), ``records`` and
    ``evaluations`` (lists of dicts).
    """
    path = Path(run_dir) / FILE_NAME
    if not path.is_file():
        raise FileNotFoundError(f"resume = {os.fspath(run_dir)!r}: no {FILE_NAME} in it")
    with open(path, encoding="utf-8") as file:
        state = json.load(file)
    if state.get("format") != FORMAT:
        raise ValueError(f"{path}: checkpoint format {state.get('format')!r}, expected {FORMAT}")
    learner_state = state["learner"]
    learner_state["models"] = {
        name: base64.b64decode(text) for name, text in learner_state["models"].items()
    }
    state["learner"] = PoincareLearner.from_dict(learner_state)
    rng = np.random.Generator(np.random.PCG64())
    rng.bit_generator.state = state["rng"]
    state["rng"] = rng
    return state
