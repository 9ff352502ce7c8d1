"""Requirements said as a phrase: the tools kept out of the way however the sentence is built.

The lexicon matches word sequences ("keep the tools away"). People build the sentence around the tools:
"Unused tools should be kept away from the spot", "Keep the drill and stuff away this time", "no other tools
lying on the board". The patterns of ``patterns/requirements.json`` read those, and :func:`requirement_mentions`
gives them with the lexicon's mentions, so every reader of requirements (the MES extractor, the clauses that
state MES, the check that a clause is only a requirement) sees the same ones.

Examples
--------
>>> from exeplan.vocabulary import words
>>> [m.value for m in requirement_mentions(words("Unused tools should be kept away from the spot."))]
['keep tools away']
>>> [m.value for m in requirement_mentions(words("drill slowly and keep the tools away"))]
['slowly', 'keep tools away']
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exeplan.planning.memo import memoised
from exeplan.planning.step_patterns import placeholders
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import LEXICON, Lexicon, Mention

PATTERNS = Path(__file__).resolve().parent / "patterns" / "requirements.json"
#: The requirement phrases the lexicon's word sequences cannot hold.
REQUIREMENTS = WordPatterns(PATTERNS, placeholders)


def requirement_mentions(toks: Sequence[str], lexicon: Lexicon = LEXICON) -> list[Mention]:
    """The requirements ``toks`` (lower-cased words) state: the lexicon's mentions and the phrases of the pattern
    file not inside one, in text order."""
    found = list(lexicon.find("req", list(toks)))
    taken = {i for m in found for i in range(m.start, m.end)}
    for m in _phrase_mentions(tuple(toks)):
        if not taken & set(range(m.start, m.end)):
            found.append(m)
            taken.update(range(m.start, m.end))
    return sorted(found, key=lambda m: m.start)


@memoised
def _phrase_mentions(toks: tuple[str, ...]) -> tuple[Mention, ...]:
    """The pattern file's requirement phrases in ``toks`` (the planner asks about a clause several times)."""
    return tuple(Mention("req", pattern["value"], " ".join(toks[start:end]), start, end)
                 for pattern, start, end in REQUIREMENTS.spans(toks))


__all__ = ["PATTERNS", "REQUIREMENTS", "requirement_mentions"]
