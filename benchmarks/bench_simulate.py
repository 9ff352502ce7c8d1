"""Benchmark of the simulation stage: plans validated per second and the real-time factor.

Self-contained: it builds its own plans (no planner, no workspace) and runs them without rendering.

Run ``python benchmarks/bench_simulate.py [--quick]``; or ``run(quick=True)`` from the benchmark suite.

Examples
--------
>>> figures = run(quick=True)  # doctest: +SKIP
>>> figures["real_time_factor"] > 1  # doctest: +SKIP
True
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from typing import Any

from exeplan.plans import MES, Plan, Step
from exeplan.vocabulary import ACTIONS_FOR, formulas_of
from exeplan.world import World


def _step(subgoal: str, loc: str, tool: str) -> Step:
    return Step(subgoal, "instructed", MES(loc=loc, act=ACTIONS_FOR[subgoal], tool=tool))


def _plan(pid: str, task: str, steps: list[Step], world: dict[str, Any] | None = None) -> Plan:
    subgoals = tuple(s.subgoal for s in steps)
    return Plan(pid, "exeplan", task, subgoals, tuple(formulas_of(subgoals)), (), tuple(steps), 1.0, True, None,
                World.from_json(world or {}))


def plans() -> list[Plan]:
    """Representative plans: the three one-step tasks, two- and three-step sequences, one failure."""
    return [
        _plan("clean", "clean", [_step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}),
        _plan("drill", "drill", [_step("DrillHole", "bottom-right", "driller")]),
        _plan("install", "install", [_step("InstallScrew", "center", "screwdriver")],
              {"spots": {"center": {"hole": True}}}),
        _plan("drill-clean", "clean", [_step("DrillHole", "center", "driller"),
                                       _step("CleanSpot", "center", "rag")]),
        _plan("drill-clean-install", "install", [_step("DrillHole", "upper-right", "driller"),
                                                 _step("CleanSpot", "upper-right", "broom"),
                                                 _step("InstallScrew", "upper-right", "screwdriver")]),
        _plan("missing-tool", "drill", [_step("DrillHole", "center", "driller")], {"tools": ["brush"]}),
    ]


def run(quick: bool = False) -> dict[str, Any]:
    """Validate the benchmark plans (once when ``quick``, three rounds otherwise) and time them.

    Returns
    -------
    dict
        ``plans``, ``wall_seconds``, ``cpu_seconds``, ``sim_seconds``, ``plans_per_second`` (wall),
        ``real_time_factor`` (simulated seconds per wall second), ``three_step_wall_seconds`` and
        ``three_step_cpu_seconds`` (the best round of the drill-clean-install plan), ``successes``,
        ``overhead_ratio`` (that plan's wall time over stepping the same model for as long with
        physics only, measured in the same process), ``parallel`` (see :func:`parallel_ratio`),
        ``targets`` (<= 2 s per three-step plan; faster than real time) and the setup (versions,
        timestep, cores).
    """
    from exeplan.simulation import validate_plan
    from exeplan.simulation.workcell import CellConfig

    rounds = 1 if quick else 3
    todo = plans()
    validate_plan(todo[0])  # warm-up: imports, the IK model's compilation
    wall = cpu = sim = 0.0
    n = ok = 0
    best_three = (float("inf"), float("inf"))
    for _ in range(rounds):
        for p in todo:
            t0, c0 = time.perf_counter(), time.process_time()
            r = validate_plan(p)
            dw, dc = time.perf_counter() - t0, time.process_time() - c0
            wall, cpu, sim = wall + dw, cpu + dc, sim + r.sim_seconds
            n += 1
            ok += r.success
            if p.id == "drill-clean-install":
                best_three = min(best_three, (dw, dc))
    import mujoco

    # In-process comparison: the same model stepped for the same simulated time with no controller, IK,
    # checks or primitives - what the physics alone costs - so the ratio is the stage's own overhead.
    from exeplan.simulation.validate import usage_of
    from exeplan.simulation.workcell import Workcell

    three = next(p for p in todo if p.id == "drill-clean-install")
    cell = Workcell(three.world, CellConfig(), usage_of(three))
    steps = round(validate_plan(three).sim_seconds / cell.model.opt.timestep)
    t0 = time.perf_counter()
    mujoco.mj_step(cell.model, cell.data, nstep=steps)
    physics_only = time.perf_counter() - t0
    parallel = parallel_ratio(todo * (2 if quick else 4))  # enough plans that start-up is not all
    return {
        "benchmark": "simulate",
        "quick": quick,
        "plans": n,
        "successes": ok,
        "wall_seconds": round(wall, 3),
        "cpu_seconds": round(cpu, 3),
        "sim_seconds": round(sim, 3),
        "plans_per_second": round(n / wall, 3),
        "real_time_factor": round(sim / wall, 2),
        "real_time_factor_cpu": round(sim / cpu, 2),
        "three_step_wall_seconds": round(best_three[0], 3),
        "three_step_cpu_seconds": round(best_three[1], 3),
        "physics_only_seconds": round(physics_only, 3),
        "overhead_ratio": round(best_three[0] / physics_only, 2),
        "parallel": parallel,
        "jobs2_over_jobs1_wall": parallel["jobs2_over_jobs1_wall"],
        "targets": {
            "three_step_plan_under_2s": {"target": "<= 2 s wall per three-step plan",
                                         "measured": round(best_three[0], 3), "met": best_three[0] <= 2.0},
            "faster_than_real_time": {"target": ">= 1 simulated second per wall second",
                                      "measured": round(sim / wall, 2), "met": sim / wall >= 1.0},
        },
        "timestep": CellConfig().timestep,
        "cpu_count": os.cpu_count(),
        "mujoco": mujoco.__version__,
        "python": platform.python_version(),
    }


def parallel_ratio(todo: list[Plan], jobs: int = 2) -> dict[str, Any]:
    """The same plans simulated on 1 and on ``jobs`` processes, one after the other in this run.

    Both go through :func:`exeplan.parallel.ordered_map` as ``exeplan simulate --jobs`` does: one job in
    this process (already warm), ``jobs`` workers spawned for the measurement (their start-up, imports
    and IK model included, as a user pays them). ``jobs2_over_jobs1_wall`` is the wall-time ratio (0.5
    would be a perfect split on two idle cores); ``identical`` says whether the result lines are equal.
    ``cpu_share_jobs_N`` is the plans' CPU time over their wall time inside the workers: near 1 when each
    worker had a core to itself, near 0.5 when something else on the machine took half of it (on a
    shared machine the ratio alone cannot tell a slow split from a busy machine). ``load_average`` is
    the 1-minute load before the measurement.
    """
    from exeplan.parallel import ordered_map
    from exeplan.simulation.validate import warm_up

    rows = [p.to_json() for p in todo]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    walls, outs, shares = {}, {}, {}
    for n in (1, jobs):
        t0 = time.perf_counter()
        timed = list(ordered_map(_timed_validate, rows, n, initializer=warm_up))
        walls[n] = time.perf_counter() - t0
        outs[n] = [json.dumps(r) for r, _, _ in timed]
        shares[n] = sum(c for _, _, c in timed) / max(sum(w for _, w, _ in timed), 1e-9)
    return {"plans": len(rows), "jobs": jobs, "jobs_1_wall_seconds": round(walls[1], 3),
            f"jobs_{jobs}_wall_seconds": round(walls[jobs], 3),
            "jobs2_over_jobs1_wall": round(walls[jobs] / walls[1], 3), "identical": outs[1] == outs[jobs],
            "cpu_share_jobs_1": round(shares[1], 3), f"cpu_share_jobs_{jobs}": round(shares[jobs], 3),
            "load_average": None if load is None else round(load, 2)}


def _timed_validate(row: dict[str, Any]) -> tuple[dict[str, Any], float, float]:
    """One plan's result line with the wall and CPU seconds it took (module level: a worker's job)."""
    from exeplan.simulation.validate import validate_plan_json

    t0, c0 = time.perf_counter(), time.process_time()
    result = validate_plan_json(row)
    return result, time.perf_counter() - t0, time.process_time() - c0


if __name__ == "__main__":  # pragma: no cover
    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
