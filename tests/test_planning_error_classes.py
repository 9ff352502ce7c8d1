"""The four error classes of the planner's error analysis, each on sentences written for these tests.

The keyword detector stand-in labels every unit with a sub-goal keyword as that sub-goal, the worst case
for negations and distractors: what keeps them out here is the planner's own checks.
"""

from __future__ import annotations

import pytest

from exeplan.annotation.parsing import Parser
from exeplan.planning.disambiguation import CUE_TABLE, is_negated, negated_by_parse, skeleton_from_labels
from exeplan.planning.executability import assess
from exeplan.planning.knowledge import KnowledgeBase, merge_actions
from exeplan.plans import MES, Step
from exeplan.vocabulary import ACTIONS_FOR
from exeplan.world import World

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741  (the paper's letters)




# --- 1. negated or waived sub-goals -----------------------------------------------------------------------

@pytest.mark.parametrize(("text", "label"), [
    ("You can skip the cleaning afterwards", C),
    ("leave out the drilling for now", D),
    ("forget about sweeping the chips", C),
    ("no need for drilling", D),
    ("drilling is not needed today", D),
    ("the hole isn't necessary", D),
    ("no cleaning required", C),
    ("there is no cleaning this time", C),
    ("without cleaning the spot first", C),
    ("omit the dusting step", C),
    ("don't bother with brushing", C),
    # A waived infinitive whose object is the keyword, the negation further back.
    ("there's no reason to add a screw", I),
    ("you don't have to create one hole", D),
    ("it is not necessary to drive a screw in", I),
    ("no need to put a new screw in afterwards", I),
])
def test_negation_forms(text: str, label: str) -> None:
    assert is_negated(text, label)


@pytest.mark.parametrize(("text", "label"), [
    ("don't forget to clean it", C),
    ("make sure no dust remains", C),
    ("clean the spot if needed", C),
    ("drill a hole, not too fast", D),
    ("make one hole and keep unnecessary tools away", D),
    ("install the screw without drilling", I),  # the drill is waived, not the install
    ("you have to make a hole", D),
    ("no need to wait before you put a screw in", I),
])
def test_not_negations(text: str, label: str) -> None:
    assert not is_negated(text, label)


@pytest.mark.parametrize(("text", "label", "negated"), [
    ("No drilling is needed.", D, True),
    ("Skip the wiping.", C, True),
    ("Please do not put a hole there.", D, True),
    ("Drill a hole, not too fast.", D, False),
    ("Don't forget to clean the area.", C, False),
    ("Make sure no dust remains.", C, False),
])
def test_negation_by_parse(parser: Parser, text: str, label: str, negated: bool) -> None:
    unit = parser.parse_instructions([text])[0].units[0]
    assert negated_by_parse(unit.tokens, label) is negated


def test_negated_units_are_no_steps_and_ground_nothing(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Bore a hole at the center. You can skip the cleaning afterwards.")
    assert p.subgoals == (D,) and "CleanSpot" not in p.formulas and p.task == "drill"
    q = planner.plan("Put a screw into the upper right spot. No drilling is required, the hole is there.",
                     World.from_json({"spots": {"upper-right": {"hole": True}}}))
    assert q.subgoals == (I,) and "DrillHole" not in q.formulas
    r = planner.plan("Sweep the center spot. There is no drilling this time.")
    assert r.subgoals == (C,) and r.task == "clean"


def test_negation_flag_from_the_caller_drops_the_unit() -> None:
    sk = skeleton_from_labels(["Drill a hole.", "Wipe it."], [D, C], negated=[False, True])
    assert sk.subgoals == (D,) and [e.subgoal for e in sk.dropped] == [C]


# --- 2. temporal cues -------------------------------------------------------------------------------------

def test_cue_table_has_the_six_meanings() -> None:
    assert set(CUE_TABLE) == {"sub-before", "sub-after", "before-that", "before-all", "first", "last"}


@pytest.mark.parametrize(("text", "expected"), [
    ("Ahead of drilling at the center, wipe the spot with a rag.", (C, D)),
    ("Fasten a screw at the upper right, but only after you've drilled a hole there.", (D, I)),
    ("Only after you have drilled a hole at the center, insert a screw.", (D, I)),
    ("Clean the spot at the very end. Drill a hole at the bottom right.", (D, C)),
    ("Last thing, wipe the dust. To start off, drill a hole at the center.", (D, C)),
    # "before anything else" outranks "first"
    ("Put a screw in. First drill a hole there. Wipe it before anything else.", (C, D, I)),
    ("Drill the center first. Sweep it before everything else.", (C, D)),
    # "prior" in work-order style: before the step just mentioned
    ("Drilling at the centre. Prior cleaning of the spot necessary.", (C, D)),
    ("To wrap up, wipe the area. The first thing is to bore a hole at the upper right.", (D, C)),
    ("Right after drilling a hole at the center, clean away the chips.", (D, C)),
    ("Once you have cleaned the bottom right spot, drill a hole there.", (C, D)),
    ("Install a screw at the center; ahead of that, drill a hole.", (D, I)),
    # "after" as an adverb ("then right after <imperative>") keeps mention order.
    ("Hey Baxter, drill a hole in the middle, then right after wipe the chips away.", (D, C)),
    ("Drill a hole at the center and then right after put a screw in.", (D, I)),
    ("Drill a hole at the center. Last, wipe the chips away, then just after slot a screw in.", (D, C, I)),
    # The robot's name or an interjection before the cue ("Okay Baxter, before you ...").
    ("Okay Baxter, before you put a screw in at the center, I want you to drill a hole there.", (D, I)),
    ("So robot, ahead of cleaning the center, go ahead and drill a hole there.", (D, C)),
    # A clause that opens with "first"/"to wrap up" frames what follows it in its sentence.
    ("Drill a hole at the center. To wrap up, put a screw in, and then right after wipe the spot.", (D, I, C)),
    ("Install a screw at the center. First clean the spot and then drill a hole.", (C, D, I)),
    # "before anything else" is "first", not a subordinate clause.
    ("Drill a hole at the center. Before anything else, wipe the spot.", (C, D)),
    ("Okay, before anything else, drill a hole in the middle, then right after brush the chips off.", (D, C)),
    # A tool clause before the cue is its own piece: the cue still opens the step after it.
    ("Wipe the center spot, take the rag for it, but only after you've drilled a hole there.", (D, C)),
    # The tagger reads "bore" after "first of all" as a noun; it governs its object as a verb does.
    ("Sweep the center spot, but first of all bore a little hole in the middle bit.", (D, C)),
    # "first" after another step of its sentence means before that step, not before every step.
    ("Clean the spot, then drill a hole at the center. Fix a screw in it, but first of all wipe the chips.",
     (C, D, C, I)),
    ("Drill a hole at the center. Put a screw in, first blow the dust away.", (D, C, I)),
    # A "please" before the cue.
    ("Tighten a screw at the upper right, please once you have bored a hole there.", (D, I)),
    ("Clean the spot at the center please after you drill a hole there.", (D, C)),
])
def test_temporal_cues(planner, text: str, expected: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == expected


# --- 3. partial action sequences --------------------------------------------------------------------------

def test_merge_actions_gives_the_complete_sequence() -> None:
    assert merge_actions(I, ("install",)) == ACTIONS_FOR[I]
    assert merge_actions(D, ("drill", "leave")) == ACTIONS_FOR[D]
    # Whatever share of the answers names "take screw", the filled sequence has it.
    kb = KnowledgeBase.from_answers([(I, "act", "install it and go back")] * 5)
    assert kb.actions(I) == ACTIONS_FOR[I]


def test_a_fragment_is_not_executable() -> None:
    frag = Step(I, "instructed", MES(loc="center", tool="screwdriver", act=("place", "install", "leave")))
    a = assess("install", [frag], World.from_json({"spots": {"center": {"hole": True}}}))
    assert not a.executable and "lacks 'take screw'" in (a.notice or "")


@pytest.mark.parametrize("text", [
    "Place the screwdriver at the center, install and leave.",
    "Place the driller at the upper right and drill.",
    "Install a screw at the bottom right.",
])
def test_plans_carry_complete_action_sequences(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan(text, World.from_json({"spots": {"center": {"hole": True}}}))
    assert p.executable and all(s.mes.act == ACTIONS_FOR[s.subgoal] for s in p.steps)


def test_taking_the_screw_is_part_of_the_install(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Take a screw and install it in the hole at the bottom right.",
                     World.from_json({"spots": {"bottom-right": {"hole": True}}}))
    assert p.subgoals == (I,) and p.executable


# --- 4. duplicates and distractors ------------------------------------------------------------------------

@pytest.mark.parametrize("text", [
    "Robot, bore a hole at the center.",  # "bore" is also the past of "bear"
    "Hey there robot, bore a hole right through the middle of the board.",
])
def test_bore_is_an_imperative_not_a_past_tense(planner, text: str) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == (D,)


def _planner_with(detector):  # type: ignore[no-untyped-def]
    """The planner with a stand-in detector (the label checks are under test, not the detector)."""
    from planning_helpers import WEIGHTS

    from exeplan.planning.planner import Planner

    return Planner(detector=detector, weights=WEIGHTS, knowledge=KnowledgeBase())


class _OtherDetector:
    """A detector that never saw the verbs of the text: it calls every unit Other."""

    def predict(self, units):  # type: ignore[no-untyped-def]
        return ["Other"] * len(units)


@pytest.mark.parametrize(("text", "expected"), [
    ("Pierce the board at the center.", (D,)),
    ("Okay Baxter, perforate the middle of the board with the driller.", (D,)),
    ("Okay, the first thing is to pierce the board at the bottom right.", (D,)),
    ("Scrub the upper right spot, please.", (C,)),
    ("Okay, before anything else, make a tiny hole! Then put a screw in it.", (D,)),  # Other labels the rest
    ("Cut a small round hole at the center.", (D,)),
    # A tool verb names its step; the tagger's noun at the start of a sentence is still the imperative.
    ("Kindly brush the upper right spot.", (C,)),
    ("Brush the spot at the center.", (C,)),
    ("Drill into the board at the center.", (D,)),
    ("Vacuum the bottom right spot, please.", (C,)),
    # No step: a subject other than the robot, a tool as the object, a negation, a statement of state.
    ("Drill bits are in the box.", ()),
    ("Brush and rag are on the table.", ()),
    ("I bored a hole there yesterday.", ()),
    ("First I will install a drill on your arm.", ()),
    ("Remove the tools from the board.", ()),
    ("Don't perforate the board at the upper right.", ()),
    ("Eh, the drill is missing.", ()),
    ("I made a hole there yesterday.", ()),
    ("Don't make a hole at the upper right.", ()),
])
def test_an_imperative_step_verb_names_its_step(text: str, expected: tuple[str, ...]) -> None:
    p = _planner_with(_OtherDetector())
    assert p.plan(text).subgoals == expected


class _OwnKeywordDetector:
    """Labels a unit with its first sub-goal keyword outside tool names ("set the power drill down" is
    Other), as the trained detectors do."""

    def predict(self, units):  # type: ignore[no-untyped-def]
        from exeplan.planning.disambiguation import own_keywords

        return [next(iter(own_keywords(u.text)), "Other") for u in units]


@pytest.mark.parametrize(("text", "expected", "mes"), [
    # Readying the next step's tool in the same sentence is part of that step: its spot and tool count.
    ("Hey robot, set the power drill down at the center spot, drill a hole, and then retract it.", (D,),
     {(D, "loc", "center"), (D, "tool", "driller")}),
    ("Robot, position the cordless drill at the bottom right, bore a hole and retract it.", (D,),
     {(D, "loc", "bottom-right"), (D, "tool", "driller")}),
    ("Alright, put the screw gun at the upper right, and then fasten a screw.", (I,),
     {(I, "loc", "upper-right"), (I, "tool", "screwdriver")}),
    # Not another step's tool.
    ("Hey robot, set the power drill down at the center spot, wipe off the dust, and then retract it.", (C,),
     set()),
    # "take a screw" after the robot's name is the install's first action, not a second install.
    ("Okay Baxter, take a screw, position it at the center, install it with the screwdriver, and then "
     "retract it.", (I,), {(I, "loc", "center"), (I, "tool", "screwdriver")}),
])
def test_readying_a_tool_is_part_of_the_step(text: str, expected: tuple[str, ...],
                                            mes: set[tuple[str, str, str]]) -> None:
    p = _planner_with(_OwnKeywordDetector())
    plan = p.plan(text)
    assert plan.subgoals == expected
    assert set(plan.mentioned_mes) == mes


@pytest.mark.parametrize(("text", "expected"), [
    # An elliptical temporal clause names its step by its verb, which the tagger calls an adjective.
    ("Before you insert, create a drilled hole at the upper right with your power drill please.", (D, I)),
    ("Before you clear, set a screw in at the center using the electric screwdriver.", (I, C)),
    ("After you've wiped, drill a hole at the center.", (C, D)),
    # A light verb names nothing; a verb with its object is no ellipsis.
    ("Before you go, drill a hole at the center.", (D,)),
    ("Before you insert the screw, drill a hole at the center.", (D, I)),
])
def test_an_elliptical_temporal_clause_names_its_step(text: str, expected: tuple[str, ...]) -> None:
    assert _planner_with(_OwnKeywordDetector()).plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    # A tool verb in a temporal clause names its step, as in an imperative.
    ("Drive a screw into the hole at the center after you brush the spot there.", (C, I)),
    # A step's gerund after "start by" is the step, whatever the detector says of the clause.
    # An opening imperative the tagger took for a noun, after "but first", is a step.
    ("Clean up the dust using the old rag, but first place a screw in with the power screwdriver please.", (I, C)),
])
def test_steps_the_detector_misses_in_their_verbs(text: str, expected: tuple[str, ...]) -> None:
    assert _planner_with(_OwnKeywordDetector()).plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("Start by drilling the board at the center spot.", (D,)),
    ("Begin by brushing the spot at the center.", (C,)),
    ("Start by not drilling anything.", ()),
])
def test_a_steps_gerund_after_start_by_is_the_step(text: str, expected: tuple[str, ...]) -> None:
    assert _planner_with(_OtherDetector()).plan(text).subgoals == expected


class _LastKeywordDetector:
    """A keyword-only detector's slip: a unit with keywords of two sub-goals gets its last keyword's
    ("clean the hole" is a DrillHole)."""

    def predict(self, units):  # type: ignore[no-untyped-def]
        from exeplan.planning.disambiguation import own_keywords

        return [(own_keywords(u.text) or ["Other"])[-1] for u in units]


@pytest.mark.parametrize(("text", "expected"), [
    ("Clean the hole at the center.", (C,)),
    ("Wipe the dust out of the drilled hole at the center.", (C,)),
    ("Screw a screw into the drilled hole at the center.", (I,)),
    ("Blow the dust out of the hole at the center.", (C,)),
    ("Drill a hole at the center where you cleaned.", (D,)),
])
def test_the_main_verb_names_the_step(text: str, expected: tuple[str, ...]) -> None:
    assert _planner_with(_LastKeywordDetector()).plan(text).subgoals == expected


class _ContextDetector:
    """Naive Bayes's slip on context features: a unit without a keyword is called InstallScrew (as
    "That's all." after a screw is), a unit with one its first keyword's sub-goal."""

    def predict(self, units):  # type: ignore[no-untyped-def]
        from exeplan.vocabulary import LEXICON

        return [next((m.value for m in LEXICON.find("subgoal", u.text)), I) for u in units]


@pytest.mark.parametrize(("text", "expected"), [
    # A clause with no noun and no verb beyond be / do / go / have names no step ...
    ("Drill a hole at the center. That's all.", (D,)),
    ("Clean the spot at the upper right. That's it!", (C,)),
    ("Okay, go ahead. Drill a hole at the center.", (D,)),
    ("Drill a hole at the bottom right. Do it now.", (D,)),
    ("Wipe the center spot. Yes, that is it.", (C,)),
    # ... but one with content keeps the detector's label.
    ("Drill a hole at the center. Then fasten it.", (D, I)),
    ("Clean the spot at the center, then put one in.", (C, I)),
])
def test_a_clause_without_content_names_no_step(text: str, expected: tuple[str, ...]) -> None:
    p = _planner_with(_ContextDetector())
    assert p.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected", "mes"), [
    # A requirement whose verb is the clause's asks how the step before it is done ...
    ("Drill a hole at the center, and keep the tools away.", (D,), (D, "req", "keep tools away")),
    ("Punch a hole at the center please and keep the tools away, after that mount a screw in the hole.", (D, I),
     (D, "req", "keep tools away")),
    # ... a step verb beside a requirement is still a step.
    ("Drill a hole at the center. Gently, put one in.", (D, I), (I, "req", "slowly")),
    # however the tools are put or kept away
    ("Drill a hole at the center. Keep all other tools away from the board.", (D,), (D, "req", "keep tools away")),
    ("Drill a hole at the center, keep the other tools off the board.", (D,), (D, "req", "keep tools away")),
    # the sentence built around the tools (patterns/requirements.json)
    ("Drill a hole at the center. Unused tools should be kept away from the spot.", (D,),
     (D, "req", "keep tools away")),
    ("Drill a hole at the center, and no other tools lying on the board.", (D,), (D, "req", "keep tools away")),
])
def test_a_requirement_clause_is_no_step(text: str, expected: tuple[str, ...], mes: tuple[str, str, str]) -> None:
    plan = _planner_with(_ContextDetector()).plan(text)
    assert plan.subgoals == expected
    assert mes in set(plan.mentioned_mes)


class _ToolTaskDetector:
    """Naive Bayes's slip on the task-centered features: a clause that only names a tool is called the
    tool's sub-goal ("You need the electric drill." is DrillHole); a clause with a keyword its sub-goal."""

    def predict(self, units):  # type: ignore[no-untyped-def]
        from exeplan.vocabulary import LEXICON, TOOLS_FOR

        def label(text: str) -> str:
            tools = {m.value for m in LEXICON.find("tool", text)}
            by_tool = [s for s, ts in TOOLS_FOR.items() if tools & set(ts)]
            by_keyword = [m.value for m in LEXICON.find("subgoal", text)]
            return next(iter(by_tool or by_keyword), "Other")

        return [label(u.text) for u in units]


@pytest.mark.parametrize(("text", "expected", "tool"), [
    # A clause that only names the tool of a step named elsewhere gives that step's tool ...
    ("Drill a hole at the center and then install the screw. For this use a power drill. Finally wipe "
     "away the chips.", (D, I, C), (D, "tool", "driller")),
    ("Create a small hole at the bottom right, then clean up the dirt. You need the electric drill.", (D, C),
     (D, "tool", "driller")),
    ("Open a hole at the center and after that rub the spot clean. Use a driller.", (D, C), (D, "tool", "driller")),
    # ... but the only clause of its sub-goal is the step, and so is one that says it repeats.
    ("Use the brush on the upper right spot.", (C,), (C, "tool", "brush")),
    ("Clean the center spot. Drill a hole there. Then use the brush again.", (C, D, C), (C, "tool", "brush")),
])
def test_a_tool_clause_is_no_second_step(text: str, expected: tuple[str, ...], tool: tuple[str, str, str]) -> None:
    plan = _planner_with(_ToolTaskDetector()).plan(text)
    assert plan.subgoals == expected
    assert tool in set(plan.mentioned_mes)


@pytest.mark.parametrize(("text", "expected"), [
    ("Fix a screw into the hole at the center. Hmm, where have the screws gone?", (I,)),
    ("Wipe the upper right spot. Is the brush still clean?", (C,)),
    ("Drill a hole at the center. Did you see where the driller went?", (D,)),
    ("Drill a hole at the center. I will install a new brush on your arm tomorrow.", (D,)),
    ("Clean the bottom right spot. Yesterday the old robot drilled too deep.", (C,)),
    ("Install a screw at the upper right spot. The hole is already there.", (I,)),
    ("Drill a hole at the center. We'll mount a fresh drill bit on you next week.", (D,)),
    ("Drill a hole at the center. Eh, the drill is missing.", (D,)),  # the paper's Table 4 example
    ("Drill a hole. The screws are gone.", (D,)),
    ("Install a screw at the center. The hole is drilled already.", (I,)),
    ("Wait, I need to remove the tools on the surface. Drill a hole at the center.", (D,)),  # Table 4
    ("Remove the dust at the center, then clean the brush.", (C,)),
])
def test_distractors_are_vetoed(planner, text: str, expected: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("Could you drill a hole at the center?", (D,)),
    ("Can you please wipe the upper right spot?", (C,)),
    ("I will need you to drill a hole at the center.", (D,)),
    ("Please put a screw in the hole at the center.", (I,)),
    ("After the hole was drilled, clean the spot at the center.", (D, C)),
    ("Clean the spot. The hole should be drilled at the center.", (C, D)),
    ("Remove the tools and the dust from the center spot.", (C,)),
])
def test_requests_are_kept(planner, text: str, expected: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    assert planner.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    ("The panel needs a hole at the upper right, so bore one please.", (D,)),
    ("Drop a screw into the hole at the center and tighten it.", (I,)),
    ("Wipe the center spot and wipe it again.", (C, C)),
    ("Drill a hole at the center and drill another one at the upper right.", (D, D)),
])
def test_one_step_mentioned_twice_is_one_step(planner, text: str,  # type: ignore[no-untyped-def]
                                             expected: tuple[str, ...]) -> None:
    assert planner.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    # A linking verb ("look", "seem", "appear" as well as "be") with a subject describes the board.
    ("Install a screw at the center. It looks clean.", (I,)),
    ("Put a screw in the upper right, the spot seems clean enough.", (I,)),
    # no clean, and "no hole so far" states the board, as "no hole yet" does: the drill is left to the robot
    ("Could the upper right end up with a screw? It looks clean but has no hole so far.", (I,)),
    # With a modal or a wish it is a goal, and asks for its step.
    ("Drill the center. The spot should look clean after.", (D, C)),
])
def test_a_linking_verb_describes_the_board(text: str, expected: tuple[str, ...]) -> None:
    p = _planner_with(_OwnKeywordDetector())
    assert p.plan(text).subgoals == expected


@pytest.mark.parametrize(("text", "expected"), [
    # A hole or screw that only says which spot is meant is no step.
    ("Go to the spot under the one with the hole in it. Sweep it clean.", (C,)),
    ("Find the corner that has the screw. Wipe around it carefully.", (C,)),
    # A hole or screw wanted is one, whatever describes the spot.
    ("Drill a hole in the one with no screw.", (D,)),
])
def test_a_hole_or_screw_that_describes_a_spot_is_no_step(text: str, expected: tuple[str, ...]) -> None:
    p = _planner_with(_OwnKeywordDetector())
    assert p.plan(text).subgoals == expected
