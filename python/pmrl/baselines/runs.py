"""One baseline run (a method on one seed): its trials, its greedy evaluations, the counts the
comparison reports, and the JSON file that makes the bench resumable."""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pmrl.baselines.recorder import Trial


@dataclasses.dataclass(frozen=True)
class Evaluation:
    """A greedy trial (no exploration, no learning) of the policy after ``after_trials``
    training trials."""

    after_trials: int
    trial: Trial


@dataclasses.dataclass(frozen=True)
class Milestone:
    """The training cost up to a milestone: trials, simulated seconds and 1 ms ticks."""

    trials: int
    sim_s: float
    ticks: int


@dataclasses.dataclass(frozen=True)
class RunResult:
    """What one method did on one seed within its budget."""

    method: str
    seed: int
    budget_trials: int
    trials: tuple[Trial, ...]
    evaluations: tuple[Evaluation, ...]
    wall_s: float
    settings: dict[str, Any]
    """The method's settings (hyperparameters and where they come from), for the table."""

    def cost(self, trials: int) -> Milestone:
        """The cost of the first ``trials`` training trials."""
        done = self.trials[:trials]
        return Milestone(
            trials=trials,
            sim_s=sum(t.duration_s for t in done),
            ticks=sum(t.ticks for t in done),
        )

    @property
    def first_success(self) -> Milestone | None:
        """Cost up to and including the first successful training trial, or None."""
        index = next((i for i, t in enumerate(self.trials) if t.success), None)
        return None if index is None else self.cost(index + 1)

    @property
    def first_greedy_success(self) -> Milestone | None:
        """Cost of the training trials before the first greedy evaluation that succeeded."""
        hit = next((e for e in self.evaluations if e.trial.success), None)
        return None if hit is None else self.cost(hit.after_trials)

    @property
    def greedy_stable_from(self) -> Milestone | None:
        """Cost before the evaluation from which every later greedy evaluation succeeds (the
        last one included), or None if the last one failed."""
        start = None
        for evaluation in self.evaluations:
            if not evaluation.trial.success:
                start = None
            elif start is None:
                start = evaluation
        return None if start is None else self.cost(start.after_trials)

    @property
    def best_trial(self) -> Trial:
        """The training trial that walked farthest (for a method that never succeeds)."""
        return max(self.trials, key=lambda t: (t.distance_m, t.duration_s))

    def to_json(self) -> dict[str, Any]:
        """Plain data for :func:`save` (the inverse of :func:`from_json`)."""
        return dataclasses.asdict(self)


def from_json(data: dict[str, Any]) -> RunResult:
    """The :class:`RunResult` of :meth:`RunResult.to_json`."""
    return RunResult(
        method=data["method"],
        seed=data["seed"],
        budget_trials=data["budget_trials"],
        trials=tuple(Trial(**t) for t in data["trials"]),
        evaluations=tuple(
            Evaluation(after_trials=e["after_trials"], trial=Trial(**e["trial"]))
            for e in data["evaluations"]
        ),
        wall_s=data["wall_s"],
        settings=data["settings"],
    )


def result_path(out_dir: Path, method: str, seed: int) -> Path:
    """Where the result of ``method`` on ``seed`` is kept."""
    return out_dir / method / f"seed{seed}.json"


def save(out_dir: Path, result: RunResult) -> Path:
    """Writes ``result`` atomically (a killed bench leaves no half file) and returns its path."""
    path = result_path(out_dir, result.method, result.seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_suffix(".json.partial")
    partial.write_text(json.dumps(result.to_json(), indent=1))
    os.replace(partial, path)
    return path


def load_all(out_dir: Path, methods: Sequence[str]) -> dict[str, list[RunResult]]:
    """Every saved result of ``methods`` under ``out_dir``, by method, sorted by seed."""
    results: dict[str, list[RunResult]] = {}
    for method in methods:
        files = sorted((out_dir / method).glob("seed*.json"))
        runs = [from_json(json.loads(path.read_text())) for path in files]
        results[method] = sorted(runs, key=lambda r: r.seed)
    return results
