"""What a run's checkpoints cost per trial: one training run with the trainer's save step timed.

Run: python benches/checkpoint_cost.py [--preset sim] [--trials 200] [--out DIR]

Trains one run (the preset's configuration, ``--trials`` trials, seed 0) with ``pmrl.train`` and
times every call of the trainer's per-trial save step (``pmrl.trainer._save``: records appended
and the checkpoint written, fsync included), on the wall clock and in process CPU time. Prints
ms/trial (mean, median, max), the checkpoint's size at the end, and the save step's share of the
run's wall time; writes the same numbers to ``checkpoint_cost.json`` under ``--out``. The timing
wraps the module attribute the training loop calls, so the script measures any version of the
trainer that saves through ``_save``.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import pmrl
from pmrl import trainer


def timed_run(preset: str, trials: int, out: Path) -> dict[str, Any]:
    """Train ``trials`` trials of ``preset`` into ``out/run`` with ``_save`` timed."""
    wall: list[float] = []
    cpu: list[float] = []
    save = trainer._save

    @functools.wraps(save)
    def timed(*args: Any, **kwargs: Any) -> Any:
        wall_start, cpu_start = time.perf_counter(), time.process_time()
        result = save(*args, **kwargs)
        wall.append(time.perf_counter() - wall_start)
        cpu.append(time.process_time() - cpu_start)
        return result

    config = pmrl.load_config(preset, {"trial.n_trials": trials})
    trainer._save = timed
    try:
        started = time.perf_counter()
        result = pmrl.train(config, out_dir=out, run_name="run", progress=False)
        run_wall = time.perf_counter() - started
    finally:
        trainer._save = save
    per_trial = wall[-trials:]
    files = sorted(p for p in result.run_dir.iterdir() if p.name.startswith("checkpoint"))
    return {
        "preset": preset,
        "trials": trials,
        "save_calls": len(wall),
        "save_ms_per_trial_mean": 1e3 * statistics.fmean(per_trial),
        "save_ms_per_trial_median": 1e3 * statistics.median(per_trial),
        "save_ms_per_trial_max": 1e3 * max(per_trial),
        "save_cpu_ms_per_trial_mean": 1e3 * statistics.fmean(cpu[-trials:]),
        "save_share_of_run": sum(wall) / run_wall,
        "run_wall_s": run_wall,
        "checkpoint_bytes": {p.name: p.stat().st_size for p in files},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="sim", choices=pmrl.PRESETS)
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--out", help="output directory (default: a temporary one)")
    args = parser.parse_args()
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="checkpoint-cost-"))
    numbers = timed_run(args.preset, args.trials, out)
    for key, value in numbers.items():
        print(f"{key:>28}: {value:.3f}" if isinstance(value, float) else f"{key:>28}: {value}")
    with open(out / "checkpoint_cost.json", "w") as file:
        json.dump(numbers, file, indent=2)
        file.write("\n")
    print(f"written: {os.fspath(out / 'checkpoint_cost.json')}")


if __name__ == "__main__":
    main()
