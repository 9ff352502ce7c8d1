"""Kinds of phrasing from terse texting and spoken transcripts (blind set scratch8): lower-case spot shorthand,
a "so" + step without its comma, a list of bare steps, the board's state said with a step's keyword, a tool said
absent through a pronoun, and a spot left without its screw. Each kind: two texts it must take, one it must not."""

from __future__ import annotations

import pytest

from exeplan.planning.disambiguation import _events_of, is_negated, split_clause
from exeplan.planning.normaliser import planner_normaliser

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741 - the sub-goals by initial
WORLD = {"spots": {"center": {"dirty": True, "hole": False, "screw": False},
                   "upper-right": {"dirty": True, "hole": False, "screw": False},
                   "bottom-right": {"dirty": True, "hole": False, "screw": False}},
         "tools": ["brush", "cloth", "rag", "driller", "screwdriver", "broom", "sweeper"]}



def _spots(plan) -> set[str]:  # type: ignore[no-untyped-def]
    return {v for _, kind, v in plan.mentioned_mes if kind == "loc"}


@pytest.mark.parametrize(("text", "spot"), [
    ("br -> air hose, blow it clean", "bottom-right"),
    ("drill hole br", "bottom-right"),
    ("ur - cloth wipe", "upper-right"),
    ("screw in @ ur. put driver back after", "upper-right"),
    ("drill bottomright then clean up the chips", "bottom-right"),
    ("clean up a right use the cloth", "upper-right"),
])
def test_lower_case_spot_shorthand_names_the_spot(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    assert _spots(planner.plan(text, WORLD)) == {spot}


@pytest.mark.parametrize("text", ["when ur done, wipe the center", "clean ur tools after you drill the center",
                                  "sweep the center w/ br"])
def test_your_and_brush_are_no_spot(text: str) -> None:
    fixed = planner_normaliser()(text)
    assert "upper right" not in fixed and "bottom right" not in fixed


@pytest.mark.parametrize(("text", "parts"), [
    ("i don't see a hole there yet so drill first", ["i don't see a hole there yet", "so drill first"]),
    ("its dirty and no hole so clean, drill", ["its dirty", "and no hole", "so clean", "drill"]),
    ("it looks so clean already", ["it looks so clean already"]),  # "so" a degree: no cut
])
def test_so_and_a_step_opens_a_clause_without_its_comma(text: str, parts: list[str]) -> None:
    assert split_clause(text) == parts


@pytest.mark.parametrize(("text", "subgoals"), [
    ("screw at bottom right its dirty no hole so clean drill screw in that order", (C, D, I)),
    ("center dirty no hole so sweep drill then screw", (C, D, I)),
    ("use the screw driver on the center then drill the upper right", (I, D)),  # a tool's name, not two steps
])
def test_a_list_of_bare_steps_in_an_unpunctuated_text(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "negated"), [
    ("its clean i think so no need to clean first right?", True),
    ("the spot is clean already, no need to clean it again", True),
    ("make sure it is clean, clean it with the rag", False),
])
def test_a_state_said_with_the_keyword_is_no_mention_of_the_step(text: str, negated: bool) -> None:
    assert is_negated(text, C) is negated


@pytest.mark.parametrize(("text", "tool"), [
    ("Clean the center. I was going to say air hose but it's not on the rack, so use the rag instead.", "rag"),
    ("wipe the center, the brush but it isn't there, so the cloth", "cloth"),
    ("wipe the center with the brush, it's not very dirty", "brush"),  # "it" is the spot: the brush stays
])
def test_a_tool_said_absent_through_a_pronoun_is_not_the_tool(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "tools": ["brush", "cloth", "rag", "driller", "screwdriver"]}
    tools = {v for _, kind, v in planner.plan(text, world).mentioned_mes if kind == "tool"}
    assert tools == {tool}


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Only the bottom right is left without a screw, so put one in there.", (I,)),
    ("the center has no screw yet, put one in", (I,)),
    ("drill the center, no screw needed", (D,)),
])
def test_a_spot_without_its_screw_asks_for_one(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {s: {"dirty": False, "hole": True, "screw": False} for s in WORLD["spots"]}}
    if D in subgoals:
        world = WORLD
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill the center. Once it's done, do sweep away the bits and pieces with the sweeper.", (D, C)),
    ("drill the center, then sweep the bits away", (D, C)),
    ("clean the drill bit, then drill the center", (D,)),  # the bit of the drill: a tool, no clean
])
def test_bits_swept_away_are_debris(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill a hole in the middle. It's clean so you can go right ahead.", (D,)),
    ("First drill a hole in the center, its already clean so go ahead.", (D,)),
    ("Drill the center, it is clean, then clean it again after.", (D, C)),  # the clean of its own clause stays
])
def test_a_spot_said_clean_asks_for_no_clean(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Bottom right needs cleaning first and drilling since there is no hole, then put the screw in.", (C, D, I)),
    ("the center needs cleaning and drilling because it is dirty, then a screw", (C, D, I)),
    ("the center needs cleaning since it is dirty", (C,)),
])
def test_a_bare_conjunct_keeps_its_step_before_a_reason(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "expected"), [
    ("Then put in a scru.", "Then put in a screw."),
    ("scru in the center pls", "screw in the center please"),
    ("scrub the center", "scrub the center"),
])
def test_screw_spelt_as_it_sounds(text: str, expected: str) -> None:
    assert planner_normaliser()(text) == expected


@pytest.mark.parametrize(("text", "subgoals"), [
    # a goal describer's tool or thing standing for its step after "so" / "but"
    ("Center needs a screw. No hole in the center yet so driller first, then screwdriver.", (D, I)),
    ("The goal is a screw in the center. There's no hole there yet though, so a hole first and then the screwdriver.",
     (D, I)),
    ("The center is dirty, so a cloth over it first, then drill it.", (C, D)),
    ("Drill the center so it holds a screw later.", (D,)),  # a purpose with its own subject: no step of its own
])
def test_a_tool_or_thing_after_so_names_its_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "parts"), [
    ("No hole in the center yet so driller first", ["No hole in the center yet", "so driller first"]),
    ("It looks ok to me but a quick pass with the broom", ["It looks ok to me", "but a quick pass with the broom"]),
    ("drill it so it holds", ["drill it so it holds"]),  # "so" before a subject of its own: a purpose, no cut
])
def test_so_or_but_before_what_may_be_a_step_is_a_cut(text: str, parts: list[str]) -> None:
    assert split_clause(text) == parts


@pytest.mark.parametrize(("text", "tool"), [
    # a rambler names a tool, then says it is not there: no step's tool, wherever it was named
    ("wipe the center with the cloth-- no the cloth's gone, uh, use the rag.", "rag"),
    ("Clean the center. Use the br-- the broom's not there, use the sweeper then.", "sweeper"),
    ("Sweep the center with the broom. Use nothing else unless the broom is not there.", "broom"),  # a condition
    ("grab the brush and... actually no, the cloth is better. wipe the center with the cloth.", "cloth"),  # a repair
])
def test_a_tool_said_absent_anywhere_is_no_steps_tool(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "tools": ["brush", "rag", "sweeper", "driller", "screwdriver"]}
    tools = {v for _, kind, v in planner.plan(text, world).mentioned_mes if kind == "tool"}
    assert tools == {tool}


@pytest.mark.parametrize(("text", "subgoals"), [
    # a rambler's restart and summary: one drill, one clean
    ("Drill at the bottom... the bottom right. Then clean up the dust after. Drill, then clean.", (D, C)),
    ("Center's dirty. clean it first and then drill the hole. then clean again after, the chips, clean again",
     (C, D, C)),
    ("wipe the center, then wipe it again", (C, C)),  # "again" said once: another clean
])
def test_a_restated_step_is_one_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Clean the bottom right spot even if it looks ok.", (C,)),
    ("wipe the bottom right even though it looks clean", (C,)),
    ("Bottom right should be clean. I think it already is but it should be gone over with the rag anyway.", (C,)),
    ("Bottom right should be clean. It looks ok to me but a quick pass with the broom, just to be sure.", (C,)),
    ("wipe the bottom right if it is dirty", ()),  # a condition the clean board does not meet
])
def test_a_concession_is_no_condition(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "bottom-right": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("drill the center. I'd say sweep after but the sweeper's not there so forget it.", (D,)),
    ("drill the center, then clean. actually hold off on the cleaning", (D,)),
    ("drill the center. I'd say drill it slowly.", (D,)),  # a hedge that asks for the step
])
def test_a_hypothetical_or_held_off_step_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a rambler's take-backs: "never mind, not now", "actually later", "no, X only" across a fragment sentence
    ("put a screw in the bottom right. oh and also clean the center- no never mind, not now. just the screw", (I,)),
    ("Center needs a screw, drill one first. then clean it, actually later, do the cleaning later", (D, I)),
    ("make a hole in the center. drill, then clean it up after. or... no, drill only, leave the cleaning", (D,)),
    ("drill the center. then clean out the dust, actually maybe skip that, no, clean it, better safe.", (D, C)),
])
def test_a_rambler_takes_a_step_back(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "bottom-right": {"dirty": False, "hole": True, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # the tool is all the writer says of a step no other clause asks for
    ("Upper right is dirty. Use the rag since there is no cloth. Slowly, and do not clean the others until told.",
     (C,)),
    ("There is no hole at the center, so drill one first. Don't install it unless the hole is there. Then use the "
     "screwdriver, slowly.", (D, I)),
    ("Drill the center. Use the driller.", (D,)),  # the drill is asked for: its tool, no second step
])
def test_a_lone_tool_names_the_step_nothing_else_asks_for(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill the center. Oh, um, should I say clean it first? It's clean I think. So just drill it.", (D,)),
    ("Could the center end up with a screw in it? It looks clean but has no hole so far.", (I,)),
    ("center um drill the whole first and then screw it in", (D, I)),
    ("drill the center, then wipe the whole thing", (D, C)),  # "the whole thing": no hole
])
def test_a_question_of_wording_so_far_and_the_whole(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("clauses", "labels", "order"), [
    # a step "after" one named before it comes right after that one, not after the steps said between
    (["drill bottom right first", "then put screw", "dont forget clean after the drilling"], [D, I, C], [D, C, I]),
    (["Drill the center", "then the screw", "clean up after drilling"], [D, I, C], [D, C, I]),
    (["Install the screw after drilling the hole."], [I], [D, I]),  # the step named only in the fragment
])
def test_a_step_after_a_named_step_comes_right_after_it(clauses: list, labels: list, order: list) -> None:
    events, *_ = _events_of(clauses, labels, [0] * len(clauses), None)
    assert [e.subgoal for e in events] == order


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Drill the center. The drill shavings should be gone at the end too.", (D, C)),
    ("The center should be clean - it may look ok but a pass with the brush won't hurt, slowly.", (C,)),
    # the cue of a bare conjunct is its pair's too: both beforehand
    ("I need a screw installed at the center. Spot should be cleaned and drilled before hand.", (C, D, I)),
])
def test_a_goal_describers_debris_concession_and_beforehand(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "spot"), [
    # the spot a step is aligned with is the term of a comparison, not its place
    ("A screw at upper right, drill it first. Precisely, it has to line up with the one in the center.", "upper-right"),
    ("Drill the upper right, matching the one at the center.", "upper-right"),
    ("clean up the center", "center"),  # "clean up": no alignment
])
def test_a_spot_aligned_with_is_no_place(planner, text: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    assert {v for _, kind, v in planner.plan(text, WORLD).mentioned_mes if kind == "loc"} == {spot}


@pytest.mark.parametrize(("text", "subgoals"), [
    # a state wished for after the steps is read on the board they leave: drilling leaves chips
    ("One hole at the center, with the drill. Afterwards the spot should be clean of shavings, the rag is fine.",
     (D, C)),
    ("Drill the center. The area should be clean again after that.", (D, C)),
    ("The center should be clean.", ()),  # said of the board as it is: the center is clean already
])
def test_a_state_wished_for_afterwards_is_read_after_the_steps(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "label", "negated"), [
    ("Go to the center and brush the dirt away. thats it, no drilling or screws.", D, True),
    ("thats it, no drilling or screws", I, True),  # the conjunct of the negated -ing form
    ("Don't worry about the dirt on the top right.", C, True),
    ("make sure no dust remains after you clean", C, False),  # "no" before a thing, no step
])
def test_no_before_a_steps_ing_form_and_dont_worry_about(text: str, label: str, negated: bool) -> None:
    assert is_negated(text, label) is negated
