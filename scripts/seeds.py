"""The headline numbers of ``exeplan reproduce`` over several seeds: mean, minimum and maximum.

With 60 lab instructions a single seed swings by up to 0.1, so a claim about the method is a claim
about its spread over seeds. Each seed is a full ``exeplan reproduce`` (about 3.5 minutes on this
2-core machine) in ``ROOT/seed-N`` (kept, so that a re-run reuses every cached stage). Usage::

    python scripts/seeds.py [--seeds 1 2 3 4 5] [--root DIR] [--out seeds.json]

Prints one JSON object (per seed and the summary) and a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

#: (label, path into tables.json) of the headline numbers.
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
#: The same from ``reports/intervals.json`` (numbers beyond the paper).
BEYOND: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Table 4 bound with gold sub-goals, precision", ("gold_formulas", "precision")),
    ("Table 4 bound with gold sub-goals, recall", ("gold_formulas", "recall")),
    ("exePlan validated in MuJoCo", ("exeplan", "validated_proportion")),
)


def _get(tree: Any, path: tuple[str, ...]) -> float:
    for key in path:
        tree = tree[key]
    return float(tree)


def run_seed(root: Path, seed: int) -> dict[str, float]:
    """Run (or reuse) ``exeplan reproduce`` for one seed; its headline numbers."""
    ws = root / f"seed-{seed}"
    log = root / f"seed-{seed}.log"
    with log.open("w") as out:
        rc = subprocess.call([sys.executable, "-m", "exeplan.cli", "reproduce", "--workspace", str(ws),
                              "--seed", str(seed)], stdout=out, stderr=subprocess.STDOUT)
    if rc != 0:
        raise SystemExit(f"seed {seed}: exeplan reproduce failed (exit {rc}); see {log}")
    tables = json.loads((ws / "reports" / "tables.json").read_text(encoding="utf-8"))
    beyond = json.loads((ws / "reports" / "intervals.json").read_text(encoding="utf-8"))["beyond"]
    return {**{label: _get(tables, path) for label, path in HEADLINES},
            **{label: _get(beyond, path) for label, path in BEYOND}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--root", type=Path, default=None, help="where the workspaces go (default: a temp dir)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    root = args.root or Path(tempfile.mkdtemp(prefix="exeplan-seeds-"))
    root.mkdir(parents=True, exist_ok=True)
    per_seed: dict[int, dict[str, float]] = {}
    for seed in args.seeds:
        print(f"seed {seed} ...", file=sys.stderr, flush=True)
        per_seed[seed] = run_seed(root, seed)
    summary = {label: {"mean": float(np.mean([r[label] for r in per_seed.values()])),
                       "min": min(r[label] for r in per_seed.values()),
                       "max": max(r[label] for r in per_seed.values())} for label, _ in (*HEADLINES, *BEYOND)}
    result = {"seeds": args.seeds, "per_seed": per_seed, "summary": summary}
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
    print(json.dumps(result))
    print(f"\n| number ({len(args.seeds)} seeds: {' '.join(map(str, args.seeds))}) | mean | min | max |")
    print("|---|---|---|---|")
    for label, s in summary.items():
        print(f"| {label} | {s['mean']:.2f} | {s['min']:.2f} | {s['max']:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
