"""CMA-ES baselines on ``pmrl/PoincareWalker-v0``: black-box search over a tiny policy, one trial
per candidate evaluation (the ``cma`` package).

Two policies of the section state x = (d, ḋ):

- ``"constant"``: u = b, 2 parameters (the same offsets at every section);
- ``"linear"``: u = K x̃ + b with x̃ = x / (0.2 m, 1 m/s), the learner's grid half-extent, so
  that K's entries are in rad like b's; 6 parameters.

The fitness of a candidate is minus its trial's return (the sum of the options' rewards, as
``pmrl.train`` counts it); after each generation the distribution's mean is the greedy policy,
walked once as an evaluation (not counted as a training trial).
"""

from __future__ import annotations

import time
from typing import Any

import cma
import numpy as np
from numpy.typing import NDArray

from pmrl.baselines.recorder import Trial, TrialRecorder
from pmrl.baselines.runs import Evaluation, RunResult
from pmrl.baselines.success import min_speed_m_s
from pmrl.envs.poincare import PoincareWalkerEnv

POLICIES = ("constant", "linear")
"""The policy families."""
STATE_SCALE = np.array([0.2, 1.0])
"""x̃ = x / STATE_SCALE: the learner's state grid half-extent (d in m, ḋ in m/s)."""
INITIAL_STEP_SIZE_RAD = 0.1
"""CMA-ES σ₀, rad: the learner's initial exploration σ (0.1 + 0.01, §II-F)."""


def policy_action(
    policy: str, params: NDArray[np.float64], x: NDArray[np.float64], actions: int
) -> NDArray[np.float64]:
    """The action of ``policy`` with parameters ``params`` at state ``x`` [rad]."""
    if policy == "constant":
        return params.copy()
    gain = params[: actions * 2].reshape(actions, 2)
    return gain @ (x / STATE_SCALE) + params[actions * 2 :]


def run_episode(
    env: TrialRecorder, policy: str, params: NDArray[np.float64], actions: int
) -> Trial:
    """One trial of the policy on ``env`` (deterministic start); returns its record."""
    x, _ = env.reset()
    done = False
    while not done:
        x, _, terminated, truncated, _ = env.step(policy_action(policy, params, x, actions))
        done = terminated or truncated
    return env.trials[-1]


def run_cmaes(
    policy: str,
    *,
    seed: int,
    budget_trials: int,
    preset: str = "sim",
) -> RunResult:
    """CMA-ES on ``policy`` for ``budget_trials`` training trials (the last generation may be
    cut short), seeded with ``seed`` (the ``cma`` seed is ``seed + 1``: ``cma`` takes 0 as "no
    seed"). Note that ``cma`` draws from numpy's global generator, which it seeds."""
    if policy not in POLICIES:
        raise ValueError(f"policy = {policy!r}: expected one of {list(POLICIES)}")
    if budget_trials < 1:
        raise ValueError(f"budget_trials = {budget_trials!r}: expected at least 1 trial")
    started = time.perf_counter()
    min_speed = min_speed_m_s(preset)
    problem = PoincareWalkerEnv(preset)
    train_env = TrialRecorder(problem, min_speed_m_s=min_speed)
    eval_env = TrialRecorder(PoincareWalkerEnv(preset), min_speed_m_s=min_speed)
    train_env.reset(seed=seed)
    eval_env.reset(seed=seed)
    low, high = problem.action_low, problem.action_high
    actions = low.size
    dimension = actions if policy == "constant" else 3 * actions
    options: dict[str, Any] = {"seed": seed + 1, "verbose": -9, "verb_log": 0, "verb_disp": 0}
    if policy == "constant":
        options["bounds"] = [low.tolist(), high.tolist()]
    strategy = cma.CMAEvolutionStrategy(np.zeros(dimension), INITIAL_STEP_SIZE_RAD, options)
    evaluations: list[Evaluation] = []
    while len(train_env.trials) < budget_trials:
        candidates = strategy.ask()
        candidates = candidates[: budget_trials - len(train_env.trials)]
        fitness = [
            -run_episode(train_env, policy, np.asarray(c), actions).trial_return for c in candidates
        ]
        if len(candidates) == strategy.popsize:
            strategy.tell(candidates, fitness)
        mean = np.asarray(strategy.result.xfavorite)
        greedy = run_episode(eval_env, policy, mean, actions)
        evaluations.append(Evaluation(after_trials=len(train_env.trials), trial=greedy))
    return RunResult(
        method="cmaes-const" if policy == "constant" else "cmaes-linear",
        seed=seed,
        budget_trials=budget_trials,
        trials=tuple(train_env.trials),
        evaluations=tuple(evaluations),
        wall_s=time.perf_counter() - started,
        settings={
            "policy": policy,
            "parameters": dimension,
            "popsize": strategy.popsize,
            "sigma0_rad": INITIAL_STEP_SIZE_RAD,
            "x0": "zeros (the nominal pattern)",
            "fitness": "minus the trial's return",
            "cma": cma.__version__,
        },
    )
