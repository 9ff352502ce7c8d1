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
from exeplan.vocabulary import LEXICON, SUBGOALS, words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "repeats.json"
#: The frames of a clause that asks for the steps before it again.
REPEATS = WordPatterns(PATTERNS)


#: The spot a step up or down the board's right side reaches from another (the upper right above the bottom right).
_ON_THE_RIGHT: dict[str, dict[str, str]] = {"down": {"upper-right": "bottom-right"},
                                            "up": {"bottom-right": "upper-right"}}


def asks_to_repeat(text: str) -> bool:
    """Whether a clause asks for the steps before it again at a spot it names (or points to from another: "the one
    below it")."""
    if LEXICON.find("subgoal", text):
        return False
    kinds = {p.get("kind") for p in REPEATS.matches(text)}
    if "comparison" in kinds or not kinds - {"relative spot"}:
        return False  # ("same way you did at bottom right": a comparison)
    return bool(LEXICON.find("spot", text)) or "relative spot" in kinds


def repeat_texts(text: str, said_before: Sequence[str]) -> list[str]:
    """The repeat ``text`` once per spot it asks for, each naming that spot alone: every spot it names ("then do the
    same on the upper right and bottom right ones": two), or the spot a relative phrase points to from the last spot
    named in ``said_before`` ("do the one below it too" after the upper right: the bottom right, named after it).
    Empty when it points to no spot one can tell.

    >>> repeat_texts("then do the same on the upper right and bottom right ones", [])
    ['then do the same on the upper right ones', 'then do the same on the bottom right ones']
    >>> repeat_texts("do the one below it too", ["clean upper right with the sweeper."])
    ['do the one below it too (the bottom right)']
    """
    ws = words(text)
    found = LEXICON.find("spot", ws)
    spots = list(dict.fromkeys(m.value for m in found))
    if len(spots) == 1:
        return [text]
    if len(spots) > 1:
        out = []
        for spot in spots:
            drop = {k for m in found if m.value != spot for k in range(m.start, m.end)}
            # (with the "and" / "or" that joined a dropped spot)
            drop |= {k for k in range(len(ws)) if ws[k] in ("and", "or") and (k - 1 in drop or k + 1 in drop)}
            out.append(" ".join(w for k, w in enumerate(ws) if k not in drop))
        return out
    before = [m.value for t in said_before for m in LEXICON.find("spot", t)]
    for p in REPEATS.matches(text):
        reached = _ON_THE_RIGHT.get(str(p.get("direction")), {}).get(before[-1]) if before else None
        if p.get("kind") == "relative spot" and reached is not None:
            return [f"{text} (the {reached.replace('-', ' ')})"]
    return []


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
        rows = [(text, label, neg)]
        repeats = repeat_texts(text, out[0]) if label not in SUBGOALS and (since or recalled) and asks_to_repeat(
            text) else []
        if repeats:
            # the steps said before, else those of earlier work recalled ("Remember the screw you put in on
            # the bottom right? Do the same in the middle."), once per spot the repeat asks for
            rows = [(at, sub, False) for at in repeats for sub in (since or recalled)]
            since = []
        elif label in SUBGOALS and not neg:
            since.append(label)
        named = list(dict.fromkeys(m.value for m in LEXICON.find("subgoal", text)))
        if named and not neg:
            recalled = named
        for row_text, row_label, row_neg in rows:
            for column, value in zip(out, (row_text, row_label, sentence, row_neg), strict=True):
                column.append(value)  # type: ignore[attr-defined]
    return out


__all__ = ["PATTERNS", "REPEATS", "asks_to_repeat", "repeat_texts", "with_repeats"]
