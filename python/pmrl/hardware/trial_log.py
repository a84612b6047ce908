"""The raw log of every trial on a robot: each frame received and sent, append-only, flushed.

Trials on a robot are precious, so the driver's traffic is kept exactly as it crossed the wire.
A trial's log is ``trial-NNNNN.partial`` while it runs; it becomes ``trial-NNNNN.log`` when the
trial ends (a fall or a limit) and ``trial-NNNNN.aborted`` when it was cut short (a safety trip,
a lost link, an exception). A crash or a kill leaves a ``.partial``: :meth:`TrialLog.recover`
(run before the next trial) renames it ``.aborted``. Nothing of an aborted trial may be learned
from; the run resumes from its last complete trial.

File format: the 8 bytes ``PMRLLOG1``, then records of ``direction u8`` (``R`` robot → host,
``H`` host → robot, ``A`` an abort note), ``host monotonic time u64 ns``, ``length u16`` and that
many bytes: a protocol frame (``docs/protocol.md``) or, for ``A``, the UTF-8 reason.
"""

from __future__ import annotations

import os
import re
import struct
import time
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

LOG_MAGIC = b"PMRLLOG1"
RECORD = struct.Struct("<cQH")
_NAME = re.compile(r"^trial-(\d{5})\.(partial|log|aborted)$")


class TrialLog:
    """The trial logs of one run, in ``directory`` (created if needed)."""

    def __init__(self, directory: str | os.PathLike[str]) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._file: BinaryIO | None = None
        self._path: Path | None = None

    def _indices(self) -> list[int]:
        return sorted(
            int(m.group(1)) for p in self.directory.iterdir() if (m := _NAME.match(p.name))
        )

    def recover(self) -> list[Path]:
        """Renames every ``.partial`` left by a crash to ``.aborted``; returns the new paths."""
        recovered = []
        for path in sorted(self.directory.glob("trial-*.partial")):
            target = path.with_suffix(".aborted")
            path.rename(target)
            recovered.append(target)
        return recovered

    def begin(self) -> Path:
        """Starts the next trial's log (numbered after every existing one)."""
        if self._file is not None:
            raise RuntimeError(f"trial log {self._path} is still open: end or abort it first")
        index = max(self._indices(), default=0) + 1
        self._path = self.directory / f"trial-{index:05d}.partial"
        # Unbuffered and exclusive: every record reaches the file at once, nothing is overwritten.
        self._file = open(self._path, "xb", buffering=0)  # noqa: SIM115 (held open per trial)
        self._file.write(LOG_MAGIC)
        return self._path

    def record(self, direction: bytes, data: bytes) -> None:
        """Appends one frame (``direction`` b"R" or b"H"); a no-op between trials."""
        if self._file is not None:
            self._file.write(RECORD.pack(direction, time.monotonic_ns(), len(data)) + data)

    def end(self) -> Path:
        """Closes the trial's log as complete (``.log``)."""
        return self._close(".log")

    def abort(self, reason: str) -> Path:
        """Closes the trial's log as aborted (``.aborted``), with ``reason`` as its last record."""
        self.record(b"A", reason.encode("utf-8")[:65535])
        return self._close(".aborted")

    @property
    def active(self) -> bool:
        """Whether a trial's log is open."""
        return self._file is not None

    def _close(self, suffix: str) -> Path:
        if self._file is None or self._path is None:
            raise RuntimeError("no trial log is open")
        self._file.close()
        target = self._path.with_suffix(suffix)
        self._path.rename(target)
        self._file = self._path = None
        return target


def read_log(path: str | os.PathLike[str]) -> Iterator[tuple[bytes, int, bytes]]:
    """``(direction, host time ns, bytes)`` of every record of a trial log; a record cut off by
    a crash at the end is skipped."""
    with open(path, "rb") as file:
        if file.read(len(LOG_MAGIC)) != LOG_MAGIC:
            raise ValueError(f"{os.fspath(path)!r} is not a pmrl trial log")
        while len(header := file.read(RECORD.size)) == RECORD.size:
            direction, time_ns, length = RECORD.unpack(header)
            data = file.read(length)
            if len(data) < length:
                return
            yield direction, time_ns, data
