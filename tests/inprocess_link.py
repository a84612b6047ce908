"""An in-process link between a :class:`NetworkRobot` and a lock-step :class:`SimRobot`, with a
deterministic delay: the robot's ACKs reach the host at once, its SENSOR frames are in flight
and land one per wait of the host (a ``recv`` with a timeout > 0), and those still in flight
when the robot receives a RESET land right behind the RESET's ACK. ACKs thus overtake SENSOR
frames, as they do on a board that answers commands at once while its sensor frames wait in a
transmit queue, or on a busy network path; this is the order of issue 15's trial log (RESET,
the RESET ACK, old SENSOR frames, ARM)."""

from __future__ import annotations

import collections
import time

from pmrl.hardware.protocol import MessageType
from pmrl.hardware.sim_robot import SimRobot, SimRobotConfig
from pmrl.hardware.transport import Transport

_TYPE_BYTE = 3
"""Offset of the message type byte in every frame version."""


class _RobotEnd(Transport):
    def __init__(self, link: InProcessLink) -> None:
        self._link = link

    def send(self, frame: bytes, *args: object) -> None:
        self._link.from_robot(frame)

    def recv(self, timeout_s: float) -> bytes | None:
        return None

    def close(self) -> None:
        pass


class InProcessLink(Transport):
    """The host's end; every frame the host sends is handled by the robot at once.
    ``delay_sensor_frames`` False delivers everything in order, at once."""

    def __init__(self, config: SimRobotConfig, *, delay_sensor_frames: bool = True) -> None:
        self.delay_sensor_frames = delay_sensor_frames
        self.arrived: collections.deque[bytes] = collections.deque()
        self.in_flight: collections.deque[bytes] = collections.deque()
        self._before_reset: list[bytes] = []
        self.robot = SimRobot(_RobotEnd(self), config)

    def from_robot(self, frame: bytes) -> None:
        if self.delay_sensor_frames and frame[_TYPE_BYTE] == MessageType.SENSOR:
            self.in_flight.append(frame)
            return
        self.arrived.append(frame)
        if frame[_TYPE_BYTE] == MessageType.ACK:
            self.arrived.extend(self._before_reset)
            self._before_reset.clear()

    def send(self, frame: bytes, *args: object) -> None:
        if self.delay_sensor_frames and frame[_TYPE_BYTE] == MessageType.RESET:
            self._before_reset.extend(self.in_flight)
            self.in_flight.clear()
        self.robot.handle(frame, time.monotonic())

    def recv(self, timeout_s: float) -> bytes | None:
        if self.arrived:
            return self.arrived.popleft()
        if timeout_s > 0 and self.in_flight:
            return self.in_flight.popleft()
        return None

    def close(self) -> None:
        pass
