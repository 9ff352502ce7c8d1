"""Benchmark of the planner's import: ``import exeplan.planning.planner`` against ``import sklearn``.

Each round starts fresh interpreters (the imports are cached per process) and reads the cumulative
time of the top module from ``python -X importtime``; rounds alternate the planner's import and the
baseline, scikit-learn's own import (what the planner's import cost before issue 19: it loaded the
detector's module, and with it scikit-learn, SciPy and pandas), and the best round of each is kept (the
machine is shared). Each round also lists which heavy libraries the planner's import loaded.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

from benchmarks._data import progress, target

ROOT = Path(__file__).resolve().parents[1]
#: Libraries a plan needs but the planner's import must not load.
HEAVY = ("sklearn", "scipy", "pandas", "pyarrow", "spacy")


def _import_ms(module: str) -> tuple[float, list[str]]:
    """The cumulative import time of ``module`` (ms) in a fresh interpreter, and the heavy modules loaded."""
    code = f"import sys, {module}; print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", code], capture_output=True, text=True,
                          env=env, check=True, timeout=300)
    pattern = re.compile(rf"^import time:\s+\d+ \|\s+(\d+) \| {re.escape(module)}$", re.M)
    match = pattern.search(done.stderr)
    if match is None:
        raise RuntimeError(f"no importtime line for {module}")
    return int(match.group(1)) / 1000, [m for m in done.stdout.strip().split(",") if m]


def run(quick: bool = False) -> dict[str, Any]:
    """Best of 3 (quick) or 7 alternating rounds.

    Returns
    -------
    dict
        ``planner_import_ms``, ``sklearn_import_ms`` (best rounds), ``ratio`` (planner / scikit-learn),
        ``heavy_loaded`` (the heavy libraries the planner's import loaded, in any round) and ``targets``.
    """
    rounds = 3 if quick else 7
    ours, base, heavy = [], [], set()
    for k in range(rounds):
        ms, loaded = _import_ms("exeplan.planning.planner")
        ours.append(ms)
        heavy.update(loaded)
        base.append(_import_ms("sklearn")[0])
        progress(f"import round {k + 1}/{rounds}: planner {ms:.0f} ms, scikit-learn {base[-1]:.0f} ms")
    ratio = min(ours) / min(base)
    return {"rounds": rounds, "planner_import_ms": min(ours), "sklearn_import_ms": min(base), "ratio": ratio,
            "heavy_loaded": sorted(heavy),
            "targets": {"no heavy library": target("the planner's import loads none of " + ", ".join(HEAVY),
                                                   len(heavy), not heavy),
                        "import ratio": target("planner import / scikit-learn import <= 0.5", ratio, ratio <= 0.5)}}
