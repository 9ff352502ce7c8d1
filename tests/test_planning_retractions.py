"""Take-backs and optional steps: a step the writer names and then takes back, or marks as optional, is no step.

The sentences are written for these tests (each kind in two or more wordings), not taken from any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.retractions import taken_back
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I

BARE = {"spots": {s: {"dirty": True} for s in ("center", "upper-right", "bottom-right")}}



@pytest.mark.parametrize(("text", "subgoals"), [
    # the same step waived after the repair
    ("Wipe the center. Then drill it, actually no, don't drill anything.", (C,)),
    ("Drill the center, then sweep it, actually no, skip the sweeping.", (D,)),
    ("Drill the center. And then clean the - actually no, leave the cleaning.", (D,)),
    ("drill the center. oh and wipe it after. actually nvm the wiping", (D,)),
    # an anaphoric cancel or an evaluation
    ("Drill the center, then wipe it again, no wait, never mind that last part.", (D,)),
    ("Put a screw in the upper right. Clean it first, actually no, it looks fine.", (I,)),
    # restricted to another step
    ("Drill the center - no wait, just clean it.", (C,)),
    ("Sweep the center, on second thought only the hole please, drill it.", (D,)),
])
def test_a_step_taken_back_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {**BARE["spots"], "upper-right": {"dirty": True, "hole": True}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a reason the step needs another first: the step stays
    ("Put a screw in the center, no wait, there's no hole yet. Drill one first.", (D, I)),
    ("Drill the center - no wait, it's dirty, wipe it first.", (C, D)),
    # a repaired tool or spot: the step stays
    ("Wipe the center with the cloth, no wait, the rag is fine.", (C,)),
    ("Drill the upper right, no wait, I mean the center.", (D,)),
])
def test_a_repair_that_keeps_the_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a take-back by "no" that the parser cut off its waiver
    ("clean the center. then maybe put a screw, no, forget the screw, just clean", (C,)),
    ("Drill the center, then wipe it, no, forget the wiping.", (D,)),
    # a step put off in its own clause ...
    ("drill the center. you can clean after, or, hm, later, not now", (D,)),
    # ... but a later step is no deferral
    ("drill the center. you can clean it later.", (D, C)),
])
def test_a_take_back_across_a_cut_and_a_deferral_in_its_clause(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a step the writer says they did not ask for
    ("drill the center, go slow. i was gonna say clean it after but never mind", (D,)),
    ("Put a screw in the upper right. I was going to ask you to sweep it first, but it is clean.", (I,)),
    ("drill the center. i thought about wiping it after but whatever", (D,)),
    # a take-back that says no by itself and ends the instruction
    ("Drill the center. and id say clean it again after but nah", (D,)),
    ("drill the center, then sweep it, nope", (D,)),
])
def test_a_hypothetical_or_a_final_no_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {**BARE["spots"], "upper-right": {"dirty": False, "hole": True}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # "actually" at the end affirms; a plain "going to" is no hypothetical
    ("Drill the center. It's dusty, so sweep it, yeah, do that first actually.", (C, D)),
    ("You are going to drill the center, then sweep it.", (D, C)),
])
def test_an_affirming_actually_keeps_the_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals


def test_taken_back_marks_the_step_before_the_repair() -> None:
    texts = ["Drill the center.", "Then wipe it, actually no", "skip the wiping."]
    assert taken_back(texts, [D, C, C], [0, 1, 1]) == [False, True, False]
    # a take-back with nothing that cancels after it takes nothing back
    assert taken_back(["Drill the center, actually no", "the center is dirty."], [D, "Other"], [0, 0]) == [
        False, False]


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill the center, then clean up the dust (optional).", (D,)),
    ("1) drill the center\n2) optional: brush off the chips", (D,)),
    ("drill the centre, then optionally wipe it", (D,)),
    ("Drill the center, then wipe it; the brush is optional.", (D, C)),  # the tool is free, not the step
])
def test_an_optional_step_is_left_to_the_robot(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals


def test_leaving_a_step_waives_it_but_leaving_a_hole_asks_for_one(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Leave the cleaning for tomorrow and drill the center.", BARE).subgoals == (D,)
    assert planner.plan("Leave a hole in the center.", BARE).subgoals == (D,)


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill the center. Cleaning after... maybe later.", (D,)),
    ("Drill the center, I'll get the cleaning done some other time.", (D,)),
    ("Drill the center; the cleaning can wait.", (D,)),
    ("drill the center. I was gonna say clean up after but nah skip that", (D,)),
    ("Drill the center, then clean it, then drill again? no, skip the second drill", (D, C)),
    # the take-back names the step it waives, said earlier
    ("Drill the center, then wipe it, then drill the upper right. actually forget the wiping.", (D, D)),
])
def test_a_step_put_off_or_waived_by_name_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Clean the center, the others can wait.", (C,)),  # other spots put off, not the step
    ("The center must be clean - the upper right maybe later.", (C,)),
    ("Clean the center, like you did the other day.", (C,)),  # the past, not a deferral
])
def test_a_deferral_of_other_spots_keeps_the_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, BARE).subgoals == subgoals
