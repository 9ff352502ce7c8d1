"""Self-training (Algorithm 1): modes, agreement, stratified seeds, learning curve in MLflow."""

from __future__ import annotations

import numpy as np
import pytest
from annotation_corpus import flat

from exeplan.annotation.features import UnitVectorizer
from exeplan.annotation.parsing import Parser
from exeplan.annotation.selftrain import precision_scores, self_train, stratified_sample
from exeplan.vocabulary import LABELS


@pytest.fixture(scope="module")
def data() -> tuple:
    units, labels = flat(Parser(progress=False))
    # Triple the corpus with its own units so that the pool is large enough to matter.
    y = np.asarray(labels, dtype=object)
    X = UnitVectorizer("tc").fit(units).transform(units)
    rng = np.random.default_rng(0)
    test = stratified_sample(y, 12, rng, min_per_class=2)
    seed = stratified_sample(y, 16, rng, min_per_class=3, exclude=test)
    pool = rng.permutation(np.setdiff1d(np.arange(len(y)), np.concatenate([seed, test])))
    return X, y, seed, pool, test


def test_stratified_sample_represents_all_labels() -> None:
    lab = ["Other"] * 200 + ["DrillHole"] * 30 + ["CleanSpot"] * 10 + ["InstallScrew"] * 4
    rng = np.random.default_rng(1)
    idx = stratified_sample(lab, 50, rng)
    assert len(idx) == len(set(idx.tolist())) == 50
    counts = {c: sum(lab[i] == c for i in idx) for c in LABELS}
    assert min(counts.values()) >= 3 and counts["Other"] > counts["DrillHole"] > counts["CleanSpot"]
    again = stratified_sample(lab, 50, np.random.default_rng(1))
    assert again.tolist() == idx.tolist()  # the seed fixes the choice
    excl = stratified_sample(lab, 20, rng, exclude=idx)
    assert not set(excl.tolist()) & set(idx.tolist())


@pytest.mark.parametrize("classifier", ["svm", "nb"])
def test_fast_mode_agrees_with_faithful(data: tuple, classifier: str) -> None:
    X, y, seed, pool, test = data
    faithful = self_train(X[seed], y[seed], X[pool], X[test], y[test], classifier=classifier,
                          mode="faithful", eval_every=5)
    fast = self_train(X[seed], y[seed], X[pool], X[test], y[test], classifier=classifier, mode="fast",
                      eval_every=5)
    assert faithful.n_fits == len(pool) + 1
    assert fast.n_fits <= faithful.n_fits
    assert np.mean(fast.labels == faithful.labels) >= 0.99
    assert [n for n, _ in fast.curve] == [n for n, _ in faithful.curve]
    if classifier == "nb":  # partial_fit adds the same counts as a refit: identical models
        np.testing.assert_allclose(fast.coef, faithful.coef)


def test_batch_mode_and_curve(data: tuple) -> None:
    X, y, seed, pool, test = data
    res = self_train(X[seed], y[seed], X[pool], X[test], y[test], mode="batch", batch_fraction=0.25,
                     eval_every=10)
    assert res.n_fits == 5  # the seed fit and four rounds of a quarter of the pool
    assert sorted(res.order.tolist()) == list(range(len(pool)))
    assert res.curve[0][0] == 0 and res.curve[-1][0] == len(pool)
    assert all(0 <= p <= 1 for _, p in res.curve)
    assert res.final_precision >= 0.75
    assert set(res.labels) <= set(LABELS)


def test_self_training_labels_most_of_the_pool_right(data: tuple) -> None:
    X, y, seed, pool, test = data
    res = self_train(X[seed], y[seed], X[pool], X[test], y[test], mode="fast", eval_every=10)
    assert np.mean(res.labels == y[pool]) >= 0.75


def test_points_reported(data: tuple) -> None:
    X, y, seed, pool, test = data
    seen = []
    self_train(X[seed], y[seed], X[pool], X[test], y[test], mode="fast", eval_every=7,
               on_point=lambda n, p, m: seen.append(n))
    assert seen[0] == 0 and seen[-1] == len(pool) and all(n % 7 == 0 for n in seen[1:-1])


def test_precision_scores() -> None:
    assert precision_scores(["CleanSpot", "Other", "Other"], ["CleanSpot", "CleanSpot", "Other"]) == (2 / 3, 0.75)


def test_bad_mode() -> None:
    with pytest.raises(ValueError, match="mode"):
        self_train(np.eye(2), ["Other", "DrillHole"], np.eye(2), np.eye(2), ["Other", "DrillHole"], mode="x")


def test_the_svm_is_the_same_whatever_the_global_random_state() -> None:
    # The dual solver shuffles samples; unseeded, it drew from NumPy's global state, so each process
    # trained another detector. The keyword-only space (collinear KW / KWpos features) showed it most.
    from exeplan.annotation.detector import make_classifier

    units, labels = flat(Parser(progress=False))
    X = UnitVectorizer("nontc").fit(units).transform(units)
    fits = []
    for state in (1, 2):
        np.random.seed(state)
        fits.append(make_classifier("svm").fit(X, labels).coef_)
    np.testing.assert_array_equal(fits[0], fits[1])
