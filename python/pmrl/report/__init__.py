"""Figures a person looks at, each a PNG with the CSV of its numbers beside it.

Files are written atomically (a temporary file in the same folder, then a rename). Figures are
drawn with matplotlib's Agg renderer on ``Figure`` objects, never through pyplot, so no global
state or display is involved. matplotlib is imported only when a figure is drawn: the names below
load their module on first use, so ``import pmrl`` stays free of it. The figures drawn from numbers
alone live in :mod:`pmrl.figures`, below the trainer (which draws its two figures with them), and
are re-exported here; this package adds the figures that read whole runs.

- :func:`learning_curve`, :func:`multi_seed_curves`: Fig. 5 / 11.
- :func:`value_function`: Fig. 6 / 12, optionally with the section states of a walk.
- :func:`report`: every figure of one run (``pmrl report``); :func:`multi_seed_figures`: the
  figures of ``pmrl reproduce``.
- :func:`evaluate`, :func:`robustness`: walks of a trained policy under changed conditions.
- :func:`animate`: an animated GIF of a walk (``pmrl animate``).
"""

from __future__ import annotations

from pmrl._lazy import lazy_exports
from pmrl.figures import EXPORTS as FIGURE_EXPORTS

_EXPORTS = {
    **FIGURE_EXPORTS,
    "report": "pmrl.report.run_report",
    "multi_seed_figures": "pmrl.report.multi_seed",
    "evaluate": "pmrl.report.evaluation",
    "robustness": "pmrl.report.sweep",
    "animate": "pmrl.report.animation",
}

__all__ = sorted(_EXPORTS)
__getattr__ = lazy_exports(__name__, _EXPORTS)
