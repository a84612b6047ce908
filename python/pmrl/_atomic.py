"""Atomic file writing for reports: write to a temporary file in the target's folder, then rename.

A reader (a person refreshing a figure, a second process) sees either the old file or the new one,
never a half-written one, and an error while writing leaves no temporary file behind.
"""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

if TYPE_CHECKING:  # matplotlib is imported by the drawing modules only (see pmrl.report)
    from matplotlib.figure import Figure

PNG_DPI = 150
"""Resolution of every report figure [dots per inch]."""


def _process_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_process_umask()
"""Mode of written files: what ``open`` would give (``mkstemp`` alone makes them 0600). Read
once at import, as reading the umask means briefly setting it."""


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "wb") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on a clean exit it replaces ``path`` atomically."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, temp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        os.chmod(temp_name, _FILE_MODE)
        with os.fdopen(fd, mode, newline=None if "b" in mode else "") as file:
            yield file
            file.flush()
            os.fsync(file.fileno())
        os.replace(temp_name, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp_name)
        raise


def write_csv(
    path: str | os.PathLike[str], header: Sequence[str], rows: Iterable[Sequence[Any]]
) -> Path:
    """Write a CSV with ``header`` atomically; floats are written with ``repr`` (exact)."""
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
    with atomic_open(path, "w") as file:
        file.write(buffer.getvalue())
    return Path(path)


def save_png(figure: Figure, path: str | os.PathLike[str]) -> Path:
    """Render ``figure`` (Agg, no pyplot state) to a PNG at ``path`` atomically."""
    with atomic_open(path, "wb") as file:
        figure.savefig(file, format="png", dpi=PNG_DPI)
    return Path(path)
