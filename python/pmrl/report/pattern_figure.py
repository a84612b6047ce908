"""The nominal pattern over one gait cycle with its via-points (paper Fig. 3; for a ``robot``
run the state machine's recorded pattern, Fig. 8), and the pattern as the learned action at the
start state shifts it."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from pmrl._atomic import save_png, write_csv
from pmrl._core import NominalPattern, record_state_machine_gait
from pmrl.figures.curves import ReportFiles
from pmrl.run import Walk

PATTERN_COLUMNS = ["series", "joint", "phase_rad", "angle_rad"]
"""Columns of the pattern CSV. ``series``: ``nominal`` (the pattern, 400 samples per joint),
``via_point`` (every detected via-point), ``modulated`` (the via-points the action moves, at
their nominal angle), ``shifted`` (the swing leg's desired angle during the first option under
the learned action, per 1 ms tick, over that leg's phase)."""

_JOINTS = ("hip", "knee")


def walker_pattern(walker_config: Mapping[str, Any]) -> NominalPattern:
    """The nominal pattern a walker with ``walker_config`` follows (as the walker builds it)."""
    tolerance = float(walker_config["via_point_tolerance_rad"])
    if walker_config["pattern"] == "human":
        return NominalPattern.human(float(walker_config["human_scale"]), tolerance=tolerance)
    params = {
        k[len("plant.") :]: float(v) for k, v in walker_config.items() if k.startswith("plant.")
    }
    machine = {
        k[len("state_machine.") :]: float(v)
        for k, v in walker_config.items()
        if k.startswith("state_machine.")
    }
    phases, hip, knee, _ = record_state_machine_gait(
        params,
        machine,
        initial_hip_velocity_m_s=float(walker_config["initial_hip_velocity_m_s"]),
        fall_height_m=float(walker_config["fall_height_m"]),
    )
    return NominalPattern.from_samples(phases, hip, knee, tolerance=tolerance)


def _shifted(walk: Walk) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """The swing leg's desired (hip, knee) over its own phase during the walk's first option."""
    first = walk.sections[0]
    end = walk.sections[1].time_s if len(walk.sections) > 1 else walk.time_s[-1]
    rows = (walk.time_s > first.time_s) & (walk.time_s <= end)
    # At φ = π/2 the right leg swings (its phase is φ + π); at 3π/2 the left (phase φ).
    right = first.section == 0
    leg_phase = np.mod(walk.phase_rad[rows] + (math.pi if right else 0.0), 2 * math.pi)
    column = 2 if right else 0
    return {
        "hip": (leg_phase, walk.desired_rad[rows, column]),
        "knee": (leg_phase, walk.desired_rad[rows, column + 1]),
    }


def _joint_offset(action: tuple[float, ...] | None, joint: str) -> float | None:
    """The action's offset of ``joint``: u = (hip, knee), or (knee,) for a knee-only action."""
    if action is None:
        return None
    if len(action) == 1:
        return action[0] if joint == "knee" else None
    return action[0] if joint == "hip" else action[1]


def pattern_figure(
    pattern: NominalPattern,
    out_png: str | os.PathLike[str],
    *,
    learned: Walk | None = None,
    title: str = "Nominal pattern and via-points",
) -> ReportFiles:
    """Hip and knee of ``pattern`` over one cycle with every via-point and the modulated ones
    marked; with ``learned``, also the swing leg's pattern as the walk's first (learned) action
    shifted it. Writes the CSV of :data:`PATTERN_COLUMNS` beside ``out_png``."""
    phase = np.linspace(0.0, 2 * math.pi, 400, endpoint=False)
    desired = np.asarray(pattern.desired(phase))
    shifted = _shifted(learned) if learned is not None else None
    action = learned.sections[0].u if learned is not None else None
    rows: list[list[Any]] = []
    figure = Figure(figsize=(10.0, 4.2), layout="constrained")
    axes_pair = figure.subplots(1, 2, sharex=True)
    for j, (axes, joint) in enumerate(zip(axes_pair, _JOINTS, strict=True)):
        nominal = desired[:, j]
        axes.plot(phase, nominal, color="0.2", lw=1.6, label="nominal pattern (u = 0)")
        via_phase, via_angle = (np.asarray(v) for v in pattern.via_points(joint))
        selected = pattern.selected(joint)
        if action is not None and _joint_offset(action, joint) is None:
            selected = []  # a knee-only action (§IV) leaves the hip's via-points where they are
        axes.plot(via_phase, via_angle, "o", ms=5, mfc="white", mec="0.2", label="via-points")
        if selected:
            axes.plot(
                via_phase[selected],
                via_angle[selected],
                "o",
                ms=6,
                color="C1",
                label="modulated via-points",
            )
        rows += [
            ["nominal", joint, p, a] for p, a in zip(phase.tolist(), nominal.tolist(), strict=True)
        ]
        rows += [
            ["via_point", joint, p, a]
            for p, a in zip(via_phase.tolist(), via_angle.tolist(), strict=True)
        ]
        rows += [["modulated", joint, float(via_phase[k]), float(via_angle[k])] for k in selected]
        if shifted is not None:
            leg_phase, angle = shifted[joint]
            breaks = np.flatnonzero(np.abs(np.diff(leg_phase)) > 0.2) + 1
            for piece_phase, piece_angle in zip(
                np.split(leg_phase, breaks), np.split(angle, breaks), strict=True
            ):
                axes.plot(piece_phase, piece_angle, color="C3", lw=1.8)
            axes.plot([], [], color="C3", lw=1.8, label="shifted by the learned action")
            offset = _joint_offset(action, joint)
            if selected and offset is not None:
                moved_phase, moved_angle = (
                    np.asarray(v) for v in pattern.modulated_via_points(joint, offset)
                )
                axes.plot(
                    moved_phase[selected],
                    moved_angle[selected],
                    "D",
                    ms=5,
                    mfc="white",
                    mec="C3",
                    label="modulated via-points + u",
                )
            rows += [
                ["shifted", joint, p, a]
                for p, a in zip(leg_phase.tolist(), angle.tolist(), strict=True)
            ]
        axes.set_title(f"{joint}", fontsize=10)
        axes.set_xlabel("phase of the leg [rad] (0: its touchdown)")
        axes.set_ylabel(f"{joint} flexion [rad]")
        axes.set_xticks(np.arange(0, 2 * math.pi + 0.01, math.pi / 2))
        axes.set_xticklabels(["0", "π/2", "π", "3π/2", "2π"])
        axes.grid(True, color="0.92")
        axes.legend(fontsize=8, frameon=False, loc="best")
    if action is not None:
        text = ", ".join(f"{v:+.3f}" for v in action)
        title = f"{title} (learned action at the start state: u = ({text}) rad)"
    figure.suptitle(title, fontsize=11)
    out_png = Path(out_png)
    csv_path = write_csv(out_png.with_suffix(".csv"), PATTERN_COLUMNS, rows)
    return ReportFiles(save_png(figure, out_png), csv_path)
