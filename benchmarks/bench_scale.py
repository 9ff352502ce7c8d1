"""Benchmark of how the stages' cost grows with the corpus: parse, self-training and SSVM.

- parse (+ TC features): a fresh :class:`~exeplan.annotation.parsing.Parser` on the simulated crowd at
  1x, 4x and 16x the default corpus (800, 3200, 12800 workers);
- SSVM: :class:`~exeplan.training.ssvm.OneSlackSSVM` on those crowds' gold formula vectors;
- self-training (fast mode): its cost grows faster than linearly (every refit is a full LinearSVC fit
  on a training set that grows with the pool, and a share of the units needs one), so 16x the default
  pool (64000 units) would take hours. It is measured at 1/16x, 1/4x and 1x the paper's pool of 4000
  units instead, and the time at 16x is projected from the fitted exponent.

Each stage reports the fitted log-log exponent of wall time on size (1.0 = linear).
"""

from __future__ import annotations

import sys
import time
from typing import Any

from benchmarks._data import (
    DEFAULT_WORKERS,
    crowd,
    fitted_exponent,
    labelled,
    progress,
    selftrain_inputs,
    ssvm_examples,
    target,
)

FACTORS: tuple[int, ...] = (1, 4, 16)
#: The self-training sizes: 1/16, 1/4 and all of the paper's pool.
POOL_LABELS: tuple[str, ...] = ("pool_1_16x", "pool_1_4x", "pool_1x")
#: Timing noise allowed above linear before a target counts as missed (a shared machine).
SLACK = 0.1


def run(quick: bool = False) -> dict[str, Any]:
    """Measure the three stages at three sizes (quick: 30 workers as 1x, a 320-unit pool).

    Returns
    -------
    dict
        Per stage and size: ``{stage}_size_{f}x`` and ``{stage}_seconds_{f}x`` (self-training:
        ``selftrain_*_pool_1_16x`` ... ``_pool_1x``, with ``selftrain_fits_*``); ``{stage}_exponent``;
        ``selftrain_projected_seconds_16x``; ``targets`` (each exponent <= 1).
    """
    from exeplan.annotation.features import UnitVectorizer
    from exeplan.annotation.linear_svm import WarmLinearSVC
    from exeplan.annotation.parsing import Parser
    from exeplan.annotation.selftrain import self_train
    from exeplan.planning.mln import PlanModel
    from exeplan.training.ssvm import OneSlackSSVM

    base = 30 if quick else DEFAULT_WORKERS
    out: dict[str, Any] = {"benchmark": "scale", "quick": quick, "base_workers": base}
    sizes: dict[str, list[float]] = {"parse": [], "ssvm": [], "selftrain": []}
    secs: dict[str, list[float]] = {"parse": [], "ssvm": [], "selftrain": []}

    for f in FACTORS:
        c = crowd(base * f)
        t0 = time.perf_counter()
        parsed = Parser(progress=False).parse_instructions(c.texts, c.ids)
        UnitVectorizer("tc").fit_transform([u for p in parsed for u in p.units])
        dt = time.perf_counter() - t0
        sizes["parse"].append(len(c.texts))
        secs["parse"].append(dt)
        del parsed
        progress(f"scale: parse {f}x ({len(c.texts)} instructions) {dt:.1f} s")

        X, Y = ssvm_examples(base * f)
        t0 = time.perf_counter()
        OneSlackSSVM(PlanModel(), C=1.0, tol=1e-4).fit(X, Y)
        dt = time.perf_counter() - t0
        sizes["ssvm"].append(len(X))
        secs["ssvm"].append(dt)
        progress(f"scale: ssvm {f}x ({len(X)} examples) {dt:.2f} s")

    pool = 320 if quick else 4000
    corpus = labelled(base)
    for f, lab in zip(FACTORS, POOL_LABELS, strict=True):
        n = pool * f // FACTORS[-1]  # 1/16, 1/4, 1 of the pool
        s = selftrain_inputs(corpus, n)
        t0 = time.perf_counter()
        res = self_train(s.X_seed, s.y_seed, s.X_pool, s.X_test, s.y_test, WarmLinearSVC(), mode="fast",
                         eval_every=100)
        dt = time.perf_counter() - t0
        sizes["selftrain"].append(s.X_pool.shape[0])
        secs["selftrain"].append(dt)
        out[f"selftrain_fits_{lab}"] = res.n_fits
        progress(f"scale: selftrain pool {s.X_pool.shape[0]} {dt:.1f} s ({res.n_fits} fits)")

    targets = {}
    for stage in ("parse", "ssvm", "selftrain"):
        labels = POOL_LABELS if stage == "selftrain" else ("1x", "4x", "16x")
        for lab, n, t in zip(labels, sizes[stage], secs[stage], strict=True):
            out[f"{stage}_size_{lab}"] = int(n)
            out[f"{stage}_seconds_{lab}"] = round(t, 3)
        e = fitted_exponent(sizes[stage], secs[stage])
        out[f"{stage}_exponent"] = round(e, 3)
        targets[f"{stage}_linear"] = target("fitted log-log exponent <= 1", e, e <= 1.0 + SLACK)
    # The self-training sizes above are 1/16x, 1/4x and 1x of the pool; what 16x would cost at that slope:
    e = out["selftrain_exponent"]
    out["selftrain_projected_seconds_16x"] = round(secs["selftrain"][-1] * 16.0**e, 1)
    out["targets"] = targets
    return out


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
