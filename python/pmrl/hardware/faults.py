"""Fault injection for the simulated robot's link: what a real cable, radio or board does wrong.

:class:`FaultyLink` wraps the robot side of a :class:`~pmrl.hardware.transport.Transport`. Every
fault is a field of :class:`FaultConfig`, off by default, drawn from one seeded generator so a
faulty run repeats exactly (given the same arrival order of the host's frames).
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import random

from pmrl.hardware.transport import Address, Transport


@dataclasses.dataclass(frozen=True)
class FaultConfig:
    """Faults of the simulated robot; probabilities per frame, times in s."""

    latency_s: float = 0.0
    """Delay added to every frame the robot sends."""
    jitter_s: float = 0.0
    """Extra delay, uniform in [0, jitter_s], per sent frame (so frames may overtake)."""
    loss: float = 0.0
    """Probability that a frame is lost, each way."""
    duplicate: float = 0.0
    """Probability that a sent frame goes out twice."""
    reorder: float = 0.0
    """Probability that a sent frame is held back and goes out after the next one."""
    corrupt: float = 0.0
    """Probability that one random byte of a frame is changed, each way."""
    sensor_noise: float = 0.0
    """σ of Gaussian noise on angles (rad) and hip position (m); 10 σ on their rates."""
    drop_link_after_s: float = math.inf
    """Robot time after which the link is dead both ways (a pulled cable), s."""
    die_after_s: float = math.inf
    """Robot time after which the process exits at once, without a word (a crash), s."""
    seed: int = 0
    """Seed of the fault generator."""

    def __post_init__(self) -> None:
        for name in ("latency_s", "jitter_s", "drop_link_after_s", "die_after_s", "sensor_noise"):
            value = getattr(self, name)
            if math.isnan(value) or value < 0:
                raise ValueError(f"{name} = {value!r}: expected a value >= 0")
        for name in ("loss", "duplicate", "reorder", "corrupt"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} = {value!r}: expected a probability in [0, 1]")


class FaultyLink:
    """A transport with :class:`FaultConfig`'s faults on it; :meth:`flush` sends what is due."""

    def __init__(self, transport: Transport, faults: FaultConfig) -> None:
        self.transport = transport
        self.faults = faults
        self.random = random.Random(faults.seed)
        self.dead = False
        """Set once the link has dropped: nothing passes any more."""
        self._queue: list[tuple[float, int, bytes, Address | None]] = []
        self._order = 0
        self._held: tuple[bytes, Address | None] | None = None

    def _corrupted(self, frame: bytes) -> bytes:
        if not frame or self.random.random() >= self.faults.corrupt:
            return frame
        index = self.random.randrange(len(frame))
        changed = bytearray(frame)
        changed[index] ^= self.random.randrange(1, 256)
        return bytes(changed)

    def send(self, frame: bytes, now_s: float, to: Address | None = None) -> None:
        """Queues ``frame`` for sending ``to`` an address (see :meth:`Transport.send`) after its
        latency, with the configured faults."""
        faults = self.faults
        if self.dead or self.random.random() < faults.loss:
            return
        frame = self._corrupted(frame)
        copies = 2 if self.random.random() < faults.duplicate else 1
        if self._held is None and self.random.random() < faults.reorder:
            self._held = (frame, to)
            return
        for _ in range(copies):
            self._schedule(frame, to, now_s)
        if self._held is not None:
            self._schedule(*self._held, now_s)
            self._held = None

    def _schedule(self, frame: bytes, to: Address | None, now_s: float) -> None:
        delay = self.faults.latency_s + self.random.uniform(0.0, self.faults.jitter_s)
        if delay <= 0:
            self.transport.send(frame, to)
            return
        self._order += 1
        heapq.heappush(self._queue, (now_s + delay, self._order, frame, to))

    def flush(self, now_s: float) -> None:
        """Sends every queued frame whose time has come."""
        while self._queue and self._queue[0][0] <= now_s:
            _, _, frame, to = heapq.heappop(self._queue)
            if not self.dead:
                self.transport.send(frame, to)

    @property
    def next_due_s(self) -> float:
        """When the next queued frame is due (inf if none)."""
        return self._queue[0][0] if self._queue else math.inf

    def recv(self, timeout_s: float) -> bytes | None:
        """The next received frame after loss and corruption, or None."""
        data = self.transport.recv(timeout_s)
        if data is None or self.dead:
            return None
        if self.random.random() < self.faults.loss:
            return None
        return self._corrupted(data)
