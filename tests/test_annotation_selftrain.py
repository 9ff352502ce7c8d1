"""Self-training (Algorithm 1): modes, agreement, stratified seeds, learning curve in MLflow."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from annotation_corpus import flat
from sklearn.linear_model import SGDClassifier

from exeplan.annotation.detector import make_classifier
from exeplan.annotation.features import UnitVectorizer
from exeplan.annotation.linear_svm import WarmLinearSVC
from exeplan.annotation.parsing import Parser
from exeplan.annotation.selftrain import SelfTraining, precision_scores, self_train, stratified_sample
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


def fast_estimator(classifier: str) -> object:
    return WarmLinearSVC() if classifier == "svm" else make_classifier("nb")


@pytest.mark.parametrize("classifier", ["svm", "nb"])
def test_fast_mode_agrees_with_faithful(data: tuple, classifier: str) -> None:
    X, y, seed, pool, test = data
    # The reference: one fit from scratch of the detector's own model (LinearSVC / BernoulliNB) per unit.
    faithful = self_train(X[seed], y[seed], X[pool], X[test], y[test], make_classifier(classifier),
                          mode="faithful", eval_every=5)
    fast = self_train(X[seed], y[seed], X[pool], X[test], y[test], fast_estimator(classifier), mode="fast",
                      eval_every=5)
    assert faithful.n_fits == len(pool) + 1
    assert fast.n_fits < faithful.n_fits
    # Measured: 1.0 on this pool (SVM and NB). On 4000 crowd units `python -m benchmarks selftrain` measures
    # it (label_agreement in its JSON, target >= 0.995): 1.0 with the preconditioned warm fits (1141 refits).
    assert np.mean(fast.labels == faithful.labels) >= 0.995
    assert [n for n, _ in fast.curve] == [n for n, _ in faithful.curve]
    if classifier == "nb":  # partial_fit adds the same counts as a refit: identical models
        np.testing.assert_allclose(fast.coef, faithful.coef)
    else:  # the same optimum, up to the solvers' tolerance
        np.testing.assert_allclose(fast.coef, faithful.coef, atol=1e-3)


@pytest.mark.parametrize("features", ["tc", "nontc"])
def test_warm_svm_solves_the_problem_linearsvc_solves(features: str) -> None:
    units, labels = flat(Parser(progress=False))
    X = UnitVectorizer(features).fit(units).transform(units)
    ref = make_classifier("svm").fit(X, labels)
    ours = WarmLinearSVC().fit(X, labels)
    assert list(ours.classes_) == list(ref.classes_)
    np.testing.assert_allclose(ours.coef_, ref.coef_, atol=1e-4)
    np.testing.assert_allclose(ours.intercept_, ref.intercept_, atol=1e-4)
    assert (ours.predict(X) == ref.predict(X)).all()
    # Two classes: one problem, as liblinear's (positive class classes_[1]).
    two = np.where(np.asarray(labels) == "Other", "Other", "Step")
    np.testing.assert_allclose(WarmLinearSVC().fit(X, two).coef_, make_classifier("svm").fit(X, two).coef_, atol=1e-4)


def test_a_warm_start_reaches_the_same_optimum() -> None:
    units, labels = flat(Parser(progress=False))
    X = UnitVectorizer("tc").fit(units).transform(units)
    y = np.asarray(labels)
    cold = WarmLinearSVC().fit(X, y)
    warm = WarmLinearSVC(warm_start=True).fit(X[: len(y) // 2], y[: len(y) // 2])
    assert warm.dual_coef_.shape[0] == len(y) // 2
    warm.fit(X, y)
    np.testing.assert_allclose(warm.coef_, cold.coef_, atol=1e-4)
    # Rows that are not the previous fit's samples: still the optimum (the Gram cache starts over).
    order = np.random.default_rng(0).permutation(len(y))
    warm.fit(X[order], y[order])
    np.testing.assert_allclose(warm.coef_, cold.coef_, atol=1e-4)


def test_self_training_estimator_attributes(data: tuple) -> None:
    X, y, seed, pool, _test = data
    rows = np.concatenate([pool[:5], seed, pool[5:]])  # the seeds need not come first
    labels = np.where(np.isin(rows, seed), y[rows], "")
    seen: list[int] = []
    ticks: list[int] = []
    st = SelfTraining(WarmLinearSVC(), mode="fast", eval_every=10, callback=lambda n, m: seen.append(n),
                      progress=ticks.append).fit(X[rows], labels)
    unl = labels == ""
    assert (st.transduction_[~unl] == labels[~unl]).all() and set(st.transduction_[unl]) <= set(LABELS)
    assert sorted(st.labeled_iter_[unl].tolist()) == list(range(1, len(pool) + 1))
    assert (st.labeled_iter_[~unl] == 0).all()
    assert st.order_.tolist() == np.flatnonzero(unl).tolist()  # in row order
    assert 1 <= st.n_fits_ <= len(pool) + 1 and sum(ticks) == len(pool)
    assert seen[0] == 0 and seen[-1] == len(pool)
    assert (st.predict(X[rows][~unl]) == st.estimator_.predict(X[rows][~unl])).all()
    assert "warm_start" not in st.estimator.get_params() or not st.estimator.warm_start  # cloned, never changed


def test_fast_mode_needs_a_model_it_can_update_exactly(data: tuple) -> None:
    X, y, seed, pool, _test = data
    with pytest.raises(ValueError, match="faithful"):
        SelfTraining(SGDClassifier(), mode="fast").fit(sp.vstack([X[seed], X[pool]]),
                                                        np.concatenate([y[seed], [""] * len(pool)]))


def test_batch_mode_and_curve(data: tuple) -> None:
    X, y, seed, pool, test = data
    res = self_train(X[seed], y[seed], X[pool], X[test], y[test], make_classifier("svm"), mode="batch",
                     batch_fraction=0.25, eval_every=10)
    assert res.n_fits == 5  # the seed fit and four rounds of a quarter of the pool
    assert sorted(res.order.tolist()) == list(range(len(pool)))
    assert res.curve[0][0] == 0 and res.curve[-1][0] == len(pool)
    assert all(0 <= p <= 1 for _, p in res.curve)
    assert res.final_precision >= 0.75
    assert set(res.labels) <= set(LABELS)


def test_self_training_labels_most_of_the_pool_right(data: tuple) -> None:
    X, y, seed, pool, test = data
    res = self_train(X[seed], y[seed], X[pool], X[test], y[test], WarmLinearSVC(), mode="fast", eval_every=10)
    assert np.mean(res.labels == y[pool]) >= 0.75


def test_points_reported(data: tuple) -> None:
    X, y, seed, pool, test = data
    seen = []
    self_train(X[seed], y[seed], X[pool], X[test], y[test], WarmLinearSVC(), mode="fast", eval_every=7,
               on_point=lambda n, p, m: seen.append(n))
    assert seen[0] == 0 and seen[-1] == len(pool) and all(n % 7 == 0 for n in seen[1:-1])


def test_precision_scores() -> None:
    assert precision_scores(["CleanSpot", "Other", "Other"], ["CleanSpot", "CleanSpot", "Other"]) == (2 / 3, 0.75)


def test_bad_mode() -> None:
    with pytest.raises(ValueError, match="mode"):
        self_train(np.eye(2), ["Other", "DrillHole"], np.eye(2), np.eye(2), ["Other", "DrillHole"], WarmLinearSVC(),
                   mode="x")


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
