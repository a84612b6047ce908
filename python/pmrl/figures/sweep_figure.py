"""A sweep's figure: each metric against the grid's points, with the spread over seeds."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from pmrl._atomic import save_png, write_csv
from pmrl.figures.curves import ReportFiles

SWEEP_METRICS = {
    "first_success_trial": "first successful trial",
    "final_walk_s": "final greedy walk [s]",
}
"""Summary columns drawn by default, with their axis labels."""


def sweep_figure(
    rows: Sequence[tuple[str, Mapping[str, Any]]],
    out_png: str | os.PathLike[str],
    *,
    metrics: Mapping[str, str] = SWEEP_METRICS,
    title: str = "Sweep",
    xlabel: str = "grid point",
) -> ReportFiles:
    """One panel per metric: every seed's value at its point (dots), the mean over seeds (bar)
    and the range (line); above each point, how many seeds have a value (a run that never
    succeeded has no first successful trial). The x axis is labelled ``xlabel``.

    ``rows`` are (point label, per-seed summary) in the grid's order; points keep the order of
    their first row. Beside ``out_png`` a CSV gives per point and metric ``n``, ``of``, ``mean``,
    ``std`` (population), ``min`` and ``max``. Returns both paths.
    """
    if not rows:
        raise ValueError("rows is empty: expected at least one run")
    missing = [m for m in metrics if m not in rows[0][1]]
    if missing:
        raise ValueError(f"metrics {missing}: not columns of the summary {sorted(rows[0][1])}")
    points = list(dict.fromkeys(label for label, _ in rows))
    out_png = Path(out_png)
    figure = Figure(figsize=(max(6.0, 1.2 * len(points) + 3.0), 2.6 * len(metrics) + 0.8),
                    layout="constrained")
    panels = figure.subplots(len(metrics), 1, sharex=True, squeeze=False)[:, 0]
    table: list[list[Any]] = []
    for axes, (metric, label) in zip(panels, metrics.items(), strict=True):
        for x, point in enumerate(points):
            values = [float(r[metric]) for p, r in rows if p == point and r[metric] is not None]
            of = sum(p == point for p, _ in rows)
            if values:
                offsets = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else [0.0]
                axes.scatter(x + np.asarray(offsets), values, s=14, color="C0", alpha=0.7,
                             zorder=3)
                mean, low, high = float(np.mean(values)), min(values), max(values)
                axes.vlines(x, low, high, color="0.3", linewidth=1.0)
                axes.hlines(mean, x - 0.25, x + 0.25, color="C3", linewidth=2.0, zorder=4)
                spread: list[Any] = [mean, float(np.std(values)), low, high]
            else:
                spread = [""] * 4
            axes.annotate(f"{len(values)} of {of}", (x, 1.0), xycoords=("data", "axes fraction"),
                          ha="center", va="bottom", fontsize=8, color="0.3")
            table.append([point, metric, len(values), of, *spread])
        axes.set_ylabel(label)
        axes.grid(True, color="0.9")
    panels[0].set_title(title, pad=14)
    panels[-1].scatter([], [], s=14, color="C0", label="one seed")
    panels[-1].plot([], [], color="C3", linewidth=2.0, label="mean over seeds")
    panels[-1].plot([], [], color="0.3", linewidth=1.0, label="range over seeds")
    panels[-1].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, fontsize=8)
    panels[-1].set_xticks(range(len(points)), points, rotation=20 if len(points) > 3 else 0,
                          ha="right" if len(points) > 3 else "center", fontsize=8)
    panels[-1].set_xlim(-0.6, len(points) - 0.4)
    panels[-1].set_xlabel(xlabel)
    csv_path = write_csv(
        out_png.with_suffix(".csv"),
        ["point", "metric", "n", "of", "mean", "std", "min", "max"],
        table,
    )
    return ReportFiles(save_png(figure, out_png), csv_path)
