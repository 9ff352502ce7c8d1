"""The simulated crowd's independent random streams, one per product.

The crowd, the lab set and the crowd's writing styles draw from streams of their own
(``SeedSequence([seed, stream])``), so that the lab set does not change with the crowd's size and the crowd
does not change with its styles (only the styled answers do). Both :mod:`~exeplan.collection.crowd.simulate` and
:mod:`~exeplan.collection.crowd.lab` read the numbers here, which keeps the two modules free of a cycle.

>>> stream_rng(7, STREAM_LAB).integers(100) == stream_rng(7, STREAM_LAB).integers(100)
np.True_
"""

from __future__ import annotations

from typing import Final

import numpy as np

STREAM_CROWD: Final = 0
STREAM_LAB: Final = 1
#: The writing styles of :mod:`~exeplan.collection.crowd.styles`: which workers have one, which answers are
#: styled and everything a styled answer draws, so that the rest of the crowd is the same with or without them.
STREAM_STYLES: Final = 2


def stream_rng(seed: int, stream: int) -> np.random.Generator:
    """The generator of ``stream`` for ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([seed, stream]))
