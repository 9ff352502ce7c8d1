"""Goal statements: a wish, hope, evaluation or obligation over a state of the board asks for its step.

The sentences are written for these tests (each frame with two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.goals import wished_step
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I

DIRTY = {"spots": {s: {"dirty": True} for s in ("center", "upper-right", "bottom-right")}}



@pytest.mark.parametrize(("before", "clause", "step"), [
    ("", "I'd love the upper right spotless", C),
    ("It would be nice", "if the middle one was clean again", C),
    ("", "hoping the bottom right gets a hole soon", D),
    ("", "the centre should end up with a screw", I),
    ("", "the centre is spotless already, I love it", None),  # a statement, no wish over the state
    ("", "I'd like to know if it has a hole", None),
    # a wish inside another's span is a word of it: the hole is where the screw goes
    ("", "A screw in the center hole is the goal here, nice and snug.", I),
    ("", "A hole at the center is the goal", D),
])
def test_the_wished_state_names_its_step(before: str, clause: str, step: str | None) -> None:
    assert wished_step(before, clause) == step


@pytest.mark.parametrize(("text", "subgoals"), [
    ("I'd really love the bottom right spotless for the party.", (C,)),
    ("It would be wonderful if the upper right was clean by tonight.", (C,)),
    ("Would be great if the center had a hole, slowly please.", (D,)),
    ("I'd love it if the upper right got a screw, there's a hole already.", (I,)),
])
def test_a_goal_statement_plans_its_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {**DIRTY["spots"], "upper-right": {"dirty": True, "hole": True}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a step framed as what comes ("the first step is ...") is a step, not a statement of state
    ("Final step is putting the screw in upper-right. Before that, drill it.", (D, I)),
    ("The first step is drilling a hole at the center. The next job is putting a screw in.", (D, I)),
    # a cue without its comma before the step ("before that drill it": not "that drill")
    ("Put a screw in the center. Before that drill it.", (D, I)),
])
def test_a_step_framed_as_what_comes_is_a_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, DIRTY).subgoals == subgoals


@pytest.mark.parametrize(("text", "spot"), [
    ("I'd like the bottom right corner clean, please.", "bottom-right"),
    ("We would like the upper right spotless.", "upper-right"),
])
def test_the_spot_of_a_wish_is_the_steps(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    # "like" is the wish's verb here, not a comparison ("make it look like the center").
    assert (C, "loc", spot) in planner.plan(text, DIRTY).mentioned_mes


@pytest.mark.parametrize(("text", "subgoals"), [
    ("A hole in the upper right spot is the goal. driller.", (D,)),
    ("Upper right: dust free is the end result. The rag works.", (C,)),
    ("A screw in the bottom right is the final look.", (I,)),
])
def test_a_state_named_as_the_goal_asks_for_its_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {**DIRTY["spots"], "bottom-right": {"dirty": True, "hole": True}}}
    assert planner.plan(text, world).subgoals == subgoals


def test_the_new_hole_a_screw_goes_into_is_no_second_drill(planner) -> None:  # type: ignore[no-untyped-def]
    text = "Drill a hole at the center. Then take a screw, place it in the new hole and tighten it."
    assert planner.plan(text, DIRTY).subgoals == (D, I)


@pytest.mark.parametrize(("text", "subgoals"), [
    ("The goal is a screw in the bottom right spot.", (I,)),
    ("The aim is to get the centre spotless.", (C,)),
])
def test_the_goal_is_a_state(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {**DIRTY["spots"], "bottom-right": {"dirty": True, "hole": True}}}
    assert planner.plan(text, world).subgoals == subgoals
