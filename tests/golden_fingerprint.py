"""A learner-independent fingerprint of the simulated walking physics, compared bit for bit by
tests/test_golden_walker.py against tests/data/golden_walker.json (recorded once, from the
physics the learning study runs on, by scripts/record_golden.py).

Each walker trial resets with a seed and runs options whose actions come from a seeded numpy
generator: some near a constant action that walks, some that fall (u = 0 and random offsets over
the learner's whole action box). Every float is stored as ``float.hex`` so equality is exact.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import pmrl

RESET_SEEDS = (0, 1, 2)
"""Walker reset seeds of every action plan."""

MAX_OPTIONS = 40
"""Options per trial at most (a 15 s `sim` trial has about 33)."""

ACTION_PLANS: dict[str, dict[str, tuple[str, list[float], list[float]]]] = {
    # plan name -> (kind, centre or low, spread or high) per preset; action boxes are the
    # presets' learner clips (sim ±0.6 rad, robot knee [-0.3, 0.6] rad).
    "sim": {
        "walks": ("normal", [0.5, 0.0], [0.03, 0.03]),
        "zero": ("normal", [0.0, 0.0], [0.0, 0.0]),
        "box": ("uniform", [-0.6, -0.6], [0.6, 0.6]),
    },
    "robot": {
        "walks": ("normal", [0.1], [0.003]),
        "zero": ("normal", [0.0], [0.0]),
        "box": ("uniform", [-0.3], [0.6]),
    },
}

PLANT_STEPS = 3000
"""`BipedSim.step_pd_many` steps of the plant fingerprint."""


def _hex(values: Any) -> list[str]:
    return [float(v).hex() for v in np.ravel(values)]


def _result(result: Any) -> dict[str, Any]:
    return {
        "x": _hex(result.x),
        "reward": float(result.reward).hex(),
        "discounted_reward": float(result.discounted_reward).hex(),
        "discount": float(result.discount).hex(),
        "ticks": int(result.ticks),
        "fell": bool(result.fell),
        "timed_out": bool(result.timed_out),
        "steps": int(result.steps),
        "hip_position": _hex(result.hip_position),
    }


def walker_fingerprint(preset: str) -> dict[str, list[dict[str, Any]]]:
    """For every action plan and reset seed of ``preset``: the reset's and each option's
    results, until the trial ends or :data:`MAX_OPTIONS`."""
    # The walker presets declared in Rust (the robot's with §IV's survival reward, as recorded),
    # not the TOML presets, whose learning choices (the robot's eq. 12 reward) may change.
    walker = pmrl.Walker(preset={"sim": "simulation", "robot": "robot"}[preset])
    out: dict[str, list[dict[str, Any]]] = {}
    for plan, (kind, a, b) in ACTION_PLANS[preset].items():
        for seed in RESET_SEEDS:
            rng = np.random.default_rng([seed, len(plan)])
            results = [_result(walker.reset(seed))]
            for _ in range(MAX_OPTIONS):
                if kind == "normal":
                    u = rng.normal(a, b)
                else:
                    u = rng.uniform(a, b)
                result = walker.run_option(u)
                results.append(_result(result))
                if result.done:
                    break
            out[f"{plan}/{seed}"] = results
    return out


def plant_fingerprint() -> dict[str, list[str]]:
    """:data:`PLANT_STEPS` PD steps of a standing `BipedSim` tracking seeded random targets
    (it shuffles in double support, knees within [-0.31, 0.28] rad, inside the joint
    limits), every 100th state row."""
    rng = np.random.default_rng(7)
    sim = pmrl.BipedSim()
    q0, _ = sim.state()
    targets = q0[2:] + rng.normal(0.0, 0.3, size=(PLANT_STEPS, 4)).cumsum(axis=0) * 0.015
    states = sim.step_pd_many(targets, kp=[4.0, 9.0, 4.0, 9.0], kd=0.1)
    return {"every_100th_state": _hex(states[::100]), "last_state": _hex(states[-1])}


def fingerprint() -> dict[str, Any]:
    """The whole fingerprint, as stored in tests/data/golden_walker.json."""
    return {
        "walker": {preset: walker_fingerprint(preset) for preset in ACTION_PLANS},
        "biped_sim": plant_fingerprint(),
    }
