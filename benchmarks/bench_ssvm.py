"""Benchmark of the 1-slack cutting-plane SSVM against the n-slack QP solved directly with cvxpy.

Examples: each non-spam instruction of the simulated crowd as ``phi(formulas_of(gold sub-goals))`` with
its HIT task (:func:`benchmarks._data.ssvm_examples`), at the default corpus (800 workers, ~2300
examples), 4x and 16x. Ours: :class:`~exeplan.training.ssvm.OneSlackSSVM` on
:class:`~exeplan.planning.mln.PlanModel` (C=1, tol=1e-4, as ``exeplan train``). Baseline: the same SVM as
the n-slack QP with every task enumerated, solved once by cvxpy/Clarabel:

with :func:`~exeplan.training.ssvm.n_slack_objective`, the project's reference (what the tests check
against; its slacks are picked by index, so its construction stays linear in the examples).

At 1x the two sides alternate for three rounds and the best time of each is kept; at 4x and 16x ours
runs three times (best kept) and the baseline once.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np

from benchmarks._data import DEFAULT_WORKERS, fitted_exponent, progress, ssvm_examples, target


def _one_slack(X: list[np.ndarray], Y: list[str]) -> tuple[Any, Any, float]:
    from exeplan.planning.mln import PlanModel
    from exeplan.training.ssvm import OneSlackSSVM

    model = PlanModel()
    t0 = time.perf_counter()
    svm = OneSlackSSVM(model, C=1.0, tol=1e-4, max_iter=200).fit(X, Y)
    return svm, model, time.perf_counter() - t0


def run(quick: bool = False) -> dict[str, Any]:
    """Time both at 1x, 4x and 16x the default corpus (quick: 30 workers as 1x).

    Returns
    -------
    dict
        ``n_examples_1x`` (and 4x, 16x), ``one_slack_seconds_*``, ``iterations_*``,
        ``n_slack_seconds_*`` (sparse), ``n_slack_reference_seconds_1x``, ``speedup_1x`` (reference
        n-slack / 1-slack), ``speedup_sparse_*``, ``objective_gap_*`` (1-slack minus n-slack objective),
        ``time_exponent`` (log-log slope of 1-slack seconds on examples) and ``targets``.
    """
    from exeplan.training.ssvm import n_slack_objective
    from exeplan.vocabulary import TASKS

    base = 30 if quick else DEFAULT_WORKERS
    rounds = 3
    out: dict[str, Any] = {"benchmark": "ssvm", "quick": quick, "C": 1.0, "tol": 1e-4}
    sizes, times = [], []
    for factor in (1, 4, 16):
        X, Y = ssvm_examples(base * factor)
        n = len(X)
        best_one, best_ref = float("inf"), float("inf")
        gap = float("nan")
        for r in range(rounds):
            # Ours is cheap: best of ``rounds`` at every size (one 16x round is at the mercy of the
            # machine's load); the baseline alternates with it at 1x and runs once at 4x and 16x.
            svm, model, t_one = _one_slack(X, Y)
            best_one = min(best_one, t_one)
            if r == 0 or factor == 1:
                t0 = time.perf_counter()
                _, ref = n_slack_objective(model, X, Y, 1.0, TASKS)
                best_ref = min(best_ref, time.perf_counter() - t0)
                gap = svm.objective_ - ref
            progress(f"ssvm {factor}x ({n} examples) round {r + 1}: 1-slack {t_one:.2f} s "
                     f"({svm.n_iter_} iterations), n-slack {best_ref:.2f} s")
        sizes.append(n)
        times.append(best_one)
        out |= {f"n_examples_{factor}x": n, f"one_slack_seconds_{factor}x": round(best_one, 4),
                f"iterations_{factor}x": svm.n_iter_, f"n_slack_seconds_{factor}x": round(best_ref, 4),
                f"speedup_{factor}x": round(best_ref / best_one, 2),
                f"objective_{factor}x": round(svm.objective_, 6), f"objective_gap_{factor}x": gap}
    exponent = fitted_exponent(sizes, times)
    out["time_exponent"] = round(exponent, 3)
    worst_gap = max(abs(out[f"objective_gap_{f}x"]) for f in (1, 4, 16))
    out["targets"] = {
        "speedup_at_1x": target(">= 5x faster than the n-slack QP at 2400", out["speedup_1x"],
                                out["speedup_1x"] >= 5),
        "objective": target("|objective - n-slack objective| <= 1e-3", worst_gap, worst_gap <= 1e-3),
        "linear_growth": target("fitted log-log exponent of time <= 1 (1x, 4x, 16x)", exponent, exponent <= 1.0),
    }
    return out


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
