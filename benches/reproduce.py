"""The paper's result, measured: u ≡ 0 falls; `pmrl reproduce` over seeds; where the time goes.

Run: python benches/reproduce.py [--preset sim] [--seeds 10] [--trials N] [--jobs 2] [--out DIR]
[--profile-trials 20]. Three parts:

1. u ≡ 0 (the nominal pattern, no learning) on a few walker resets: how long the robot walks.
2. :func:`pmrl.reproduce` over the seeds, timed on the wall clock; the per-seed table, and from
   the runs' time accounting the simulation ticks per second inside the walker and over the
   whole run, and the share of wall time outside the walker.
3. cProfile of ``--profile-trials`` training trials in one process (after as many unprofiled
   ones): the time in Rust (calls into ``pmrl._core``: the walker and the RFWR models) against
   the time in Python (everything else, the profiler's own overhead included).

Writes the runs and ``bench.json`` (every number printed) under ``--out``.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import pstats
import time
from pathlib import Path
from typing import Any

import numpy as np

import pmrl
from pmrl.trainer import reset_seed, run_trial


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
    return {"profiled_wall_s": wall, "rust_s": rust, "python_share": 1 - rust / total}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="sim", choices=pmrl.PRESETS)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--trials", type=int, help="trials per seed (default: the preset's)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count())
    parser.add_argument("--out", default="runs/bench-reproduce")
    parser.add_argument("--profile-trials", type=int, default=40)
    args = parser.parse_args()

    overrides = {} if args.trials is None else {"trial.n_trials": args.trials}
    config = pmrl.load_config(args.preset, overrides)
    out = Path(args.out) / f"{args.preset}-{time.strftime('%Y%m%d-%H%M%S')}"

    zero = zero_action_walks(config, resets=5)
    walks = (f"{w['time_s']:.2f} s ({'fell' if w['fell'] else 'limit'})" for w in zero)
    print("u ≡ 0 walks:", ", ".join(walks))

    started = time.perf_counter()
    summaries = pmrl.reproduce(config, list(range(args.seeds)), out, jobs=args.jobs)
    wall = time.perf_counter() - started

    print(f"{'seed':>4} {'first':>6} {'final [s]':>9} {'V':>4} {'A':>4} {'f1':>5} {'f2':>5} wall")
    for s in summaries:
        c = s.rf_counts
        print(
            f"{s.seed:>4} {s.first_success_trial or '-':>6} {s.final_walk_s or 0:>9.1f} "
            f"{c['value']:>4} {c['policy']:>4} {c['map1']:>5} {c['map2']:>5} {s.wall_s:>6.1f}"
        )
    ticks = sum(s.sim_ticks for s in summaries)
    walker_s = sum(s.walker_wall_s for s in summaries)
    learner_s = sum(s.learner_wall_s for s in summaries)
    run_s = sum(s.wall_s for s in summaries)
    walked = sum(s.first_success_trial is not None for s in summaries)
    final_walks = sum(s.final_success for s in summaries)
    numbers = {
        "preset": args.preset,
        "seeds": args.seeds,
        "trials": config.trial.n_trials,
        "jobs": args.jobs,
        "wall_s": wall,
        "seeds_with_a_successful_trial": walked,
        "seeds_whose_final_policy_walks_the_limit": final_walks,
        "sim_ticks": ticks,
        "ticks_per_s_inside_walker": ticks / walker_s,
        "ticks_per_s_per_process": ticks / run_s,
        "share_in_walker": walker_s / run_s,
        "share_in_learner_calls": learner_s / run_s,
        "u_zero": zero,
        **rust_share(config, args.profile_trials),
    }
    for key in (
        "wall_s",
        "seeds_with_a_successful_trial",
        "seeds_whose_final_policy_walks_the_limit",
        "ticks_per_s_inside_walker",
        "ticks_per_s_per_process",
        "share_in_walker",
        "share_in_learner_calls",
        "python_share",
    ):
        print(f"{key}: {numbers[key]:.4g}")
    (out / "bench.json").write_text(json.dumps(numbers, indent=2) + "\n")
    print(f"wrote {out / 'bench.json'}")


if __name__ == "__main__":
    main()
