"""Benchmark of ``exeplan reproduce``: wall time and peak memory of a fresh run and of the cached re-run.

Each run is a child process (``python -m exeplan.cli reproduce --workspace TMP ...``) on a fresh
temporary workspace; the re-run uses the same workspace, so every stage should be reused. Peak memory
is ``RUSAGE_CHILDREN.ru_maxrss`` measured by a small wrapper interpreter that starts the command
(see ``_MEASURE``), one wrapper per run, so the two runs are measured apart and the figure is not
inflated by this process's own memory. psutil is not installed, and is not needed.

Quick mode runs the small crowd (``--workers 60 --volunteers 5 --n-unlabelled 150 --bootstrap 50``).
"""

from __future__ import annotations

import os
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


def run(quick: bool = False) -> dict[str, Any]:
    """Run ``exeplan reproduce`` twice on a fresh workspace (the second run cached) and measure both.

    Returns
    -------
    dict
        ``wall_seconds``, ``peak_rss_mb``, ``cached_wall_seconds``, ``cached_peak_rss_mb``,
        ``cached_all_reused`` (the re-run's output says every stage was reused), the arguments, and
        ``targets``.
    """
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
