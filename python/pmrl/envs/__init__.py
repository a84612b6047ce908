"""Gymnasium environments of the pmrl biped (the optional extra ``pmrl[gym]``).

- ``pmrl/PoincareWalker-v0`` (:class:`PoincareWalkerEnv`): the paper's problem, one step per
  half cycle (option), observation (d, ḋ), action the via-point offsets.
- ``pmrl/Biped-v0`` (:class:`BipedEnv`): the same plant and reward at the tick level, action
  joint torques or PD targets.
- :class:`EnvWalker`: the option-level environment seen through the walker seam of
  ``pmrl.trainer``, so that ``pmrl.train(config, walker=EnvWalker(env))`` runs the SMDP learner
  on it.

Importing this module registers both ids with Gymnasium; ``import pmrl`` alone imports neither
Gymnasium nor this module. Gymnasium 1.x no longer loads plugins from entry points, so either
``import pmrl.envs`` before ``gymnasium.make("pmrl/PoincareWalker-v0")``, or let Gymnasium import
it: ``gymnasium.make("pmrl.envs:pmrl/PoincareWalker-v0")``.
"""

from __future__ import annotations

import gymnasium

from pmrl.envs.adapter import EnvWalker
from pmrl.envs.biped import BipedEnv
from pmrl.envs.poincare import PoincareWalkerEnv

ENV_IDS = {
    "pmrl/PoincareWalker-v0": "pmrl.envs.poincare:PoincareWalkerEnv",
    "pmrl/Biped-v0": "pmrl.envs.biped:BipedEnv",
}
"""The registered ids and their entry points."""


def register_envs() -> None:
    """Registers every id of :data:`ENV_IDS` with Gymnasium (again is a no-op)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


register_envs()

__all__ = ["BipedEnv", "ENV_IDS", "EnvWalker", "PoincareWalkerEnv", "register_envs"]
