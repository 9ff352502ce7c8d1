"""The practitioner's baseline (tfidf-svm): its clause cut and its classifier."""

from __future__ import annotations

from exeplan.annotation.tfidf_baseline import TfidfClauseBaseline

TRAIN = (["drill a hole", "bore a hole in the board", "clean the spot", "wipe off the dust", "put a screw in",
          "install the screw", "thank you", "the drill is missing"],
         ["DrillHole", "DrillHole", "CleanSpot", "CleanSpot", "InstallScrew", "InstallScrew", "Other", "Other"])


def test_clauses_are_cut_at_punctuation_then_arrows_and_list_markers() -> None:
    cut = TfidfClauseBaseline.clauses
    assert cut("Drill a hole, then clean the spot.") == ["Drill a hole", "clean the spot"]
    assert cut("wipe -> drill") == ["wipe", "drill"]
    assert cut("1. clean\n2. drill") == ["clean", "drill"]
    assert cut("- clean the spot - drill") == ["clean the spot", "drill"]


def test_subgoals_in_mention_order() -> None:
    clf = TfidfClauseBaseline().fit(*TRAIN)
    assert clf.subgoals(["Put a screw in, then drill a hole. Thank you."]) == [("InstallScrew", "DrillHole")]
    assert clf.subgoals(["thank you"]) == [()]
    rows = clf.labelled_clauses(["clean the spot, then drill a hole", ""])
    assert rows == [[("clean the spot", "CleanSpot"), ("drill a hole", "DrillHole")], []]


def test_fit_is_deterministic() -> None:
    a = TfidfClauseBaseline().fit(*TRAIN).pipeline_[-1].coef_
    b = TfidfClauseBaseline().fit(*TRAIN).pipeline_[-1].coef_
    assert (a == b).all()
