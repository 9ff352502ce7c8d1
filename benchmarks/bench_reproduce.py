"""Benchmark of ``exeplan reproduce``: wall time and peak memory of a fresh run and of the cached re-run.

Each run is a child process (``python -m exeplan.cli reproduce --workspace TMP ...``) on a fresh
temporary workspace; the re-run uses the same workspace, so every stage should be reused. Peak memory
is ``RUSAGE_CHILDREN.ru_maxrss`` measured by a small wrapper interpreter that starts the command
(see ``_MEASURE``), one wrapper per run, so the two runs are measured apart and the figure is not
inflated by this process's own memory. psutil is not installed, and is not needed.

Quick mode runs the small crowd (``--workers 60 --volunteers 5 --n-unlabelled 150 --bootstrap 50``).

With a baseline (``python -m benchmarks reproduce --baseline REF``) it instead runs a fresh reproduce of
the commit ``REF`` (its tree exported by ``git archive`` into a temporary folder, run from there with this
environment's packages) and of this checkout, alternately on the same machine, and reports per stage the
ratio of wall time (HEAD over baseline), the ratio of the whole runs' CPU time (this process's children's
user + system time, workers included), and which numbers of ``tables.json`` differ between the two.
"""

from __future__ import annotations

import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks._data import progress, target

QUICK_ARGS: tuple[str, ...] = ("--workers", "60", "--volunteers", "5", "--n-unlabelled", "150", "--bootstrap", "50")
#: Targets (DESIGN): the default corpus in 10 minutes and 4 GB; a cached re-run in 15 s.
MAX_SECONDS, MAX_BYTES, MAX_CACHED_SECONDS = 600.0, 4 * 1024**3, 15.0


#: Runs the command given as its arguments and prints the peak RSS (kB) of it and its children. A small
#: fresh interpreter forks the measured process: a child forked straight from this (large) process
#: would count the pages it shares with it until exec, so its ``ru_maxrss`` would be this process's.
_MEASURE = ("import resource, subprocess, sys; rc = subprocess.call(sys.argv[1:]); "
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr); sys.exit(rc)")


def _run_child(args: list[str], log: Path, env: dict[str, str]) -> tuple[float, int, int]:
    """``(wall seconds, peak RSS in bytes, return code)`` of one child process, output to ``log``."""
    log.parent.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with log.open("w") as out:
        p = subprocess.run([sys.executable, "-c", _MEASURE, *args], stdout=out, stderr=subprocess.PIPE, env=env,
                           cwd=log.parent, text=True)
    wall = time.perf_counter() - t0
    lines = p.stderr.strip().splitlines()
    with log.open("a") as out:  # the command's own stderr, then the measurement line
        out.write(p.stderr)
    peak_kb = int(lines[-1]) if lines and lines[-1].isdigit() else 0
    return wall, peak_kb * 1024, p.returncode  # Linux: ru_maxrss is in kilobytes


_STAGE_LINE = re.compile(r"^\[\d+/\d+\] (\w+)\s+done in ([0-9.]+) s")


def stage_seconds(log_text: str) -> dict[str, float]:
    """``{stage: wall seconds}`` from reproduce's stage lines ("[4/8] selftrain done in 236.9 s ...").

    >>> stage_seconds("[4/8] selftrain done in 236.9 s (elapsed 260 s): ...\\n[5/8] train     done in 1.5 s")
    {'selftrain': 236.9, 'train': 1.5}
    """
    return {m.group(1): float(m.group(2)) for m in map(_STAGE_LINE.match, log_text.splitlines()) if m}


_STAGE_DONE = re.compile(r"^\[\d+/\d+\] (\w+)\s+done in [0-9.]+ s \(elapsed [0-9.]+ s\): (.*)$")
_COUNTED = re.compile(r"\b\d+/(\d+) (?:succeeded|executable)\b")


def stage_items(log_text: str) -> dict[str, int]:
    """``{stage: plans}`` for the plan and simulate stages: the sum of the ``K/N`` counts of their lines.

    The work of those stages depends on the lab sets a commit has, so seconds per plan compare commits.

    >>> stage_items("[7/8] simulate  done in 36.4 s (elapsed 519 s): literal 3/60 succeeded, exeplan 60/60 succeeded")
    {'simulate': 120}
    """
    out = {}
    for m in map(_STAGE_DONE.match, log_text.splitlines()):
        if m and m.group(1) in ("plan", "simulate"):
            out[m.group(1)] = sum(int(n) for n in _COUNTED.findall(m.group(2)))
    return out


def _cpu_children() -> float:
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def _export(repo: Path, ref: str, dest: Path) -> str:
    """The tree of ``ref`` (a commit of ``repo``) written to ``dest``; returns the full commit hash."""
    commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--verify", f"{ref}^{{commit}}"],
                            capture_output=True, text=True, check=True).stdout.strip()
    dest.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(repo), "archive", commit], capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return commit


def _differences(a: Path, b: Path) -> list[str]:
    """The dotted paths of ``tables.json`` numbers that differ between two runs (or are in one only)."""
    import json

    from exeplan.metrics import flatten

    fa, fb = (flatten(json.loads(p.read_text(encoding="utf-8"))) for p in (a, b))
    return sorted(".".join(k) for k in set(fa) | set(fb) if fa.get(k) != fb.get(k))


def _supported(args: list[str], help_text: str) -> list[str]:
    """``args`` without the options a command's ``--help`` does not list (an older commit lacks e.g. ``--quiet``).

    >>> _supported(["--workspace", "W", "--quiet", "--jobs", "2", "--workers", "60"], "--workspace DIR --workers N")
    ['--workspace', 'W', '--workers', '60']
    """
    out: list[str] = []
    i = 0
    while i < len(args):
        opt = args[i]
        takes_value = i + 1 < len(args) and not args[i + 1].startswith("--")
        if not opt.startswith("--") or re.search(rf"{re.escape(opt)}\b", help_text):
            out.extend(args[i: i + 1 + takes_value])
        i += 1 + takes_value
    return out


def run_against(baseline: str, quick: bool = False, jobs_check: bool = True) -> dict[str, Any]:
    """A fresh reproduce of ``baseline`` and of this checkout, one after the other, compared stage by stage.

    HEAD runs with ``--jobs 2``; with ``jobs_check`` it runs once more with ``--jobs 1`` and the two
    ``tables.json`` are compared byte for byte (``tables_identical_jobs_1_2``).
    """
    import exeplan

    here = Path(exeplan.__file__).resolve().parents[1]
    root = Path(tempfile.mkdtemp(prefix="exeplan-bench-baseline-"))
    commit = _export(here, baseline, root / "base")
    shutil.copytree(here / "exeplan", root / "head" / "exeplan", ignore=shutil.ignore_patterns("__pycache__"))
    (root / "head1").mkdir()
    out: dict[str, Any] = {"benchmark": "reproduce", "quick": quick, "baseline": commit}
    logs: dict[str, str] = {}
    from exeplan.annotation.huric import ENV_VAR, huric_folder

    # $EXEPLAN_HURIC (if set) for both sides: the baseline's exported tree would not find ../shared on its own.
    huric = huric_folder()
    sides = [("base", "base", ()), ("head", "head", ("--jobs", "2"))]
    if jobs_check:
        sides.append(("head_jobs1", "head", ("--jobs", "1")))
    for side, code, extra in sides:  # alternately: the baseline first, then HEAD, on the same machine
        env = {**os.environ, "PYTHONPATH": str(root / code), **({ENV_VAR: str(huric)} if huric else {})}
        cmd = [sys.executable, "-m", "exeplan.cli", "reproduce"]
        help_text = subprocess.run([*cmd, "--help"], env=env, cwd=root, capture_output=True, text=True,
                                   check=True).stdout  # cwd: "-m" would import the exeplan of the current folder
        args = [*cmd, *_supported(["--workspace", str(root / side / "ws"), "--quiet", *extra,
                                   *(QUICK_ARGS if quick else ())], help_text)]
        progress(f"reproduce: {side} ({commit[:10] if code == 'base' else 'HEAD'}) fresh run "
                 f"{' '.join(args[4:])}, log {root / side}.log")
        cpu0 = _cpu_children()
        wall, rss, rc = _run_child(args, root / f"{side}.log", env)
        if rc != 0:
            raise RuntimeError(f"exeplan reproduce ({side}) failed ({rc}); see {root / side}.log")
        out[f"{side}_wall_seconds"] = round(wall, 2)
        out[f"{side}_cpu_seconds"] = round(_cpu_children() - cpu0, 2)
        out[f"{side}_peak_rss_mb"] = round(rss / 2**20, 1)
        logs[side] = (root / f"{side}.log").read_text(encoding="utf-8")
        out[f"{side}_stage_seconds"] = stage_seconds(logs[side])
        out[f"{side}_stage_plans"] = stage_items(logs[side])
        progress(f"reproduce: {side} {wall:.1f} s wall, {out[f'{side}_cpu_seconds']:.1f} s CPU")
    base, head = out["base_stage_seconds"], out["head_stage_seconds"]
    out["stage_wall_ratio"] = {k: round(head[k] / base[k], 3) for k in base if k in head and base[k] > 0}
    # Per plan: the plan and simulate stages of a commit with more lab sets do more work, not slower work.
    bp, hp = out["base_stage_plans"], out["head_stage_plans"]
    out["stage_wall_ratio_per_plan"] = {k: round((head[k] / hp[k]) / (base[k] / bp[k]), 3) for k in bp
                                        if k in hp and bp[k] and hp[k] and base.get(k) and k in head}
    wall_ratio = out["head_wall_seconds"] / out["base_wall_seconds"]
    cpu_ratio = out["head_cpu_seconds"] / out["base_cpu_seconds"] if out["base_cpu_seconds"] else float("nan")
    out["wall_ratio"], out["cpu_ratio"] = round(wall_ratio, 3), round(cpu_ratio, 3)
    tables = {side: root / side / "ws" / "reports" / "tables.json" for side, _, _ in sides}
    diff = _differences(tables["base"], tables["head"])
    out["tables_identical"] = not diff
    out["tables_differences"] = diff
    out["targets"] = {
        "wall_half_of_baseline": target("HEAD's wall <= 0.5x the baseline's", wall_ratio, wall_ratio <= 0.5),
        "cpu_half_of_baseline": target("HEAD's CPU <= 0.5x the baseline's", cpu_ratio, cpu_ratio <= 0.5),
    }
    if jobs_check:
        same = tables["head"].read_bytes() == tables["head_jobs1"].read_bytes()
        out["tables_identical_jobs_1_2"] = same
        out["targets"]["tables_jobs_1_2"] = target("tables.json byte-identical for --jobs 1 and --jobs 2",
                                                   float(same), same)
    return out


def run(quick: bool = False, baseline: str | None = None) -> dict[str, Any]:
    """Run ``exeplan reproduce`` twice on a fresh workspace (the second run cached) and measure both.

    Returns
    -------
    dict
        ``wall_seconds``, ``peak_rss_mb``, ``cached_wall_seconds``, ``cached_peak_rss_mb``,
        ``cached_all_reused`` (the re-run's output says every stage was reused), the arguments, and
        ``targets``. With ``baseline``: :func:`run_against`.
    """
    if baseline is not None:
        return run_against(baseline, quick)
    import exeplan

    root = Path(tempfile.mkdtemp(prefix="exeplan-bench-reproduce-"))
    ws = root / "ws"
    # Both runs use a snapshot of the package: the stage cache keys hash the code, and other people's
    # edits to the repository between the two runs would otherwise make the re-run recompute.
    code = root / "code"
    shutil.copytree(Path(exeplan.__file__).parent, code / "exeplan", ignore=shutil.ignore_patterns("__pycache__"))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(code), os.environ.get("PYTHONPATH")) if p)}
    args = [sys.executable, "-m", "exeplan.cli", "reproduce", "--workspace", str(ws), *(QUICK_ARGS if quick else ())]
    progress(f"reproduce: fresh run {' '.join(args[3:])} (log {root / 'first.log'})")
    wall, rss, rc = _run_child(args, root / "first.log", env)
    if rc != 0:
        raise RuntimeError(f"exeplan reproduce failed ({rc}); see {root / 'first.log'}")
    progress(f"reproduce: fresh run {wall:.1f} s, peak {rss / 2**20:.0f} MB; cached re-run")
    cwall, crss, crc = _run_child(args, root / "second.log", env)
    if crc != 0:
        raise RuntimeError(f"cached exeplan reproduce failed ({crc}); see {root / 'second.log'}")
    reused_line = next((ln for ln in (root / "second.log").read_text().splitlines() if "stages reused" in ln), "")
    all_reused = "none" not in reused_line and "report" in reused_line
    return {
        "benchmark": "reproduce",
        "quick": quick,
        "args": args[3:],
        "wall_seconds": round(wall, 2),
        "peak_rss_mb": round(rss / 2**20, 1),
        "cached_wall_seconds": round(cwall, 2),
        "cached_peak_rss_mb": round(crss / 2**20, 1),
        "cached_all_reused": all_reused,
        "targets": {
            "wall_under_10_min": target("<= 600 s (default corpus)", wall, wall <= MAX_SECONDS),
            "memory_under_4_GB": target("<= 4096 MB peak RSS", rss / 2**20, rss <= MAX_BYTES),
            "cached_under_15_s": target("<= 15 s cached re-run", cwall, cwall <= MAX_CACHED_SECONDS),
        },
    }


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
