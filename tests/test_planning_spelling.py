"""Spelling normalisation of task words, and the planner's checks of the detector's labels."""

from __future__ import annotations

from exeplan.planning.planner import consistent_label
from exeplan.planning.spelling import SpellingNormaliser

KNOWN = {"put", "the", "in", "a", "whole", "board", "with", "brush", "clan", "start", "creating"}


def test_misspelt_task_words_are_corrected_and_known_words_kept() -> None:
    norm = SpellingNormaliser(known=lambda w: w in KNOWN)
    assert norm("Put the screew in the holle") == "Put the screw in the hole"
    assert norm("Drlil a hole") == "Drill a hole"  # two letters swapped
    assert norm("the whole board") == "the whole board"
    assert norm("Scerwdriver") == "Screwdriver"
    assert norm("creaing") == "creaing"  # too far from "cleaning" to guess


def test_keyword_consistency_of_detector_labels() -> None:
    assert consistent_label("Bore through the board at the center", "CleanSpot") == "DrillHole"
    assert consistent_label("Wipe the spot", "CleanSpot") == "CleanSpot"
    assert consistent_label("Make an opening in the board", "DrillHole") == "DrillHole"  # no keyword: keep
    assert consistent_label("Thank you", "Other") == "Other"
