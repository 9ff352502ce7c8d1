"""Semi-supervised labelling: the paper's Algorithm 1 (self-training of a multi-class linear SVM).

Algorithm 1: train ``h`` on the labelled seeds; for each unlabelled unit in turn, label it with
``argmax h(z)``, add it to the training set and retrain ``h``; report the test precision. Here:

``mode="faithful"``
    exactly that: one retraining per added unit (``n_unlabelled`` fits).
``mode="fast"``
    the same labels without the useless fits. For the SVM, a retraining is skipped when the unit just
    labelled already lies outside every one-vs-rest margin (``t_c (w_c . x + b_c) >= 1`` for all
    classes ``c``, ``t_c = +1`` for its label and ``-1`` otherwise): its hinge loss is zero at the
    current optimum, the new objective equals the old one there and is nowhere smaller, so the old
    hyperplanes stay optimal -- the faithful fit would return them again (up to solver tolerance).
    For Naive Bayes, adding a unit adds its counts, which ``partial_fit`` does exactly.
``mode="batch"``
    a cheaper approximation: each round labels the whole remaining pool and adds the
    ``batch_fraction`` most confident units (largest score gap), then retrains.

The learning curve (test precision after every ``eval_every`` additions) is returned and logged to
MLflow as a metric series. "Precision" is the paper's: the proportion of correctly predicted labels
among all predicted test labels; the macro precision over the four labels is logged beside it.

Examples
--------
>>> import numpy as np, scipy.sparse as sp
>>> rng = np.random.default_rng(0)
>>> X = sp.csr_matrix(np.eye(4)[rng.integers(0, 4, 60)])
>>> y = np.array(["CleanSpot", "DrillHole", "InstallScrew", "Other"])[X.indices]
>>> res = self_train(X[:8], y[:8], X[8:50], X[50:], y[50:], mode="fast", eval_every=10)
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

from exeplan.annotation.detector import linear_parameters, make_classifier
from exeplan.vocabulary import LABELS

MODES: tuple[str, ...] = ("faithful", "fast", "batch")


@dataclass(frozen=True)
class SelfTrainResult:
    """What one self-training run produced.

    ``labels`` are the labels assigned to the unlabelled units (in pool order); ``order`` is the order
    in which they were added; ``curve`` is ``[(n_added, test precision)]``; ``macro_curve`` the same
    with macro precision; ``coef``/``intercept``/``classes`` the final linear model.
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


class _Linear:
    """A fitted linear model ``X @ W.T + b`` over fixed classes."""

    def __init__(self, model: Any, classes: np.ndarray) -> None:
        self.model = model
        self.classes = classes
        self.W, self.b = linear_parameters(model, len(classes))

    def scores(self, X: sp.spmatrix) -> np.ndarray:
        return np.asarray(X @ self.W.T) + self.b

    def predict(self, X: sp.spmatrix) -> np.ndarray:
        return self.classes[np.argmax(self.scores(X), axis=1)]


def self_train(X_seed: sp.spmatrix, y_seed: Sequence[str], X_pool: sp.spmatrix, X_test: sp.spmatrix,
               y_test: Sequence[str], *, classifier: str = "svm", C: float = 1.0, alpha: float = 0.1,
               mode: str = "faithful", eval_every: int = 100, batch_fraction: float = 0.1,
               on_point: Callable[[int, float, float], None] | None = None) -> SelfTrainResult:
    """Run Algorithm 1 on vectors.

    Parameters
    ----------
    X_seed, y_seed : the labelled seeds (every class that may be predicted must occur).
    X_pool : the unlabelled units, added in row order (shuffle before calling for a random order).
    X_test, y_test : the labelled test units.
    classifier : {"svm", "nb"}
    mode : {"faithful", "fast", "batch"}
    eval_every : int
        Evaluate the test precision after every ``eval_every`` additions (and at 0 and the end).
    batch_fraction : float
        ``batch`` mode: share of the initial pool added per round.
    on_point : callable, optional
        ``on_point(n_added, precision, macro_precision)`` at every evaluation (e.g. MLflow logging).

    Returns
    -------
    SelfTrainResult
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
    t0 = time.perf_counter()
    X_seed, X_pool, X_test = (sp.csr_matrix(m) for m in (X_seed, X_pool, X_test))
    y_seed = np.asarray(y_seed, dtype=object)
    y_test = np.asarray(y_test, dtype=object)
    classes = np.array(sorted(set(y_seed)), dtype=object)
    n_pool = X_pool.shape[0]
    curve: list[tuple[int, float]] = []
    macro: list[tuple[int, float]] = []
    n_fits = 0

    def fit(X: sp.spmatrix, y: np.ndarray) -> _Linear:
        nonlocal n_fits
        n_fits += 1
        m = make_classifier(classifier, C, alpha).fit(X, y)
        return _Linear(m, np.asarray(m.classes_, dtype=object))

    def evaluate(n_added: int, h: _Linear) -> None:
        if X_test.shape[0] == 0:
            return
        acc, mac = precision_scores(y_test, h.predict(X_test))
        curve.append((n_added, acc))
        macro.append((n_added, mac))
        if on_point is not None:
            on_point(n_added, acc, mac)

    labels = np.empty(n_pool, dtype=object)
    order = np.arange(n_pool)
    h = fit(X_seed, y_seed)
    evaluate(0, h)

    if mode == "batch":
        remaining = np.arange(n_pool)
        added: list[int] = []
        step = max(1, int(np.ceil(batch_fraction * n_pool)))
        next_eval = eval_every
        while len(remaining):
            s = h.scores(X_pool[remaining])
            top2 = np.sort(s, axis=1)[:, -2:]
            gap = top2[:, 1] - top2[:, 0]
            pick = remaining[np.argsort(-gap, kind="stable")[:step]]
            labels[pick] = h.classes[np.argmax(h.scores(X_pool[pick]), axis=1)]
            added.extend(pick.tolist())
            remaining = np.setdiff1d(remaining, pick, assume_unique=True)
            idx = np.asarray(added)
            h = fit(sp.vstack([X_seed, X_pool[idx]]), np.concatenate([y_seed, labels[idx]]))
            if len(added) >= next_eval or not len(remaining):
                evaluate(len(added), h)
                next_eval = (len(added) // eval_every + 1) * eval_every
        order = np.asarray(added)
    elif classifier == "nb" and mode == "fast":
        # Adding a unit adds its counts: partial_fit is the faithful retraining, exactly.
        m = make_classifier("nb", alpha=alpha)
        m.partial_fit(X_seed, y_seed, classes=classes)
        n_fits = 1
        for i in range(n_pool):
            h = _Linear(m, classes)
            labels[i] = h.predict(X_pool[i])[0]
            m.partial_fit(X_pool[i], [labels[i]])
            if (i + 1) % eval_every == 0 or i + 1 == n_pool:
                evaluate(i + 1, _Linear(m, classes))
        h = _Linear(m, classes)
    else:
        rows: list[sp.spmatrix] = [X_seed]
        ys: list[np.ndarray] = [y_seed]
        for i in range(n_pool):
            x = X_pool[i]
            s = h.scores(x)[0]
            k = int(np.argmax(s))
            labels[i] = h.classes[k]
            rows.append(x)
            ys.append(np.array([labels[i]], dtype=object))
            refit = True
            if mode == "fast" and classifier == "svm":
                t = np.where(np.arange(len(h.classes)) == k, 1.0, -1.0)
                # Zero hinge loss for every one-vs-rest problem: the optimum does not move.
                refit = bool(np.any(t * s < 1.0 - 1e-9))
            if refit:
                h = fit(sp.vstack(rows), np.concatenate(ys))
                rows, ys = [sp.vstack(rows)], [np.concatenate(ys)]
            if (i + 1) % eval_every == 0 or i + 1 == n_pool:
                evaluate(i + 1, h)
    return SelfTrainResult(labels=labels, order=order, curve=curve, macro_curve=macro, n_fits=n_fits,
                           seconds=time.perf_counter() - t0, coef=h.W, intercept=h.b, classes=h.classes)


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
