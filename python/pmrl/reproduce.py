"""The paper's multi-seed experiment: one training run per seed, in parallel processes.

:func:`reproduce` trains the same configuration with several seeds (``out_dir/seed-<seed>/`` each,
a full run directory), then writes beside them ``summary.json`` and ``summary.csv`` (per seed: the
first successful trial, the final greedy walk, how often the policy rollback acted, the
receptive-field counts, wall and simulation time) and ``curves.png`` (every seed's 20-trial
moving average with their mean and spread, the paper's Fig. 5 and 11). Runs are independent
processes (``spawn``, so nothing is inherited but the arguments), each deterministic in its seed:
the summary does not depend on ``jobs``.
With ``engine="ray"`` the same seeds run as Ray tasks (a local loopback-only cluster, or the one
at ``address``; see :mod:`pmrl._ray`) and the summary is written by the same code, so it equals
the process pool's apart from the wall-clock fields.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from pmrl._atomic import atomic_open, write_csv
from pmrl.config import Config
from pmrl.trainer import train

SUMMARY_JSON = "summary.json"
SUMMARY_CSV = "summary.csv"
CURVES_NAME = "curves.png"
ENGINES = ("process", "ray")
"""Where :func:`reproduce` runs the seeds: a local process pool, or Ray."""

_ADDED_LATER: dict[str, Any] = {"rollbacks": None}
"""Fields of :class:`SeedSummary` added after the first summaries were saved, with the value an
older summary reads as (None: not counted then)."""


@dataclasses.dataclass(frozen=True)
class SeedSummary:
    """The outcome of one seed's run, a row of ``summary.json`` / ``summary.csv``."""

    seed: int
    first_success_trial: int | None
    """First trial that succeeded (limit, no fall, ``trial.min_speed_m_s``); None if none did."""
    final_walk_s: float | None
    """Simulated time the final greedy policy walked [s]."""
    final_success: bool
    """The final greedy trial succeeded."""
    final_distance_m: float | None
    """Forward hip travel of the final greedy trial [m]."""
    final_speed_m_s: float | None
    """Its mean forward hip speed [m/s]."""
    best20_return: float | None
    """Best 20-trial moving average of the exploratory return."""
    last20_return: float | None
    """Mean exploratory return of the last 20 trials."""
    greedy_best20_return: float | None
    """Best 20-trial moving average of the greedy evaluations' return."""
    greedy_last20_return: float | None
    """Mean greedy return within the last 20 trials."""
    trials_to_stable: int | None
    """First evaluated trial from which every greedy evaluation succeeds (None: final fails)."""
    rollbacks: int | None
    """Greedy evaluations after which the policy rollback restored the kept policy (the rows of
    ``evaluations.csv`` with ``policy_restored``); None in a summary saved before they were
    counted."""
    robust_walks: int
    """Successful greedy walks of the final policy from ``trial.robust_starts`` perturbed starts."""
    robust_median_distance_m: float | None
    """Median forward travel of those walks [m]."""
    rf_counts: dict[str, int]
    """Receptive fields at the end: ``{value, policy, map1, map2}``."""
    wall_s: float
    """Wall time of the run [s]."""
    sim_ticks: int
    """1 ms simulation ticks over all training trials."""
    walker_wall_s: float
    """Wall time inside the walker (the Rust simulation) [s]."""
    learner_wall_s: float
    """Wall time inside ``learner.act``/``learner.learn`` [s]."""
    run_dir: str

    def to_dict(self) -> dict[str, Any]:
        """The fields as plain JSON data."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SeedSummary:
        """The summary of :meth:`to_dict`, also one saved before a field of
        :data:`_ADDED_LATER` existed (a sweep's ``seed_summary.json`` of an earlier pmrl)."""
        return cls(**{**_ADDED_LATER, **data})


def reproduce(
    config: Config,
    seeds: Sequence[int],
    out_dir: str | os.PathLike[str],
    *,
    jobs: int | None = None,
    on_done: Callable[[SeedSummary], None] | None = None,
    engine: str = "process",
    address: str | None = None,
) -> list[SeedSummary]:
    """Train ``config`` once per seed (``trial.seed`` replaced) and summarise; see the module doc.

    ``jobs`` processes run at once (default: the machine's cores; 1 runs in this process); with
    ``engine="ray"`` it is the CPU count of the local cluster, and ``address`` (only with Ray)
    joins a running cluster instead. ``on_done`` is called with each seed's summary as it
    finishes. Returns the summaries in the order of ``seeds``.
    """
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds = {list(seeds)!r}: expected distinct seeds, at least one")
    workers = (os.cpu_count() or 1) if jobs is None else jobs
    if workers < 1:
        raise ValueError(f"jobs = {jobs!r}: expected at least 1 process")
    if engine not in ENGINES:
        raise ValueError(f"engine = {engine!r}: expected one of {list(ENGINES)}")
    if address is not None and engine != "ray":
        raise ValueError(f"address = {address!r}: only the ray engine joins a cluster")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    configs = {
        seed: dataclasses.replace(config, trial=dataclasses.replace(config.trial, seed=seed))
        for seed in seeds
    }
    done: dict[int, SeedSummary] = {}
    if engine == "ray":
        ray_summaries = _train_seeds_on_ray(
            list(configs.values()), out, address=address, num_cpus=workers, on_done=on_done
        )
        done = {summary.seed: summary for summary in ray_summaries}
    elif workers == 1:
        for seed in seeds:
            done[seed] = train_seed(configs[seed], out)
            if on_done is not None:
                on_done(done[seed])
    else:
        context = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(workers, mp_context=context) as pool:
            futures = [pool.submit(train_seed, configs[seed], out) for seed in seeds]
            for future in concurrent.futures.as_completed(futures):
                summary = future.result()
                done[summary.seed] = summary
                if on_done is not None:
                    on_done(summary)
    summaries = [done[seed] for seed in seeds]
    _write_summary(out, summaries)
    return summaries


def _train_seeds_on_ray(
    configs: Sequence[Config],
    out: Path,
    *,
    address: str | None,
    num_cpus: int,
    on_done: Callable[[SeedSummary], None] | None,
) -> list[SeedSummary]:
    """Each seed's :func:`train_seed` as a Ray task. No retries: a run directory, once made, is
    not made again (the sweep, which resumes runs, retries)."""
    from pmrl._ray import run_tasks

    return run_tasks(
        train_seed,
        [(config, out) for config in configs],
        address=address,
        num_cpus=None if address is not None else num_cpus,
        on_result=None if on_done is None else lambda _, summary: on_done(summary),
    )


def train_seed(config: Config, out_dir: Path, *, resume: bool = False) -> SeedSummary:
    """One seed's run into ``out_dir/seed-<seed>`` (top level, so spawned processes can run it).

    With ``resume`` the run continues from the checkpoint already in that directory.
    """
    started = time.perf_counter()
    name = f"seed-{config.trial.seed}"
    if resume:
        result = train(config, resume=out_dir / name, progress=False)
    else:
        result = train(config, out_dir=out_dir, run_name=name, progress=False)
    records = result.records
    scores = result.scores
    return SeedSummary(
        seed=config.trial.seed,
        first_success_trial=result.first_success_trial,
        final_walk_s=result.final_walk_s,
        final_success=scores.final_success,
        final_distance_m=scores.final_distance_m,
        final_speed_m_s=scores.final_speed_m_s,
        best20_return=scores.best20_return,
        last20_return=scores.last20_return,
        greedy_best20_return=scores.greedy_best20_return,
        greedy_last20_return=scores.greedy_last20_return,
        trials_to_stable=scores.trials_to_stable,
        rollbacks=scores.rollbacks,
        robust_walks=scores.robust_walks,
        robust_median_distance_m=scores.robust_median_distance_m,
        rf_counts=result.learner.rf_counts(),
        wall_s=time.perf_counter() - started,
        sim_ticks=sum(r.sim_ticks for r in records),
        walker_wall_s=sum(r.walker_wall_s for r in records),
        learner_wall_s=sum(r.learner_wall_s for r in records),
        run_dir=os.fspath(result.run_dir),
    )


_SCALAR_COLUMNS = (
    "seed",
    "first_success_trial",
    "final_walk_s",
    "final_success",
    "final_distance_m",
    "final_speed_m_s",
    "best20_return",
    "last20_return",
    "greedy_best20_return",
    "greedy_last20_return",
    "trials_to_stable",
    "rollbacks",
    "robust_walks",
    "robust_median_distance_m",
)


def _write_summary(out: Path, summaries: Sequence[SeedSummary]) -> None:
    with atomic_open(out / SUMMARY_JSON, "w") as file:
        json.dump([s.to_dict() for s in summaries], file, indent=2)
        file.write("\n")
    counts = ("value", "policy", "map1", "map2")
    write_csv(
        out / SUMMARY_CSV,
        [*_SCALAR_COLUMNS, *(f"rf_{c}" for c in counts), "wall_s"],
        (
            [
                *("" if getattr(s, c) is None else getattr(s, c) for c in _SCALAR_COLUMNS),
                *(s.rf_counts[c] for c in counts),
                s.wall_s,
            ]
            for s in summaries
        ),
    )
    from pmrl.report import multi_seed_figures  # matplotlib: imported only to draw

    # curves.png (Fig. 5 / 11), final_distance.png and rf_counts.png, each with its CSV.
    multi_seed_figures(out, out / SUMMARY_JSON)
