"""Learning on a robot: :func:`pmrl.train` with a :class:`HardwareWalker` over the wire protocol.

:func:`robot_train` connects a :class:`NetworkRobot`, builds the :class:`pmrl.TrialEngine` of
the configuration's walker table (the simulated walker's keys; the engine builds the same
controller, reward and limits as ``pmrl.Walker``) and trains on it. Each trial's
raw traffic goes to ``<run>/trial-logs/`` (:class:`TrialLog`). Before each trial the robot is
brought to its initial posture: with ``auto_reset`` by its RESET command (the simulated robot),
otherwise by the operator, who is prompted.

A safety trip or a lost link during a trial propagates out of :func:`pmrl.train` before that
trial's checkpoint: the trial's log is renamed ``.aborted`` and nothing of it reaches the
learner. :func:`robot_train` then reconnects and resumes the run from its last checkpoint
(``train(resume=run_dir)``), at most ``retries`` times in a row.

With ``state_machine_steps`` > 0 (the ``robot`` preset: 6) each trial starts with the
state-machine controller walking from the robot's standing posture, and the pattern takes over
at its last touchdown, as in the simulated walker. The simulated robot is placed at the simulated
walker's start (``pmrl sim-robot --start robot``), so that in lock-step the run equals, bit for
bit, the same configuration trained by :func:`pmrl.train` in simulation.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from pmrl import _checkpoint
from pmrl._core import SectionResult, TrialEngine
from pmrl.config import Config
from pmrl.hardware.robot import NetworkRobot, RobotError
from pmrl.hardware.safety import SafetyTrip, SensorWatchdog
from pmrl.hardware.trial_log import TrialLog
from pmrl.hardware.walker import HardwareWalker
from pmrl.trainer import TrainResult, train

TRIAL_LOG_DIR = "trial-logs"
"""Sub-directory of the run directory holding the raw trial logs."""

PROMPT = "reset the robot, then press Enter "

LINK_ERRORS = (SafetyTrip, RobotError, ConnectionError, OSError)
"""Errors that abort a trial and lead to a reconnect and a resume."""

LOG = logging.getLogger("pmrl.hardware.robot_train")


class OperatorAbsent(RuntimeError):
    """The operator prompt got no answer: standard input is closed (not a terminal, or at
    end of file). The trial was not started; the run can be resumed."""


class RobotWalker:
    """The trainer's walker on a robot: a :class:`HardwareWalker` whose ``config`` is the resolved
    walker table (every key of ``pmrl.Walker``), so that the run directory says what was run and
    a resume rebuilds the same controller. Its :class:`TrialLog` in ``log_dir`` is opened at the
    first reset, once :func:`pmrl.train` has made the run directory."""

    def __init__(self, hardware: HardwareWalker, table: dict[str, Any], log_dir: Path) -> None:
        self.hardware = hardware
        self.log_dir = log_dir
        self._table = dict(table)

    @property
    def config(self) -> dict[str, Any]:
        """The resolved walker table (``pmrl.Walker`` keys)."""
        return dict(self._table)

    def reset(self, seed: int = 0) -> SectionResult:
        """Prepares the robot and runs the pattern to the first section (see HardwareWalker)."""
        if self.hardware.trial_log is None:
            self.hardware.trial_log = TrialLog(self.log_dir)
        return self.hardware.reset(seed)

    def run_option(self, u: ArrayLike) -> SectionResult:
        """Applies ``u`` at the current section and runs to the next one (see HardwareWalker)."""
        return self.hardware.run_option(np.atleast_1d(np.asarray(u, dtype=np.float64)).tolist())


def resolve_walker_table(table: dict[str, Any]) -> dict[str, Any]:
    """Every ``pmrl.Walker`` key for the walker table ``table`` (validated by the Rust engine)."""
    return dict(TrialEngine(config=table).config)


def robot_train(
    url: str,
    config: Config | None = None,
    *,
    out_dir: str | os.PathLike[str] = "runs",
    run_name: str | None = None,
    resume: str | os.PathLike[str] | None = None,
    auto_reset: bool = False,
    prompt: Callable[[str], object] = input,
    retries: int = 3,
    retry_wait_s: float = 1.0,
    stale_after_s: float | None = None,
    progress: bool = False,
    key: bytes | None = None,
) -> TrainResult:
    """Trains ``config`` (or resumes the run directory ``resume``) on the robot at ``url``.

    ``auto_reset`` resets the robot by its RESET command before each trial; otherwise
    ``prompt(PROMPT)`` waits for the operator. After a safety trip or a lost link the aborted
    trial is discarded and the run resumes from its checkpoint on a new connection, up to
    ``retries`` times (waiting ``retry_wait_s`` before each); the last error is then raised,
    and the run can be resumed later with ``resume``. ``stale_after_s`` overrides the sensor
    watchdog's stale limit (a lock-step simulated robot needs a lenient one). ``key`` is the
    key shared with the robot (:func:`pmrl.hardware.session.load_key`), None for none. A
    prompt that meets the end of standard input raises :class:`OperatorAbsent`.
    """
    if retries < 0:
        raise ValueError(f"retries = {retries!r}: expected >= 0")
    if resume is None and config is None:
        raise TypeError("config = None: give a pmrl.Config, or resume a run directory")
    if resume is not None:
        saved = Config.from_dict(_checkpoint.load(Path(resume))["config"])
        if config is not None and _resolved(config) != saved:
            raise ValueError(f"config differs from the one saved in {resume}: resume takes none")
        config = saved
    assert config is not None
    engine = TrialEngine(config=config.walker)
    table = dict(engine.config)

    def prepare(robot: NetworkRobot) -> None:
        if auto_reset:
            if not robot.reset_posture():
                raise RobotError("the robot refused RESET: prepare each trial by hand")
        else:
            robot.disarm()
            try:
                prompt(PROMPT)
            except EOFError:
                raise OperatorAbsent(
                    "standard input closed at the operator prompt: run from a terminal, or "
                    "reset by the robot's RESET with --auto-reset"
                ) from None
            robot.reset_posture()

    failures = 0
    run_dir = None if resume is None else Path(resume)
    while True:
        watchdog = SensorWatchdog() if stale_after_s is None else SensorWatchdog(
            stale_after_s=stale_after_s)
        robot = NetworkRobot(url, watchdog=watchdog, key=key)
        try:
            robot.connect()
            if run_dir is None:
                run_dir = Path(out_dir) / (run_name or _default_name(config))
                walker = _walker(robot, engine, table, prepare, run_dir)
                return train(config, out_dir=out_dir, run_name=run_dir.name,
                             progress=progress, walker=walker)
            walker = _walker(robot, engine, table, prepare, run_dir)
            return train(resume=run_dir, progress=progress, walker=walker)
        except LINK_ERRORS as error:
            if run_dir is None or not _checkpoint_exists(run_dir) or failures >= retries:
                raise
            failures += 1
            LOG.warning("trial aborted (%s: %s); reconnecting, try %d of %d",
                        type(error).__name__, error, failures, retries)
            time.sleep(retry_wait_s)
        finally:
            robot.disconnect()


def _walker(
    robot: NetworkRobot, engine: TrialEngine, table: dict[str, Any],
    prepare: Callable[[NetworkRobot], None], run_dir: Path,
) -> RobotWalker:
    hardware = HardwareWalker(robot, engine, prepare_trial=prepare)
    return RobotWalker(hardware, table, run_dir / TRIAL_LOG_DIR)


def _resolved(config: Config) -> Config:
    return dataclasses.replace(config, walker=resolve_walker_table(config.walker))


def _checkpoint_exists(run_dir: Path) -> bool:
    return (run_dir / _checkpoint.FILE_NAME).is_file()


def _default_name(config: Config) -> str:
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return f"robot-seed{config.trial.seed}-{stamp}"
