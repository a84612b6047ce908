"""Host-side safety: torque and joint-angle limits, the sensor watchdog and fall detection.

These run inside the driver (:class:`pmrl.hardware.NetworkRobot`) and the host loop, never in
user code, so they cannot be forgotten:

- torques are clipped to :attr:`RobotLimits.torque_limit_n_m` (and reported); a non-finite torque
  disarms;
- a joint angle outside its :class:`RobotLimits` range disarms;
- :class:`SensorWatchdog`: a stale link (no fresh frame for ``stale_after_s``), a gap in the
  robot's sensor timestamps longer than ``max_gap_s`` (missing frames) or a run of out-of-order
  frames disarms;
- :class:`FallDetector`: the hip below 0.38 m ends the trial with safe (zero) torques.

A violation raises :class:`SafetyTrip` after the robot was sent zero torques and DISARM; the
reason is logged on the ``pmrl.hardware`` logger.
"""

from __future__ import annotations

import dataclasses
import logging
import math

from pmrl.hardware.protocol import SensorFrame, seq_after

LOG = logging.getLogger("pmrl.hardware")
"""Where every trip, clip and watchdog event is logged."""

JOINT_NAMES = ("hip_L", "knee_L", "hip_R", "knee_R")
"""Joint order of every array of joint values."""

FALL_HEIGHT_M = 0.38
"""Body (hip) height below which the robot has fallen (paper §II-D)."""

SAFE_TORQUES = (0.0, 0.0, 0.0, 0.0)
"""What the host commands when it stops: no torque (the robot's motors go limp)."""

_Floats4 = tuple[float, float, float, float]


class SafetyTrip(RuntimeError):
    """The driver disarmed the robot; ``reason`` says why (also logged)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def _four(name: str, values: tuple[float, ...]) -> _Floats4:
    floats = tuple(float(v) for v in values)
    if len(floats) != 4 or not all(map(math.isfinite, floats)):
        raise ValueError(f"{name} = {values!r}: expected 4 finite values in joint order")
    return floats  # type: ignore[return-value]


@dataclasses.dataclass(frozen=True)
class RobotLimits:
    """Limits the driver enforces, per joint in ``[hip_L, knee_L, hip_R, knee_R]`` order.

    The defaults fit the simulated robot under the paper's PD gains: its walking torques stay
    below 3 N·m and its joint angles within about ±1 rad (hip) and [−0.1, 1.6] rad (knee), so
    the limits leave a margin and still stop a runaway or a broken encoder. Set your robot's.
    """

    torque_limit_n_m: _Floats4 = (8.0, 8.0, 8.0, 8.0)
    """Largest torque magnitude per joint, N·m; larger commands are clipped to it."""
    joint_angle_low_rad: _Floats4 = (-1.6, -0.4, -1.6, -0.4)
    """Lowest allowed joint angle, rad (hip extension, knee hyperextension negative)."""
    joint_angle_high_rad: _Floats4 = (1.6, 2.4, 1.6, 2.4)
    """Highest allowed joint angle, rad (flexion positive)."""

    def __post_init__(self) -> None:
        torque = _four("torque_limit_n_m", self.torque_limit_n_m)
        low = _four("joint_angle_low_rad", self.joint_angle_low_rad)
        high = _four("joint_angle_high_rad", self.joint_angle_high_rad)
        if any(t <= 0 for t in torque):
            raise ValueError(f"torque_limit_n_m = {torque}: expected limits > 0 N·m")
        if any(lo >= hi for lo, hi in zip(low, high, strict=True)):
            raise ValueError(
                f"joint_angle_low_rad = {low}, joint_angle_high_rad = {high}: expected low < high"
            )
        object.__setattr__(self, "torque_limit_n_m", torque)
        object.__setattr__(self, "joint_angle_low_rad", low)
        object.__setattr__(self, "joint_angle_high_rad", high)

    def clip(self, torques: _Floats4) -> tuple[_Floats4, bool]:
        """``(clipped torques, whether any was clipped)``; torques within limits come back
        unchanged, bit for bit."""
        clipped = tuple(
            max(-limit, min(limit, tau))
            for tau, limit in zip(torques, self.torque_limit_n_m, strict=True)
        )
        return clipped, clipped != tuple(torques)  # type: ignore[return-value]

    def joint_violation(self, angles: _Floats4) -> str | None:
        """A message naming the first joint outside its range, or None."""
        for name, angle, low, high in zip(
            JOINT_NAMES, angles, self.joint_angle_low_rad, self.joint_angle_high_rad, strict=True
        ):
            if not low <= angle <= high:
                return f"joint limit: {name} = {angle:.4f} rad outside [{low}, {high}] rad"
        return None


@dataclasses.dataclass
class SensorWatchdog:
    """Judges each received SENSOR frame: fresh, or out of order, or a sign of a broken link.

    ``stale_after_s``: longest wait for a fresh frame (host clock). ``max_gap_s``: largest jump
    of the robot's timestamp between two accepted frames (missing frames; at 1 kHz, 20 ms is 19
    lost in a row). ``max_out_of_order``: out-of-order or duplicate frames in a row tolerated
    (one is a reordered datagram; many mean the robot restarted its counter).
    """

    stale_after_s: float = 0.02
    max_gap_s: float = 0.02
    max_out_of_order: int = 5
    last_seq: int | None = dataclasses.field(default=None, init=False)
    last_timestamp_us: int = dataclasses.field(default=-1, init=False)
    out_of_order: int = dataclasses.field(default=0, init=False)
    """Frames discarded as out of order or duplicated, in total."""
    missing_frames_s: float = dataclasses.field(default=0.0, init=False)
    """Robot time covered by timestamp gaps above one tick, s, in total."""
    _out_of_order_run: int = dataclasses.field(default=0, init=False)

    def __post_init__(self) -> None:
        for name in ("stale_after_s", "max_gap_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: expected a duration > 0 s")
        if self.max_out_of_order < 0:
            raise ValueError(f"max_out_of_order = {self.max_out_of_order!r}: expected >= 0")

    def restart(self) -> None:
        """Forgets the stream (after ARM or a reconnect); counters are kept."""
        self.last_seq = None
        self.last_timestamp_us = -1
        self._out_of_order_run = 0

    def accept(self, frame: SensorFrame, period_s: float) -> bool:
        """True if ``frame`` is fresh (after every accepted one in serial-number order), False
        if it must be discarded; raises :class:`SafetyTrip` for too long a gap or too many out
        of order."""
        if self.last_seq is not None and not seq_after(frame.seq, self.last_seq):
            self.out_of_order += 1
            self._out_of_order_run += 1
            if self._out_of_order_run > self.max_out_of_order:
                raise SafetyTrip(
                    f"watchdog: {self._out_of_order_run} out-of-order sensor frames in a row "
                    f"(seq {frame.seq} after {self.last_seq}): did the robot restart?"
                )
            return False
        self._out_of_order_run = 0
        if self.last_timestamp_us >= 0:
            gap_s = (frame.timestamp_us - self.last_timestamp_us) * 1e-6
            if gap_s > period_s * 1.5:
                self.missing_frames_s += gap_s - period_s
            if gap_s > self.max_gap_s:
                raise SafetyTrip(
                    f"watchdog: sensor timestamps jumped {gap_s * 1e3:.1f} ms "
                    f"(limit {self.max_gap_s * 1e3:.1f} ms): frames missing"
                )
            if gap_s < 0:
                raise SafetyTrip(f"watchdog: robot clock went back {-gap_s * 1e3:.3f} ms")
        self.last_seq = frame.seq
        self.last_timestamp_us = frame.timestamp_us
        return True


@dataclasses.dataclass(frozen=True)
class FallDetector:
    """A fall: the hip below ``min_hip_height_m`` (boom height encoder), m."""

    min_hip_height_m: float = FALL_HEIGHT_M

    def fallen(self, frame: SensorFrame) -> bool:
        """Whether the robot in ``frame`` has fallen."""
        return frame.hip_position[1] < self.min_hip_height_m
