"""The paper's result, measured: u ≡ 0 falls; `pmrl reproduce` over seeds; where the time goes.

Run: python benches/reproduce.py [--preset sim] [--seeds 10 | --seeds 20-39] [--trials N]
[--jobs 2] [--out DIR] [--profile-trials 20 (0: none)]. Four parts:

1. u ≡ 0 (the nominal pattern, no learning) on a few walker resets: how long the robot walks.
2. :func:`pmrl.reproduce` over the seeds, timed on the wall clock, with the CPU time of its
   worker processes per seed and the load average around it; the per-seed table (issue 14's
   columns: first success, trials to a stable greedy policy, best and last 20-trial returns of
   the exploratory and the greedy trials, the final greedy walk, its robustness) and the targets
   met; from the runs' files (``trials.csv``'s wall columns, ``summary.json``) the time summed
   over the seeds: in the walker, in the learner's calls, in the rest of each trial (the trial
   loop's Python, greedy evaluations, records and checkpoint) and outside the trials (opening the
   run, the perturbed walks, the figures).
3. The time accounting of one seed's whole run in this process (:attr:`pmrl.TrainResult.
   phase_wall_s`): walker, learner, the trial loop's Python, evaluations, checkpoints (per
   trial), perturbed walks, figures, opening the run.
4. cProfile of ``--profile-trials`` training trials in one process (after as many unprofiled
   ones): the time in Rust (calls into ``pmrl._core``: the walker and the RFWR models) against
   the time in Python (everything else, the profiler's own overhead included), and the Python
   time of the learner's ``act`` and ``learn`` per option.

Writes the runs and ``bench.json`` (every number printed) under ``--out``. ``--table
RUN/summary.json`` only prints a finished run's table and targets ("within" half the run's own
trial count, read from its ``config.toml``).
"""

from __future__ import annotations

import argparse
import cProfile
import csv
import dataclasses
import json
import os
import pstats
import resource
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import pmrl
from pmrl.trainer import TRIALS_NAME, reset_seed, run_trial, train


def zero_action_walks(config: pmrl.Config, resets: int) -> list[dict[str, Any]]:
    """Walk with u ≡ 0 from ``resets`` walker resets until a fall or the trial's limit."""
    walker = pmrl.Walker(config=config.walker)
    zero = np.zeros(config.learner.n_actions)
    walks = []
    for trial in range(1, resets + 1):
        result = walker.reset(seed=reset_seed(config.trial.seed, trial))
        while not (result.fell or result.timed_out):
            result = walker.run_option(zero)
        walks.append({"time_s": result.time, "steps": result.steps, "fell": result.fell})
    return walks


def rust_share(config: pmrl.Config, trials: int) -> dict[str, float]:
    """Profile ``trials`` training trials (the trial loop only: no checkpoints or figures) after
    training ``trials`` unprofiled ones, so that the robot walks; split their time into Rust and
    Python. The profiler's own per-call cost lands on Python: an upper bound of its share."""
    walker = pmrl.Walker(config=config.walker)
    learner = pmrl.PoincareLearner(config.learner)
    rng = np.random.default_rng(config.trial.seed)

    def trials_from(first: int) -> None:
        for trial in range(first, first + trials):
            seed = reset_seed(config.trial.seed, trial)
            run_trial(walker, learner, seed=seed, sigma=config.schedule(trial), rng=rng)

    trials_from(1)
    profile = cProfile.Profile()
    started = time.perf_counter()
    profile.runcall(trials_from, trials + 1)
    wall = time.perf_counter() - started
    stats = pstats.Stats(profile).stats  # type: ignore[attr-defined]
    # Own time of methods of pmrl._core classes (Walker, RFWR) is Rust; the rest is Python
    # (numpy's C calls made by the Python glue included).
    rust = sum(row[2] for (_, _, name), row in stats.items() if "of 'pmrl._core." in name)
    total = sum(row[2] for row in stats.values())
    # The learner's act and learn: cumulative time, and their Rust (RFWR) part, per option.
    options = sum(
        row[0] for (_, _, name), row in stats.items() if "run_option' of 'pmrl._core." in name
    )
    learner_calls = sum(
        row[3] for (path, _, name), row in stats.items()
        if path.endswith("learner.py") and name in ("act", "learn")
    )
    rfwr = sum(row[2] for (_, _, name), row in stats.items() if "of 'pmrl._core.RFWR'" in name)
    return {
        "profiled_wall_s": wall,
        "rust_s": rust,
        "python_share": 1 - rust / total,
        "profiled_options": options,
        "learner_us_per_option": 1e6 * learner_calls / options,
        "learner_python_us_per_option": 1e6 * (learner_calls - rfwr) / options,
    }


def run_accounting(summaries: list[pmrl.SeedSummary]) -> dict[str, float]:
    """The seeds' wall time summed and split from their files: walker and learner calls
    (``trials.csv``), the rest of each trial (loop, evaluation, records, checkpoint: the trial's
    ``wall_s`` minus both) and what lies outside the trials (``summary.json``'s run ``wall_s``
    minus the trials': opening the run, the perturbed walks, the figures)."""
    walker = learner = trials = 0.0
    for summary in summaries:
        with open(Path(summary.run_dir) / TRIALS_NAME, newline="") as file:
            rows = list(csv.DictReader(file))
        walker += sum(float(row["walker_wall_s"]) for row in rows)
        learner += sum(float(row["learner_wall_s"]) for row in rows)
        trials += sum(float(row["wall_s"]) for row in rows)
    run = sum(s.wall_s for s in summaries)
    return {
        "runs_s": run,
        "walker_s": walker,
        "learner_calls_s": learner,
        "rest_of_trials_s": trials - walker - learner,
        "outside_trials_s": run - trials,
    }


def one_seed_phases(config: pmrl.Config) -> dict[str, float]:
    """One seed's whole run in this process (into a temporary directory), split by phase: the
    trials' walker, learner calls and loop, and :data:`pmrl.trainer.PHASES`' other phases;
    ``checkpoint_ms_per_trial`` is the records and checkpoint written after each trial."""
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        result = train(config, out_dir=out, run_name="phases", progress=False)
        wall = time.perf_counter() - started
    phases = dict(result.phase_wall_s)
    walker = sum(r.walker_wall_s for r in result.records)
    learner = sum(r.learner_wall_s for r in result.records)
    return {
        "wall_s": wall,
        "walker_s": walker,
        "learner_calls_s": learner,
        "trial_loop_python_s": phases.pop("trials") - walker - learner,
        **{f"{name}_s": seconds for name, seconds in phases.items()},
        "checkpoint_ms_per_trial": 1e3 * phases["checkpoints"] / len(result.records),
        "sim_ticks": sum(r.sim_ticks for r in result.records),
    }


def _print_shares(title: str, parts: dict[str, float], total: float) -> None:
    print(title)
    for name, seconds in parts.items():
        print(f"  {name:24s} {seconds:8.2f} s  {100 * seconds / total:5.1f} %")


def _seed_range(text: str) -> list[int]:
    first, _, last = text.partition("-")
    if not last:
        return list(range(int(first)))
    return list(range(int(first), int(last) + 1))


_COLUMNS = (
    ("seed", "seed", "{}"),
    ("first", "first_success_trial", "{}"),
    ("stable", "trials_to_stable", "{}"),
    ("best20", "best20_return", "{:.2f}"),
    ("last20", "last20_return", "{:.2f}"),
    ("g.best20", "greedy_best20_return", "{:.2f}"),
    ("g.last20", "greedy_last20_return", "{:.2f}"),
    ("final m", "final_distance_m", "{:.2f}"),
    ("m/s", "final_speed_m_s", "{:.3f}"),
    ("ok", "final_success", "{}"),
    ("robust", "robust_walks", "{}/20"),
    ("rob. m", "robust_median_distance_m", "{:.2f}"),
)


def seed_table(summaries: list[pmrl.SeedSummary]) -> str:
    """The per-seed table of issue 14 as Markdown."""
    lines = [
        "| " + " | ".join(name for name, _, _ in _COLUMNS) + " |",
        "|" + "---|" * len(_COLUMNS),
    ]
    for s in summaries:
        row = s.to_dict()
        cells = ("—" if row[key] is None else form.format(row[key]) for _, key, form in _COLUMNS)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def target_summary(summaries: list[pmrl.SeedSummary], first_within: int) -> dict[str, Any]:
    """How many seeds meet each of issue 14's targets."""
    last = [s.last20_return or 0.0 for s in summaries]
    median = statistics.median(last)
    return {
        "seeds": len(summaries),
        f"first_success_within_{first_within}": sum(
            s.first_success_trial is not None and s.first_success_trial <= first_within
            for s in summaries
        ),
        "no_decline_last20_ge_0.9_best20": sum(
            s.last20_return is not None
            and s.best20_return is not None
            and s.last20_return >= 0.9 * s.best20_return
            for s in summaries
        ),
        "worst_over_median_last20": min(last) / median if median > 0 else None,
        "robust_walks_ge_18": sum(s.robust_walks >= 18 for s in summaries),
        "final_success": sum(s.final_success for s in summaries),
    }


def _trials_of(summary_json: Path, first: pmrl.SeedSummary) -> int:
    """The trial count the run of ``summary_json`` trained with, from its seed ``first``'s
    ``config.toml`` (not ``--preset``'s, which a ``--table`` call need not give)."""
    config_toml = summary_json.parent / Path(first.run_dir).name / "config.toml"
    return pmrl.Config.from_toml(config_toml.read_text()).trial.n_trials


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="sim", choices=pmrl.PRESETS)
    parser.add_argument(
        "--seeds", type=_seed_range, default="10", help="a count N (seeds 0..N-1) or a range A-B"
    )
    parser.add_argument("--trials", type=int, help="trials per seed (default: the preset's)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--out", default="runs/bench-reproduce")
    parser.add_argument(
        "--profile-trials", type=int, default=40, help="trials to profile (0: no profile, part 4)"
    )
    parser.add_argument(
        "--config", help="a TOML file of overrides (e.g. a variant of the learning study)"
    )
    parser.add_argument(
        "--table",
        metavar="SUMMARY_JSON",
        help="only print the table and the targets of a finished run's summary.json",
    )
    args = parser.parse_args()
    if args.table is not None:
        summary_json = Path(args.table)
        done = [pmrl.SeedSummary.from_dict(row) for row in json.loads(summary_json.read_text())]
        if not done:
            raise SystemExit(f"{summary_json}: no seed in it")
        print(seed_table(done))
        print(target_summary(done, first_within=_trials_of(summary_json, done[0]) // 2))
        return

    config = pmrl.load_config(args.preset, args.config)
    if args.trials is not None:
        config = dataclasses.replace(
            config, trial=dataclasses.replace(config.trial, n_trials=args.trials)
        )
    out = Path(args.out) / f"{args.preset}-{time.strftime('%Y%m%d-%H%M%S')}"

    zero = zero_action_walks(config, resets=5)
    walks = (f"{w['time_s']:.2f} s ({'fell' if w['fell'] else 'limit'})" for w in zero)
    print("u ≡ 0 walks:", ", ".join(walks))

    load_before = os.getloadavg()
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    summaries = pmrl.reproduce(config, args.seeds, out, jobs=args.jobs)
    wall = time.perf_counter() - started
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    load_after = os.getloadavg()
    # The pool's workers are reaped when it shuts down, so their CPU time is in RUSAGE_CHILDREN
    # (with jobs = 1 the seeds run in this process and that stays 0).
    children_cpu = (cpu_after.ru_utime - cpu_before.ru_utime) + (
        cpu_after.ru_stime - cpu_before.ru_stime
    )
    print(seed_table(summaries))
    targets = target_summary(summaries, first_within=config.trial.n_trials // 2)
    print(targets)
    ticks = sum(s.sim_ticks for s in summaries)
    walker_s = sum(s.walker_wall_s for s in summaries)
    learner_s = sum(s.learner_wall_s for s in summaries)
    run_s = sum(s.wall_s for s in summaries)
    walked = sum(s.first_success_trial is not None for s in summaries)
    final_walks = sum(s.final_success for s in summaries)
    accounting = run_accounting(summaries)
    _print_shares(
        f"time summed over the {len(summaries)} runs", accounting, accounting["runs_s"]
    )
    phases = one_seed_phases(config)
    shown = {k: v for k, v in phases.items() if k.endswith("_s") and k != "wall_s"}
    _print_shares(f"one seed ({config.trial.seed}) in this process", shown, phases["wall_s"])
    print(f"  checkpoint per trial: {phases['checkpoint_ms_per_trial']:.2f} ms")
    numbers = {
        "preset": args.preset,
        "seeds": args.seeds,
        "targets": targets,
        "trials": config.trial.n_trials,
        "jobs": args.jobs,
        "wall_s": wall,
        "load_average_before": load_before,
        "load_average_after": load_after,
        "worker_cpu_s_per_seed": children_cpu / len(summaries),
        "accounting": accounting,
        "one_seed_phases": phases,
        "seeds_with_a_successful_trial": walked,
        "seeds_whose_final_policy_walks_the_limit": final_walks,
        "sim_ticks": ticks,
        "ticks_per_s_inside_walker": ticks / walker_s,
        "ticks_per_s_per_process": ticks / run_s,
        "share_in_walker": walker_s / run_s,
        "share_in_learner_calls": learner_s / run_s,
        "u_zero": zero,
        **(rust_share(config, args.profile_trials) if args.profile_trials > 0 else {}),
    }
    for key in (
        "wall_s",
        "worker_cpu_s_per_seed",
        "seeds_with_a_successful_trial",
        "seeds_whose_final_policy_walks_the_limit",
        "ticks_per_s_inside_walker",
        "ticks_per_s_per_process",
        "share_in_walker",
        "share_in_learner_calls",
        "python_share",
        "learner_us_per_option",
        "learner_python_us_per_option",
    ):
        if key in numbers:  # the profile's keys are absent with --profile-trials 0
            print(f"{key}: {numbers[key]:.4g}")
    print(f"load average (1, 5, 15 min) before {load_before}, after {load_after}")
    (out / "bench.json").write_text(json.dumps(numbers, indent=2) + "\n")
    print(f"wrote {out / 'bench.json'}")


if __name__ == "__main__":
    main()
