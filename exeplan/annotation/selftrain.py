"""Semi-supervised labelling: the paper's Algorithm 1 (self-training of a multi-class linear SVM).

Algorithm 1: train ``h`` on the labelled seeds; for each unlabelled unit in turn, label it with
``argmax h(z)``, add it to the training set and retrain ``h``; report the test precision.
:class:`SelfTraining` is that algorithm as a scikit-learn meta-estimator around a base estimator
object; :func:`self_train` runs it on seed / pool / test vectors and returns the learning curve.
Its modes:

``mode="faithful"``
    exactly that: one retraining from scratch (a clone of the base estimator) per added unit.
``mode="fast"``
    the same labels without the useless work. For a hinge-loss SVM (scikit-learn's ``LinearSVC`` with
    ``loss="hinge"``, or :class:`~exeplan.annotation.linear_svm.WarmLinearSVC`), a retraining is skipped
    when the unit just labelled already lies outside every one-vs-rest margin (``t_c (w_c . x + b_c) >= 1``
    for all classes ``c``, ``t_c = +1`` for its label and ``-1`` otherwise): its hinge loss is zero at the
    current optimum, the new objective equals the old one there and is nowhere smaller, so the old
    hyperplanes stay optimal -- the faithful fit would return them again (up to solver tolerance). A
    base estimator with ``warm_start`` (``WarmLinearSVC``) starts each retraining from the previous dual
    solution, the new unit's dual variable at 0: the same optimum, found in a few coordinate steps.
    For a count-based Naive Bayes, adding a unit adds its counts, which ``partial_fit`` does exactly.
``mode="batch"``
    a cheaper approximation: each round labels the whole remaining pool and adds the
    ``batch_fraction`` most confident units (largest score gap), then retrains.

The learning curve (test precision after every ``eval_every`` additions) is returned and logged to
MLflow as a metric series. "Precision" is the paper's: the proportion of correctly predicted labels
among all predicted test labels; the macro precision over the four labels is logged beside it.

Examples
--------
>>> import numpy as np, scipy.sparse as sp
>>> from exeplan.annotation.linear_svm import WarmLinearSVC
>>> rng = np.random.default_rng(0)
>>> X = sp.csr_matrix(np.eye(4)[rng.integers(0, 4, 60)])
>>> y = np.array(["CleanSpot", "DrillHole", "InstallScrew", "Other"])[X.indices]
>>> res = self_train(X[:8], y[:8], X[8:50], X[50:], y[50:], WarmLinearSVC(), mode="fast", eval_every=10)
>>> res.curve[-1], float((res.labels == y[8:50]).mean())
((42, 1.0), 1.0)
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp
from sklearn.base import BaseEstimator, MetaEstimatorMixin, clone
from sklearn.naive_bayes import BernoulliNB, CategoricalNB, ComplementNB, MultinomialNB
from sklearn.svm import LinearSVC

from exeplan.annotation.detector import linear_parameters
from exeplan.annotation.linear_svm import WarmLinearSVC
from exeplan.vocabulary import LABELS

MODES: tuple[str, ...] = ("faithful", "fast", "batch")
#: The label of a row that has none yet (the pool of :meth:`SelfTraining.fit`).
UNLABELLED = ""
#: Naive Bayes models whose ``partial_fit`` adds counts: the same model as a refit on all the data.
_COUNTING_NB = (BernoulliNB, MultinomialNB, ComplementNB, CategoricalNB)


def _kind(estimator: Any) -> str:
    """How ``fast`` mode may update ``estimator``: ``"svm"`` (margin skip), ``"nb"`` (partial_fit)."""
    if isinstance(estimator, WarmLinearSVC) or (isinstance(estimator, LinearSVC) and estimator.loss == "hinge"):
        return "svm"
    if isinstance(estimator, _COUNTING_NB):
        return "nb"
    raise ValueError(f"mode='fast' needs a hinge-loss linear SVM (WarmLinearSVC, LinearSVC(loss='hinge')) or a "
                     f"counting Naive Bayes, not {type(estimator).__name__}: use mode='faithful'")


class SelfTraining(MetaEstimatorMixin, BaseEstimator):
    """Algorithm 1 around a linear base estimator: label the unlabelled rows one at a time, in row order.

    Parameters
    ----------
    estimator : estimator object
        A linear classifier (``coef_``/``intercept_``, e.g. :class:`~exeplan.annotation.linear_svm.WarmLinearSVC`,
        ``LinearSVC``, ``BernoulliNB``); it is cloned, never changed.
    mode : {"faithful", "fast", "batch"}
        See the module docstring.
    eval_every : int
        ``callback`` after every ``eval_every`` additions (and after 0 and the last one).
    batch_fraction : float
        ``batch`` mode: share of the initial pool added per round.
    callback : callable, optional
        ``callback(n_added, model)`` with ``model`` the current fitted estimator (e.g. scoring a test set).
    progress : callable, optional
        ``progress(n)`` after every ``n`` additions (a progress bar's ``update``).

    Attributes
    ----------
    estimator_ : the final fitted estimator
    classes_ : ndarray
    transduction_ : ndarray
        The label of every row: the given ones, and those assigned to the unlabelled rows.
    labeled_iter_ : ndarray of int
        0 for the rows labelled at the start, ``k`` for the ``k``-th row added (as scikit-learn's).
    order_ : ndarray of int
        The unlabelled rows' indices in the order they were added.
    n_fits_ : int
        How many times an estimator was fitted (or updated by ``partial_fit``), the seed fit included.
    """

    def __init__(self, estimator: Any, *, mode: str = "fast", eval_every: int = 100, batch_fraction: float = 0.1,
                 callback: Callable[[int, Any], None] | None = None,
                 progress: Callable[[int], None] | None = None) -> None:
        self.estimator = estimator
        self.mode = mode  # checked in fit, not here: scikit-learn's set_params and clone skip __init__'s checks
        self.eval_every = eval_every
        self.batch_fraction = batch_fraction
        self.callback = callback
        self.progress = progress

    # -- fitting --
    def fit(self, X: Any, y: Sequence[Any]) -> SelfTraining:
        """Self-train on ``X``; rows whose ``y`` is :data:`UNLABELLED` (``""``) are the pool, added in row order."""
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, not {self.mode!r}")
        if self.eval_every < 1:
            raise ValueError(f"eval_every must be at least 1, not {self.eval_every}")
        X = sp.csr_matrix(X)
        y = np.asarray(y, dtype=object)
        if X.shape[0] != len(y):
            raise ValueError(f"X has {X.shape[0]} rows but y has {len(y)} labels")
        pool = np.flatnonzero(y == UNLABELLED)
        seed = np.flatnonzero(y != UNLABELLED)
        self.classes_ = np.array(sorted(set(y[seed])), dtype=object)
        if len(self.classes_) < 2:
            raise ValueError("the labelled rows need at least two different labels")
        self.transduction_ = y.copy()
        self.labeled_iter_ = np.where(y == UNLABELLED, -1, 0)
        self.n_fits_ = 0
        # The training set grows by appending rows: its rows in order are the seeds, then the added units.
        rows = np.concatenate([seed, pool])
        X_train = X[rows]
        y_train = y[rows].copy()
        n_seed = len(seed)
        if self.mode == "batch":
            self._batch(X_train, y_train, n_seed, pool)
        elif self.mode == "fast" and _kind(self.estimator) == "nb":
            self._counting(X_train, y_train, n_seed, pool)
        else:
            self._one_by_one(X_train, y_train, n_seed, pool)
        return self

    def _fit(self, model: Any, X: sp.csr_matrix, y: np.ndarray) -> Any:
        self.n_fits_ += 1
        return model.fit(X, y.astype(str))

    def _point(self, n_added: int, model: Any, total: int) -> None:
        if self.callback is not None and (n_added % self.eval_every == 0 or n_added == total):
            self.callback(n_added, model)

    def _tick(self, n: int = 1) -> None:
        if self.progress is not None:
            self.progress(n)

    def _one_by_one(self, X: sp.csr_matrix, y: np.ndarray, n_seed: int, pool: np.ndarray) -> None:
        fast = self.mode == "fast"
        warm = fast and "warm_start" in self.estimator.get_params()
        model = clone(self.estimator)
        if warm:
            model.set_params(warm_start=True)  # one model, each fit from the previous dual solution
        model = self._fit(model, X[:n_seed], y[:n_seed])
        W, b = _linear(model, self.classes_)
        self._point(0, model, len(pool))
        indptr, indices, data = X.indptr, X.indices, X.data
        k_all = np.arange(len(self.classes_))
        for i in range(len(pool)):
            r = n_seed + i
            lo, hi = indptr[r], indptr[r + 1]
            s = W[:, indices[lo:hi]] @ data[lo:hi] + b  # one row's scores, straight from the CSR arrays
            k = int(np.argmax(s))
            y[r] = self.classes_[k]
            self.transduction_[pool[i]] = y[r]
            self.labeled_iter_[pool[i]] = i + 1
            refit = True
            if fast:
                t = np.where(k_all == k, 1.0, -1.0)
                # Zero hinge loss for every one-vs-rest problem: the optimum does not move.
                refit = bool(np.any(t * s < 1.0 - 1e-9))
            if refit:
                model = self._fit(model if warm else clone(self.estimator), X[: r + 1], y[: r + 1])
                W, b = _linear(model, self.classes_)
            self._tick()
            self._point(i + 1, model, len(pool))
        self.estimator_ = model
        self.order_ = pool

    def _counting(self, X: sp.csr_matrix, y: np.ndarray, n_seed: int, pool: np.ndarray) -> None:
        # Adding a unit adds its counts: partial_fit is the faithful retraining, exactly.
        model = clone(self.estimator)
        model.partial_fit(X[:n_seed], y[:n_seed].astype(str), classes=self.classes_.astype(str))
        self.n_fits_ = 1
        self._point(0, model, len(pool))
        for i in range(len(pool)):
            r = n_seed + i
            W, b = _linear(model, self.classes_)
            s = np.asarray(X[r] @ W.T).ravel() + b
            y[r] = self.classes_[int(np.argmax(s))]
            self.transduction_[pool[i]] = y[r]
            self.labeled_iter_[pool[i]] = i + 1
            model.partial_fit(X[r], [str(y[r])])
            self._tick()
            self._point(i + 1, model, len(pool))
        self.estimator_ = model
        self.order_ = pool

    def _batch(self, X: sp.csr_matrix, y: np.ndarray, n_seed: int, pool: np.ndarray) -> None:
        model = self._fit(clone(self.estimator), X[:n_seed], y[:n_seed])
        self._point(0, model, len(pool))
        remaining = np.arange(len(pool))
        added: list[int] = []
        step = max(1, int(np.ceil(self.batch_fraction * len(pool))))
        next_eval = self.eval_every
        X_pool = X[n_seed:]
        labels = np.empty(len(pool), dtype=object)
        while len(remaining):
            W, b = _linear(model, self.classes_)
            s = np.asarray(X_pool[remaining] @ W.T) + b
            top2 = np.sort(s, axis=1)[:, -2:]
            gap = top2[:, 1] - top2[:, 0]
            pick_at = np.argsort(-gap, kind="stable")[:step]
            pick = remaining[pick_at]
            labels[pick] = self.classes_[np.argmax(s[pick_at], axis=1)]
            for j in pick:
                added.append(int(j))
                self.transduction_[pool[j]] = labels[j]
                self.labeled_iter_[pool[j]] = len(added)
            remaining = np.setdiff1d(remaining, pick, assume_unique=True)
            idx = np.asarray(added)
            model = self._fit(clone(self.estimator), sp.vstack([X[:n_seed], X_pool[idx]]).tocsr(),
                              np.concatenate([y[:n_seed], labels[idx]]))
            self._tick(len(pick))
            if self.callback is not None and (len(added) >= next_eval or not len(remaining)):
                self.callback(len(added), model)
                next_eval = (len(added) // self.eval_every + 1) * self.eval_every
        self.estimator_ = model
        self.order_ = pool[np.asarray(added, dtype=int)]

    # -- prediction --
    def decision_function(self, X: Any) -> np.ndarray:
        """Per-class scores ``X @ W.T + b`` of the final model, columns in ``classes_`` order."""
        W, b = _linear(self.estimator_, self.classes_)
        return np.asarray(sp.csr_matrix(X) @ W.T) + b

    def predict(self, X: Any) -> np.ndarray:
        return self.classes_[np.argmax(self.decision_function(X), axis=1)]


def _linear(model: Any, classes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(W, b)`` of a fitted linear model, one row per class of ``classes``."""
    if [str(c) for c in model.classes_] != [str(c) for c in classes]:
        raise ValueError(f"the model's classes {list(model.classes_)} are not {list(classes)}")
    return linear_parameters(model, len(classes))


@dataclass(frozen=True)
class SelfTrainResult:
    """What one self-training run produced.

    ``labels`` are the labels assigned to the unlabelled units (in pool order); ``order`` is the order
    in which they were added; ``curve`` is ``[(n_added, test precision)]``; ``macro_curve`` the same
    with macro precision; ``model`` the final fitted base estimator and ``coef``/``intercept``/``classes``
    its linear form.
    """

    labels: np.ndarray
    order: np.ndarray
    curve: list[tuple[int, float]]
    macro_curve: list[tuple[int, float]]
    n_fits: int
    seconds: float
    coef: np.ndarray = field(repr=False)
    intercept: np.ndarray = field(repr=False)
    classes: np.ndarray = field(repr=False)
    model: Any = field(repr=False, default=None)

    @property
    def final_precision(self) -> float:
        return self.curve[-1][1] if self.curve else float("nan")


def precision_scores(y_true: Sequence[str], y_pred: Sequence[str]) -> tuple[float, float]:
    """``(share of correct predictions, macro precision over the labels that were predicted)``.

    >>> precision_scores(["DrillHole", "Other"], ["DrillHole", "DrillHole"])
    (0.5, 0.5)
    """
    t = np.asarray(y_true, dtype=object)
    p = np.asarray(y_pred, dtype=object)
    if len(t) == 0:
        return float("nan"), float("nan")
    acc = float((t == p).mean())
    per = [float((t[p == c] == c).mean()) for c in LABELS if (p == c).any()]
    return acc, float(np.mean(per)) if per else float("nan")


def self_train(X_seed: Any, y_seed: Sequence[str], X_pool: Any, X_test: Any, y_test: Sequence[str],
               estimator: Any, *, mode: str = "faithful", eval_every: int = 100, batch_fraction: float = 0.1,
               on_point: Callable[[int, float, float], None] | None = None,
               progress: Callable[[int], None] | None = None) -> SelfTrainResult:
    """Run Algorithm 1 (:class:`SelfTraining`) on vectors and score the test units along the way.

    Parameters
    ----------
    X_seed, y_seed : the labelled seeds (every class that may be predicted must occur).
    X_pool : the unlabelled units, added in row order (shuffle before calling for a random order).
    X_test, y_test : the labelled test units.
    estimator : the base estimator object (e.g. ``WarmLinearSVC(C=1.0)``, ``LinearSVC(...)``, ``BernoulliNB()``).
    mode : {"faithful", "fast", "batch"}
    eval_every : int
        Evaluate the test precision after every ``eval_every`` additions (and at 0 and the end).
    batch_fraction : float
        ``batch`` mode: share of the initial pool added per round.
    on_point : callable, optional
        ``on_point(n_added, precision, macro_precision)`` at every evaluation (e.g. MLflow logging).
    progress : callable, optional
        ``progress(n)`` after ``n`` more units are added.

    Returns
    -------
    SelfTrainResult
    """
    t0 = time.perf_counter()
    X_seed, X_pool, X_test = (sp.csr_matrix(m) for m in (X_seed, X_pool, X_test))
    y_test = np.asarray(y_test, dtype=object)
    curve: list[tuple[int, float]] = []
    macro: list[tuple[int, float]] = []
    classes = np.array(sorted(set(np.asarray(y_seed, dtype=object))), dtype=object)

    def evaluate(n_added: int, model: Any) -> None:
        if X_test.shape[0] == 0:
            return
        W, b = _linear(model, classes)
        acc, mac = precision_scores(y_test, classes[np.argmax(np.asarray(X_test @ W.T) + b, axis=1)])
        curve.append((n_added, acc))
        macro.append((n_added, mac))
        if on_point is not None:
            on_point(n_added, acc, mac)

    st = SelfTraining(estimator, mode=mode, eval_every=eval_every, batch_fraction=batch_fraction,
                      callback=evaluate, progress=progress)
    y = np.concatenate([np.asarray(y_seed, dtype=object), np.full(X_pool.shape[0], UNLABELLED, dtype=object)])
    if (y[: X_seed.shape[0]] == UNLABELLED).any():
        raise ValueError("a seed has no label")
    st.fit(sp.vstack([X_seed, X_pool]).tocsr(), y)
    n_seed = X_seed.shape[0]
    W, b = _linear(st.estimator_, st.classes_)
    return SelfTrainResult(labels=st.transduction_[n_seed:], order=st.order_ - n_seed, curve=curve, macro_curve=macro,
                           n_fits=st.n_fits_, seconds=time.perf_counter() - t0, coef=W, intercept=b,
                           classes=st.classes_, model=st.estimator_)


def stratified_sample(labels: Sequence[str], n: int, rng: np.random.Generator, min_per_class: int = 3,
                      exclude: Sequence[int] = ()) -> np.ndarray:
    """Indices of ``n`` items, every label represented (at least ``min_per_class`` where possible),
    the rest in proportion to the labels' shares.

    >>> lab = ["Other"] * 80 + ["DrillHole"] * 10 + ["CleanSpot"] * 5 + ["InstallScrew"] * 5
    >>> idx = stratified_sample(lab, 20, np.random.default_rng(0))
    >>> sorted({lab[i] for i in idx}), len(idx)
    (['CleanSpot', 'DrillHole', 'InstallScrew', 'Other'], 20)
    """
    lab = np.asarray(labels, dtype=object)
    excluded = set(int(i) for i in exclude)
    avail = {c: np.array([i for i in np.flatnonzero(lab == c) if i not in excluded]) for c in sorted(set(lab))}
    avail = {c: v for c, v in avail.items() if len(v)}
    total = sum(len(v) for v in avail.values())
    if n > total:
        raise ValueError(f"asked for {n} items but only {total} are available")
    quota = {c: min(len(v), max(min_per_class, round(n * len(v) / total))) for c, v in avail.items()}
    # Adjust to exactly n: trim the largest quotas, or top up where items remain.
    while sum(quota.values()) > n:
        c = max(quota, key=lambda k: (quota[k], k))
        quota[c] -= 1
    while sum(quota.values()) < n:
        c = max((k for k in quota if quota[k] < len(avail[k])), key=lambda k: (len(avail[k]) - quota[k], k))
        quota[c] += 1
    chosen = [rng.choice(avail[c], size=quota[c], replace=False) for c in sorted(quota)]
    out = np.concatenate(chosen)
    rng.shuffle(out)
    return out
