"""``exeplan sweep``: one ``reproduce`` per seed, side by side, and the spread of the headline numbers.

With 60 lab instructions a single seed swings by up to 0.1, so a claim about the method is a claim about
its spread over seeds. Each seed is a full reproduce in ``SWEEP/seed-N`` (kept: a re-run reuses every
cached stage), run in its own process - ``workers`` at a time on this machine, or as Ray tasks on a
cluster (``engine="ray"``: one CPU each). The sweep is one MLflow run; each seed is a child run
(``seed-N``, with the seed's headline numbers as metrics) holding that seed's reproduce run and stages.
The sweep writes ``SWEEP/sweep.json`` (per seed and mean / min / max), ``SWEEP/sweep.md`` and a plot of
each headline number over the seeds (``SWEEP/figures/``).

Examples
--------
>>> summarise({7: {"x": 0.5}, 8: {"x": 0.7}})["x"]
{'mean': 0.6, 'min': 0.5, 'max': 0.7, 'n': 2}
>>> summarise({7: {"x": None}})["x"]
{'mean': None, 'min': None, 'max': None, 'n': 0}
"""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from exeplan.evaluation.reproduce import ReproduceConfig
from exeplan.pipeline.artifacts import Artifacts
from exeplan.workspace import Workspace, atomic_write_json, atomic_write_text

#: (label, path into reports/tables.json) of the headline numbers.
HEADLINES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Table 3 SVM-TC precision", ("table3", "SVM", "TC", "Average", "precision")),
    ("Table 3 SVM-TC recall", ("table3", "SVM", "TC", "Average", "recall")),
    ("Table 3 SVM-nonTC precision", ("table3", "SVM", "nonTC", "Average", "precision")),
    ("Table 3 SVM-nonTC recall", ("table3", "SVM", "nonTC", "Average", "recall")),
    ("Table 3 NB-TC precision", ("table3", "NB", "TC", "Average", "precision")),
    ("Table 3 NB-TC recall", ("table3", "NB", "TC", "Average", "recall")),
    ("Table 3 NB-nonTC precision", ("table3", "NB", "nonTC", "Average", "precision")),
    ("Table 3 NB-nonTC recall", ("table3", "NB", "nonTC", "Average", "recall")),
    ("Table 4 exePlan precision", ("table4", "exeplan", "Average", "precision")),
    ("Table 4 exePlan recall", ("table4", "exeplan", "Average", "recall")),
    ("Table 4 LI precision", ("table4", "literal", "Average", "precision")),
    ("Table 4 LI recall", ("table4", "literal", "Average", "recall")),
    ("Table 5 exePlan MES precision", ("table5", "exeplan", "Average", "mes_precision")),
    ("Table 5 exePlan MES recall", ("table5", "exeplan", "Average", "mes_recall")),
    ("executable exePlan", ("executability", "exeplan")),
    ("executable LI", ("executability", "literal")),
)
#: The same from ``reports/intervals.json`` (numbers beyond the paper; the MuJoCo one needs simulate).
BEYOND: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Table 4 bound with gold sub-goals, precision", ("gold_formulas", "precision")),
    ("Table 4 bound with gold sub-goals, recall", ("gold_formulas", "recall")),
    ("exePlan validated in MuJoCo", ("exeplan", "validated_proportion")),
)
ENGINES: tuple[str, ...] = ("local", "ray")


@dataclass(frozen=True, slots=True)
class SweepResult:
    """What a sweep made: per seed headline numbers, their summary, the files, the MLflow run."""

    seeds: tuple[int, ...]
    per_seed: dict[int, dict[str, float | None]]
    summary: dict[str, dict[str, Any]]
    seconds: float
    files: tuple[Path, ...]
    run_id: str | None


def _get(tree: Any, path: tuple[str, ...]) -> float | None:
    for key in path:
        if not isinstance(tree, Mapping) or key not in tree:
            return None
        tree = tree[key]
    return None if tree is None else float(tree)


def headline_numbers(workspace: Workspace) -> dict[str, float | None]:
    """The headline numbers of a reproduced workspace (``None`` for one its run did not make)."""
    art = Artifacts(workspace)
    tables = json.loads(art.tables().read_text(encoding="utf-8"))
    intervals = art.intervals()
    beyond = json.loads(intervals.read_text(encoding="utf-8")).get("beyond", {}) if intervals.exists() else {}
    return {**{label: _get(tables, path) for label, path in HEADLINES},
            **{label: _get(beyond, path) for label, path in BEYOND}}


def summarise(per_seed: Mapping[int, Mapping[str, float | None]]) -> dict[str, dict[str, Any]]:
    """Mean, minimum and maximum of each number over the seeds that have it (``n`` of them)."""
    labels = list(dict.fromkeys(k for numbers in per_seed.values() for k in numbers))
    out = {}
    for label in labels:
        values = [v for numbers in per_seed.values() if (v := numbers.get(label)) is not None]
        out[label] = {"mean": sum(values) / len(values) if values else None,
                      "min": min(values) if values else None, "max": max(values) if values else None,
                      "n": len(values)}
    return out


def metric_key(label: str) -> str:
    """A label as an MLflow metric name and a file name: ``Table 4 LI recall`` -> ``table_4_li_recall``."""
    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


def run_seed(root: str, seed: int, config: dict[str, Any], tracking: dict[str, str] | None) -> dict[str, Any]:
    """One seed's reproduce in ``root/seed-N``; its headline numbers (a worker's job: module level, picklable).

    ``tracking`` (the sweep run's ``uri``, ``experiment_id`` and ``run_id``) makes the seed a child run of
    the sweep run, in the sweep's store; ``None`` tracks nothing.
    """
    from exeplan.evaluation.reproduce import reproduce

    ws = Workspace(Path(root) / f"seed-{seed}")
    cfg = replace(ReproduceConfig(**config), seed=seed)
    log_path = Path(root) / f"seed-{seed}.log"
    start = time.perf_counter()
    with log_path.open("w", encoding="utf-8") as log_file:
        def log(*parts: Any, **_: Any) -> None:
            print(*parts, file=log_file, flush=True)

        if tracking is None:
            reproduce(ws, cfg, log=log, track=False, jobs=1)
            numbers = headline_numbers(ws)
        else:
            import mlflow

            from exeplan import tracking as tr

            tr._quiet_mlflow()
            mlflow.set_tracking_uri(tracking["uri"])
            mlflow.set_experiment(experiment_id=tracking["experiment_id"])  # for the nested runs too
            with mlflow.start_run(run_name=f"seed-{seed}", experiment_id=tracking["experiment_id"],
                                  parent_run_id=tracking["run_id"],
                                  tags={"exeplan.sweep": tracking["run_id"], "exeplan.seed": str(seed)}):
                mlflow.log_params({"seed": seed, "workspace": str(ws.root)})
                reproduce(ws, cfg, log=log, track=True, jobs=1)  # nested under this run (the active one)
                numbers = headline_numbers(ws)
                tr.log_metrics({metric_key(k): v for k, v in numbers.items()})
    return {"seed": seed, "numbers": numbers, "seconds": time.perf_counter() - start, "host": os.uname().nodename}


def _local(root: str, seeds: Sequence[int], config: dict[str, Any], tracking: dict[str, str] | None,
           workers: int) -> Iterator[dict[str, Any]]:
    """The seeds on ``workers`` spawned processes (one reproduce each), as they finish."""
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(run_seed, root, s, config, tracking) for s in seeds]
        for f in as_completed(futures):
            yield f.result()


def _ray(root: str, seeds: Sequence[int], config: dict[str, Any], tracking: dict[str, str] | None,
         workers: int, address: str | None) -> Iterator[dict[str, Any]]:
    """The seeds as Ray tasks (one CPU each), at most ``workers`` at a time, as they finish."""
    from exeplan.distributed import connected

    with connected(address) as ray:
        task = ray.remote(num_cpus=1, max_retries=0)(run_seed)
        todo = list(seeds)
        running: list[Any] = []
        while todo or running:
            while todo and len(running) < workers:
                running.append(task.remote(root, todo.pop(0), config, tracking))
            done, running = ray.wait(running, num_returns=1)
            yield ray.get(done[0])


def sweep(workspace: Workspace, seeds: Sequence[int], config: ReproduceConfig | None = None, *,
          workers: int | None = None, engine: str = "local", address: str | None = None, track: bool = True,
          log: Callable[..., None] = print) -> SweepResult:
    """Reproduce once per seed under ``workspace`` and summarise; see the module doc.

    Parameters
    ----------
    workspace : Workspace
        The sweep's folder: ``seed-N/`` workspaces, their logs, ``sweep.json``, ``sweep.md``, ``figures/``,
        and (without ``MLFLOW_TRACKING_URI``) the MLflow store of the sweep and its child runs.
    seeds : sequence of int
        One reproduce each (repeats are dropped).
    config : ReproduceConfig, optional
        The reproduce settings (default: the defaults); its seed is replaced by each of ``seeds``.
    workers : int, optional
        Seeds run at once (default: every seed; locally at most one per core).
    engine : {"local", "ray"}
        Spawned processes here, or Ray tasks (``address``: the cluster; see :mod:`exeplan.distributed`).
        On a cluster every node must see ``workspace`` at the same path (a shared file system).
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {ENGINES}, got {engine!r}")
    seeds = tuple(dict.fromkeys(int(s) for s in seeds))
    if not seeds:
        raise ValueError("no seeds to sweep")
    # Locally at most one seed per core; on Ray, every seed at once (the cluster schedules them on its CPUs).
    n = workers or (len(seeds) if engine == "ray" else min(len(seeds), os.cpu_count() or 1))
    if n < 1:
        raise ValueError(f"workers must be at least 1, got {n}")
    workspace.root.mkdir(parents=True, exist_ok=True)
    root = str(workspace.root.resolve())
    cfg = {k: v for k, v in asdict(config or ReproduceConfig()).items() if k != "seed"}
    start = time.perf_counter()
    per_seed: dict[int, dict[str, float | None]] = {}
    run_id = None
    from contextlib import nullcontext

    from exeplan import tracking

    params = {"seeds": " ".join(map(str, seeds)), "workers": n, "engine": engine, **cfg}
    with (tracking.run(workspace, "sweep", params=params) if track else nullcontext()) as active:
        child = None
        if active is not None:
            import mlflow

            run_id = active.info.run_id
            child = {"uri": mlflow.get_tracking_uri(), "experiment_id": active.info.experiment_id, "run_id": run_id}
        results = (_ray(root, seeds, cfg, child, n, address) if engine == "ray" else
                   _local(root, seeds, cfg, child, n))
        for r in results:
            per_seed[r["seed"]] = r["numbers"]
            log(f"seed {r['seed']}: done in {r['seconds']:.0f} s on {r['host']}")
        per_seed = {s: per_seed[s] for s in seeds}
        summary = summarise(per_seed)
        seconds = time.perf_counter() - start
        files = _write(workspace, seeds, per_seed, summary, seconds, engine, n)
        if active is not None:
            for label, s in summary.items():
                tracking.log_metrics({f"{metric_key(label)}_{k}": s[k] for k in ("mean", "min", "max")})
            tracking.log_metrics({"sweep_seconds": seconds})
            import mlflow

            for f in files:
                mlflow.log_artifact(str(f), artifact_path="sweep" if f.parent == workspace.root else "sweep/figures")
    return SweepResult(seeds, per_seed, summary, seconds, files, run_id)


def markdown(seeds: Sequence[int], summary: Mapping[str, Mapping[str, Any]]) -> str:
    """The mean / min / max table (the one ``scripts/seeds.py`` printed)."""
    def cell(v: float | None) -> str:
        return "-" if v is None else f"{v:.2f}"

    lines = [f"| number ({len(seeds)} seeds: {' '.join(map(str, seeds))}) | mean | min | max |", "|---|---|---|---|"]
    lines += [f"| {label} | {cell(s['mean'])} | {cell(s['min'])} | {cell(s['max'])} |" for label, s in summary.items()]
    return "\n".join(lines) + "\n"


def _write(workspace: Workspace, seeds: Sequence[int], per_seed: Mapping[int, Mapping[str, float | None]],
           summary: Mapping[str, Mapping[str, Any]], seconds: float, engine: str, workers: int) -> tuple[Path, ...]:
    root = workspace.root
    data = {"seeds": list(seeds), "engine": engine, "workers": workers, "seconds": seconds,
            "per_seed": {str(s): dict(v) for s, v in per_seed.items()}, "summary": summary}
    atomic_write_json(root / "sweep.json", data)
    atomic_write_text(root / "sweep.md", markdown(seeds, summary))
    return (root / "sweep.json", root / "sweep.md", *plot(root / "figures", seeds, per_seed))


def plot(folder: Path, seeds: Sequence[int], per_seed: Mapping[int, Mapping[str, float | None]]) -> list[Path]:
    """One PNG per headline number: its value at each seed, with the mean as a dashed line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from exeplan.workspace import atomic_write_with

    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    labels = list(dict.fromkeys(k for v in per_seed.values() for k in v))
    for label in labels:
        xs = [s for s in seeds if per_seed[s].get(label) is not None]
        if not xs:
            continue
        ys = [float(per_seed[s][label]) for s in xs]  # type: ignore[arg-type]
        fig, ax = plt.subplots(figsize=(5, 3))
        ax.plot(range(len(xs)), ys, "o-")
        ax.axhline(sum(ys) / len(ys), linestyle="--", color="grey", label="mean")
        ax.set_xticks(range(len(xs)), [str(s) for s in xs])
        ax.set_xlabel("seed")
        ax.set_title(label, fontsize=10)
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        path = folder / f"{metric_key(label)}.png"
        atomic_write_with(path, lambda p, fig=fig: fig.savefig(p, format="png", dpi=80))
        plt.close(fig)
        paths.append(path)
    return paths
