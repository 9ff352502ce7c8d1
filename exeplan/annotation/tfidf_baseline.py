"""The practitioner's baseline (``tfidf-svm``): what anyone would build in an afternoon.

TF-IDF word 1-2-grams and character 2-5-grams, a ``LinearSVC``, trained fully supervised on the simulated
crowd's gold clause labels (no task-centered features, no self-training, no rules). An instruction is cut into
clauses at punctuation, "then", arrows and list markers, each clause is labelled, and the sub-goals are taken
in mention order. ``exeplan reproduce`` reports it beside exePlan and the paper's baselines, so that a claim
"exePlan beats the baselines" includes the one a practitioner would try first.

The clause cut is the baseline's own, deliberately simple, as a practitioner's would be.

Examples
--------
>>> clf = TfidfClauseBaseline().fit(["drill a hole", "clean the spot", "put a screw in", "thanks"],
...                                 ["DrillHole", "CleanSpot", "InstallScrew", "Other"])
>>> clf.clauses("Drill a hole, then clean the spot -> thanks")
['Drill a hole', 'clean the spot', 'thanks']
>>> clf.subgoals(["drill a hole then clean the spot"])
[('DrillHole', 'CleanSpot')]
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from exeplan.vocabulary import OTHER

#: Where the baseline cuts an instruction: punctuation, "then", arrows, list markers, line breaks.
_CUT = re.compile(r"[.,;:!?\n]+|\s->\s?|→|=>|\bthen\b|(?:^|\s)(?:\d+[.)]|-|\*|•)\s", re.IGNORECASE)


class TfidfClauseBaseline:
    """A TF-IDF (words and characters) linear SVM over clauses.

    Parameters
    ----------
    C : float
        The SVM's regularisation.

    Attributes
    ----------
    pipeline_ : sklearn.pipeline.Pipeline
        The fitted vectoriser and classifier.
    """

    def __init__(self, C: float = 1.0) -> None:
        self.C = C

    def fit(self, texts: Sequence[str], labels: Sequence[str]) -> TfidfClauseBaseline:
        from sklearn.feature_extraction.text import TfidfVectorizer
        from sklearn.pipeline import make_pipeline, make_union
        from sklearn.svm import LinearSVC

        features = make_union(TfidfVectorizer(analyzer="word", ngram_range=(1, 2), sublinear_tf=True),
                              TfidfVectorizer(analyzer="char_wb", ngram_range=(2, 5), sublinear_tf=True))
        self.pipeline_ = make_pipeline(features, LinearSVC(C=self.C, random_state=0)).fit(list(texts), list(labels))
        return self

    @staticmethod
    def clauses(text: str) -> list[str]:
        """The instruction cut into clauses (the baseline's cut: module docstring)."""
        return [c.strip() for c in _CUT.split(text) if c and re.search(r"[A-Za-z]", c)]

    def predict(self, clauses: Sequence[str]) -> list[str]:
        return [str(x) for x in self.pipeline_.predict(list(clauses))] if clauses else []

    def labelled_clauses(self, texts: Sequence[str]) -> list[list[tuple[str, str]]]:
        """Per instruction, its clauses with their labels, in mention order (one classifier call for all)."""
        cut = [self.clauses(t) for t in texts]
        flat = self.predict([c for cs in cut for c in cs])
        out: list[list[tuple[str, str]]] = []
        k = 0
        for cs in cut:
            out.append(list(zip(cs, flat[k:k + len(cs)], strict=True)))
            k += len(cs)
        return out

    def subgoals(self, texts: Sequence[str]) -> list[tuple[str, ...]]:
        """Per instruction, the sub-goals of its clauses in mention order."""
        return [tuple(lab for _, lab in row if lab != OTHER) for row in self.labelled_clauses(texts)]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        return {"C": self.C}


__all__ = ["TfidfClauseBaseline"]
