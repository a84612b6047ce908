"""Figures drawn from numbers (learning curves, value functions, receptive fields, sweeps), each
a PNG with the CSV of its numbers beside it.

This package sits below the trainer, which draws a run's learning curve and value function with
it; :mod:`pmrl.report` builds the figures that read whole runs on top of it. Figures are drawn
with matplotlib's Agg renderer on ``Figure`` objects, never through pyplot; matplotlib is imported
only when a figure is drawn, as the names below load their module on first use.

- :func:`learning_curve`, :func:`multi_seed_curves`: Fig. 5 / 11; :func:`moving_average`.
- :func:`value_function`: Fig. 6 / 12, optionally with the section states of a walk.
"""

from __future__ import annotations

from pmrl._lazy import lazy_exports

EXPORTS = {
    "ReportFiles": "pmrl.figures.curves",
    "learning_curve": "pmrl.figures.curves",
    "moving_average": "pmrl.figures.curves",
    "multi_seed_curves": "pmrl.figures.curves",
    "value_function": "pmrl.figures.value_map",
}

"""Each public name and the module it comes from (:mod:`pmrl.report` re-exports them)."""

__all__ = sorted(EXPORTS)
__getattr__ = lazy_exports(__name__, EXPORTS)
