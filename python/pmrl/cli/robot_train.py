"""``pmrl robot-train``: learning on a robot over the wire protocol (argument parsing only)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any


def add_robot_train_parser(commands: argparse._SubParsersAction) -> None:
    """Adds the ``robot-train`` sub-command to ``commands``."""
    from pmrl._command import integer
    from pmrl.config import PRESETS

    parser = commands.add_parser(
        "robot-train", help="learn to walk on a robot (or the simulated one) over the wire protocol"
    )
    parser.add_argument("--robot", required=True, help="the robot: udp://HOST:PORT or serial://...")
    parser.add_argument("--preset", choices=PRESETS, default="robot",
                        help="shipped configuration to start from")
    parser.add_argument("--config", metavar="FILE", help="TOML file overriding any field")
    parser.add_argument("--seed", type=integer(0), help="seed of the run (default: the preset's)")
    parser.add_argument("--trials", type=integer(1),
                        help="number of trials (default: the preset's)")
    parser.add_argument("--out", default="runs", help="directory of run directories")
    parser.add_argument("--run-name", help="run directory name (default: robot-seed<N>-<time>)")
    parser.add_argument("--resume", metavar="RUN_DIR",
                        help="continue a stopped run from its checkpoint (no config options)")
    parser.add_argument("--auto-reset", action="store_true",
                        help="reset the robot by its RESET command between trials (simulated "
                             "robot) instead of prompting the operator")
    parser.add_argument("--retries", type=integer(0), default=3,
                        help="reconnect-and-resume attempts after a lost link or a safety trip")
    parser.add_argument("--key-file", metavar="FILE",
                        help="key shared with the robot, for HMAC-SHA256 on every frame "
                             "(default: $PMRL_ROBOT_KEY if set, else no MAC)")
    parser.set_defaults(run=run_robot_train_command)


def run_robot_train_command(args: argparse.Namespace) -> Callable[[], int]:
    """Checks the parsed ``args`` of ``pmrl robot-train`` and returns the run (see
    :func:`pmrl._command.run_command`): its lost links and safety trips end in one line."""
    from pmrl._command import CommandError, finish_training, refuse_configuration_with_resume
    from pmrl.cli import _config
    from pmrl.hardware.robot_train import LINK_ERRORS, OperatorAbsent, robot_train
    from pmrl.hardware.session import load_key

    refuse_configuration_with_resume(args, ("config", "trials", "seed", "run_name"))
    config = None if args.resume is not None else _config(args, args.seed)

    def run() -> Any:
        try:
            return robot_train(
                args.robot, config, out_dir=args.out, run_name=args.run_name, resume=args.resume,
                auto_reset=args.auto_reset, retries=args.retries, progress=True,
                key=load_key(args.key_file),
            )
        except OperatorAbsent as error:
            print()  # end the prompt's line
            raise CommandError(str(error)) from None
        except (ValueError, *LINK_ERRORS) as error:
            raise CommandError(f"{type(error).__name__}: {error}") from None

    return lambda: finish_training(run, f"pmrl robot-train --robot {args.robot} --resume")
