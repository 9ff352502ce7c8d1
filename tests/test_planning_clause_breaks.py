"""The clause-break model learned from the simulated crowd (exeplan.planning.clause_breaks): it finds the breaks
of held-out generated instructions stripped of their punctuation, it is deterministic, and the planner reads two
dictated instructions with it (``clause_breaks="model"``)."""

from __future__ import annotations

import numpy as np
import pytest
from planning_helpers import keyword_planner

from exeplan.planning.clause_breaks import (
    COMMA,
    NONE,
    PERIOD,
    ClauseBreakModel,
    crowd_instructions,
    crowd_model,
    instruction_examples,
)
from exeplan.planning.normaliser import ClauseBreaks, planner_normaliser

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741 - the sub-goals by initial
WORLD = {"spots": {"center": {"dirty": True, "hole": False, "screw": False},
                   "upper-right": {"dirty": True, "hole": False, "screw": False},
                   "bottom-right": {"dirty": True, "hole": False, "screw": False}},
         "tools": ["brush", "cloth", "rag", "driller", "screwdriver", "broom", "sweeper"]}


def test_examples_mark_the_first_word_of_every_unit_after_the_first() -> None:
    words, labels = instruction_examples([["First, clean the center", "then drill it."], ["Thanks!"]])
    assert words == ["first", "clean", "the", "center", "then", "drill", "it", "thanks"]
    assert labels == [NONE, NONE, NONE, NONE, COMMA, NONE, NONE, PERIOD]  # fit makes it a comma by default


def test_the_model_finds_the_breaks_of_held_out_generated_instructions() -> None:
    model = crowd_model()
    held_out = crowd_instructions(seed=5, workers=60)  # another crowd: writers and texts the model never saw
    gold, got = [], []
    for instruction in held_out:
        words, labels = instruction_examples(instruction)
        gold.extend(lab != NONE for lab in labels)
        got.extend(lab != NONE for lab in model.predict([words])[0])
    gold_a, got_a = np.asarray(gold), np.asarray(got)
    hits = int((gold_a & got_a).sum())
    assert gold_a.sum() > 100  # enough breaks to judge by
    assert hits / got_a.sum() >= 0.9  # precision (measured 0.92)
    assert hits / gold_a.sum() >= 0.8  # recall (measured 0.87): sentence openings without a cue are missed


def test_the_model_is_deterministic() -> None:
    data = crowd_instructions(seed=11, workers=40)
    a, b = ClauseBreakModel().fit(data), ClauseBreakModel().fit(data)
    assert a.vectoriser_.feature_names_ == b.vectoriser_.feature_names_
    assert np.array_equal(a.classifier_.coef_, b.classifier_.coef_)
    assert crowd_instructions(seed=11, workers=40) == data  # the crowd too


def test_a_crowd_without_breaks_is_refused() -> None:
    with pytest.raises(ValueError, match="at least two clause units"):
        ClauseBreakModel().fit([[["drill the center"]]])


def test_an_unknown_mode_is_refused() -> None:
    with pytest.raises(ValueError, match="clause break mode"):
        ClauseBreaks.load(mode="magic")


def test_a_punctuated_text_keeps_its_own_breaks_whatever_the_mode() -> None:
    text = "Clean the center with the brush. Then drill it and screw it in."
    assert planner_normaliser("model")(text) == planner_normaliser("rules")(text) == text


@pytest.mark.parametrize(("text", "fixed", "subgoals"), [
    ("upper right clean it drill it screw it in", "upper right, clean it, drill it, screw it in", (C, D, I)),
    ("um so the center is like really dusty wipe it with the cloth then drill a whole there",
     "so the center is like really dusty, wipe it with the cloth, then drill a hole there", (C, D)),
])
def test_the_planner_reads_dictated_steps_with_the_model(text: str, fixed: str, subgoals: tuple[str, ...]) -> None:
    planner = keyword_planner()
    planner.clause_breaks = "model"
    assert planner.normalise(text) == fixed
    plan = planner.plan(text, WORLD)
    assert plan.subgoals == subgoals and plan.executable
