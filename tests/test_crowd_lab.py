"""The lab set shares no template, framing or sentence with the training crowd (generalisation)."""

from __future__ import annotations

import numpy as np
import pytest

from exeplan.collection.crowd import generate_crowd, generate_lab
from exeplan.collection.crowd import lab as L
from exeplan.collection.crowd import phrasing as P


def _norm(s: str) -> str:
    return " ".join(s.lower().replace(",", " ").replace(":", " ").split())


@pytest.fixture(scope="module")
def training():
    # with writing styles (whatever the default share): they must not write the lab's sentences either
    return generate_crowd(np.random.default_rng(np.random.SeedSequence([7, 0])), styles=0.25)


@pytest.fixture(scope="module")
def lab():
    # several lab draws, so that disjointness is not luck of one draw
    return [x for seed in range(5) for x in generate_lab(np.random.default_rng(seed), volunteers=20)]


def test_template_ids_and_normalised_templates_are_disjoint(training, lab):
    train_ids = {s.template for r in training.instructions for s in r["sentences"]}
    train_patterns = {s.pattern for r in training.instructions for s in r["sentences"]}
    lab_ids = {t for x in lab for t in x["gold"]["templates"]}
    lab_patterns = {p for x in lab for p in x["gold"]["patterns"]}
    assert train_ids and lab_ids and not train_ids & lab_ids
    assert not train_patterns & lab_patterns
    assert all(t.startswith("lab/") for t in lab_ids)
    # The lab's templates are varied too.
    assert len(lab_patterns) >= 100


def test_no_lab_sentence_appears_in_the_training_corpus(training, lab):
    train_sentences = {_norm(s.text) for r in training.instructions for s in r["sentences"]}
    lab_sentences = {_norm(s) for x in lab for s in __import__("exeplan.collection.sentences", fromlist=["x"])
                     .split_sentences(x["text"])}
    assert lab_sentences and not lab_sentences & train_sentences


def _pair_literals(templates) -> set[str]:
    return {_norm(p.lstrip("|")) for _, _, pieces in templates for p in pieces
            if not p.startswith("{") and _norm(p.lstrip("|"))}


def test_framing_banks_are_disjoint():
    train = {_norm(s) for bank in (P.FIRST_WORDS, P.FIRST_GERUND, P.THEN_WORDS, P.LAST_WORDS, P.CONNECTIVES,
                                   P.FINAL_CONNECTIVES, P.BEFORE_THAT_WORDS, P.GREETINGS, P.LEAD_INS,
                                   P.PLEASE_PREFIX, P.CLOSINGS, P.TOOL_AFTER, P.TOOL_BEFORE, P.REQ_AFTER,
                                   P.KEEP_TOOLS_AWAY, P.COREF_LOCATIONS) for s in bank}
    train |= _pair_literals(P.PAIR_TEMPLATES) - {"and", "then"}
    lab = {_norm(s) for bank in (L.OPENINGS, L.FIRST_ORDER, L.THEN_ORDER, L.LAST_ORDER, L.LAB_CONNECTIVES,
                                 L.LAB_CLOSINGS, L.LAB_DISTRACTORS, L.LAB_BANKS.tool_after, L.LAB_BANKS.tool_before,
                                 L.LAB_BANKS.req_after, L.LAB_BANKS.keep_tools_away, L.LAB_BANKS.coref_locations)
           for s in bank}
    lab |= _pair_literals(L.LAB_PAIR_TEMPLATES)
    assert not train & lab, train & lab
    # location and requirement phrasings differ as well
    for spot in P.SPOT_PHRASES:
        assert not set(P.SPOT_PHRASES[spot]) & set(L.LAB_BANKS.spot_phrases[spot])
    train_reqs = {w for ws in P.REQ_WORDS.values() for w in ws}
    lab_reqs = {w for ws in L.LAB_BANKS.req_words.values() for w in ws}
    assert not train_reqs & lab_reqs


def test_lab_uses_verbs_the_crowd_never_uses():
    train_verbs = {v.base for vs in P.VERBS.values() for v in vs}
    lab_verbs = {v.base for vs in L.LAB_VERBS.values() for v in vs}
    assert {"bore", "perforate", "tighten", "bolt", "pop"} <= lab_verbs - train_verbs


def test_lab_is_deterministic():
    a = generate_lab(np.random.default_rng(3), volunteers=4)
    b = generate_lab(np.random.default_rng(3), volunteers=4)
    c = generate_lab(np.random.default_rng(4), volunteers=4)
    assert a == b and a != c


def test_a_spotless_instruction_has_a_world_that_singles_the_target_out(lab):
    """Without a named spot, only the target spot needs the first step (as the paper's Kinect reported)."""
    from exeplan.world import World

    spotless = [line for line in lab if not any(t[1] == "loc" for t in line["gold"]["mes"])]
    assert spotless, "the lab set should have instructions that name no spot"
    for line in spotless:
        world = World.from_json(line["world"])
        first = line["gold"]["subgoals"][0]
        needs = {s for s, st in world.spots.items()
                 if (first == "CleanSpot" and st.dirty) or (first == "DrillHole" and not st.hole)
                 or (first == "InstallScrew" and st.hole and not st.screw)}
        assert needs == {line["gold"]["spot"]}, line["id"]


def test_one_volunteer_in_twenty_describes_every_step_action_by_action():
    """The paper's 3% of executable literal plans: a thorough volunteer states a complete MES (spot,
    tool, every action) for each step, and the literal baseline can execute such an instruction."""
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.vocabulary import ACTIONS_FOR

    lines = generate_lab(np.random.default_rng(11), volunteers=20)
    thorough = [x for x in lines if any(t.startswith("lab/thorough/") for t in x["gold"]["templates"])]
    assert {x["volunteer"] for x in thorough} == {thorough[0]["volunteer"]} and len(thorough) == 3
    literal = LiteralPlanner()
    for x in thorough:
        g = x["gold"]
        assert [t for t in g["templates"] if t.startswith("lab/thorough/")] == [
            f"lab/thorough/{s}" for s in g["subgoals"]]  # a sentence per step, in execution order
        assert {(s, k) for s, k, _ in g["mes"]} == {(s, k) for s in g["subgoals"] for k in ("loc", "tool")}
        plan = literal.plan(x["text"], x["world"], x["id"])
        assert plan.subgoals == tuple(g["subgoals"])
        assert all(st.mes.act == ACTIONS_FOR[st.subgoal] for st in plan.steps), x["text"]
    # Nobody else does: the other volunteers leave the actions to the robot.
    assert all(not s.mes.act for x in lines if x not in thorough
               for s in literal.plan(x["text"], x["world"]).steps)
