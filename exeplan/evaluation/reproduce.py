"""``exeplan reproduce``: every stage on the embedded default corpus, the paper's tables and figures.

The pipeline (each a stage with its own cache key)::

    crowd -> ingest -> parse -> selftrain -> train -> plan -> simulate -> report

- ``crowd``: the simulated crowd writes AMT batch-results CSVs, its gold and the lab set.
- ``ingest``: the CSVs go through the same ingest and quality control as real ones.
- ``parse``: every stored sentence is parsed once (the parse cache makes later stages cheap).
- ``selftrain``: Algorithm 1 from 50 seed units for SVM and NB over the TC and nonTC features (the
  four columns of Table 3), with learning curves.
- ``train``: the planner's models: the self-trained SVM-TC detector, the knowledge base learned from
  the MES-level answers, and the MLN weights learned by the 1-slack structural SVM.
- ``plan``: the lab set planned with exePlan and with the literal (LI) baseline.
- ``simulate``: the plans executed in the MuJoCo workcell.
- ``report``: ``tables.json`` (DESIGN section 5.2), ``tables.md`` beside the paper's numbers with
  95% intervals (bootstrap BCa, Wilson at 0 or 1), the figures, and every table cell logged to MLflow.

Caching: a stage's key is the hash of the code, its parameters and the key of the stage before it; a
stage whose key and outputs are unchanged is reused, so a changed parameter re-runs only the stages
from the first one it affects. Everything runs under one MLflow parent run with a nested run per stage.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import closing
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from exeplan.evaluation.evaluate import Gold, goal_met, parse_gold, reaches_goal
from exeplan.metrics import (
    Trials,
    bootstrap_ci,
    flatten,
    formula_detection,
    mes_mapping,
    metric_name,
    plan_identification,
)
from exeplan.plans import Plan
from exeplan.vocabulary import LABELS, TASKS
from exeplan.workspace import StageCache, Workspace, atomic_open, content_hash
from exeplan.world import World

Log = Callable[[str], None]
T = TypeVar("T")

#: The planning methods of the paper's Tables 4 and 5, as ``tables.json`` names them (validated in MuJoCo).
METHODS: tuple[str, ...] = ("literal", "exeplan")
#: The practitioner's baseline (:mod:`exeplan.annotation.tfidf_baseline`): its clauses' sub-goals in mention
#: order through exePlan's interpretation and MLN; a Table 3 column and a method of Tables 4 and 5.
BASELINE: str = "tfidf-svm"
#: Every method ``reproduce`` plans the lab sets with.
PLANNED: tuple[str, ...] = (*METHODS, BASELINE)


@dataclass(frozen=True, slots=True)
class LabSet:
    """One evaluation set of ``reproduce``: where its gold is and where its plans, results and tables go.

    The first of :func:`lab_sets` is the default lab set (``tables.json``); the others are reported beside it.
    """

    name: str
    gold: Path
    out: Path
    tables: Path
    intervals: Path

    def plans(self, method: str) -> Path:
        return self.out / f"plans_{method}.jsonl"

    def sims(self, method: str) -> Path:
        return self.out / f"sim_{method}.jsonl"


def lab_sets(ws: Workspace) -> tuple[LabSet, ...]:
    """The volunteers' lab set (written blind; the default, DESIGN 10) and the generated one beside it."""
    from exeplan.collection.volunteers import split_path

    generated = ws.reports / "generated_lab"
    return (LabSet("volunteers", split_path("lab"), ws.reports, ws.reports / "tables.json",
                   ws.reports / "intervals.json"),
            LabSet("generated", ws.crowd / "lab.jsonl", generated, ws.reports / "tables_generated_lab.json",
                   generated / "intervals.json"))


@dataclass(frozen=True, slots=True)
class ReproduceConfig:
    """Everything a reproduce run depends on besides the code.

    Parameters
    ----------
    seed : int
        The one seed of the run (the crowd, the seed units, the bootstrap).
    workers, instructions, volunteers : int
        Sizes of the simulated crowd (``instructions`` default: 3 per worker) and of the lab set.
    n_seed, n_unlabelled, n_test : int
        Algorithm 1's sizes (the paper's 50 / 4000 / 50).
    selftrain_mode : str
        ``fast`` (same labels as the faithful mode without the useless refits) or ``faithful``.
    detector_C, C, tol, max_iter : float, float, float, int
        The detector SVM's C; the structural SVM's C, tolerance and iteration cap.
    bootstrap : int
        Bootstrap resamples for the confidence intervals.
    simulate : bool
        Validate the plans in the MuJoCo workcell.
    huric : str or None
        HuRIC's folder for the false detections on real robot commands (evaluation only); None: the one
        ``$EXEPLAN_HURIC`` names, else they are skipped. HuRIC is not shipped with exeplan.
    """

    seed: int = 7
    workers: int = 800
    instructions: int | None = None
    volunteers: int = 20
    n_seed: int = 50
    n_unlabelled: int = 4000
    n_test: int = 50
    selftrain_mode: str = "fast"
    detector_C: float = 1.0
    C: float = 1.0
    tol: float = 1e-4
    max_iter: int = 200
    bootstrap: int = 1000
    simulate: bool = True
    huric: str | None = None


@dataclass(frozen=True, slots=True)
class StageOutcome:
    name: str
    reused: bool
    seconds: float
    summary: str


@dataclass
class ReproduceResult:
    tables: dict[str, Any]
    stages: list[StageOutcome] = field(default_factory=list)
    run_id: str | None = None

    @property
    def reused(self) -> list[str]:
        return [s.name for s in self.stages if s.reused]


# --- the stages ---------------------------------------------------------------------------------------

def _code_hash() -> str:
    """The hash of the package's own source (not its faces): changed code re-runs the stages."""
    root = Path(__file__).resolve().parents[1]
    files = sorted(p for p in root.rglob("*.py") if not {"dashboards", "commands"} & set(p.parts))
    return content_hash(*[p.relative_to(root).as_posix() for p in files], *files)


def _read_jsonl(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _counted(results: Iterator[T], bar: Any) -> Iterator[T]:
    """``results`` unchanged, one step of ``bar`` for each."""
    for r in results:
        bar.update(1)
        yield r


def _write_jsonl(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    with atomic_open(path) as fh:
        for row in rows:
            fh.write(json.dumps(row, ensure_ascii=False) + "\n")


class _Run:
    """One reproduce run: the workspace, the configuration and the stages' functions."""

    def __init__(self, workspace: Workspace, config: ReproduceConfig, log: Log, *, jobs: int | None = None,
                 progress: bool = False) -> None:
        self.ws = workspace
        self.config = config
        self.log = log
        self.jobs = jobs  # how the work is spread, not what it computes: no stage's key depends on it
        self.progress = progress
        self._parser: Any = None

    @property
    def parser(self) -> Any:
        from exeplan.annotation.parsing import Parser

        if self._parser is None:
            self._parser = Parser(self.ws, progress=False)
        return self._parser

    # Each stage returns a one-line summary.

    def crowd(self) -> str:
        from exeplan.collection.crowd import simulate_crowd

        c = self.config
        report = simulate_crowd(self.ws, workers=c.workers, instructions=c.instructions, seed=c.seed,
                                volunteers=c.volunteers)
        return (f"{report.workers} workers, {report.instructions} instructions, "
                f"{c.volunteers * 3} lab instructions")

    def ingest(self) -> str:
        from exeplan.collection.store import CorpusStore

        store = CorpusStore(self.ws)
        files = sorted(self.ws.crowd.glob("*_batch_*.csv"))
        store.ingest(files)
        n = {name: len(store.table(name)) for name in ("assignments", "instructions", "sentences", "qc_flags")}
        return (f"{len(files)} batch files: {n['assignments']} assignments, {n['instructions']} instructions, "
                f"{n['sentences']} sentences, {n['qc_flags']} quality flags")

    def parse(self) -> str:
        from exeplan.annotation.data import store_instructions

        parsed = store_instructions(self.ws, self.parser)
        return f"{len(parsed)} instructions, {sum(len(p.units) for p in parsed)} clause units"

    def selftrain(self) -> str:
        from exeplan.annotation.stage import table3

        c = self.config
        report = table3(self.ws, parser=self.parser, seed=c.seed, n_seed=c.n_seed, n_unlabelled=c.n_unlabelled,
                        n_test=c.n_test, mode=c.selftrain_mode, C=c.detector_C, track=True, log=lambda _m: None,
                        jobs=self.jobs, progress=self.progress)
        curves = report["selftrain"]
        return ", ".join(f"{k} test precision {v['curve'][-1][1]:.2f}" for k, v in curves.items())

    def train(self) -> str:
        from exeplan.annotation.detector import SubgoalDetector
        from exeplan.annotation.stage import selftrained_detector_path
        from exeplan.training.pipeline import TrainConfig, train

        c = self.config
        detector = SubgoalDetector.load(selftrained_detector_path(self.ws, "svm", "tc"))
        result = train(self.ws, TrainConfig(C=c.C, tol=c.tol, max_iter=c.max_iter, seed=c.seed,
                                            labels="selftrain", n_seed=c.n_seed, detector_C=c.detector_C),
                       log=lambda _m: None, detector=detector)
        return result.summary()

    def plan(self) -> str:
        from exeplan.planning.literal import LiteralPlanner
        from exeplan.planning.planner import Planner

        exeplan = Planner.load(self.ws)
        planners = {"exeplan": exeplan, "literal": LiteralPlanner()}
        baseline = practitioners_baseline(self.ws)
        out = []
        for lab in lab_sets(self.ws):
            items = [(str(r["id"]), str(r["text"]), r.get("world")) for r in _read_jsonl(lab.gold)]
            made = {method: [planner.plan(text, world, id=pid) for pid, text, world in items]
                    for method, planner in planners.items()}
            clauses = baseline.labelled_clauses([text for _, text, _ in items])
            made[BASELINE] = [exeplan.plan_clauses(row, text, world, pid, method=BASELINE)
                              for row, (pid, text, world) in zip(clauses, items, strict=True)]
            for method, plans in made.items():
                _write_jsonl(lab.plans(method), [p.to_json() for p in plans])
                out.append(f"{lab.name} {method} {sum(p.executable for p in plans)}/{len(plans)} executable")
        return ", ".join(out)

    def simulate(self) -> str:
        from exeplan.parallel import ordered_map, progress
        from exeplan.simulation.validate import validate_plan_json, warm_up

        runs = [(lab, method, [(d, Plan.from_json(d)) for d in _read_jsonl(lab.plans(method))])
                for lab in lab_sets(self.ws) for method in METHODS]
        # Only plans that claim to be executable go to the robot; the others get a notice instead. All
        # the lab sets' plans share one pool, so the workers start once and stay busy to the end.
        todo = [d for _, _, plans in runs for d, p in plans if p.executable]
        with progress(len(todo), "simulate", enabled=self.progress) as bar, \
                closing(ordered_map(validate_plan_json, todo, self.jobs, initializer=warm_up)) as results:
            done = _counted(results, bar)
            out = []
            for lab, method, plans in runs:
                results = [next(done) if p.executable else
                           {"id": p.id, "success": False, "final_world": None, "failure": "not executable: not run",
                            "events": [], "sim_seconds": 0.0} for _, p in plans]
                _write_jsonl(lab.sims(method), results)
                out.append(f"{lab.name} {method} {sum(r['success'] for r in results)}/{len(results)} succeeded")
        return ", ".join(out)

    def report(self) -> str:
        from exeplan.evaluation.tables_md import intervals_json, write_reports
        from exeplan.workspace import atomic_write_json

        default, *others = lab_sets(self.ws)
        spread = {"jobs": self.jobs, "progress": self.progress}
        tables, extras = build_tables(self.ws, self.parser, self.config, default, corpus_checks=True, **spread)
        beside = {lab.name: build_tables(self.ws, self.parser, self.config, lab, **spread) for lab in others}
        for lab in others:
            atomic_write_json(lab.tables, beside[lab.name][0])
            atomic_write_json(lab.intervals, intervals_json(beside[lab.name][1]))
        write_reports(self.ws, tables, extras, beside=beside)
        g = beside["generated"][0]["executability"]
        return (f"volunteers' lab: exePlan executable {tables['executability']['exeplan']:.2f}, literal "
                f"{tables['executability']['literal']:.2f}; generated lab: {g['exeplan']:.2f} / {g['literal']:.2f}; "
                f"reports in {self.ws.reports}")


def practitioners_baseline(ws: Workspace) -> Any:
    """The ``tfidf-svm`` baseline fitted on the simulated crowd's gold clause labels (honest workers only)."""
    import pandas as pd

    from exeplan.annotation.tfidf_baseline import TfidfClauseBaseline

    units = pd.read_parquet(ws.crowd / "gold_units.parquet")
    spam = pd.read_parquet(ws.crowd / "gold_instructions.parquet").query("is_spam")["assignment_id"]
    units = units[~units["assignment_id"].isin(set(spam))]
    return TfidfClauseBaseline().fit(units["text"].astype(str), units["label"].astype(str))


def _stage_outputs(ws: Workspace, config: ReproduceConfig) -> dict[str, list[Path]]:
    from exeplan.annotation.stage import DETECTORS, selftrained_detector_path
    from exeplan.collection.store import CorpusStore

    return {
        "crowd": [ws.crowd / "manifest.json", ws.crowd / "lab.jsonl"],
        "ingest": [CorpusStore(ws).path("instructions")],
        "parse": [ws.cache / "parse"],
        "selftrain": [selftrained_detector_path(ws, c, f) for _, _, c, f in DETECTORS],
        "train": [ws.models / "detector.json", ws.models / "mln_weights.json", ws.models / "knowledge.json"],
        "plan": [lab.plans(m) for lab in lab_sets(ws) for m in PLANNED],
        "simulate": [lab.sims(m) for lab in lab_sets(ws) for m in METHODS] if config.simulate else [],
        "report": [lab.tables for lab in lab_sets(ws)] + [ws.reports / "tables.md"],
    }


def _stage_params(config: ReproduceConfig) -> dict[str, dict[str, Any]]:
    c = asdict(config)
    pick = lambda *keys: {k: c[k] for k in keys}  # noqa: E731
    return {
        "crowd": pick("seed", "workers", "instructions", "volunteers"),
        "ingest": {},
        "parse": {},
        "selftrain": pick("seed", "n_seed", "n_unlabelled", "n_test", "selftrain_mode", "detector_C"),
        "train": pick("seed", "C", "tol", "max_iter"),
        # The volunteers' corpus is package data, not code: its hash makes a changed corpus re-plan.
        "plan": {"volunteers_lab": _volunteers_hash()},
        "simulate": pick("simulate"),
        "report": pick("seed", "bootstrap", "huric"),
    }


def _volunteers_hash() -> str:
    from exeplan.collection.volunteers import HERE, split_path

    return content_hash(split_path("lab"), HERE / "writers.json")[:16]


STAGES: tuple[str, ...] = ("crowd", "ingest", "parse", "selftrain", "train", "plan", "simulate", "report")


def reproduce(workspace: Workspace, config: ReproduceConfig = ReproduceConfig(), log: Log = print,
              track: bool = True, *, jobs: int | None = None, progress: bool = False) -> ReproduceResult:
    """Run (or reuse) every stage and write the reports; see the module docstring.

    ``jobs`` worker processes share the independent work (default: all cores; the outputs are the same
    for any number); ``progress`` shows a bar on stderr inside the long stages.
    """
    from exeplan import tracking
    from exeplan.annotation.huric import NOT_GIVEN, huric_folder

    # Resolved once, so that the report stage's key says which HuRIC (if any) its numbers came from.
    huric = huric_folder(config.huric)
    config = replace(config, huric=None if huric is None else str(huric))
    if huric is None:
        log(NOT_GIVEN)
    run = _Run(workspace, config, log, jobs=jobs, progress=progress)
    cache = StageCache(workspace)
    outputs = _stage_outputs(workspace, config)
    params = _stage_params(config)
    result = ReproduceResult(tables={})
    start = time.perf_counter()
    key = _code_hash()

    def body() -> None:
        nonlocal key
        for i, name in enumerate(STAGES, 1):
            key = content_hash(key, name, params[name])
            prefix = f"[{i}/{len(STAGES)}] {name:<9}"
            if name == "simulate" and not config.simulate:
                log(f"{prefix} skipped (--no-simulate)")
                continue
            t0 = time.perf_counter()
            fresh = cache.is_fresh(name, key) and all(p.exists() for p in outputs[name])
            if fresh:
                summary = cache.info(name).get("summary", "")
                log(f"{prefix} reused (inputs and parameters unchanged): {summary}")
            else:
                log(f"{prefix} running ...")
                if track:
                    with tracking.run(workspace, f"reproduce-{name}", params=params[name] or None):
                        summary = getattr(run, name)()
                else:
                    summary = getattr(run, name)()
                cache.mark(name, key, summary=summary)
            seconds = time.perf_counter() - t0
            result.stages.append(StageOutcome(name, fresh, seconds, summary))
            if not fresh:
                log(f"{prefix} done in {seconds:.1f} s (elapsed {time.perf_counter() - start:.0f} s): {summary}")

    if track:
        from exeplan.annotation.parsing import model_provenance

        run_params = {**asdict(config), "code_hash": _code_hash()[:16], **dict(model_provenance())}
        with tracking.run(workspace, "reproduce", params=run_params) as parent:
            body()
            result.tables = json.loads((workspace.reports / "tables.json").read_text(encoding="utf-8"))
            tracking.log_metrics({metric_name(p): v for p, v in flatten(result.tables).items()})
            # Beyond the paper: Table 3 on the crowd's held-out instructions ("heldout.table3.SVM.TC.Average.recall",
            # the cells' names of tables.json behind the set's name).
            held = json.loads((workspace.reports / "intervals.json").read_text(encoding="utf-8")).get("heldout_table3")
            if held:
                tracking.log_metrics({metric_name(("heldout", "table3", *d.split(), "Average", k)): v
                                      for d, avg in held["averages"].items() for k, v in avg.items()})
            # ... and the share of HuRIC's real commands each detector finds a sub-goal in ("huric.SVM.TC.checked").
            huric = json.loads((workspace.reports / "intervals.json").read_text(encoding="utf-8")).get(
                "huric_detections")
            if huric:
                tracking.log_metrics({metric_name(("huric", *d.split(), k)): c[k] / c["n_commands"]
                                      for d, c in huric.items() for k in ("raw", "checked")})
            # The lab sets beside the default one ("generated_lab.table4.exeplan.Average.precision"), and the
            # default one per kind of writer ("by_writer_kind.terse_operator.exeplan.executable_and_correct").
            for lab in lab_sets(workspace)[1:]:
                beside = json.loads(lab.tables.read_text(encoding="utf-8"))
                tracking.log_metrics({metric_name((f"{lab.name}_lab", *p)): v for p, v in flatten(beside).items()})
            by_kind = json.loads((workspace.reports / "intervals.json").read_text(encoding="utf-8")).get(
                "by_writer_kind") or {}
            tracking.log_metrics({metric_name(("by_writer_kind", kind, *p)): v
                                  for kind, row in by_kind.items() for p, v in flatten(row).items()})
            tracking.log_metrics({"reproduce.seconds": time.perf_counter() - start,
                                  "reproduce.stages_reused": len(result.reused)})
            import mlflow

            mlflow.log_artifacts(str(workspace.reports), artifact_path="reports")
            result.run_id = parent.info.run_id
    else:
        body()
        result.tables = json.loads((workspace.reports / "tables.json").read_text(encoding="utf-8"))
    return result


# --- the tables ---------------------------------------------------------------------------------------

def _round(tree: Any, digits: int = 4) -> Any:
    if isinstance(tree, dict):
        return {k: _round(v, digits) for k, v in tree.items()}
    if isinstance(tree, float):
        return round(tree, digits)
    return tree


@dataclass(frozen=True)
class _Evidence:
    """Per lab instruction, what every number of the tables is computed from (for the bootstrap)."""

    golds: list[Gold]
    detected: dict[tuple[str, str], list[tuple[str, ...]]]  # Table 3 column -> formulas per instruction
    unchecked: dict[tuple[str, str], list[tuple[str, ...]]]  # the same without the planner's keyword checks
    plans: dict[str, list[Plan]]
    validated: dict[str, list[bool]]
    gold_formula_tasks: list[str | None]  # the MLN's task for each instruction's *gold* formulas
    kinds: list[str | None]  # the kind of writer of each instruction (None on the generated lab set)

    def tables(self, idx: Sequence[int]) -> dict[str, Any]:
        golds = [self.golds[i] for i in idx]
        gold_formulas = [g.formulas for g in golds]
        t3: dict[str, Any] = {"SVM": {}, "NB": {}}
        for (clf, space), detected in self.detected.items():
            t3.setdefault(clf, {})[space] = formula_detection(gold_formulas, [detected[i] for i in idx])
        t4: dict[str, Any] = {}
        t5: dict[str, Any] = {}
        execut: dict[str, float] = {}
        for m in PLANNED:
            plans = [self.plans[m][i] for i in idx]
            t4[m] = plan_identification([g.task for g in golds], [p.task for p in plans])
            t5[m] = mes_mapping([g.task for g in golds], [g.mes for g in golds], [p.mentioned_mes for p in plans],
                                [p.executable for p in plans])
            execut[m] = float(np.mean([p.executable for p in plans])) if plans else 0.0
        return {"table3": t3, "table4": t4, "table5": t5, "executability": execut}

    def counts(self) -> dict[str, str]:
        """Per table cell, the counts behind it (``"4 of 8 detections"``), for the report's explanations."""
        out: dict[str, str] = {}
        gold_f = [set(g.formulas) for g in self.golds]
        for (clf, space), detected in self.detected.items():
            det = [set(d) for d in detected]
            for f in {f for s in gold_f + det for f in s}:
                hit = sum(f in g and f in d for g, d in zip(gold_f, det, strict=True))
                out[f"table3.{clf}.{space}.{f}.precision"] = f"{hit} of {sum(f in d for d in det)} detections right"
                out[f"table3.{clf}.{space}.{f}.recall"] = f"{hit} of {sum(f in g for g in gold_f)} instructions found"
        for m in PLANNED:
            plans = self.plans[m]
            for t in TASKS:
                hit = sum(g.task == t and p.task == t for g, p in zip(self.golds, plans, strict=True))
                out[f"table4.{m}.{t}.precision"] = f"{hit} of {sum(p.task == t for p in plans)} plans right"
                out[f"table4.{m}.{t}.recall"] = f"{hit} of {sum(g.task == t for g in self.golds)} found"
                pairs = [(g, p) for g, p in zip(self.golds, plans, strict=True) if g.task == t]
                right = sum(len(g.mes & {tuple(x) for x in p.mentioned_mes}) for g, p in pairs)
                out[f"table5.{m}.{t}.mes_precision"] = (f"{right} of {sum(len(p.mentioned_mes) for _, p in pairs)} "
                                                         "extracted MES right")
                out[f"table5.{m}.{t}.mes_recall"] = f"{right} of {sum(len(g.mes) for g, _ in pairs)} stated MES found"
                out[f"table5.{m}.{t}.executable_proportion"] = (f"{sum(p.executable for _, p in pairs)} of "
                                                                 f"{len(pairs)} plans executable")
            out[f"executability.{m}"] = f"{sum(p.executable for p in plans)} of {len(plans)} plans executable"
        return out

    def trials(self) -> tuple[Trials, Trials]:
        """The ``(successes, trials)`` of every proportion among the numbers of :meth:`tables` and of
        :meth:`beyond`, on the whole lab set, as :func:`exeplan.metrics.bootstrap_ci` reads them (a cell
        at 0 or 1 gets the Wilson interval). An ``Average`` pools its defined cells: it is 0 or 1 only when
        every one of them is, and then it is the pooled share."""
        tables: dict[tuple[str, ...], tuple[int, int]] = {}
        beyond: dict[tuple[str, ...], tuple[int, int]] = {}
        gold_f = [set(g.formulas) for g in self.golds]

        def detection(out: dict[tuple[str, ...], tuple[int, int]], prefix: tuple[str, ...] | None,
                      detected: Sequence[Sequence[str]], average: tuple[str, ...]) -> None:
            det = [set(d) for d in detected]
            pooled = {"precision": [0, 0], "recall": [0, 0]}
            for f in {f for s in gold_f + det for f in s}:
                hit = sum(f in g and f in d for g, d in zip(gold_f, det, strict=True))
                for key, n in (("precision", sum(f in d for d in det)), ("recall", sum(f in g for g in gold_f))):
                    if n:
                        if prefix is not None:
                            out[(*prefix, f, key)] = (hit, n)
                        pooled[key][0] += hit
                        pooled[key][1] += n
            for key, (k, n) in pooled.items():
                out[(*average, key)] = (k, n)

        def identification(out: dict[tuple[str, ...], tuple[int, int]], prefix: tuple[str, ...] | None,
                           predicted: Sequence[str | None], average: tuple[str, ...]) -> None:
            pooled = {"precision": [0, 0], "recall": [0, 0]}
            for t in TASKS:
                hit = sum(g.task == t and p == t for g, p in zip(self.golds, predicted, strict=True))
                for key, n in (("precision", sum(p == t for p in predicted)),
                               ("recall", sum(g.task == t for g in self.golds))):
                    if prefix is not None:
                        out[(*prefix, t, key)] = (hit, n)
                    pooled[key][0] += hit
                    pooled[key][1] += n
            for key, (k, n) in pooled.items():
                out[(*average, key)] = (k, n)

        for (clf, space), detected in self.detected.items():
            detection(tables, ("table3", clf, space), detected, ("table3", clf, space, "Average"))
        for (clf, space), detected in self.unchecked.items():
            detection(beyond, None, detected, ("table3_without_checks", f"{clf} {space}"))
        identification(beyond, None, self.gold_formula_tasks, ("gold_formulas",))
        n = len(self.golds)
        for m in PLANNED:
            plans = self.plans[m]
            identification(tables, ("table4", m), [p.task for p in plans], ("table4", m, "Average"))
            pooled: dict[str, list[int]] = {}
            for t in TASKS:
                pairs = [(g, p) for g, p in zip(self.golds, plans, strict=True) if g.task == t]
                right = sum(len(g.mes & {tuple(x) for x in p.mentioned_mes}) for g, p in pairs)
                for key, k, of in (("mes_precision", right, sum(len(p.mentioned_mes) for _, p in pairs)),
                                   ("mes_recall", right, sum(len(g.mes) for g, _ in pairs)),
                                   ("executable_proportion", sum(bool(p.executable) for _, p in pairs), len(pairs))):
                    tables[("table5", m, t, key)] = (k, of)
                    pooled.setdefault(key, [0, 0])
                    pooled[key][0] += k
                    pooled[key][1] += of
            for key, (k, of) in pooled.items():
                tables[("table5", m, "Average", key)] = (k, of)
            tables[("executability", m)] = (sum(bool(p.executable) for p in plans), n)
            correct, exact = self._per_instruction(m)
            beyond[(m, "executable_and_correct")] = (int(correct.sum()), n)
            beyond[(m, "exact_subgoal_sequence")] = (int(exact.sum()), n)
            if self.validated.get(m):
                beyond[(m, "validated_proportion")] = (sum(self.validated[m]), n)
        return tables, beyond

    def beyond(self, idx: Sequence[int]) -> dict[str, Any]:
        """Numbers beyond the paper: correct executable plans, exact sub-goal sequences, the validated proportion."""
        out: dict[str, Any] = {}
        for m in PLANNED:
            out[m] = self._outcomes(m, idx)
        # Table 3's averages without the planner's keyword checks: what the detectors themselves contribute.
        out["table3_without_checks"] = {
            f"{clf} {space}": formula_detection([self.golds[i].formulas for i in idx],
                                                [det[i] for i in idx])["Average"]
            for (clf, space), det in self.unchecked.items()}
        # Plan identification with the gold sub-goals: what the MLN weights can reach from formulas alone
        # (some sub-goal sequences fit two tasks: "drill, then clean" is a drill task for most workers).
        out["gold_formulas"] = plan_identification([self.golds[i].task for i in idx],
                                                   [self.gold_formula_tasks[i] for i in idx])["Average"]
        return out

    def _outcomes(self, method: str, idx: Sequence[int]) -> dict[str, Any]:
        """The share of ``method``'s plans that are executable and reach the gold goal, whose sub-goals are the
        gold's in order, and that the simulation validated."""
        correct, exact = self._per_instruction(method)
        return {
            "executable_and_correct": float(np.mean(correct[idx])),
            "exact_subgoal_sequence": float(np.mean(exact[idx])),
            "validated_proportion": float(np.mean(np.asarray(self.validated[method], dtype=bool)[idx]))
            if self.validated.get(method) else None,
        }

    def _per_instruction(self, method: str) -> tuple[np.ndarray, np.ndarray]:
        """Per instruction, whether ``method``'s plan is executable and reaches the gold goal, and whether its
        sub-goals are the gold's: computed once, then indexed by every resample (the goal check replays the
        plan in a world, which each of the thousand resamples used to redo for every instruction drawn)."""
        cache = self.__dict__.setdefault("_outcome_cache", {})
        if method not in cache:
            pairs = list(zip(self.plans[method], self.golds, strict=True))
            cache[method] = (np.array([bool(p.executable and reaches_goal(p, g)) for p, g in pairs], dtype=bool),
                             np.array([tuple(p.subgoals) == g.subgoals for p, g in pairs], dtype=bool))
        return cache[method]

    def by_kind(self) -> dict[str, dict[str, Any]]:
        """Per kind of writer: how many instructions, and for each method its plans' outcomes, executable share
        and formula detection (averages)."""
        out: dict[str, dict[str, Any]] = {}
        for kind in sorted({k for k in self.kinds if k is not None}):
            idx = [i for i, k in enumerate(self.kinds) if k == kind]
            row: dict[str, Any] = {"n": len(idx)}
            for m in PLANNED:
                plans = [self.plans[m][i] for i in idx]
                row[m] = {**self._outcomes(m, idx),
                          "executable": float(np.mean([p.executable for p in plans])),
                          "formulas": formula_detection([self.golds[i].formulas for i in idx],
                                                        [p.formulas for p in plans])["Average"]}
            out[kind] = row
        return out


def _evidence(ws: Workspace, parser: Any, lab: LabSet) -> _Evidence:
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.annotation.stage import DETECTORS, selftrained_detector_path
    from exeplan.collection.volunteers import writer_kinds
    from exeplan.planning.mln import load_weights, phi
    from exeplan.planning.planner import disambiguate, weights_path

    records = _read_jsonl(lab.gold)
    golds = [parse_gold(r, f"{lab.gold}:{i}") for i, r in enumerate(records, 1)]
    kind_of = writer_kinds()
    kinds = [kind_of.get(str(r["writer"])) if "writer" in r else None for r in records]
    from exeplan.planning.normaliser import planner_normaliser

    # Table 3 reads the instructions as the planner does (normalised), whichever detector labels them.
    normalise = planner_normaliser()
    parsed = parser.parse_instructions([normalise(g.text) for g in golds], ids=[g.id for g in golds])
    detected: dict[tuple[str, str], list[tuple[str, ...]]] = {}
    unchecked: dict[tuple[str, str], list[tuple[str, ...]]] = {}
    for clf, space, c, f in DETECTORS:
        det = SubgoalDetector.load(selftrained_detector_path(ws, c, f))
        # Disambiguation (order cues, negation) is the planner's, whichever detector labels the units.
        # ... and the step resolver, with each instruction's world.
        worlds = [g.world for g in golds]
        detected[(clf, space)] = [s.formulas for s in disambiguate(det, parsed, parser, worlds=worlds)]
        unchecked[(clf, space)] = [s.formulas for s in disambiguate(det, parsed, parser, keyword_check=False,
                                                                    worlds=worlds)]
    plans = {m: [Plan.from_json(d) for d in _read_jsonl(lab.plans(m))] for m in PLANNED}
    # The practitioner's baseline: its own clauses and labels, in mention order (no disambiguation).
    detected[(BASELINE, "words+chars")] = [p.formulas for p in plans[BASELINE]]
    validated: dict[str, list[bool]] = {}
    for m in METHODS:
        sim = lab.sims(m)
        if sim.exists():
            by_id = {r["id"]: r for r in _read_jsonl(sim)}
            validated[m] = [bool(p.executable and by_id.get(p.id, {}).get("success")
                                 and _final_reaches(by_id[p.id].get("final_world"), g))
                            for p, g in zip(plans[m], golds, strict=True)]
    weights = load_weights(weights_path(ws))
    gold_tasks = [weights.task_of(phi(g.formulas)) if g.formulas else None for g in golds]
    return _Evidence(golds, detected, unchecked, plans, validated, gold_tasks, kinds)


def _final_reaches(final_world: Mapping[str, Any] | None, gold: Gold) -> bool:
    """Whether the world the simulation read back has the gold goal."""
    return bool(final_world) and goal_met(World.from_json(final_world), gold)


def build_tables(ws: Workspace, parser: Any, config: ReproduceConfig, lab: LabSet,
                 corpus_checks: bool = False, *, jobs: int | None = 1,
                 progress: bool = False) -> tuple[dict[str, Any], dict[str, Any]]:
    """``tables.json`` (DESIGN 5.2, rounded to 4 places, naming its lab set) and the extras: intervals,
    beyond-paper numbers, per kind of writer. ``corpus_checks`` adds what does not depend on the lab set
    (Table 3 on the crowd's held-out instructions, false detections on HuRIC), once per run. The bootstrap
    resamples (what dominates) are spread over ``jobs`` processes, the same intervals for any number;
    ``progress`` shows a bar of them."""
    from exeplan.parallel import progress as bar_of

    ev = _evidence(ws, parser, lab)
    n = len(ev.golds)
    everything = np.arange(n)
    tables = {**_round(ev.tables(everything)), "lab": {"name": lab.name, "n": n}}
    from exeplan.evaluation.tables_md import ordering_differences

    def tables_and_orderings(idx: np.ndarray) -> dict[str, Any]:
        # One pass per resample: the orderings' differences are paired with the tables they come from.
        t = ev.tables(idx)
        return {"tables": t, "orderings": ordering_differences(t)}

    rng = np.random.default_rng(config.seed)
    table_trials, beyond_trials = ev.trials()
    # Each bootstrap_ci computes its resamples and then its n jackknife samples (BCa's acceleration).
    with bar_of(2 * (config.bootstrap + n), f"report {lab.name}", enabled=progress, unit="resample") as bar:
        both_ci = bootstrap_ci(n, tables_and_orderings, rng=rng, n_resamples=config.bootstrap, jobs=jobs,
                               progress=bar, trials={("tables", *p): v for p, v in table_trials.items()})
        beyond_ci = bootstrap_ci(n, ev.beyond, rng=rng, n_resamples=config.bootstrap, jobs=jobs, progress=bar,
                                 trials=beyond_trials)
    ci = {p[1:]: v for p, v in both_ci.items() if p[0] == "tables"}
    ordering_ci = {p[1:]: v for p, v in both_ci.items() if p[0] == "orderings"}
    beyond = _round(ev.beyond(everything))
    confusion = {m: {"classes": list(TASKS), "gold": [g.task for g in ev.golds],
                     "predicted": [p.task for p in ev.plans[m]]} for m in PLANNED}
    extras = {"lab": lab.name, "n_lab_instructions": n,
              "intervals": {metric_name(p): [round(lo, 4), round(hi, 4)] for p, (lo, hi) in ci.items()},
              "beyond": beyond,
              "beyond_intervals": {metric_name(p): [round(lo, 4), round(hi, 4)] for p, (lo, hi) in beyond_ci.items()},
              "ordering_intervals": {name[0]: [round(lo, 4), round(hi, 4)] for name, (lo, hi) in ordering_ci.items()},
              "by_writer_kind": _round(ev.by_kind()),
              "confusion": confusion, "labels": list(LABELS), "counts": ev.counts()}
    if corpus_checks:
        from exeplan.evaluation.heldout import heldout_table3
        from exeplan.evaluation.out_of_domain import huric_false_detections

        extras["heldout_table3"] = heldout_table3(ws, parser, rng, n_resamples=config.bootstrap)
        extras["huric_detections"] = None if config.huric is None else huric_false_detections(ws, parser, config.huric)
    return tables, extras
