"""The environments' ``rgb_array`` frame: the biped as a stick figure, drawn with matplotlib's Agg
canvas into an ``(height, width, 3)`` uint8 array.

One small function, so that it can later be replaced by the report's stick-figure drawing.
Geometry from the plant's own parameters (``pmrl.Walker.params``): thigh and shin hang from the
hip at absolute angles ``hip`` and ``hip − knee`` from straight down (positive: foot forward),
each foot a circle of ``foot_radius_m`` around the shin's end; x forward, y up, ground at y = 0.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

FRAME_SIZE_PX = (600, 350)
"""(width, height) of a frame, pixels: the view's 1.2 m × 0.7 m at 500 px per m."""
VIEW_HALF_WIDTH_M = 0.6
"""The view spans the hip's x ± this, m (the robot is about 0.45 m tall)."""
VIEW_HEIGHT_M = (-0.05, 0.65)
"""Vertical extent of the view, m (the ground at 0)."""
LEG_COLOURS = ("tab:blue", "tab:red")
"""Left leg, right leg."""


def leg_points(q: NDArray[np.float64], params: Mapping[str, float]) -> list[NDArray[np.float64]]:
    """Hip, knee and foot-centre positions ``(3, 2)`` [m] of the left and the right leg at ``q``
    (``[x_hip, y_hip, hip_L, knee_L, hip_R, knee_R]``)."""
    hip = np.array([q[0], q[1]])
    shins = (
        params["shin_length_m"],
        params["shin_length_m"] + params["boom_right_shin_extra_length_m"],
    )
    legs = []
    for side, shin_length in enumerate(shins):
        hip_angle, knee_angle = q[2 + 2 * side], q[3 + 2 * side]
        shin_angle = hip_angle - knee_angle
        knee = hip + params["thigh_length_m"] * np.array([np.sin(hip_angle), -np.cos(hip_angle)])
        foot = knee + shin_length * np.array([np.sin(shin_angle), -np.cos(shin_angle)])
        legs.append(np.stack([hip, knee, foot]))
    return legs


def draw_stick_figure(
    q: NDArray[np.float64], params: Mapping[str, float], *, caption: str = ""
) -> NDArray[np.uint8]:
    """The biped at ``q`` as an RGB frame ``(height, width, 3)``, uint8, with ``caption`` at the
    top (e.g. the time and the distance walked)."""
    # Imported here: matplotlib costs ~0.5 s of import, paid only when a frame is drawn.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    width, height = FRAME_SIZE_PX
    figure = Figure(figsize=(width / 100, height / 100), dpi=100)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_axes((0.0, 0.0, 1.0, 1.0))
    x_hip = float(q[0])
    axes.set_xlim(x_hip - VIEW_HALF_WIDTH_M, x_hip + VIEW_HALF_WIDTH_M)
    axes.set_ylim(*VIEW_HEIGHT_M)
    axes.set_aspect("equal")
    axes.axis("off")
    axes.axhspan(VIEW_HEIGHT_M[0], 0.0, color="0.8")
    for tick in np.arange(np.floor(x_hip - VIEW_HALF_WIDTH_M), x_hip + VIEW_HALF_WIDTH_M, 0.1):
        axes.plot([tick, tick], [-0.02, 0.0], color="0.5", linewidth=1)
    radius = params["foot_radius_m"]
    for points, colour in zip(leg_points(q, params), LEG_COLOURS, strict=True):
        axes.plot(points[:, 0], points[:, 1], color=colour, linewidth=4, solid_capstyle="round")
        axes.add_patch(Circle(tuple(points[2]), radius, color=colour, fill=False, linewidth=2))
    # The trunk is a 1 cm point mass on the boom: a dot at the hip, not a drawn link.
    axes.plot([x_hip], [float(q[1])], "o", color="k", markersize=12)
    if caption:
        axes.text(0.02, 0.97, caption, transform=axes.transAxes, va="top", family="monospace")
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
