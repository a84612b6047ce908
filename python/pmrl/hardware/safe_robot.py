""":class:`SafeRobot`: the safety rules of :mod:`pmrl.hardware.safety` around any
:class:`~pmrl.hardware.robot.Robot`, so that a user's own robot class gets them without
copying code. The hardware walker, the host loop and robot-train wrap every robot they are
given (:func:`safe`)."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import NoReturn

from pmrl.hardware.description import RobotDescription
from pmrl.hardware.protocol import RobotStatus, SensorFrame
from pmrl.hardware.robot import Recorder, Robot, Torques
from pmrl.hardware.safety import LOG, RobotLimits, SafetyTrip, SensorWatchdog


class SafeRobot(Robot):
    """``robot`` under ``limits`` (None: its description's) and ``watchdog`` (None: the
    default 20 ms limits). Every rule is checked on the way through:

    - :meth:`send`: a non-finite torque trips; each torque is clipped to its limit (counted in
      :attr:`clipped_commands`, logged); after a trip, sending needs :meth:`arm` first;
    - :meth:`read` (waiting ``watchdog.stale_after_s`` unless told otherwise): no fresh frame
      in time, a jump of the robot's timestamps beyond ``watchdog.max_gap_s`` or a clock going
      back trips (disarmed, a broken stream harms nothing: the watchdog starts afresh); while
      armed, a joint outside its limits or a frame whose status says the robot is not armed
      trips.

    A trip stops the robot (zero torques, DISARM) if it is armed, records
    :attr:`trip_reason` and :attr:`tripped_at_s`, logs and raises :class:`SafetyTrip`.
    """

    def __init__(
        self,
        robot: Robot,
        limits: RobotLimits | None = None,
        *,
        watchdog: SensorWatchdog | None = None,
    ) -> None:
        if isinstance(robot, SafeRobot):
            raise TypeError("robot is already a SafeRobot: wrap the robot itself once")
        if not isinstance(robot, Robot):
            raise TypeError(f"robot = {robot!r}: expected a pmrl.hardware.Robot")
        self.robot = robot
        """The robot wrapped."""
        self.limits = limits if limits is not None else robot.description.limits
        self.watchdog = watchdog if watchdog is not None else SensorWatchdog()
        self.clipped_commands = 0
        """Torque commands with at least one torque clipped to its limit."""
        self.trip_reason: str | None = None
        """Why the wrapper last disarmed the robot, or None (cleared by :meth:`arm`)."""
        self.tripped_at_s: float | None = None
        """Host monotonic time of the last trip's detection, s."""

    @property
    def description(self) -> RobotDescription:
        return self.robot.description

    @property
    def is_connected(self) -> bool:
        return self.robot.is_connected

    @property
    def armed(self) -> bool:
        return self.robot.armed

    def connect(self) -> None:
        self.robot.connect()
        self.watchdog.restart()

    def disconnect(self) -> None:
        self.robot.disconnect()

    def read(self, timeout_s: float | None = None) -> SensorFrame:
        wait_s = self.watchdog.stale_after_s if timeout_s is None else timeout_s
        try:
            frame = self.robot.read(wait_s)
        except TimeoutError:
            self._trip(f"watchdog: no fresh sensor frame for {wait_s * 1e3:.1f} ms")
        period = self.description.control_period_s
        try:
            self.watchdog.accept(frame, period)
        except SafetyTrip as trip:
            if self.armed:
                self._trip(trip.reason)
            self.watchdog.restart()
            self.watchdog.accept(frame, period)
        if self.armed:
            violation = self.limits.joint_violation(frame.joint_angles)
            if violation is not None:
                self._trip(violation)
            # Every frame read after arm() was sampled after the robot armed (Robot.read).
            if not frame.status & RobotStatus.ARMED:
                self._trip(f"robot reports itself disarmed (status {frame.status!r})")
        return frame

    def send(self, torques: Sequence[float]) -> Torques:
        if self.trip_reason is not None and not self.armed:
            raise SafetyTrip(f"robot disarmed by the driver ({self.trip_reason}); arm() first")
        values = tuple(float(t) for t in torques)
        if len(values) != 4:
            raise ValueError(f"torques = {torques!r}: expected 4 values in joint order")
        if not all(map(math.isfinite, values)):
            self._trip(f"non-finite torque command {values}")
        clipped, was_clipped = self.limits.clip(values)  # type: ignore[arg-type]
        if was_clipped:
            self.clipped_commands += 1
            LOG.warning("torque %s clipped to %s (limits %s N·m)", values, clipped,
                        self.limits.torque_limit_n_m)
        return self.robot.send(clipped)

    def arm(self) -> None:
        self.robot.arm()
        self.trip_reason = None
        self.watchdog.restart()

    def disarm(self) -> bool:
        return self.robot.disarm()

    def estop(self) -> bool:
        return self.robot.estop()

    def reset_posture(self) -> bool:
        reset = self.robot.reset_posture()
        self.watchdog.restart()
        return reset

    def stop(self, reason: str) -> None:
        self.robot.stop(reason)

    @property
    def last_command_seq(self) -> int | None:
        return self.robot.last_command_seq

    @property
    def frames_rejected(self) -> int:
        return self.robot.frames_rejected

    @property
    def frames_out_of_order(self) -> int:
        return self.robot.frames_out_of_order

    def attach_recorder(self, recorder: Recorder | None) -> bool:
        return self.robot.attach_recorder(recorder)

    def _trip(self, reason: str) -> NoReturn:
        self.trip_reason = reason
        self.tripped_at_s = time.monotonic()
        LOG.error("safety trip: %s", reason)
        if self.armed:
            self.stop(reason)
        raise SafetyTrip(reason)


def safe(robot: Robot) -> SafeRobot:
    """``robot`` itself if it is a :class:`SafeRobot`, else ``robot`` wrapped in one with its
    description's limits: what every consumer drives."""
    return robot if isinstance(robot, SafeRobot) else SafeRobot(robot)
