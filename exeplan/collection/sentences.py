"""A simple, deterministic sentence splitter for the corpus store.

The annotation stage parses properly (spaCy); this splitter only fixes the ``sentences`` table's
units so that the store, the simulated crowd's gold and the export agree on sentence indices.
Rule: a sentence ends at ``.``, ``!`` or ``?`` (runs of them too) followed by white space, or at a
line break; sentences are stripped and empty ones dropped.

Examples
--------
>>> split_sentences("Drill a hole. Then clean the dust!\\nThanks")
['Drill a hole.', 'Then clean the dust!', 'Thanks']
>>> split_sentences("Use the 2.5 mm bit... then stop.")
['Use the 2.5 mm bit...', 'then stop.']
"""

from __future__ import annotations

import re

_BOUNDARY = re.compile(r"(?<=[.!?])\s+|\s*[\r\n]+\s*")


def split_sentences(text: str) -> list[str]:
    """Split ``text`` into sentences (see the module docstring for the rule)."""
    return [s.strip() for s in _BOUNDARY.split(text) if s and s.strip()]
