"""What running the seeds on Ray costs against the process pool, on this machine.

Run: python benches/ray_overhead.py [--preset sim] [--seeds 4] [--trials 20] [--jobs 2]
[--repeats 2] [--out DIR]. Alternately (process pool, then Ray, ``--repeats`` times) it runs
:func:`pmrl.reproduce` over the same seeds and trials, on a process pool of ``--jobs`` processes
and on a local Ray cluster of ``--jobs`` CPUs started and stopped inside the call, and reports
each call's wall time, Ray's extra time, and the start of a bare local cluster alone (``ray.init``
to the first finished task). Every summary is checked equal to the first process pool's apart
from the wall-clock fields. Writes the runs and ``bench.json`` under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

import pmrl
from pmrl._ray import run_tasks

WALL_CLOCK = {"wall_s", "walker_wall_s", "learner_wall_s", "run_dir"}


def reproducible(out: Path) -> list[dict[str, Any]]:
    rows = json.loads((out / "summary.json").read_text())
    return [{k: v for k, v in row.items() if k not in WALL_CLOCK} for row in rows]


def worker_pid() -> int:
    """A trivial task: the worker's process id."""
    return os.getpid()


def bare_cluster_s(jobs: int) -> float:
    """Wall time of starting a local cluster, one trivial task, and stopping it [s]."""
    started = time.perf_counter()
    run_tasks(worker_pid, [()], num_cpus=jobs)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="sim", choices=pmrl.PRESETS)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--out", default="runs/bench-ray-overhead")
    args = parser.parse_args()

    config = pmrl.load_config(args.preset, {"trial.n_trials": args.trials})
    seeds = list(range(args.seeds))
    out = Path(args.out)
    timings: dict[str, list[float]] = {"process": [], "ray": []}
    reference = None
    for repeat in range(args.repeats):
        for engine in ("process", "ray"):
            run_out = out / f"{engine}-{repeat}"
            started = time.perf_counter()
            pmrl.reproduce(config, seeds, run_out, jobs=args.jobs, engine=engine)
            timings[engine].append(time.perf_counter() - started)
            summary = reproducible(run_out)
            reference = summary if reference is None else reference
            assert summary == reference, f"{run_out}: the summary differs from the first one"
            print(f"{engine:>7} #{repeat}: {timings[engine][-1]:6.1f} s", flush=True)
    bare = [bare_cluster_s(args.jobs) for _ in range(args.repeats)]
    extra = [r - p for r, p in zip(timings["ray"], timings["process"], strict=True)]
    result = {
        "preset": args.preset,
        "seeds": args.seeds,
        "trials": args.trials,
        "jobs": args.jobs,
        "cpu_count": os.cpu_count(),
        "wall_s": timings,
        "ray_extra_s": extra,
        "bare_cluster_s": bare,
        "summaries_equal": True,
    }
    print(f"Ray's extra wall time: {', '.join(f'{e:.1f}' for e in extra)} s; a bare local "
          f"cluster (start, one task, stop): {', '.join(f'{b:.1f}' for b in bare)} s")
    with open(out / "bench.json", "w") as file:
        json.dump(result, file, indent=2)
        file.write("\n")


if __name__ == "__main__":
    main()
