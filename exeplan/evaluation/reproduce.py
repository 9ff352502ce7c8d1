"""``exeplan reproduce``: every stage on the embedded default corpus, the paper's tables and figures.

The stages, what they read and write and the parameters each depends on are declared once in
:data:`exeplan.pipeline.stages.STAGES` (``docs/ARCHITECTURE.md`` draws them); this module walks them.

Caching: a stage's key is the hash of the code, its parameters and the key of the stage before it; a
stage whose key and outputs are unchanged is reused, so a changed parameter re-runs only the stages
from the first one it affects. Everything runs under one MLflow parent run with a nested run per stage,
and the parent run gets every table cell as a metric.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from exeplan.evaluation.tables import build_tables
from exeplan.metrics import flatten, metric_name
from exeplan.pipeline.artifacts import Artifacts, LabSet
from exeplan.pipeline.config import BASELINE, METHODS, PLANNED, ReproduceConfig
from exeplan.pipeline.graph import Stage
from exeplan.pipeline.stages import STAGES, Context, practitioners_baseline, stage_params
from exeplan.workspace import StageCache, Workspace, content_hash

Log = Callable[[str], None]


def lab_sets(ws: Workspace) -> tuple[LabSet, ...]:
    """The lab sets of ``reproduce``: :meth:`exeplan.pipeline.artifacts.Artifacts.lab_sets`."""
    return Artifacts(ws).lab_sets()


@dataclass(frozen=True, slots=True)
class StageOutcome:
    """What one stage of a run did: reused or run, in how many seconds, with its summary."""

    name: str
    reused: bool
    seconds: float
    summary: str


@dataclass
class ReproduceResult:
    """A run's tables (``tables.json``), its stages' outcomes and its MLflow parent run."""

    tables: dict[str, Any]
    stages: list[StageOutcome] = field(default_factory=list)
    run_id: str | None = None

    @property
    def reused(self) -> list[str]:
        """The stages reused from the cache."""
        return [s.name for s in self.stages if s.reused]


def _code_hash() -> str:
    """The hash of the package's own source (not its faces): changed code re-runs the stages."""
    root = Path(__file__).resolve().parents[1]
    files = sorted(p for p in root.rglob("*.py") if not {"dashboards", "commands"} & set(p.parts))
    return content_hash(*[p.relative_to(root).as_posix() for p in files], *files)


@dataclass
class _Walk:
    """One walk over the stages: the context, the cache, the key so far and the outcomes."""

    ctx: Context
    log: Log
    track: bool
    cache: StageCache
    key: str
    start: float = field(default_factory=time.perf_counter)

    def step(self, i: int, s: Stage) -> StageOutcome | None:
        """Run or reuse stage ``s`` (the ``i``-th); None when it is skipped (``--no-simulate``)."""
        from exeplan import tracking

        params = stage_params(s, self.ctx.config)
        self.key = content_hash(self.key, s.name, params)
        prefix = f"[{i}/{len(STAGES)}] {s.name:<9}"
        if s.name == "simulate" and not self.ctx.config.simulate:
            self.log(f"{prefix} skipped (--no-simulate)")
            return None
        t0 = time.perf_counter()
        art = self.ctx.artifacts
        fresh = self.cache.is_fresh(s.name, self.key) and all(p.exists() for a in s.outputs for p in art.paths(a))
        if fresh:
            summary = self.cache.info(s.name).get("summary", "")
            self.log(f"{prefix} reused (inputs and parameters unchanged): {summary}")
        else:
            self.log(f"{prefix} running ...")
            if self.track:
                with tracking.run(self.ctx.ws, f"reproduce-{s.name}", params=params or None):
                    summary = s.run(self.ctx)
            else:
                summary = s.run(self.ctx)
            self.cache.mark(s.name, self.key, summary=summary)
        seconds = time.perf_counter() - t0
        if not fresh:
            self.log(f"{prefix} done in {seconds:.1f} s (elapsed {time.perf_counter() - self.start:.0f} s): "
                     f"{summary}")
        return StageOutcome(s.name, fresh, seconds, summary)

    def all(self) -> list[StageOutcome]:
        """Every stage in the graph's order."""
        return [o for i, s in enumerate(STAGES, 1) if (o := self.step(i, s)) is not None]


def _log_run_metrics(art: Artifacts, tables: dict[str, Any]) -> None:
    """Every cell of the run's reports as a metric of the parent run (the names of ``tables.json``'s cells)."""
    from exeplan import tracking

    tracking.log_metrics({metric_name(p): v for p, v in flatten(tables).items()})
    extras = json.loads(art.intervals().read_text(encoding="utf-8"))
    # Beyond the paper: Table 3 on the crowd's held-out instructions ("heldout.table3.SVM.TC.Average.recall").
    held = extras.get("heldout_table3")
    if held:
        tracking.log_metrics({metric_name(("heldout", "table3", *d.split(), "Average", k)): v
                              for d, avg in held["averages"].items() for k, v in avg.items()})
    # ... and the share of HuRIC's real commands each detector finds a sub-goal in ("huric.SVM.TC.checked").
    huric = extras.get("huric_detections")
    if huric:
        tracking.log_metrics({metric_name(("huric", *d.split(), k)): c[k] / c["n_commands"]
                              for d, c in huric.items() for k in ("raw", "checked")})
    # The lab sets beside the default one ("generated_lab.table4.exeplan.Average.precision"), and the
    # default one per kind of writer ("by_writer_kind.terse_operator.exeplan.executable_and_correct").
    for lab in art.lab_sets()[1:]:
        beside = json.loads(lab.tables.read_text(encoding="utf-8"))
        tracking.log_metrics({metric_name((f"{lab.name}_lab", *p)): v for p, v in flatten(beside).items()})
    by_kind = extras.get("by_writer_kind") or {}
    tracking.log_metrics({metric_name(("by_writer_kind", kind, *p)): v
                          for kind, row in by_kind.items() for p, v in flatten(row).items()})


def reproduce(workspace: Workspace, config: ReproduceConfig | None = None, log: Log = print,
              track: bool = True, *, jobs: int | None = None, progress: bool = False) -> ReproduceResult:
    """Run (or reuse) every stage of :data:`~exeplan.pipeline.stages.STAGES` and write the reports.

    ``jobs`` worker processes share the independent work (default: all cores; the outputs are the same
    for any number); ``progress`` shows a bar on stderr inside the long stages. ``config`` defaults to
    the paper's sizes (:class:`~exeplan.pipeline.config.ReproduceConfig`).
    """
    from exeplan.annotation.huric import NOT_GIVEN, huric_folder

    config = config if config is not None else ReproduceConfig()
    # Resolved once, so that the report stage's key says which HuRIC (if any) its numbers came from.
    huric = huric_folder(config.huric)
    config = replace(config, huric=None if huric is None else str(huric))
    if huric is None:
        log(NOT_GIVEN)
    ctx = Context(workspace, config, jobs=jobs, progress=progress)
    walk = _Walk(ctx, log, track, StageCache(workspace), _code_hash())
    art = ctx.artifacts
    result = ReproduceResult(tables={})
    if not track:
        result.stages = walk.all()
        result.tables = json.loads(art.tables().read_text(encoding="utf-8"))
        return result
    import mlflow

    from exeplan import tracking
    from exeplan.annotation.parsing import model_provenance

    run_params = {**asdict(config), "code_hash": _code_hash()[:16], **dict(model_provenance())}
    with tracking.run(workspace, "reproduce", params=run_params) as parent:
        result.stages = walk.all()
        result.tables = json.loads(art.tables().read_text(encoding="utf-8"))
        _log_run_metrics(art, result.tables)
        tracking.log_metrics({"reproduce.seconds": time.perf_counter() - walk.start,
                              "reproduce.stages_reused": len(result.reused)})
        mlflow.log_artifacts(str(workspace.reports), artifact_path="reports")
        result.run_id = parent.info.run_id
    return result


__all__ = ["BASELINE", "METHODS", "PLANNED", "STAGES", "LabSet", "ReproduceConfig", "ReproduceResult",
           "StageOutcome", "build_tables", "lab_sets", "practitioners_baseline", "reproduce"]
