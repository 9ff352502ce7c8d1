"""Spot scope: a spot said once for several steps (a heading, a description of the board, coordinated passives).

The sentences are written for these tests (each kind with two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.spot_scope import STATES, described_steps, heading
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I

DIRTY = {"spots": {"center": {"dirty": True}, "bottom-right": {"dirty": True}, "upper-right": {"dirty": True}}}
DIRTY_HOLE = {"spots": {"center": {"dirty": True, "hole": True}}}



@pytest.mark.parametrize("pattern", STATES.patterns, ids=lambda p: p["name"])
def test_each_state_pattern_names_the_step_of_its_state(pattern: dict) -> None:
    for text in pattern["examples"]:
        assert pattern["state"] in described_steps(text), text


def test_no_hole_is_not_a_hole_waiting_for_its_screw() -> None:
    assert described_steps("it doesn't have a hole yet") == {D}
    assert described_steps("the center has the hole already, but it is dusty") == {I, C}


def test_a_heading_is_a_spot_before_a_colon_with_steps_after_it() -> None:
    assert heading("Sequence for the bottom right: 1.") == ("bottom-right", "bottom right")
    assert heading("top right: clean, drill, then screw") == ("upper-right", "top right")
    assert heading("Center spot: dirty, no hole.") is None  # a description of the board
    assert heading("Drill the center: slowly") is None  # a step, not a heading
    # a description that is the reason of the first step under the heading still heads the steps
    assert heading("Middle spot: its dirty so clean it first") == ("center", "middle")
    assert heading("Upper right: clean it first cause it's dirty, then drill") == ("upper-right", "upper right")
    assert heading("Center spot: it is clean, no hole yet.") is None  # "clean" describes, asks nothing


def _locs(plan) -> set[str]:  # type: ignore[no-untyped-def]
    return {sg for sg, kind, _ in plan.mentioned_mes if kind == "loc"}


@pytest.mark.parametrize(("text", "world", "subgoals", "stated"), [
    # a heading: every step after it
    ("Upper right: wipe it first, then drill a hole, then the screw goes in.", DIRTY, (C, D, I), {C, D, I}),
    ("Sequence for the center: 1. Clean it with the brush. 2. Drill a hole. 3. Install a screw.", DIRTY,
     (C, D, I), {C, D, I}),
    # a description: the steps whose state it names, not the others
    ("The center is dirty and has no hole. So clean it first. Then drill. Then put a screw in.", DIRTY,
     (C, D, I), {C, D}),
    ("The center still has its hole but it's grubby. Clean it off, then put a screw in it.", DIRTY_HOLE,
     (C, I), {C, I}),
    # coordinated passives share their subject
    ("Bottom right should be drilled and then cleaned up afterwards with the brush.", None, (D, C), {D, C}),
    ("The center needs to be swept and then drilled.", DIRTY, (C, D), {C, D}),
    # ... but a spot only referred to is not stated
    ("Drill the bottom right, then clean it.", None, (D, C), {D}),
])
def test_a_spot_said_once_is_stated_for_the_steps_it_governs(planner, text: str, world: dict | None,  # type: ignore[no-untyped-def]
                                                              subgoals: tuple, stated: set) -> None:
    plan = planner.plan(text, world)
    assert plan.subgoals == subgoals
    assert _locs(plan) == stated
