"""AMT-shaped identifiers: HITId / HITTypeId / AssignmentId (30 upper-case alphanumerics, starting
with a digit, as AMT writes them) and WorkerId ("A" and 12-13 more), unique within a run.

Examples
--------
>>> import numpy as np
>>> ids = IdFactory(np.random.default_rng(0))
>>> h = ids.hit_id(); len(h), h[0].isdigit(), h.isupper()
(30, True, True)
>>> w = ids.worker_id(); w[0], 13 <= len(w) <= 14
('A', True)
"""

from __future__ import annotations

import string
from typing import Final

import numpy as np

_ALNUM: Final = string.digits + string.ascii_uppercase
_FIRST: Final = "123"  # AMT's 30-character ids start with 1, 2 or 3


class IdFactory:
    """Draws unique AMT-shaped ids from a generator."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self._seen: set[str] = set()

    def _draw(self, first: str, length: int) -> str:
        while True:
            idx = self.rng.integers(len(_ALNUM), size=length - 1)
            value = first + "".join(_ALNUM[i] for i in idx)
            if value not in self._seen:
                self._seen.add(value)
                return value

    def hit_id(self) -> str:
        return self._draw(_FIRST[int(self.rng.integers(len(_FIRST)))], 30)

    assignment_id = hit_id
    hit_type_id = hit_id

    def worker_id(self) -> str:
        return self._draw("A", 13 + int(self.rng.integers(2)))
