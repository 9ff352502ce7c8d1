"""Table 3 on the crowd's own held-out instructions (beyond the paper).

The lab set has 60 instructions: one error moves a Table 3 average by a few hundredths, so its
orderings (TC above nonTC, SVM at least NB) are often not distinguishable from a tie. The crowd's
instructions are many, and the self-trained detectors never saw their labels: Algorithm 1 had only its
seed and test clauses labelled. So the same four detectors, through the same disambiguation, are
scored on every honest crowd instruction that holds none of those labelled clauses, spelling normalised
as the planner does (the crowd types; the lab volunteers speak). These instructions come from the
training phrasings (in-distribution; the lab set measures generalisation), and their clauses were in
self-training's unlabelled pool.

- :func:`heldout_instructions` -- the parsed held-out instructions and their gold formulas.
- :func:`detection_averages` -- Table 3's Average for many resamples at once (one matrix product).
- :func:`heldout_table3` -- the averages, their bootstrap intervals (BCa; Wilson at 0 or 1) and the
  paired intervals of the orderings' differences.

Examples
--------
>>> import numpy as np
>>> gold = [["DrillHole"], ["CleanSpot"], ["DrillHole"]]
>>> predicted = [["DrillHole"], ["DrillHole"], ["DrillHole"]]
>>> detection_averages(gold, predicted, np.ones((1, 3)))
{'precision': [0.6666666666666666], 'recall': [0.75]}
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from exeplan.metrics import intervals
from exeplan.vocabulary import FORMULAS, formulas_of
from exeplan.workspace import Workspace


def heldout_instructions(ws: Workspace, parser: Any) -> tuple[list[Any], list[tuple[str, ...]]]:
    """The store's honest instructions (not spam, not flagged) with no clause that self-training had
    labelled, parsed as the planner reads them (normalised), and their gold formulas."""
    from exeplan.annotation.data import store_instructions
    from exeplan.pipeline.artifacts import Artifacts
    from exeplan.planning.normaliser import planner_normaliser

    art = Artifacts(ws)
    gold = pd.read_parquet(art.gold_instructions())
    gold = gold[~gold["is_spam"]]
    subgoals = dict(zip(gold["assignment_id"].astype(str), gold["subgoals"], strict=True))
    split = json.loads(art.table3_report().read_text(encoding="utf-8"))["split"]
    labelled = set(split.get("labelled_instructions", ()))
    kept = [p for p in store_instructions(ws, parser)
            if p.instruction_id in subgoals and p.instruction_id not in labelled]
    normalise = planner_normaliser()
    parsed = parser.parse_instructions([normalise(p.text) for p in kept], ids=[p.instruction_id for p in kept])
    return parsed, [tuple(formulas_of(list(subgoals[p.instruction_id]))) for p in parsed]


def detection_averages(gold: Sequence[Iterable[str]], predicted: Sequence[Iterable[str]],
                       weights: np.ndarray) -> dict[str, list[float]]:
    """Table 3's ``Average`` precision and recall for each row of ``weights`` (how often each instruction
    is drawn), as :func:`exeplan.metrics.formula_detection` computes it for one sample: a formula's
    precision counts where it was predicted, its recall where it is in the gold, and the Average is over
    the formulas where each is defined."""
    g = np.array([[f in set(x) for f in FORMULAS] for x in gold], dtype=float).reshape(len(gold), len(FORMULAS))
    p = np.array([[f in set(x) for f in FORMULAS] for x in predicted], dtype=float).reshape(g.shape)
    n_gold, n_pred, hit = weights @ g, weights @ p, weights @ (g * p)
    with np.errstate(invalid="ignore", divide="ignore"):
        precision = np.where(n_pred > 0, hit / n_pred, np.nan)
        recall = np.where(n_gold > 0, hit / n_gold, np.nan)

    def avg(m: np.ndarray) -> list[float]:
        defined = ~np.isnan(m)
        return [float(row[d].mean()) if d.any() else 0.0 for row, d in zip(m, defined, strict=True)]

    return {"precision": avg(precision), "recall": avg(recall)}


def _resample_weights(n: int, n_resamples: int, rng: np.random.Generator) -> np.ndarray:
    """Row ``b``: how often each of ``n`` items is drawn in bootstrap resample ``b``."""
    draws = rng.integers(0, n, size=(n_resamples, n))
    weights = np.zeros((n_resamples, n))
    np.add.at(weights, (np.repeat(np.arange(n_resamples), n), draws.ravel()), 1.0)
    return weights


def _jackknife_weights(n: int, start: int, stop: int) -> np.ndarray:
    """Rows ``start..stop-1`` of the jackknife's weights: every item once, but item ``i`` left out in row ``i``."""
    weights = np.ones((stop - start, n))
    weights[np.arange(stop - start), np.arange(start, stop)] = 0.0
    return weights


#: Jackknife rows per matrix product (the whole n x n matrix of a large held-out set is not needed at once).
_JACKKNIFE_ROWS = 512


def _pooled_trials(gold: Sequence[Iterable[str]], predicted: Sequence[Iterable[str]]) -> dict[str, tuple[int, int]]:
    """The Average's pooled ``(successes, trials)`` per key: at 0 or 1 every defined formula cell is, and the
    Wilson interval of the pooled share is its interval (:func:`exeplan.metrics.intervals`)."""
    g = [set(x) for x in gold]
    p = [set(x) for x in predicted]
    hit = sum(len(a & b) for a, b in zip(g, p, strict=True))
    return {"precision": (hit, sum(len(b) for b in p)), "recall": (hit, sum(len(a) for a in g))}


def _rounded(ci: tuple[float, float]) -> list[float]:
    return [round(ci[0], 4), round(ci[1], 4)]


def heldout_table3(ws: Workspace, parser: Any, rng: np.random.Generator, n_resamples: int = 1000) -> dict[str, Any]:
    """The four detectors' Table 3 averages on the held-out crowd instructions, with bootstrap intervals.

    Returns ``{"n_instructions", "averages": {detector: {"precision", "recall"}}, "intervals": {detector:
    {"precision": [lo, hi], "recall": [lo, hi]}}, "differences": {ordering: d}, "difference_intervals":
    {ordering: [lo, hi]}}``; the orderings are those of Table 3 in :mod:`exeplan.evaluation.tables_md`,
    their intervals paired (every detector scored on the same resamples).
    """
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.evaluation.tables_md import table3_differences
    from exeplan.pipeline.artifacts import Artifacts
    from exeplan.planning.planner import disambiguate

    parsed, gold = heldout_instructions(ws, parser)
    n = len(parsed)
    predicted = {f"{clf} {space}": [s.formulas for s in disambiguate(SubgoalDetector.load(path), parsed, parser)]
                 for (clf, space), path in Artifacts(ws).detectors().items()}
    full = {name: detection_averages(gold, pred, np.ones((1, n))) for name, pred in predicted.items()}
    weights = _resample_weights(n, n_resamples, rng)
    boot = {name: detection_averages(gold, pred, weights) for name, pred in predicted.items()}
    jack: dict[str, dict[str, list[float]]] = {name: {"precision": [], "recall": []} for name in predicted}
    for start in range(0, n if n > 1 else 0, _JACKKNIFE_ROWS):
        rows = _jackknife_weights(n, start, min(n, start + _JACKKNIFE_ROWS))
        for name, pred in predicted.items():
            for k, v in detection_averages(gold, pred, rows).items():
                jack[name][k] += v
    averages = {name: {k: round(v[0], 4) for k, v in a.items()} for name, a in full.items()}

    def orderings(source: dict[str, dict[str, list[float]]], b: int) -> dict[str, float]:
        return table3_differences({name: {k: source[name][k][b] for k in ("precision", "recall")} for name in source})

    exact = table3_differences({name: {k: v[0] for k, v in a.items()} for name, a in full.items()})
    differences = table3_differences(averages)  # as reported: of the rounded averages
    per_resample = [orderings(boot, b) for b in range(n_resamples)]
    per_jackknife = [orderings(jack, i) for i in range(n if n > 1 else 0)]
    observed = {(name, k): v[0] for name, a in full.items() for k, v in a.items()}
    observed |= {("difference", k): v for k, v in exact.items()}
    resampled = {(name, k): v for name, b in boot.items() for k, v in b.items()}
    resampled |= {("difference", k): [r[k] for r in per_resample] for k in differences}
    jackknife = {(name, k): v for name, j in jack.items() for k, v in j.items()}
    jackknife |= {("difference", k): [r[k] for r in per_jackknife] for k in differences}
    trials = {(name, k): v for name, pred in predicted.items() for k, v in _pooled_trials(gold, pred).items()}
    ci = intervals(observed, resampled, jackknife if n > 1 else None, n_resamples=n_resamples, trials=trials)
    return {"n_instructions": n, "averages": averages,
            "intervals": {name: {k: _rounded(ci[(name, k)]) for k in b} for name, b in boot.items()},
            "differences": {k: round(v, 4) for k, v in differences.items()},
            "difference_intervals": {k: _rounded(ci[("difference", k)]) for k in differences}}
