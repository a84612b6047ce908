"""Counting trials: a wrapper that records every episode an agent runs, and the summary of
how many trials, simulated seconds and 1 ms ticks a method needed."""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym

from pmrl.baselines.success import mean_speed, trial_succeeds


@dataclasses.dataclass(frozen=True)
class Trial:
    """One episode (trial) as the success test and the counts need it."""

    trial_return: float
    """Undiscounted sum of the steps' rewards (for the option level the initial step's
    excluded, as in ``pmrl.train``)."""
    duration_s: float
    """Simulated time from the reset to the end [s]."""
    ticks: int
    """1 ms plant steps of the whole trial (the option level's initial step included)."""
    distance_m: float
    """Hip x at the end minus at the reset (the option level's first section) [m]."""
    mean_speed_m_s: float
    """``distance_m`` over the simulated time since the reset's state [m/s]."""
    fell: bool
    success: bool
    """:func:`~pmrl.baselines.success.trial_succeeds`."""


class TrialRecorder(gym.Wrapper[Any, Any, Any, Any]):
    """Appends a :class:`Trial` to ``self.trials`` at the end of every episode of the wrapped
    ``pmrl`` environment (either level), as the agent sees it; the env is unchanged otherwise."""

    def __init__(self, env: gym.Env[Any, Any], *, min_speed_m_s: float) -> None:
        super().__init__(env)
        self.min_speed_m_s = min_speed_m_s
        self.trials: list[Trial] = []
        self._return = 0.0
        self._ticks = 0
        self._start_s = 0.0

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        observation, info = self.env.reset(**kwargs)
        self._return, self._ticks = 0.0, int(info["ticks"])
        self._start_s = float(info["time_s"])
        return observation, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        observation, reward, terminated, truncated, info = self.env.step(action)
        self._return += float(reward)
        self._ticks += int(info["ticks"])
        if terminated or truncated:
            speed = mean_speed(info["distance_m"], info["time_s"] - self._start_s)
            self.trials.append(
                Trial(
                    trial_return=self._return,
                    duration_s=info["time_s"],
                    ticks=self._ticks,
                    distance_m=info["distance_m"],
                    mean_speed_m_s=speed,
                    fell=terminated,
                    success=trial_succeeds(
                        fell=terminated,
                        timed_out=truncated,
                        mean_speed_m_s=speed,
                        min_speed_m_s=self.min_speed_m_s,
                    ),
                )
            )
        return observation, float(reward), terminated, truncated, info
