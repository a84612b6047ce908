"""The wire protocol between the host and a robot's controller board (see ``docs/protocol.md``).

Every message is one *frame*: an 18-byte header, a payload whose layout the message type fixes,
and a CRC-32 trailer, all little-endian::

    magic "PM" | version u8 | type u8 | seq u32 | timestamp_us u64 | payload_len u16
    | payload | crc32 u32

Values are IEEE 754 binary64 in SI units (rad, rad/s, m, m/s, N·m): the host must see exactly
the numbers the robot measured, so that a run over the wire equals the same run in simulation
bit for bit. :func:`encode` turns a message into bytes; :func:`decode` turns bytes back or raises
:class:`FrameError` with a :class:`RejectReason`; :class:`FrameDecoder` wraps :func:`decode` for
a receiver, counting every rejected frame by reason and never raising.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import struct
import zlib
from collections import Counter
from typing import Union

MAGIC = b"PM"
"""First two bytes of every frame (0x50 0x4D)."""

PROTOCOL_VERSION = 1
"""Version written in and required of every frame; a frame of any other version is rejected."""

HEADER = struct.Struct("<2sBBIQH")
"""magic, version, message type, sequence number, timestamp (µs), payload length (bytes)."""

CRC = struct.Struct("<I")
"""CRC-32 (IEEE 802.3, as ``zlib.crc32``) of the header and payload."""

MAX_PAYLOAD_BYTES = 256
"""Largest payload a frame may carry; longer frames are rejected as oversized."""

MIN_FRAME_BYTES = HEADER.size + CRC.size
"""An empty-payload frame: 22 bytes."""

MAX_FRAME_BYTES = MIN_FRAME_BYTES + MAX_PAYLOAD_BYTES
"""The largest valid frame: 278 bytes."""

NO_COMMAND = 0xFFFF_FFFF
"""``SensorFrame.command_seq`` before the robot has applied any torque command."""


class MessageType(enum.IntEnum):
    """The message type byte. 0x1_: robot → host; 0x2_: host → robot."""

    SENSOR = 0x10
    """One sample of every sensor, with the robot's status and the torques it applies."""
    ACK = 0x11
    """The robot's answer to a host command other than TORQUE."""
    TORQUE = 0x20
    """Joint torques to apply from the robot's next control tick on."""
    ARM = 0x21
    """Enable the motors; clears a latched watchdog trip (not an e-stop)."""
    DISARM = 0x22
    """Zero the torques and ignore TORQUE commands until the next ARM."""
    ESTOP = 0x23
    """Emergency stop: zero torques, latched until RESET (firmware: until a power cycle)."""
    RESET = 0x24
    """Bring the robot to its initial posture, disarmed (a simulated robot teleports)."""
    HELLO = 0x25
    """Ask for status; the robot answers ACK and streams SENSOR frames to the sender."""


class RobotStatus(enum.IntFlag):
    """The robot's status byte, in SENSOR and ACK payloads. Bits 4-7 are reserved (zero)."""

    NONE = 0
    ARMED = 0x01
    """Motors enabled: TORQUE commands are applied."""
    WATCHDOG_TRIPPED = 0x02
    """No TORQUE arrived within the robot's watchdog timeout while armed; latched until ARM."""
    ESTOPPED = 0x04
    """An ESTOP was received (or the robot's own stop input fired); latched."""
    FAULT = 0x08
    """The robot failed internally (a motor driver fault; the simulator diverged)."""


class TorqueFlags(enum.IntFlag):
    """The TORQUE flags byte. Bits 1-7 are reserved (zero)."""

    NONE = 0
    CLIPPED = 0x01
    """The host clipped at least one torque to its limit (informational, for the robot's log)."""


class AckResult(enum.IntEnum):
    """Outcome of the acknowledged command."""

    OK = 0
    REFUSED = 1
    """Not allowed now (ARM while e-stopped)."""
    UNSUPPORTED = 2
    """The robot cannot do it (RESET on a robot without a posture controller)."""


class RejectReason(enum.Enum):
    """Why a received frame was rejected; each is counted by :class:`FrameDecoder`."""

    TRUNCATED = "truncated"
    OVERSIZED = "oversized"
    BAD_MAGIC = "bad magic"
    VERSION_MISMATCH = "version mismatch"
    CRC_MISMATCH = "CRC mismatch"
    UNKNOWN_TYPE = "unknown message type"
    BAD_PAYLOAD = "bad payload"


class FrameError(ValueError):
    """A frame that cannot be accepted, with the reason and a message saying what was found."""

    def __init__(self, reason: RejectReason, detail: str) -> None:
        super().__init__(f"{reason.value}: {detail}")
        self.reason = reason


_FLOATS4 = tuple[float, float, float, float]
_FLOATS2 = tuple[float, float]

SENSOR_PAYLOAD = struct.Struct("<4d4d2d2d4dIBB")
"""joint angles, joint velocities, hip position, hip velocity, applied torques, command seq,
foot contacts, status: 134 bytes."""
TORQUE_PAYLOAD = struct.Struct("<4dB")
"""torques, flags: 33 bytes."""
ACK_PAYLOAD = struct.Struct("<IBBB")
"""acknowledged seq, acknowledged type, result, status: 7 bytes."""


@dataclasses.dataclass(frozen=True)
class SensorFrame:
    """One SENSOR message: everything the robot measured at one control tick.

    Angles rad and velocities rad/s in joint order ``[hip_L, knee_L, hip_R, knee_R]`` (hip
    flexion, foot forward, and knee flexion positive); ``foot_contact`` ``(left, right)``;
    ``hip_position`` ``(x, y)`` m from the boom encoders (x forward, y the hip's height above the
    ground) and ``hip_velocity`` m/s; ``applied_torques`` N·m actually applied during the tick
    that ended here; ``command_seq`` the seq of the TORQUE frame those torques came from
    (:data:`NO_COMMAND` if none); ``timestamp_us`` the robot's clock at the sample, µs.
    ``received_s`` is the host's monotonic clock on arrival (0.0 when not received).
    """

    seq: int
    timestamp_us: int
    joint_angles: _FLOATS4
    joint_velocities: _FLOATS4
    foot_contact: tuple[bool, bool]
    hip_position: _FLOATS2
    hip_velocity: _FLOATS2
    applied_torques: _FLOATS4
    command_seq: int
    status: RobotStatus
    received_s: float = dataclasses.field(default=0.0, compare=False)

    @property
    def time_s(self) -> float:
        """The robot's timestamp in s."""
        return self.timestamp_us * 1e-6

    @property
    def hip_height_m(self) -> float:
        """Hip height above the ground, m."""
        return self.hip_position[1]


@dataclasses.dataclass(frozen=True)
class TorqueCommand:
    """One TORQUE message: joint torques, N·m, in joint order, and :class:`TorqueFlags`."""

    seq: int
    timestamp_us: int
    torques: _FLOATS4
    flags: TorqueFlags = TorqueFlags.NONE


@dataclasses.dataclass(frozen=True)
class ControlCommand:
    """A payload-free host command: ARM, DISARM, ESTOP, RESET or HELLO."""

    kind: MessageType
    seq: int
    timestamp_us: int


@dataclasses.dataclass(frozen=True)
class Ack:
    """The robot's ACK of the host command ``acked_seq`` of type ``acked_kind``."""

    seq: int
    timestamp_us: int
    acked_seq: int
    acked_kind: MessageType
    result: AckResult
    status: RobotStatus


Message = Union[SensorFrame, TorqueCommand, ControlCommand, Ack]  # noqa: UP007 (runtime alias)

CONTROL_KINDS = frozenset(
    {MessageType.ARM, MessageType.DISARM, MessageType.ESTOP, MessageType.RESET, MessageType.HELLO}
)

_U32 = 0xFFFF_FFFF
_U64 = 0xFFFF_FFFF_FFFF_FFFF
_STATUS_BITS = 0x0F
_CONTACT_BITS = 0x03


def _u32(name: str, value: int) -> int:
    if not 0 <= value <= _U32:
        raise ValueError(f"{name} = {value!r}: expected an integer in [0, 2**32)")
    return value


def _frame(kind: MessageType, seq: int, timestamp_us: int, payload: bytes) -> bytes:
    _u32("seq", seq)
    if not 0 <= timestamp_us <= _U64:
        raise ValueError(f"timestamp_us = {timestamp_us!r}: expected an integer in [0, 2**64)")
    body = HEADER.pack(MAGIC, PROTOCOL_VERSION, kind, seq, timestamp_us, len(payload)) + payload
    return body + CRC.pack(zlib.crc32(body))


def _finite(name: str, values: tuple[float, ...]) -> None:
    if not all(map(math.isfinite, values)):
        raise ValueError(f"{name} = {values!r}: expected finite values")


def encode(message: Message) -> bytes:
    """The frame of ``message``. Raises ValueError for a non-finite value or an out-of-range
    seq, timestamp or flag (nothing a decoder would refuse is ever encoded)."""
    if isinstance(message, SensorFrame):
        values = (
            *message.joint_angles, *message.joint_velocities, *message.hip_position,
            *message.hip_velocity, *message.applied_torques,
        )
        _finite("sensor values", values)
        contacts = int(bool(message.foot_contact[0])) | int(bool(message.foot_contact[1])) << 1
        payload = SENSOR_PAYLOAD.pack(
            *values,
            _u32("command_seq", message.command_seq),
            contacts,
            int(message.status) & _STATUS_BITS,
        )
        return _frame(MessageType.SENSOR, message.seq, message.timestamp_us, payload)
    if isinstance(message, TorqueCommand):
        _finite("torques", message.torques)
        payload = TORQUE_PAYLOAD.pack(*message.torques, int(message.flags) & 0x01)
        return _frame(MessageType.TORQUE, message.seq, message.timestamp_us, payload)
    if isinstance(message, ControlCommand):
        if message.kind not in CONTROL_KINDS:
            raise ValueError(f"kind = {message.kind!r}: expected one of {sorted(CONTROL_KINDS)}")
        return _frame(message.kind, message.seq, message.timestamp_us, b"")
    if isinstance(message, Ack):
        payload = ACK_PAYLOAD.pack(
            _u32("acked_seq", message.acked_seq), message.acked_kind, message.result,
            int(message.status) & _STATUS_BITS,
        )
        return _frame(MessageType.ACK, message.seq, message.timestamp_us, payload)
    raise TypeError(f"message = {message!r}: expected a protocol message dataclass")


def decode(data: bytes, received_s: float = 0.0) -> Message:
    """The message in the frame ``data`` (exactly one frame, nothing before or after it).

    Checks, in this order: length, magic, version, declared payload length, CRC, type, payload
    layout and values; the first failure raises :class:`FrameError` with its reason.
    ``received_s`` is stored in a SensorFrame's ``received_s``.
    """
    size = len(data)
    if size < MIN_FRAME_BYTES:
        raise FrameError(RejectReason.TRUNCATED, f"{size} bytes, at least {MIN_FRAME_BYTES} needed")
    if size > MAX_FRAME_BYTES:
        raise FrameError(RejectReason.OVERSIZED, f"{size} bytes, at most {MAX_FRAME_BYTES} allowed")
    magic, version, kind, seq, timestamp_us, length = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise FrameError(RejectReason.BAD_MAGIC, f"{magic!r}, expected {MAGIC!r}")
    if version != PROTOCOL_VERSION:
        raise FrameError(
            RejectReason.VERSION_MISMATCH, f"version {version}, expected {PROTOCOL_VERSION}"
        )
    expected = MIN_FRAME_BYTES + length
    if length > MAX_PAYLOAD_BYTES or size > expected:
        raise FrameError(
            RejectReason.OVERSIZED, f"{size} bytes for a declared payload of {length} bytes"
        )
    if size < expected:
        raise FrameError(
            RejectReason.TRUNCATED, f"{size} bytes for a declared payload of {length} bytes"
        )
    body = memoryview(data)[: HEADER.size + length]
    (crc,) = CRC.unpack_from(data, HEADER.size + length)
    if zlib.crc32(body) != crc:
        raise FrameError(
            RejectReason.CRC_MISMATCH, f"trailer {crc:#010x}, computed {zlib.crc32(body):#010x}"
        )
    try:
        message_type = MessageType(kind)
    except ValueError:
        raise FrameError(RejectReason.UNKNOWN_TYPE, f"type byte {kind:#04x}") from None
    return _payload(message_type, seq, timestamp_us, body[HEADER.size :], received_s)


def _layout(kind: MessageType, payload: memoryview, layout: struct.Struct) -> tuple:
    if len(payload) != layout.size:
        raise FrameError(
            RejectReason.BAD_PAYLOAD,
            f"{kind.name} payload of {len(payload)} bytes, expected {layout.size}",
        )
    return layout.unpack(payload)


def _payload(
    kind: MessageType, seq: int, timestamp_us: int, payload: memoryview, received_s: float
) -> Message:
    if kind is MessageType.SENSOR:
        *values, command_seq, contacts, status = _layout(kind, payload, SENSOR_PAYLOAD)
        if not all(map(math.isfinite, values)):
            raise FrameError(RejectReason.BAD_PAYLOAD, "non-finite sensor value")
        if contacts & ~_CONTACT_BITS or status & ~_STATUS_BITS:
            raise FrameError(
                RejectReason.BAD_PAYLOAD, f"reserved bits set: contacts {contacts:#x} status "
                f"{status:#x}"
            )
        return SensorFrame(
            seq=seq, timestamp_us=timestamp_us,
            joint_angles=tuple(values[0:4]),  # type: ignore[arg-type]
            joint_velocities=tuple(values[4:8]),  # type: ignore[arg-type]
            foot_contact=(bool(contacts & 1), bool(contacts & 2)),
            hip_position=tuple(values[8:10]),  # type: ignore[arg-type]
            hip_velocity=tuple(values[10:12]),  # type: ignore[arg-type]
            applied_torques=tuple(values[12:16]),  # type: ignore[arg-type]
            command_seq=command_seq, status=RobotStatus(status), received_s=received_s,
        )
    if kind is MessageType.TORQUE:
        *torques, flags = _layout(kind, payload, TORQUE_PAYLOAD)
        if not all(map(math.isfinite, torques)):
            raise FrameError(RejectReason.BAD_PAYLOAD, f"non-finite torque in {torques}")
        if flags & ~0x01:
            raise FrameError(RejectReason.BAD_PAYLOAD, f"reserved torque flag bits {flags:#x}")
        return TorqueCommand(seq, timestamp_us, tuple(torques), TorqueFlags(flags))  # type: ignore[arg-type]
    if kind is MessageType.ACK:
        acked_seq, acked_kind, result, status = _layout(kind, payload, ACK_PAYLOAD)
        try:
            acked = MessageType(acked_kind)
            outcome = AckResult(result)
        except ValueError:
            raise FrameError(
                RejectReason.BAD_PAYLOAD, f"ACK of type {acked_kind:#x} with result {result}"
            ) from None
        if status & ~_STATUS_BITS:
            raise FrameError(RejectReason.BAD_PAYLOAD, f"reserved status bits {status:#x}")
        return Ack(seq, timestamp_us, acked_seq, acked, outcome, RobotStatus(status))
    _layout(kind, payload, struct.Struct("<"))
    return ControlCommand(kind, seq, timestamp_us)


class FrameDecoder:
    """A receiver's decoder: :meth:`decode` returns the message or None, never raises, and
    counts every rejected frame in :attr:`rejected` by :class:`RejectReason`."""

    def __init__(self) -> None:
        self.accepted = 0
        """Frames decoded successfully."""
        self.rejected: Counter[RejectReason] = Counter()
        """Rejected frames per reason."""
        self.last_error: FrameError | None = None
        """The most recent rejection, for logging."""

    def decode(self, data: bytes, received_s: float = 0.0) -> Message | None:
        """The message in ``data``, or None (counted) if the frame is rejected."""
        try:
            message = decode(data, received_s)
        except FrameError as error:
            self.rejected[error.reason] += 1
            self.last_error = error
            return None
        self.accepted += 1
        return message

    @property
    def rejected_total(self) -> int:
        """All rejected frames, every reason together."""
        return sum(self.rejected.values())
