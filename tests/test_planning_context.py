"""Clauses without a step that say something of a step: a tool, a requirement, the spot described or a heading.

Sentences written for these tests (two or more wordings of each kind).
"""

from __future__ import annotations

import pytest

from exeplan.planning.disambiguation import spot_context, states_mes
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I


@pytest.mark.parametrize(("text", "expected"), [
    ("Perhaps use the cloth.", True), ("A brush should do the trick.", True), ("Nice and slowly.", True),
    ("Go slow, please.", True),
    ("The brush is missing.", False), ("No cloth on the rack today.", False), ("Is the brush wet?", False),
])
def test_states_mes(text: str, expected: bool) -> None:
    assert states_mes(text) is expected


@pytest.mark.parametrize(("text", "expected"), [
    ("Sequence for bottom-right:", "heading"), ("Center spot:", "heading"),
    ("The center is dirty.", "spot"), ("Upper right has no hole yet.", "spot"),
    ("sorry, I mean the center spot.", "repair"), ("Actually, the upper right.", "repair"),
    ("Bottom right again.", "heading"), ("the center spot now", "heading"),
    ("upper right is done, now the bottom right.", "spot"),
    ("Thank you.", None), ("The center and the upper right are dirty.", None), ("Is the center dirty?", None),
    # a spot waived by a negation or omission is no step's
    ("No need to bother with the center spot.", None), ("dont touch the center", None),
    ("no need to do the upper right.", None),
])
def test_spot_context(text: str, expected: str | None) -> None:
    assert spot_context(text) == expected


@pytest.mark.parametrize(("text", "mes"), [
    ("Please drill a hole in the center. Be precise about it.", (D, "req", "precisely")),
    ("Clean the upper right. Perhaps use the cloth.", (C, "tool", "cloth")),
    ("Gently, put a screw in at the center.", (I, "req", "slowly")),
])
def test_a_tool_or_requirement_said_apart_goes_to_its_step(planner, text: str,  # type: ignore[no-untyped-def]
                                                           mes: tuple[str, str, str]) -> None:
    assert mes in set(planner.plan(text).mentioned_mes)


def test_a_described_spot_goes_to_the_next_step(planner) -> None:  # type: ignore[no-untyped-def]
    for text in ("The bottom right is dirty. Wipe it off.", "Bottom right dirty. wipe it"):
        plan = planner.plan(text)
        assert plan.subgoals == (C,) and (C, "loc", "bottom-right") in set(plan.mentioned_mes), text


def test_a_heading_goes_to_every_step_under_it(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("Sequence for bottom-right:\n1. Clean the spot.\n2. Drill a hole.")
    assert plan.subgoals == (C, D)
    assert {(C, "loc", "bottom-right"), (D, "loc", "bottom-right")} <= set(plan.mentioned_mes)


@pytest.mark.parametrize(("text", "spot"), [
    ("Wipe the bottom right... sorry, I mean the center spot.", "center"),
    ("Drill at the upper right, no wait, the bottom right.", "bottom-right"),
])
def test_a_self_repair_takes_the_spot_back(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text)
    assert len(plan.steps) >= 1 and plan.steps[-1].mes.loc == spot


@pytest.mark.parametrize(("text", "tool"), [
    ("Clean the center. The rag isn't there, so use the cloth instead.", "cloth"),
    ("Sweep the center; the broom is missing, take the sweeper.", "sweeper"),
    ("Sweep the center with the brush, no, the broom.", "broom"),
])
def test_a_tool_said_absent_is_not_the_steps(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).steps[0].mes.tool == tool


@pytest.mark.parametrize(("text", "spot"), [
    ("Upper right is done, now the bottom right. Drill a hole there.", "bottom-right"),
    ("The center has its screw already, now do the upper right. Wipe it.", "upper-right"),
])
def test_now_moves_the_talk_to_the_next_spot(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text)
    assert plan.steps and plan.steps[-1].mes.loc == spot


def test_a_spot_named_alone_heads_the_steps_after_it(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("Bottom right again. Wipe it first, then drill it.")
    assert plan.subgoals == (C, D)
    assert {(C, "loc", "bottom-right"), (D, "loc", "bottom-right")} <= set(plan.mentioned_mes)


@pytest.mark.parametrize(("text", "tool"), [
    ("sweep the bottom right with the brush, no, the broom", "broom"),
    ("okay so wipe the center with the rag uh no the cloth", "cloth"),
])
def test_a_repaired_tool_is_no_tool_being_cleaned(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, {"spots": {"center": {"dirty": True}, "bottom-right": {"dirty": True}}})
    assert plan.subgoals == (C,)
    assert (C, "tool", tool) in plan.mentioned_mes


def test_cleaning_a_tool_is_still_no_clean_step(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Clean the brush. Then drill a hole at the center.").subgoals == (D,)
    assert planner.plan("Please clean the brush first.").subgoals == ()


@pytest.mark.parametrize(("text", "expected"), [
    ("sweeper on bottom right -> drill", (C, D)),
    ("Use the drilling machine on the center spot, then wipe the shavings off with a rag.", (D, C)),
    ("center is dusty. air hose it", (C,)),
])
def test_a_tool_standing_for_its_step(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    dirty = {"spots": {"center": {"dirty": True}, "bottom-right": {"dirty": True}}}
    assert planner.plan(text, dirty).subgoals == expected


@pytest.mark.parametrize(("text", "spot"), [
    ("Drill at the spot nearest the bottom edge on the right.", "bottom-right"),
    ("Drill a hole on the right-hand side at the top.", "upper-right"),
    ("both right spots are free. drill the upper one", "upper-right"),
    ("drill the lower one please", "bottom-right"),
])
def test_a_spot_described_by_its_coordinate(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text)
    assert plan.subgoals == (D,) and (D, "loc", spot) in plan.mentioned_mes


def test_no_spot_is_composed_off_the_board_or_from_a_direction(planner) -> None:  # type: ignore[no-untyped-def]
    assert not any(k == "loc" for _, k, _ in planner.plan("Drill at the lower left.").mentioned_mes)
    assert not any(k == "loc" for _, k, _ in planner.plan("Wipe the spot from the top down.").mentioned_mes)


@pytest.mark.parametrize("text", ["The center is dirty, so first clean with the brush and then drill a hole.",
                                  "Center is dusty, so wipe it with the brush, then drill."])
def test_a_statement_of_state_glued_to_a_step_does_not_veto_it(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, {"spots": {"center": {"dirty": True}}})
    assert plan.subgoals == (C, D) and (C, "tool", "brush") in plan.mentioned_mes


@pytest.mark.parametrize("text", ["Clean the center with the brush. No cloth in the rack, the brush is fine.",
                                  "Wipe the center with the brush. No rag today, so the brush it is."])
def test_a_no_that_opens_another_clause_repairs_nothing(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, {"spots": {"center": {"dirty": True}}})
    assert (C, "tool", "brush") in plan.mentioned_mes


@pytest.mark.parametrize("text", [
    "Wash the dishes in the sink.", "Please clean the kitchen table.", "Go and screw the lid on the jar.",
    # The tagger's slips on an opening imperative, the object as an apposition, a compound that says where:
    "Vacuum the hallway.", "Clean the garage, please.", "Mop the laundry floor.", "Wipe the kitchen counter top.",
    # The dirt taken off a surface that is no thing of ours:
    "Wipe the fingerprints off the fridge door.", "Get the crumbs off the couch.",
    # Step words that only name a thing:
    "Take the towels to the washing machine.", "Stack the clean mugs in the cupboard.",
    # The speaker's own step:
    "Hand me the nails while I screw the hinge on.",
])
def test_a_step_verb_on_a_thing_outside_the_workcell_is_no_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == ()


@pytest.mark.parametrize(("text", "expected"), [
    ("Wipe the surface with the rag.", (C,)),          # a thing of the workcell, no spot named
    ("Clean the grease off the center.", (C,)),        # dirt by another name, at a spot
    ("next rub the suurface clean with the rag", (C,)),  # misspelt: the spelling corrector knows the word
    ("Clean center first, then drill.", (C, D)),          # "clean" read as an adjective of a spot is the step
    ("Wipe the dust off the board.", (C,)),              # the dirt off a thing of the workcell
])
def test_a_step_on_the_workcell_stays(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, {"spots": {"center": {"dirty": True}}}).subgoals == expected


@pytest.mark.parametrize("text", ["Install a screw at the center. Keep the other tools clear of the spot.",
                                  "Put a screw in the center hole. Then put the screwdriver back.",
                                  "Screw one in at the center. Afterwards move the tools out of the way."])
def test_moving_the_tools_is_no_clean_step(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, {"spots": {"center": {"hole": True}}}).subgoals == (I,)


@pytest.mark.parametrize("text", ["Drill the center. Then you are finished, clean up is not needed.",
                                  "Drill a hole at the center; the clean up afterwards can be skipped."])
def test_a_clean_up_waived(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == (D,)


@pytest.mark.parametrize(("text", "expected"), [
    ("bottom right screw but you gotta drill it first theres nothing there then screw it in", (D, I)),
    ("Put a screw in the center, but drill it first.", (D, I)),
])
def test_a_step_after_but(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == expected


def test_a_tool_after_i_mean_is_the_tool_meant_not_an_object(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("drill the center and sweep up after with the broom i mean the sweeper")
    assert plan.subgoals == (D, C) and (C, "tool", "sweeper") in plan.mentioned_mes


@pytest.mark.parametrize("text", ["bottom right needs a hole but its dirty so brush it first then drill it",
                                  "center needs a hole but its dusty so wipe it first then drill it"])
def test_a_postposed_first_before_then_stays_with_its_clause(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {"center": {"dirty": True}, "bottom-right": {"dirty": True}}}
    assert planner.plan(text, world).subgoals == (C, D)


@pytest.mark.parametrize("text", ["Drill the upper right spot. Afterwards please clean up the mess so it doesn't look "
                                  "like the center does now.",
                                  "Drill the upper right, then wipe it so it is cleaner than the center."])
def test_a_spot_in_a_comparison_is_not_the_steps(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text)
    assert plan.subgoals == (D, C)
    assert all(s.mes.loc == "upper-right" for s in plan.steps)


@pytest.mark.parametrize("text", ["same thing we did at the center, but at the upper right: clean it, drill a hole, "
                                  "then put the screw in",
                                  "Like yesterday at the center, but on the upper right: clean, drill, then a screw."])
def test_but_at_another_spot_moves_the_talk_there(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {"center": {"hole": True, "screw": True}, "upper-right": {"dirty": True}}}
    plan = planner.plan(text, world)
    assert plan.subgoals == (C, D, I) and all(s.mes.loc == "upper-right" for s in plan.steps)


def test_but_not_a_spot_is_no_move(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("Clean the center, but not the upper right.", {"spots": {"center": {"dirty": True}}})
    assert plan.subgoals == (C,) and plan.steps[0].mes.loc == "center"


def test_like_one_spot_but_on_another_is_a_heading_of_the_other(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("Like the upper right but on the bottom right. Drill then screw.")
    assert plan.subgoals == (D, I) and all(s.mes.loc == "bottom-right" for s in plan.steps)


@pytest.mark.parametrize(("text", "spot"), [
    ("Center again. Blow it out with the air hose, like you did bottom right.", "center"),
    ("Bottom right next. Drill it first same as you did on center.", "bottom-right"),
])
def test_a_spot_where_the_step_was_done_before_is_no_target(planner, text: str,  # type: ignore[no-untyped-def]
                                                            spot: str) -> None:
    plan = planner.plan(text, {"spots": {"center": {"dirty": True}}})
    assert plan.steps and all(s.mes.loc == spot for s in plan.steps)
