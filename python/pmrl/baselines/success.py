"""The success test the baselines are measured with (issue 14), in one place.

The same rule and signature as ``pmrl.trainer.trial_succeeds`` (main, issue 14); once this
branch has it, :func:`trial_succeeds` becomes an import of that one and :data:`MIN_SPEED_M_S`
the presets' ``trial.min_speed_m_s``.
"""

from __future__ import annotations

MIN_SPEED_M_S = {"sim": 0.15}
"""``trial.min_speed_m_s`` per preset, m/s: 0.15 for ``sim`` (2.25 m in 15 s)."""


def trial_succeeds(
    *, fell: bool, timed_out: bool, mean_speed_m_s: float, min_speed_m_s: float
) -> bool:
    """Issue 14's successful trial: it reached the trial's limit (``timed_out``) without a fall,
    at a mean forward hip speed over the trial of at least ``min_speed_m_s``. A 15 s shuffle that
    stays up but does not move is not a success; a 15 s walk at 0.2 m/s is."""
    return timed_out and not fell and mean_speed_m_s >= min_speed_m_s


def mean_speed(distance_m: float, walked_s: float) -> float:
    """Mean forward hip speed, m/s, as ``pmrl.train`` measures it: the hip's x displacement from
    the trial's first state (the first section at the option level) over the simulated time
    since then; 0 for no time."""
    return distance_m / walked_s if walked_s > 0 else 0.0
