"""``pmrl robot-train``: learning on a robot over the wire protocol (argument parsing only)."""

from __future__ import annotations

import argparse


def add_robot_train_parser(commands: argparse._SubParsersAction) -> None:
    """Adds the ``robot-train`` sub-command to ``commands``."""
    from pmrl.config import PRESETS

    parser = commands.add_parser(
        "robot-train", help="learn to walk on a robot (or the simulated one) over the wire protocol"
    )
    parser.add_argument("--robot", required=True, help="the robot: udp://HOST:PORT or serial://...")
    parser.add_argument("--preset", choices=PRESETS, default="robot",
                        help="shipped configuration to start from")
    parser.add_argument("--config", metavar="FILE", help="TOML file overriding any field")
    parser.add_argument("--seed", type=int, help="seed of the run (default: the preset's)")
    parser.add_argument("--trials", type=int, help="number of trials (default: the preset's)")
    parser.add_argument("--out", default="runs", help="directory of run directories")
    parser.add_argument("--run-name", help="run directory name (default: robot-seed<N>-<time>)")
    parser.add_argument("--resume", metavar="RUN_DIR",
                        help="continue a stopped run from its checkpoint (no config options)")
    parser.add_argument("--auto-reset", action="store_true",
                        help="reset the robot by its RESET command between trials (simulated "
                             "robot) instead of prompting the operator")
    parser.add_argument("--retries", type=int, default=3,
                        help="reconnect-and-resume attempts after a lost link or a safety trip")
    parser.add_argument("--key-file", metavar="FILE",
                        help="key shared with the robot, for HMAC-SHA256 on every frame "
                             "(default: $PMRL_ROBOT_KEY if set, else no MAC)")
    parser.set_defaults(run=run_robot_train_command)


def run_robot_train_command(args: argparse.Namespace) -> int:
    """Runs ``pmrl robot-train`` with parsed ``args``; returns the exit code."""
    from pmrl.cli import _config
    from pmrl.hardware.robot_train import LINK_ERRORS, OperatorAbsent, robot_train
    from pmrl.hardware.session import load_key
    from pmrl.trainer import TrainingInterrupted

    try:
        if args.resume is not None:
            given = [f"--{n}" for n in ("config", "trials", "seed", "run_name") if getattr(args, n)]
            if given:
                raise SystemExit(f"pmrl robot-train: --resume takes no {', '.join(given)}")
            config = None
        else:
            config = _config(args, args.seed)
        result = robot_train(
            args.robot, config, out_dir=args.out, run_name=args.run_name, resume=args.resume,
            auto_reset=args.auto_reset, retries=args.retries, progress=True,
            key=load_key(args.key_file),
        )
    except TrainingInterrupted as stop:
        print(f"stopped after trial {stop.completed_trials} (saved in {stop.run_dir})")
        print(f"continue with: pmrl robot-train --robot {args.robot} --resume {stop.run_dir}")
        return 130
    except OperatorAbsent as error:
        print()  # end the prompt's line
        raise SystemExit(f"pmrl robot-train: {error}") from None
    except (ValueError, *LINK_ERRORS) as error:
        raise SystemExit(f"pmrl robot-train: {type(error).__name__}: {error}") from None
    print(f"run: {result.run_dir}")
    print(f"learning curve: {result.curve_png}")
    print(result.verdict())
    return 0
