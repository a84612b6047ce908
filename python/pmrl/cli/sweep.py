"""`pmrl sweep`: a grid of settings × seeds on Ray (thin: parse, call :func:`pmrl.sweep.sweep`,
print)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pmrl.cli.common import configuration
from pmrl.config import PRESETS


def add_sweep(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``pmrl sweep``."""
    parser.description = (
        "Train every point of the grid with every seed, as Ray tasks (a local cluster on "
        "127.0.0.1 by default), and write one table and one figure. Re-running the same "
        "command skips finished runs and resumes unfinished ones from their checkpoints."
    )
    parser.add_argument(
        "config",
        metavar="CONFIG",
        help=f"a preset name ({', '.join(PRESETS)}) or a TOML file overriding --preset",
    )
    parser.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...",
        help="one varied setting, e.g. learner.policy_learning_rate=0.2,1,5 (repeatable)",
    )
    parser.add_argument("--seeds", type=int, default=10, help="number of seeds (0, 1, ...)")
    parser.add_argument("--trials", type=int, help="trials per run (default: the config's)")
    parser.add_argument("--preset", choices=PRESETS, default="sim",
                        help="preset a CONFIG file overrides")
    parser.add_argument("--out", help="output directory (default: runs/sweep-<CONFIG name>)")
    parser.add_argument(
        "--address",
        help="Ray cluster to join (e.g. 10.0.0.5:6379); default: a local one on 127.0.0.1",
    )
    parser.add_argument("--jobs", type=int,
                        help="CPUs of the local cluster (default: the machine's cores)")
    parser.set_defaults(setup=run_sweep_command)


COMMANDS = {"sweep": add_sweep}
"""The sub-command of this module (see :mod:`pmrl.cli`)."""


def run_sweep_command(args: argparse.Namespace) -> int:
    """Run ``pmrl sweep``; returns the exit code (2 for a mistake in the arguments)."""
    from pmrl.sweep import parse_axis, sweep

    try:
        if args.seeds < 1:
            raise ValueError(f"--seeds {args.seeds}: expected at least 1")
        if args.jobs is not None and args.address is not None:
            raise ValueError("--jobs sizes a local cluster: not with --address")
        preset, file = (args.config, None) if args.config in PRESETS else (args.preset, args.config)
        config = configuration(preset, file, trials=args.trials)
        grid = [parse_axis(text) for text in args.grid]
        seeds = list(range(config.trial.seed, config.trial.seed + args.seeds))
        out = args.out or f"runs/sweep-{Path(args.config).stem}"
        result = sweep(config, grid, seeds, out, address=args.address, jobs=args.jobs,
                       on_done=_progress(len(seeds) * _points(grid)))
    except (ValueError, ImportError, OSError) as error:
        print(f"pmrl sweep: {error}", file=sys.stderr)
        return 2
    print(f"table: {result.table_csv} (and {result.table_json.name})")
    print(f"figure: {result.figure_png}")
    return 0


def _points(grid: list[Any]) -> int:
    count = 1
    for axis in grid:
        count *= len(axis.values)
    return count


def _progress(total: int) -> Any:
    done = 0

    def report(row: Any) -> None:
        nonlocal done
        done += 1
        summary = row.summary
        first = summary.first_success_trial
        status = row.status
        if status == "resumed":
            status = f"resumed after trial {row.trials_before}"
        print(
            f"[{done}/{total}] {row.point.name} seed {summary.seed}: {status}, "
            f"first success {'-' if first is None else first}, wall {summary.wall_s:.1f} s",
            file=sys.stderr,
            flush=True,
        )

    return report
