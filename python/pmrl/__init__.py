"""pmrl: Poincaré-map-based reinforcement learning for biped walking (Morimoto et al.).

The public API is re-exported here; the native parts live in :mod:`pmrl._core`, which users
never need to import directly.
"""

from pmrl._core import RFWR, __version__

__all__ = ["RFWR", "__version__"]
