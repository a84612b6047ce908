"""Walker throughput from Python: pmrl.Walker.run_option as the learner calls it, one call per
half cycle, single thread. Reports options/s, simulated 1 ms steps/s, and the Python overhead
per call: the intercept of a least-squares fit of call time against ticks per call, over
walkers with gait periods from 0.5 to 1.3 s so that options of different lengths are timed.

Run: python benches/bench_walker.py [--trials 20]
"""

import argparse
import time

import numpy as np

import pmrl

OFFSET = (0.4, -0.2)  # a constant offset that walks the whole 15 s trial


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--options", type=int, default=8, help="options per trial")
    args = parser.parse_args()

    walkers = [pmrl.Walker({"period_s": period}) for period in (0.5, 0.7, 0.9, 1.1, 1.3)]
    durations, ticks = [], []
    reset_time, resets = 0.0, 0
    for trial in range(args.trials):
        walker = walkers[trial % len(walkers)]
        start = time.perf_counter()
        walker.reset(trial)
        reset_time += time.perf_counter() - start
        resets += 1
        for _ in range(args.options):
            start = time.perf_counter()
            result = walker.run_option(OFFSET)
            durations.append(time.perf_counter() - start)
            ticks.append(result.ticks)
            if result.done:
                break
    durations, ticks = np.array(durations), np.array(ticks, dtype=float)
    slope, intercept = np.polyfit(ticks, durations, 1)
    total = durations.sum()
    print(f"{len(durations)} options of {int(ticks.min())}-{int(ticks.max())} ticks, single thread")
    print(f"options/s           {len(durations) / total:12,.0f}")
    print(f"sim steps/s         {ticks.sum() / total:12,.0f}")
    print(f"per tick (fit)      {slope * 1e6:12.2f} us")
    print(f"per call overhead   {intercept * 1e6:12.2f} us (fit intercept)")
    print(f"reset (incl. initial step) {reset_time / resets * 1e3:8.3f} ms")

    walker = walkers[2]
    trace_start = time.perf_counter()
    walker.reset(0)
    traced = walker.run_option(OFFSET, trace=True)
    arrays = traced.trace
    _ = (arrays.q, arrays.torques, arrays.desired)
    trace_time = time.perf_counter() - trace_start
    print(f"traced option + arrays     {trace_time * 1e3:8.3f} ms for {traced.ticks} ticks")


if __name__ == "__main__":
    main()
