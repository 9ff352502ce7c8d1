"""The development loop on text written blind: plan the volunteers' dev set and read its errors.

    python scripts/volunteers_dev.py [--workspace DIR] [--errors errors.jsonl] [--baseline]

Plans ``exeplan/collection/volunteers/dev.jsonl`` with the workspace's models (after ``exeplan reproduce``),
prints the headline numbers overall and per kind of writer, and with ``--errors`` writes one line per
instruction whose sub-goal sequence, goal or MES differ from the gold, for reading. ``--baseline`` adds the
practitioner's baseline (tfidf-svm). This script reads the **dev** set only: the lab set is read through the
aggregate numbers of ``exeplan reproduce`` alone.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from exeplan.collection.volunteers import read_split, writer_kinds
from exeplan.evaluation.evaluate import disagreements, evaluate, evaluate_by, parse_gold, summary_line
from exeplan.evaluation.reproduce import BASELINE, practitioners_baseline
from exeplan.planning.planner import Planner
from exeplan.workspace import Workspace


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workspace", default="workspace")
    ap.add_argument("--errors", type=Path)
    ap.add_argument("--baseline", action="store_true")
    args = ap.parse_args()
    ws = Workspace(Path(args.workspace))
    golds = [parse_gold(r, f"dev:{r['id']}") for r in read_split("dev")]
    planner = Planner.load(ws)
    plans = {p.id: p for p in planner.plan_many([(g.id, g.text, g.world) for g in golds])}
    print(summary_line("exePlan, all", evaluate(golds, plans), 34))
    for kind, r in evaluate_by(golds, plans, "writer", writer_kinds()).items():
        print(summary_line(f"  {kind}", r, 34))
    if args.baseline:
        rows = practitioners_baseline(ws).labelled_clauses([g.text for g in golds])
        base = {g.id: planner.plan_clauses(row, g.text, g.world, g.id, method=BASELINE)
                for g, row in zip(golds, rows, strict=True)}
        print(summary_line(f"{BASELINE}, all", evaluate(golds, base), 34))
    if args.errors:
        out = disagreements(golds, plans)
        args.errors.write_text("".join(json.dumps(o, ensure_ascii=False) + "\n" for o in out), encoding="utf-8")
        print(f"{len(out)} dev instructions with an error: {args.errors}")


if __name__ == "__main__":
    main()
