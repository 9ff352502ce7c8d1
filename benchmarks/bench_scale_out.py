"""Benchmark of the Ray engine (issue 17): plan and simulate throughput against the local engine, and a sweep.

On the same machine and the same inputs, through the real CLI in this process:

- ``exeplan plan`` (one process, the local engine's only mode) against ``--engine ray`` (one actor per
  CPU of the local Ray instance);
- ``exeplan simulate --jobs 1`` and ``--jobs N`` (the local engine's processes) against ``--engine ray``;
- (not in quick mode) the wall time of ``exeplan sweep --engine ray`` over 4 small seeds against 4 reproduce
  runs one after another, and against ``exeplan sweep --engine local`` (spawned processes, the same
  parallelism without Ray); fresh workspaces for each.

Each command's wall time includes its own set-up (models loaded, actors started): what a user waits for.
The local commands run in this process, where the spaCy model stays loaded between commands, so their
set-up is smaller than a fresh ``exeplan plan``'s; the Ray actors load everything afresh each command.
Outside quick mode each command also runs on a quarter of the input, and the *marginal* rate (the
extra lines over the extra seconds) is the throughput once set up - what a long input sees, and the rate
the ratios to compare are of. The runs alternate (local full, Ray full, Ray quarter, local quarter), so a
load that drifts moves both engines alike. Ray's own start-up (the local instance, once per process or
cluster) is measured apart and kept out of every figure. The outputs of the engines are compared byte for
byte as they are timed. :func:`table` is the human-readable summary (the runner prints it on stderr).

Every command also reports the *cores it used*: the CPU seconds of this process and all its descendants
(Ray's raylet and workers, the pool processes) over its wall seconds. A speed-up needs more cores used,
and on a machine shared with other sessions the kernel may not give them: Linux's autogroup scheduling
shares the CPU between sessions, not processes, so a second process of the same session can take its
share from the first instead of from the others.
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


def _tree_cpu_seconds() -> float | None:
    """CPU seconds of this process and all its descendants (Ray's raylet and workers, pool processes), Linux only.

    The live processes' own times plus what they reaped (a finished pool worker's time is in its
    parent's ``cutime``); ``None`` where ``/proc`` cannot tell.
    """
    tick = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
    stats: dict[int, tuple[int, float]] = {}
    try:
        for entry in os.scandir("/proc"):
            if not entry.name.isdigit():
                continue
            try:
                raw = Path(entry.path, "stat").read_text()
            except OSError:  # gone in the meantime
                continue
            fields = raw[raw.rindex(")") + 2:].split()  # after the command name, which may hold spaces
            stats[int(entry.name)] = (int(fields[1]), sum(int(f) for f in fields[11:15]) / tick)
    except OSError:
        return None
    tree, todo = {os.getpid()}, [os.getpid()]
    children: dict[int, list[int]] = {}
    for pid, (ppid, _) in stats.items():
        children.setdefault(ppid, []).append(pid)
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in tree:
                tree.add(child)
                todo.append(child)
    return sum(stats[pid][1] for pid in tree if pid in stats)


#: The CPU seconds (this process and its descendants) of the last :func:`_cli` call (``None`` without ``/proc``).
_LAST_CPU: list[float | None] = [None]


def _cli(*args: str) -> float:
    """Run ``exeplan ARGS`` in this process, quietly; its wall seconds (its CPU seconds: ``_LAST_CPU``)."""
    from exeplan.cli import main

    cpu0, t0 = _tree_cpu_seconds(), time.perf_counter()
    with redirect_stdout(io.StringIO()), redirect_stderr(io.StringIO()):
        code = main(list(args))
    wall = time.perf_counter() - t0
    cpu1 = _tree_cpu_seconds()
    if code != 0:
        raise RuntimeError(f"exeplan {' '.join(args)} exited {code}")
    _LAST_CPU[0] = None if cpu0 is None or cpu1 is None else cpu1 - cpu0
    return wall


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


def _quarter(full: Path) -> Path:
    """The first quarter of ``full``'s lines, beside it (made once)."""
    part = full.with_name(f"{full.stem}-quarter.jsonl")
    if not part.exists():
        lines = full.read_text(encoding="utf-8").splitlines(keepends=True)
        part.write_text("".join(lines[: len(lines) // 4]), encoding="utf-8")
    return part


def _compare(n: int, quick: bool, commands: dict[str, Callable[[str, str], float]], tmp: Path, full: Path,
             ) -> dict[str, dict[str, float]]:
    """Each command's wall rate on ``full`` (``n`` lines) and, unless quick, its marginal rate and set-up.

    The first command is the baseline: the order is baseline, others, others again, baseline again
    (on the quarter), so a drifting load weighs on both sides alike.
    """
    names = list(commands)
    walls, cpu = {}, {}
    for name in names:
        walls[name] = commands[name](str(full), str(tmp / f"{name}.jsonl"))
        cpu[name] = _LAST_CPU[0]
    out: dict[str, dict[str, float]] = {name: {"per_second": n / wall, "seconds": wall} for name, wall in walls.items()}
    for name, used in cpu.items():
        if used is not None:
            out[name].update(cpu_seconds=used, cores_used=used / walls[name])
    if not quick:
        part = _quarter(full)
        small, small_cpu = {}, {}
        for name in names[::-1]:
            small[name] = commands[name](str(part), str(tmp / f"{name}-quarter.jsonl"))
            small_cpu[name] = _LAST_CPU[0]
        for name in names:
            marginal = (n - n // 4) / max(walls[name] - small[name], 1e-9)
            out[name].update(marginal_per_second=marginal,
                             setup_seconds=max(0.0, small[name] - (n // 4) / marginal))
            if cpu[name] is not None and small_cpu[name] is not None:
                # What a line costs in CPU once set up: does not depend on the share of the machine the
                # session got, which moves from run to run on a shared machine.
                out[name]["marginal_per_cpu_second"] = (n - n // 4) / max(cpu[name] - small_cpu[name], 1e-9)
    return out


def run(quick: bool = False) -> dict[str, Any]:
    """Measure (quick: 24 instructions and 6 plans, no sweep; else 600, 60 and a 4-seed sweep).

    Returns
    -------
    dict
        ``ray_start_seconds``; ``plan_local_per_second``, ``plan_ray_per_second``, ``plan_ratio``;
        ``simulate_local_per_second`` (one job), ``simulate_jobs_per_second`` (all cores),
        ``simulate_ray_per_second``, ``simulate_ratio`` (Ray over one job), ``simulate_jobs_ratio`` (all
        cores over one job); ``*_cpu_seconds`` and ``*_cores_used`` (CPU seconds of this process and its
        descendants, and those over the wall seconds: how much of the machine a command got). Outside quick
        mode also ``*_marginal_per_second``, ``*_setup_seconds``, ``*_marginal_per_cpu_second`` (lines per
        CPU second once set up), the ``*_marginal`` and ``*_per_cpu`` ratios (the latter: what the engine
        costs in CPU against the local one, whatever share of the machine either got), and ``sweep_*``:
        ``sweep_sequential_seconds``, ``sweep_ray_seconds``, ``sweep_local_seconds``, ``sweep_ratio``
        (sequential over Ray), ``sweep_local_ratio`` (sequential over local processes),
        ``sweep_*_cores_used``; ``load_average_start`` and ``_end``; ``identical`` (the engines' outputs are
        the same bytes), ``table`` (the human-readable summary) and ``targets``.
    """
    from exeplan.distributed import connected

    n_plan, n_sim = (24, 6) if quick else (600, 60)
    cpus = os.cpu_count() or 1
    tmp = Path(tempfile.mkdtemp(prefix="exeplan-bench-scale-out-"))
    ws = trained_workspace(60)
    _instructions(tmp / "instructions.jsonl", n_plan)
    n_plan = sum(1 for _ in (tmp / "instructions.jsonl").open(encoding="utf-8"))  # what the crowd gave
    _plans(tmp / "plans.jsonl", n_sim)
    result: dict[str, Any] = {"cores": cpus, "instructions": n_plan, "plans": n_sim,
                              "load_average_start": os.getloadavg()[0]}

    t0 = time.perf_counter()
    # The engine's own local instance (its settings: workers at niceness 0, actors not restarted), started
    # once here so that its start is timed apart; every command below finds it up and leaves it running.
    with connected() as ray:
        result["ray_start_seconds"] = time.perf_counter() - t0
        result["ray_cpus"] = int(ray.cluster_resources().get("CPU", 0))
        progress(f"scale-out: Ray up in {result['ray_start_seconds']:.1f} s ({result['ray_cpus']} CPUs); plan "
                 f"{n_plan} instructions, local and Ray")
        plan_args = ("plan", "--workspace", str(ws), "--in")
        figures = _compare(n_plan, quick, {
            name: (lambda i, o, extra=extra: _cli(*plan_args, i, "--out", o, *extra))
            for name, extra in (("plan_local", ()), ("plan_ray", ("--engine", "ray")))},
            tmp, tmp / "instructions.jsonl")
        progress(f"scale-out: simulate {n_sim} plans, local (1 and {cpus} jobs) and Ray")
        figures.update(_compare(n_sim, quick, {
            name: (lambda i, o, extra=extra: _cli("simulate", "--in", i, "--out", o, "--quiet", *extra))
            for name, extra in (("simulate_local", ("--jobs", "1")), ("simulate_jobs", ("--jobs", str(cpus))),
                                ("simulate_ray", ("--engine", "ray")))}, tmp, tmp / "plans.jsonl"))
        for name, f in figures.items():
            result.update({f"{name}_{k}": v for k, v in f.items()})
        for kind, base, other in (("plan_ratio", "plan", "ray"), ("simulate_ratio", "simulate", "ray"),
                                  ("simulate_jobs_ratio", "simulate", "jobs")):
            for rate, suffix in (("per_second", ""), ("marginal_per_second", "_marginal"),
                                 ("marginal_per_cpu_second", "_per_cpu")):
                if rate in figures[f"{base}_{other}"] and rate in figures[f"{base}_local"]:
                    result[f"{kind}{suffix}"] = figures[f"{base}_{other}"][rate] / figures[f"{base}_local"][rate]
        same_plan = (tmp / "plan_local.jsonl").read_bytes() == (tmp / "plan_ray.jsonl").read_bytes()
        same_sim = len({(tmp / f"{k}.jsonl").read_bytes() for k in ("simulate_local", "simulate_jobs",
                                                                     "simulate_ray")}) == 1
        result["identical"] = same_plan and same_sim

        if not quick:
            seeds = ["11", "12", "13", "14"]
            progress("scale-out: the 4 seeds as one sweep on Ray")
            swept = _cli("sweep", "--workspace", str(tmp / "sweep-ray"), "--seeds", *seeds, "--engine", "ray",
                         "--no-track", *SWEEP_SIZES)
            cores = {"ray": None if _LAST_CPU[0] is None else _LAST_CPU[0] / swept}
            progress(f"scale-out: sweep on Ray {swept:.0f} s; the 4 seeds as small reproduce runs one after another")
            t0, cpu0 = time.perf_counter(), _tree_cpu_seconds()
            for s in seeds:
                _cli("reproduce", "--workspace", str(tmp / f"seq-{s}"), "--seed", s, "--no-track", "--jobs", "1",
                     *[a if a != "--crowd-workers" else "--workers" for a in SWEEP_SIZES])
            sequential = time.perf_counter() - t0
            cpu1 = _tree_cpu_seconds()
            cores["sequential"] = None if cpu0 is None or cpu1 is None else (cpu1 - cpu0) / sequential
            progress(f"scale-out: sequential {sequential:.0f} s; the 4 seeds as one sweep on local processes")
            local = _cli("sweep", "--workspace", str(tmp / "sweep-local"), "--seeds", *seeds, "--engine", "local",
                         "--no-track", *SWEEP_SIZES)
            cores["local"] = None if _LAST_CPU[0] is None else _LAST_CPU[0] / local
            result.update({f"sweep_{k}_cores_used": v for k, v in cores.items() if v is not None})
            same = {(tmp / d / "sweep.md").read_text(encoding="utf-8") for d in ("sweep-ray", "sweep-local")}
            result.update(sweep_seeds=len(seeds), sweep_sequential_seconds=sequential, sweep_ray_seconds=swept,
                          sweep_local_seconds=local, sweep_ratio=sequential / swept,
                          sweep_local_ratio=sequential / local, sweep_identical=len(same) == 1)

    result["load_average_end"] = os.getloadavg()[0]
    targets = {"outputs identical": target("the same bytes from both engines", float(result["identical"]),
                                           bool(result["identical"]))}
    if cpus >= 2 and not quick:  # quick inputs are too small for the actors' start to pay off
        ratio = result["simulate_ratio_marginal"]
        targets["simulate ray speed-up"] = target(">= 1.6x one local job on 2 cores (marginal rate)", ratio,
                                                  ratio >= 1.6)
    result["targets"] = targets
    result["table"] = table(result)
    return result


def table(r: dict[str, Any]) -> str:
    """The figures of :func:`run` as a Markdown table (what ``docs/scaling.md`` shows)."""
    def rate(name: str, unit: str) -> str:
        used = f", {r[f'{name}_cores_used']:.2f} cores used" if f"{name}_cores_used" in r else ""
        wall = f"{r[f'{name}_per_second']:.3g} {unit}/s ({r[f'{name}_seconds']:.1f} s{used})"
        if f"{name}_marginal_per_second" in r:
            wall += f"; marginal {r[f'{name}_marginal_per_second']:.3g} /s, set-up {r[f'{name}_setup_seconds']:.1f} s"
        if f"{name}_marginal_per_cpu_second" in r:
            wall += f"; {r[f'{name}_marginal_per_cpu_second']:.3g} per CPU second"
        return wall

    def ratio(key: str) -> str:
        text = f"{r[key]:.2f}x wall"
        text += f", **{r[key + '_marginal']:.2f}x marginal**" if key + "_marginal" in r else ""
        return text + (f", {r[key + '_per_cpu']:.2f}x per CPU second" if key + "_per_cpu" in r else "")

    rows = [f"| Ray start (local instance, {r.get('ray_cpus', '?')} CPUs), apart | | "
            f"{r['ray_start_seconds']:.1f} s | |",
            f"| `plan`, {r['instructions']} instructions | {rate('plan_local', 'instr')} | "
            f"{rate('plan_ray', 'instr')} | {ratio('plan_ratio')} |",
            f"| `simulate`, {r['plans']} plans (local `--jobs 1`) | {rate('simulate_local', 'plans')} | "
            f"{rate('simulate_ray', 'plans')} | {ratio('simulate_ratio')} |",
            f"| `simulate`, local `--jobs {r['cores']}` against `--jobs 1` | {rate('simulate_jobs', 'plans')} | | "
            f"{ratio('simulate_jobs_ratio')} |"]
    if "sweep_ray_seconds" in r:
        def used(key: str) -> str:
            return f", {r[f'sweep_{key}_cores_used']:.2f} cores used" if f"sweep_{key}_cores_used" in r else ""

        rows.append(f"| sweep of {r['sweep_seeds']} seeds against them one after another "
                    f"({r['sweep_sequential_seconds']:.0f} s{used('sequential')}) | local processes "
                    f"{r['sweep_local_seconds']:.0f} s{used('local')} ({r['sweep_local_ratio']:.2f}x) | "
                    f"{r['sweep_ray_seconds']:.0f} s{used('ray')} | **{r['sweep_ratio']:.2f}x** |")
    return "\n".join(["| | local | Ray | Ray / local |", "|---|---|---|---|", *rows]) + "\n"
