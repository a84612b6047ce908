"""The robot interface (LeRobot-style) and :class:`NetworkRobot`, its implementation over the
wire protocol.

A :class:`Robot` is connected, armed, read and commanded::

    with NetworkRobot("udp://192.0.2.10:9000") as robot:   # connect() ... disconnect()
        robot.arm()
        frame = robot.read()                               # a SensorFrame, timestamped
        sent = robot.send([0.1, 0.0, -0.1, 0.0])           # the torques after clipping
        robot.disarm()

Its :attr:`Robot.features` (joint names, units, limits) are readable while disconnected. Every
safety rule of :mod:`pmrl.hardware.safety` is enforced inside :meth:`NetworkRobot.read` and
:meth:`NetworkRobot.send`: a violation sends zero torques and DISARM, logs the reason and raises
:class:`~pmrl.hardware.safety.SafetyTrip`.
"""

from __future__ import annotations

import abc
import dataclasses
import logging
import math
import time
from collections.abc import Callable, Sequence

from pmrl._core import Walker
from pmrl.hardware.protocol import (
    NO_COMMAND,
    NO_SESSION,
    Ack,
    AckResult,
    ControlCommand,
    FrameDecoder,
    Message,
    MessageType,
    RobotStatus,
    SensorFrame,
    TorqueCommand,
    TorqueFlags,
    encode,
    seq_after,
)
from pmrl.hardware.safety import (
    JOINT_NAMES,
    LOG,
    SAFE_TORQUES,
    RobotLimits,
    SafetyTrip,
    SensorWatchdog,
)
from pmrl.hardware.session import HostSession, random_seq
from pmrl.hardware.transport import Transport, open_transport

CONTROL_PERIOD_S: float = Walker.default_config()["plant.timestep_s"]
"""The robot's control tick (1 kHz): one SENSOR frame per tick; the walker's ``plant.timestep_s``
default, the one setting the trial engine also ticks at."""


@dataclasses.dataclass(frozen=True)
class JointFeature:
    """One actuated joint: name, units, limits."""

    name: str
    angle_range_rad: tuple[float, float]
    torque_limit_n_m: float
    angle_unit: str = "rad"
    velocity_unit: str = "rad/s"
    torque_unit: str = "N·m"


@dataclasses.dataclass(frozen=True)
class RobotFeatures:
    """What a robot measures and accepts, with units: readable without a connection."""

    joints: tuple[JointFeature, ...]
    sensors: dict[str, str]
    """Sensor name → unit, as in :class:`~pmrl.hardware.protocol.SensorFrame`."""
    control_period_s: float = CONTROL_PERIOD_S


def features_for(limits: RobotLimits) -> RobotFeatures:
    """The features of the boom-mounted five-link biped under ``limits``."""
    joints = tuple(
        JointFeature(name, (low, high), torque)
        for name, low, high, torque in zip(
            JOINT_NAMES,
            limits.joint_angle_low_rad,
            limits.joint_angle_high_rad,
            limits.torque_limit_n_m,
            strict=True,
        )
    )
    sensors = {
        "joint_angles": "rad",
        "joint_velocities": "rad/s",
        "foot_contact": "bool (left, right)",
        "hip_position": "m (x forward, y height)",
        "hip_velocity": "m/s",
        "applied_torques": "N·m",
        "timestamp_us": "µs",
    }
    return RobotFeatures(joints, sensors)


class RobotError(RuntimeError):
    """The robot refused or did not answer a command."""


class Robot(abc.ABC):
    """A robot the host loop can drive: connect, arm, read, send, disarm, disconnect."""

    @property
    @abc.abstractmethod
    def features(self) -> RobotFeatures:
        """Joint names, units and limits; available while disconnected."""

    @property
    @abc.abstractmethod
    def is_connected(self) -> bool:
        """Whether :meth:`connect` succeeded and :meth:`disconnect` was not called since."""

    @abc.abstractmethod
    def connect(self) -> None:
        """Opens the link and checks that the robot answers; ConnectionError if not."""

    @abc.abstractmethod
    def disconnect(self) -> None:
        """Zero torques, disarm and close the link; never raises for a dead link."""

    @abc.abstractmethod
    def read(self, timeout_s: float | None = None) -> SensorFrame:
        """The next fresh sensor frame (newer than the last one returned)."""

    @abc.abstractmethod
    def send(self, torques: Sequence[float]) -> tuple[float, float, float, float]:
        """Commands joint torques (N·m, joint order); returns the torques sent after clipping."""

    @abc.abstractmethod
    def arm(self) -> None:
        """Enables the motors (clears a latched robot watchdog trip)."""

    @abc.abstractmethod
    def disarm(self) -> bool:
        """Zero torques and disable the motors; True if the robot acknowledged."""

    @abc.abstractmethod
    def estop(self) -> bool:
        """Emergency stop (latched on the robot); True if acknowledged."""

    @abc.abstractmethod
    def reset_posture(self) -> bool:
        """Brings the robot to its initial posture, disarmed; False if it cannot."""

    def __enter__(self) -> Robot:
        self.connect()
        return self

    def __exit__(self, *exc: object) -> None:
        self.disconnect()


class NetworkRobot(Robot):
    """A robot behind the wire protocol at ``url`` (``udp://HOST:PORT`` or ``serial://...``), or
    over an already open :class:`~pmrl.hardware.transport.Transport` (used for one connection:
    :meth:`disconnect` closes it).

    ``limits`` are enforced on every read and send; ``watchdog`` judges the sensor stream;
    ``command_timeout_s`` and ``retries`` bound the wait for each ACK (UDP may lose frames).
    ``read`` waits at most ``watchdog.stale_after_s`` unless given a longer ``timeout_s``.
    ``key`` is the key shared with the robot (see :func:`pmrl.hardware.session.load_key`), or
    None for frames without a tag.

    :meth:`connect` opens a session (:mod:`pmrl.hardware.session`): from then on the driver acts
    only on frames of that session, new in it, and — SENSOR frames — sampled after the robot
    applied the driver's last acknowledged command (RESET, ARM, ...); every other frame is
    dropped and counted in :attr:`decoder`'s ``rejected``.
    """

    def __init__(
        self,
        url: str | Transport,
        *,
        limits: RobotLimits | None = None,
        watchdog: SensorWatchdog | None = None,
        command_timeout_s: float = 0.05,
        retries: int = 10,
        key: bytes | None = None,
    ) -> None:
        if not (math.isfinite(command_timeout_s) and command_timeout_s > 0):
            raise ValueError(f"command_timeout_s = {command_timeout_s!r}: expected > 0 s")
        if retries < 1:
            raise ValueError(f"retries = {retries!r}: expected >= 1")
        self.url = url if isinstance(url, str) else f"<{type(url).__name__}>"
        self._given_transport = None if isinstance(url, str) else url
        self.limits = limits if limits is not None else RobotLimits()
        self.watchdog = watchdog if watchdog is not None else SensorWatchdog()
        self.command_timeout_s = command_timeout_s
        self.retries = retries
        self.decoder = FrameDecoder(key)
        """Counts every frame rejected on receipt or dropped by the session layer."""
        self.clipped_commands = 0
        """Torque commands with at least one torque clipped to its limit."""
        self.trip_reason: str | None = None
        """Why the driver last disarmed the robot, or None."""
        self.tripped_at_s: float | None = None
        """Host monotonic time of the last trip's detection, s."""
        self._transport: Transport | None = None
        self._armed = False
        self._session = HostSession(self.decoder)
        self._seq = random_seq()
        self._awaited_seq: int | None = None
        self._clock_origin_ns = time.monotonic_ns()
        self._latest: SensorFrame | None = None
        self._returned_seq: int | None = None
        self._acks: dict[int, Ack] = {}
        self.recorder: Callable[[bytes, bytes], None] | None = None
        """Called with (b"R", bytes) for every frame received and (b"H", bytes) for every
        frame sent, before decoding (a :class:`~pmrl.hardware.trial_log.TrialLog`'s record)."""
        self.last_command: TorqueCommand | None = None
        """The last TORQUE frame sent (its seq is echoed in ``SensorFrame.command_seq``)."""
        self.last_command_sent_s = 0.0
        """Host monotonic time at which :attr:`last_command` was sent, s."""

    @property
    def features(self) -> RobotFeatures:
        return features_for(self.limits)

    @property
    def is_connected(self) -> bool:
        return self._transport is not None

    @property
    def armed(self) -> bool:
        """Whether the host considers the robot armed."""
        return self._armed

    def connect(self) -> None:
        if self._transport is not None:
            return
        given, self._given_transport = self._given_transport, None
        self._transport = open_transport(self.url) if given is None else given
        self._session = HostSession(self.decoder)
        try:
            # Open (session 0), then confirm in the session: the robot streams after the second.
            self._command(MessageType.HELLO)
            self._command(MessageType.HELLO)
        except RobotError as error:
            self._transport.close()
            self._transport = None
            raise ConnectionError(f"robot at {self.url} does not answer: {error}") from None

    def disconnect(self) -> None:
        if self._transport is None:
            return
        try:
            if self._armed:
                self._stop("disconnect")
            self._transmit(self._transport, self._control_frame(MessageType.BYE)[1])
        finally:
            self._transport.close()
            self._transport = None

    def read(self, timeout_s: float | None = None) -> SensorFrame:
        transport = self._require_transport()
        wait_s = self.watchdog.stale_after_s if timeout_s is None else timeout_s
        deadline = time.monotonic() + wait_s
        while True:
            self._drain(transport, 0.0)
            frame = self._latest
            if frame is not None and (
                self._returned_seq is None or seq_after(frame.seq, self._returned_seq)
            ):
                self._returned_seq = frame.seq
                self._check(frame)
                return frame
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._trip(f"watchdog: no fresh sensor frame for {wait_s * 1e3:.1f} ms")
            self._drain(transport, remaining, once=True)

    def send(self, torques: Sequence[float]) -> tuple[float, float, float, float]:
        transport = self._require_transport()
        if self.trip_reason is not None and not self._armed:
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
        flags = TorqueFlags.CLIPPED if was_clipped else TorqueFlags.NONE
        self._send_torque(transport, clipped, flags)
        return clipped

    def arm(self) -> None:
        ack = self._command(MessageType.ARM)
        if ack.result is not AckResult.OK:
            raise RobotError(f"robot refused ARM ({ack.result.name}, status {ack.status!r})")
        self._armed = True
        self.trip_reason = None

    def disarm(self) -> bool:
        self._armed = False
        return self._try_command(MessageType.DISARM)

    def estop(self) -> bool:
        self._armed = False
        transport = self._transport
        if transport is not None:
            # Two unacknowledged copies first: an e-stop must not wait for a lost frame's retry.
            for _ in range(2):
                self._transmit(transport, self._control_frame(MessageType.ESTOP)[1])
        return self._try_command(MessageType.ESTOP)

    def reset_posture(self) -> bool:
        self._armed = False
        return self._command(MessageType.RESET).result is AckResult.OK

    def send_safe(self, reason: str) -> None:
        """Zero torques and DISARM, logging ``reason``; never raises (for ``finally`` paths)."""
        if self._transport is None:
            return
        try:
            self._stop(reason)
        except (OSError, RobotError) as error:
            LOG.error("could not stop the robot cleanly (%s): %s", reason, error)

    def _stop(self, reason: str) -> None:
        transport = self._require_transport()
        # A warning while armed; stopping a robot already disarmed is routine (a trial's end).
        LOG.log(logging.WARNING if self._armed else logging.INFO, "stopping the robot: %s", reason)
        self._send_torque(transport, SAFE_TORQUES, TorqueFlags.NONE)
        if self._armed:
            self.disarm()
        else:
            # Already disarmed (acknowledged, or the link is gone): one more DISARM, unawaited.
            self._transmit(transport, self._control_frame(MessageType.DISARM)[1])

    def _trip(self, reason: str) -> None:
        self.trip_reason = reason
        self.tripped_at_s = time.monotonic()
        LOG.error("safety trip: %s", reason)
        if self._armed:
            self.send_safe(reason)
        raise SafetyTrip(reason)

    def _check(self, frame: SensorFrame) -> None:
        if not self._armed:
            return
        violation = self.limits.joint_violation(frame.joint_angles)
        if violation is not None:
            self._trip(violation)
        # Every frame read is of the ARM's epoch or later (the session drops older ones).
        if not frame.status & RobotStatus.ARMED:
            self._trip(f"robot reports itself disarmed (status {frame.status!r})")

    def _send_torque(
        self, transport: Transport, torques: tuple[float, ...], flags: TorqueFlags
    ) -> None:
        command = TorqueCommand(self._next_seq(), self._now_us(), torques, flags,  # type: ignore[arg-type]
                                session=self._session.id or NO_SESSION)
        self.last_command = command
        self.last_command_sent_s = time.monotonic()
        self._transmit(transport, encode(command, self.decoder.key))

    def _transmit(self, transport: Transport, frame: bytes) -> None:
        if self.recorder is not None:
            self.recorder(b"H", frame)
        transport.send(frame)

    def _drain(self, transport: Transport, timeout_s: float, once: bool = False) -> None:
        while True:
            data = transport.recv(timeout_s)
            if data is None:
                return
            if self.recorder is not None:
                self.recorder(b"R", data)
            message = self.decoder.decode(data, time.monotonic())
            if message is not None and self._session.admit(message, self._awaited_seq):
                self._receive(message)
            if once:
                return
            timeout_s = 0.0

    def _receive(self, message: Message) -> None:
        """Takes in a frame the session admitted."""
        if isinstance(message, Ack):
            self._acks[message.acked_seq] = message
        if not isinstance(message, SensorFrame):
            return
        try:
            fresh = self.watchdog.accept(message, CONTROL_PERIOD_S)
        except SafetyTrip as trip:
            if self._armed:
                self._trip(trip.reason)
            # Disarmed, a broken stream harms nothing: start judging afresh from this frame.
            self.watchdog.restart()
            fresh = self.watchdog.accept(message, CONTROL_PERIOD_S)
        if fresh:
            self._latest = message

    def _control_frame(self, kind: MessageType) -> tuple[int, bytes]:
        seq = self._next_seq()
        command = ControlCommand(kind, seq, self._now_us(), self._session.id or NO_SESSION)
        return seq, encode(command, self.decoder.key)

    def _command(self, kind: MessageType) -> Ack:
        transport = self._require_transport()
        try:
            for _ in range(self.retries):
                seq, frame = self._control_frame(kind)
                self._awaited_seq = seq
                self._transmit(transport, frame)
                deadline = time.monotonic() + self.command_timeout_s
                while (remaining := deadline - time.monotonic()) > 0:
                    self._drain(transport, remaining, once=True)
                    ack = self._acks.pop(seq, None)
                    if ack is not None:
                        self._acks.clear()
                        self._new_epoch(seq)
                        return ack
        finally:
            self._awaited_seq = None
        raise RobotError(f"no ACK for {kind.name} after {self.retries} tries")

    def _new_epoch(self, seq: int) -> None:
        """The robot acknowledged the command ``seq``: frames sampled before it are stale."""
        self._session.epoch = seq
        if self._latest is not None and not self._session.fresh(self._latest):
            self._latest = None
        self.watchdog.restart()

    def _try_command(self, kind: MessageType) -> bool:
        if self._transport is None:
            return False
        try:
            return self._command(kind).result is AckResult.OK
        except (RobotError, SafetyTrip, OSError) as error:
            LOG.error("%s not acknowledged: %s", kind.name, error)
            return False

    def _require_transport(self) -> Transport:
        if self._transport is None:
            raise RobotError(f"robot at {self.url} is not connected: call connect() first")
        return self._transport

    def _next_seq(self) -> int:
        self._seq = (self._seq + 1) & 0xFFFF_FFFF
        if self._seq == NO_COMMAND:
            self._seq = 0
        return self._seq

    def _now_us(self) -> int:
        return (time.monotonic_ns() - self._clock_origin_ns) // 1000
