"""The step resolver: one step per intended action, decided with the world's rules (DESIGN section 3).

Disambiguation finds every clause that names a sub-goal, but people name one action several times ("We need
a screw in the centre ... then put the screw in"), describe the board with the same words ("There's already a
hole at the bottom right", "it's dirty around the screw"), and make steps conditional on it ("drill unless
there's a hole"). The resolver reads the mentions with the spots they are at and the world the sensor
reported:

0. A mention that names a tool for a step ("use cloth for cleaning": ``patterns/instruments.json``) is the same
   step as the nearest other mention of its sub-goal, wherever that one stands (:func:`merge_instrumental`).
1. Each mention's spot is the one its text states, else the spot of the mention before it (the text goes on
   about the same spot), else the first spot the instruction states.
2. A mention of a sub-goal at a spot where the same sub-goal is mentioned again later, with nothing between
   them that undoes its effect (only a drill undoes a clean: it leaves chips), is the same step: the later
   mention is kept (the first is often the goal, "we need a screw ...", the later one the step in its place).
   A later mention that says it is another one ("wipe it again", "twice") is a step of its own. A mention done
   later undoes nothing where it was said: "clean it first, then drill. Clean, then drill" is one clean and
   one drill (the first drill is the second's, so nothing parts the two cleans).
2b. A mention in a later sentence that says nothing of when it is done restates the step of its sub-goal said
   in a sequence before it, even across what undoes it, when that was said in the same sentence as the step: "So
   clean, then drill, then screw. Clean it with the brush" is one clean, with the brush.
3. A drill where the world already has a hole, or an install where it already has a screw, cannot be a step
   (their effects cannot be undone): the text describes the board or states a condition the world has met.
   A clean of a clean spot is kept: people ask for one "anyway".
3a. A mention the text makes conditional on the board ("if it's dirty, wipe it", "make sure it's clean", "it's
   already clean": :mod:`exeplan.planning.conditions`) is a step only when the board the writer sees (the
   world the sensor reported) needs it; otherwise it describes the board (what it states goes to the next
   step). A check after the steps that meet it ("clean it, then confirm it is clean") is a repeat (rule 2).
4. An install put before a drill at the same spot runs after that drill, whatever the cues said: it needs
   the hole, and no drill goes where a screw is ("put a screw in the centre, oh, and drill the hole there").

What a merged mention or a description states (its spot, a tool) is said of the step that absorbs it.

Examples
--------
>>> from exeplan.world import World
>>> world = World.from_json({"spots": {"center": {"hole": True}}})
>>> keep(["InstallScrew", "DrillHole", "InstallScrew"], ["center"] * 3, World())
{1: [1], 2: [0, 2]}
>>> keep(["DrillHole", "InstallScrew"], ["center"] * 2, world)
{1: [0, 1]}
>>> keep(["CleanSpot", "DrillHole", "CleanSpot"], ["center"] * 3, World())
{0: [0], 1: [1], 2: [2]}
>>> keep(["CleanSpot", "DrillHole", "CleanSpot", "DrillHole"], ["center"] * 4, World())  # the steps said twice
{2: [0, 2], 3: [1, 3]}
>>> steps = ["DrillHole", "CleanSpot", "DrillHole", "CleanSpot"]  # "drill, then clean up after. drill then clean."
>>> keep(steps, ["center"] * 4, World(), sentences=[0, 0, 1, 1]), keep(steps, ["center"] * 4, World())
({2: [0, 2], 3: [1, 3]}, {1: [1], 2: [0, 2], 3: [3]})
>>> keep(steps, ["center"] * 4, World(), sentences=[0, 1, 2, 2])  # "drill it. then clean up after. drill, then clean"
{2: [0, 2], 3: [1, 3]}
>>> from exeplan.planning.conditions import AS_GIVEN
>>> keep(["CleanSpot", "DrillHole"], ["center"] * 2, World(), conditional=[AS_GIVEN, None])  # "make sure it's clean"
{1: [0, 1]}
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exeplan.planning.conditions import BEFORE_THE_STEP, needed
from exeplan.planning.step_patterns import placeholders
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import CLEAN, DRILL, INSTALL
from exeplan.world import World, apply

#: The sub-goals whose effect no step undoes, and the spot state that is their effect.
_PERMANENT = {DRILL: "hole", INSTALL: "screw"}
#: What undoes a sub-goal's effect at the same spot.
_UNDONE_BY = {CLEAN: {DRILL}, DRILL: set(), INSTALL: set()}


#: Clauses that name a tool for a step rather than ask for one (rule 0).
INSTRUMENTS = WordPatterns(Path(__file__).resolve().parent / "patterns" / "instruments.json", placeholders)


def instrumental(clause: str) -> bool:
    """Whether a clause names a tool for a step rather than asks for the step ("use cloth for cleaning")."""
    return bool(INSTRUMENTS.matches(clause))


def merge_instrumental(subgoals: Sequence[str], tool_notes: Sequence[bool]) -> dict[int, int]:
    """Rule 0: for each mention that only names a tool for its step, the other mention (index) of the same
    sub-goal it belongs to, the nearest in mention order; a tool note with no such mention is a step itself.

    >>> merge_instrumental(["CleanSpot", "DrillHole", "InstallScrew", "CleanSpot"], [False, False, False, True])
    {3: 0}
    """
    out: dict[int, int] = {}
    for i, (sg, note) in enumerate(zip(subgoals, tool_notes, strict=True)):
        others = [j for j, (g, n) in enumerate(zip(subgoals, tool_notes, strict=True)) if g == sg and not n]
        if note and others:
            out[i] = min(others, key=lambda j: abs(j - i))
    return out


def mention_spots(stated: Sequence[str | None], positions: Sequence[int]) -> list[str | None]:
    """Each mention's spot (rule 1): stated, else the previous mention's (in mention order), else the first
    stated spot of the instruction."""
    order = sorted(range(len(stated)), key=lambda i: positions[i])
    first = next((stated[i] for i in order if stated[i]), None)
    out: list[str | None] = [None] * len(stated)
    previous = first
    for i in order:
        previous = stated[i] or previous
        out[i] = previous
    return out


#: Words that make a mention another performance of a step, not a repeat of its mention.
AGAIN_WORDS = frozenset({"again", "twice", "another"})


def already(subgoal: str, spot: str | None, world: World) -> bool:
    """Whether the board already has the lasting effect of ``subgoal`` at ``spot`` (rule 3)."""
    return spot is not None and subgoal in _PERMANENT and bool(getattr(world.spots[spot], _PERMANENT[subgoal]))


def _met(subgoals: Sequence[str], spots: Sequence[str | None], world: World,
         conditional: Sequence[str | None] | None) -> list[bool]:
    """Per mention, whether the board already is so (rule 3: a lasting effect the board has) or a conditional
    step's condition is false (rule 3a) on the board *as the steps before it leave it*: "drill, then clean up
    if needed" cleans (drilling leaves chips), "wipe it, again if needed" wipes once.

    >>> from exeplan.planning.conditions import AS_GIVEN
    >>> w = World.from_json({"spots": {"center": {"dirty": False}}})
    >>> _met(["DrillHole", "CleanSpot"], ["center", "center"], w, [None, BEFORE_THE_STEP])
    [False, False]
    >>> _met(["DrillHole", "CleanSpot"], ["center", "center"], w, [None, AS_GIVEN])  # "it's clean already"
    [False, True]
    >>> _met(["CleanSpot", "CleanSpot"], ["center", "center"], w.with_spot("center", dirty=True),
    ...      [None, BEFORE_THE_STEP])
    [False, True]
    """
    met: list[bool] = []
    now = world
    for i, (sg, spot) in enumerate(zip(subgoals, spots, strict=True)):
        board = (now if conditional[i] == BEFORE_THE_STEP else world) if conditional and conditional[i] else None
        is_met = already(sg, spot, world) or (spot is not None and board is not None and not needed(sg, spot, board))
        met.append(is_met)
        if not is_met and spot is not None:
            now = apply(sg, spot, now)
    return met


def keep(subgoals: Sequence[str], spots: Sequence[str | None], world: World,
         again: Sequence[bool] | None = None, conditional: Sequence[str | None] | None = None,
         sentences: Sequence[int] | None = None, plain: Sequence[bool] | None = None) -> dict[int, list[int]]:
    """The mentions (indices into the execution-ordered ``subgoals``) that are steps (rules 2, 3, 3a, 2b), each
    with the mentions it absorbs, in order: the repeats of the same step, and the descriptions of the board at
    its spot that come before it (what they state, a spot or a tool, is said of that step). ``plain`` marks the
    mentions that say nothing of when their step is done (rule 2b)."""
    again = _restated_again(subgoals, spots, again, sentences)
    kept: dict[int, list[int]] = {}
    pending: list[int] = []  # mentions waiting for the step they belong to
    described: set[int] = set()  # of them, the descriptions of the board (any step at their spot takes them)
    met = _met(subgoals, spots, world, conditional)
    # A mention repeated later is done there, so it undoes nothing where it was said: in "clean it, then drill.
    # Clean, then drill" the first drill is the second's, and the two cleans are one (the lasting steps first:
    # nothing undoes a drill or an install, so whether they repeat needs no other answer).
    # (a mention that restates an earlier one, rule 2b, is that one: no repeat that moves it)
    restated = _restatements(subgoals, spots, met, sentences, plain)
    moved = {i for i in range(len(subgoals)) if not _UNDONE_BY[subgoals[i]]
             and _repeated_later(i, subgoals, spots, met, again, set(restated))}
    # Where a moved mention is said again in a later sentence: that repeat is the step already done, so it undoes
    # nothing said with the first mention ("drill it, then clean up after. drill then clean": one drill, one clean).
    done_at: dict[int, int] = {}
    for i in sorted(moved, reverse=True) if sentences is not None else ():
        j = _repeat_of(i, subgoals, spots, met)
        if j is not None and sentences[j] > sentences[i]:
            done_at[j] = i
    for i, sg in enumerate(subgoals):
        if restated.get(i) in kept:  # (with what waits for it at its spot, as a kept step takes it)
            took = [j for j in pending if spots[j] in (spots[i], None) and (j in described or subgoals[j] == sg)]
            kept[restated[i]].extend([*took, i])
            pending = [j for j in pending if j not in took]
            continue
        if met[i]:
            pending.append(i)
            described.add(i)
            continue
        # (what was said after the first mention and before its repeat's sentence: "Drill at the bottom... the
        # bottom right. Then clean up the dust after. Drill, then clean.")
        said_with = {j for j, m in done_at.items()
                     if sentences is not None and m < i and sentences[m] <= sentences[i] < sentences[j]}
        if _repeated_later(i, subgoals, spots, met, again, moved | set(restated), said_with):
            pending.append(i)
            continue
        spot = spots[i]
        kept[i] = [j for j in pending if spots[j] in (spot, None) and (j in described or subgoals[j] == sg)] + [i]
        pending = [j for j in pending if j not in kept[i]]
    return kept


def _restatements(subgoals: Sequence[str], spots: Sequence[str | None], met: Sequence[bool],
                  sentences: Sequence[int] | None, plain: Sequence[bool] | None) -> dict[int, int]:
    """Rule 2b: each mention that restates a step said in a sequence sentence before it (the index of that one).
    A mention in a later sentence that says nothing of when it is done (``plain``: no "again", no sequence word,
    no debris) restates the step of its sub-goal at its spot said before, when whatever undid that step between
    them was said in that step's own sentence: "So clean, then drill, then screw. Clean it with the brush" is one
    clean, with the brush; "1. clean 2. drill 3. clean with the brush" (the drill said apart) is two.

    >>> subgoals, spots = ["CleanSpot", "DrillHole", "InstallScrew", "CleanSpot"], ["center"] * 4
    >>> _restatements(subgoals, spots, [False] * 4, [0, 0, 0, 1], [True] * 4)
    {3: 0}
    >>> _restatements(subgoals, spots, [False] * 4, [0, 1, 2, 3], [True] * 4)
    {}
    """
    if sentences is None or plain is None:
        return {}
    out: dict[int, int] = {}
    for j, sg in enumerate(subgoals):
        if not plain[j] or met[j]:
            continue
        i = next((i for i in range(j - 1, -1, -1) if subgoals[i] == sg and spots[i] == spots[j] and not met[i]), None)
        if i is None or sentences[i] >= sentences[j]:
            continue
        # (what undid a clean between; any step between for a drill or an install, which nothing undoes: "After you
        # drill the bottom right hole, sweep the dust away. Drill slowly." is one drill, before the sweep)
        between = [k for k in range(i + 1, j) if spots[k] == spots[j]
                   and (subgoals[k] in _UNDONE_BY[sg] or not _UNDONE_BY[sg])]
        if between and all(sentences[k] == sentences[i] for k in between):
            out[j] = i
    return out


def _restated_again(subgoals: Sequence[str], spots: Sequence[str | None], again: Sequence[bool] | None,
                    sentences: Sequence[int] | None) -> Sequence[bool] | None:
    """The "again" marks, without those that restate an "again" said just before in the same sentence ("then clean
    again after, the chips, clean again": one more clean, said twice), with nothing between that undoes it.

    >>> _restated_again(["CleanSpot"] * 3, ["center"] * 3, [True, False, True], [0, 0, 0])
    [True, False, False]
    >>> _restated_again(["CleanSpot", "DrillHole", "CleanSpot"], ["center"] * 3, [True, False, True], [0, 0, 0])
    [True, False, True]
    """
    if again is None or sentences is None:
        return again
    out = list(again)
    for j in range(len(subgoals)):
        if not again[j]:
            continue
        for k in range(j - 1, -1, -1):
            if sentences[k] != sentences[j] or (spots[k] == spots[j] and subgoals[k] in _UNDONE_BY[subgoals[j]]):
                break
            if subgoals[k] == subgoals[j] and spots[k] == spots[j] and again[k]:
                out[j] = False
                break
    return out


def _repeat_of(i: int, subgoals: Sequence[str], spots: Sequence[str | None], met: Sequence[bool]) -> int | None:
    """The next mention of mention ``i``'s step at its spot, if any."""
    return next((j for j in range(i + 1, len(subgoals))
                 if not met[j] and subgoals[j] == subgoals[i] and spots[j] == spots[i]), None)


def _repeated_later(i: int, subgoals: Sequence[str], spots: Sequence[str | None], met: Sequence[bool],
                    again: Sequence[bool] | None, moved: set[int], repeats: frozenset[int] | set[int] = frozenset()
                    ) -> bool:
    """Whether mention ``i`` is said again later at its spot with nothing between that undoes it (rule 2; the
    mentions in ``moved`` are done later, so they undo nothing here, and those in ``repeats`` repeat a step said
    with ``i`` before it, so they undo nothing either)."""
    sg, spot = subgoals[i], spots[i]
    for j in range(i + 1, len(subgoals)):
        if met[j] or j in moved or j in repeats:
            continue  # a description of the board, no repeat of the step ("..., then check it is clean")
        if spots[j] == spot and subgoals[j] in _UNDONE_BY[sg]:
            return False
        if subgoals[j] == sg and spots[j] == spot:
            return not (again and again[j])
    return False


def drill_before_install(subgoals: Sequence[str], spots: Sequence[str | None]) -> list[int]:
    """The order of the steps (indices) with each install moved after a later drill at its spot (rule 4).

    >>> drill_before_install(["CleanSpot", "InstallScrew", "DrillHole"], ["center"] * 3)
    [0, 2, 1]
    >>> drill_before_install(["InstallScrew", "DrillHole"], ["center", "upper-right"])
    [0, 1]
    """
    order = list(range(len(subgoals)))
    for i in [k for k, sg in enumerate(subgoals) if sg == INSTALL]:
        later = [k for k in order[order.index(i) + 1:] if subgoals[k] == DRILL and spots[k] == spots[i]]
        if later and spots[i] is not None:
            order.remove(i)
            order.insert(order.index(later[-1]) + 1, i)
    return order


__all__ = ["INSTRUMENTS", "drill_before_install", "instrumental", "keep", "mention_spots", "merge_instrumental"]
