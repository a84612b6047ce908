"""The hardware walker: the trainer's walker seam (``reset`` / ``run_option(u)`` →
:class:`SectionResult`) over a :class:`~pmrl.hardware.robot.NetworkRobot`.

It runs the same Rust :class:`pmrl.WalkingController` per robot tick as the simulated walker
(``biped_sim::walker::Walker``) and in the same order — the robot steps the pending torques;
the new frame is checked for a fall (reward plus the fall penalty, trial over); the controller
ticks; a touchdown is counted; a section pays its reward and ends the option — so that against
the lock-step simulated robot both produce the same results. The learner's state
``x = (d, ḋ)`` comes from the boom's hip encoders and the forward kinematics of the stance leg
(:func:`stance_state`).

With ``state_machine_steps`` > 0 (the paper's §IV robot protocol) a
:class:`pmrl.StateMachineController` walks the first steps from the robot's standing posture,
exactly as in the simulated walker: it ticks on each frame (its clock is the robot tick count ×
1 ms, as the plant's), and at its ``state_machine_steps``-th touchdown the walking controller takes
over, reset to φ_reset of the new stance leg, and ticks on that same frame.

Real time can skip robot ticks (a lost frame): the phase then advances by the robot's elapsed
time, ``ticks`` counts robot ticks (from its timestamps), and a skipped tick repeats the step
reward of the frame that follows it, so the discount stays γ per 1 ms tick.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pmrl._core import StateMachineController
from pmrl.hardware.protocol import SensorFrame
from pmrl.hardware.robot import CONTROL_PERIOD_S, NetworkRobot
from pmrl.hardware.safety import FALL_HEIGHT_M, LOG
from pmrl.hardware.trial_log import TrialLog

REWARDS = ("survival", "velocity_cost")
ACTIONS = {"hip_knee": 2, "knee": 1}


@dataclasses.dataclass(frozen=True, eq=False)
class SectionResult:
    """One option's outcome, field for field as :class:`pmrl.SectionResult` of the simulated
    walker: ``x`` = (d m, ḋ m/s) at the end, shape (2,); ``section`` 0 (φ = π/2), 1 (φ = 3π/2)
    or None (a fall or a limit first); ``discounted_reward`` Σ γ^(k−t−1) r(k); ``discount``
    γ^(ticks); ``reward`` Σ r(k); ``ticks`` robot ticks in the option; ``fell``;
    ``timed_out``; ``time`` robot time since the trial started (robot ticks × 1 ms, as the
    plant counts it), s; ``steps`` touchdowns since reset; ``hip_position`` (x, y) at the end,
    m; ``trace`` always None (see :class:`TrialLog`)."""

    x: NDArray[np.float64]
    section: int | None
    discounted_reward: float
    discount: float
    reward: float
    ticks: int
    fell: bool
    timed_out: bool
    time: float
    steps: int
    hip_position: tuple[float, float]
    trace: None = None

    @property
    def done(self) -> bool:
        """Whether the trial is over (a fall or a limit)."""
        return self.fell or self.timed_out


def _down_along(angle: float) -> tuple[float, float]:
    return math.sin(angle), -math.cos(angle)


def stance_state(
    frame: SensorFrame, stance: str, thigh_length_m: float, shin_length_m: float
) -> tuple[float, float]:
    """``(d, ḋ)`` for the ``stance`` leg ("left"/"right"): hip x minus the stance foot's
    contact-point x, m, and its rate, m/s, from the boom encoders and the leg's joint angles.

    The thigh hangs at the hip angle from straight down, the shin at hip − knee (the trunk is
    held upright by the boom); the round foot's contact point moves with its centre, at
    ``shin_length_m`` from the knee. The arithmetic is that of the plant's kinematics, so on the
    simulated robot this equals ``BipedSim.stance_state`` bit for bit.
    """
    hip = 0 if stance == "left" else 2
    hip_angle, knee_angle = frame.joint_angles[hip], frame.joint_angles[hip + 1]
    hip_rate, knee_rate = frame.joint_velocities[hip], frame.joint_velocities[hip + 1]
    x, vx = frame.hip_position[0], frame.hip_velocity[0]
    thigh_ux, thigh_uy = _down_along(hip_angle)
    shin_angle = hip_angle - knee_angle
    shin_rate = hip_rate - knee_rate
    shin_ux, shin_uy = _down_along(shin_angle)
    knee_x = x + thigh_length_m * thigh_ux
    knee_vx = vx - thigh_length_m * hip_rate * thigh_uy
    foot_x = knee_x + shin_length_m * shin_ux
    foot_vx = knee_vx - shin_length_m * shin_rate * shin_uy
    return x - foot_x, vx - foot_vx


class _Return:
    """Σ γ^i r_i, γ^n and Σ r_i of one option, accumulated as the simulated walker does."""

    def __init__(self, gamma: float) -> None:
        self.gamma = gamma
        self.discounted = 0.0
        self.discount = 1.0
        self.undiscounted = 0.0

    def push(self, reward: float) -> None:
        self.discounted += self.discount * reward
        self.undiscounted += reward
        self.discount *= self.gamma


@dataclasses.dataclass(frozen=True)
class TrialSettings:
    """The trial around the controller, with the simulated walker's keys and meanings."""

    discount_per_step: float = 0.9995
    reward: str = "survival"
    survival_reward: float = 0.1
    fall_penalty: float = -1.0
    torque_cost_weight: float = 0.1
    velocity_weight: float = 1.0
    fall_height_m: float = FALL_HEIGHT_M
    time_limit_s: float = 15.0
    step_limit: int = 0
    action: str = "hip_knee"
    thigh_length_m: float = 0.2
    shin_length_m: tuple[float, float] = (0.2, 0.2)
    """(left, right) knee-to-foot-centre lengths, m (a boom asymmetry makes them differ)."""
    state_machine_steps: int = 0
    """Touchdowns walked by the state machine before the pattern takes over (§IV: 6)."""
    state_machine: Mapping[str, float] = dataclasses.field(default_factory=dict)
    """Overrides of :meth:`pmrl.StateMachineController.default_params` (the walker's
    ``state_machine.*`` keys without the prefix)."""

    def __post_init__(self) -> None:
        if self.reward not in REWARDS:
            raise ValueError(f"reward = {self.reward!r}: expected one of {list(REWARDS)}")
        if self.action not in ACTIONS:
            raise ValueError(f"action = {self.action!r}: expected one of {list(ACTIONS)}")
        if not 0.0 < self.discount_per_step <= 1.0:
            raise ValueError(f"discount_per_step = {self.discount_per_step!r}: expected (0, 1]")
        if self.state_machine_steps < 0:
            raise ValueError(
                f"state_machine_steps = {self.state_machine_steps!r}: expected a count >= 0"
            )
        try:
            StateMachineController(dict(self.state_machine))
        except ValueError as error:
            raise ValueError(f"state_machine = {dict(self.state_machine)!r}: {error}") from None
        if not (self.time_limit_s > 0 and self.step_limit >= 0):
            raise ValueError(
                f"time_limit_s = {self.time_limit_s!r}, step_limit = {self.step_limit!r}: "
                "expected a positive time limit and a step limit >= 0"
            )

    def step_reward(self, torques: Sequence[float], forward_velocity_m_s: float) -> float:
        """Reward of one tick: eq. 12 for "velocity_cost", 0 for "survival"."""
        if self.reward == "survival":
            return 0.0
        effort = 0.0
        for tau in torques:
            effort += tau * tau
        return (
            -self.torque_cost_weight * effort + self.velocity_weight * forward_velocity_m_s
        ) * CONTROL_PERIOD_S


class HardwareWalker:
    """``reset()`` → the first section, ``run_option(u)`` → the next one, on a robot.

    ``controller`` is a :class:`pmrl.WalkingController` configured like the simulated walker's;
    ``start_phase`` and ``start_stance`` are where it starts after reset. ``prepare_trial`` is
    called before each trial to bring the robot to its initial posture (default: the robot's
    RESET, as ``--auto-reset``; an operator prompt on a real robot).
    """

    def __init__(
        self,
        robot: NetworkRobot,
        controller: Any,
        settings: TrialSettings | None = None,
        *,
        start_phase: float | None = None,
        start_stance: str = "left",
        prepare_trial: Callable[[NetworkRobot], None] | None = None,
        on_tick: Callable[[SensorFrame, tuple[float, ...]], None] | None = None,
        trial_log: TrialLog | None = None,
    ) -> None:
        self.robot = robot
        self.controller = controller
        self.settings = settings if settings is not None else TrialSettings()
        self.start_phase = start_phase
        self.start_stance = start_stance
        self.prepare_trial = prepare_trial if prepare_trial is not None else _auto_reset
        self.on_tick = on_tick
        """Sees every frame and the torques sent in answer."""
        self.trial_log = trial_log
        """Where each trial's raw frames go (``.log`` complete, ``.aborted`` cut short)."""
        self._time_ticks = round(self.settings.time_limit_s / CONTROL_PERIOD_S)
        self._ticks = 0
        self._touchdowns = 0
        self._previous_us = 0
        self._frame: SensorFrame | None = None
        self._at_section = False

    @property
    def done(self) -> bool:
        """Whether ``run_option`` needs a ``reset`` first."""
        return not self._at_section

    @property
    def config(self) -> dict[str, Any]:
        """The trial settings as a plain dict, under the simulated walker's key names."""
        return dataclasses.asdict(self.settings)

    @property
    def action_size(self) -> int:
        """Values of ``u``: 2 for "hip_knee", 1 for "knee"."""
        return ACTIONS[self.settings.action]

    def reset(self, seed: int = 0) -> SectionResult:
        """Prepares the robot, arms it and runs the pattern (no action) to the first section.
        ``seed`` is accepted for the walker seam; a robot's start has no drawn noise."""
        del seed
        self._at_section = False
        if self.trial_log is not None:
            if self.trial_log.active:
                self.trial_log.abort("a new trial started before this one ended")
            self.trial_log.recover()
            self.trial_log.begin()
            self.robot.recorder = self.trial_log.record
        try:
            return self._start_trial()
        except BaseException as error:
            self._stop(error)
            raise

    def _start_trial(self) -> SectionResult:
        self.prepare_trial(self.robot)
        self.controller.reset(self.start_phase, self.start_stance)
        self.robot.arm()
        self._ticks = 0
        self._touchdowns = 0
        frame = self.robot.read()
        self._previous_us = frame.timestamp_us
        ret = _Return(self.settings.discount_per_step)
        if self.settings.state_machine_steps == 0:
            self._tick_controller(frame, 0.0)
        else:
            over = self._run_state_machine(frame, ret)
            if over is not None:
                return over
        return self._run(ret, 0.0)

    def _run_state_machine(self, frame: SensorFrame, ret: _Return) -> SectionResult | None:
        """The state machine's first steps, in the order of the simulated walker: tick on the
        frame; at the last of its touchdowns hand over to the walking controller (reset to
        φ_reset of the new stance leg, ticked on the same frame) and return None; otherwise
        send, read the next frame, pay its reward and stop at a fall or the time limit (the
        result)."""
        settings = self.settings
        machine = StateMachineController(dict(settings.state_machine), stance="left",
                                         time=self._ticks * CONTROL_PERIOD_S)
        while True:
            torques, touchdown = machine.tick(
                self._ticks * CONTROL_PERIOD_S, frame.joint_angles,
                frame.joint_velocities, frame.foot_contact, frame.hip_position,
                frame.hip_velocity,
            )
            if touchdown:
                self._touchdowns += 1
                if self._touchdowns == settings.state_machine_steps:
                    offset = math.pi if machine.stance == "right" else 0.0
                    self.controller.reset(self.controller.reset_phase + offset,
                                          machine.stance)
                    self._tick_controller(frame, 0.0)
                    return None
            self._send(frame, torques)
            frame = self.robot.read()
            reward = self._advance(frame, ret)
            if reward is None:
                return self._finish(frame, ret, 0, None, fell=True, timed_out=False)
            self._previous_us = frame.timestamp_us
            ret.push(reward)
            if self._ticks >= self._time_ticks:
                return self._finish(frame, ret, 0, None, fell=False, timed_out=True)

    def run_option(self, u: Sequence[float], *, trace: bool = False) -> SectionResult:
        """Applies ``u`` (rad: (θ_hip, θ_knee) or (θ_knee,)) at the current section and runs to
        the next section, a fall or the trial's limit. ``trace`` must be False: on a robot the
        record of a trial is its :class:`TrialLog`."""
        if trace:
            raise ValueError("trace = True: the hardware walker keeps a TrialLog, not traces")
        values = [float(v) for v in u]
        if len(values) != self.action_size or not all(map(math.isfinite, values)):
            raise ValueError(
                f"u = {list(u)!r}: expected {self.action_size} finite offset(s) in rad for "
                f"action {self.settings.action!r}"
            )
        if not self._at_section:
            raise RuntimeError("the trial is over (or never started): call reset() first")
        hip, knee = (values[0], values[1]) if len(values) == 2 else (0.0, values[0])
        self.controller.set_action(hip, knee)
        self._at_section = False
        try:
            return self._run(_Return(self.settings.discount_per_step), self._section_reward())
        except BaseException as error:
            self._stop(error)
            raise

    def _section_reward(self) -> float:
        return self.settings.survival_reward if self.settings.reward == "survival" else 0.0

    def _tick_controller(self, frame: SensorFrame, dt: float) -> None:
        torques = self.controller.tick(
            frame.timestamp_us / 1e6, frame.joint_angles, frame.joint_velocities,
            frame.foot_contact, frame.hip_position, frame.hip_velocity, dt,
        )
        self._send(frame, torques)

    def _send(self, frame: SensorFrame, torques: Sequence[float]) -> None:
        sent = self.robot.send(torques)
        if self.on_tick is not None:
            self.on_tick(frame, sent)

    def _advance(self, frame: SensorFrame, ret: _Return) -> float | None:
        """Counts the robot ticks up to ``frame`` and returns its step reward, pushed once
        into ``ret`` for each tick skipped before it. If ``frame`` shows a fall, its reward
        plus the fall penalty is pushed too and None returned: the trial is over."""
        settings = self.settings
        elapsed = max(1, round((frame.timestamp_us - self._previous_us) / 1000))
        self._ticks += elapsed
        reward = settings.step_reward(frame.applied_torques, frame.hip_velocity[0])
        for _ in range(elapsed - 1):
            ret.push(reward)
        if frame.hip_position[1] < settings.fall_height_m:
            ret.push(reward + settings.fall_penalty)
            LOG.warning("fall: hip at %.3f m", frame.hip_position[1])
            return None
        return reward

    def _run(self, ret: _Return, section_reward: float) -> SectionResult:
        settings = self.settings
        start = self._ticks
        while True:
            frame = self.robot.read()
            reward = self._advance(frame, ret)
            if reward is None:
                return self._finish(frame, ret, start, None, fell=True, timed_out=False)
            stance = self.controller.stance
            self._tick_controller(frame, (frame.timestamp_us - self._previous_us) / 1e6)
            self._previous_us = frame.timestamp_us
            if self.controller.stance != stance:
                self._touchdowns += 1
            section = self.controller.section_crossed
            if section is not None:
                reward += section_reward
            ret.push(reward)
            timed_out = self._ticks >= self._time_ticks or (
                settings.step_limit > 0 and self._touchdowns >= settings.step_limit
            )
            if section is not None or timed_out:
                return self._finish(frame, ret, start, section, fell=False,
                                    timed_out=timed_out)

    def _stop(self, error: BaseException) -> None:
        """Any exception on the trial's path: zero torques and DISARM, the log aborted."""
        self.robot.send_safe(f"trial aborted by {type(error).__name__}: {error}")
        if self.trial_log is not None and self.trial_log.active:
            self.trial_log.abort(f"{type(error).__name__}: {error}")

    def _finish(
        self, frame: SensorFrame, ret: _Return, start: int, section: int | None, *, fell: bool,
        timed_out: bool,
    ) -> SectionResult:
        stance = self.controller.stance
        shin = self.settings.shin_length_m[0 if stance == "left" else 1]
        x = stance_state(frame, stance, self.settings.thigh_length_m, shin)
        self._at_section = not (fell or timed_out)
        if not self._at_section:
            self.robot.send_safe("trial over: " + ("fall" if fell else "limit reached"))
            if self.trial_log is not None and self.trial_log.active:
                self.trial_log.end()
        state = np.array(x)
        state.flags.writeable = False
        return SectionResult(
            x=state, section=section, discounted_reward=ret.discounted, discount=ret.discount,
            reward=ret.undiscounted, ticks=self._ticks - start, fell=fell, timed_out=timed_out,
            time=self._ticks * CONTROL_PERIOD_S, steps=self._touchdowns,
            hip_position=frame.hip_position,
        )


def _auto_reset(robot: NetworkRobot) -> None:
    if not robot.reset_posture():
        raise RuntimeError("the robot cannot reset itself: prepare each trial by hand")
