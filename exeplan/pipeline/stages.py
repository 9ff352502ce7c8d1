"""The stages of ``exeplan reproduce``, declared once: what each reads, writes and depends on, and its run.

    crowd -> ingest -> parse -> selftrain -> train -> plan -> simulate -> report

- ``crowd``: the simulated crowd writes AMT batch-results CSVs, its gold and the generated lab set.
- ``ingest``: the CSVs go through the same ingest and quality control as real ones.
- ``parse``: every stored sentence is parsed once (the parse cache makes later stages cheap).
- ``selftrain``: Algorithm 1 from 50 seed units for SVM and NB over the TC and nonTC features (the
  four columns of Table 3), with learning curves.
- ``train``: the planner's models: the self-trained SVM-TC detector, the knowledge base learned from
  the MES-level answers, and the MLN weights learned by the 1-slack structural SVM.
- ``plan``: the lab sets planned with exePlan, the literal (LI) baseline and the practitioner's baseline.
- ``simulate``: the plans executed in the MuJoCo workcell.
- ``report``: ``tables.json`` (DESIGN section 5.2), ``tables.md`` beside the paper's numbers with
  95% intervals (bootstrap BCa, Wilson at 0 or 1) and the figures.

The walk over them (cache, MLflow) is :func:`exeplan.evaluation.reproduce.reproduce`; where their files
are is :class:`~exeplan.pipeline.artifacts.Artifacts`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import closing
from dataclasses import dataclass, field
from typing import Any, TypeVar

from exeplan.pipeline.artifacts import Artifacts
from exeplan.pipeline.config import BASELINE, METHODS, ReproduceConfig
from exeplan.pipeline.graph import Stage, check
from exeplan.plans import Plan
from exeplan.workspace import Workspace, atomic_open, content_hash

T = TypeVar("T")


@dataclass
class Context:
    """What a stage's run reads besides its artefacts: the workspace, the run's parameters and how the work
    is spread (``jobs``, ``progress``: how, not what; no stage's key depends on them).

    Parameters
    ----------
    ws : Workspace
        The workspace the stages write into.
    config : ReproduceConfig
        The run's parameters.
    jobs : int or None
        Processes for the independent work (None: all cores).
    progress : bool
        Show progress bars on stderr inside the long stages.
    """

    ws: Workspace
    config: ReproduceConfig = field(default_factory=ReproduceConfig)
    jobs: int | None = None
    progress: bool = False
    _parser: Any = field(default=None, repr=False)

    @property
    def artifacts(self) -> Artifacts:
        """Where the stages' files are."""
        return Artifacts(self.ws)

    @property
    def parser(self) -> Any:
        """One :class:`~exeplan.annotation.parsing.Parser` for the run's stages (its cache warm)."""
        from exeplan.annotation.parsing import Parser

        if self._parser is None:
            self._parser = Parser(self.ws, progress=False)
        return self._parser


def _write_jsonl(path: Any, rows: Sequence[Mapping[str, Any]]) -> None:
    with atomic_open(path) as fh:
        for row in rows:
            fh.write(json.dumps(row, ensure_ascii=False) + "\n")


def _counted(results: Iterator[T], bar: Any) -> Iterator[T]:
    """``results`` unchanged, one step of ``bar`` for each."""
    for r in results:
        bar.update(1)
        yield r


# --- the run functions: each returns a one-line summary -----------------------------------------------

def run_crowd(ctx: Context) -> str:
    """The simulated crowd: batch CSVs, its gold and the generated lab set."""
    from exeplan.collection.crowd import simulate_crowd

    c = ctx.config
    report = simulate_crowd(ctx.ws, workers=c.workers, instructions=c.instructions, seed=c.seed,
                            volunteers=c.volunteers, styles=c.styles)
    return (f"{report.workers} workers, {report.instructions} instructions, "
            f"{c.volunteers * 3} lab instructions")


def run_ingest(ctx: Context) -> str:
    """The batch CSVs through ingest and quality control into the corpus store."""
    from exeplan.collection.store import CorpusStore

    store = CorpusStore(ctx.ws)
    files = ctx.artifacts.crowd_batches()
    store.ingest(files)
    n = {name: len(store.table(name)) for name in ("assignments", "instructions", "sentences", "qc_flags")}
    return (f"{len(files)} batch files: {n['assignments']} assignments, {n['instructions']} instructions, "
            f"{n['sentences']} sentences, {n['qc_flags']} quality flags")


def run_parse(ctx: Context) -> str:
    """Every stored sentence parsed once, into the parse cache."""
    from exeplan.annotation.data import store_instructions

    parsed = store_instructions(ctx.ws, ctx.parser)
    return f"{len(parsed)} instructions, {sum(len(p.units) for p in parsed)} clause units"


def run_selftrain(ctx: Context, *, track: bool = True) -> str:
    """Algorithm 1 for the four detectors of Table 3 (:func:`exeplan.annotation.stage.table3`)."""
    from exeplan.annotation.stage import table3

    c = ctx.config
    report = table3(ctx.ws, ctx.artifacts.generated_lab(), parser=ctx.parser, seed=c.seed, n_seed=c.n_seed,
                    n_unlabelled=c.n_unlabelled, n_test=c.n_test, mode=c.selftrain_mode, C=c.detector_C, track=track,
                    log=lambda _m: None, jobs=ctx.jobs, progress=ctx.progress)
    curves = report["selftrain"]
    return ", ".join(f"{k} test precision {v['curve'][-1][1]:.2f}" for k, v in curves.items())


def run_selftrain_modes(ctx: Context, *, source: str = "gold", eval_every: int = 100,
                        track: bool = True, log: Callable[[str], None] = print) -> dict[str, dict[str, Any]]:
    """The selftrain stage's three modes of Algorithm 1 side by side (``exeplan annotate selftrain --compare``;
    :func:`exeplan.annotation.stage.compare_modes`), on the run's seeds and sizes; not a stage of the walk."""
    from exeplan.annotation.stage import compare_modes

    c = ctx.config
    return compare_modes(ctx.ws, ctx.artifacts.selftrain_modes(), parser=ctx.parser, source=source, seed=c.seed,
                         n_seed=c.n_seed, n_unlabelled=c.n_unlabelled, n_test=c.n_test, C=c.detector_C,
                         eval_every=eval_every, track=track, log=log, progress=ctx.progress)


def run_train(ctx: Context) -> str:
    """The planner's models from the self-trained SVM-TC detector (:func:`exeplan.training.pipeline.train`)."""
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.training.pipeline import TrainConfig, train

    c = ctx.config
    detector = SubgoalDetector.load(ctx.artifacts.detector("svm", "tc"))
    result = train(ctx.ws, TrainConfig(C=c.C, tol=c.tol, max_iter=c.max_iter, seed=c.seed,
                                       labels="selftrain", n_seed=c.n_seed, detector_C=c.detector_C),
                   log=lambda _m: None, detector=detector)
    return result.summary()


def practitioners_baseline(ws: Workspace) -> Any:
    """The ``tfidf-svm`` baseline fitted on the simulated crowd's gold clause labels (honest workers only)."""
    import pandas as pd

    from exeplan.annotation.tfidf_baseline import TfidfClauseBaseline

    art = Artifacts(ws)
    units = pd.read_parquet(art.gold_units())
    spam = pd.read_parquet(art.gold_instructions()).query("is_spam")["assignment_id"]
    units = units[~units["assignment_id"].isin(set(spam))]
    return TfidfClauseBaseline().fit(units["text"].astype(str), units["label"].astype(str))


def run_plan(ctx: Context) -> str:
    """Every lab set planned by exePlan, the literal baseline and the practitioner's baseline."""
    from exeplan.evaluation.tables import read_jsonl
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.planning.planner import Planner

    exeplan = Planner.load(ctx.ws)
    planners = {"exeplan": exeplan, "literal": LiteralPlanner()}
    baseline = practitioners_baseline(ctx.ws)
    out = []
    for lab in ctx.artifacts.lab_sets():
        items = [(str(r["id"]), str(r["text"]), r.get("world")) for r in read_jsonl(lab.gold)]
        made = {method: [planner.plan(text, world, id=pid) for pid, text, world in items]
                for method, planner in planners.items()}
        clauses = baseline.labelled_clauses([text for _, text, _ in items])
        made[BASELINE] = [exeplan.plan_clauses(row, text, world, pid, method=BASELINE)
                          for row, (pid, text, world) in zip(clauses, items, strict=True)]
        for method, plans in made.items():
            _write_jsonl(lab.plans(method), [p.to_json() for p in plans])
            out.append(f"{lab.name} {method} {sum(p.executable for p in plans)}/{len(plans)} executable")
    return ", ".join(out)


def run_simulate(ctx: Context) -> str:
    """The executable plans of exePlan and the literal baseline run in the MuJoCo workcell."""
    from exeplan.evaluation.tables import read_jsonl
    from exeplan.parallel import ordered_map, progress
    from exeplan.simulation.validate import validate_plan_json, warm_up

    runs = [(lab, method, [(d, Plan.from_json(d)) for d in read_jsonl(lab.plans(method))])
            for lab in ctx.artifacts.lab_sets() for method in METHODS]
    # Only plans that claim to be executable go to the robot; the others get a notice instead. All
    # the lab sets' plans share one pool, so the workers start once and stay busy to the end.
    # A plan equal to another but for its id (the same steps in the same world: two writers who said the
    # same) runs once; the simulation is deterministic, so its result stands for both, with each one's id.
    todo: dict[str, dict[str, Any]] = {}
    for _, _, plans in runs:
        for d, p in plans:
            if p.executable:
                todo.setdefault(_sim_key(d), d)
    with progress(len(todo), "simulate", enabled=ctx.progress) as bar, \
            closing(ordered_map(validate_plan_json, list(todo.values()), ctx.jobs, initializer=warm_up)) as results:
        result = dict(zip(todo, _counted(results, bar), strict=True))
    out = []
    for lab, method, plans in runs:
        rows = [{**result[_sim_key(d)], "id": p.id} if p.executable else
                {"id": p.id, "success": False, "final_world": None, "failure": "not executable: not run",
                 "events": [], "sim_seconds": 0.0} for d, p in plans]
        _write_jsonl(lab.sims(method), rows)
        out.append(f"{lab.name} {method} {sum(r['success'] for r in rows)}/{len(rows)} succeeded")
    return ", ".join(out)


def _sim_key(plan: Mapping[str, Any]) -> str:
    """What a simulation of the plan line depends on: all of it but its id."""
    return json.dumps({k: v for k, v in plan.items() if k != "id"}, sort_keys=True)


def run_report(ctx: Context) -> str:
    """``tables.json``, ``intervals.json`` and ``tables.md`` of every lab set, and the figures."""
    from exeplan.evaluation.tables import build_tables
    from exeplan.evaluation.tables_md import intervals_json, write_reports
    from exeplan.workspace import atomic_write_json

    default, *others = ctx.artifacts.lab_sets()
    spread = {"jobs": ctx.jobs, "progress": ctx.progress}
    tables, extras = build_tables(ctx.ws, ctx.parser, ctx.config, default, corpus_checks=True, **spread)
    beside = {lab.name: build_tables(ctx.ws, ctx.parser, ctx.config, lab, **spread) for lab in others}
    for lab in others:
        atomic_write_json(lab.tables, beside[lab.name][0])
        atomic_write_json(lab.intervals, intervals_json(beside[lab.name][1]))
    write_reports(ctx.ws, tables, extras, beside=beside)
    g = beside["generated"][0]["executability"]
    return (f"volunteers' lab: exePlan executable {tables['executability']['exeplan']:.2f}, literal "
            f"{tables['executability']['literal']:.2f}; generated lab: {g['exeplan']:.2f} / {g['literal']:.2f}; "
            f"reports in {ctx.ws.reports}")


# --- the graph ----------------------------------------------------------------------------------------

#: The artefacts no stage writes: package data the stages read.
SOURCES: frozenset[str] = frozenset({"volunteers lab"})


def _volunteers_hash() -> str:
    from exeplan.collection.volunteers import HERE, split_path

    return content_hash(split_path("lab"), HERE / "writers.json")[:16]


#: Parameters that are package data rather than settings: their hash makes a changed corpus re-run.
DERIVED: dict[str, Callable[[], Any]] = {"volunteers_lab": _volunteers_hash}

#: The pipeline, in the order it runs (a topological order of the inputs and outputs).
STAGES: tuple[Stage, ...] = (
    Stage("crowd", (), ("crowd batches", "crowd manifest", "crowd gold", "generated lab"),
          ("seed", "workers", "instructions", "volunteers", "styles"), run_crowd,
          "the simulated crowd writes AMT batch CSVs, its gold and the generated lab set"),
    Stage("ingest", ("crowd batches",), ("store",), (), run_ingest,
          "the CSVs through ingest and quality control into the corpus store (Parquet)"),
    Stage("parse", ("store",), ("parse cache",), (), run_parse,
          "every stored sentence parsed once into clause units (cached)"),
    Stage("selftrain", ("store", "parse cache", "crowd gold", "generated lab"), ("detectors", "table3 report"),
          ("seed", "n_seed", "n_unlabelled", "n_test", "selftrain_mode", "detector_C"), run_selftrain,
          "Algorithm 1: SVM and NB over TC and nonTC features (Table 3's four detectors)"),
    Stage("train", ("detectors", "store", "parse cache", "crowd gold"), ("planner models",),
          ("seed", "C", "tol", "max_iter"), run_train,
          "the planner's models: detector, knowledge base, MLN weights (structural SVM)"),
    Stage("plan", ("planner models", "volunteers lab", "generated lab", "crowd gold"), ("plans",),
          ("volunteers_lab",), run_plan,
          "both lab sets planned by exePlan, the literal and the practitioner's baseline"),
    Stage("simulate", ("plans",), ("sims",), ("simulate",), run_simulate,
          "the executable plans run in the MuJoCo workcell"),
    Stage("report", ("plans", "sims", "detectors", "table3 report", "planner models", "volunteers lab",
                     "generated lab"), ("tables", "intervals", "figures"), ("seed", "bootstrap", "huric"), run_report,
          "tables.json, intervals.json, tables.md (with 95% intervals) and the figures"),
)
check(STAGES, SOURCES)


def stage(name: str) -> Stage:
    """The stage called ``name``."""
    for s in STAGES:
        if s.name == name:
            return s
    raise KeyError(f"no stage {name!r}; the stages are {', '.join(s.name for s in STAGES)}")


def stage_params(s: Stage, config: ReproduceConfig) -> dict[str, Any]:
    """The parameters ``s``'s cache key depends on, with their values in ``config``."""
    return {k: DERIVED[k]() if k in DERIVED else getattr(config, k) for k in s.params}
