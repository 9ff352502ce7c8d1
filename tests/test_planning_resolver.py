"""The step resolver: one step per intended action, by the mentions' spots and the world's rules.

The sentences are written for these tests (each kind of phrasing with two or more wordings), not taken from
any lab set.
"""

from __future__ import annotations

import pytest

from exeplan.planning.resolver import keep, mention_spots
from exeplan.vocabulary import CLEAN as C
from exeplan.vocabulary import DRILL as D
from exeplan.vocabulary import INSTALL as I
from exeplan.world import World

HOLE_AT_CENTER = {"spots": {"center": {"hole": True}}}
SCREW_UPPER_RIGHT = {"spots": {"upper-right": {"dirty": True, "hole": True, "screw": True}}}



@pytest.mark.parametrize(("text", "world", "expected"), [
    # A goal stated first and the step in its place later: one step, in the later place.
    ("We need a screw in the center. There is no hole yet, so drill one first. Then put the screw in.", None, (D, I)),
    ("I want a hole at the bottom right. Wipe it first, then drill the hole.", {"spots": {"bottom-right": {
        "dirty": True}}}, (C, D)),
    # A description of the board with a task word is no step when the board already is so.
    ("There's already a hole at the center, so just put a screw in it.", HOLE_AT_CENTER, (I,)),
    ("The center has a hole already. Install a screw there.", HOLE_AT_CENTER, (I,)),
    ("Clean the upper right, carefully around the screw that is in it.", SCREW_UPPER_RIGHT, (C,)),
    # A condition the world has met.
    ("Drill a hole in the center unless there is one already.", HOLE_AT_CENTER, ()),
    # Said again, but meant again: two steps.
    ("Wipe the center spot and wipe it again.", None, (C, C)),
    ("Clean the center, drill a hole there, then clean it once more.", None, (C, D, C)),
    # The same sub-goal at two spots is two steps.
    ("Clean the center, then clean the upper right.", None, (C, C)),
    # A sequence said again as a summary is one sequence ...
    ("drill a hole upper right and then clean up after. drill then clean. upper right", None, (D, C)),
    ("Drill the center, then wipe it afterwards. So: drill, then wipe.", None, (D, C)),
    # ... but a step ordered before a later mention of a goal's step goes before it.
    ("Bottom right needs a hole. It is dirty so it should be cleaned before drilling.", None, (C, D)),
])
def test_one_step_per_intended_action(planner, text: str, world: dict | None,  # type: ignore[no-untyped-def]
                                      expected: tuple[str, ...]) -> None:
    assert planner.plan(text, world).subgoals == expected


def test_what_a_merged_mention_states_goes_to_its_step(planner) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan("We need a screw in the center. Drill a hole first, then put the screw in.")
    assert plan.subgoals == (D, I)
    assert (I, "loc", "center") in plan.mentioned_mes  # said in the goal, kept with the step


def test_mention_spots_carry_the_previous_spot() -> None:
    assert mention_spots([None, "center", None, "upper-right"], [0, 1, 2, 3]) == [
        "center", "center", "center", "upper-right"]
    assert mention_spots(["center", None], [1, 0]) == ["center", "center"]


def test_keep_by_the_world() -> None:
    world = World.from_json(HOLE_AT_CENTER)
    assert keep([D, I], ["center", "center"], world) == {1: [0, 1]}
    assert keep([I, I], ["center", "upper-right"], world) == {0: [0], 1: [1]}
    assert keep([C, C], ["center", "center"], World(), again=[False, True]) == {0: [0], 1: [1]}


@pytest.mark.parametrize(("text", "expected"), [
    # An install said before the drill at its spot runs after it (it needs the hole).
    ("Put a screw in the center. Oh, and drill the hole there first.", (D, I)),
    ("Install a screw at the upper right, then drill the hole at the upper right.", (D, I)),
    # ... at another spot the order stays.
    ("Install a screw at the center, then drill a hole at the upper right.", (I, D)),
    # "do that first" sends the step before it to the front.
    ("Screw one into the center. It's dusty, so sweep it, yeah, do that first.", (C, I)),
    ("Drill at the bottom right. Wipe it off, do it first.", (C, D)),
    # "before you drill" after a clause of its own step belongs to the clause after it
    ("Screw goes in the upper right. But first it needs a hole, and before you drill, clean it, it's dirty.",
     (C, D, I)),
    ("A screw at the center please. It needs a hole first, and before you drill, wipe the dust off.", (C, D, I)),
])
def test_the_order_the_world_and_back_references_ask_for(planner, text: str,  # type: ignore[no-untyped-def]
                                                        expected: tuple[str, ...]) -> None:
    assert planner.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("The center should end up with a screw in it, hole drilled first and then the screw installed.", (D, I)),
    ("I want a screw at the center. A hole has to be drilled first and the chips cleared away before the screw "
     "goes in.", (D, C, I)),
])
def test_reduced_passives_of_a_goal_are_steps(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == expected


def test_past_narration_with_an_agent_is_still_no_step(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Yesterday the old robot drilled too deep. Clean the center now.").subgoals == (C,)


@pytest.mark.parametrize(("text", "expected", "tool"), [
    ("center: clean, drill, then screw. use cloth for cleaning", (C, D, I), "cloth"),
    ("Wipe the center, drill a hole there and put a screw in. For the wiping take the rag.", (C, D, I), "rag"),
    # what the tool is for may be what its step removes, and the tool may stand alone before it
    ("It's dirty and has no hole, so: clean surface, then a hole, then the screw. brush for the dirt.", (C, D, I),
     "brush"),
    ("Clean the center, drill a hole and put a screw in. Use the cloth for the dust.", (C, D, I), "cloth"),
    ("Clean the center. Rag for that.", (C,), "rag"),
])
def test_a_tool_named_for_a_step_is_that_step(planner, text: str, expected: tuple,  # type: ignore[no-untyped-def]
                                             tool: str) -> None:
    plan = planner.plan(text, {"spots": {"center": {"dirty": True}}})
    assert plan.subgoals == expected and (C, "tool", tool) in plan.mentioned_mes


def test_a_tool_note_without_its_step_is_the_step() -> None:
    from exeplan.planning.resolver import merge_instrumental
    assert merge_instrumental([D, C], [False, True]) == {}


@pytest.mark.parametrize("text", [
    "The result I want is a hole at the bottom right. That spot is dirty, so clean it before you drill. Don't touch "
    "the center, it has a hole already.",
    "I want a hole at the bottom right. It's dusty, so wipe it before you drill. The center already has its hole.",
])
def test_a_postposed_subordinate_step_stays_in_its_sentence(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {"bottom-right": {"dirty": True}, "center": {"hole": True}}}
    assert planner.plan(text, world).subgoals == (C, D)


def test_an_opening_subordinate_clause_still_refers_to_the_next_sentences_step(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Before you drill, wipe the center. Then drill the hole.").subgoals == (C, D)


@pytest.mark.parametrize(("text", "world", "expected"), [
    ("What I need is a screw in the upper right. The spot is dirty and hasn't been drilled yet, so that should be "
     "sorted first.", {"spots": {"upper-right": {"dirty": True}}}, (C, D, I)),
    ("The center spot is dirty and that needs sorting out. A cloth should be used for it.",
     {"spots": {"center": {"dirty": True}}}, (C,)),
    ("We want a screw at the center. There's no hole yet, please take care of that first.", None, (D, I)),
])
def test_that_needs_doing_asks_for_what_the_description_names(planner, text: str,  # type: ignore[no-untyped-def]
                                                              world: dict | None, expected: tuple) -> None:
    assert planner.plan(text, world).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("Bottom-right has to have a hole when we're finished. It's dirty at the moment so it should be cleaned before, "
     "and the dust from the drilling cleaned up after too.", (C, D, C)),
    ("Drill the center. It is dusty, so wipe it before.", (C, D)),
    ("Drill the center and clean up the mess after, like before.", (D, C)),  # "like before": as last time
])
def test_before_at_the_end_of_a_clause(planner, text: str, expected: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {"spots": {"center": {"dirty": True}, "bottom-right": {"dirty": True}}}
    assert planner.plan(text, world).subgoals == expected
