"""A user's own :class:`~pmrl.hardware.robot.Robot`, worked through (``docs/hardware.md``): the
Rapier biped (:class:`pmrl.BipedSim`) in this process, driven as a vendor SDK drives a board,
with one call to read the sensors and one to write the torques.

It implements only the abstract members of :class:`Robot` and keeps to their contract; the
safety rules come from wrapping it in :class:`~pmrl.hardware.safe_robot.SafeRobot` (which the
hardware walker and the host loop do themselves). Its clock is lock-step, as ``pmrl sim-robot
--lockstep``: each :meth:`PlantRobot.read` after the first of a posture is one 1 ms tick, the
plant stepped with the newest torques sent (zero while disarmed, and while *held* after
:meth:`~PlantRobot.reset_posture` until :meth:`~PlantRobot.arm`, as the operator holds the
robot). So a trial through it gives the simulated walker's results bit for bit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

from pmrl._core import BipedSim
from pmrl.hardware.description import RobotDescription
from pmrl.hardware.protocol import NO_COMMAND, RobotStatus, SensorFrame
from pmrl.hardware.robot import Robot, RobotError, Torques

_ZERO: Torques = (0.0, 0.0, 0.0, 0.0)


class PlantRobot(Robot):
    """The biped of ``plant_params`` (overrides of :attr:`pmrl.BipedSim.params`), put at
    ``initial_state`` ``(q, qd)`` (None: standing) by :meth:`reset_posture` and on connect."""

    def __init__(
        self,
        plant_params: dict[str, float] | None = None,
        initial_state: tuple[Sequence[float], Sequence[float]] | None = None,
    ) -> None:
        self._plant_params = dict(plant_params or {})
        self._initial_state = initial_state
        self._description = RobotDescription.simulated(self._plant_params)
        self._plant: BipedSim | None = None
        self._armed = False
        self._held = True
        self._ticks = 0
        self._seq = 0
        self._command: Torques = _ZERO
        self._command_seq: int | None = None
        self._applied: Torques = _ZERO
        self._applied_seq = NO_COMMAND
        self._returned = False

    @property
    def description(self) -> RobotDescription:
        return self._description

    @property
    def is_connected(self) -> bool:
        return self._plant is not None

    @property
    def armed(self) -> bool:
        return self._armed

    @property
    def last_command_seq(self) -> int | None:
        return self._command_seq

    def connect(self) -> None:
        if self._plant is None:
            self._plant = BipedSim(self._plant_params or None)
            self._place()

    def disconnect(self) -> None:
        self._armed = False
        self._plant = None

    def read(self, timeout_s: float | None = None) -> SensorFrame:
        plant = self._require_plant()
        if self._returned:
            self._tick(plant)
        self._returned = True
        q, qd = plant.state()
        angles, rates = q.tolist(), qd.tolist()
        self._seq += 1
        return SensorFrame(
            seq=self._seq,
            timestamp_us=self._ticks * 1000,
            joint_angles=tuple(angles[2:6]),  # type: ignore[arg-type]
            joint_velocities=tuple(rates[2:6]),  # type: ignore[arg-type]
            foot_contact=plant.foot_contacts(),
            hip_position=(angles[0], angles[1]),
            hip_velocity=(rates[0], rates[1]),
            applied_torques=self._applied,
            command_seq=self._applied_seq,
            status=RobotStatus.ARMED if self._armed else RobotStatus.NONE,
            received_s=time.monotonic(),
        )

    def send(self, torques: Sequence[float]) -> Torques:
        self._require_plant()
        values = tuple(float(t) for t in torques)
        if len(values) != 4 or not all(map(math.isfinite, values)):
            raise ValueError(f"torques = {torques!r}: expected 4 finite values in joint order")
        self._command = values  # type: ignore[assignment]
        self._command_seq = (self._command_seq or 0) + 1
        return self._command

    def arm(self) -> None:
        self._require_plant()
        self._armed = True
        self._held = False
        self._command = _ZERO
        # Frames after arm() are sampled after it: the current state is returned once more.
        self._returned = False

    def disarm(self) -> bool:
        self._armed = False
        self._command = _ZERO
        return self.is_connected

    def estop(self) -> bool:
        return self.disarm()

    def reset_posture(self) -> bool:
        self.disarm()
        self._place()
        return self.is_connected

    def _place(self) -> None:
        plant = self._require_plant()
        plant.reset()
        if self._initial_state is not None:
            plant.set_state(*self._initial_state)
        self._ticks = 0
        self._held = True
        self._applied, self._applied_seq = _ZERO, NO_COMMAND
        self._returned = False

    def _tick(self, plant: BipedSim) -> None:
        """One 1 ms tick: the newest command while armed, else zero torques."""
        self._applied = self._command if self._armed else _ZERO
        self._applied_seq = self._command_seq if self._armed and self._command_seq else NO_COMMAND
        if not self._held:
            plant.step(self._applied)
            self._ticks += 1

    def _require_plant(self) -> BipedSim:
        if self._plant is None:
            raise RobotError("the plant robot is not connected: call connect() first")
        return self._plant
