"""The sub-goal detector: a linear classifier of units into DrillHole, CleanSpot, InstallScrew or Other.

Public API (stable; the planning stage builds on it)
----------------------------------------------------
``SubgoalDetector(classifier="svm"|"nb", features="tc"|"nontc", C=1.0, alpha=0.1)``
    a scikit-learn style estimator over :class:`exeplan.annotation.parsing.Unit` objects:
    ``fit(units, labels)``, ``predict(units) -> list[str]``, ``decision_function(units)`` (rows in
    ``classes_`` order), ``top_features(label, k=20)`` (the paper's Fig. 7), ``save(path)`` and the
    class method ``load(path)``.

Pass the units of whole instructions to ``fit``/``predict``: the previous/next sub-goal features of a
unit come from the other units with the same ``instruction_id`` in the same call.

Both classifiers are linear in the feature vector (a linear SVM: ``w.x + b``; Bernoulli Naive Bayes:
``log P(x|y) + log P(y)`` is ``x . log(p_y / (1 - p_y)) + sum log(1 - p_y) + log prior_y``), so a trained
detector is stored as plain JSON -- feature names, a weight matrix and intercepts -- never as a pickle,
and loading a file cannot run code.

Naive Bayes is the Bernoulli event model because every feature is a binary indicator (``KW=drill``,
``preSubg=drill``), and because under it the *absence* of a feature is evidence too: a DrillHole unit
nearly always has a drill keyword, so a unit without one ("Step back.", "Release it.") is unlikely to
be a DrillHole whatever its neighbours. The multinomial model counts only the features present; with
the task-centered space's context features (the neighbours' sub-goals) it called 68 of 150 such
spoken remarks between two steps a step (the Bernoulli model 3, the SVMs 0), and its Algorithm 1 test
precision on the crowd was lower at every one of seven seeds checked (0.90 against 0.98 at seed 7).

Examples
--------
>>> from exeplan.annotation.parsing import Parser
>>> p = Parser(progress=False)
>>> train = p.parse_instructions(["Drill a hole.", "Clean the spot.", "Install a screw.", "Thank you."])
>>> units = [u for ins in train for u in ins.units]
>>> det = SubgoalDetector().fit(units, ["DrillHole", "CleanSpot", "InstallScrew", "Other"])
>>> det.predict([u for ins in p.parse_instructions(["Please drill a hole."]) for u in ins.units])
['DrillHole']
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.naive_bayes import BernoulliNB
from sklearn.svm import LinearSVC

from exeplan.annotation.features import FEATURE_NAMES, UnitVectorizer
from exeplan.annotation.parsing import Unit
from exeplan.modelfiles import check_finite, model_file, read_model_json
from exeplan.vocabulary import LABELS
from exeplan.workspace import atomic_write_json

FORMAT = "exeplan.subgoal-detector/1"


def check_detector_dict(d: dict[str, Any]) -> None:
    """Raise ``ValueError`` unless ``d`` is a detector of this :data:`FORMAT` with consistent shapes.

    One row of weights and one intercept per class, one name per feature, and every stored index a
    feature's: a file that breaks any of these would fail (or, worse, predict) far from its cause.
    """
    if d.get("format") != FORMAT:
        raise ValueError(f"not a sub-goal detector file (format {d.get('format')!r}, expected {FORMAT!r})")
    n_classes, n_features = len(d["classes"]), int(d["n_features"])
    if n_classes < 2 or len(d["coef"]) != n_classes or len(d["intercept"]) != n_classes:
        raise ValueError(f"wrong shape: {n_classes} classes, {len(d['coef'])} weight rows, "
                         f"{len(d['intercept'])} intercepts (one row and one intercept per class, at least 2)")
    if len(d["feature_names"]) != n_features:
        raise ValueError(f"wrong shape: {len(d['feature_names'])} feature names for n_features {n_features}")
    for r, row in enumerate(d["coef"]):
        index, value = row["index"], row["value"]
        if len(index) != len(value) or any(not isinstance(j, int) or not 0 <= j < n_features for j in index):
            raise ValueError(f"wrong shape: coef[{r}] has {len(index)} indices for {len(value)} values, "
                             f"or an index outside 0..{n_features - 1}")


def make_classifier(classifier: str, C: float = 1.0, alpha: float = 0.1) -> Any:
    """The scikit-learn estimator behind a detector (``"svm"``: linear SVM, ``"nb"``: Bernoulli NB)."""
    if classifier == "svm":
        # One-vs-rest hinge-loss SVM (eq. 1 of the paper per class); dual solver: few samples, many features.
        # A fixed random_state: the dual coordinate descent visits samples in a random order, and with
        # collinear features (KW=x and KWpos=x/VB) the optimum's weights are not unique, so an unseeded
        # solver gave each process another detector (weights apart by up to 1.0 in the nonTC space).
        return LinearSVC(C=C, loss="hinge", dual=True, max_iter=20000, tol=1e-5, random_state=0)
    if classifier == "nb":
        return BernoulliNB(alpha=alpha)
    raise ValueError(f"classifier must be 'svm' or 'nb', not {classifier!r}")


def linear_parameters(model: Any, n_classes: int) -> tuple[np.ndarray, np.ndarray]:
    """``(W, b)`` with one row per class such that the decision is ``X @ W.T + b``."""
    if isinstance(model, BernoulliNB):
        # log P(x|y) = sum_j x_j log p_yj + (1 - x_j) log(1 - p_yj): linear in x.
        log_p = np.asarray(model.feature_log_prob_)
        log_not_p = np.log1p(-np.exp(log_p))
        return log_p - log_not_p, np.asarray(model.class_log_prior_) + log_not_p.sum(axis=1)
    coef = np.asarray(model.coef_)
    intercept = np.atleast_1d(np.asarray(model.intercept_, dtype=float))
    if n_classes == 2 and coef.shape[0] == 1:  # binary sklearn models keep one row for classes_[1]
        coef = np.vstack([-coef[0], coef[0]])
        intercept = np.array([-intercept[0], intercept[0]])
    return coef, intercept


class SubgoalDetector(ClassifierMixin, BaseEstimator):
    """Classifies units (clauses) into sub-goals or ``Other``.

    Parameters
    ----------
    classifier : {"svm", "nb"}
        Linear SVM (the paper's smSVM) or Bernoulli Naive Bayes (the paper's NB baseline; module docstring).
    features : {"tc", "nontc"}
        Task-centered or keyword-only feature space (:mod:`exeplan.annotation.features`).
    C : float
        SVM trade-off between margin and errors (eq. 1).
    alpha : float
        NB additive smoothing.

    Attributes
    ----------
    classes_ : ndarray of str
    vectorizer_ : UnitVectorizer
    coef_ : ndarray of shape (n_classes, n_features)
    intercept_ : ndarray of shape (n_classes,)
    feature_names_ : ndarray of str
    """

    def __init__(self, classifier: str = "svm", features: str = "tc", C: float = 1.0, alpha: float = 0.1) -> None:
        self.classifier = classifier
        self.features = features
        self.C = C
        self.alpha = alpha

    # -- learning --
    def fit(self, units: Sequence[Unit], labels: Sequence[str]) -> SubgoalDetector:
        """Learn from units and their labels (members of :data:`exeplan.vocabulary.LABELS`)."""
        units = list(units)
        labels = [str(y) for y in labels]
        if len(units) != len(labels):
            raise ValueError("units and labels differ in length")
        bad = sorted(set(labels) - set(LABELS))
        if bad:
            raise ValueError(f"unknown labels {bad}; expected some of {LABELS}")
        vec = UnitVectorizer(self.features).fit(units)
        return self.fit_vectors(vec, vec.transform(units), labels)

    def fit_vectors(self, vectorizer: UnitVectorizer, X: sp.spmatrix, labels: Sequence[str]) -> SubgoalDetector:
        """Fit on vectors already made by ``vectorizer`` (used by self-training, which vectorises once)."""
        y = np.asarray(labels, dtype=object)
        classes = np.array(sorted(set(y)), dtype=object)
        if len(classes) < 2:
            raise ValueError("fit needs at least two different labels")
        return self.set_model(vectorizer, make_classifier(self.classifier, self.C, self.alpha).fit(X, y))

    def set_model(self, vectorizer: UnitVectorizer, model: Any) -> SubgoalDetector:
        """Take the linear form of a fitted linear ``model`` over ``vectorizer``'s features as this detector's.

        The way in for a model fitted elsewhere: self-training's final estimator, for one.
        """
        self.vectorizer_ = vectorizer
        self.classes_ = np.asarray(model.classes_, dtype=object)
        self.coef_, self.intercept_ = linear_parameters(model, len(self.classes_))
        self.feature_names_ = np.asarray(vectorizer.get_feature_names_out(), dtype=object)
        return self

    # -- prediction --
    def _check(self) -> None:
        if not hasattr(self, "coef_"):
            raise RuntimeError("this SubgoalDetector is not fitted yet; call fit or load")

    def decision_vectors(self, X: sp.spmatrix) -> np.ndarray:
        """Scores of vectors made by ``vectorizer_``, shape ``(n, n_classes)``."""
        self._check()
        return np.asarray(X @ self.coef_.T) + self.intercept_

    def decision_function(self, units: Sequence[Unit]) -> np.ndarray:
        """Per-class scores of the units, shape ``(n_units, n_classes)``, columns in ``classes_`` order.

        For the SVM these are the one-vs-rest margins ``w_c . x + b_c``; for NB the joint
        log-likelihoods ``log P(x, c)`` (up to a per-unit constant).
        """
        self._check()
        units = list(units)
        if not units:
            return np.zeros((0, len(self.classes_)))
        return self.decision_vectors(self.vectorizer_.transform(units))

    def predict(self, units: Sequence[Unit]) -> list[str]:
        """The label of each unit (a sub-goal name or ``"Other"``)."""
        scores = self.decision_function(units)
        return [str(self.classes_[k]) for k in np.argmax(scores, axis=1)] if len(scores) else []

    def margin(self, units: Sequence[Unit]) -> np.ndarray:
        """Difference between the best and second-best class score (small = uncertain)."""
        s = np.sort(self.decision_function(units), axis=1)
        return s[:, -1] - s[:, -2]

    # -- inspection --
    def top_features(self, label: str, k: int = 20) -> list[tuple[str, float]]:
        """The ``k`` features that most favour ``label`` (the paper's Fig. 7).

        For the SVM: the largest weights of the class's hyperplane. For NB: the largest log-ratio
        ``w_label - mean_c w_c`` of the weights ``log(p / (1 - p))`` (how much more its presence favours the
        label).
        Returns ``[(feature name, weight)]``, strongest first.
        """
        self._check()
        rows = list(self.classes_)
        if label not in rows:
            raise ValueError(f"{label!r} is not one of the classes {rows}")
        w = self.coef_[rows.index(label)]
        if self.classifier == "nb":
            w = w - self.coef_.mean(axis=0)
        order = np.argsort(-w, kind="stable")[:k]
        return [(str(self.feature_names_[j]), float(w[j])) for j in order]

    @staticmethod
    def feature_type(name: str) -> str:
        """The readable name of a feature's type, e.g. ``"keyword dependency"`` for ``KWD=clean+dust``."""
        return FEATURE_NAMES.get(name.split("=", 1)[0], name.split("=", 1)[0])

    # -- persistence --
    def to_dict(self) -> dict[str, Any]:
        self._check()
        nz = [np.flatnonzero(row).tolist() for row in self.coef_]
        return {
            "format": FORMAT,
            "params": self.get_params(),
            "classes": [str(c) for c in self.classes_],
            "feature_names": [str(f) for f in self.feature_names_],
            "intercept": [float(b) for b in self.intercept_],
            # Sparse rows for the SVM (most weights are 0); NB rows are dense but small.
            "coef": [{"index": idx, "value": [float(row[j]) for j in idx]} for idx, row in zip(nz, self.coef_,
                                                                                                strict=True)],
            "n_features": int(self.coef_.shape[1]),
        }

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the detector as JSON (atomically). Returns the path."""
        return atomic_write_json(path, self.to_dict())

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SubgoalDetector:
        check_detector_dict(d)
        det = cls(**d["params"])
        names = list(d["feature_names"])
        coef = np.zeros((len(d["classes"]), int(d["n_features"])))
        for r, row in enumerate(d["coef"]):
            coef[r, row["index"]] = row["value"]
        vec = UnitVectorizer(det.features)
        from sklearn.feature_extraction import DictVectorizer

        dv = DictVectorizer(dtype=np.float64, sort=True)
        dv.feature_names_ = names
        dv.vocabulary_ = {n: i for i, n in enumerate(names)}
        vec.vectorizer_ = dv
        det.vectorizer_ = vec
        det.classes_ = np.asarray(d["classes"], dtype=object)
        det.coef_ = coef
        det.intercept_ = np.asarray(d["intercept"], dtype=float)
        det.feature_names_ = np.asarray(names, dtype=object)
        return det

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SubgoalDetector:
        """Read a detector written by :meth:`save` (plain JSON; no code is run).

        Raises :class:`~exeplan.modelfiles.ModelError`, naming the file, if it is unreadable, truncated, of
        another format, of the wrong shape or holds a non-finite weight.
        """
        data = read_model_json(path)
        with model_file(path):
            det = cls.from_dict(data)
        check_finite(det.intercept_, path, "intercept")
        check_finite(det.coef_.ravel(), path, "coef")
        return det
