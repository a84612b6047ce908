"""The `pmrl` command line: thin, it parses arguments, calls the package and prints."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from pmrl.hardware.cli_sim_robot import add_sim_robot_parser, run_sim_robot_command


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one sub-command per job."""
    parser = argparse.ArgumentParser(
        prog="pmrl", description="Poincaré-map-based reinforcement learning for biped walking."
    )
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser(
        "demo", help="train an RFWR on the 2-D cross function and print the test error"
    )
    demo.add_argument("--samples", type=int, default=20_000, help="training samples")
    demo.add_argument("--seed", type=int, default=0, help="seed of the samples and noise")
    add_sim_robot_parser(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `pmrl` script; returns the process exit code."""
    args = build_parser().parse_args(argv)
    if args.command == "demo":
        from pmrl.demo import run_demo

        if args.samples < 1:
            raise SystemExit("pmrl demo: --samples must be >= 1")
        run_demo(samples=args.samples, seed=args.seed)
    elif args.command == "sim-robot":
        run_sim_robot_command(args)
    return 0
