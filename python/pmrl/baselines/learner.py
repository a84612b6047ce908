"""pmrl's own SMDP learner as a row of the comparison: ``pmrl.train``'s trials, run through the
option-level environment so that the same recorder counts them.

The loop is ``pmrl.train``'s without its files: the same σ schedule, walker reset seeds and
exploration generator, through :func:`pmrl.trainer.run_trial` on an
:class:`~pmrl.envs.EnvWalker` (which gives the same trials as ``pmrl.Walker``, bit for bit), a
greedy trial every ``evaluate_every`` trials and the preset's policy rollback after each
(:func:`pmrl.trainer.apply_policy_rollback`).
"""

from __future__ import annotations

import time

import numpy as np

from pmrl.baselines.recorder import TrialRecorder
from pmrl.baselines.runs import Evaluation, RunResult
from pmrl.baselines.success import min_speed_m_s
from pmrl.config import load_config
from pmrl.envs.adapter import EnvWalker
from pmrl.envs.poincare import PoincareWalkerEnv
from pmrl.learner import PoincareLearner
from pmrl.trainer import apply_policy_rollback, reset_seed, run_trial

EVALUATE_EVERY = 5
"""Greedy trials after every this many training trials (issue 14's greedy curve)."""


def run_learner(
    *, seed: int, budget_trials: int, preset: str = "sim", evaluate_every: int = EVALUATE_EVERY
) -> RunResult:
    """``budget_trials`` trials of the preset's learner seeded ``seed``, as ``pmrl.train`` with
    ``trial.seed = seed`` and ``trial.n_trials = budget_trials`` would run them."""
    if budget_trials < 1:
        raise ValueError(f"budget_trials = {budget_trials!r}: expected at least 1 trial")
    started = time.perf_counter()
    config = load_config(preset, {"trial.seed": seed, "trial.n_trials": budget_trials})
    min_speed = min_speed_m_s(preset)
    train_env = TrialRecorder(PoincareWalkerEnv(preset), min_speed_m_s=min_speed)
    eval_env = TrialRecorder(PoincareWalkerEnv(preset), min_speed_m_s=min_speed)
    learner = PoincareLearner(config.learner)
    rng = np.random.default_rng(seed)
    evaluations: list[Evaluation] = []
    for trial in range(1, budget_trials + 1):
        run_trial(
            EnvWalker(train_env),
            learner,
            seed=reset_seed(seed, trial),
            sigma=config.schedule(trial),
            rng=rng,
        )
        if trial % evaluate_every == 0 or trial == budget_trials:
            run_trial(EnvWalker(eval_env), learner, seed=reset_seed(seed, trial, evaluation=True))
            greedy = eval_env.trials[-1]
            restored = apply_policy_rollback(
                learner,
                success=greedy.success,
                trial_return=greedy.trial_return,
                best=max(
                    (e.trial.trial_return for e in evaluations if e.trial.success), default=None
                ),
                margin=config.trial.rollback_margin,
            )
            if restored and trial == budget_trials:  # the final policy is the restored one
                run_trial(
                    EnvWalker(eval_env), learner, seed=reset_seed(seed, trial, evaluation=True)
                )
            evaluations.append(Evaluation(after_trials=trial, trial=eval_env.trials[-1]))
    return RunResult(
        method="pmrl",
        seed=seed,
        budget_trials=budget_trials,
        trials=tuple(train_env.trials),
        evaluations=tuple(evaluations),
        wall_s=time.perf_counter() - started,
        settings={
            "preset": preset,
            "learner": "the preset's [learner], [schedule] and policy rollback "
            f"(trial.rollback_margin = {config.trial.rollback_margin:g})",
        },
    )
