"""World conditions: a step the text makes conditional on the board is in only when the board needs it.

The sentences are written for these tests (each kind with two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest
from planning_helpers import keyword_planner

from exeplan.planning.conditions import needed
from exeplan.planning.resolver import keep
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I
from exeplan.world import World

DIRTY_CENTER = {"spots": {"center": {"dirty": True}}}


@pytest.fixture(scope="module")
def planner():  # type: ignore[no-untyped-def]
    return keyword_planner()


def test_needed_reads_the_effect_of_each_step() -> None:
    board = World.from_json({"spots": {"center": {"dirty": True, "hole": True}}})
    assert needed(C, "center", board) and not needed(D, "center", board) and needed(I, "center", board)
    assert not needed(C, "upper-right", board) and needed(D, "upper-right", board)


def test_keep_drops_a_conditional_step_the_board_does_not_need() -> None:
    assert keep([C, D], ["center"] * 2, World(), conditional=[True, False]) == {1: [0, 1]}
    dirty = World.from_json(DIRTY_CENTER)
    assert keep([C, D], ["center"] * 2, dirty, conditional=[True, False]) == {0: [0], 1: [1]}
    # A check after the step that meets it is no repeat that would swallow the step.
    assert keep([C, C], ["center"] * 2, World(), conditional=[False, True]) == {0: [0]}


@pytest.mark.parametrize(("text", "clean_world", "dirty_world"), [
    ("If the center is dirty, wipe it with the rag. Then drill a hole there.", (D,), (C, D)),
    ("Drill at the center. Make sure it's clean before you start.", (D,), (D, C)),
    ("Check the center is clean, then drill a hole there.", (D,), (C, D)),
])
def test_the_board_decides_a_conditional_step(planner, text: str, clean_world: tuple,  # type: ignore[no-untyped-def]
                                              dirty_world: tuple) -> None:
    assert planner.plan(text).subgoals == clean_world
    assert planner.plan(text, DIRTY_CENTER).subgoals == dirty_world


@pytest.mark.parametrize("text", ["Drill a hole at the center. The spot is already clean, so go right ahead.",
                                  "The center is already clean; drill a hole in it."])
def test_a_spot_said_to_be_clean_already_is_no_clean_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == (D,)


def test_nothing_to_do_when_the_board_already_is_as_asked(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("If the center is dirty, wipe it with the cloth; if not, leave it alone.")
    assert plan.steps == () and plan.executable and plan.task == "clean"
    assert plan.notice is not None and plan.notice.startswith("nothing to do")
    plan = planner.plan("If the center is dirty, wipe it with the cloth; if not, leave it alone.", DIRTY_CENTER)
    assert plan.subgoals == (C,) and plan.executable
