"""The success test the baselines are measured with (issue 14), in one place.

``pmrl.trainer`` is gaining the same rule; when it has it, :func:`trial_succeeds` is the one
function to point at it.
"""

from __future__ import annotations

MIN_SPEED_M_S = {"sim": 0.15}
"""``trial.min_speed_m_s`` per preset, m/s: 0.15 for ``sim`` (2.25 m in 15 s)."""


def trial_succeeds(
    *, fell: bool, reached_limit: bool, distance_m: float, duration_s: float, min_speed_m_s: float
) -> bool:
    """Issue 14's successful trial: it reached the trial's limit without a fall, and its mean
    forward hip speed over the trial, ``distance_m / duration_s`` (hip x at the end minus at the
    start of the trial, over the simulated time since the reset), is at least ``min_speed_m_s``.

    A 15 s shuffle that stays up but does not move is not a success; a 15 s walk at 0.2 m/s is.
    """
    if not duration_s > 0:
        raise ValueError(f"duration_s = {duration_s!r}: expected a simulated time > 0 s")
    return reached_limit and not fell and distance_m / duration_s >= min_speed_m_s
