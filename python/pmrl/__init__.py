"""pmrl: Poincaré-map-based reinforcement learning for biped walking (Morimoto et al.).

The public API is re-exported here; the native parts live in :mod:`pmrl._core`, which users
never need to import directly.
"""

from pmrl._core import RFWR, __version__
from pmrl._fields import ConfigError
from pmrl.config import PRESETS, Config, TrialConfig, load_config
from pmrl.learner import LearnStep, PoincareLearner, SectionTransition
from pmrl.learner_config import LearnerConfig
from pmrl.schedules import LinearDecaySigma

__all__ = [
    "RFWR",
    "__version__",
    "PRESETS",
    "Config",
    "ConfigError",
    "LearnStep",
    "LearnerConfig",
    "LinearDecaySigma",
    "PoincareLearner",
    "SectionTransition",
    "TrialConfig",
    "load_config",
]
