"""The `pmrl` command line: thin, it parses arguments, calls the package and prints.

Every command runs in :func:`pmrl._command.run_command`: its setup checks the user's input and
returns the work to do, so that a user's mistake ends in one line and exit code 2, never a
traceback.
"""

from __future__ import annotations

import argparse
import datetime
import sys
from collections.abc import Sequence
from typing import Any

from pmrl._command import (
    ArgumentParser,
    Body,
    finish_training,
    integer,
    refuse_configuration_with_resume,
    run_command,
)
from pmrl._fields import field_help
from pmrl.cli_report import REPORT_COMMANDS, add_report_parsers
from pmrl.cli_sweep import add_engine_options, add_sweep_parser, run_sweep_command
from pmrl.config import PRESETS, Config, TrialConfig, load_config
from pmrl.hardware.cli_robot_train import add_robot_train_parser
from pmrl.hardware.cli_sim_robot import add_sim_robot_parser, run_sim_robot_command

_TRIAL_HELP = field_help(TrialConfig)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one sub-command per job."""
    parser = ArgumentParser(
        prog="pmrl", description="Poincaré-map-based reinforcement learning for biped walking."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser(
        "demo", help="train an RFWR on the 2-D cross function and print the test error"
    )
    demo.add_argument("--samples", type=integer(1), default=20_000, help="training samples")
    demo.add_argument("--seed", type=integer(0), default=0, help="seed of the samples and noise")

    train = commands.add_parser(
        "train", help="learn to walk: one training run into runs/<run-name>/"
    )
    _add_config_options(train, trials_default_help="the preset's")
    train.add_argument("--seed", type=integer(0), help=_TRIAL_HELP["seed"])
    train.add_argument("--out", default="runs", help="directory of run directories")
    train.add_argument(
        "--run-name", help="name of the run directory (default: <preset>-seed<N>-<time>)"
    )
    train.add_argument(
        "--resume",
        metavar="RUN_DIR",
        help="continue a stopped run from its checkpoint (no other configuration options)",
    )

    reproduce = commands.add_parser(
        "reproduce", help="the paper's experiment: several seeds in parallel, with a summary"
    )
    _add_config_options(reproduce, trials_default_help="the preset's")
    reproduce.add_argument(
        "--seeds", type=integer(1), default=10, help="number of seeds (--seed, --seed + 1, ...)"
    )
    reproduce.add_argument(
        "--seed", type=integer(0), help="first seed (default: the config's, 0 for a preset)"
    )
    reproduce.add_argument(
        "--out", help="output directory (default: runs/reproduce-<preset>-<time>)"
    )
    reproduce.add_argument(
        "--jobs", type=integer(1), help="processes run at once (default: the machine's cores)"
    )
    add_sim_robot_parser(commands)
    add_robot_train_parser(commands)
    add_report_parsers(commands)
    add_sweep_parser(commands)
    add_engine_options(reproduce)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `pmrl` script; returns the process exit code."""
    args = build_parser().parse_args(argv)
    return run_command(args.command, lambda: _setup(args))


def _setup(args: argparse.Namespace) -> Body | int:
    """The checked work of the command ``args`` name (see :func:`pmrl._command.run_command`)."""
    if args.command == "demo":
        return _demo(args)
    if args.command == "train":
        return _train(args)
    if args.command == "robot-train":
        return args.run(args)
    if args.command in REPORT_COMMANDS:
        return int(args.run(args))
    if args.command == "sim-robot":
        return lambda: _sim_robot(args)
    if args.command == "sweep":
        return run_sweep_command(args)
    return _reproduce(args)


def _sim_robot(args: argparse.Namespace) -> int:
    run_sim_robot_command(args)  # its own errors end as SystemExit(message): one line, code 2
    return 0


def _demo(args: argparse.Namespace) -> Body:
    from pmrl.demo import run_demo

    def body() -> int:
        run_demo(samples=args.samples, seed=args.seed)
        return 0

    return body


def _add_config_options(parser: argparse.ArgumentParser, *, trials_default_help: str) -> None:
    parser.add_argument(
        "--preset", choices=PRESETS, default="sim", help="shipped configuration to start from"
    )
    parser.add_argument(
        "--config", metavar="FILE", help="TOML file overriding any field of the preset"
    )
    parser.add_argument(
        "--trials",
        type=integer(1),
        help=f"{_TRIAL_HELP['n_trials']} (default: {trials_default_help})",
    )


def _config(args: argparse.Namespace, seed: int | None) -> Config:
    config = load_config(args.preset, args.config)
    trial: dict[str, Any] = {}
    if args.trials is not None:
        trial["n_trials"] = args.trials
    if seed is not None:
        trial["seed"] = seed
    if not trial:
        return config
    return load_config(args.preset, _with_trial(config, trial))


def _with_trial(config: Config, trial: dict[str, Any]) -> dict[str, Any]:
    data = config.to_dict()
    data["trial"].update(trial)
    return data


def _train(args: argparse.Namespace) -> Body:
    from pmrl.trainer import train

    refuse_configuration_with_resume(args, ("config", "trials", "seed", "run_name"))
    if args.resume is not None:
        return lambda: finish_training(lambda: train(resume=args.resume), "pmrl train --resume")
    config = _config(args, args.seed)
    walker = _walker(config)
    name = args.run_name or f"{args.preset}-seed{config.trial.seed}-{_stamp()}"
    return lambda: finish_training(
        lambda: train(config, out_dir=args.out, run_name=name, walker=walker),
        "pmrl train --resume",
    )


def _reproduce(args: argparse.Namespace) -> Body:
    from pmrl.reproduce import SUMMARY_JSON, reproduce

    config = _config(args, args.seed)
    _walker(config)
    out = args.out or f"runs/reproduce-{args.preset}-{_stamp()}"
    seeds = list(range(config.trial.seed, config.trial.seed + args.seeds))

    def done(summary: Any) -> None:
        print(f"seed {summary.seed} done in {summary.wall_s:.1f} s", file=sys.stderr, flush=True)

    def body() -> int:
        summaries = reproduce(
            config, seeds, out, jobs=args.jobs, on_done=done, engine=args.engine,
            address=args.address,
        )
        _print_summaries(summaries, config)
        print(f"summary: {out}/{SUMMARY_JSON}")
        print(f"curves: {out}/curves.png")
        return 0

    return body


def _print_summaries(summaries: Sequence[Any], config: Config) -> None:
    print(f"{'seed':>4} {'first success':>13} {'stable':>6} {'last20':>6} {'final [m]':>9} "
          f"{'robust':>6} {'V':>5} {'A':>5} {'f1':>5} {'f2':>5} {'wall [s]':>8}")
    for s in summaries:
        first = "-" if s.first_success_trial is None else str(s.first_success_trial)
        stable = "-" if s.trials_to_stable is None else str(s.trials_to_stable)
        last20 = "-" if s.last20_return is None else f"{s.last20_return:.2f}"
        walk = "-" if s.final_distance_m is None else f"{s.final_distance_m:.2f}"
        counts = s.rf_counts
        print(
            f"{s.seed:>4} {first:>13} {stable:>6} {last20:>6} {walk:>9} {s.robust_walks:>6} "
            f"{counts['value']:>5} {counts['policy']:>5} {counts['map1']:>5} {counts['map2']:>5} "
            f"{s.wall_s:>8.1f}"
        )
    n = len(summaries)
    walked = sum(s.first_success_trial is not None for s in summaries)
    final = sum(s.final_success for s in summaries)
    speed = config.trial.min_speed_m_s
    print(
        f"{walked}/{n} seeds had a successful trial (no fall, ≥ {speed:g} m/s) within "
        f"{config.trial.n_trials} trials; the final greedy policy of {final}/{n} succeeds"
    )


def _walker(config: Config) -> Any:
    """The simulated walker of ``config``: checks its walker keys before anything is written."""
    from pmrl._core import Walker

    try:
        return Walker(config=config.walker)
    except (ValueError, TypeError) as error:
        raise ValueError(f"walker table: {error}") from None


def _stamp() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%d-%H%M%S")
