"""World conditions: a step the text makes conditional on the board is in only when the board needs it.

The sentences are written for these tests (each kind with two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.conditions import AS_GIVEN, BEFORE_THE_STEP, deciding_board, needed
from exeplan.planning.resolver import keep
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I
from exeplan.world import World

DIRTY_CENTER = {"spots": {"center": {"dirty": True}}}



def test_needed_reads_the_effect_of_each_step() -> None:
    board = World.from_json({"spots": {"center": {"dirty": True, "hole": True}}})
    assert needed(C, "center", board) and not needed(D, "center", board) and needed(I, "center", board)
    assert not needed(C, "upper-right", board) and needed(D, "upper-right", board)


def test_keep_drops_a_conditional_step_the_board_does_not_need() -> None:
    assert keep([C, D], ["center"] * 2, World(), conditional=[AS_GIVEN, None]) == {1: [0, 1]}
    dirty = World.from_json(DIRTY_CENTER)
    assert keep([C, D], ["center"] * 2, dirty, conditional=[AS_GIVEN, None]) == {0: [0], 1: [1]}
    # A check after the step that meets it is no repeat that would swallow the step.
    assert keep([C, C], ["center"] * 2, World(), conditional=[None, AS_GIVEN]) == {0: [0]}


def test_a_condition_reads_the_board_the_steps_before_it_leave() -> None:
    clean = World()
    # "drill, then clean up if needed": drilling leaves chips, so the clean-up is needed.
    assert keep([D, C], ["center"] * 2, clean, conditional=[None, BEFORE_THE_STEP]) == {0: [0], 1: [1]}
    # "drill it; the spot is clean already": a statement of the board the writer sees, no step.
    assert keep([D, C], ["center"] * 2, clean, conditional=[None, AS_GIVEN]) == {0: [0]}
    # "wipe it, and again if needed": the first wipe leaves it clean.
    dirty = World.from_json(DIRTY_CENTER)
    assert keep([C, C], ["center"] * 2, dirty, conditional=[None, BEFORE_THE_STEP]) == {0: [0]}


@pytest.mark.parametrize(("clause", "board"), [
    ("clean up if needed", BEFORE_THE_STEP), ("in case there is dust, brush it off", BEFORE_THE_STEP),
    ("it's clean already", AS_GIVEN), ("make sure the spot is clean", AS_GIVEN), ("clean the spot", None),
])
def test_which_board_decides_a_clause(clause: str, board: str | None) -> None:
    assert deciding_board(clause) == board


@pytest.mark.parametrize(("text", "world", "subgoals"), [
    ("Drill a hole in the center, then clean up if needed.", None, (D, C)),
    ("Wipe the center with the cloth, and wipe it again if needed.", DIRTY_CENTER, (C,)),
    ("Drill the center. It's clean already, so go ahead.", None, (D,)),
])
def test_conditions_over_a_plan(planner, text: str, world: dict | None, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, world).subgoals == subgoals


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
