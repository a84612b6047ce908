"""The Poincaré maps' receptive fields: centres in (d, ḋ), coloured by their action coordinate,
sized by how many samples each has seen."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from pmrl._atomic import save_png, write_csv
from pmrl.figures.curves import ReportFiles
from pmrl.learner import PoincareLearner

_MAP_NAMES = ("f1: φ = π/2 → 3π/2", "f2: φ = 3π/2 → π/2")


def action_names(n_actions: int) -> list[str]:
    """Names of the action coordinates of a map's input: hip and knee, or the knee alone."""
    return ["u_hip_rad", "u_knee_rad"] if n_actions == 2 else ["u_knee_rad"]


def fields_columns(n_actions: int) -> list[str]:
    """Columns of the receptive-field CSV: one row per field of f₁ (map 1) and f₂ (map 2);
    ``sample_count`` is RFWR's effective number of samples (``RFWR.sample_counts``)."""
    return ["map", "field", "d_m", "d_dot_m_per_s", *action_names(n_actions), "sample_count"]


def receptive_fields(
    learner: PoincareLearner,
    out_png: str | os.PathLike[str],
    *,
    title: str = "Poincaré maps' receptive fields",
) -> ReportFiles:
    """Both maps' field centres in (d, ḋ), one panel per map and action coordinate, coloured by
    the centre's u and sized by its sample count; the CSV of :func:`fields_columns` beside."""
    names = action_names(learner.n_actions)
    maps = learner.poincare_maps
    all_u = np.concatenate([np.asarray(m.centers)[:, 2:] for m in maps if m.n_rf]).reshape(
        -1, len(names)
    )
    figure = Figure(figsize=(4.6 * len(names) + 1.0, 7.6), layout="constrained")
    grid = np.atleast_2d(figure.subplots(2, len(names), squeeze=False))
    rows: list[list[Any]] = []
    for m, (model, map_name) in enumerate(zip(maps, _MAP_NAMES, strict=True)):
        centres = np.asarray(model.centers)
        counts = np.asarray(model.sample_counts)
        sizes = 6.0 + 10.0 * np.log10(1.0 + np.maximum(counts, 0.0))
        for k in range(len(centres)):
            rows.append([m + 1, k, *centres[k].tolist(), float(counts[k])])
        for a, name in enumerate(names):
            axes = grid[m, a]
            limit = max(float(np.max(np.abs(all_u[:, a]))), 1e-6) if len(all_u) else 1.0
            points = axes.scatter(
                centres[:, 0],
                centres[:, 1],
                c=centres[:, 2 + a],
                s=sizes,
                cmap="coolwarm",
                vmin=-limit,
                vmax=limit,
                edgecolors="0.3",
                linewidths=0.3,
            )
            figure.colorbar(
                points, ax=axes, label=f"{name.removesuffix('_rad')} of the centre [rad]"
            )
            axes.set_title(f"{map_name}: {len(centres)} fields", fontsize=10)
            axes.set_xlabel("d [m]")
            axes.set_ylabel("ḋ [m/s]")
            axes.grid(True, color="0.92")
    figure.suptitle(f"{title}\n(marker area grows with log of the sample count)", fontsize=11)
    out_png = Path(out_png)
    csv_path = write_csv(out_png.with_suffix(".csv"), fields_columns(learner.n_actions), rows)
    return ReportFiles(save_png(figure, out_png), csv_path)
