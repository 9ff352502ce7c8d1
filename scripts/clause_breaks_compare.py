"""Who should put back the clause breaks of unpunctuated text: the rules, the learned model, both, or nobody?

Plans the instructions with almost no punctuation (the texts :class:`ClauseBreaks` touches) of the volunteers'
dev split and of ``scripts/volunteers/scratch/*.jsonl`` four ways, with a workspace's trained models, and
prints the share of exact sub-goal sequences and of plans executable and reaching the goal (JSON lines).

    PYTHONPATH=$PWD python scripts/clause_breaks_compare.py --workspace /tmp/ws

The lab split is the evaluation set: it is not read here.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from exeplan.annotation.parsing import Parser
from exeplan.collection.volunteers import read_split
from exeplan.evaluation.evaluate import evaluate, parse_gold
from exeplan.pipeline.artifacts import Artifacts
from exeplan.planning.normaliser import (
    _MARKS,
    BREAK_MODES,
    ClauseBreaks,
    Normaliser,
    _tokenizer,
    planner_normaliser,
)
from exeplan.planning.planner import Planner
from exeplan.workspace import Workspace

SCRATCH = Path(__file__).resolve().parent / "volunteers" / "scratch"


def unpunctuated(text: str, rewrite: Normaliser, per_mark: int) -> bool:
    """Whether ClauseBreaks would touch ``text`` (the same test as its own)."""
    words = [t.text for t in _tokenizer()(rewrite.rewrite(text))]
    return sum(w in _MARKS for w in words) * per_mark < max(sum(w.isalpha() for w in words), 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workspace", type=Path, required=True, help="a workspace with trained planner models")
    args = ap.parse_args()
    rewrite, per_mark = Normaliser(spelling=None), ClauseBreaks.load().words_per_mark
    sets = {"dev": read_split("dev"),
            "scratch": [json.loads(line) for f in sorted(SCRATCH.glob("*.jsonl"))
                        for line in f.read_text(encoding="utf-8").splitlines() if line.strip()]}
    models = Artifacts(Workspace(args.workspace)).planner_models()  # read only: the parser gets no workspace
    for mode in ("none", *BREAK_MODES):
        planner = Planner.from_files(*models, parser=Parser(progress=False))
        if mode == "none":
            planner.normalise = planner_normaliser()  # the cached property, replaced: no breaks put back
            planner.normalise.breaks = None
        else:
            planner.clause_breaks = mode
        for name, records in sets.items():
            recs = [r for r in records if unpunctuated(r["text"], rewrite, per_mark)]
            golds = [parse_gold(r, f"{name}:{r['id']}") for r in recs]
            plans = {p.id: p for p in planner.plan_many([(r["id"], r["text"], r["world"]) for r in recs])}
            m = evaluate(golds, plans)
            print(json.dumps({"breaks": mode, "set": name, "n": m["n"],
                              "exact_subgoal_sequence": round(m["exact_subgoal_sequence"], 3),
                              "executable_and_goal": round(m["correct_executable_proportion"], 3)}), flush=True)


if __name__ == "__main__":
    main()
