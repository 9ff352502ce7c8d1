"""Kinds of phrasing from the blind set scratch11 (ramblers, supervisors, out-of-order writers, speech): a step
"in between" two others, the conjuncts of a "before that" step, "before" of a comparison ("the same way you did
before"), an adverb and its comma before a subordinate clause ("Finally, after drilling, ..."), the debris to
come ("there'll be chips") as no step, and "id" / "ill" / "eh" of fast typing and speech. Each kind: two texts
it must take, one it must not."""

from __future__ import annotations

import pytest
from planning_helpers import DIRTY_WORLD, C, D, I

from exeplan.planning.disambiguation import cue_of, order_cues, split_clause
from exeplan.planning.normaliser import planner_normaliser
from exeplan.planning.planner import _tool_mentions_of_named_steps
from exeplan.vocabulary import OTHER

WORLD = DIRTY_WORLD



@pytest.mark.parametrize(("text", "subgoals"), [
    # "in between": between the last two steps said before it, in the order they are done
    ("Install a screw in the upper-right after you drill the hole for it. In between wipe the chips away with "
     "the rag.", (D, C, I)),
    ("Drill a hole in the center and put a screw in, and wipe the chips in between.", (D, C, I)),
    ("Drill a hole in the center, then put a screw in. Wipe the spot in between the holes.", (D, I, C)),  # a place
])
def test_a_step_in_between_goes_between_the_last_two(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # the imperatives conjoined to a "before that" step go before with it
    ("Finally install a screw in the upper right, but before that drill a hole there and blow the chips off with "
     "the air hose.", (D, C, I)),
    ("Put a screw in the center. Before that, drill a hole and wipe it with the rag.", (D, C, I)),
    ("Install a screw, but before that drill a hole, then clean the spot.", (D, I, C)),  # "then": after the screw
])
def test_the_conjuncts_of_a_before_that_step_go_with_it(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # "before" after a past verb compares with earlier work ("the same way you did before"): no order cue
    ("Blow the center off with the air hose, then drill it. Afterwards clean it again the same way you did "
     "before.", (C, D, C)),
    ("Drill the center, then clean it with the brush you used before.", (D, C)),
    ("Drill the center, wipe it before.", (C, D)),  # "before" at the clause's end: beforehand
])
def test_before_of_a_comparison_is_no_order_cue(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "cue"), [
    ("Finally, after drilling", "after"),  # an adverb and its comma before a subordinate clause
    ("Lastly, after the screw is in", "after"),
    ("Finally clean it", None),
])
def test_an_adverb_and_its_comma_lead_a_subordinate_clause(text: str, cue: str | None) -> None:
    assert cue_of(text) == cue


def test_an_opening_finally_after_drilling_is_the_drill_said_before(planner) -> None:  # type: ignore[no-untyped-def]
    text = "Drill at the center spot. Finally, after drilling, brush the dust off the center."
    assert planner.plan(text, WORLD).subgoals == (D, C)


@pytest.mark.parametrize(("text", "subgoals"), [
    # the debris to come is a reason, no step of its own
    ("Get the bottom right one clean first, then put a hole in it with the drill and clean it again after, "
     "there'll be chips.", (C, D, C)),
    ("Drill the center, there will be some dust.", (D,)),
    ("Drill the center, there is dust so wipe it", (D, C)),  # asked for
])
def test_the_debris_to_come_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("drill the center. id say clean it after but, eh, later.", (D,)),  # "id" is "I'd", "eh" a filler
    ("drill the center. ill clean it myself later", (D,)),
    ("drill the center. clean it after, eh, with the rag", (D, C)),
])
def test_contractions_without_apostrophe_and_fillers(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_in_between_opens_or_ends_its_clause() -> None:
    assert "in-between" in order_cues("in between, clean it")
    assert "in-between" in order_cues("and wipe the chips in between")
    assert "in-between" not in order_cues("wipe the spot in between the holes")
    assert planner_normaliser()("the id of the spot") == "the id of the spot"


@pytest.mark.parametrize(("text", "subgoals"), [
    # a waiver without an object of its own waives the step just named (scratch12: ramblers who offer a step and
    # drop it in the same breath)
    ("drill the center, then put a screw in. could clean after but dont bother", (D, I)),
    ("center spot, first clean it, then drill. oh and clean after, well, skip that, not needed.", (C, D)),
    ("drill the center. maybe clean again after drilling but skip that, not needed", (D,)),  # a subordinate clause
    ("clean the center, then drill it. clean after, not needed", (C, D)),
    ("drill the center. the upper right is dirty but dont bother with it.", (D,)),  # it has an object: the spot
    ("drill the center and wipe it. dont bother with the bottom right", (D, C)),
])
def test_a_waiver_without_an_object_waives_the_step_just_named(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # "no" then another no, a "later" or a "not": a take-back; "later, not now" puts its step off; a restriction to
    # another step takes back the step named after it too
    ("drill the center, then screw it in. then clean i guess... no, no cleaning, just the two", (D, I)),
    ("drill the center. oh and clean up after too, no, later, forget the cleanup for now", (D,)),
    ("drill the center, then the screw. tidy up later, not now.", (D, I)),
    ("drill the center. then screw? no just the hole for now, screw later", (D,)),
    ("drill the center, no wait, just clean it", (C,)),  # the restricted step stays
])
def test_a_no_then_another_no_later_and_a_restriction(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a plain mention in a later sentence restates the step said in a sequence before it (rule 2b)
    ("Upper right needs a screw. So clean, then drill, then screw. clean it with the brush", (C, D, I)),
    ("so clean, then drill, then screw. clean drill screw, on upper right.", (C, D, I)),
    ("1. clean the center 2. drill a hole 3. clean it with the brush", (C, D, C)),  # the drill said apart
    ("Clean the center, then drill. Clean up the chips with the brush.", (C, D, C)),  # debris: the clean after
])
def test_a_plain_mention_restates_a_step_said_in_a_sequence(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_a_waiver_after_a_hypothetical_waives_the_hypothetical_step_only(planner) -> None:  # type: ignore[no-untyped-def]
    text = "bottom right, drill a hole, bottom right. i was gonna say clean it first but it looks clean so skip that"
    assert planner.plan(text, WORLD).subgoals == (D,)


@pytest.mark.parametrize(("text", "subgoals"), [
    # a tool verb's past and -ing forms name its step: a get-passive, a gerund (scratch12, goal describers)
    ("The center needs a hole, but it's dirty, so ideally the surface gets brushed clean first. After that a hole "
     "in the middle.", (C, D)),
    ("A hole in the middle of the board. It's dirty there, so brushing it before the drilling makes sense.", (C, D)),
    ("It gets dirty from the drilling. Drill the center.", (D,)),  # "gets" and a state: no step
])
def test_a_tool_verbs_forms_and_the_get_passive_name_the_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a list of tools and things without verbs: "then a hole", "rag first", "it'd be the sweeper first"
    ("So the brush first, and then a hole in the center with the driller.", (C, D)),
    ("Center needs a screw. So: rag first, then the driller, then the screw goes in.", (C, D, I)),
    ("Drill the center, then the screw is already there.", (D,)),  # a statement of the board
])
def test_a_verbless_list_of_tools_and_things_names_its_steps(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a step said to happen later with a subject of its own is the board's later use, no step now
    ("Drill the center, so a part can be fixed there later.", (D,)),
    ("Drill the center. The screw goes in later.", (D,)),
    ("Drill the center, then clean it later.", (D, C)),  # an imperative: later in the sequence
    # a purpose of the board or a part to come, in a modal passive, is its later use too
    ("Center: the drill. Want a hole there so the board can be mounted.", (D,)),
    ("Drill the center so that the bracket can be screwed on.", (D,)),
])
def test_a_later_use_of_the_board_is_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_a_cut_off_before_and_a_tool_of_another_step_orders_the_step_before_it(planner) -> None:  # type: ignore[no-untyped-def]
    text = "screw in the center. drill first i guess. the, the drill first. oh and its dirty, so clean before the drill"
    assert planner.plan(text, WORLD).subgoals == (C, D, I)


@pytest.mark.parametrize(("text", "subgoals"), [
    # a consequence ("otherwise ...", "that way ...") names no step (scratch13, goal describers)
    ("The center is dirty, so clean it first, then drill, otherwise the bit just grinds the dirt into the surface.",
     (C, D)),
    ("The center is pretty dirty, so a wipe with the cloth before drilling, that way the hole comes out clean and in "
     "the right place.", (C, D)),
    ("Drill the center, otherwise clean it.", (D, C)),  # an imperative after "otherwise" is still asked for
])
def test_a_consequence_names_no_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a spot that has (has, 's got) the step's effect is described, not asked for; one that lacks it or gets it is
    ("sweep the bottom right. bottom right, not the center, the center's got the hole. just sweep bottom right",
     (C,)),
    ("the center has a hole already, put a screw in it", (I,)),
    ("the center should have a hole", (D,)),  # a wish
])
def test_what_a_spot_has_is_described_not_asked_for(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_a_spot_left_alone_gives_no_step_its_spot(planner) -> None:  # type: ignore[no-untyped-def]
    text = ("drill bottom right. bottom right is dirty, sweep it first. upper right is dirty too but leave it. sweep, "
            "then drill")
    plan = planner.plan(text, WORLD)
    assert plan.subgoals == (C, D)
    assert {v for _, kind, v in plan.mentioned_mes if kind == "loc"} == {"bottom-right"}


@pytest.mark.parametrize(("text", "parts"), [
    # no cut inside a spot's name, nor before "first" and a reason
    ("Use the rag on the upper right first since its dirty, then drill there.",
     ["Use the rag on the upper right first since its dirty", "then drill there."]),
    ("Install a screw, first drill a hole", ["Install a screw", "first drill a hole"]),
])
def test_no_cut_inside_a_spot_name_or_before_first_and_a_reason(text: str, parts: list) -> None:
    assert split_clause(text) == parts


def test_in_between_anywhere_but_before_a_thing() -> None:
    assert "in-between" in order_cues("Maybe a brush in between to clear the chips.")
    assert "in-between" not in order_cues("wipe in between both spots")


@pytest.mark.parametrize(("text", "subgoals"), [
    # a take-back of a subordinate clause takes its main clause back too; a waiver without an object reaches no
    # step of the sentence before it; "before" + an imperative is beforehand; "upright" where a spot goes
    ("drill upper right. then drill. clean up after drilling? no leave that for later, just the drilling", (D,)),
    ("screw in the bottom right hole. before, put away tools that not needed", (I,)),
    ("pls drill the upright corner but before give it a clean with brsh, it is dirty like a pig", (C, D)),
    ("drilling the uperight pls", (D,)),
    ("keep the drill upright and drill the center", (D,)),
])
def test_subordinate_take_backs_beforehand_and_merged_spot_names(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch14 (ramblers): a step asked as a question and then waived, "no" before a step's -ing form, the debris
    # left where it is
    ("install a screw at the center. drill a hole first, then install the screw. then clean up? eh, skip that.",
     (D, I)),
    ("drill the center, then put the screw in, then clean, no, cleaning can wait, just drill and screw.", (D, I)),
    ("Drill the center. drill a hole in the middle spot, and I was gonna say clean up after but never mind, leave "
     "the chips for now", (D,)),
    ("drill the center and leave the brush on the rack, clean the chips after", (D, C)),  # a tool left: no waiver
    ("clean the spot, no drilling needed", (C,)),
])
def test_a_question_waived_no_before_an_ing_form_and_debris_left(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def _tools(plan) -> set[str]:  # type: ignore[no-untyped-def]
    return {v for _, kind, v in plan.mentioned_mes if kind == "tool"}


@pytest.mark.parametrize(("text", "tool"), [
    # a tool said missing again, the conjunct of a missing tool, a tool named only in a hypothetical: not the tool
    ("clean bottom right with the cloth, oh no cloth there. use the rag then.", "rag"),
    ("The bottom right spot being clean is the whole point. No broom or brush on the rack today, so the sweeper is "
     "the obvious choice.", "sweeper"),
    ("upper right needs cleaning. I was going to say brush but. air hose it.", "air hose"),
    ("clean it first, wanted to say air hose but there's none so use the brush.", "brush"),
    ("clean the center with the brush, no, the broom", "broom"),  # a repair names the tool meant
])
def test_a_missing_or_supposed_tool_is_not_the_steps_tool(planner, text: str, tool: str) -> None:  # type: ignore[no-untyped-def]
    assert _tools(planner.plan(text, WORLD)) == {tool}


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch15: "nothing needs cleaning", debris a spot is full of, "wouldnt hurt", a tool over it afterwards,
    # "hit it with" a tool, "get it clean"
    ("Put a screw in the center. Nothing needs cleaning there, just the screwdriver, slowly.", (I,)),
    ("Drill the center, something needs cleaning there too", (D, C)),
    ("drill at bottom right, but first do cleaning there, is full of dust", (C, D)),
    ("The center looks fine already to me but a quick once-over with the rag wouldnt hurt.", (C,)),
    ("A hole in the center of the board, thats the goal. The drill, and afterwards the air hose over it so the "
     "center is free of chips.", (D, C)),
    ("ctr dirty, hit it w the brush", (C,)),
    ("Drill the center. The air hose should get it clean after.", (D, C)),
])
def test_nothing_needs_full_of_dust_and_light_verbs_with_a_tool(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": False, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch16: a plain restatement of a drill in a later sentence is the drill said before (rule 2b), and a
    # sentence that names a step only as an anchor ("after drilling") is no step of its own
    ("After you drill the bottom right hole, sweep the dust away. Drill slowly.", (D, C)),
    ("Drill the center, then put the screw in. Drill it slowly.", (D, I)),
    ("drill it, then clean up after. drill then clean", (D, C)),  # a summary stays one of each
    ("Drill a hole bottom right, and then clean up the chips with the air hose. With the air hose, after drilling.",
     (D, C)),
])
def test_a_plain_restatement_and_an_anchor_sentence(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_same_as_another_spots_one_compares_it_is_not_the_place(planner) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {"center": {"dirty": False, "hole": True, "screw": True},
                                "upper-right": {"dirty": False, "hole": False, "screw": False},
                                "bottom-right": {"dirty": False, "hole": True, "screw": False}}}
    plan = planner.plan("Same as the center one, put a screw into the hole at bottom right. Firmly please.", world)
    assert ("InstallScrew", "loc", "bottom-right") in plan.mentioned_mes
    plan = planner.plan("Same as the bottom right this morning: clean it", world)  # a heading names the place
    assert ("CleanSpot", "loc", "bottom-right") in plan.mentioned_mes


def test_what_im_after_is_a_wished_state(planner) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": True, "hole": True, "screw": False}}}
    text = "what I'm after is the center spot looking spotless around its hole, since that's where the part seats."
    assert planner.plan(text, world).subgoals == (C,)
    assert planner.plan("what I'm after is a hole in the center", world).subgoals != (C,)


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch18: a spot that has dirt on it is described (the clean after the screw is no step); a tool as an
    # adjective is still content ("so sweeper first"); "take off with" a tool; a heading, then "clean with"
    ("botom right have dirt on it. first clean with the rag and then screw inside of the hole", (C, I)),
    ("the center has dust on it, wipe it", (C,)),
    ("upper right has dirt, take off with brush and then drill the hole", (C, D)),
    ("center hole. The spot is dirty so sweeper first, then the driller, precisely.", (C, D)),
    ("bottom right: clean with rag, drill a hole, then put the screw.", (C, D, I)),
])
def test_a_spot_that_has_dirt_and_tools_standing_for_steps(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a remark on what debris does names no clean; a hole that is "the whole point" is asked for
    ("The center should end up with a clean hole in it. It's dirty, so clean it first, then drill - debris would "
     "throw the bit off.", (C, D)),
    ("Drill the center. The dust should be gone after.", (D, C)),  # asked for
    ("A hole in the center, nice and precise, thats the whole point of this board.", (D,)),
])
def test_a_remark_on_debris_and_the_whole_point(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch19: "no, dont" takes back; "actually do the cleaning later" puts its own step off too; a tool that
    # "would be nice"; "a hole first with the driller"
    ("screw at the center. theres no hole so first drill it, then screw. and clean it after too, or no, dont clean, "
     "just drill and screw", (D, I)),
    ("ok drill a hole at the center. then clean up after with the brush. actually do the cleaning later, just drill "
     "for now", (D,)),
    ("The end result I'm after is a screw in the center hole. The spot is a bit dirty, a brush beforehand would be "
     "nice.", (C, I)),
    ("Center should have a screw, but theres no hole yet, so a hole first with the driller and then the screw goes "
     "in.", (D, I)),
])
def test_take_backs_a_nice_tool_and_a_hole_first_with_a_tool(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_a_tool_one_does_not_bother_looking_for_is_refused(planner) -> None:  # type: ignore[no-untyped-def]
    text = "Upper right needs cleaning. dont bother looking for the rag, just use the cloth and do it precisely"
    assert _tools(planner.plan(text, WORLD)) == {"cloth"}


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch20 (texting, speech): drl, b4, "spots clean", "blast" with a tool, "in stall", "up her right", "brume"
    ("drl btm rt", (D,)),
    ("UR needs clean b4 drill. air hose then drl. slow", (C, D)),
    ("drill top rt. spots clean so just go", (D,)),
    ("blast BR w air hose", (C,)),
    ("in stall a screw in the middle one the sent her the hole is already drilled", (I,)),
])
def test_texting_and_speech_shorthand(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": False, "hole": True, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


def test_up_her_right_and_brume(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner_normaliser()("drill up her right then clean it with the brume") == (
        "drill upper right then clean it with the broom")
    plan = planner.plan("drill up her right then clean it with the brume", WORLD)
    assert ("CleanSpot", "tool", "broom") in plan.mentioned_mes
    assert planner_normaliser()("pick up her brush") == "pick up her brush"


@pytest.mark.parametrize(("text", "parts"), [
    # a subordinate clause of a state, then the main clause's step verb without a comma: cut between them
    ("and once the hole is in clean around it with the air hose", ["and once the hole is in", "clean around it with "
                                                                   "the air hose"]),
    ("once the hole is drilled put a screw in", ["once the hole is drilled", "put a screw in"]),
    ("when it is clean enough drill", ["when it is clean enough drill"]),  # no step verb right after the state
])
def test_a_state_clause_then_its_main_verb_is_cut(text: str, parts: list) -> None:
    assert split_clause(text) == parts


@pytest.mark.parametrize(("text", "hole", "subgoals"), [
    # scratch21: "before though" at the end is beforehand; a purpose that states the end ("so the finished spot has a
    # screw and no dust") names no step; debris "in the way of a screw later" names no screw; a tool needed first;
    # a step "after" a named one keeps its place when a step of its own kind was said between
    ("Install a screw at the center. Don't bother drilling, the hole's there. Wipe it off with the rag before though.",
     True, (C, I)),
    ("The centre already has its hole, it's just dirty. Ideally it gets brushed clean and then the screw goes in, so "
     "the finished spot has a screw and no dust.", True, (C, I)),
    ("The center should end up spotless. There's debris around that hole and it'll just get in the way of a screw "
     "later. The air hose would be ideal here.", True, (C,)),
    ("Center spot: the final look is a screw set into it. Since there isn't a hole yet, the driller is needed first, "
     "then the screwdriver to set the screw.", False, (D, I)),
    ("drill the center hole after cleaning it, its dirty. then finally clean again after the drilling", False,
     (C, D, C)),
])
def test_beforehand_though_an_end_state_and_a_tool_needed_first(planner, text: str, hole: bool,  # type: ignore[no-untyped-def]
                                                                 subgoals: tuple) -> None:
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": True, "hole": hole, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "hole", "subgoals"), [
    # scratch22: "a clean (surface) first" names the clean; "so" before a determiner cuts even after "it"
    ("The center is dirty, so a clean surface first, then a hole.", False, (C, D)),
    ("centre hole is a bit dirty around it so a clean first, then the screw in.", True, (C, I)),
    ("so first a clean surface, after that a precise hole there", False, (C, D)),
    ("drill a clean hole in the center", False, (D,)),  # a clean hole is a neat one
])
def test_a_clean_as_a_noun_with_its_cue(planner, text: str, hole: bool, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "center": {"dirty": True, "hole": hole, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("texts", "labels", "expected"), [
    # a clause that only names a tool is no second step of a step named by its keyword, unless it is the first item
    # of a list ("brush -> drill -> clean chips after": its place in the sequence is its own)
    (["brush", "then drill", "then clean chips after"], [C, D, C], [C, D, C]),
    (["drill the center", "then clean it", "use the brush"], [D, C, C], [D, C, OTHER]),
])
def test_a_tool_first_in_a_list_keeps_its_step(texts: list, labels: list, expected: list) -> None:
    assert _tool_mentions_of_named_steps(texts, labels, [False] * len(texts)) == expected


@pytest.mark.parametrize("text", [
    # a clause that states a tool and goes on with "so" or "then" is cut: the tools after it stand for their steps
    "The spot is dirty at the moment and the cloth seems to be missing, so the brush first and then the driller.",
    "the rag is gone so the brush first, then the driller",
])
def test_a_tool_stated_then_the_tools_of_the_steps(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == (C, D)


@pytest.mark.parametrize(("text", "subgoals"), [
    # a piece that only says a step is done again repeats the main step said before it, not its anchor's
    ("Clean the center before drilling and again after.", (C, D, C)),
    ("It's dirty, so the air hose on the center before the drill and again after.", (C, D, C)),
    ("Clean the center before drilling.", (C, D)),
])
def test_again_after_repeats_the_main_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, DIRTY_WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "main"), [
    # a leading "before you ..." clause the writer gave no comma, which the parser made the root: the main clause
    # starts at the first verb of another step below it (from its subtree's first word)
    ("Before you drill the center clean it off with the rag", "the center clean it off with the rag"),
    ("Before you can drill the hole you need to clean it", "you need to clean it"),
    ("before you drill the hole make sure its clean", None),  # a check, no step verb
])
def test_an_unmarked_main_clause_after_a_leading_before(text: str, main: str | None) -> None:
    from exeplan.annotation.parsing import Parser
    from exeplan.planning.planner import _unmarked_main_clause

    unit = Parser(progress=False).parse_instructions([text])[0].units[0]
    at = _unmarked_main_clause(unit)
    assert (unit.text[at:] if at is not None else None) == main


def test_a_leading_before_clause_without_a_comma_orders_its_main_clause_first(planner) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan("Before you drill the center clean it off with the rag, then drill slowly.",
                        DIRTY_WORLD).subgoals == (C, D)
