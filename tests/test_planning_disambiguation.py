"""Disambiguation: execution order from temporal cues, repeated and negated sub-goals, transitions."""

from __future__ import annotations

import pytest

from exeplan.planning.disambiguation import is_negated, skeleton_from_labels

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741  (the paper's letters)


@pytest.mark.parametrize(("texts", "labels", "sentences", "expected"), [
    (["Before you drill", "wipe the spot."], [D, C], [0, 0], (C, D)),
    (["After drilling a hole", "fix a screw."], [D, I], [0, 0], (D, I)),
    (["Fix a screw", "after drilling a hole."], [I, D], [0, 0], (D, I)),
    (["Wipe the spot", "before you drill."], [C, D], [0, 0], (C, D)),
    (["Install a screw at the center.", "But first, drill a hole there."], [I, D], [0, 1], (D, I)),
    (["Install a screw.", "Before that, drill a hole."], [I, D], [0, 1], (D, I)),
    # a "before that" opening its sentence goes before all the steps of the sentence before it ...
    (["After drilling the upper right", "put a screw in it.", "But first clean it."], [D, I, C], [0, 0, 1], (C, D, I)),
    (["Drill a hole", "and put a screw in.", "Before that, wipe the spot."], [D, I, C], [0, 0, 1], (C, D, I)),
    # "before that" goes before the step mentioned just before it, wherever an earlier cue put that one
    (["Install the screw at upper right firmly.", "Before that you have to drill,", "but first clean the dirt off."],
     [I, D, C], [0, 1, 1], (C, D, I)),
    (["Put a screw in.", "Before that drill a hole,", "but before that wipe the spot."], [I, D, C], [0, 1, 1],
     (C, D, I)),
    # ... but only that sentence's: the sentence before it keeps its place
    (["Drill a hole.", "Put a screw in.", "Before that, wipe the spot."], [D, I, C], [0, 1, 2], (D, C, I)),
    (["Finally sweep the dust.", "First drill a hole", "then install a screw."], [C, D, I], [0, 1, 1], (D, I, C)),
    # a tool standing for its step, or a nominal, after a temporal preposition inside the clause
    (["so the cleaning before the driller."], [C], [0], (C, D)),
    (["Wipe the spot before any drilling."], [C], [0], (C, D)),
    (["Drill a hole.", "Once the hole is done", "install a screw."], [D, D, I], [0, 1, 1], (D, I)),
    (["Clean the spot", "drill a hole", "and clean it again."], [C, D, C], [0, 0, 0], (C, D, C)),
])
def test_order(texts: list[str], labels: list[str], sentences: list[int], expected: tuple[str, ...]) -> None:
    assert skeleton_from_labels(texts, labels, sentences).subgoals == expected


def test_negated_subgoals_are_dropped_and_reminders_kept() -> None:
    sk = skeleton_from_labels(["Drill a hole at the center.", "Do not clean afterwards."], [D, C])
    assert sk.subgoals == (D,) and [e.subgoal for e in sk.dropped] == [C]
    assert skeleton_from_labels(["Drill a hole.", "Don't forget to clean the spot."], [D, C]).subgoals == (D, C)
    assert not is_negated("make sure no dust remains after you clean")
    assert is_negated("there is no need to drill")


def test_transitions_are_consecutive_pairs() -> None:
    sk = skeleton_from_labels(["Drill a hole", "install a screw", "keep the surface clean"], [D, I, C])
    assert sk.formulas == (C, D, I, "tranIC", "tranDI")


def test_other_units_are_ignored() -> None:
    sk = skeleton_from_labels(["Hello robot.", "Eh, the drill is missing.", "Drill a hole."], ["Other", "Other", D])
    assert sk.subgoals == (D,)


def test_mes_clauses_attach_to_the_step_they_serve() -> None:
    sk = skeleton_from_labels(["Drill a hole at the center.", "Clean the dust.", "For this use the soft brush.",
                               "Hmm, where did I put the brush?"], [D, C, "Other", "Other"])
    assert sk.subgoals == (D, C)
    assert "For this use the soft brush." in sk.events[1].texts
    assert not any("where did I put" in t for e in sk.events for t in e.texts)
    sk2 = skeleton_from_labels(["You will need the drilling arm.", "Clean the spot.", "Then drill a hole."],
                               ["Other", C, D])
    assert "You will need the drilling arm." in sk2.events[1].texts


def test_split_clause_candidates() -> None:
    from exeplan.planning.disambiguation import own_keywords, split_clause

    assert split_clause("Please cut a round hole in the bottom right, and dust off the area.") == [
        "Please cut a round hole in the bottom right", "and dust off the area."]
    assert split_clause("Here is what you need to do: drill a hole.") == [
        "Here is what you need to do:", "drill a hole."]
    assert own_keywords("take a drilling machine") == []
