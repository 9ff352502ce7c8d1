"""Kinds of phrasing from the blind sets scratch23 and scratch24 (ramblers and out-of-order writers): a step done
"after" a named one keeps that place (its fragment ends where its own step begins, and it takes the named step's
rank), and so does one done right before its main clause ("drill one first, after you have blown the dirt off");
an alternative of a negated step ("no need to drill or clean"); "but not now"; a waiver that names the step by its
place ("never mind the second clean") or points back ("don't bother with that"); a fragment cut off a step that
only anchors it ("then clean again | after drilling"); a stage of the job named by its step ("Last step is the
screw"). Each kind: texts it must take, and one it must not."""

from __future__ import annotations

import pytest
from planning_helpers import DIRTY_WORLD, C, D, I, keyword_planner

from exeplan.planning.disambiguation import (
    _fragment_end,
    is_negated,
    negated_by_parse,
    skeleton_from_labels,
    step_after_an_anchor,
)
from exeplan.planning.planner import distractor_reason

WORLD = DIRTY_WORLD



@pytest.mark.parametrize(("clauses", "sentences", "subgoals"), [
    # "after drilling" without a comma ends where the clause's own step begins: the clean is after the drill
    ([("drill the center", D), ("put a screw in", I), ("and after drilling wipe it", C)], [0, 0, 0], (D, C, I)),
    ([("screw in at bottom right.", I), ("but first drill", D), ("and after drilling clean the chips off", C)],
     [0, 1, 1], (D, C, I)),
    # a step done after a named one takes its rank: "finally" moves both
    ([("Finally drill the center spot.", D), ("Before that you gotta clean it.", C),
      ("after drilling sweep with the sweeper.", C)], [0, 1, 2], (C, D, C)),
    ([("drill the center", D), ("put a screw in", I), ("and after that wipe it", C)], [0, 0, 0], (D, I, C)),
    # an "after" clause after its main clause goes where a cue puts the main clause: both first
    ([("screw in the center.", I), ("so drill one first", D), ("after you have blown the dirt off with the air hose.",
                                                                C)], [0, 1, 1], (C, D, I)),
    ([("put a screw in.", I), ("drill first", D), ("after you wipe it", C)], [0, 1, 1], (C, D, I)),
    ([("bottom right - first sweep it with the broom", C), ("when its clean drill it.", D)], [0, 0], (C, D)),
    ([("Install a screw in the upper-right", I), ("after you drill the hole for it.", D),
      ("In between wipe the chips away with the rag.", C)], [0, 0, 1], (D, C, I)),  # no cue moves the screw
    # a "before that" step goes before the step said before it, even when an "after drilling" step said later was
    # put right after that one
    ([("Drill bottom right.", D), ("But first sweep the dirt off it with the broom.", C),
      ("After drilling clean it again.", C)], [0, 1, 2], (C, D, C)),
    ([("Drill at bottom right.", D), ("Before that though clean it with the air hose since its dirty,", C),
      ("and after drilling clean it again.", C)], [0, 1, 1], (C, D, C)),
    # a clause that opens with "then" is a main clause after the one before it, whatever "once" or "after" it holds;
    # without the "then" the "after" clause's step is done before its main clause
    ([("brush it off", C), ("then once its clean screw a screw in that hole.", I)], [0, 0], (C, I)),
    ([("drill the center", D), ("and then after it's drilled wipe it", C)], [0, 0], (D, C)),
    ([("put a screw in", I), ("after you wipe it", C)], [0, 0], (C, I)),
    # so is one that opens with the completion of the step before it
    ([("Drill a hole in the center", D), ("and when your done clean the chips off it with the air hose.", C)], [0, 0],
     (D, C)),
    ([("drill the center", D), ("once you're finished wipe it", C)], [0, 0], (D, C)),
])
def test_a_step_after_a_named_one_keeps_that_place(clauses: list, sentences: list, subgoals: tuple) -> None:
    skeleton = skeleton_from_labels([t for t, _ in clauses], [lab for _, lab in clauses], sentences)
    assert skeleton.subgoals == subgoals


def test_a_fragment_ends_at_the_clauses_own_step() -> None:
    assert _fragment_end("after drilling clean the chips off", C) == "after drilling"
    assert _fragment_end("after drilling wipe it", C) == "after drilling"
    assert _fragment_end("after drilling a hole", I) == "after drilling a hole"  # the hole is the drill's


@pytest.mark.parametrize(("text", "label", "negated"), [
    ("No need to drill or clean.", C, True),
    ("dont drill or wipe it", C, True),
    ("no need to drill, just clean", C, False),
    ("drill or clean it", C, False),
    # the negated alternative may be the step's tool, and an article may follow "or"
    ("dont bother with the brush or cleaning.", C, True),
    ("no need for the air hose or a wipe", C, True),
    ("use the brush or clean it with the rag", C, False),
    # a negation that ends within the four words before the keyword, however far back it starts
    ("no need to touch the screws at the other spots.", I, True),
    ("don't drill, clean it", C, False),  # the negation is the drill's
])
def test_the_alternative_of_a_negated_step_is_negated(text: str, label: str, negated: bool) -> None:
    assert is_negated(text, label) is negated


@pytest.mark.parametrize(("text", "label", "negated"), [
    # a step waived by name later in its clause is taken back where it was first said
    ("and clean up aft- forget cleaning, later.", C, True),
    ("clean it up after, actually skip the cleaning", C, True),
    ("clean the center, no need to clean the upper right", C, False),  # another spot's
    ("Bottom right needs cleaning first and drilling since there is no hole", D, False),  # the board, no waiver
    ("Hole at center already exists - do not drill.", D, False),  # the hole states the board (no step word)
    ("dont forget cleaning", C, False),  # a reminder
])
def test_a_step_waived_later_in_its_clause_is_negated(text: str, label: str, negated: bool) -> None:
    assert is_negated(text, label) is negated


@pytest.mark.parametrize(("text", "negated"), [
    # where the clause's step word only states the board ("it's clean already"), the step it could ask for is its
    # tool's: negated with the tool; not when a pro-verb asks for the step
    ("before, it's clean already, and don't bother with the brush after (there isn't one anyway).", True),
    ("the spot looks clean, skip the rag", True),
    ("It looks clean already but do it anyway, no need for the air hose", False),
    ("it's clean already, so just the brush over it", False),
])
def test_a_negated_tool_waives_a_step_whose_word_states_the_board(text: str, negated: bool) -> None:
    assert is_negated(text, C) is negated


@pytest.mark.parametrize(("text", "negated"), [
    # no debris left after the work is a wish for the clean; no debris now states the board
    ("and no leftover debris after.", False),
    ("and no chips left behind", False),
    ("No cleaning this time", True),
])
def test_no_debris_after_the_work_is_no_negation(parser, text: str, negated: bool) -> None:  # type: ignore[no-untyped-def]
    units = list(parser.parse_instructions([text])[0].units)
    assert negated_by_parse(list(units[0].tokens), C) is negated


@pytest.mark.parametrize(("text", "negated"), [
    # a keyword hung from a negated verb that has a subject of its own takes none of its negation
    ("upper right: one hole, slowly, i don't want the edge chipping", False),
    ("a hole is not wanted", True),
])
def test_a_second_subject_takes_no_negation(parser, text: str, negated: bool) -> None:  # type: ignore[no-untyped-def]
    units = list(parser.parse_instructions([text])[0].units)
    assert negated_by_parse(list(units[0].tokens), D) is negated


@pytest.mark.parametrize(("text", "negated"), [
    # a hole the board lacks at the moment (the piece the planner cuts before "so ..."): a statement, no waiver
    ("No hole there at the moment", False),
    ("no screw in it right now", False),
    ("No hole there", True),  # without a word of the present state, "no hole" waives the drill
])
def test_a_lack_at_the_moment_waives_no_step(parser, text: str, negated: bool) -> None:  # type: ignore[no-untyped-def]
    units = list(parser.parse_instructions([text])[0].units)
    assert negated_by_parse(list(units[0].tokens), I if "screw" in text else D) is negated


@pytest.mark.parametrize(("text", "negated"), [
    # a noun past a comma or "so" does not take the negation of the noun the parser hung it from
    ("No hole there yet, so a drill first.", False),
    ("no need for a hole, the drill stays on the rack", False),
    ("No drilling is needed", True),
    ("do not drill a hole", True),
    ("no drilling or cleaning needed", True),
])
def test_a_negation_does_not_cross_a_clause_break(text: str, negated: bool) -> None:
    from exeplan.annotation.parsing import Parser

    units = Parser(progress=False).parse_instructions([text])[0].units
    assert all(negated_by_parse(u.tokens, D) is negated for u in units)


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Install a screw into the center hole. No need to drill or clean.", (I,)),
    ("clean the center. there's a hole there, you could put a screw in but not now, later. just clean it for now.",
     (C,)),
    # a waiver that names the step by its place waives the later one, not the first
    ("center spot's dirty so clean that first. then drill the center. then clean again after... eh, nevermind "
     "the second clean.", (C, D)),
    ("drill upper right... its dirty so clean it before, with the brush, then drill, and clean again after? no, skip "
     "the second clean", (C, D)),
    # a waiver whose object points back is one without an object of its own
    ("clean it first. then drill it. then clean again after drilling, actually don't bother with that.", (C, D)),
    ("drill it, and wipe after, don't bother with it", (D,)),
    ("clean it, drill it, dont bother with the center", (C, D)),  # an object of its own: another spot
    ("clean that up first and then drill the whole there hang on honey not now mommy's busy", (C, D)),  # not to us
])
def test_waivers_deferrals_and_negated_alternatives(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    ("Last step is the screw at upper right. Before that it needs a hole drilled. Oh but first get the dirt off "
     "with the rag.", (C, D, I)),
    ("the first step is the hardest. drill the center", (D,)),
])
def test_a_stage_of_the_job_named_by_its_step(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "spots"), [
    # scratch25: a repeat at another spot said as "the same way", "needs it too", "do the center too"
    ("wipe the bottom right with the rag, then the upper right the same way", ("bottom-right", "upper-right")),
    ("Clean off the center spot with a cloth, wipe it good. once thats done the upper right one needs it too.",
     ("center", "upper-right")),
    ("clean the bottom right, then do the center too", ("bottom-right", "center")),
    # a comparison with work done at another spot is no repeat, and that spot is not the step's place
    ("screw into the upper right hole, same way you did at bottom right last time", ("upper-right",)),
    ("put a screw in the upper right hole, same as bottom right has", ("upper-right",)),
])
def test_a_repeat_at_another_spot_and_a_comparison(planner, text: str, spots: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "upper-right": {"dirty": True, "hole": True, "screw": False},
                                "bottom-right": {"dirty": True, "hole": True, "screw": True}}}
    plan = planner.plan(text, world)
    assert tuple(s.mes.loc for s in plan.steps) == spots, plan.notice


def test_parts_cut_out_of_the_one_parse_need_no_second_parse() -> None:
    from dataclasses import replace

    from exeplan.annotation.parsing import Parser

    text = "Prior to fixing a screw, cut a round hole."  # one unit of the parser, cut in two
    plans, calls = {}, {}
    for mode in ("again", "span"):
        parser = Parser(progress=False)
        planner = replace(keyword_planner(), parser=parser, parts_parsed=mode)
        seen: list[int] = []
        parse = parser.parse_instructions
        parser.parse_instructions = lambda texts, ids=None, _p=parse, _s=seen: _s.append(len(texts)) or _p(texts, ids)
        plans[mode] = planner.plan(text, WORLD).subgoals
        calls[mode] = len(seen)
    assert plans["again"] == plans["span"] == (D, I)
    assert calls == {"again": 2, "span": 1}  # the parts parsed again, or cut out of the one parse


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch25 and scratch26: "after" before an imperative is "afterwards" (non-native)
    ("centre spot make hole, after give the dust a blow with air hose", (D, C)),
    ("no hole yet on upper rihgt so first drill, after put screw and fix it firmly", (D, I)),  # not "no ... drill"
    ("Fix a screw after drilling a hole.", (D, I)),  # a gerund: a subordinate clause
    # a bare ">" between words is an arrow of a list
    ("ur: drill > clean chips off > screw in", (D, C, I)),
    ("clean ur first (broom) > drill > sweep chips after", (C, D, C)),
    # "before" and a reason at the clause's end: beforehand
    ("upper right drill but clean it before cause its dirty", (C, D)),
    ("clean it before you drill", (C, D)),
    # a tool's verb in a later sentence restates the step said with it ("so brush it")
    ("br dirty, brush first then drill. no air hose tonite so brush it", (C, D)),
    ("brush it first, then drill. then brush it again", (C, D, C)),  # "again": another one
])
def test_afterwards_arrows_beforehand_and_a_tool_verb_restated(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "spots"), [
    # a repeat that names two spots is one repeat at each; one said from the spot before ("the one below it")
    ("Give the center spot a once over with the cloth, then do the same on the upper right and bottom right ones",
     ("center", "upper-right", "bottom-right")),
    ("clean upper right with the sweeper. when your finished there do the one below it too.",
     ("upper-right", "bottom-right")),
    ("clean bottom right with the sweeper. then do the same to the one above it", ("bottom-right", "upper-right")),
    ("clean the center with the sweeper. then do the one below it too", ("center",)),  # below the center: unknown
])
def test_a_repeat_at_two_spots_and_at_a_spot_said_from_another(planner, text: str, spots: tuple) -> None:  # type: ignore[no-untyped-def]
    assert tuple(s.mes.loc for s in planner.plan(text, WORLD).steps) == spots


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch27 and scratch28: a tool's verb names its step, for a negation and beside a keyword said later
    ("The center is dirty around the screw. Brush it off carefully and dont knock that screw.", (C,)),
    ("dont brush it, just drill", (D,)),
    ("1. Brush off the center spot. 2. Drill a hole at center with driller. 3. Brush away the chips after.",
     (C, D, C)),
    # a tool with its cue is a step in a sequence, not only the tool of another mention
    ("The hole belongs in the upper right corner. Because there's grime on it, a rag over it beforehand, and the "
     "shavings cleaned up after.", (C, D, C)),
    ("Hole at bottom-right. It's dirty though, so sweeper beforehand.", (C, D)),
    ("Center: driller, then screwdriver.", (D, I)),
    # a list's numbers inside a sentence, and "scrue" as it sounds
    ("install scrue at center. so: 1 clean with brush 2 drill hole 3 put screw with screwdriver", (C, D, I)),
    ("drill 2 holes", (D,)),  # a count, no list
])
def test_tool_verbs_tools_with_cues_and_inline_lists(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # a list of steps as nouns ("a clean up first, the drill", "a clean, a hole, and then the screw")
    ("Upper right needs a screw eventually, but it's dirty and there is no hole. So a clean up first, the drill, then "
     "the screw.", (C, D, I)),
    ("so it would need a clean, a hole, and then the screw.", (C, D, I)),
    ("the screw goes in the hole.", (I,)),  # the hole of a screw is no list item
    # "sent her" before a word of a spot's is the center
    ("sent her spot is dirty so clean it first", (C,)),
])
def test_steps_listed_as_nouns_and_sent_her(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch30 (a goal describer's three tranIC false positives): a later use "later on"; a "before that" step
    # goes where a later "first" puts the step it precedes; a summary of the goal restates the steps asked for
    ("The goal is a clean center so it's ready for a screw later on, the air hose would blow it out nicely.", (C,)),
    ("Upper right should end up with a screw in it. There's no hole there yet so drilling comes first, and it's "
     "dirty too, so a clean up before that.", (C, D, I)),
    ("Finally the screw goes in the center, but before that clean it with the rag and drill a hole.", (C, D, I)),
    ("The bottom right is dirty, so a wipe with the rag first, and then the screw. Final state: screw "
     "seated, spot clean.", (C, I)),
    ("Drill the center. Final state: hole drilled, spot clean.", (D, C)),  # the clean is asked only there
])
def test_a_goal_describers_later_use_before_that_and_summary(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch29 and scratch30: "before," cut off the clause before it asks for no clean ("it's clean" states it)
    ("Drill a hole at bottom right. no need to clean before, it's clean.", (D,)),
    ("Drill a hole at bottom right. before, wipe it.", (C, D)),
    # an imperative of the step before the subject of a relative clause is no past-tense chit-chat
    ("drill bottom right, slowly. after that clean up the mess it made", (D, C)),
    ("I drilled it yesterday", ()),
])
def test_a_cut_off_before_and_the_mess_it_made(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch31's tranIC false positive: "ignore the dirt" waives the clean
    ("Screw a screw into the hole at upper right. No need to drill, the hole is already there. Ignore the dirt at the "
     "bottom right.", (I,)),
    ("ignore the screw and clean the center", (C,)),
])
def test_ignoring_the_dirt_is_no_clean(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    world = {**WORLD, "spots": {**WORLD["spots"], "upper-right": {"dirty": False, "hole": True, "screw": False}}}
    assert planner.plan(text, world).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch31 and scratch32: a gerund alone is a list's item; the "first" of a bare conjunct is its pair's too;
    # "after" before a purpose or a reason is afterwards
    ("It's dirty and undrilled at the moment, so the whole sequence: cleaning, drilling, then screwing in.", (C, D, I)),
    ("It's dirty and has no hole yet, so cleaning and drilling have to happen first.", (C, D)),
    ("The upper right is where the hole goes. Drilling, then a brush over it after so it's tidy.", (D, C)),
    ("drilling is done", ()),
])
def test_gerunds_listed_a_shared_first_and_after_so(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch33: a take-back reaches a step said by its tool's verb; the tool's name is no step word
    ("upper right, drill a hole at the upper right. you could brush it after, actually nah skip that, just the hole",
     (D,)),
    ("clean upper right with the air hose oh wait there's no air hose use the broom", (C,)),
])
def test_a_take_back_of_a_step_said_by_its_tools_verb(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


@pytest.mark.parametrize(("text", "subgoals", "spot"), [
    # scratch34: spots said with the words turned or as speech hears them; a non-native "after that you drill"
    ("sweep the right down spot with broom", (C,), "bottom-right"),
    ("the up or right spot is dirty clean it with the brush please", (C,), "upper-right"),
    ("clean the down right spot with the brush, after that you drill, not too fast", (C, D), "bottom-right"),
])
def test_spots_turned_or_misheard_and_you_drill(planner, text: str, subgoals: tuple, spot: str) -> None:  # type: ignore[no-untyped-def]
    plan = planner.plan(text, WORLD)
    assert plan.subgoals == subgoals and plan.steps[0].mes.loc == spot


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch35: "don't bother, later" waives back; the spot's surface that has dirt states it
    ("Clean the center first with the rag, then drill, then the screw goes in. You could clean again after drilling "
     "too but don't bother, later.", (C, D, I)),
    ("Center hole wanted. The surface has dirt on it which will throw the bit off, so the air hose beforehand.",
     (C, D)),
    ("Center hole wanted. The surface has dirt on it, clean it off first.", (C, D)),  # a step beside it
])
def test_dont_bother_later_and_a_surface_that_has_dirt(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_before_the_screw_anchors_a_step() -> None:
    # scratch37's tranIC false positive: "before the screw" anchors the drill to the screw said before, as "before the
    # driller" does (the resolver then merges the two screws: drill, wipe, screw)
    skeleton = skeleton_from_labels(["Screw at top right.", "before the screw drill a hole",
                                     "after drilling wipe the shavings away with the rag."], [I, D, C], [0, 1, 1])
    assert skeleton.subgoals[-3:] == (D, C, I)
    plain = skeleton_from_labels(["Screw at top right.", "drill a hole", "then wipe the shavings away."], [I, D, C],
                                 [0, 1, 1])
    assert plain.subgoals == (I, D, C)  # no anchor: text order


@pytest.mark.parametrize(("text", "subgoals"), [
    # scratch37: a goal describer's tool choices ("a rag would be my pick", "A cloth pass over the center")
    ("upper right is dirty, a rag would be my pick", (C,)),
    ("A cloth pass over the center, just so it's really clean", (C,)),
    ("the rag is my favourite", ()),
])
def test_a_tool_as_my_pick_and_a_tool_pass(planner, text: str, subgoals: tuple) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text, WORLD).subgoals == subgoals


def test_a_clause_left_without_words_plans() -> None:
    # scratch39: "after drilling brush it again." once left an event that was only "." (the resolver's check of a
    # tool's verb then raised on a clause without words)
    from exeplan.planning.planner import _says_no_order, _tool_as_verb

    assert not _tool_as_verb(".") and not _says_no_order(".")
    assert _tool_as_verb("so brush it")


@pytest.mark.parametrize(("text", "label", "step"), [
    # a clause that opens with a temporal fragment of one step and goes on with another's imperative names the other
    ("and after cleaning drill the hole.", C, D),
    ("after drilling a hole put the screw in", D, I),
    ("before drilling the hole for the upper right screw", D, D),  # "the ... screw": a noun, no imperative
    ("once it's drilled brush the chips off it again.", D, C),  # "once it's" + participle: an anchor too
    ("clean after drilling", C, C),  # the fragment does not open the clause
])
def test_the_step_after_an_anchor_is_the_clauses(text: str, label: str, step: str) -> None:
    assert step_after_an_anchor(text, label) == step


def test_an_anchor_with_the_detectors_label_does_not_hide_its_step(planner) -> None:  # type: ignore[no-untyped-def]
    text = "Put a screw in the center. But first clean it, and after cleaning drill the hole."
    assert planner.plan(text, WORLD).subgoals == (C, D, I)


@pytest.mark.parametrize(("text", "negated"), [
    # "no hole yet" does not negate what follows from it: the drill after "so" is asked for
    ("there's no hole there yet so the drill comes first", False),
    ("there is no hole yet so the drill first", False),
    ("no need to drill out a small hole", True),  # the object of the negated verb
])
def test_a_negation_stops_at_what_follows_from_it(text: str, negated: bool) -> None:
    assert is_negated(text, D) is negated


@pytest.mark.parametrize(("text", "reason"), [
    # a lack so far, then its step by a pattern: the clause asks for the step
    ("no hole yet so the driller comes first", None),
    ("no hole there yet so the drill has to go first", None),
    ("no hole there yet", "a statement of what the board lacks so far"),
])
def test_a_lack_then_what_follows_from_it(parser, text: str, reason: str | None) -> None:  # type: ignore[no-untyped-def]
    units = list(parser.parse_instructions([text])[0].units)
    assert distractor_reason(text, D, units) == reason


@pytest.mark.parametrize(("texts", "labels", "subgoals"), [
    # a "before" clause opening its sentence goes after all of the sentence's main clauses
    (["Before you put the screw in", "drill a hole there", "and brush off the chips"], [I, D, C], (D, C, I)),
    (["Before you put the screw in at upper right", "drill a hole there", "brush off the chips", "after drilling."],
     [I, D, C, D], (D, D, C, I)),  # (the anchor's drill is the first's: the resolver merges them)
    # ... up to a main clause with a cue of its own
    (["Before you drill", "wipe the spot", "then screw a screw in"], [D, C, I], (C, D, I)),
])
def test_an_opening_before_clause_goes_after_all_its_main_clauses(texts: list, labels: list, subgoals: tuple) -> None:
    assert skeleton_from_labels(texts, labels, [0] * len(texts)).subgoals == subgoals


def test_a_check_of_the_board_after_an_anchor_is_decided_by_the_world(planner) -> None:  # type: ignore[no-untyped-def]
    # "before drilling ... | check that the spot is clean": the check opens the main clause, the world decides it
    clean = {"spots": {"center": {"dirty": False, "hole": False, "screw": False},
                       "upper-right": {"dirty": False, "hole": False, "screw": False},
                       "bottom-right": {"dirty": False, "hole": False, "screw": False}},
             "tools": ["air hose", "broom", "brush", "cloth", "driller", "rag", "screwdriver", "sweeper"]}
    text = "Before drilling the upper right check that the spot is clean. Drill slowly."
    assert planner.plan(text, clean).subgoals == (D,)
    assert planner.plan(text, DIRTY_WORLD).subgoals == (C, D)


@pytest.mark.parametrize(("texts", "labels", "taken"), [
    # a waiver whose object is the step just named, by its word, takes that step back
    (["put screw in", "then brush off-", "eh never mind the brushing, just the screw"], [I, C, "Other"],
     [False, True, False]),
    (["then put the screw in", "the cleaning can, hmm, don't bother with cleaning"], [I, C], [False, False]),
    # ... but not the dirt it names ("never mind the dust, clean it" keeps the clean)
    (["clean the center", "and never mind the dust, clean it"], [C, C], [False, False]),
])
def test_a_waiver_of_the_step_just_named_takes_it_back(texts: list, labels: list, taken: list) -> None:
    from exeplan.planning.retractions import taken_back

    assert taken_back(texts, labels, [0] * len(texts)) == taken


@pytest.mark.parametrize(("text", "negated"), [
    # a tool verb's step in its other forms is the step negated ("the brushing"), whatever the clause goes on with
    ("never mind the brushing, just the screw", True),
    ("brushing it off is fine, and the screw", False),
])
def test_a_tool_verbs_forms_are_its_step_when_negated(text: str, negated: bool) -> None:
    assert is_negated(text, C) is negated
