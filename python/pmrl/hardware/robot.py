"""The robot interface (LeRobot-style): everything the hardware walker, the host loop and
robot-train use of a robot, and nothing more.

A :class:`Robot` is connected, armed, read and commanded::

    with SafeRobot(NetworkRobot("udp://192.0.2.10:9000")) as robot:  # connect() ... disconnect()
        robot.arm()
        frame = robot.read()                               # a SensorFrame, timestamped
        sent = robot.send([0.1, 0.0, -0.1, 0.0])           # the torques after clipping
        robot.disarm()

Implementations: :class:`~pmrl.hardware.network_robot.NetworkRobot` (the wire protocol),
:class:`~pmrl.hardware.plant_robot.PlantRobot` (an in-process plant, the worked example of a
user's own robot class in ``docs/hardware.md``). The safety rules (limits, watchdog, trips) are
not part of any of them: :class:`~pmrl.hardware.safe_robot.SafeRobot` wraps any robot with
them, and every consumer wraps the robot it is given.
"""

from __future__ import annotations

import abc
import dataclasses
import logging
from collections.abc import Callable, Sequence

from pmrl._core import Walker
from pmrl.hardware.description import RobotDescription
from pmrl.hardware.protocol import SensorFrame
from pmrl.hardware.safety import JOINT_NAMES, LOG, SAFE_TORQUES

CONTROL_PERIOD_S: float = Walker.default_config()["plant.timestep_s"]
"""The robot's control tick (1 kHz): one SENSOR frame per tick; the walker's ``plant.timestep_s``
default, the one setting the trial engine also ticks at."""

Recorder = Callable[[bytes, bytes], None]
"""Called with (b"R", bytes) for every frame received and (b"H", bytes) for every frame sent
(a :class:`~pmrl.hardware.trial_log.TrialLog`'s ``record``)."""

Torques = tuple[float, float, float, float]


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


def features_for(description: RobotDescription) -> RobotFeatures:
    """The features of the boom-mounted five-link biped ``description`` describes."""
    limits = description.limits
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
    return RobotFeatures(joints, sensors, description.control_period_s)


class RobotError(RuntimeError):
    """The robot refused or did not answer a command."""


class Robot(abc.ABC):
    """A robot the host loop can drive: connect, arm, read, send, disarm, disconnect.

    To drive your own robot (CAN, EtherCAT, a vendor SDK), implement the abstract members and
    wrap it in :class:`~pmrl.hardware.safe_robot.SafeRobot`; ``docs/hardware.md`` says what
    each must do, with :class:`~pmrl.hardware.plant_robot.PlantRobot` as the worked example.
    The statistics members (:attr:`last_command_seq`, :attr:`frames_rejected`,
    :attr:`frames_out_of_order`) and :meth:`attach_recorder` have defaults for robots that
    have nothing to report.
    """

    @property
    @abc.abstractmethod
    def description(self) -> RobotDescription:
        """The robot's geometry and limits; available while disconnected."""

    @property
    def features(self) -> RobotFeatures:
        """Joint names, units and limits (from :attr:`description`)."""
        return features_for(self.description)

    @property
    @abc.abstractmethod
    def is_connected(self) -> bool:
        """Whether :meth:`connect` succeeded and :meth:`disconnect` was not called since."""

    @property
    @abc.abstractmethod
    def armed(self) -> bool:
        """Whether the robot is armed as far as the host knows: :meth:`arm` succeeded, and no
        disarm, e-stop, reset or stop came since."""

    @abc.abstractmethod
    def connect(self) -> None:
        """Opens the link and checks that the robot answers; ConnectionError if not."""

    @abc.abstractmethod
    def disconnect(self) -> None:
        """Zero torques, disarm and close the link; never raises for a dead link."""

    @abc.abstractmethod
    def read(self, timeout_s: float | None = None) -> SensorFrame:
        """The next fresh sensor frame: newer than the last one returned and, after
        :meth:`arm` or :meth:`reset_posture`, sampled after the robot applied it. Waits at most
        ``timeout_s`` (None: the robot's own default) and raises TimeoutError if none came.
        ``received_s`` of the frame is the host's ``time.monotonic()`` on its arrival."""

    @abc.abstractmethod
    def send(self, torques: Sequence[float]) -> Torques:
        """Commands joint torques (N·m, joint order) until the next command; returns the
        torques the robot was sent. ValueError for anything but 4 finite values."""

    @abc.abstractmethod
    def arm(self) -> None:
        """Enables the motors (clears a latched robot watchdog trip); RobotError if refused."""

    @abc.abstractmethod
    def disarm(self) -> bool:
        """Zero torques and disable the motors; True if the robot acknowledged."""

    @abc.abstractmethod
    def estop(self) -> bool:
        """Emergency stop (latched on the robot); True if acknowledged."""

    @abc.abstractmethod
    def reset_posture(self) -> bool:
        """Brings the robot to its initial posture, disarmed; False if it cannot."""

    def stop(self, reason: str) -> None:
        """Zero torques and DISARM, logging ``reason``; never raises (for ``finally`` paths)."""
        if not self.is_connected:
            return
        # A warning while armed; stopping a robot already disarmed is routine (a trial's end).
        LOG.log(logging.WARNING if self.armed else logging.INFO, "stopping the robot: %s", reason)
        try:
            self.send(SAFE_TORQUES)
            self.disarm()
        except (OSError, RobotError, TimeoutError) as error:
            LOG.error("could not stop the robot cleanly (%s): %s", reason, error)

    @property
    def last_command_seq(self) -> int | None:
        """The number of the last torque command sent, which the robot echoes in
        ``SensorFrame.command_seq`` once it applied it (deadline misses are counted from it);
        None if the robot does not number its commands."""
        return None

    @property
    def frames_rejected(self) -> int:
        """Frames received and rejected since construction (damaged, forged, stale)."""
        return 0

    @property
    def frames_out_of_order(self) -> int:
        """Sensor frames received out of order or twice, and dropped, since construction."""
        return 0

    def attach_recorder(self, recorder: Recorder | None) -> bool:
        """Has every raw frame of the link passed to ``recorder`` (None: stop); returns
        whether this robot has raw frames to record (the default: False, nothing is called)."""
        del recorder
        return False

    def __enter__(self) -> Robot:
        self.connect()
        return self

    def __exit__(self, *exc: object) -> None:
        self.disconnect()
