"""``pmrl evaluate | robustness | report | animate``: look at a trained run (parsing and printing
only; the work is in :mod:`pmrl.report`)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def add_evaluate(evaluate: argparse.ArgumentParser) -> None:
    """The arguments of ``pmrl evaluate``."""
    evaluate.add_argument("run_dir", metavar="RUN", help="a run directory of pmrl train")
    evaluate.add_argument(
        "--episodes", type=int, default=1, help="walks (episode 0: the final evaluation's start)"
    )
    evaluate.add_argument(
        "--friction",
        type=float,
        metavar="MU",
        help="ground friction (0.3: the paper's metal surface)",
    )
    evaluate.add_argument(
        "--start-noise",
        metavar="RAD,M_S",
        help="half-widths of the start noise on the joint angles [rad] and the hip velocity [m/s]",
    )
    evaluate.add_argument(
        "--push",
        action="append",
        default=[],
        metavar="N_S@T",
        help="a horizontal impulse on the hip [N·s, + forward] at time T [s], repeatable "
        "(up to 4); write a backward push as --push=-0.3@5",
    )
    evaluate.add_argument(
        "--mass-scale", type=float, metavar="S", help="total mass × S (links' masses and inertias)"
    )
    evaluate.add_argument(
        "--policy",
        choices=("greedy", "nominal"),
        default="greedy",
        help="the learned policy or u ≡ 0",
    )
    evaluate.add_argument(
        "--out", metavar="DIR", help="where evaluate.csv/.json go (default: RUN/evaluate)"
    )
    evaluate.set_defaults(setup=run_evaluate_command)


def add_robustness(robustness: argparse.ArgumentParser) -> None:
    """The arguments of ``pmrl robustness``."""
    robustness.add_argument("run_dir", metavar="RUN", help="a run directory of pmrl train")
    robustness.add_argument("--episodes", type=int, default=10, help="walks per start-noise level")
    robustness.add_argument(
        "--out", metavar="DIR", help="where robustness.csv/.png go (default: RUN/robustness)"
    )
    robustness.set_defaults(setup=run_robustness_command)


def add_report(report: argparse.ArgumentParser) -> None:
    """The arguments of ``pmrl report``."""
    report.add_argument("run_dir", metavar="RUN", help="a run directory of pmrl train")
    report.add_argument("--out", metavar="DIR", help="where the figures go (default: RUN/report)")
    report.set_defaults(setup=run_report_command)


def add_animate(animate: argparse.ArgumentParser) -> None:
    """The arguments of ``pmrl animate``."""
    animate.add_argument("run_dir", metavar="RUN", help="a run directory of pmrl train")
    animate.add_argument(
        "--trial",
        default="greedy",
        metavar="greedy|N",
        help="the final greedy walk (default) or training trial N, replayed",
    )
    animate.add_argument("--compare-nominal", action="store_true", help="the u ≡ 0 walk beside it")
    animate.add_argument("--out", metavar="GIF", help="output file (default: RUN/walk.gif)")
    animate.set_defaults(setup=run_animate_command)


COMMANDS = {
    "evaluate": add_evaluate,
    "robustness": add_robustness,
    "report": add_report,
    "animate": add_animate,
}
"""The sub-commands of this module (see :mod:`pmrl.cli`)."""


def _pair(text: str, option: str) -> tuple[float, float]:
    try:
        first, second = (float(v) for v in text.split(","))
    except ValueError:
        raise SystemExit(f"pmrl: {option} {text!r}: expected two numbers as A,B") from None
    return first, second


def _push(text: str) -> tuple[float, float]:
    impulse, at, time_s = text.partition("@")
    try:
        if not at:
            raise ValueError
        return float(impulse), float(time_s)
    except ValueError:
        raise SystemExit(
            f"pmrl: --push {text!r}: expected N_S@T, e.g. 0.3@5 (N·s at 5 s)"
        ) from None


def run_evaluate_command(args: argparse.Namespace) -> int:
    """``pmrl evaluate``: prints the table and writes evaluate.csv/.json."""
    from pmrl.report.evaluation import evaluate, format_table
    from pmrl.run import Conditions

    try:
        conditions = Conditions(
            friction=args.friction,
            start_noise=None
            if args.start_noise is None
            else _pair(args.start_noise, "--start-noise"),
            pushes=tuple(_push(p) for p in args.push),
            mass_scale=args.mass_scale,
        )
        out = Path(args.out) if args.out else Path(args.run_dir) / "evaluate"
        episodes = evaluate(
            args.run_dir, conditions, episodes=args.episodes, policy=args.policy, out_dir=out
        )
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        raise SystemExit(f"pmrl evaluate: {error}") from None
    print(format_table(episodes))
    print(f"table: {out / 'evaluate.csv'} and {out / 'evaluate.json'}")
    return 0


def run_robustness_command(args: argparse.Namespace) -> int:
    """``pmrl robustness``: runs the sweep, prints it and writes robustness.csv/.png."""
    from pmrl.report.sweep import robustness

    out = Path(args.out) if args.out else Path(args.run_dir) / "robustness"
    try:
        points = robustness(
            args.run_dir,
            out,
            episodes=args.episodes,
            progress=lambda text: print(text, file=sys.stderr, flush=True),
        )
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        raise SystemExit(f"pmrl robustness: {error}") from None
    print(f"{'sweep':>12} {'value':>7} {'policy':>8} {'walks':>5} {'succeed':>7}")
    for p in points:
        print(f"{p.sweep:>12} {p.value:>7g} {p.policy:>8} {p.episodes:>5} {p.fraction:>7.0%}")
    print(f"robustness: {out / 'robustness.png'} and {out / 'robustness.csv'}")
    return 0


def run_report_command(args: argparse.Namespace) -> int:
    """``pmrl report``: writes every figure and prints where they are and the time taken."""
    from pmrl.report.run_report import report

    started = time.perf_counter()
    try:
        files = report(args.run_dir, args.out)
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        raise SystemExit(f"pmrl report: {error}") from None
    for name, pair in files.items():
        print(f"{name}: {pair.png}")
    print(f"{len(files)} figures in {time.perf_counter() - started:.1f} s")
    return 0


def run_animate_command(args: argparse.Namespace) -> int:
    """``pmrl animate``: writes the GIF and prints its size."""
    from pmrl.report.animation import animate_run

    if args.trial == "greedy":
        trial = None
    else:
        try:
            trial = int(args.trial)
        except ValueError:
            raise SystemExit(
                f"pmrl animate: --trial {args.trial!r}: expected greedy or a trial number"
            ) from None
    out = Path(args.out) if args.out else Path(args.run_dir) / "walk.gif"
    try:
        path = animate_run(args.run_dir, out, trial=trial, compare_nominal=args.compare_nominal)
    except (ValueError, FileNotFoundError, RuntimeError) as error:
        raise SystemExit(f"pmrl animate: {error}") from None
    print(f"animation: {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0
