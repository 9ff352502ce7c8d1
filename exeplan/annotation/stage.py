"""The annotation stage end to end: corpus units, self-training runs, the lab-set Table 3, HuRIC.

- :func:`labelled_corpus` -- the store's units with their labels (the simulated crowd's gold, or the
  labels people made in ``store/labels.parquet``).
- :func:`split_for_selftrain` -- stratified seeds and test units, and the unlabelled pool (the paper's
  50 / 4000 / 50).
- :func:`run_selftrain` -- Algorithm 1 for one classifier and feature space; returns the detector (the
  final model, with the pool's self-assigned labels) and the learning curve, logged to MLflow.
- :func:`lab_table` -- formula detection on the lab set (``crowd/lab.jsonl``), per formula over
  instructions, transitions from consecutive predicted sub-goals in mention order.
- :func:`table3` -- the four columns of the paper's Table 3 (SVM / NB x TC / nonTC).
- :func:`huric_report` -- parser accuracy and false detections on HuRIC.

Examples
--------
>>> sorted(PAPER_TABLE3["SVM"]["TC"]["Average"].items())
[('precision', 0.99), ('recall', 0.98)]
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from exeplan.annotation.data import (
    current_labels,
    formulas_in_mention_order,
    match_gold,
    read_gold_units,
    store_instructions,
)
from exeplan.annotation.detector import SubgoalDetector, make_classifier
from exeplan.annotation.features import UnitVectorizer
from exeplan.annotation.linear_svm import WarmLinearSVC
from exeplan.annotation.parsing import ParsedInstruction, Parser, Unit
from exeplan.annotation.selftrain import SelfTrainResult, self_train, stratified_sample
from exeplan.metrics import formula_detection
from exeplan.paper import PAPER
from exeplan.vocabulary import LABELS, formulas_of
from exeplan.workspace import Workspace, atomic_write_json

Log = Callable[[str], None]

#: The paper's Table 3 (precision, recall), for the side-by-side report.
PAPER_TABLE3: dict[str, Any] = PAPER["table3"]

CLASSIFIER_NAMES = {"svm": "SVM", "nb": "NB"}
FEATURE_SPACE_NAMES = {"tc": "TC", "nontc": "nonTC"}
#: The four detectors of Table 3: (classifier name, feature space name, classifier, features).
DETECTORS: tuple[tuple[str, str, str, str], ...] = tuple(
    (CLASSIFIER_NAMES[c], FEATURE_SPACE_NAMES[f], c, f) for c in CLASSIFIER_NAMES for f in FEATURE_SPACE_NAMES)


def selftrained_detector_path(workspace: Workspace, classifier: str, features: str) -> Path:
    """Where :func:`table3` keeps a self-trained detector: ``models/annotation/detector-svm-tc.json``."""
    return workspace.models / "annotation" / f"detector-{classifier}-{features}.json"


def table3_report_path(workspace: Workspace) -> Path:
    """Where :func:`table3` writes its report: ``reports/annotation_table3.json``."""
    return workspace.reports / "annotation_table3.json"


@dataclass(frozen=True)
class LabelledCorpus:
    """The store's parsed instructions, all their units, and labels for the units that have one."""

    instructions: list[ParsedInstruction]
    units: list[Unit]
    labels: dict[str, str]  # unit key -> label
    source: str  # "gold" or "file"


def labelled_corpus(workspace: Workspace, parser: Parser | None = None, source: str = "gold",
                    log: Log = print) -> LabelledCorpus:
    """The store's units with labels from the crowd's gold (``source="gold"``) or ``store/labels.parquet``."""
    parser = parser or Parser(workspace)
    instructions = store_instructions(workspace, parser)
    units = [u for ins in instructions for u in ins.units]
    if source == "gold":
        labels = match_gold(instructions, read_gold_units(workspace))
    elif source == "file":
        labels = {k: v for k, v in current_labels(workspace).items()}
        labels = {u.key: labels[u.key] for u in units if u.key in labels}
    else:
        raise ValueError(f"source must be 'gold' or 'file', not {source!r}")
    log(f"{len(instructions)} instructions, {len(units)} units, {len(labels)} labelled ({source})")
    return LabelledCorpus(instructions, units, labels, source)


@dataclass(frozen=True)
class Split:
    """Indices into ``LabelledCorpus.units``: seeds and test (labelled, stratified) and the pool."""

    seed: np.ndarray
    test: np.ndarray
    pool: np.ndarray


def split_for_selftrain(corpus: LabelledCorpus, rng: np.random.Generator, n_seed: int = 50,
                        n_unlabelled: int = 4000, n_test: int = 50) -> Split:
    """Stratified test and seed units from the labelled ones; ``n_unlabelled`` random others as the pool."""
    labelled = np.array([i for i, u in enumerate(corpus.units) if u.key in corpus.labels])
    labs = [corpus.labels[corpus.units[i].key] for i in labelled]
    missing = sorted(set(LABELS) - set(labs))
    if missing:
        raise ValueError(f"no labelled unit has the label(s) {missing}: seeds must represent all four labels")
    test = labelled[stratified_sample(labs, n_test, rng)]
    taken = set(test.tolist())
    keep = np.array([k for k, i in enumerate(labelled) if i not in taken])
    seed = labelled[keep[stratified_sample([labs[k] for k in keep], n_seed, rng)]]
    taken |= set(seed.tolist())
    rest = np.array([i for i in range(len(corpus.units)) if i not in taken])
    pool = rng.permutation(rest)[: min(n_unlabelled, len(rest))]
    return Split(seed=seed, test=test, pool=pool)


@dataclass(frozen=True)
class SelfTrainRun:
    detector: SubgoalDetector
    result: SelfTrainResult
    pool_gold_agreement: float  # share of self-assigned pool labels equal to gold (where gold is known)
    info: dict[str, Any]


def selftrain_estimator(classifier: str, mode: str, C: float = 1.0, alpha: float = 0.1) -> Any:
    """The base estimator of Algorithm 1: in ``fast`` mode the SVM is the warm-started
    :class:`~exeplan.annotation.linear_svm.WarmLinearSVC` (the same problem as the detector's ``LinearSVC``);
    otherwise, and for NB, the detector's own (:func:`~exeplan.annotation.detector.make_classifier`)."""
    if classifier == "svm" and mode == "fast":
        return WarmLinearSVC(C=C, tol=1e-5)
    return make_classifier(classifier, C, alpha)


def compute_selftrain(corpus: LabelledCorpus, split: Split, *, classifier: str = "svm", features: str = "tc",
                      mode: str = "fast", C: float = 1.0, alpha: float = 0.1, eval_every: int = 100,
                      progress: bool = False, position: int | None = None) -> SelfTrainRun:
    """Algorithm 1 for one classifier / feature space, without logging (what a worker process runs).

    ``progress`` shows a bar of the units added (at ``position`` among others' bars).
    """
    from exeplan.parallel import progress as bar_of

    units = corpus.units
    vec = UnitVectorizer(features).fit([units[i] for i in (*split.seed, *split.pool)])
    X = vec.transform(units)  # all at once: neighbours give preSubg/nextSubg
    y = np.array([corpus.labels.get(u.key, "") for u in units], dtype=object)
    params = {"classifier": classifier, "features": features, "mode": mode, "C": C, "alpha": alpha,
              "n_seed": len(split.seed), "n_unlabelled": len(split.pool), "n_test": len(split.test),
              "eval_every": eval_every, "labels": corpus.source}
    from threadpoolctl import threadpool_limits

    # One BLAS thread: a product's sums then come out the same in this process and in a worker (whose
    # thread count loky sets), so the detectors are the same bytes for any --jobs.
    with bar_of(len(split.pool), f"selftrain {classifier}-{features}", enabled=progress, unit="unit",
                position=position) as bar, threadpool_limits(limits=1):
        res = self_train(X[split.seed], y[split.seed], X[split.pool], X[split.test], y[split.test],
                         selftrain_estimator(classifier, mode, C, alpha), mode=mode, eval_every=eval_every,
                         progress=bar.update)
    known = [k for k, i in enumerate(split.pool) if y[i]]
    agree = float(np.mean([res.labels[k] == y[split.pool[k]] for k in known])) if known else float("nan")
    det = SubgoalDetector(classifier, features, C=C, alpha=alpha).set_model(vec, res.model)
    return SelfTrainRun(det, res, agree, params)


def log_selftrain(run: SelfTrainRun, workspace: Workspace) -> None:
    """The learning curve of ``run`` to MLflow (a nested run): the metric series over the additions."""
    from exeplan import tracking

    p = run.info
    with tracking.run(workspace, f"selftrain-{p['classifier']}-{p['features']}-{p['mode']}", params=p, nested=True):
        for (n, acc), (_, mac) in zip(run.result.curve, run.result.macro_curve, strict=True):
            tracking.log_metrics({"selftrain.test.precision": acc, "selftrain.test.macro_precision": mac}, step=n)
        tracking.log_metrics({"selftrain.seconds": run.result.seconds, "selftrain.fits": run.result.n_fits})


def selftrain_summary(run: SelfTrainRun) -> str:
    r, p = run.result, run.info
    return (f"self-training {p['classifier']}/{p['features']} ({p['mode']}): test precision {r.final_precision:.3f}, "
            f"pool labels = known labels on {run.pool_gold_agreement:.3f}, {r.n_fits} fits, {r.seconds:.1f} s")


def run_selftrain(corpus: LabelledCorpus, split: Split, *, classifier: str = "svm", features: str = "tc",
                  mode: str = "fast", C: float = 1.0, alpha: float = 0.1, eval_every: int = 100,
                  workspace: Workspace | None = None, track: bool = False, log: Log = print,
                  progress: bool = False) -> SelfTrainRun:
    """Algorithm 1 for one classifier / feature space (see :mod:`exeplan.annotation.selftrain`).

    With ``track``, the learning curve is logged to MLflow (``workspace``'s store) as the metric series
    ``selftrain.test.precision`` (and ``selftrain.test.macro_precision``) over the number of additions.
    """
    run = compute_selftrain(corpus, split, classifier=classifier, features=features, mode=mode, C=C, alpha=alpha,
                            eval_every=eval_every, progress=progress)
    if track and workspace is not None:
        log_selftrain(run, workspace)
    log(selftrain_summary(run))
    return run


def selftrain_all(corpus: LabelledCorpus, split: Split, specs: Sequence[tuple[str, str]], *, jobs: int | None = None,
                  progress: bool = False, **kwargs: Any) -> list[SelfTrainRun]:
    """:func:`compute_selftrain` for each ``(classifier, features)`` of ``specs``, on ``jobs`` processes.

    The runs are independent and each is deterministic, so the results (in ``specs`` order) are the same
    for any number of processes; loky workers, as scikit-learn's own parallelism uses.
    """
    from exeplan.parallel import resolve_jobs

    n = min(resolve_jobs(jobs), len(specs))
    tasks = [dict(classifier=c, features=f, progress=progress, position=k, **kwargs) for k, (c, f) in enumerate(specs)]
    if n <= 1:
        return [compute_selftrain(corpus, split, **t) for t in tasks]
    from joblib import Parallel, delayed

    return list(Parallel(n_jobs=n, backend="loky")(delayed(compute_selftrain)(corpus, split, **t) for t in tasks))


# --- the lab set ------------------------------------------------------------------------------------

def read_lab(path: Path) -> list[dict[str, Any]]:
    """The generated lab set's records (``Artifacts(ws).generated_lab()``), one JSON object a line."""
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist: run the simulated crowd first")
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def lab_predictions(records: Sequence[dict[str, Any]], detector: SubgoalDetector, parser: Parser
                    ) -> list[list[tuple[Unit, str]]]:
    """Per lab instruction, ``[(unit, predicted label)]`` in text order."""
    parsed = parser.parse_instructions([str(r["text"]) for r in records], ids=[str(r["id"]) for r in records])
    units = [u for ins in parsed for u in ins.units]
    labels = detector.predict(units) if units else []
    out: dict[str, list[tuple[Unit, str]]] = {str(r["id"]): [] for r in records}
    for u, lab in zip(units, labels, strict=True):
        out[u.instruction_id].append((u, lab))
    return [out[str(r["id"])] for r in records]


#: ``order(units, labels) -> sub-goals in execution order`` (e.g. the planning stage's temporal cues).
Order = Callable[[list[Unit], list[str]], list[str]]


def lab_table(records: Sequence[dict[str, Any]], detector: SubgoalDetector, parser: Parser,
              order: Order | None = None) -> dict[str, Any]:
    """Table 3 for one detector on the lab set (formula detection per instruction).

    Without ``order``, transitions come from consecutive predicted sub-goals in mention order; with
    it, from the sequence ``order`` returns (the planning stage passes its temporal-cue ordering).
    """
    preds = lab_predictions(records, detector, parser)
    gold = [formulas_of(r["gold"]["subgoals"]) for r in records]
    if order is None:
        predicted = [formulas_in_mention_order([lab for _, lab in p]) for p in preds]
    else:
        predicted = [formulas_of(order([u for u, _ in p], [lab for _, lab in p])) for p in preds]
    return formula_detection(gold, predicted)


#: The modes of Algorithm 1 that :func:`compare_modes` runs side by side, the reference first.
MODES = ("faithful", "fast", "batch")


def compare_modes(workspace: Workspace, out: Path, *, parser: Parser, source: str = "gold", seed: int = 7,
                  n_seed: int = 50, n_unlabelled: int = 4000, n_test: int = 50, C: float = 1.0,
                  eval_every: int = 100, track: bool = True, log: Log = print,
                  progress: bool = False) -> dict[str, dict[str, Any]]:
    """Algorithm 1 (SVM, TC) in each of :data:`MODES` on one split, written to ``out`` as JSON.

    Returns, per mode, its seconds, fits, final test precision, the crowd pool's agreement with the gold,
    and the share of pool labels equal to the faithful mode's.
    """
    corpus = labelled_corpus(workspace, parser, source, log=log)
    split = split_for_selftrain(corpus, np.random.default_rng(seed), n_seed, n_unlabelled, n_test)
    runs = {m: run_selftrain(corpus, split, mode=m, C=C, eval_every=eval_every, workspace=workspace, track=track,
                             progress=progress, log=log) for m in MODES}
    base = runs[MODES[0]].result
    summary = {m: {"seconds": r.result.seconds, "fits": r.result.n_fits,
                   "agreement_with_faithful": float(np.mean(r.result.labels == base.labels)) if m != MODES[0] else 1.0,
                   "final_test_precision": r.result.final_precision, "pool_gold_agreement": r.pool_gold_agreement}
               for m, r in runs.items()}
    atomic_write_json(out, summary)
    return summary


def table3(workspace: Workspace, lab: Path, *, parser: Parser | None = None, seed: int = 7, n_seed: int = 50,
           n_unlabelled: int = 4000, n_test: int = 50, mode: str = "fast", source: str = "gold",
           eval_every: int = 100, C: float = 1.0, alpha: float = 0.1, track: bool = True,
           log: Log = print, jobs: int | None = None, progress: bool = False) -> dict[str, Any]:
    """The paper's Table 3 on the simulated lab set: SVM / NB x TC / nonTC, each self-trained.

    ``lab`` is the generated lab set (``Artifacts(ws).generated_lab()``). The same seeds, pool and test
    units serve all four detectors, self-trained on ``jobs`` processes
    (default: all cores; the same results for any number), with a progress bar each if ``progress``.
    Detectors are saved as
    ``models/annotation/detector-<clf>-<features>.json``; the tables as
    ``reports/annotation_table3.json``.
    """
    parser = parser or Parser(workspace)
    corpus = labelled_corpus(workspace, parser, source, log)
    rng = np.random.default_rng(seed)
    split = split_for_selftrain(corpus, rng, n_seed, n_unlabelled, n_test)
    records = read_lab(lab)
    out: dict[str, Any] = {"SVM": {}, "NB": {}}
    curves: dict[str, Any] = {}

    # The SVMs first: with two processes they run side by side and the NBs (seconds) follow.
    specs = [(clf, feats) for clf in ("svm", "nb") for feats in ("tc", "nontc")]

    def body() -> None:
        runs = selftrain_all(corpus, split, specs, jobs=jobs, progress=progress, mode=mode, C=C, alpha=alpha,
                             eval_every=eval_every)
        for (clf, feats), run in zip(specs, runs, strict=True):
            if track:
                log_selftrain(run, workspace)
            log(selftrain_summary(run))
            run.detector.save(selftrained_detector_path(workspace, clf, feats))
            table = lab_table(records, run.detector, parser)
            out[CLASSIFIER_NAMES[clf]][FEATURE_SPACE_NAMES[feats]] = table
            curves[f"{clf}-{feats}"] = {"curve": run.result.curve, "fits": run.result.n_fits,
                                        "seconds": run.result.seconds,
                                        "pool_gold_agreement": run.pool_gold_agreement}
            if track:
                from exeplan import tracking
                from exeplan.metrics import metric_name

                # The names of tables.json's cells: table3.SVM.TC.Average.recall.
                tracking.log_metrics({metric_name(("table3", CLASSIFIER_NAMES[clf], FEATURE_SPACE_NAMES[feats],
                                                   f, m)): v[m] for f, v in table.items()
                                      for m in ("precision", "recall")})

    # The instructions that hold a seed or test clause: the held-out evaluation leaves them out.
    labelled_instructions = sorted({corpus.units[i].instruction_id for i in (*split.seed, *split.test)})
    t0 = time.perf_counter()
    if track:
        from exeplan import tracking

        with tracking.run(workspace, "annotation-table3", params={"seed": seed, "n_seed": n_seed,
                                                                  "n_unlabelled": n_unlabelled, "n_test": n_test,
                                                                  "mode": mode, "labels": source}):
            body()
    else:
        body()
    report = {"table3": out, "selftrain": curves, "seconds": time.perf_counter() - t0,
              "n_lab_instructions": len(records), "split": {"seed": len(split.seed), "pool": len(split.pool),
                                                            "test": len(split.test),
                                                            "labelled_instructions": labelled_instructions}}
    atomic_write_json(table3_report_path(workspace), report)
    return report


def format_table3(table: dict[str, Any], paper: dict[str, Any] = PAPER_TABLE3) -> str:
    """Table 3 as text, each cell ``ours (paper)``."""
    cols = [(c, f) for c in ("SVM", "NB") for f in ("TC", "nonTC")]
    rows = [r for r in ("CleanSpot", "DrillHole", "InstallScrew", "tranCD", "tranDC", "tranCI", "tranIC",
                        "tranDI", "tranID", "Average")
            if any(r in table.get(c, {}).get(f, {}) for c, f in cols)]
    head = f"{'':14}" + "".join(f"{c + ' ' + f:>30}" for c, f in cols)
    sub = f"{'':14}" + "".join(f"{'precision':>15}{'recall':>15}" for _ in cols)
    lines = [head, sub]
    for r in rows:
        cells = []
        for c, f in cols:
            ours = table.get(c, {}).get(f, {}).get(r)
            ref = paper.get(c, {}).get(f, {}).get(r)
            for m in ("precision", "recall"):
                o = "  -  " if ours is None or ours[m] is None else f"{ours[m]:.2f}"
                p = "  -  " if ref is None else f"{ref[m]:.2f}"
                cells.append(f"{o + ' (' + p + ')':>15}")
        lines.append(f"{r:14}" + "".join(cells))
    lines.append("cells: ours (paper's Table 3), on the simulated lab set")
    return "\n".join(lines)


def huric_report(detector: SubgoalDetector, parser: Parser, folder: Any = None) -> dict[str, Any] | None:
    """Parser accuracy and false detections on HuRIC; None when neither ``folder`` nor ``$EXEPLAN_HURIC`` is
    given (:func:`exeplan.annotation.huric.huric_folder`)."""
    from exeplan.annotation.huric import false_detections, huric_folder, parser_accuracy, read_huric

    root = huric_folder(folder)
    if root is None:
        return None
    commands = read_huric(root)
    return {"parser": parser_accuracy(commands, parser.model), "detections": false_detections(commands, detector,
                                                                                              parser)}
