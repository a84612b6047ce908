"""A one-line progress bar on stderr, redrawn after each trial (no dependency).

On a terminal the line is redrawn in place; when stderr is a file or a pipe (CI, a log) one line
is written every ``LOG_EVERY`` trials and at the end, so logs stay short.
"""

from __future__ import annotations

import sys
from typing import TextIO

BAR_WIDTH = 20
"""Characters of the bar itself."""

LOG_EVERY = 10
"""Without a terminal, write a line every this many trials."""


class Progress:
    """Shows ``trial i/n``, a bar, the trial's return, steps walked, σ and whether it walks yet."""

    def __init__(self, n_trials: int, *, stream: TextIO | None = None) -> None:
        self._n_trials = n_trials
        self._stream = sys.stderr if stream is None else stream
        self._interactive = self._stream.isatty()

    def update(
        self,
        trial: int,
        *,
        trial_return: float,
        steps: int,
        sigma: float,
        first_success_trial: int | None,
    ) -> None:
        """Redraw the line after trial ``trial`` (1-based)."""
        done = round(BAR_WIDTH * trial / self._n_trials)
        walking = "not yet" if first_success_trial is None else f"since trial {first_success_trial}"
        line = (
            f"trial {trial:>{len(str(self._n_trials))}}/{self._n_trials} "
            f"[{'#' * done}{'.' * (BAR_WIDTH - done)}] return {trial_return:+.3f} "
            f"steps {steps:>3} σ {sigma:.3f} walking: {walking}"
        )
        if self._interactive:
            self._stream.write("\r\x1b[2K" + line)
        elif trial % LOG_EVERY == 0 or trial == self._n_trials:
            self._stream.write(line + "\n")
        self._stream.flush()

    def close(self) -> None:
        """End the redrawn line so that later output starts on a fresh one."""
        if self._interactive:
            self._stream.write("\n")
            self._stream.flush()
