"""The hardware walker: the trainer's walker seam (``reset`` / ``run_option(u)`` →
:class:`pmrl.SectionResult`) over a :class:`~pmrl.hardware.robot.NetworkRobot`.

Each robot tick is read → :class:`pmrl.TrialEngine` → send: the robot's frame goes into the
engine, the torques it returns go back to the robot. The engine is the simulated walker's own
(``biped_sim::walker::TrialEngine``, which the Rapier plant of ``pmrl.Walker`` steps): it pays
the reward and discounts it, tests for a fall and the limits, runs the state machine's first
steps and its handover, tracks touchdowns and sections, computes the learner's state (d, ḋ)
and maps ``u`` onto the via-points. Against the lock-step simulated robot both walkers give the
same results by construction. This module only moves frames, measures the time between them and
stops the robot when a trial ends or fails.

Real time can skip robot ticks (a lost frame): each frame tells the engine how many 1 ms ticks
passed since the last one (from the robot's timestamps; each repeats the step's reward, so the
discount stays γ per tick) and the time that passed (the phase advance).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from pmrl._core import SectionResult, TrialEngine
from pmrl.hardware.protocol import SensorFrame
from pmrl.hardware.robot import NetworkRobot
from pmrl.hardware.safety import LOG
from pmrl.hardware.trial_log import TrialLog

US_PER_S = 1e6


class HardwareWalker:
    """``reset()`` → the first section, ``run_option(u)`` → the next one, on a robot.

    ``engine`` is the :class:`pmrl.TrialEngine` of the walker configuration to run (the same
    keys as ``pmrl.Walker``). ``prepare_trial`` is called before each trial to bring the robot
    to its initial posture (default: the robot's RESET, as ``--auto-reset``; an operator prompt
    on a real robot).
    """

    def __init__(
        self,
        robot: NetworkRobot,
        engine: TrialEngine,
        *,
        prepare_trial: Callable[[NetworkRobot], None] | None = None,
        on_tick: Callable[[SensorFrame, tuple[float, ...]], None] | None = None,
        trial_log: TrialLog | None = None,
    ) -> None:
        self.robot = robot
        self.engine = engine
        self.prepare_trial = prepare_trial if prepare_trial is not None else _auto_reset
        self.on_tick = on_tick
        """Sees every frame and the torques sent in answer."""
        self.trial_log = trial_log
        """Where each trial's raw frames go (``.log`` complete, ``.aborted`` cut short)."""
        self._tick_us = engine.timestep * US_PER_S
        self._previous_us = 0

    @property
    def done(self) -> bool:
        """Whether ``run_option`` needs a ``reset`` first."""
        return not self.engine.at_section

    @property
    def config(self) -> dict[str, Any]:
        """The engine's configuration, under ``pmrl.Walker``'s key names."""
        return self.engine.config

    @property
    def action_size(self) -> int:
        """Values of ``u``: 2 for "hip_knee", 1 for "knee"."""
        return self.engine.action_size

    def reset(self, seed: int = 0) -> SectionResult:
        """Prepares the robot, arms it and runs the trial's start (the initial step, or the state
        machine's steps) to the first section. ``seed`` is accepted for the walker seam; a
        robot's start has no drawn noise."""
        del seed
        if self.trial_log is not None:
            if self.trial_log.active:
                self.trial_log.abort("a new trial started before this one ended")
            self.trial_log.recover()
            self.trial_log.begin()
            self.robot.recorder = self.trial_log.record
        try:
            self.prepare_trial(self.robot)
            self.robot.arm()
            frame = self.robot.read()
            self._previous_us = frame.timestamp_us
            self._send(frame, self.engine.begin(*_reading(frame)).tolist())
            return self._run()
        except BaseException as error:
            self._stop(error)
            raise

    def run_option(self, u: Sequence[float], *, trace: bool = False) -> SectionResult:
        """Applies ``u`` (rad: (θ_hip, θ_knee) or (θ_knee,)) at the current section and runs to
        the next section, a fall or the trial's limit. A bad ``u`` raises ValueError and a call
        outside a section RuntimeError (the robot keeps its state). ``trace`` must be False: on
        a robot the record of a trial is its :class:`TrialLog`."""
        if trace:
            raise ValueError("trace = True: the hardware walker keeps a TrialLog, not traces")
        self.engine.act(u)
        try:
            return self._run()
        except BaseException as error:
            self._stop(error)
            raise

    def _run(self) -> SectionResult:
        """Read → engine → send until the engine has a result; stops the robot at the end of a
        trial."""
        while True:
            frame = self.robot.read()
            elapsed_us = frame.timestamp_us - self._previous_us
            torques = self.engine.tick(
                *_reading(frame), frame.applied_torques,
                ticks=max(1, round(elapsed_us / self._tick_us)), dt=elapsed_us / US_PER_S,
            )
            self._previous_us = frame.timestamp_us
            if torques is not None:
                self._send(frame, torques.tolist())
            result = self.engine.result
            if result is None:
                continue
            if result.done:
                if result.fell:
                    LOG.warning("fall: hip at %.3f m", frame.hip_position[1])
                self.robot.send_safe("trial over: " + ("fall" if result.fell else "limit reached"))
                if self.trial_log is not None and self.trial_log.active:
                    self.trial_log.end()
            return result

    def _send(self, frame: SensorFrame, torques: Sequence[float]) -> None:
        sent = self.robot.send(torques)
        if self.on_tick is not None:
            self.on_tick(frame, sent)

    def _stop(self, error: BaseException) -> None:
        """Any exception on the trial's path: zero torques and DISARM, the log aborted."""
        self.robot.send_safe(f"trial aborted by {type(error).__name__}: {error}")
        if self.trial_log is not None and self.trial_log.active:
            self.trial_log.abort(f"{type(error).__name__}: {error}")


def _reading(frame: SensorFrame) -> tuple[
    float, Sequence[float], Sequence[float], tuple[bool, bool], Sequence[float], Sequence[float]
]:
    """A frame as the engine's reading arguments (time s, angles, rates, contacts, hip)."""
    return (frame.timestamp_us / US_PER_S, frame.joint_angles, frame.joint_velocities,
            frame.foot_contact, frame.hip_position, frame.hip_velocity)


def _auto_reset(robot: NetworkRobot) -> None:
    if not robot.reset_posture():
        raise RuntimeError("the robot cannot reset itself: prepare each trial by hand")
