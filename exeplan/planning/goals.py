"""Goal statements: a wish for a state of the board asks for the step that makes it.

People who describe the outcome rather than the steps wish ("I'd love the center spotless"), hope ("I hope the
upper right gets a hole") or evaluate ("it would be great if the bottom right had a screw"). The detector,
trained on a crowd that writes steps, reads such a clause as a statement of state or as chit-chat, and the
statement check would veto it; the annotation guide counts the wished state's step. This component finds the
frames (Matcher patterns in ``patterns/goals.json``, each with sentences it must and must not match) over a
clause and the clause before it in its sentence, since the parser often cuts the frame off ("Would be lovely |
if the middle was clean").

Examples
--------
>>> wished_step("", "I'd love the center spotless.")
'CleanSpot'
>>> wished_step("It would be great", "if the top right had a hole")
'DrillHole'
>>> wished_step("", "the center is clean already") is None
True
>>> wished_step("", "so the hole is ready for a screw later") is None
True
"""

from __future__ import annotations

from pathlib import Path

from exeplan.planning.memo import memoised
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "goals.json"
#: The wish, hope and evaluation frames over a state of the board.
GOALS = WordPatterns(PATTERNS)


@memoised
def wished_step(before: str, clause: str) -> str | None:
    """The step a wished state asks for when the wish ends in ``clause`` (``before`` is the clause before it in
    its sentence, or ""); None when there is none or the wishes disagree."""
    toks = words(f"{before} {clause}")
    n_before = len(words(before))
    # (a wish for later is no step now: "so the hole is ready for a screw later")
    spans = [(p["subgoal"], start, end) for p, start, end in GOALS.spans(toks) if end > n_before and "subgoal" in p
             and not _LATER & set(toks[end:end + 2])]
    # (a wish inside another's span is a word of it: "A screw in the center hole is the goal" wishes for the screw,
    # the hole is where it goes)
    spans = [(sub, s, e) for sub, s, e in spans
             if not any(s2 < s and e <= e2 and sub2 != sub for sub2, s2, e2 in spans)]
    found = {sub for sub, _, _ in spans}
    return found.pop() if len(found) == 1 else None


#: Words after a wish that put it off to another time.
_LATER = frozenset({"later", "tomorrow", "eventually", "someday"})


def sums_up_the_goal(clause: str) -> bool:
    """Whether a clause opens with a heading that sums up the goal ("Final state: screw seated", "end result: a
    screw in the upper right").

    >>> sums_up_the_goal("Final state: screw seated"), sums_up_the_goal("the final step is the screw")
    (True, False)
    """
    return any(p.get("kind") == "summary" and start <= 1 for p, start, _ in GOALS.spans(clause))


__all__ = ["GOALS", "PATTERNS", "sums_up_the_goal", "wished_step"]
