"""The success test the baselines are measured with: the trainer's own (issue 14), in one place.

:func:`trial_succeeds` is :func:`pmrl.trainer.trial_succeeds`, and :func:`min_speed_m_s` reads the
preset's ``trial.min_speed_m_s``, so that pmrl's learner and every baseline are judged alike.
"""

from __future__ import annotations

from pmrl.config import load_config
from pmrl.trainer import trial_succeeds

__all__ = ["mean_speed", "min_speed_m_s", "trial_succeeds"]


def min_speed_m_s(preset: str) -> float:
    """``trial.min_speed_m_s`` of ``preset``, m/s (0.15 for ``sim``: 2.25 m in 15 s)."""
    return load_config(preset).trial.min_speed_m_s


def mean_speed(distance_m: float, walked_s: float) -> float:
    """Mean forward hip speed, m/s, as ``pmrl.train`` measures it: the hip's x displacement from
    the trial's first state (the first section at the option level) over the simulated time
    since then; 0 for no time."""
    return distance_m / walked_s if walked_s > 0 else 0.0
