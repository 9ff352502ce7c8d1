"""Benchmark of the Ray engine (issue 17): plan and simulate throughput against the local engine, and a sweep.

On the same machine and the same inputs, through the real CLI in this process:

- ``exeplan plan`` (one process, the local engine's only mode) against ``--engine ray`` (one actor per
  CPU of the local Ray instance);
- ``exeplan simulate --jobs 1`` and ``--jobs N`` (the local engine's processes) against ``--engine ray``;
- (not in quick mode) the wall time of ``exeplan sweep --engine ray`` over 4 small seeds against 4 reproduce
  runs one after another (the same sizes, fresh workspaces for both).

Each command's wall time includes its own set-up (models loaded, actors started): what a user waits for.
Outside quick mode each command also runs on a quarter of the input, and the *marginal* rate (the
extra lines over the extra seconds) is the throughput once set up - what a long input sees. Ray's own
start-up (``ray.init``, once per process or cluster) is measured apart and kept out of the ratios. The
outputs of the engines are compared byte for byte as they are timed.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import time
from collections.abc import Callable
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any

from benchmarks._data import crowd, progress, target, trained_workspace

#: The small reproduce of the sweep comparison (the test suite's small workspace sizes).
SWEEP_SIZES: tuple[str, ...] = ("--crowd-workers", "30", "--volunteers", "5", "--n-unlabelled", "60",
                                "--bootstrap", "50", "--no-simulate")


def _cli(*args: str) -> float:
    """Run ``exeplan ARGS`` in this process, quietly; its wall seconds."""
    from exeplan.cli import main

    t0 = time.perf_counter()
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        code = main(list(args))
    if code != 0:
        raise RuntimeError(f"exeplan {' '.join(args)} exited {code}")
    return time.perf_counter() - t0


def _instructions(path: Path, n: int) -> None:
    unseen = crowd(max(20, n // 2 + 10), seed=1234)  # not the training crowd's seed; ~3 instructions a worker
    rows = [{"id": i, "text": t, "world": json.loads(w)}
            for i, t, w in zip(unseen.ids, unseen.texts, unseen.worlds, strict=True)][:n]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows), encoding="utf-8")


def _plans(path: Path, n: int) -> None:
    from benchmarks.bench_simulate import plans

    todo = plans()
    lines = [json.dumps({**todo[i % len(todo)].to_json(), "id": f"p{i}"}) for i in range(n)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _timed(n: int, quick: bool, command: Callable[[str, str], float], tmp: Path, name: str, full: Path,
           ) -> dict[str, float]:
    """``command(input, output)``'s wall rate on ``full`` (``n`` lines) and, unless quick, its marginal rate."""
    wall = command(str(full), str(tmp / f"{name}.jsonl"))
    out = {"per_second": n / wall, "seconds": wall}
    if not quick:
        part = tmp / f"{full.stem}-quarter.jsonl"
        if not part.exists():
            lines = full.read_text(encoding="utf-8").splitlines(keepends=True)
            part.write_text("".join(lines[: len(lines) // 4]), encoding="utf-8")
        small = command(str(part), str(tmp / f"{name}-quarter.jsonl"))
        out["marginal_per_second"] = (n - n // 4) / max(wall - small, 1e-9)
        out["setup_seconds"] = max(0.0, small - (n // 4) / out["marginal_per_second"])
    return out


def run(quick: bool = False) -> dict[str, Any]:
    """Measure (quick: 24 instructions and 6 plans, no sweep; else 600, 60 and a 4-seed sweep).

    Returns
    -------
    dict
        ``ray_start_seconds``; ``plan_local_per_second``, ``plan_ray_per_second``, ``plan_ratio``;
        ``simulate_local_per_second`` (one job), ``simulate_jobs_per_second`` (all cores),
        ``simulate_ray_per_second``, ``simulate_ratio`` (Ray over one job); outside quick mode also
        ``*_marginal_per_second``, ``*_setup_seconds`` and the ``*_marginal_ratio``; ``sweep_*`` (not quick);
        ``identical`` (the engines' outputs are the same bytes) and ``targets``.
    """
    import ray

    n_plan, n_sim = (24, 6) if quick else (600, 60)
    cpus = os.cpu_count() or 1
    tmp = Path(tempfile.mkdtemp(prefix="exeplan-bench-scale-out-"))
    ws = trained_workspace(60)
    _instructions(tmp / "instructions.jsonl", n_plan)
    n_plan = sum(1 for _ in (tmp / "instructions.jsonl").open(encoding="utf-8"))  # what the crowd gave
    _plans(tmp / "plans.jsonl", n_sim)
    result: dict[str, Any] = {"cores": cpus, "instructions": n_plan, "plans": n_sim}

    was_up = ray.is_initialized()
    t0 = time.perf_counter()
    if not was_up:
        from exeplan.distributed import local_instance_settings

        local_instance_settings()  # as the engine's own local instance
        ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False, configure_logging=False,
                 _node_ip_address="127.0.0.1")
    result["ray_start_seconds"] = time.perf_counter() - t0
    try:
        progress(f"scale-out: plan {n_plan} instructions, local then Ray")
        plan_args = ("plan", "--workspace", str(ws), "--in")
        figures: dict[str, dict[str, float]] = {}
        for name, extra in (("plan_local", ()), ("plan_ray", ("--engine", "ray"))):
            figures[name] = _timed(n_plan, quick, lambda i, o, extra=extra: _cli(*plan_args, i, "--out", o, *extra),
                                   tmp, name, tmp / "instructions.jsonl")
        progress(f"scale-out: simulate {n_sim} plans, local (1 and {cpus} jobs) then Ray")
        for name, extra in (("simulate_local", ("--jobs", "1")), ("simulate_jobs", ("--jobs", str(cpus))),
                            ("simulate_ray", ("--engine", "ray"))):
            figures[name] = _timed(n_sim, quick, lambda i, o, extra=extra: _cli("simulate", "--in", i, "--out", o,
                                                                                  "--quiet", *extra),
                                   tmp, name, tmp / "plans.jsonl")
        for name, f in figures.items():
            result.update({f"{name}_{k}": v for k, v in f.items()})
        for kind, base in (("plan_ratio", "plan"), ("simulate_ratio", "simulate"),
                           ("simulate_jobs_ratio", "simulate")):
            other = "jobs" if kind == "simulate_jobs_ratio" else "ray"
            for rate in ("per_second", "marginal_per_second"):
                if rate in figures[f"{base}_{other}"]:
                    suffix = "" if rate == "per_second" else "_marginal"
                    result[f"{kind}{suffix}"] = figures[f"{base}_{other}"][rate] / figures[f"{base}_local"][rate]
        same_plan = (tmp / "plan_local.jsonl").read_bytes() == (tmp / "plan_ray.jsonl").read_bytes()
        same_sim = len({(tmp / f"{k}.jsonl").read_bytes() for k in ("simulate_local", "simulate_jobs",
                                                                     "simulate_ray")}) == 1
        result["identical"] = same_plan and same_sim

        if not quick:
            seeds = ["11", "12", "13", "14"]
            progress("scale-out: 4 small reproduce runs one after another")
            t0 = time.perf_counter()
            for s in seeds:
                _cli("reproduce", "--workspace", str(tmp / f"seq-{s}"), "--seed", s, "--no-track", "--jobs", "1",
                     *[a if a != "--crowd-workers" else "--workers" for a in SWEEP_SIZES])
            sequential = time.perf_counter() - t0
            progress("scale-out: the same 4 seeds as one sweep on Ray")
            swept = _cli("sweep", "--workspace", str(tmp / "sweep"), "--seeds", *seeds, "--engine", "ray",
                         "--no-track", *SWEEP_SIZES)
            result.update(sweep_seeds=len(seeds), sweep_sequential_seconds=sequential, sweep_ray_seconds=swept,
                          sweep_ratio=sequential / swept)
    finally:
        if not was_up:
            ray.shutdown()

    targets = {"outputs identical": target("the same bytes from both engines", float(result["identical"]),
                                           bool(result["identical"]))}
    if cpus >= 2 and not quick:  # quick inputs are too small for the actors' start to pay off
        ratio = result["simulate_ratio_marginal"]
        targets["simulate ray speed-up"] = target(">= 1.6x one local job on 2 cores (marginal rate)", ratio,
                                                  ratio >= 1.6)
    result["targets"] = targets
    return result
