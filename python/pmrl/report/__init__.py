"""Figures a person looks at, each a PNG with the CSV of its numbers beside it.

Files are written atomically (a temporary file in the same folder, then a rename). Figures are
drawn with matplotlib's Agg renderer on ``Figure`` objects, never through pyplot, so no global
state or display is involved.
"""

from pmrl.report.curves import ReportFiles, learning_curve, moving_average, multi_seed_curves
from pmrl.report.sweep_figure import sweep_figure
from pmrl.report.value_map import value_function

__all__ = [
    "ReportFiles",
    "learning_curve",
    "moving_average",
    "multi_seed_curves",
    "sweep_figure",
    "value_function",
]
