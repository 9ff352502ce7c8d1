"""The held-out Table 3's resampled averages agree with the metric of Table 3 itself."""

from __future__ import annotations

import numpy as np
import pytest

from exeplan.evaluation.heldout import _resample_weights, detection_averages
from exeplan.metrics import formula_detection
from exeplan.vocabulary import FORMULAS


def _random_sets(rng: np.random.Generator, n: int) -> list[list[str]]:
    return [[f for f in FORMULAS if rng.random() < 0.25] for _ in range(n)]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_detection_averages_equal_formula_detection_on_every_resample(seed: int) -> None:
    rng = np.random.default_rng(seed)
    gold, predicted = _random_sets(rng, 40), _random_sets(rng, 40)
    full = detection_averages(gold, predicted, np.ones((1, 40)))
    assert full == {k: [pytest.approx(v)] for k, v in formula_detection(gold, predicted)["Average"].items()}
    draws = rng.integers(0, 40, size=(5, 40))
    weights = np.stack([np.bincount(d, minlength=40) for d in draws]).astype(float)
    many = detection_averages(gold, predicted, weights)
    for b, d in enumerate(draws):
        one = formula_detection([gold[i] for i in d], [predicted[i] for i in d])["Average"]
        assert many["precision"][b] == pytest.approx(one["precision"])
        assert many["recall"][b] == pytest.approx(one["recall"])


def test_a_formula_never_predicted_has_no_precision_and_one_never_in_gold_no_recall() -> None:
    # tranCD is predicted once and never gold: precision 0 counts, recall is undefined and left out.
    got = detection_averages([["DrillHole"]], [["DrillHole", "tranCD"]], np.ones((1, 1)))
    assert got == {"precision": [0.5], "recall": [1.0]}


def test_resample_weights_are_bootstrap_counts() -> None:
    w = _resample_weights(7, 100, np.random.default_rng(0))
    assert w.shape == (100, 7) and (w.sum(axis=1) == 7).all() and (w >= 0).all()
    assert len({tuple(r) for r in w}) > 90  # the resamples differ
