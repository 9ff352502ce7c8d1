"""The paper's metrics (DESIGN section 6), over instructions, with bootstrap confidence intervals.

- Formula detection (Table 3): per formula, precision = |predicted and gold| / |predicted| and
  recall = |predicted and gold| / |gold|, counted over instructions; ``Average`` is the mean over the
  formulas that occur (in gold or in predictions).
- Plan identification (Table 4): per task, precision = correct / predicted as that task, recall =
  correct / gold of that task; ``Average`` is the mean over tasks.
- MES mapping (Table 5): ``(subgoal, type, value)`` triples of ``mentioned_mes`` against gold, micro
  precision and recall over the instructions of each gold task; executable proportion = the share of
  those instructions' plans with ``executable: true``; ``Average`` is the mean over tasks.

In Tables 4 and 5 a ratio with an empty denominator is 0.0 (as scikit-learn's ``zero_division=0``). In
Table 3 a formula that no gold instruction has (the lab tasks never install before drilling) has no
recall, and one never predicted has no precision: the cell is null (``None``, "–" in the reports) and the
``Average`` is over the defined cells; a false detection of such a formula still counts against its
precision. A formula that occurs in neither gold nor predictions is left out.

Examples
--------
>>> t = plan_identification(["drill", "clean", "install"], ["drill", "drill", "install"])
>>> t["drill"], t["clean"]["recall"]
({'precision': 0.5, 'recall': 1.0}, 0.0)
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from exeplan.vocabulary import FORMULAS, TASKS

Nested = dict[str, Any]


def _ratio(num: int, den: int) -> float:
    return num / den if den else 0.0


def _mean(values: Iterable[float]) -> float:
    vals = list(values)
    return float(np.mean(vals)) if vals else 0.0


def formula_detection(gold: Sequence[Iterable[str]], predicted: Sequence[Iterable[str]]) -> Nested:
    """Table 3 for one detector: per formula precision and recall over instructions, and ``Average``.

    >>> t = formula_detection([["DrillHole"], ["DrillHole"]], [["DrillHole"], ["InstallScrew"]])
    >>> t["DrillHole"], t["InstallScrew"], t["Average"]
    ({'precision': 1.0, 'recall': 0.5}, {'precision': 0.0, 'recall': None}, {'precision': 0.5, 'recall': 0.5})
    """
    if len(gold) != len(predicted):
        raise ValueError(f"{len(gold)} gold instructions but {len(predicted)} predictions")
    gold_sets = [set(g) for g in gold]
    pred_sets = [set(p) for p in predicted]
    return detection_from_counts([sum(f in g for g in gold_sets) for f in FORMULAS],
                                 [sum(f in p for p in pred_sets) for f in FORMULAS],
                                 [sum(f in g and f in p for g, p in zip(gold_sets, pred_sets, strict=True))
                                  for f in FORMULAS])


def detection_from_counts(n_gold: Sequence[int], n_pred: Sequence[int], hit: Sequence[int]) -> Nested:
    """:func:`formula_detection` from its counts per formula of :data:`FORMULAS` (instructions with it in
    gold, predicted, both): the bootstrap counts each resample with one weighted sum.

    >>> detection_from_counts([2] + [0] * 8, [1, 1] + [0] * 7, [1] + [0] * 8)["Average"]
    {'precision': 0.5, 'recall': 0.5}
    """
    table: Nested = {}
    for f, ng, npred, h in zip(FORMULAS, n_gold, n_pred, hit, strict=True):
        ng, npred, h = int(ng), int(npred), int(h)
        if ng == 0 and npred == 0:
            continue
        # A formula no instruction has has no recall, one never predicted no precision: null, not 0.
        table[f] = {"precision": h / npred if npred else None, "recall": h / ng if ng else None}
    table["Average"] = {k: _mean(v[k] for v in table.values() if v[k] is not None) for k in ("precision", "recall")}
    return table


def plan_identification(gold_tasks: Sequence[str], predicted_tasks: Sequence[str | None]) -> Nested:
    """Table 4 for one method: per task precision and recall, and ``Average``."""
    if len(gold_tasks) != len(predicted_tasks):
        raise ValueError(f"{len(gold_tasks)} gold tasks but {len(predicted_tasks)} predictions")
    return identification_from_counts(
        [sum(g == t and p == t for g, p in zip(gold_tasks, predicted_tasks, strict=True)) for t in TASKS],
        [sum(p == t for p in predicted_tasks) for t in TASKS], [sum(g == t for g in gold_tasks) for t in TASKS])


def identification_from_counts(correct: Sequence[int], predicted: Sequence[int], gold: Sequence[int]) -> Nested:
    """:func:`plan_identification` from its counts per task of :data:`TASKS`."""
    table: Nested = {t: {"precision": _ratio(int(c), int(p)), "recall": _ratio(int(c), int(g))}
                     for t, c, p, g in zip(TASKS, correct, predicted, gold, strict=True)}
    table["Average"] = {k: _mean(table[t][k] for t in TASKS) for k in ("precision", "recall")}
    return table


def mes_mapping(gold_tasks: Sequence[str], gold_mes: Sequence[Iterable[Sequence[str]]],
                predicted_mes: Sequence[Iterable[Sequence[str]]], executable: Sequence[bool]) -> Nested:
    """Table 5 for one method: per gold task MES precision/recall and executable proportion, ``Average``."""
    n = len(gold_tasks)
    if not (len(gold_mes) == len(predicted_mes) == len(executable) == n):
        raise ValueError("gold tasks, gold MES, predicted MES and executability differ in length")
    counts = []
    for t in TASKS:
        idx = [i for i in range(n) if gold_tasks[i] == t]
        hit = n_pred = n_gold = 0
        for i in idx:
            g = {tuple(x) for x in gold_mes[i]}
            p = {tuple(x) for x in predicted_mes[i]}
            hit += len(g & p)
            n_pred += len(p)
            n_gold += len(g)
        counts.append((hit, n_pred, n_gold, sum(bool(executable[i]) for i in idx), len(idx)))
    return mes_from_counts(*zip(*counts, strict=True))


def mes_from_counts(hit: Sequence[int], n_pred: Sequence[int], n_gold: Sequence[int], n_executable: Sequence[int],
                    n_items: Sequence[int]) -> Nested:
    """:func:`mes_mapping` from its counts per gold task of :data:`TASKS` (right, extracted and stated MES,
    executable plans, instructions)."""
    table: Nested = {}
    for t, h, p, g, e, k in zip(TASKS, hit, n_pred, n_gold, n_executable, n_items, strict=True):
        table[t] = {"mes_precision": _ratio(int(h), int(p)), "mes_recall": _ratio(int(h), int(g)),
                    "executable_proportion": _ratio(int(e), int(k))}
    keys = ("mes_precision", "mes_recall", "executable_proportion")
    table["Average"] = {k: _mean(table[t][k] for t in TASKS) for k in keys}
    return table


# --- flattening and bootstrap -----------------------------------------------------------------------

def flatten(tree: Mapping[str, Any], prefix: tuple[str, ...] = ()) -> dict[tuple[str, ...], float]:
    """``{"a": {"b": 1.0}}`` -> ``{("a", "b"): 1.0}`` (numbers only).

    >>> flatten({"t": {"x": {"p": 1.0}, "n": 3}})
    {('t', 'x', 'p'): 1.0, ('t', 'n'): 3.0}
    """
    out: dict[tuple[str, ...], float] = {}
    for k, v in tree.items():
        if isinstance(v, Mapping):
            out.update(flatten(v, (*prefix, k)))
        elif isinstance(v, int | float) and not isinstance(v, bool):
            out[(*prefix, k)] = float(v)
    return out


def metric_name(path: tuple[str, ...]) -> str:
    """A stable MLflow metric name for a table cell: ``table4.exeplan.drill.precision``; characters MLflow
    refuses in a name (a comma, an apostrophe) become ``_``.

    >>> metric_name(("by_writer_kind", "conditions, negation", "exeplan"))
    'by_writer_kind.conditions__negation.exeplan'
    """
    return ".".join(_UNSAFE.sub("_", p.replace(" ", "_")) for p in path)


#: What MLflow does not allow in a metric name (it allows alphanumerics, ``_ - . / :`` and spaces).
_UNSAFE = re.compile(r"[^\w\-./: ]")


#: Resamples per task when the bootstrap is spread over processes (each task ships ``statistic`` once).
BOOTSTRAP_CHUNK: int = 50


def _flat_stats(statistic: Callable[[np.ndarray], Mapping[str, Any]], draws: Sequence[np.ndarray]
                ) -> list[dict[tuple[str, ...], Any]]:
    return [flatten(statistic(idx)) for idx in draws]


def _map_chunks(statistic: Callable[[np.ndarray], Mapping[str, Any]], draws: list[np.ndarray], jobs: int | None,
                progress: Any) -> Iterable[list[dict[tuple[str, ...], Any]]]:
    """``_flat_stats`` of consecutive chunks of ``draws``, in order, on ``jobs`` processes."""
    from exeplan.parallel import resolve_jobs

    chunks = [draws[i:i + BOOTSTRAP_CHUNK] for i in range(0, len(draws), BOOTSTRAP_CHUNK)]
    n = min(resolve_jobs(jobs), len(chunks))
    if n <= 1:
        results: Iterable[list[dict[tuple[str, ...], Any]]] = (_flat_stats(statistic, c) for c in chunks)
    else:
        from joblib import Parallel, delayed

        results = Parallel(n_jobs=n, backend="loky", return_as="generator")(
            delayed(_flat_stats)(statistic, c) for c in chunks)
    for chunk, out in zip(chunks, results, strict=True):
        if progress is not None:
            progress.update(len(chunk))
        yield out


#: A cell's successes and trials (``(k, n)``: the cell is ``k / n``), for the Wilson interval at 0 or 1.
Trials = Mapping[tuple[str, ...], tuple[int, int]]


def wilson_interval(successes: int, trials: int, level: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of the proportion ``successes / trials`` (:func:`scipy.stats.binomtest`).

    At 0 or 1 every bootstrap resample gives the same proportion, so a bootstrap interval is the point
    ``[1, 1]``; Wilson's is not, and shrinks with the number of trials.

    >>> lo, hi = wilson_interval(60, 60)
    >>> round(lo, 4), hi
    (0.9398, 1.0)
    """
    from scipy.stats import binomtest

    ci = binomtest(successes, trials).proportion_ci(confidence_level=level, method="wilson")
    return float(max(ci.low, 0.0)), float(min(ci.high, 1.0))


def bca_intervals(observed: np.ndarray, resampled: np.ndarray, jackknife: np.ndarray,
                  level: float = 0.95) -> np.ndarray:
    """BCa intervals (:func:`scipy.stats.bootstrap`, ``method="BCa"``) from a precomputed bootstrap.

    Parameters
    ----------
    observed : array of shape (k,)
        The ``k`` statistics on the whole sample.
    resampled : array of shape (k, B)
        The statistics on each of ``B`` bootstrap resamples.
    jackknife : array of shape (k, n)
        The statistics with item ``i`` left out (column ``i``), for the acceleration.
    level : float

    Returns
    -------
    array of shape (k, 2)
        ``[low, high]`` per statistic; NaN where BCa is undefined (a degenerate bootstrap distribution).

    Notes
    -----
    scipy computes the bias correction and acceleration from ``resampled`` (passed as an earlier
    ``bootstrap_result``, with no new resamples) and from the statistic of its jackknife samples of the
    item indices, which here looks the values up in ``jackknife`` (a leave-one-out sample of ``0..n-1``
    misses the item ``n(n-1)/2 - sum``). The resamples stay exeplan's, drawn once for every statistic and
    computed on any number of processes.
    """
    import warnings
    from types import SimpleNamespace

    from scipy.stats import DegenerateDataWarning, bootstrap

    k, n = jackknife.shape
    if k == 0:
        return np.empty((0, 2))
    total = n * (n - 1) // 2

    def lookup(idx: np.ndarray, axis: int = -1) -> np.ndarray:
        if idx.ndim == 1:  # the whole sample
            return observed
        return jackknife[:, total - idx.sum(axis=-1)]

    with warnings.catch_warnings(), np.errstate(divide="ignore", invalid="ignore"):
        # Degenerate distributions are expected (a cell every resample agrees on): they come back NaN
        # and the caller picks another interval; scipy's warning would only repeat that.
        warnings.simplefilter("ignore", DegenerateDataWarning)
        warnings.simplefilter("ignore", RuntimeWarning)
        res = bootstrap((np.arange(n),), lookup, n_resamples=0, vectorized=True, method="BCa",
                        confidence_level=level, bootstrap_result=SimpleNamespace(bootstrap_distribution=resampled))
    return np.stack([np.asarray(res.confidence_interval.low, dtype=float).reshape(k),
                     np.asarray(res.confidence_interval.high, dtype=float).reshape(k)], axis=1)


def intervals(observed: Mapping[tuple[str, ...], float], resampled: Mapping[tuple[str, ...], Sequence[float]],
              jackknife: Mapping[tuple[str, ...], Sequence[float]] | None, *, n_resamples: int,
              level: float = 0.95, trials: Trials | None = None) -> dict[tuple[str, ...], tuple[float, float]]:
    """One interval per statistic: Wilson at 0 or 1, else BCa where it applies, else the percentile interval.

    - A proportion at 0 or 1 (``observed`` is 0.0 or 1.0 and ``trials`` gives its ``(k, n)``, ``n > 0``)
      gets :func:`wilson_interval`.
    - A statistic defined on the whole sample, on every resample and on every jackknife sample gets BCa
      (:func:`bca_intervals`), unless its bootstrap distribution is degenerate.
    - The rest (a Table 3 cell undefined on some resamples, a difference every resample agrees on) gets
      the percentile interval of the resamples where it is defined.

    Parameters
    ----------
    observed : mapping
        Each statistic's value on the whole sample (a path absent: undefined there).
    resampled : mapping
        Each statistic's values on the resamples where it is defined.
    jackknife : mapping, optional
        Each statistic's leave-one-out values (NaN where undefined); None: no BCa.
    n_resamples : int
        The number of resamples (a statistic with fewer values in ``resampled`` is not always defined).
    """
    alpha = (1.0 - level) / 2.0
    out: dict[tuple[str, ...], tuple[float, float]] = {}
    bca_paths = []
    for path, vals in resampled.items():
        value = observed.get(path)
        k_n = (trials or {}).get(path)
        if value in (0.0, 1.0) and k_n is not None and k_n[1] > 0:
            out[path] = wilson_interval(*k_n, level=level)
            continue
        jack = None if jackknife is None else jackknife.get(path)
        if (value is not None and len(vals) == n_resamples and jack is not None and len(jack) > 1
                and np.isfinite(jack).all() and np.isfinite(vals).all()):
            bca_paths.append(path)
        out[path] = (float(np.quantile(vals, alpha)), float(np.quantile(vals, 1.0 - alpha)))
    if bca_paths and jackknife is not None:
        ci = bca_intervals(np.array([observed[p] for p in bca_paths], dtype=float),
                           np.array([resampled[p] for p in bca_paths], dtype=float),
                           np.array([jackknife[p] for p in bca_paths], dtype=float), level)
        for path, (lo, hi) in zip(bca_paths, ci, strict=True):
            if np.isfinite(lo) and np.isfinite(hi):
                out[path] = (float(lo), float(hi))
    return out


def bootstrap_ci(n_items: int, statistic: Callable[[np.ndarray], Mapping[str, Any]], *,
                 rng: np.random.Generator, n_resamples: int = 1000, level: float = 0.95, jobs: int | None = 1,
                 progress: Any = None, trials: Trials | None = None) -> dict[tuple[str, ...], tuple[float, float]]:
    """Bootstrap intervals of every number ``statistic`` returns, resampling items (see :func:`intervals`).

    BCa (bias-corrected and accelerated) where it applies, Wilson score intervals for proportions at 0
    or 1 (with ``trials``), else percentile intervals.

    Parameters
    ----------
    n_items : int
        Number of instructions; each resample draws ``n_items`` indices with replacement.
    statistic : callable
        Maps an index array to a nested dict of numbers (e.g. a table).
    rng : numpy.random.Generator
        The source of randomness (a seed reproduces the intervals exactly).
    jobs : int, optional
        Processes computing the resamples' statistics (``None``: all cores); the intervals are the same
        for any number. ``statistic`` then goes to loky workers (cloudpickle: closures are fine).
    progress : object with ``update(n)``, optional
        Told after each chunk of resamples and of jackknife samples (``n_resamples + n_items`` in all).
    trials : mapping, optional
        Per flattened path, the ``(successes, trials)`` of a cell that is a proportion, on the whole
        sample: at 0 or 1 it gets the Wilson interval.

    Examples
    --------
    >>> x = np.array([0.0, 1.0, 1.0, 1.0])
    >>> ci = bootstrap_ci(4, lambda idx: {"mean": float(x[idx].mean())}, rng=np.random.default_rng(0))
    >>> lo, hi = ci[("mean",)]
    >>> 0.0 <= lo <= 0.75 <= hi <= 1.0
    True
    """
    if n_items == 0:
        return {}
    # Every resample's indices are drawn here, in order, whatever the number of processes: the same
    # stream as one draw per resample, so the intervals do not depend on ``jobs``. The jackknife samples
    # (each item left out once) follow them through the same processes.
    draws = [rng.integers(0, n_items, size=n_items) for _ in range(n_resamples)]
    everything = np.arange(n_items)
    leave_one_out = [np.delete(everything, i) for i in range(n_items)] if n_items > 1 else []
    samples: dict[tuple[str, ...], list[float]] = {}
    jack: dict[tuple[str, ...], np.ndarray] = {}
    for b, flat in enumerate(f for stats in _map_chunks(statistic, draws + leave_one_out, jobs, progress)
                             for f in stats):
        if b < n_resamples:
            for path, value in flat.items():
                samples.setdefault(path, []).append(value)
            continue
        i = b - n_resamples
        for path, value in flat.items():
            jack.setdefault(path, np.full(n_items, np.nan))[i] = value
    observed = flatten(statistic(everything))
    return intervals(observed, samples, jack if leave_one_out else None, n_resamples=n_resamples, level=level,
                     trials=trials)
