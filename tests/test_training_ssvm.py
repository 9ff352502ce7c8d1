"""The 1-slack cutting-plane SSVM against the same objective solved directly as an n-slack QP."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone

from exeplan.planning.mln import PlanModel, phi
from exeplan.training.ssvm import OneSlackSSVM, n_slack_objective
from exeplan.vocabulary import TASKS

VARIANTS = {
    "drill": [["DrillHole"], ["CleanSpot", "DrillHole"], ["DrillHole", "CleanSpot"], ["DrillHole", "InstallScrew"]],
    "clean": [["CleanSpot"], ["DrillHole", "CleanSpot"], ["InstallScrew", "CleanSpot"]],
    "install": [["DrillHole", "InstallScrew"], ["DrillHole", "CleanSpot", "InstallScrew"], ["InstallScrew"],
                ["InstallScrew", "CleanSpot"], ["DrillHole"]],
}


def sample(n: int, seed: int) -> tuple[list[np.ndarray], list[str]]:
    rng = np.random.default_rng(seed)
    X, Y = [], []
    for _ in range(n):
        t = TASKS[int(rng.integers(3))]
        v = VARIANTS[t]
        X.append(phi(v[int(rng.integers(len(v)))]))
        Y.append(t)
    return X, Y


@pytest.mark.parametrize("C", [0.5, 5.0])
def test_one_slack_matches_the_direct_n_slack_qp(C: float) -> None:
    X, Y = sample(60, seed=1)
    model = PlanModel()
    svm = OneSlackSSVM(model, C=C, tol=1e-7, max_iter=300).fit(X, Y)
    assert svm.converged_
    w_direct, obj_direct = n_slack_objective(model, X, Y, C, TASKS)
    assert svm.objective_ == pytest.approx(obj_direct, abs=1e-4)
    assert svm.predict(X) == [model.inference(x, w_direct) for x in X]


def test_scikit_learn_api() -> None:
    X, Y = sample(40, seed=2)
    svm = OneSlackSSVM(PlanModel(), C=2.0, tol=1e-5, max_iter=100)
    assert clone(svm).get_params()["C"] == 2.0
    svm.fit(X, Y)
    assert svm.w_.shape == (27,)
    assert svm.n_iter_ >= 1 and svm.gap_ <= 1e-5
    assert 0.0 <= svm.score(X, Y) <= 1.0
    assert svm.score(X, Y) > 0.7
    assert svm.predict([phi(["CleanSpot"]), phi(["DrillHole", "CleanSpot", "InstallScrew"])]) == ["clean", "install"]


def test_bad_parameters_raise() -> None:
    with pytest.raises(ValueError):
        OneSlackSSVM(PlanModel(), C=0).fit([phi(["DrillHole"])], ["drill"])
