"""References to earlier work and descriptions of a spot: "do the same on the upper right" repeats the steps said
before at that spot, "as you did for the centre one" names a precedent, not the step's spot, "remember the screw
you put in?" recalls work done, "dirty around the screw" describes the spot, "the brush seems to be absent".

The sentences are written for these tests (each kind in two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.repeats import asks_to_repeat, with_repeats
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I

TOOLS = ["air hose", "broom", "brush", "cloth", "driller", "rag", "screwdriver", "sweeper"]
BOARD = {"spots": {"center": {"dirty": True, "hole": True, "screw": True},
                   "upper-right": {"dirty": True, "hole": False, "screw": False},
                   "bottom-right": {"dirty": True, "hole": True, "screw": False}}, "tools": TOOLS}



def steps(plan) -> list[tuple[str, str | None]]:  # type: ignore[no-untyped-def]
    return [(s.subgoal, s.mes.loc) for s in plan.steps]


@pytest.mark.parametrize(("text", "expected"), [
    ("Wipe the center. Same again for the upper right.", [(C, "center"), (C, "upper-right")]),
    ("Clean the center with the brush. Now repeat that on the upper right.", [(C, "center"), (C, "upper-right")]),
    ("Sweep the bottom right, then do the same thing for the center.", [(C, "bottom-right"), (C, "center")]),
    # in one clause with its step, without a comma: the repeat stays a piece of its own
    ("sweep the bottom right with the broom then do the same on the center one", [(C, "bottom-right"), (C, "center")]),
    ("wipe the upper right and repeat that on the center", [(C, "upper-right"), (C, "center")]),
])
def test_a_repeat_does_the_steps_before_it_at_its_spot(planner, text: str, expected) -> None:  # type: ignore[no-untyped-def]
    assert steps(planner.plan(text, BOARD)) == expected


def test_a_repeat_of_a_step_the_board_already_has_adds_nothing_there(planner) -> None:  # type: ignore[no-untyped-def]
    clean_ur = {**BOARD, "spots": {**BOARD["spots"], "upper-right": {"dirty": False, "hole": False}}}
    plan = planner.plan("Drill the upper right. Then do the same on the center.", clean_ur)
    assert plan.subgoals == (D,) and steps(plan) == [(D, "upper-right")]  # the center has its hole


def test_a_repeat_of_recalled_or_described_work() -> None:
    # the steps of earlier work recalled, or of a state described, when no step was said before the repeat
    texts = ["The center already has its screw.", "Repeat that on the bottom right one please."]
    assert with_repeats(texts, ["Other", "Other"], [0, 1], [False, False])[1] == ["Other", I]
    assert asks_to_repeat("do the same thing for the middle")
    assert not asks_to_repeat("do the same thing")  # no spot: nothing to place
    assert not asks_to_repeat("drill the same spot")  # a step of its own


@pytest.mark.parametrize("text", [
    "Remember the screw you put in on the center? Do the same at the bottom right.",
    "Recall the screw in the center? Same for the bottom right, please.",
])
def test_a_recollection_is_no_step_but_what_a_repeat_refers_to(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert steps(planner.plan(text, BOARD)) == [(I, "bottom-right")]


def test_a_reminder_is_a_step(planner) -> None:  # type: ignore[no-untyped-def]
    assert [s.subgoal for s in planner.plan("Remember to wipe the upper right.", BOARD).steps] == [C]


@pytest.mark.parametrize("text", [
    "Put a screw in the bottom right as you did for the centre one.",
    "Screw one into the bottom right, the same as you screwed the center.",
    "Put in a screw at the bottom right like the one in the center.",
    "bottom right has a hole, put a screw in it the same way as the center one",
    "Fit a screw at the bottom right in the same manner as the center.",
])
def test_a_precedent_names_no_spot_of_the_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert steps(planner.plan(text, BOARD)) == [(I, "bottom-right")]


@pytest.mark.parametrize("text", [
    "the bottom right is dirty around the screw, clean it gently",
    "Around the screw the bottom right is dirty, so clean it.",
    "The center, its screw already in place, should be wiped clean.",
    "the bottom right, around its open hole, should be rendered spotless.",
])
def test_a_hole_or_screw_that_describes_the_spot_is_no_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    world = {**BOARD, "spots": {**BOARD["spots"], "bottom-right": {"dirty": True, "hole": True, "screw": True}}}
    assert planner.plan(text, world).subgoals == (C,)


def test_a_possessive_alone_still_asks_for_the_step(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("The upper right awaits its screw.", BOARD).subgoals == (I,)


@pytest.mark.parametrize("text", [
    "Wipe the center. The cloth seems to be absent, so use the rag.",
    "Wipe the center; the cloth appears to have gone missing, use the rag.",
])
def test_a_tool_said_absent_through_a_linking_verb(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, BOARD)
    assert plan.steps[0].mes.tool == "rag"


@pytest.mark.parametrize(("text", "subgoals"), [
    # a bare conjunct of a step is a step, and shares the step's cue
    ("The upper right needs a screw, so it has to be cleaned and drilled first.", (C, D, I)),
    ("I want a screw in the upper right. It'll need a good clean and a hole first.", (C, D, I)),
    ("the upper right needs a screw. it is dirty and has no hole, so clean + drill first", (C, D, I)),
    # without "and" the cue is the last clause's alone
    ("Put a screw in the upper right, drill first.", (D, I)),
])
def test_coordinated_steps_share_their_cue(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a waiver of two coordinated steps waives both
    ("Put a screw in the bottom right. The hole is there already, so no drilling or cleaning needed.", (I,)),
    # "clear" of keeping away is no cleaning
    ("Drill the upper right. Keep clear of the center.", (D,)),
    ("Drill the upper right, then leave the driller clear of the board.", (D,)),
    # a word of state cut off a statement of the board is no step
    ("Put a screw in the bottom right. Its hole is already there and clean.", (I,)),
    # a tool standing for its step, with a cue
    ("The upper right should have a hole. It's dirty so cloth first. Then the driller.", (C, D)),
])
def test_words_that_name_no_step_and_tools_that_do(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a statement glued to a tool standing for its step does not veto the step
    ("For the upper right I'd like a hole, but the spot is dirty now, so a brush over it first and then the drill.",
     (C, D)),
    # "spot's dirty" is "spot is dirty", then the step
    ("Center spot's dirty, brush it off please.", (C,)),
])
def test_a_statement_beside_a_step_leaves_the_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == subgoals


def test_a_spot_left_alone_gives_no_step_its_spot(planner) -> None:  # type: ignore[no-untyped-def]
    text = "Clean the upper right. The middle one is messy too but leave it alone. Sweep it till it's clean."
    plan = planner.plan(text, BOARD)
    assert ("CleanSpot", "loc", "center") not in {tuple(m) for m in plan.mentioned_mes}


@pytest.mark.parametrize(("text", "tool"), [
    ("Drill a hole at the upper right. Then clean the dust with the brush (no air hose on the rack).", "brush"),
    ("Clean the upper right with the rag (no cloth available).", "rag"),
    ("Sweep the upper right with the brush, no, the broom.", "broom"),  # a repair, its article between
])
def test_no_before_a_tool_says_it_is_absent_not_a_repair(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, BOARD)
    assert (C, "tool", tool) in {tuple(m) for m in plan.mentioned_mes}


def test_a_hole_the_spot_already_has_is_no_step(planner) -> None:  # type: ignore[no-untyped-def]
    text = "bottom right one has a hole already but its kinda dirty so wipe it w the cloth first then put the screw in"
    assert planner.plan(text, BOARD).subgoals == (C, I)


@pytest.mark.parametrize("text", [
    "the upper right is dirty, broom it please",  # a tool as the verb after a statement
    "upper right is messy like use the cloth on it and go slow",  # a filler "like", a tool used on it
    "everything is pretty dirty, could the upper right be done first with the air hose?",
    "All three are filthy! For now just do the upper right one, with the cloth like last time.",
])
def test_a_tool_names_the_step_in_a_general_frame(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, BOARD)
    assert plan.subgoals == (C,) and (C, "loc", "upper-right") in {tuple(m) for m in plan.mentioned_mes}
