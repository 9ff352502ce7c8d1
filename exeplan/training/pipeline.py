"""``exeplan train``: the sub-goal detector, the MLN weights (1-slack SSVM) and the knowledge base.

Steps (each logged to one MLflow run):

1. The corpus: the store's plan-level instructions (quality-flagged assignments left out). When the
   workspace has no store yet, the simulated crowd is generated (if needed) and ingested first.
2. The detector (annotation's :class:`~exeplan.annotation.detector.SubgoalDetector`) on the units'
   labels: ``labels="gold"`` uses the simulated crowd's gold units (matched with annotation's
   :func:`~exeplan.annotation.data.match_gold`); ``labels="selftrain"`` labels ``n_seed`` stratified
   units by the gold (the paper's 50 hand-labelled seeds) and the rest by annotation's Algorithm 1
   (:func:`~exeplan.annotation.selftrain.self_train`).
3. The SSVM examples: each plan-level instruction ``x`` as the formula vector the trained detector
   and :mod:`exeplan.planning.disambiguation` find in it, with ``y`` its HIT task. Instructions that
   ground no formula are left out (every task scores 0 on them; they carry no information on ``W``).
   :class:`~exeplan.training.ssvm.OneSlackSSVM` fits ``W`` on :class:`~exeplan.planning.mln.PlanModel`.
4. The knowledge base from the MES-level answers (:mod:`exeplan.planning.knowledge`).

Outputs in ``WORKSPACE/models/``: ``detector.json``, ``mln_weights.json``, ``mln_weights.csv``,
``knowledge.json``, ``training.json`` (what was trained on what); ``reports/fig9_mln_weights.png``.
MLflow: parameters (C, tol, max_iter, seed, labels, the data hash), metrics (iterations, final gap,
training accuracy, objective, detector accuracy), artifacts (the weight table JSON and CSV, Fig. 9,
the detector, the knowledge base).
"""

from __future__ import annotations

import csv
import io
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exeplan.annotation.data import match_gold, read_gold_units, store_instructions
from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.parsing import ParsedInstruction, Parser
from exeplan.pipeline.artifacts import Artifacts
from exeplan.planning.knowledge import KnowledgeBase, knowledge_path, read_mes_answers
from exeplan.planning.mln import FormulaWeights, PlanModel, phi
from exeplan.planning.planner import Planner, detector_path, weights_path
from exeplan.spreadsheet import escape_row
from exeplan.training.figures import plot_weights
from exeplan.training.ssvm import OneSlackSSVM
from exeplan.vocabulary import FORMULAS, LABELS, TASKS
from exeplan.workspace import Workspace, atomic_write_json, atomic_write_text, content_hash

Log = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class TrainConfig:
    """What ``exeplan train`` fits, and how.

    Parameters
    ----------
    C, tol, max_iter : SSVM parameters (:class:`~exeplan.training.ssvm.OneSlackSSVM`).
    seed : int
        Seed of every random choice (seed units, the self-training order, the simulated crowd); the
        default 7 is the simulated crowd's default, so the default model is trained on the embedded
        default corpus.
    labels : {"gold", "selftrain"}
        The detector's training labels (module docstring).
    n_seed : int
        Self-training: the number of hand-labelled seed units.
    detector_C : float
        The detector SVM's C.
    crowd_workers : int
        The simulated crowd's size when the workspace has no corpus yet (the paper's 800).
    """

    C: float = 1.0
    tol: float = 1e-4
    max_iter: int = 200
    seed: int = 7
    labels: str = "gold"
    n_seed: int = 50
    detector_C: float = 1.0
    crowd_workers: int = 800


@dataclass(frozen=True, slots=True)
class TrainResult:
    """What a training run produced (paths and numbers)."""

    weights: FormulaWeights
    n_instructions: int
    n_examples: int
    n_units: int
    ssvm_iterations: int
    ssvm_gap: float
    ssvm_objective: float
    ssvm_seconds: float
    train_accuracy: float
    detector_accuracy: float
    data_hash: str
    run_id: str | None

    def summary(self) -> str:
        return (f"trained on {self.n_instructions} instructions ({self.n_units} units, {self.n_examples} "
                f"SSVM examples): SSVM {self.ssvm_iterations} iterations, gap {self.ssvm_gap:.2e}, "
                f"training accuracy {self.train_accuracy:.3f}; detector accuracy {self.detector_accuracy:.3f}")


# --- the corpus --------------------------------------------------------------------------------------------

def ensure_corpus(workspace: Workspace, seed: int = 0, log: Log = print, workers: int = 800) -> None:
    """Make sure the store holds the plan-level instructions: generate and ingest the simulated crowd
    when the workspace has none."""
    if _instructions_path(workspace).exists():
        return
    crowd = workspace.root / "crowd"
    if not sorted(crowd.glob("plan_batch_*.csv")):
        log(f"no corpus in {workspace.root}: generating the simulated crowd (seed {seed})")
        from exeplan.collection.crowd import simulate_crowd

        simulate_crowd(workspace, workers=workers, seed=seed)
    from exeplan.collection.store import CorpusStore

    log("ingesting the crowd's batch files into the store")
    CorpusStore(workspace).ingest(sorted(crowd.glob("*_batch_*.csv")))


def _instructions_path(workspace: Workspace) -> Path:
    """The store's instructions table, through its version pointer."""
    from exeplan.collection.store import CorpusStore

    return CorpusStore(workspace).path("instructions")


def _instruction_tasks(workspace: Workspace) -> dict[str, str]:
    df = pd.read_parquet(_instructions_path(workspace), columns=["instruction_id", "task"])
    return dict(zip(df["instruction_id"].astype(str), df["task"].astype(str), strict=True))


# --- the detector --------------------------------------------------------------------------------------------

def _gold_units(parsed: list[ParsedInstruction], workspace: Workspace) -> tuple[list[Any], list[str]]:
    """The units the simulated crowd's gold labels, and those labels."""
    gold = match_gold(parsed, read_gold_units(workspace))
    units = [u for p in parsed for u in p.units if u.key in gold]
    return units, [gold[u.key] for u in units]


def _self_trained_detector(workspace: Workspace, parser: Parser, config: TrainConfig, log: Log) -> SubgoalDetector:
    """The paper's Algorithm 1 through the annotation stage: ``n_seed`` stratified gold seeds, the rest
    of the corpus self-labelled (SVM over the TC features), the final model as the detector."""
    from exeplan.annotation.stage import labelled_corpus, run_selftrain, split_for_selftrain

    corpus = labelled_corpus(workspace, parser, "gold", log=lambda _m: None)
    split = split_for_selftrain(corpus, np.random.default_rng(config.seed), n_seed=config.n_seed,
                                n_unlabelled=len(corpus.units), n_test=config.n_seed)
    run = run_selftrain(corpus, split, classifier="svm", features="tc", C=config.detector_C,
                        eval_every=max(1, len(split.pool) // 10), log=log)
    return run.detector


# --- the whole run --------------------------------------------------------------------------------------------

def weights_csv(weights: FormulaWeights) -> str:
    """The weight table as CSV: one row per task, one column per formula."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(escape_row(["task", *weights.formulas]))
    for t, row in zip(weights.tasks, weights.table, strict=True):
        w.writerow(escape_row([t, *(f"{v:.6f}" for v in row)]))  # numbers stay numbers
    return buf.getvalue()


def build_examples(planner_like: Planner, parsed: list[ParsedInstruction],
                   tasks: dict[str, str]) -> tuple[list[np.ndarray], list[str]]:
    """``(X, Y)`` of the SSVM: detected formula vectors and HIT tasks (empty detections left out)."""
    X, Y = [], []
    skeletons = planner_like.disambiguate([p.text for p in parsed], [p.instruction_id for p in parsed])
    for p, sk in zip(parsed, skeletons, strict=True):
        task = tasks.get(p.instruction_id)
        if task not in TASKS or not sk.subgoals:
            continue
        X.append(phi(sk.formulas))
        Y.append(task)
    return X, Y


def train(workspace: Workspace, config: TrainConfig = TrainConfig(), log: Log = print,
          track: bool = True, detector: SubgoalDetector | None = None) -> TrainResult:
    """Train the detector, the MLN weights and the knowledge base; save them in the workspace.

    With ``detector`` (e.g. the SVM-TC detector ``exeplan reproduce``'s self-training stage made), that
    detector is used as it is instead of being trained again; its accuracy is measured on the gold units.
    """
    ensure_corpus(workspace, config.seed, log, workers=config.crowd_workers)
    parser = Parser(workspace, progress=False)
    log("parsing the corpus")
    parsed = store_instructions(workspace, parser)
    tasks = _instruction_tasks(workspace)

    units, labels = _gold_units(parsed, workspace)
    if detector is None and config.labels == "selftrain":
        detector = _self_trained_detector(workspace, parser, config, log)
    elif detector is None:
        if config.labels != "gold":
            raise ValueError(f"labels must be 'gold' or 'selftrain', not {config.labels!r}")
        if len(set(labels)) < 2:
            raise RuntimeError("the corpus has too few labelled units to train the detector")
        detector = SubgoalDetector(C=config.detector_C).fit(units, labels)
    # The accuracy is always measured on the gold units (for a self-trained detector: mostly unseen labels).
    det_acc = float(detector.score(units, labels)) if hasattr(detector, "score") else float("nan")
    detector.save(detector_path(workspace))
    log(f"detector: {len(units)} units, training accuracy {det_acc:.3f} -> {detector_path(workspace)}")

    knowledge = KnowledgeBase.from_answers(read_mes_answers(workspace))
    knowledge.save(knowledge_path(workspace))
    log(f"knowledge base: {sum(sum(v.values()) for v in knowledge.n_answers.values())} MES answers "
        f"-> {knowledge_path(workspace)}")

    # The SSVM learns from what the trained detector finds, as the planner will see it at run time.
    interim = Planner(detector=detector, weights=FormulaWeights.uniform(), knowledge=knowledge, parser=parser)
    X, Y = build_examples(interim, parsed, tasks)
    model = PlanModel()
    svm = OneSlackSSVM(model, C=config.C, tol=config.tol, max_iter=config.max_iter).fit(X, Y)
    weights = FormulaWeights.from_vector(svm.w_, model.tasks)
    acc = svm.score(X, Y)
    atomic_write_json(weights_path(workspace), weights.to_json())
    csv_path = atomic_write_text(workspace.models / "mln_weights.csv", weights_csv(weights))
    fig_path = plot_weights(weights, workspace.reports / "fig9_mln_weights.png")
    log(f"SSVM: {len(X)} examples, {svm.n_iter_} iterations, gap {svm.gap_:.2e}, training accuracy "
        f"{acc:.3f} -> {weights_path(workspace)}")

    data_hash = content_hash(_instructions_path(workspace),
                             sorted(zip([u.key for u in units], labels, strict=True)),
                             [x.tolist() for x in X], Y, knowledge.to_json())
    info = {"config": asdict(config), "data_hash": data_hash, "n_instructions": len(parsed),
            "n_units": len(units), "n_examples": len(X), "ssvm": {"iterations": svm.n_iter_, "gap": svm.gap_,
            "objective": svm.objective_, "converged": svm.converged_, "seconds": svm.fit_seconds_},
            "train_accuracy": acc, "detector_accuracy": det_acc, "delta_share": model.share_.tolist(),
            "formulas": list(FORMULAS), "labels": list(LABELS), "trained_at": time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                                          time.gmtime())}
    atomic_write_json(Artifacts(workspace).training_report(), info)

    run_id = None
    if track:
        run_id = _log_mlflow(workspace, config, data_hash, svm, acc, det_acc, len(X),
                             [weights_path(workspace), csv_path, fig_path, detector_path(workspace),
                              knowledge_path(workspace), Artifacts(workspace).training_report()],
                             parser.provenance)
    return TrainResult(weights=weights, n_instructions=len(parsed), n_examples=len(X), n_units=len(units),
                       ssvm_iterations=svm.n_iter_, ssvm_gap=svm.gap_, ssvm_objective=svm.objective_,
                       ssvm_seconds=svm.fit_seconds_, train_accuracy=acc, detector_accuracy=det_acc,
                       data_hash=data_hash, run_id=run_id)


def _log_mlflow(workspace: Workspace, config: TrainConfig, data_hash: str, svm: OneSlackSSVM, acc: float,
                det_acc: float, n_examples: int, artifacts: list[Path],
                parser_provenance: tuple[tuple[str, str], ...] = ()) -> str:
    """The train run: params (with the English model that parsed), metrics, the model files as artifacts,
    the corpus as the run's input and the planner as a registered MLflow model (:mod:`exeplan.mlflow_model`)."""
    import mlflow

    from exeplan import tracking
    from exeplan.mlflow_model import log_corpus, log_planner

    params = {"C": config.C, "tol": config.tol, "max_iter": config.max_iter, "seed": config.seed,
              "labels": config.labels, "n_seed": config.n_seed, "detector_C": config.detector_C,
              "data_hash": data_hash, "n_examples": n_examples, **dict(parser_provenance)}
    with tracking.run(workspace, "train", params=params) as active:
        tracking.log_metrics({"ssvm.iterations": svm.n_iter_, "ssvm.final_gap": svm.gap_,
                              "ssvm.objective": svm.objective_, "ssvm.seconds": svm.fit_seconds_,
                              "ssvm.train_accuracy": acc, "detector.train_accuracy": det_acc})
        for h in svm.history_:
            mlflow.log_metric("ssvm.violation", h["violation"], step=int(h["iteration"]))
        for p in artifacts:
            if Path(p).exists():
                mlflow.log_artifact(str(p), artifact_path="models")
        log_corpus(workspace)
        log_planner([detector_path(workspace), weights_path(workspace), knowledge_path(workspace)])
        return str(active.info.run_id)


def load_training_info(workspace: Workspace) -> dict[str, Any]:
    p = Artifacts(workspace).training_report()
    return json.loads(p.read_text(encoding="utf-8")) if p.exists() else {}

