"""Figures a person looks at, each a PNG with the CSV of its numbers beside it.

Files are written atomically (a temporary file in the same folder, then a rename). Figures are
drawn with matplotlib's Agg renderer on ``Figure`` objects, never through pyplot, so no global
state or display is involved. matplotlib is imported only when a figure is drawn: the names below
load their module on first use, so ``import pmrl`` (and the trainer, which writes its CSVs through
:mod:`pmrl.report._files`) stays free of it.

- :func:`learning_curve`, :func:`multi_seed_curves`: Fig. 5 / 11.
- :func:`value_function`: Fig. 6 / 12, optionally with the section states of a walk.
- :func:`report`: every figure of one run (``pmrl report``); :func:`multi_seed_figures`: the
  figures of ``pmrl reproduce``.
- :func:`evaluate`, :func:`robustness`: walks of a trained policy under changed conditions.
- :func:`animate`: an animated GIF of a walk (``pmrl animate``).
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "ReportFiles": "pmrl.report.curves",
    "learning_curve": "pmrl.report.curves",
    "moving_average": "pmrl.report.curves",
    "multi_seed_curves": "pmrl.report.curves",
    "value_function": "pmrl.report.value_map",
    "report": "pmrl.report.run_report",
    "multi_seed_figures": "pmrl.report.multi_seed",
    "evaluate": "pmrl.report.evaluation",
    "robustness": "pmrl.report.sweep",
    "animate": "pmrl.report.animation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'pmrl.report' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)
