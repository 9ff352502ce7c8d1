"""Benchmark of Algorithm 1 (self-training of the SVM on TC vectors): fast mode against faithful mode.

The vectors are built as the annotation stage builds them (:func:`benchmarks._data.selftrain_inputs`:
50 stratified seeds, 50 test units, 4000 unlabelled units of the default corpus). Three learners run in
one process, one after another:

- ``fast``: :func:`~exeplan.annotation.selftrain.self_train` with ``mode="fast"`` around the warm-started
  :class:`~exeplan.annotation.linear_svm.WarmLinearSVC` (skips the refits that cannot move the optimum,
  starts the others from the previous dual solution), on 250, 1000 and the full pool: the fitted exponent of
  its cost in the pool size;
- ``faithful``: ``mode="faithful"`` around the detector's ``LinearSVC`` (one fit from scratch per added
  unit: the paper's Algorithm 1);
- ``batch``: ``mode="batch"`` (the cheaper approximation: confident tenths of the pool per round), for
  reference -- its labels are compared with faithful's like the others;
- scikit-learn's :class:`~sklearn.semi_supervised.SelfTrainingClassifier` in its usual configuration
  (threshold 0.75, 10 rounds) around the same LinearSVC, calibrated so that it has ``predict_proba``
  (which SelfTrainingClassifier needs). It is a different algorithm (it labels confident units in
  rounds), so its labels are compared, not required to agree.

Label agreement is the share of pool units given the same label as the faithful run.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
import scipy.sparse as sp

from benchmarks._data import DEFAULT_WORKERS, fitted_exponent, labelled, progress, selftrain_inputs, target

#: Pool sizes of the cost exponent (the last one is the benchmark's own pool).
EXPONENT_POOLS: tuple[int, ...] = (250, 1000)


def _sklearn_self_training(s: Any) -> tuple[np.ndarray, float]:
    """Pool labels of scikit-learn's SelfTrainingClassifier and its test accuracy."""
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.semi_supervised import SelfTrainingClassifier

    from exeplan.annotation.detector import make_classifier

    classes = np.array(sorted(set(s.y_seed)), dtype=object)
    code = {c: i for i, c in enumerate(classes)}
    X = sp.vstack([s.X_seed, s.X_pool]).tocsr()
    y = np.concatenate([[code[v] for v in s.y_seed], np.full(s.X_pool.shape[0], -1)])  # -1: unlabelled
    # cv=3 needs 3 seeds per class; the stratified seeds have at least that many.
    est = CalibratedClassifierCV(make_classifier("svm"), cv=3)
    m = SelfTrainingClassifier(est).fit(X, y)
    pool = m.transduction_[s.X_seed.shape[0]:]
    labels = np.where(pool >= 0, classes[np.maximum(pool, 0)], "")  # never labelled -> ""
    acc = float((classes[m.predict(s.X_test)] == s.y_test).mean())
    return labels.astype(object), acc


def run(quick: bool = False) -> dict[str, Any]:
    """Run fast, faithful and scikit-learn self-training on the same vectors (quick: 200 units, 60 workers).

    Returns
    -------
    dict
        ``n_unlabelled``, per learner ``*_seconds`` (wall) and ``*_test_precision``, ``fast_cost_exponent``
        (of CPU time, over ``fast_pool_sizes``, with ``fast_cpu_seconds_by_pool``; ``fast_wall_exponent`` of
        ``fast_seconds_by_pool``), ``fast_fits`` /
        ``faithful_fits``, ``speedup_vs_faithful`` and ``speedup_vs_sklearn`` (their seconds over fast's),
        ``label_agreement`` (fast vs faithful), ``batch_*`` (batch mode's time, speed-up, agreement),
        ``sklearn_label_agreement`` (vs faithful, units it labelled),
        ``gold_agreement`` (fast's pool labels vs gold, where known) and ``targets``.
    """
    from exeplan.annotation.detector import make_classifier
    from exeplan.annotation.linear_svm import WarmLinearSVC
    from exeplan.annotation.selftrain import self_train

    workers, n_unlabelled = (60, 200) if quick else (DEFAULT_WORKERS, 4000)
    corpus = labelled(workers)
    s = selftrain_inputs(corpus, n_unlabelled)
    n = s.X_pool.shape[0]
    args = (s.X_seed, s.y_seed, s.X_pool, s.X_test, s.y_test)

    progress(f"selftrain: fast mode on {n} units")
    t0, c0 = time.perf_counter(), time.process_time()
    fast = self_train(*args, WarmLinearSVC(), mode="fast", eval_every=100)
    t_fast, c_fast = time.perf_counter() - t0, time.process_time() - c0
    progress(f"selftrain: fast {t_fast:.1f} s ({fast.n_fits} fits); faithful mode (one fit per unit)")
    t0 = time.perf_counter()
    faithful = self_train(*args, make_classifier("svm"), mode="faithful", eval_every=100)
    t_faithful = time.perf_counter() - t0
    progress(f"selftrain: faithful {t_faithful:.1f} s; batch mode")
    t0 = time.perf_counter()
    batch = self_train(*args, make_classifier("svm"), mode="batch", eval_every=100)
    t_batch = time.perf_counter() - t0
    progress(f"selftrain: batch {t_batch:.1f} s; scikit-learn SelfTrainingClassifier")
    t0 = time.perf_counter()
    sk_labels, sk_acc = _sklearn_self_training(s)
    t_sk = time.perf_counter() - t0
    sizes, costs, cpu_costs = [], [], []
    for m in (p for p in EXPONENT_POOLS if p < n):
        small = selftrain_inputs(corpus, m)
        t0, c0 = time.perf_counter(), time.process_time()
        self_train(small.X_seed, small.y_seed, small.X_pool, small.X_test, small.y_test, WarmLinearSVC(),
                   mode="fast", eval_every=100)
        sizes.append(small.X_pool.shape[0])
        costs.append(time.perf_counter() - t0)
        cpu_costs.append(time.process_time() - c0)
        progress(f"selftrain: fast on {sizes[-1]} units {costs[-1]:.1f} s ({cpu_costs[-1]:.1f} s CPU)")
    sizes.append(n)
    costs.append(t_fast)
    cpu_costs.append(c_fast)
    # The cost is CPU time: the fast runs are one thread (BLAS limited to one), so it is the work done,
    # while wall time on a shared machine also counts the time other people's processes held the cores.
    exponent = fitted_exponent(sizes, cpu_costs)
    wall_exponent = fitted_exponent(sizes, costs)

    agree = float(np.mean(fast.labels == faithful.labels))
    done = sk_labels != ""
    sk_agree = float(np.mean(sk_labels[done] == faithful.labels[done])) if done.any() else float("nan")
    known = s.y_pool != ""
    gold = float(np.mean(fast.labels[known] == s.y_pool[known])) if known.any() else float("nan")
    speedup = t_faithful / t_fast
    return {
        "benchmark": "selftrain",
        "quick": quick,
        "n_unlabelled": n,
        "n_seed": s.X_seed.shape[0],
        "n_test": s.X_test.shape[0],
        "fast_seconds": round(t_fast, 3),
        "faithful_seconds": round(t_faithful, 3),
        "batch_seconds": round(t_batch, 3),
        "sklearn_seconds": round(t_sk, 3),
        "speedup_vs_faithful": round(speedup, 2),
        "speedup_vs_sklearn": round(t_sk / t_fast, 3),
        "fast_fits": fast.n_fits,
        "faithful_fits": faithful.n_fits,
        "label_agreement": round(agree, 4),
        "batch_speedup_vs_faithful": round(t_faithful / t_batch, 2),
        "batch_label_agreement": round(float(np.mean(batch.labels == faithful.labels)), 4),
        "sklearn_label_agreement": round(sk_agree, 4),
        "sklearn_labelled_share": round(float(done.mean()), 4),
        "gold_agreement": round(gold, 4),
        "fast_test_precision": round(fast.final_precision, 4),
        "faithful_test_precision": round(faithful.final_precision, 4),
        "batch_test_precision": round(batch.final_precision, 4),
        "sklearn_test_precision": round(sk_acc, 4),
        "fast_pool_sizes": sizes,
        "fast_seconds_by_pool": [round(c, 3) for c in costs],
        "fast_cpu_seconds_by_pool": [round(c, 3) for c in cpu_costs],
        "fast_cost_exponent": round(exponent, 3),
        "fast_wall_exponent": round(wall_exponent, 3),
        "targets": {
            "fast_vs_faithful_speedup": target(">= 10x faster than faithful", speedup, speedup >= 10),
            "label_agreement": target(">= 0.995 of labels equal to faithful", agree, agree >= 0.995),
            "fast_cost_exponent": target("fitted cost (CPU time) exponent <= 1.15 over 250 / 1000 / 4000 units",
                                         exponent, exponent <= 1.15),
        },
    }


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
