"""Running the learner on a real boom-mounted biped: wire protocol, transports, the robot
interface with its safety rules, the simulated robot behind the same protocol, and the host's
1 kHz loop. See ``docs/protocol.md`` and the README's "Running on your own robot"."""

from pmrl.hardware.faults import FaultConfig
from pmrl.hardware.host_loop import HostLoop, LoopStats, TickRecord
from pmrl.hardware.protocol import FrameDecoder, FrameError, RejectReason, SensorFrame
from pmrl.hardware.robot import NetworkRobot, Robot, RobotError, RobotFeatures
from pmrl.hardware.safety import FallDetector, RobotLimits, SafetyTrip, SensorWatchdog
from pmrl.hardware.session import load_key
from pmrl.hardware.sim_robot import SimRobot, SimRobotConfig
from pmrl.hardware.transport import Transport, open_transport, parse_url
from pmrl.hardware.trial_log import TrialLog, read_log
from pmrl.hardware.walker import HardwareWalker

__all__ = [
    "FallDetector",
    "FaultConfig",
    "FrameDecoder",
    "FrameError",
    "HardwareWalker",
    "HostLoop",
    "LoopStats",
    "NetworkRobot",
    "RejectReason",
    "Robot",
    "RobotError",
    "RobotFeatures",
    "RobotLimits",
    "SafetyTrip",
    "SensorFrame",
    "SensorWatchdog",
    "SimRobot",
    "SimRobotConfig",
    "TickRecord",
    "TrialLog",
    "Transport",
    "open_transport",
    "parse_url",
    "load_key",
    "read_log",
]
