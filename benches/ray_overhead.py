"""What running the seeds on Ray costs against the process pool, on this machine.

Run: python benches/ray_overhead.py [--preset sim] [--seeds 4] [--trials 20] [--jobs 2]
[--repeats 2] [--out DIR]. Alternately (process pool, then Ray, ``--repeats`` times) it runs
:func:`pmrl.reproduce` over the same seeds and trials, on a process pool of ``--jobs`` processes
and on a local Ray cluster of ``--jobs`` CPUs started and stopped inside the call, and reports
each call's wall time, Ray's extra time, and a bare local cluster alone (start, one trivial
task, stop): its wall time and its CPU time, which a loaded machine distorts less. Every summary
is checked equal to the first process pool's apart from the wall-clock fields. Writes the runs
and ``bench.json`` under ``--out``.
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


def cpu_s_of_descendants(root: int) -> float:
    """CPU time (user + system) used so far by every descendant of process ``root`` [s]: run as
    a task, the local cluster's own processes (GCS, raylet, agents, workers)."""
    stats = {}
    for entry in filter(str.isdigit, os.listdir("/proc")):
        try:
            fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        stats[int(entry)] = (int(fields[1]), int(fields[11]) + int(fields[12]))
    found, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, (parent, _) in stats.items() if parent in frontier} - found
        found |= frontier
    return sum(stats[pid][1] for pid in found) / os.sysconf("SC_CLK_TCK")


def bare_cluster(jobs: int) -> dict[str, float]:
    """A local cluster started, one trivial task, stopped: the wall time [s], and the CPU time
    of this process and of the cluster's processes up to the task [s]."""
    started, cpu = time.perf_counter(), time.process_time()
    (cluster_cpu,) = run_tasks(cpu_s_of_descendants, [(os.getpid(),)], num_cpus=jobs)
    return {
        "wall_s": time.perf_counter() - started,
        "driver_cpu_s": time.process_time() - cpu,
        "cluster_cpu_s": cluster_cpu,
    }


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
    bare = [bare_cluster(args.jobs) for _ in range(args.repeats)]
    extra = [r - p for r, p in zip(timings["ray"], timings["process"], strict=True)]
    result = {
        "preset": args.preset,
        "seeds": args.seeds,
        "trials": args.trials,
        "jobs": args.jobs,
        "cpu_count": os.cpu_count(),
        "wall_s": timings,
        "ray_extra_s": extra,
        "bare_cluster": bare,
        "summaries_equal": True,
    }
    print(f"Ray's extra wall time: {', '.join(f'{e:.1f}' for e in extra)} s")
    for b in bare:
        print(f"bare local cluster (start, one task, stop): {b['wall_s']:.1f} s wall, CPU "
              f"{b['driver_cpu_s']:.1f} s in this process + {b['cluster_cpu_s']:.1f} s in the "
              "cluster's processes")
    with open(out / "bench.json", "w") as file:
        json.dump(result, file, indent=2)
        file.write("\n")


if __name__ == "__main__":
    main()
