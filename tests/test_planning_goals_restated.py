"""Kinds of phrasing from the blind sets scratch40 to scratch42 (goal describers, supervisors, conditions writers): a
goal stated before the steps that spell it out is one of those steps, not another ("A screw at upper right is the
goal. ... then the screwdriver"), and gives that step its spot; a spot refused or kept clear of is not the step's
("keep the tools away from the bottom right", "not the upper right", "the one at bottom right isn't it"), nor is a
hole or screw to keep away from a step ("Keep tools away from the upper right screw"); a consequence said with a
demonstrative subject asks for nothing ("that order keeps the joint clean"), and a hole that comes first is a step
("so a hole comes first"; steps.json also has "Hole first with the drill" and "then the screwdriver for the screw").
Each kind: texts it must take, and one
it must not."""

from __future__ import annotations

import pytest
from planning_helpers import DIRTY_WORLD, C, D, I

from exeplan.annotation.parsing import Parser
from exeplan.planning.disambiguation import Event, Skeleton
from exeplan.planning.planner import (
    _continues_a_statement,
    _pieces_step,
    _step_before_its_reason,
    _with_goal_statements_said,
    _with_goals_restated,
    consistent_label,
    distractor_reason,
)
from exeplan.planning.repairs import REFUSALS, refused
from exeplan.vocabulary import LEXICON, OTHER, words

GOAL = "A screw at upper right is the goal."


@pytest.mark.parametrize(("texts", "labels", "sentences", "kept"), [
    # a goal alone in its sentence, spelled out by a later step: that step, no new one
    ([GOAL, "so drilling comes first", "then the screwdriver."], [I, D, I], [0, 1, 1], [OTHER, D, I]),
    (["The center should have a hole in it.", "Center is clean", "so just drill"], [D, OTHER, D], [0, 1, 1],
     [OTHER, OTHER, D]),
    # not: a goal sharing its sentence with another step (both are steps), or a later mention that only anchors
    (["Center spot should be cleaned", "and then have a hole drilled.", "The drill shavings should be gone too."],
     [C, D, C], [0, 0, 1], [C, D, C]),
    (["Upper right needs a hole.", "After the drilling", "clean it"], [D, D, C], [0, 1, 1], [D, D, C]),
    # not: a goal no later sentence spells out
    ([GOAL, "Use the screwdriver."], [I, OTHER], [0, 1], [I, OTHER]),
])
def test_a_goal_stated_before_its_steps_is_one_of_them(texts: list, labels: list, sentences: list,
                                                       kept: list) -> None:
    got, restated = _with_goal_statements_said(texts, labels, sentences, [False] * len(texts))
    assert got == kept
    assert bool(restated) == (kept != labels)


def test_the_goal_statement_goes_to_the_step_it_restates() -> None:
    skeleton = Skeleton(events=(Event(D, ("so drilling comes first", GOAL), 1, 1),
                                Event(I, ("then the screwdriver.",), 1, 2)), dropped=())
    out = _with_goals_restated(skeleton, [(GOAL, "then the screwdriver.")])
    assert [e.texts for e in out.events] == [("so drilling comes first",), ("then the screwdriver.", GOAL)]
    assert _with_goals_restated(skeleton, [(GOAL, "not a step's clause")]) == skeleton


def test_a_goal_first_plans_each_step_once_at_its_spot(planner) -> None:  # type: ignore[no-untyped-def]
    world = {**DIRTY_WORLD, "spots": {**DIRTY_WORLD["spots"],
                                      "upper-right": {"dirty": False, "hole": False, "screw": False}}}
    plan = planner.plan("The upper right should end up with a screw in it. There's no hole there yet, so drill one "
                        "first, and then put the screw in with the screwdriver.", world)
    assert plan.subgoals == (D, I)
    assert ("InstallScrew", "loc", "upper-right") in plan.mentioned_mes


@pytest.mark.parametrize("pattern", REFUSALS.patterns, ids=[p["name"] for p in REFUSALS.patterns])
def test_every_refusal_refuses_a_spot_in_its_examples_only(pattern: dict) -> None:
    assert len(pattern["examples"]) >= 2 and pattern["counterexamples"]
    for text in pattern["examples"]:
        toks = words(text)
        assert refused(LEXICON.find("spot", toks), toks), text
        assert REFUSALS.match_one(pattern, text), text
    for text in pattern["counterexamples"]:
        toks = words(text)
        assert not refused(LEXICON.find("spot", toks), toks), text


@pytest.mark.parametrize(("text", "subgoal", "spot"), [
    ("Center is clean so just drill, and keep the tools away from the bottom right while you work.", D, "center"),
    ("Put a screw in the bottom right hole, not the upper right one.", I, "bottom-right"),
    ("Drill a hole there, not at the center, at bottom right.", D, "bottom-right"),
    ("The one at center isn't it, drill a hole at the bottom right.", D, "bottom-right"),
])
def test_a_refused_spot_is_not_the_steps(planner, text: str, subgoal: str, spot: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, DIRTY_WORLD)
    assert (subgoal, "loc", spot) in plan.mentioned_mes
    assert [m for m in plan.mentioned_mes if m[1] == "loc"] == [(subgoal, "loc", spot)]


@pytest.mark.parametrize(("text", "label", "vetoed"), [
    ("Keep tools away from the upper right screw.", I, True),
    ("and keep the tools away from the bottom right hole while you're at it.", D, True),
    ("Keep the screw clear of the hole.", D, True),
    ("drill it, then keep away from the screw", D, False),  # the drill is asked for
    ("then the screw - that order keeps the joint clean.", C, True),
    ("which keeps the spot clean", C, True),
    ("which means a hole there first", D, False),  # an inference that asks for its step
    ("that gets cleaned after", C, False),
    # a hole or screw that comes in the sequence is its step; one that comes out some way is a purpose
    ("so a hole comes first", D, False),
    ("so the hole comes out clean", D, True),
    # a purpose of the board or a part to come, in a modal passive, is a later use; the spot's is its step
    ("so the board can be mounted.", I, True),
    ("so that the bracket can be screwed on", I, True),
    ("so the spot can be drilled", D, False),
    # a later use said by a controlled verb: its subject is the controller's
    ("It's meant to be clean for the screw later.", I, True),
    ("It should be clean for the screw later.", I, True),
    # debris that has to go is asked to go; debris that does something is remarked on
    ("The dirt there has to go first", C, False),
    ("the dirt would throw the bit off", C, True),
    # a thing its step word describes, in the sequence, is the step
    ("so a clean surface comes first", C, False),
    ("so the surface comes out clean", C, True),  # a purpose
    # a state after "once" or "when" says when the step after it is done
    ("once it's clean drill a hole in it.", D, False),
    ("when it is clean drill it", D, False),
    ("once it's clean", C, True),  # the state alone
    # a reason the parser rooted at its conjunction is read from its verb
    ("since drilling leaves chips.", C, True),
    ("since the drill leaves chips.", C, True),
    # a step said with a word of order, then a reason or purpose: what the reason states is not the clause's
    ("driller first since no hole there yet", D, False),
    ("So: brush first so the surface is clear", C, False),
    ("no hole there yet", D, True),  # the statement alone
    ("bottom right already got its screw last time, so now do upper right.", I, True),  # "last time": earlier work
])
def test_keeping_clear_and_consequences_are_no_steps(parser: Parser, text: str, label: str, vetoed: bool) -> None:
    units = list(parser.parse_instructions([text])[0].units)
    assert (distractor_reason(text, label, units) is not None) == vetoed


@pytest.mark.parametrize(("text", "subgoals"), [
    # the piece that names the detector's step only says the board has it: the other piece's step is the unit's
    ("center has a hole already so just screw it in slowly", (I,)),
    ("upper right has hole already, only put the screw, no need drill", (I,)),
    # not when the state calls for that step: "no hole there yet, which means drilling first"
    ("No hole at the center yet, so drill it", (D,)),
])
def test_a_piece_that_only_states_the_board_names_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**DIRTY_WORLD, "spots": {**DIRTY_WORLD["spots"], "center": {"dirty": False, "hole": True, "screw": False},
                                      "upper-right": {"dirty": False, "hole": True, "screw": False}}}
    if subgoals == (D,):
        world = DIRTY_WORLD
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a hole or screw the step goes round describes the spot, whatever the tagger makes of "round"
    ("center is filthy. sweeper over it, careful round the screw", (C,)),
    ("br wipe down w cloth, careful round the hole", (C,)),
    ("drill round the center", (D,)),  # no hole or screw: the drill is asked for
])
def test_a_hole_or_screw_to_go_round_names_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**DIRTY_WORLD, "spots": {s: {"dirty": True, "hole": True, "screw": True} for s in DIRTY_WORLD["spots"]}}
    if subgoals == (D,):
        world = DIRTY_WORLD
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "parts"), [
    # "so the <tool>" opens the step the tool stands for, cut off the state before it
    ("there is no hole there yet so the driller comes first",
     ["there is no hole there yet", "so the driller comes first"]),
    ("clean it so the brush goes over it", ["clean it", "so the brush goes over it"]),
    ("it is dirty so the hole is not clean", ["it is dirty so the hole is not clean"]),  # no tool after "so the"
])
def test_so_the_tool_opens_a_step(text: str, parts: list) -> None:
    from exeplan.planning.disambiguation import split_clause

    assert split_clause(text) == parts


@pytest.mark.parametrize(("text", "subgoals"), [
    # a list after a heading word: its first item is a step too ("Ideally: clean, hole, screw")
    ("The bottom right will eventually hold a screw. Its dirty and has no hole yet. Ideally: clean, hole, screw. "
     "cloth for the cleaning.", (C, D, I)),
    ("Plan: clean, drill, screw.", (C, D, I)),
])
def test_a_list_after_a_heading_word(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, DIRTY_WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "step"), [
    # a hole ready for, waiting for or meant to take its screw asks for the screw (goals.json); one for later does not
    ("The center hole is ready for its screw.", I),
    ("The upper right hole is meant to take a screw, sitting flush with the surface.", I),
    ("so the hole is ready for a screw later.", None),
    ("ideally the chips are cleaned up afterwards so the board looks tidy.", C),  # afterwards: not another time
    ("the hole is not ready for a screw", None),
])
def test_a_hole_ready_for_its_screw_asks_for_it(text: str, step: str | None) -> None:
    from exeplan.planning.goals import wished_step

    assert wished_step("", text) == step


def test_the_alternative_the_parser_cut_off_a_negation_is_negated(planner) -> None:  # type: ignore[no-untyped-def]
    world = {**DIRTY_WORLD, "spots": {s: {"dirty": True, "hole": True, "screw": False} for s in DIRTY_WORLD["spots"]}}
    text = "Clean the bottom right spot with the cloth, but don't bother with the hole or putting a screw in."
    assert planner.plan(text, world).subgoals == (C,)
    assert planner.plan("Clean the bottom right spot with the cloth, and then putting a screw in.", world).subgoals == (
        C, I)


def test_a_question_to_oneself_asks_for_no_step() -> None:
    from exeplan.planning.retractions import taken_back

    texts = ["clean it with the rag first", "then drill", "no wait, do I need clean...", "yes clean it first"]
    assert taken_back(texts, [C, D, C, C], [0, 0, 1, 2]) == [False, False, True, False]
    assert taken_back(["clean it", "then drill", "you need to clean it after"], [C, D, C], [0, 0, 1]) == [False] * 3


@pytest.mark.parametrize(("text", "subgoals"), [
    # a unit cut into pieces whose step-naming pieces each state the board, the others asking for nothing, states
    # the board, though its whole parse does not show it
    ("The middle spot gets a hole. The dirt on the upper right isn't part of this, that can stay.", (D,)),
    ("Drill the center one. it's clean so go right ahead, and keep the other tools out of the way while you do it.",
     (D,)),
    ("bottom right has dirt on it and that needs to go. brush isnt there so maybe the broom.", (C,)),  # it asks
])
def test_pieces_that_state_the_board_name_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, DIRTY_WORLD).subgoals == subgoals



@pytest.mark.parametrize(("word", "subgoal"), [
    ("tidied", C), ("cleared", C), ("scrubbed", C), ("tightened", I), ("inserted", I), ("punched", D),
])
def test_the_forms_of_a_step_verb_are_its_keywords(word: str, subgoal: str) -> None:
    assert [m.value for m in LEXICON.find("subgoal", [word])] == [subgoal]


@pytest.mark.parametrize(("text", "label", "expected"), [
    # elliptic passives of goal describers: the participle names the step, the hole is where it is done
    ("I'd want the hole cleared out with the brush first", C, C),
    ("and the area tidied afterwards with the air hose", C, C),
])
def test_an_elliptic_passive_names_its_step(parser: Parser, text: str, label: str, expected: str) -> None:
    units = list(parser.parse_instructions([text])[0].units)
    assert consistent_label(text, label, units) == expected


def test_a_purpose_of_the_board_inside_its_clause_is_no_step(parser: Parser) -> None:
    text = "a hole at the bottom right so the part can be mounted."
    units = list(parser.parse_instructions([text])[0].units)
    assert distractor_reason(text, I, units) == "a later use of the board"


@pytest.mark.parametrize(("text", "before", "continues"), [
    # a word of state after a relative clause of state goes on with it: no clean is asked for
    ("and clean.", "A screw in the center hole, which is already drilled", True),
    ("and clean", "the upper right hole, that is drilled", True),
    ("and clean it", "A screw in the center hole, which is already drilled", False),  # an imperative
])
def test_a_state_continues_a_relative_clause_of_state(parser: Parser, text: str, before: str, continues: bool) -> None:
    units = list(parser.parse_instructions([before])[0].units)
    assert _continues_a_statement(text, before, I, units) is continues


@pytest.mark.parametrize(("text", "spots"), [
    # "the middle of the spot" is a place within a spot, not the center spot; "the middle of the board" is
    ("Drill it precisely in the middle of the spot", []),
    ("a hole drilled right in the middle of it", []),
    ("drill the middle of the board", ["center"]),
    ("drill the middle one", ["center"]),
])
def test_the_middle_of_a_spot_is_no_spot(text: str, spots: list) -> None:
    assert [m.value for m in LEXICON.find("spot", words(text))] == spots


@pytest.mark.parametrize(("text", "label", "step"), [
    # one step named with a word of order before a reason or purpose naming another: the clause's step is the first
    ("the cloth first so the screw seats flat.", I, C),
    ("a quick pass with the brush first so the screw seats properly", I, C),
    ("drill first so the screw has a hole", I, D),
    ("the cloth first, then the screw", I, I),  # no reason: the label stands
])
def test_the_step_before_its_reason_is_the_clauses(text: str, label: str, step: str) -> None:
    assert _step_before_its_reason(text, label) == step


@pytest.mark.parametrize(("parts", "step"), [
    # a unit whose other pieces state the board has the hole or waive the drill is its one named piece's step
    ([("put a screw in the hole on the bottom right", I), ("it's already drilled", OTHER),
      ("so no need to drill it again.", OTHER)], I),
    ([("upper right has hole already", OTHER), ("only put the screw", I), ("no need drill", OTHER)], I),
    ([("drill the center", D), ("and put a screw in later", OTHER)], D),  # the unit's own step
])
def test_pieces_that_waive_the_units_step_give_the_named_one(parts: list, step: str) -> None:
    assert _pieces_step(D, parts) == step


@pytest.mark.parametrize(("text", "reason"), [
    # the board's things taken together are the patient of an elliptic passive, not a past-tense agent
    ("and everything cleaned up after drilling", None),
    ("and everything swept off", None),
    ("The last robot drilled too deep", "chit-chat (past tense)"),  # an agent of another time
])
def test_everything_as_the_patient_of_a_step(parser: Parser, text: str, reason: str | None) -> None:
    units = list(parser.parse_instructions([text])[0].units)
    label = D if "drilled" in text else C
    assert distractor_reason(text, label, units) == reason


def test_a_step_judged_first_keeps_its_order_word() -> None:
    from exeplan.planning.disambiguation import split_clause

    # "first" before a judgement of the step is the step's adverb, no cut; before another step it ends the clause
    assert split_clause("a brush over it first would be ideal, and a precise hole after.") == [
        "a brush over it first would be ideal", "and a precise hole after."]
    assert split_clause("broom it first, then drill") == ["broom it first", "then drill"]


def test_a_tool_judged_first_and_a_step_noun_with_an_adjective_are_steps(planner) -> None:  # type: ignore[no-untyped-def]
    text = ("the center needs a hole eventually. it's dirty though, a brush over it first would be ideal, "
            "and a precise hole after.")
    assert planner.plan(text, DIRTY_WORLD).subgoals == (C, D)


@pytest.mark.parametrize(("text", "subgoals"), [
    # "tidy" said with the tools put away is the tools' tidiness, no clean after the screw (a tranIC kind)
    ("Install a screw in the center. Afterwards no tools lying on the board, it should look tidy.", (I,)),
    ("Install a screw in the center. And put the screwdriver back afterwards, I like a tidy bench.", (I,)),
    ("Install a screw in the center. Put the screwdriver back and sweep the chips off after.", (I, C)),  # debris
    ("Drill the center, and I'd like the area tidy again after.", (D, C)),  # no tools: the spot's tidiness
])
def test_tidy_with_the_tools_put_away_is_no_clean(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, DIRTY_WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "states"), [
    # "has" asks for a clean only as "has to be clean" / "have it clean"; a hole the spot has is no clean of it
    ("The upper right already has its hole and it's clean", True),
    ("it has a hole and is clean", True),
    ("it has to be clean", False),
    ("have it clean before the screw", False),
])
def test_a_spot_that_has_its_hole_and_is_clean_states_the_board(text: str, states: bool) -> None:
    from exeplan.planning.planner import _only_states_clean

    assert _only_states_clean(text, C) is states


@pytest.mark.parametrize(("text", "reason"), [
    # a screw to keep away from, or clear of, is a place: no install
    ("keep clear of the screw installed at bottom-right", "a spot described by its hole or screw"),
    ("put the screw in the center", None),
])
def test_a_screw_to_keep_clear_of_is_a_place(parser: Parser, text: str, reason: str | None) -> None:
    units = list(parser.parse_instructions([text])[0].units)
    assert distractor_reason(text, I, units) == reason


@pytest.mark.parametrize(("text", "reason"), [
    # a part mounted on the board later (a bracket, a cover) is its later use, no screw to install now
    ("for mounting the bracket.", "a part mounted on the board later, no screw"),
    ("since it's a mounting point for the cover.", "a part mounted on the board later, no screw"),
    ("then mount the screw in the hole", None),
    ("fix it in the hole", None),
])
def test_a_part_mounted_later_is_no_install(parser: Parser, text: str, reason: str | None) -> None:
    units = list(parser.parse_instructions([text])[0].units)
    assert distractor_reason(text, I, units) == reason
