"""Plans of a fixed instruction set, to check that a refactoring leaves every plan byte-identical.

Usage::

    PYTHONPATH=/path/to/checkout python scripts/plans_identical.py plan WORKSPACE OUT.jsonl
    python scripts/plans_identical.py compare A.jsonl B.jsonl

``plan`` plans, with the models of ``WORKSPACE`` (copied first to a temporary directory, since the parser
writes its cache into the workspace it is given), every instruction of the volunteers' dev split, of every
``scripts/volunteers/scratch/scratch*.jsonl`` and of a generator sample (``generate_lab`` with 20 per
volunteer, seeds 900-904), and writes one line per plan: ``{"key", "plan"}`` (the plan's JSON). Run it once
with each checkout on ``PYTHONPATH``. ``compare`` prints how many plans differ (and the first few) and exits
1 when any does. Never the volunteers' lab set (the evaluation set).
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent


def instructions() -> list[tuple[str, str, Any]]:
    """``(key, text, world)`` of every instruction of the check set, in a fixed order."""
    import numpy as np

    from exeplan.collection.crowd.lab import generate_lab
    from exeplan.collection.volunteers import read_split

    out = [(f"dev/{r['id']}", r["text"], r["world"]) for r in read_split("dev")]
    for path in sorted((HERE / "volunteers" / "scratch").glob("scratch*.jsonl")):
        for k, line in enumerate(path.read_text(encoding="utf-8").splitlines()):
            if line.strip():
                r = json.loads(line)
                out.append((f"{path.stem}/{k}:{r.get('id', '')}", r["text"], r["world"]))
    for seed in range(900, 905):
        for r in generate_lab(np.random.default_rng(seed), 20):
            out.append((f"gen{seed}/{r['id']}", r["text"], r["world"]))
    return out


def plan(workspace: Path, out: Path) -> None:
    from exeplan.planning.planner import Planner
    from exeplan.workspace import Workspace

    with tempfile.TemporaryDirectory(prefix="plans-identical-") as tmp:
        ws = Path(tmp) / "ws"
        shutil.copytree(workspace, ws, ignore=shutil.ignore_patterns("mlartifacts", "mlflow.db", "reports"))
        planner = Planner.load(Workspace(ws))
        lines = []
        for key, text, world in instructions():
            p = planner.plan(text, world, id=key.split("/", 1)[1])
            lines.append(json.dumps({"key": key, "plan": p.to_json()}, sort_keys=True))
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"{len(lines)} plans -> {out}")


def compare(a: Path, b: Path) -> int:
    ra = [json.loads(s) for s in a.read_text(encoding="utf-8").splitlines()]
    rb = [json.loads(s) for s in b.read_text(encoding="utf-8").splitlines()]
    if [r["key"] for r in ra] != [r["key"] for r in rb]:
        print("the two files plan different instructions")
        return 1
    differ = [(x["key"], x["plan"], y["plan"]) for x, y in zip(ra, rb, strict=True) if x != y]
    print(f"{len(ra)} plans, {len(differ)} differ")
    for key, pa, pb in differ[:10]:
        print(f"  {key}: {pa['subgoals']} / {pb['subgoals']}")
    return 1 if differ else 0


def main(argv: list[str]) -> int:
    if len(argv) == 3 and argv[0] == "plan":
        plan(Path(argv[1]), Path(argv[2]))
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        return compare(Path(argv[1]), Path(argv[2]))
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
