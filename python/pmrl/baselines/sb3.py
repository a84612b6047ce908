"""stable-baselines3 baselines (the optional extra ``pmrl[baselines]``): SAC and PPO on
``pmrl/PoincareWalker-v0``, SAC on ``pmrl/Biped-v0``.

Hyperparameters are rl-baselines3-zoo's (``hyperparams/sac.yml`` and ``ppo.yml``) for the nearest
tasks, with the discount replaced by the walker's:

- SAC, option level: the zoo's ``Pendulum-v1`` (a 2-3-dimensional continuous-control task with
  a budget of 20,000 steps, the nearest in size and budget to ~30 options per trial and 2,000
  trials): learning rate 1e-3, everything else SB3's default. The semi-MDP discount: the
  replay buffer stores each option's ``info["discounted_reward"]`` and ``info["discount"]``
  (γ^(t_T−t)), and SAC's target uses that discount per transition (eq. 15's TD target).
- PPO, option level: the zoo's ``Pendulum-v1`` (4 envs, n_steps 1024, GAE λ 0.95, 10 epochs,
  learning rate 1e-3, clip 0.2, gSDE sampled every 4 steps, no entropy bonus). PPO's GAE takes
  one γ, so it is the walker's over a nominal half cycle, ``discount_per_step ** (T/2 / Δt)``
  (0.80 for ``sim``), instead of the zoo's 0.9.
- SAC, tick level: the zoo's ``BipedalWalker-v3`` (learning rate 7.3e-4, buffer 300,000, batch
  256, τ 0.02, 64 gradient steps every 64 steps, 10,000 learning starts, gSDE with log σ₀ = −3,
  net [400, 300]), with the same per-transition discount (γ^frame_skip, 0.995 at 10 ms) instead
  of the zoo's 0.98.

Every run is single-threaded in torch (``torch.set_num_threads(1)``), seeded through SB3's
``seed`` (random, numpy, torch and the environments), on the CPU.
"""

from __future__ import annotations

import copy
import time
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from pmrl.baselines.recorder import Trial, TrialRecorder
from pmrl.baselines.runs import Evaluation, RunResult
from pmrl.baselines.success import min_speed_m_s
from pmrl.envs.biped import BipedEnv
from pmrl.envs.poincare import PoincareWalkerEnv

ZOO = "rl-baselines3-zoo hyperparams (commit 22e3ff2, 2026-04-23)"
"""Where the hyperparameters come from."""
SAC_OPTION = {"learning_rate": 1e-3}
"""sac.yml, Pendulum-v1 (n_timesteps 20000)."""
PPO_OPTION = {
    "n_steps": 1024,
    "gae_lambda": 0.95,
    "n_epochs": 10,
    "ent_coef": 0.0,
    "learning_rate": 1e-3,
    "clip_range": 0.2,
    "use_sde": True,
    "sde_sample_freq": 4,
}
"""ppo.yml, Pendulum-v1 (n_envs 4; gamma replaced, see the module doc)."""
PPO_ENVS = 4
SAC_BIPED = {
    "learning_rate": 7.3e-4,
    "buffer_size": 300_000,
    "batch_size": 256,
    "ent_coef": "auto",
    "tau": 0.02,
    "train_freq": 64,
    "gradient_steps": 64,
    "learning_starts": 10_000,
    "use_sde": True,
    "policy_kwargs": {"log_std_init": -3, "net_arch": [400, 300]},
}
"""sac.yml, BipedalWalker-v3 (gamma replaced by the per-transition discount)."""
EVALUATE_EVERY_TRIALS = 10
"""Option level: a greedy trial after every this many training trials."""
EVALUATE_EVERY_TICKS = 100_000
"""Tick level: a greedy trial after every this many training ticks (100 simulated s)."""


class SemiMdpReplayBuffer(ReplayBuffer):
    """SB3's replay buffer holding each transition's own discount: the reward stored is
    ``info["discounted_reward"]`` (Σ γ^i r_i over the transition's ticks) and the discount
    ``info["discount"]`` (γ^ticks), which SAC's target then uses in place of its ``gamma``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        if self.optimize_memory_usage:
            raise ValueError("SemiMdpReplayBuffer: optimize_memory_usage is not supported")
        self.discounts = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        self.discounts[self.pos] = [info["discount"] for info in infos]
        discounted = np.array([info["discounted_reward"] for info in infos])
        super().add(obs, next_obs, action, discounted, done, infos)

    def _get_samples(
        self, batch_inds: np.ndarray, env: VecNormalize | None = None
    ) -> ReplayBufferSamples:
        # As the parent's (without optimize_memory_usage, which __init__ refuses), plus the
        # discounts. The env indices come from numpy's global generator, as in SB3, whose
        # `seed` seeds it.
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))  # noqa: NPY002
        dones = self.dones[batch_inds, env_indices] * (1 - self.timeouts[batch_inds, env_indices])
        rewards = self.rewards[batch_inds, env_indices].reshape(-1, 1)
        data = (
            self._normalize_obs(self.observations[batch_inds, env_indices, :], env),
            self.actions[batch_inds, env_indices, :],
            self._normalize_obs(self.next_observations[batch_inds, env_indices, :], env),
            dones.reshape(-1, 1),
            self._normalize_reward(rewards, env),
            self.discounts[batch_inds, env_indices].reshape(-1, 1),
        )
        return ReplayBufferSamples(*tuple(map(self.to_torch, data)))


class _Budget(BaseCallback):
    """Stops training at the trial or tick budget and walks a greedy trial on schedule. With
    several environments (PPO) the trials that end in the same vectorised step all count, so a
    run may end a few trials past its budget."""

    def __init__(
        self,
        trials: list[Trial],
        eval_env: TrialRecorder,
        *,
        budget_trials: int | None,
        budget_ticks: int | None,
        every_trials: int | None,
        every_ticks: int | None,
    ) -> None:
        super().__init__()
        self.trials, self.eval_env = trials, eval_env
        self.budget_trials, self.budget_ticks = budget_trials, budget_ticks
        self.every_trials, self.every_ticks = every_trials, every_ticks
        self.evaluations: list[Evaluation] = []
        self._seen = self._ticks = 0
        self._next_trials = every_trials or 0
        self._next_ticks = every_ticks or 0

    def _on_step(self) -> bool:
        for trial in self.trials[self._seen :]:
            self._ticks += trial.ticks
        self._seen = count = len(self.trials)
        due = (self.every_trials is not None and count >= self._next_trials) or (
            self.every_ticks is not None and self._ticks >= self._next_ticks
        )
        if due and count > 0:
            self.evaluations.append(Evaluation(after_trials=count, trial=self._greedy()))
            while self.every_trials is not None and self._next_trials <= count:
                self._next_trials += self.every_trials
            while self.every_ticks is not None and self._next_ticks <= self._ticks:
                self._next_ticks += self.every_ticks
        over_trials = self.budget_trials is not None and count >= self.budget_trials
        over_ticks = self.budget_ticks is not None and self._ticks >= self.budget_ticks
        return not (over_trials or over_ticks)

    def _greedy(self) -> Trial:
        observation, _ = self.eval_env.reset()
        done = False
        while not done:
            action, _ = self.model.predict(observation, deterministic=True)
            observation, _, terminated, truncated, _ = self.eval_env.step(action)
            done = terminated or truncated
        return self.eval_env.trials[-1]

    def final(self) -> None:
        """A last greedy trial after the final training trial, if none was walked there."""
        if not self.evaluations or self.evaluations[-1].after_trials != len(self.trials):
            self.evaluations.append(Evaluation(after_trials=len(self.trials), trial=self._greedy()))


def _recorders(make: Any, count: int, min_speed: float) -> tuple[list[TrialRecorder], list[Trial]]:
    """``count`` recorded environments appending to one shared trial list."""
    shared: list[Trial] = []
    recorders = []
    for _ in range(count):
        recorder = TrialRecorder(make(), min_speed_m_s=min_speed)
        recorder.trials = shared
        recorders.append(recorder)
    return recorders, shared


def _run(
    method: str,
    algorithm: type[SAC] | type[PPO],
    make: Any,
    *,
    seed: int,
    n_envs: int,
    hyperparameters: dict[str, Any],
    budget_trials: int | None,
    budget_ticks: int | None,
    every_trials: int | None,
    every_ticks: int | None,
    settings: dict[str, Any],
) -> RunResult:
    started = time.perf_counter()
    torch.set_num_threads(1)
    min_speed = min_speed_m_s("sim")
    recorders, trials = _recorders(make, n_envs, min_speed)
    eval_env = TrialRecorder(make(), min_speed_m_s=min_speed)
    eval_env.reset(seed=seed + 10_000)
    vec_env = DummyVecEnv([lambda r=r: r for r in recorders])  # type: ignore[misc]
    # A deep copy: SB3 writes into the policy_kwargs it is given.
    kwargs = copy.deepcopy(hyperparameters)
    model = algorithm("MlpPolicy", vec_env, seed=seed, device="cpu", verbose=0, **kwargs)
    budget = _Budget(
        trials,
        eval_env,
        budget_trials=budget_trials,
        budget_ticks=budget_ticks,
        every_trials=every_trials,
        every_ticks=every_ticks,
    )
    model.learn(total_timesteps=10**12, callback=budget)
    budget.final()
    return RunResult(
        method=method,
        seed=seed,
        budget_trials=budget_trials or len(trials),
        trials=tuple(trials),
        evaluations=tuple(budget.evaluations),
        wall_s=time.perf_counter() - started,
        settings={
            **settings,
            "budget": f"{budget_trials} trials"
            if budget_ticks is None
            else f"{budget_ticks / 1e6:g}M ticks",
            "hyperparameters": ZOO,
            "env steps": int(model.num_timesteps),
        },
    )


def option_discount(preset: str = "sim") -> float:
    """γ over a nominal half cycle of ``preset``'s walker, ``discount_per_step ** (T/2 / Δt)``."""
    walker = PoincareWalkerEnv(preset).walker
    ticks = float(walker.config["period_s"]) / 2 / walker.params["timestep_s"]
    return float(walker.config["discount_per_step"]) ** ticks


def run_sac_option(
    *, seed: int, budget_trials: int, hyperparameters: dict[str, Any] | None = None
) -> RunResult:
    """SAC on ``pmrl/PoincareWalker-v0`` (``sim``) for ``budget_trials`` trials;
    ``hyperparameters`` override the zoo's (for smoke tests)."""
    return _run(
        "sac",
        SAC,
        lambda: PoincareWalkerEnv("sim"),
        seed=seed,
        n_envs=1,
        hyperparameters={
            **SAC_OPTION,
            **(hyperparameters or {}),
            "replay_buffer_class": SemiMdpReplayBuffer,
        },
        budget_trials=budget_trials,
        budget_ticks=None,
        every_trials=EVALUATE_EVERY_TRIALS,
        every_ticks=None,
        settings={"zoo task": "Pendulum-v1", "discount": "per option, from info"},
    )


def run_ppo_option(
    *, seed: int, budget_trials: int, hyperparameters: dict[str, Any] | None = None
) -> RunResult:
    """PPO on ``pmrl/PoincareWalker-v0`` (``sim``) for ``budget_trials`` trials;
    ``hyperparameters`` override the zoo's (for smoke tests)."""
    gamma = option_discount("sim")
    return _run(
        "ppo",
        PPO,
        lambda: PoincareWalkerEnv("sim"),
        seed=seed,
        n_envs=PPO_ENVS,
        hyperparameters={**PPO_OPTION, "gamma": gamma, **(hyperparameters or {})},
        budget_trials=budget_trials,
        budget_ticks=None,
        every_trials=EVALUATE_EVERY_TRIALS,
        every_ticks=None,
        settings={"zoo task": "Pendulum-v1", "n_envs": PPO_ENVS, "gamma": round(gamma, 4)},
    )


def run_sac_biped(
    *,
    seed: int,
    budget_ticks: int,
    budget_trials: int | None = None,
    hyperparameters: dict[str, Any] | None = None,
) -> RunResult:
    """SAC on ``pmrl/Biped-v0`` (``sim``, torque control, frame skip 10) until ``budget_ticks``
    training ticks (or ``budget_trials`` trials). ``hyperparameters`` override the zoo's (for
    smoke tests)."""
    return _run(
        "sac-biped",
        SAC,
        lambda: BipedEnv("sim"),
        seed=seed,
        n_envs=1,
        hyperparameters={
            **SAC_BIPED,
            **(hyperparameters or {}),
            "replay_buffer_class": SemiMdpReplayBuffer,
        },
        budget_trials=budget_trials,
        budget_ticks=budget_ticks,
        every_trials=None,
        every_ticks=EVALUATE_EVERY_TICKS,
        settings={"zoo task": "BipedalWalker-v3", "discount": "per step, from info"},
    )
