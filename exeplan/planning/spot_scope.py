"""Spot scope: which steps a stated spot speaks for (the MES extractor's ``loc``, GUIDE "mes").

A spot is said once and meant for several steps in three ways people write:

1. **a heading** before a colon: "ctr: clean, drill, then screw", "Sequence for bottom-right: 1. ...",
   "Upper right: clean it first, then drill": every step after it;
2. **a description of the board** that names the state a step changes: "The middle is dirty and has no hole.
   Clean it, then drill." speaks of the clean (dirty) and of the drill (no hole), not of a later install
   (the states are the patterns of ``patterns/states.json``);
3. **the subject of coordinated passives**: "Bottom right should be drilled and then cleaned up" (the spot is
   the subject of the first participle and the second has none of its own; not "..., then clean it", whose
   spot is only referred to, nor "Bottom right is dirty, so clean it, then drill", whose spot is a
   description's).

The resolver has already given every step the spot it runs at (:func:`~exeplan.planning.resolver.mention_spots`);
this component decides where the text *states* it, which is what ``mentioned_mes`` reports.

Examples
--------
>>> described_steps("The middle is dirty and it has no hole.") == {"CleanSpot", "DrillHole"}
True
>>> heading("top right: clean, drill, then screw")
('upper-right', 'top right')
>>> heading("Here is what to do: clean the center") is None
True
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from exeplan.planning.repairs import corrected
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import DRILL, INSTALL, LEXICON, words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "states.json"
#: The board states a description may name, each the precondition of one step.
STATES = WordPatterns(PATTERNS)
#: Words that refer to a spot already said: a step with one has its spot referred to, not stated.
_REFERRING: frozenset[str] = frozenset({"it", "there", "them", "that", "this", "same", "one"})


@dataclass(frozen=True, slots=True)
class ScopedStep:
    """A kept step as the scope rules see it: its sub-goal, its clauses (its own first), where it was
    mentioned and the spot it runs at."""

    subgoal: str
    texts: tuple[str, ...]
    position: int
    sentence: int
    spot: str | None


@lru_cache(maxsize=1 << 16)
def described_steps(text: str) -> frozenset[str]:
    """The sub-goals whose precondition a clause describes ("dirty": CleanSpot; "no hole": DrillHole; "has
    the hole": InstallScrew, unless it also says there is none)."""
    found = {p["state"] for p in STATES.matches(text)}
    if DRILL in found:
        found.discard(INSTALL)
    return frozenset(found)


@lru_cache(maxsize=1 << 16)
def spot_phrase(text: str) -> tuple[str, str] | None:
    """``(spot, its words)`` when a clause names exactly one spot (after self-repairs and contrasts: "same
    as at the center, but at the upper right" names the upper right)."""
    toks = words(text)
    mentions = corrected(LEXICON.find("spot", toks), toks)
    if len({m.value for m in mentions}) != 1:
        return None
    m = mentions[0]
    return m.value, " ".join(toks[m.start:m.end])


@lru_cache(maxsize=1 << 16)
def heading(text: str) -> tuple[str, str] | None:
    """The spot of a heading before a colon ("Sequence for bottom-right: 1.", "ctr: clean"): the part before the
    first colon names one spot and no step, and what follows is no description of the board."""
    head, colon, rest = text.partition(":")
    if not colon or LEXICON.find("subgoal", head):
        return None
    # "Center spot: dirty, no hole." describes the board (rule 2); "Middle spot: it's dirty so clean it first"
    # heads the steps, the description is the reason of the first.
    if described_steps(rest) and not _asks_a_step(rest):
        return None
    return spot_phrase(head)


def _asks_a_step(text: str) -> bool:
    """Whether a text asks for a step beside describing the board: a step verb of the lexicon in its imperative
    or base form ("so clean it first", "then drill"), not only the state words ("dirty", "no hole")."""
    from exeplan.planning.step_patterns import step_keywords

    verbs = step_keywords()
    ws = words(text)
    return any(w in verbs and not w.endswith(("ed", "ing", "y")) and (i == 0 or ws[i - 1] not in _STATE_BEFORE)
               for i, w in enumerate(ws))


#: Words before an adjective of state, not an imperative: "is clean", "looks clean", "not clean".
_STATE_BEFORE = frozenset({"is", "s", "are", "was", "looks", "look", "be", "been", "seems", "seem", "very", "not",
                           "already", "quite", "pretty", "a", "no", "has", "have"})


def _passive(text: str) -> tuple[str, str] | None:
    """The spot a passive clause has as its subject ("Bottom right should be drilled"), with nothing but the
    verb's auxiliaries between them."""
    toks = words(text)
    spots, steps = LEXICON.find("spot", toks), LEXICON.find("subgoal", toks)
    if not spots or not steps or not _participle(toks[steps[0].start]) or spots[0].end > steps[0].start:
        return None
    if not set(toks[spots[0].end:steps[0].start]) <= _AUXILIARIES:
        return None
    return spot_phrase(" ".join(toks[:steps[0].start]))


def _participle(word: str) -> bool:
    return word.endswith(("ed", "en")) or word in {"swept", "bored"}


#: What stands between a passive's subject and its participle ("should be", "needs to be", "has been").
_AUXILIARIES = frozenset({"spot", "should", "must", "needs", "need", "has", "have", "to", "be", "been", "is", "gets",
                          "get", "will", "can"})


def scoped_spots(steps: Sequence[ScopedStep], mentions: Sequence[tuple[int, str]]) -> list[str | None]:
    """For each step that states no spot, the words of the spot a heading, a description or a subject states
    for it (rules 1-3, in that order), else None. ``mentions`` are ``(sentence index, clause)`` of the clauses
    the instruction's steps were found in, the merged and described ones too (a heading speaks for the steps
    of its sentence and of the sentences after it; a description for the steps at its spot wherever it
    stands). Whole sentences are not read as descriptions: "Drill the center, it's dusty" states the drill's
    spot, and reading it for the clean too costs more than it finds.

    >>> steps = [ScopedStep("CleanSpot", ("So clean it first.",), 1, 1, "center"),
    ...          ScopedStep("InstallScrew", ("Then put a screw in.",), 3, 3, "center")]
    >>> scoped_spots(steps, [(0, "The middle is dirty and it has no hole."), (1, "So clean it first.")])
    ['middle', None]
    """
    headings = sorted((sentence, h) for sentence, text in mentions if (h := heading(text)) is not None)
    described = [(p, described_steps(text)) for _, text in mentions if (p := spot_phrase(text)) is not None]
    by_position = sorted(steps, key=lambda s: s.position)
    out: list[str | None] = []
    for step in steps:
        if any(spot_phrase(t) is not None for t in step.texts):
            out.append(None)  # the step states its own spot
            continue
        head = [h for sentence, h in headings if sentence <= step.sentence and h[0] == step.spot]
        desc = [p for p, subs in described if step.subgoal in subs and p[0] == step.spot]
        k = by_position.index(step)
        before = by_position[k - 1] if k else None
        own = words(step.texts[-1] if step.texts else "")  # a step's own clause is its last (merged ones first)
        steps_named = LEXICON.find("subgoal", own)
        coordinated = (before is not None and before.sentence == step.sentence and not _REFERRING & set(own)
                       and bool(steps_named) and _participle(own[steps_named[0].start]))
        subject = next((p for t in before.texts if (p := _passive(t)) is not None), None) if coordinated else None
        found = (head[-1] if head else desc[0] if desc else
                 subject if subject is not None and subject[0] == step.spot else None)
        out.append(found[1] if found else None)
    return out


__all__ = ["PATTERNS", "STATES", "ScopedStep", "described_steps", "heading", "scoped_spots", "spot_phrase"]
