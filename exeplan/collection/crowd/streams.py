"""The simulated crowd's independent random streams, one per product.

The crowd and the lab set draw from streams of their own (``SeedSequence([seed, stream])``), so that the lab
set does not change with the crowd's size. Both :mod:`~exeplan.collection.crowd.simulate` and
:mod:`~exeplan.collection.crowd.lab` read the numbers here, which keeps the two modules free of a cycle.

>>> stream_rng(7, STREAM_LAB).integers(100) == stream_rng(7, STREAM_LAB).integers(100)
np.True_
"""

from __future__ import annotations

from typing import Final

import numpy as np

STREAM_CROWD: Final = 0
STREAM_LAB: Final = 1


def stream_rng(seed: int, stream: int) -> np.random.Generator:
    """The generator of ``stream`` for ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([seed, stream]))
