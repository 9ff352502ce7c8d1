"""Tools that stand for their steps, and the clauses around them that name no step.

A goal describer writes "a screw in the middle is the aim. No hole yet, so driller first, then screwdriver": each
tool stands for its step, in the order the tools come. A tool alone after a statement ("... spotless. rag.") is
the step; a pass with a tool ("a quick pass with the cloth") or a step as a noun phrase ("then a quick wipe") is
one too. Not steps: a tool after a repair ("with the cloth, no, the rag" corrects the tool), a statement of
where tools are ("Brush and rag are on the table"), a reason with a subject of its own ("because the screw that
goes in later must sit straight") and a spot described by what it has ("leave the one with the screw alone").

The sentences are written for these tests (each kind in two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I

TOOLS = ["air hose", "broom", "brush", "cloth", "driller", "rag", "screwdriver", "sweeper"]
BOARD = {"spots": {"center": {"dirty": True, "hole": False, "screw": False},
                   "upper-right": {"dirty": True, "hole": False, "screw": False},
                   "bottom-right": {"dirty": False, "hole": True, "screw": True}}, "tools": TOOLS}



@pytest.mark.parametrize(("text", "expected"), [
    ("The middle needs a hole but it is dirty right now. air hose, then driller.", (C, D)),
    ("The aim is a screw in the middle. No hole yet, so driller first, then screwdriver.", (D, I)),
    ("Ideally the upper right ends up spotless. rag.", (C,)),
    ("Middle hole, nothing else. driller.", (D,)),
    ("A screw at the center is the end result. No hole yet, so drilling comes first, then a quick wipe, then the "
     "screwdriver.", (D, C, I)),
])
def test_tools_stand_for_their_steps_in_the_order_they_come(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    # the board lacks a hole so far: a statement, which neither waives the drill said next nor asks for one
    ("I'd like a screw in the upper right by tonight. It doesn't have a hole yet.", (I,)),
    ("Upper right, a screw please. There is still no hole there, so driller first, then screwdriver.", (D, I)),
    # ... unless it asks for one: "one" stands for the hole it lacks
    ("The middle should end up with a screw. As no hole exists there yet, one has to be made first.", (D, I)),
])
def test_what_the_board_lacks_so_far_is_no_waiver(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == expected


@pytest.mark.parametrize(("text", "tool"), [
    ("The upper right should be clean. It looks fine to me, but a quick pass with the cloth to be sure.", "cloth"),
    ("The center must be spotless. One more go with the broom.", "broom"),
])
def test_a_pass_with_a_tool_is_its_step(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, BOARD)
    assert plan.subgoals == (C,) and (C, "tool", tool) in plan.mentioned_mes


@pytest.mark.parametrize(("text", "tool", "not_tool"), [
    ("Wipe the center with the cloth, no, the rag.", "rag", "cloth"),
    ("Sweep the upper right with the broom, sorry, the sweeper.", "sweeper", "broom"),
    # a tool refused is not the step's tool
    ("Clean the center. Dont bother with the brush, just use the rag.", "rag", "brush"),
    ("Clean the center with the air hose instead of the broom.", "air hose", "broom"),
    ("Clean the center with the cloth, not the broom.", "cloth", "broom"),
])
def test_a_tool_after_a_repair_corrects_the_tool(planner, text: str, tool: str,  # type: ignore[no-untyped-def]
                                                 not_tool: str) -> None:
    plan = planner.plan(text, BOARD)
    assert plan.subgoals == (C,)
    assert (C, "tool", tool) in plan.mentioned_mes and (C, "tool", not_tool) not in plan.mentioned_mes


@pytest.mark.parametrize(("text", "expected"), [
    ("Brush and rag are on the table.", ()),
    ("Drill the upper right carefully, because the screw that goes in later must sit straight.", (D,)),
    ("Clean the center with the brush and leave the one with the screw alone.", (C,)),
    ("Wipe the upper right, and keep the tools away from the one with the screw.", (C,)),
])
def test_clauses_that_name_no_step(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    # the steps said twice (a summary after the instruction) are one clean and one drill
    ("Drill the upper right. Wipe it first since it is dirty, then drill. Wipe, then drill, upper right.", (C, D)),
    ("center: clean it first, then drill the hole. so clean, drill.", (C, D)),
    # a waiver of the clean after the drill leaves the clean before it ("going over it with" a tool is one)
    ("Drill a hole in the middle. Before drilling, brush it off. no cleaning afterwards.", (C, D)),
    ("Drill the upper right, but first go over it with the broom. dont bother cleaning after.", (C, D)),
])
def test_one_step_however_often_said_and_a_later_waiver_keeps_the_earlier_step(  # type: ignore[no-untyped-def]
        planner, text: str, expected: tuple) -> None:
    assert planner.plan(text, BOARD).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("A screw in the middle please, it needs a hole, so drill one first. oh and wipe the spot before drilling, "
     "it's dirty.", (C, D, I)),
    ("The upper right needs a hole. It is dirty, so it should be swept before drilling, and I want the dust gone "
     "when it's done.", (C, D, C)),
    # a result said with "so" and a plain verb names no step, and the step before it keeps its "first"
    ("Hole at upper right please. The spot looks dirty though, so air hose first so the bit goes into a clean "
     "surface.", (C, D)),
    ("Drill the upper right. Sweep it first so no dust is left in the hole.", (C, D)),
    # ... but "so that comes first" is the step itself
    ("I'd love a screw at the center. There's no hole yet, so that comes first with the drill, then the screw.",
     (D, I)),
    # a tool standing for its step after a temporal preposition; a step said again after it is no second step
    ("ideally a hole in the center. its dirty at the moment, so the cleaning before the driller.", (C, D)),
    ("Clean the center with the rag, then drill a hole, after drill clean again the chips.", (C, D, C)),
    # "before" with a modal: beforehand
    ("center make hole. before must be clean", (C, D)),
    ("Drill the center. before it must be swept.", (C, D)),
    # "it" as the subject of a passive clause that names a step is no "before that" (the step just said)
    ("The upper right should get a hole, and the surface should be clean before it's drilled.", (C, D)),
    ("Drill the center. Once it is drilled, put a screw in.", (D, I)),
])
def test_a_cue_the_parser_cut_off_still_orders_its_step(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BOARD).subgoals == expected


HOLED = {"spots": {**BOARD["spots"], "bottom-right": {"dirty": False, "hole": True, "screw": False}}, "tools": TOOLS}


@pytest.mark.parametrize("text", [
    "Take one screw, place it into the bottom-right hole and drive it in with the screwdriver, firmly.",
    "Pick up a screw, put it into the hole at the bottom right and drive it in with the screwdriver, firmly.",
])
def test_a_hole_something_goes_into_is_the_place_and_a_particle_verb_its_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, HOLED)
    assert plan.subgoals == (I,)
    assert {(I, "tool", "screwdriver"), (I, "req", "firmly")} <= set(plan.mentioned_mes)


def test_drilling_into_a_hole_is_still_drilling(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Drill into the center and make the hole deep.", BOARD).subgoals == (D,)
