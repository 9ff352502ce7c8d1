"""Repeats: a clause that asks for the steps just said again, at another spot.

"Drill the center. Then do the same on the upper right", "Repeat that on the bottom right one", "same again for
the middle": the clause names no step of its own (the detector reads it as Other) and stands for the steps named
before it, done at the spot it names (GUIDE: a reference to earlier work means its steps). The frames are the
Matcher patterns of ``patterns/repeats.json``. A repeat that names no spot adds nothing this component can place
(a step done twice at one spot is the "again" of the step resolver), so it is left alone.

Examples
--------
>>> with_repeats(["Drill the center.", "Then do the same on the upper right."], ["DrillHole", "Other"], [0, 1],
...              [False, False])[:2]
(['Drill the center.', 'Then do the same on the upper right.'], ['DrillHole', 'DrillHole'])
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import LEXICON, SUBGOALS

PATTERNS = Path(__file__).resolve().parent / "patterns" / "repeats.json"
#: The frames of a clause that asks for the steps before it again.
REPEATS = WordPatterns(PATTERNS)


def asks_to_repeat(text: str) -> bool:
    """Whether a clause asks for the steps before it again at a spot it names."""
    if not LEXICON.find("spot", text) or LEXICON.find("subgoal", text):
        return False
    kinds = {p.get("kind") for p in REPEATS.matches(text)}
    return bool(kinds) and "comparison" not in kinds  # ("same way you did at bottom right": a comparison)


def with_repeats(texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int], negated: Sequence[bool]
                 ) -> tuple[list[str], list[str], list[int], list[bool]]:
    """The clauses with each repeat (:func:`asks_to_repeat`, labelled Other) standing for the steps named since the
    previous repeat, in their order, each stated by the repeat's words (so its spot is the repeat's).

    Parameters
    ----------
    texts, labels, sentences, negated : sequence
        One instruction's clauses in text order: texts, sub-goal labels, sentence indices and negation flags.

    Returns
    -------
    tuple of lists
        The four columns with the repeats' steps in place of each repeat clause.
    """
    out: tuple[list[str], list[str], list[int], list[bool]] = ([], [], [], [])
    since: list[str] = []  # the steps named since the last repeat
    recalled: list[str] = []  # the steps the last clause with step words names, a step or not
    for text, label, sentence, neg in zip(texts, labels, sentences, negated, strict=True):
        rows = [(label, neg)]
        if label not in SUBGOALS and (since or recalled) and asks_to_repeat(text):
            # the steps said before, else those of earlier work recalled ("Remember the screw you put in on
            # the bottom right? Do the same in the middle.")
            rows = [(sub, False) for sub in (since or recalled)]
            since = []
        elif label in SUBGOALS and not neg:
            since.append(label)
        named = list(dict.fromkeys(m.value for m in LEXICON.find("subgoal", text)))
        if named and not neg:
            recalled = named
        for row_label, row_neg in rows:
            for column, value in zip(out, (text, row_label, sentence, row_neg), strict=True):
                column.append(value)  # type: ignore[attr-defined]
    return out


__all__ = ["PATTERNS", "REPEATS", "asks_to_repeat", "with_repeats"]
