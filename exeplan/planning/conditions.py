"""World conditions: the clauses whose step the board decides.

People make steps conditional on the board ("if it's dirty, wipe it first", "drill unless there's a hole"),
ask for a check instead of an action ("make sure it's clean before you start", "confirm the spot is clean"),
or say the board already is so ("it's already clean, go right ahead"). The detector sees the step's keyword in
each; the annotation guide counts such a step only when the world makes the condition true. This component
marks those clauses (Matcher patterns in ``patterns/conditions.json``, each with sentences it must and must not
match); the step resolver (:func:`exeplan.planning.resolver.keep`) keeps a marked step only when the board the
writer sees lacks the step's effect.

Examples
--------
>>> conditional("if it is dirty, wipe it with the cloth")
True
>>> conditional("wipe it with the cloth")
False
>>> from exeplan.world import World
>>> needed("CleanSpot", "center", World())  # a clean spot needs no conditional clean
False
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Final

from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import CLEAN, DRILL, INSTALL
from exeplan.world import World

PATTERNS = Path(__file__).resolve().parent / "patterns" / "conditions.json"
#: The condition, check, precondition and "already so" patterns.
CONDITIONS = WordPatterns(PATTERNS)


#: Which board decides a conditional step: the board the writer sees, or the board as the steps before it
#: leave it (a pattern's ``"board"``).
AS_GIVEN: Final = "as given"
BEFORE_THE_STEP: Final = "before the step"


def _conditions(clause: str) -> list[dict[str, Any]]:
    """The condition patterns a clause matches (a timing pattern only with a condition); none when it concedes
    ("even if it looks ok": asked anyway)."""
    found = [] if concedes(clause) else CONDITIONS.matches(clause)
    return found if any(p.get("kind") != "timing" for p in found) else []


def concedes(clause: str) -> bool:
    """Whether a clause asks for its step whatever the board ("even if it looks ok", "anyway", "just to be sure")."""
    return any(p.get("kind") == "concession" for p in CONDITIONS.matches(clause))


def conditional(clause: str) -> bool:
    """Whether a clause makes its step depend on the board (a condition, a check, "already so").

    >>> conditional("clean the center even if it looks ok")
    False
    """
    return bool(_conditions(clause))


def deciding_board(clause: str) -> str | None:
    """Which board decides the clause's step (:data:`AS_GIVEN` or :data:`BEFORE_THE_STEP`), None when the
    clause is no condition.

    >>> deciding_board("clean up if needed"), deciding_board("it's already clean"), deciding_board("clean it")
    ('before the step', 'as given', None)
    >>> deciding_board("afterwards it should be clean"), deciding_board("clean it afterwards")
    ('before the step', None)
    """
    found = _conditions(clause)
    if not found:
        return None
    after = any(p.get("board") == BEFORE_THE_STEP or p.get("kind") == "timing" for p in found)
    return BEFORE_THE_STEP if after else AS_GIVEN


def needed(subgoal: str, spot: str, world: World) -> bool:
    """Whether the board lacks the effect of ``subgoal`` at ``spot``: a dirty spot needs a clean, a spot without
    a hole a drill, a spot without a screw an install."""
    state = world.spots[spot]
    return {CLEAN: state.dirty, DRILL: not state.hole, INSTALL: not state.screw}.get(subgoal, True)


__all__ = ["AS_GIVEN", "BEFORE_THE_STEP", "CONDITIONS", "PATTERNS", "concedes", "conditional", "deciding_board",
           "needed"]
