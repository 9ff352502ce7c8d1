"""Every set written blind, planned and scored at once: the numbers each session's note gives.

    python scripts/blind_sets.py --workspace DIR [--sets dev,lab,generated,scratch] [--errors PREFIX]

Plans, with the workspace's models (after ``exeplan reproduce``), the volunteers' dev set, the volunteers' lab set,
the generated lab set (``DIR/crowd/lab.jsonl``) and the scratch sets (``scripts/volunteers/scratch/scratch*.jsonl``,
or ``scratchN`` for one), and prints per set: exact sub-goal sequence, executable and reaching the goal, formula
detection, plan identification and MES mapping (precision / recall), executable share; then the scratch sets'
total. The **lab** set is read only as aggregates: with it, per kind of writer and per formula (true and false
positives, false negatives: counts, no texts), and ``--errors`` never writes its instructions. ``--errors PREFIX``
writes, for every other set, ``PREFIX_<set>.jsonl``: one line per instruction whose sub-goals, goal or MES differ
from the gold, for reading (dev and scratch sets only are where errors are read).
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from exeplan.collection.volunteers import read_split, writer_kinds
from exeplan.evaluation.evaluate import Gold, disagreements, evaluate, evaluate_by, parse_gold, read_gold, summary_line
from exeplan.planning.planner import Planner
from exeplan.vocabulary import FORMULAS, formulas_of
from exeplan.workspace import Workspace

SCRATCH = Path(__file__).resolve().parent / "volunteers" / "scratch"


def _scratch_sets() -> list[str]:
    """The scratch sets in their order (``scratch.jsonl`` is the first)."""
    def number(p: Path) -> int:
        m = re.fullmatch(r"scratch(\d*)", p.stem)
        return int(m.group(1) or 1) if m else 0

    return [p.stem if p.stem != "scratch" else "scratch1" for p in sorted(SCRATCH.glob("scratch*.jsonl"), key=number)]


def _golds(name: str, ws: Workspace) -> list[Gold]:
    if name in ("dev", "lab"):
        return [parse_gold(r, f"{name}:{r['id']}") for r in read_split(name)]
    if name == "generated":
        return read_gold(ws.crowd / "lab.jsonl")
    path = SCRATCH / ("scratch.jsonl" if name == "scratch1" else f"{name}.jsonl")
    lines = path.read_text(encoding="utf-8").splitlines()
    return [parse_gold(json.loads(line), f"{path.name}:{k}") for k, line in enumerate(lines, 1) if line.strip()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workspace", default="workspace")
    ap.add_argument("--sets", default="dev,lab,generated,scratch",
                    help="comma-separated: dev, lab, generated, scratch (all scratch sets) or scratchN")
    ap.add_argument("--errors", help="write PREFIX_<set>.jsonl of each set's errors (never the lab set's)")
    args = ap.parse_args()
    ws = Workspace(Path(args.workspace))
    planner = Planner.load(ws)
    names = [n for s in args.sets.split(",") for n in (_scratch_sets() if s == "scratch" else [s])]
    total = [0, 0.0, 0.0]
    for name in names:
        golds = _golds(name, ws)
        plans = {p.id: p for p in planner.plan_many([(g.id, g.text, g.world) for g in golds])}
        r = evaluate(golds, plans)
        print(summary_line(name, r), flush=True)
        if name.startswith("scratch"):
            total[0] += r["n"]
            total[1] += r["n"] * r["exact_subgoal_sequence"]
            total[2] += r["n"] * r["correct_executable_proportion"]
        if name == "lab":  # aggregates only
            for kind, rk in evaluate_by(golds, plans, "writer", writer_kinds()).items():
                print("  " + summary_line(kind[:22], rk))
            for f in FORMULAS:
                gold_has = [f in formulas_of(g.subgoals) for g in golds]
                got_has = [f in formulas_of(plans[g.id].subgoals) for g in golds]
                tp = sum(a and b for a, b in zip(gold_has, got_has, strict=True))
                fp = sum(b and not a for a, b in zip(gold_has, got_has, strict=True))
                fn = sum(a and not b for a, b in zip(gold_has, got_has, strict=True))
                print(f"  {f:<14} true positives {tp:>3}  false positives {fp:>2}  false negatives {fn:>2}")
        elif args.errors:
            Path(f"{args.errors}_{name}.jsonl").write_text(
                "".join(json.dumps(e) + "\n" for e in disagreements(golds, plans)), encoding="utf-8")
    if total[0]:
        print(f"scratch sets, all: n {total[0]}  exact {total[1] / total[0]:.3f}  reach {total[2] / total[0]:.3f}")


if __name__ == "__main__":
    main()
