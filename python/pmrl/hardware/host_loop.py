"""The host's 1 kHz control loop: ``robot.read()`` → the Rust controller's ``tick`` →
``robot.send(τ)``, with its timing measured.

The robot paces the loop: each SENSOR frame is answered by one TORQUE frame, which must reach the
robot before its next tick (1 ms later). Per tick the loop measures

- *host latency*: from the sensor frame's arrival to the command leaving, s (the part of the 1 ms
  budget the host uses; above the budget it is an *overrun*);
- *deadline misses*: ticks whose command the robot had not applied by its next tick (the next
  SENSOR frame does not echo the command's seq), seen from the robot's side;
- the achieved rate: ticks per second of wall clock.

Any exception inside :meth:`HostLoop.run` ends with zero torques and DISARM (in ``finally``), its
reason logged.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from pmrl.hardware.protocol import SensorFrame
from pmrl.hardware.robot import CONTROL_PERIOD_S, NetworkRobot
from pmrl.hardware.safety import LOG, SAFE_TORQUES, FallDetector


@dataclasses.dataclass(frozen=True)
class TickRecord:
    """One tick of the loop: the frame read, the torques sent, the section crossed (or None),
    the host latency, s, and whether the frame showed a fall (then the torques are zero and the
    controller did not tick)."""

    frame: SensorFrame
    torques: tuple[float, float, float, float]
    command_seq: int
    section_crossed: int | None
    host_latency_s: float
    fell: bool = False


@dataclasses.dataclass(frozen=True)
class LoopStats:
    """Timing of a run of the loop (latencies in s)."""

    ticks: int
    wall_s: float
    achieved_rate_hz: float
    latency_p50_s: float
    latency_p99_s: float
    latency_max_s: float
    budget_fraction_p50: float
    """Median host latency over the control period."""
    overruns: int
    """Ticks whose host latency exceeded the control period."""
    deadline_misses: int
    """Commands not applied by the robot's next tick."""
    frames_rejected: int
    frames_out_of_order: int

    def summary(self) -> str:
        """One line per figure, for a terminal."""
        return "\n".join(
            [
                f"ticks               {self.ticks} in {self.wall_s:.3f} s",
                f"achieved rate       {self.achieved_rate_hz:.1f} Hz",
                f"host latency        p50 {self.latency_p50_s * 1e6:.1f} µs, "
                f"p99 {self.latency_p99_s * 1e6:.1f} µs, max {self.latency_max_s * 1e6:.1f} µs",
                f"budget used (p50)   {self.budget_fraction_p50 * 100:.1f} % of "
                f"{CONTROL_PERIOD_S * 1e3:.0f} ms",
                f"overruns            {self.overruns}",
                f"deadline misses     {self.deadline_misses}",
                f"frames rejected     {self.frames_rejected}, out of order "
                f"{self.frames_out_of_order}",
            ]
        )


class HostLoop:
    """Drives ``controller`` (a :class:`pmrl.WalkingController`) on ``robot``, one tick per
    fresh sensor frame; ``period_s`` is the control period (the budget of one tick).
    ``fall_detector`` (None: off, for a robot on a stand) ends a run at a fall."""

    def __init__(
        self,
        robot: NetworkRobot,
        controller: Any,
        *,
        period_s: float = CONTROL_PERIOD_S,
        fall_detector: FallDetector | None = FallDetector(),  # noqa: B008 (frozen, shared)
    ) -> None:
        self.robot = robot
        self.controller = controller
        self.period_s = period_s
        self.fall_detector = fall_detector
        self.latencies_s: list[float] = []
        self.deadline_misses = 0
        self._previous_timestamp_us: int | None = None
        self._pending_command: int | None = None
        self._started_s: float | None = None
        self._last_sent_s = 0.0

    def restart(self) -> None:
        """Forgets the previous frame (next tick advances the phase by one period) and the
        timing statistics."""
        self.latencies_s.clear()
        self.deadline_misses = 0
        self._previous_timestamp_us = None
        self._pending_command = None
        self._started_s = None

    def tick(self) -> TickRecord:
        """One read → tick → send. The phase advances by the robot time since the previous
        frame (one period for the first), so lost frames do not slow the gait."""
        frame = self.robot.read()
        if self._started_s is None:
            self._started_s = frame.received_s
        if self._pending_command is not None and frame.command_seq != self._pending_command:
            self.deadline_misses += 1
        if self.fall_detector is not None and self.fall_detector.fallen(frame):
            LOG.warning("fall: hip at %.3f m, below %.2f m", frame.hip_height_m,
                        self.fall_detector.min_hip_height_m)
            sent = self.robot.send(SAFE_TORQUES)
            return self._record(frame, sent, None, fell=True)
        previous = self._previous_timestamp_us
        dt = self.period_s if previous is None else (frame.timestamp_us - previous) / 1e6
        self._previous_timestamp_us = frame.timestamp_us
        torques = self.controller.tick(
            frame.timestamp_us / 1e6,
            frame.joint_angles,
            frame.joint_velocities,
            frame.foot_contact,
            frame.hip_position,
            frame.hip_velocity,
            dt,
        )
        sent = self.robot.send(torques)
        return self._record(frame, sent, self.controller.section_crossed, fell=False)

    def _record(
        self,
        frame: SensorFrame,
        sent: tuple[float, float, float, float],
        section: int | None,
        *,
        fell: bool,
    ) -> TickRecord:
        self._last_sent_s = self.robot.last_command_sent_s
        latency = self._last_sent_s - frame.received_s
        self.latencies_s.append(latency)
        command = self.robot.last_command
        self._pending_command = command.seq if command is not None else None
        return TickRecord(frame, sent, self._pending_command or 0, section, latency, fell)

    def run(
        self,
        max_ticks: int,
        *,
        max_wall_s: float = 600.0,
        until: Callable[[TickRecord], bool] | None = None,
        on_tick: Callable[[TickRecord], None] | None = None,
        stop_when_done: bool = True,
    ) -> list[TickRecord]:
        """Ticks until ``max_ticks`` ticks, ``max_wall_s`` of wall clock, a fall or
        ``until(record)`` is true; returns the records. ``on_tick`` sees every record (a log).
        On any exception, or at the end when ``stop_when_done``, the robot gets zero torques
        and DISARM."""
        if max_ticks < 0:
            raise ValueError(f"max_ticks = {max_ticks!r}: expected >= 0")
        records: list[TickRecord] = []
        deadline = time.monotonic() + max_wall_s
        reason = "host loop finished"
        try:
            while len(records) < max_ticks and time.monotonic() < deadline:
                record = self.tick()
                records.append(record)
                if on_tick is not None:
                    on_tick(record)
                if record.fell or (until is not None and until(record)):
                    break
        except BaseException as error:
            reason = f"host loop stopped by {type(error).__name__}: {error}"
            stop_when_done = True
            LOG.error(reason)
            raise
        finally:
            if stop_when_done:
                self.robot.send_safe(reason)
        return records

    def stats(self) -> LoopStats:
        """The timing of the ticks since :meth:`restart`."""
        latencies = np.array(self.latencies_s)
        ticks = latencies.size
        started = self._started_s
        wall = self._last_sent_s - started if ticks and started is not None else 0.0

        def quantile(q: float) -> float:
            return float(np.quantile(latencies, q)) if ticks else 0.0

        return LoopStats(
            ticks=ticks,
            wall_s=wall,
            achieved_rate_hz=(ticks - 1) / wall if ticks > 1 and wall > 0 else 0.0,
            latency_p50_s=quantile(0.5),
            latency_p99_s=quantile(0.99),
            latency_max_s=float(latencies.max()) if ticks else 0.0,
            budget_fraction_p50=quantile(0.5) / self.period_s,
            overruns=int(np.count_nonzero(latencies > self.period_s)),
            deadline_misses=self.deadline_misses,
            frames_rejected=self.robot.decoder.rejected_total,
            frames_out_of_order=self.robot.watchdog.out_of_order,
        )
