"""Spelling normalisation of task words, and the planner's checks of the detector's labels."""

from __future__ import annotations

from exeplan.planning.planner import consistent_label
from exeplan.planning.spelling import SpellingNormaliser, english_words

KNOWN = {"put", "the", "in", "a", "whole", "board", "with", "brush", "clan", "start", "creating", "open", "small",
         "up", "area", "ant"}


def test_misspelt_task_words_are_corrected_and_known_words_kept() -> None:
    norm = SpellingNormaliser(known=lambda w: w in KNOWN)
    assert norm("Put the screew in the holle") == "Put the screw in the hole"
    assert norm("Drlil a hole") == "Drill a hole"  # two letters swapped
    assert norm("the whole board") == "the whole board"
    assert norm("Scerwdriver") == "Screwdriver"
    assert norm("creaing") == "creaing"  # too far from "cleaning" to guess


def test_three_letter_words_with_a_dropped_letter_are_corrected_when_one_word_fits() -> None:
    norm = SpellingNormaliser(known=lambda w: w in KNOWN)
    assert norm("open a small hle") == "open a small hole"
    assert norm("Tdy up the area") == "Tidy up the area"
    assert norm("put a hoe in") == "put a hoe in"  # "hole" or "hose": no guess
    assert norm("ant") == "ant"  # a known word
    assert norm("the brd") == "the brd"  # no four-letter task word drops to it with its first letter kept


def test_one_replaced_letter_is_corrected_in_longer_words_when_one_word_fits() -> None:
    norm = SpellingNormaliser(known=lambda w: w in KNOWN)
    assert norm("sweap the upper right") == "sweep the upper right"
    assert norm("use the drillar") == "use the driller"
    assert norm("put the screw in the holl") == "put the screw in the holl"  # four letters: "hole" or "hold"?
    assert norm("drile it") == "drile it"  # one letter from "drill" and from "drive": no guess


def test_misspelt_words_of_execution_order_are_corrected() -> None:
    # the order rules read "before", "first", "then": a misspelt one loses the step it orders
    norm = SpellingNormaliser(known=english_words())
    assert norm("centre need clean befor drill") == "centre need clean before drill"
    assert norm("frist wipe it, thn drill, aftr that a screw") == "first wipe it, then drill, after that a screw"
    assert norm("a fist of dirt, more than that") == "a fist of dirt, more than that"  # English words stay


def test_english_words_are_a_dictionary_not_the_parser_vocabulary() -> None:
    known = english_words()
    assert known("whole") and known("hole") and known("board")
    assert not known("hle") and not known("holle")  # typos the parser's string store holds
    assert not known("sot")  # a rare word beside "spot": more likely a typo
    norm = SpellingNormaliser(known=known)
    assert norm("Firstly, open a hle, then brush the sot there.") == "Firstly, open a hole, then brush the spot there."


def test_keyword_consistency_of_detector_labels() -> None:
    assert consistent_label("Bore through the board at the center", "CleanSpot") == "DrillHole"
    assert consistent_label("Wipe the spot", "CleanSpot") == "CleanSpot"
    assert consistent_label("Make an opening in the board", "DrillHole") == "DrillHole"  # no keyword: keep
    assert consistent_label("Thank you", "Other") == "Other"


def test_the_corrected_words_kept_give_what_correct_gives_and_stay_bounded(monkeypatch) -> None:
    import exeplan.planning.spelling as spelling

    monkeypatch.setattr(spelling, "MEMO_SIZE", 4)
    norm = SpellingNormaliser(known=lambda w: w in KNOWN)
    text = "Put the screew in the holle, then sweap the upper right with the drillar; Drlil a hle"
    first = norm(text)
    assert first == "Put the screw in the hole, then sweep the upper right with the driller; Drill a hole"
    assert norm(text) == first  # the kept words give the same text
    assert norm("the holle") == "the hole"
    assert len(norm._corrections) <= 4 + 2  # emptied when full (before a text): at most one text's words more
    fresh = SpellingNormaliser(known=lambda w: w in KNOWN)
    assert fresh(text) == first


def test_common_words_below_the_frequency_cut_are_kept() -> None:
    # "centered" is rarer in the word list than the cut, but no misspelling of "centre": no spot is named by it
    normaliser = SpellingNormaliser(known=english_words())
    assert normaliser("drill it precisely centered on the spot") == "drill it precisely centered on the spot"
    assert normaliser("drill the centr") == "drill the centre"
