"""Planning development set: worker-disjoint held-out half of the *training* crowd, plus hand-written cases.

Never the lab set (that is the evaluation set). Usage::

    python scripts/planning_dev.py WORKSPACE [--out results.json]

WORKSPACE is one where ``exeplan reproduce`` (or crowd + ingest + train) has run. A supervised SVM-TC
detector is fitted on the gold-matched units of the workers whose id hashes to the training half; the
planner (with the workspace's MLN weights and knowledge base) then plans the other half's honest
instructions. Reported: the share of instructions whose instructed sub-goal sequence equals the gold
one, task accuracy, the executable share, and the hand-written cases of the four error classes.

It also reports a training-side Table 3: the four self-trained detectors of ``exeplan reproduce``
(``models/annotation/detector-*.json``) on the same held-out half, through the planner's
disambiguation with and without its keyword checks -- the orderings of the paper's Table 3 measured
away from the lab set -- and how often each makes a step of a spoken remark without a keyword put
between two steps (:data:`REMARKS`). (Self-training saw these instructions' clauses unlabelled in its pool; their
labels it never saw, apart from its 50 seed clauses, a few of which may fall in this half.)
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import pandas as pd

from exeplan.annotation.data import match_gold, read_gold_units, store_instructions
from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.parsing import Parser
from exeplan.annotation.stage import selftrained_detector_path
from exeplan.metrics import formula_detection
from exeplan.planning.knowledge import KnowledgeBase, knowledge_path
from exeplan.planning.mln import FormulaWeights
from exeplan.planning.planner import Planner, disambiguate, weights_path
from exeplan.vocabulary import formulas_of
from exeplan.workspace import Workspace

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741

#: Hand-written cases, in my own words (not the lab set's): (class, text, instructed sub-goals).
CASES: list[tuple[str, str, tuple[str, ...]]] = [
    # 1. negated or waived sub-goals
    ("negation", "Bore a hole at the center. You can skip the cleaning afterwards.", (D,)),
    ("negation", "Put a screw into the upper right spot; no drilling is required, the hole is there.", (I,)),
    ("negation", "Wipe the bottom right spot. Leave out the drilling for now.", (C,)),
    ("negation", "Drill a hole in the middle, but forget about sweeping the chips.", (D,)),
    ("negation", "Clean the upper right point. Drilling is not needed today.", (C,)),
    ("negation", "Install a screw at the center without cleaning the spot first.", (I,)),
    ("negation", "Make a hole at the bottom right. There is no cleaning this time.", (D,)),
    ("negation", "Don't bother with wiping, just drill a hole at the center.", (D,)),
    ("negation", "Omit the dusting step and drill a hole at the upper right.", (D,)),
    ("negation", "Sweep the center spot. No need for drilling.", (C,)),
    ("negation", "Drill a hole at the center, then don't forget to clean it.", (D, C)),
    # 2. temporal cues
    ("order", "Ahead of drilling at the center, wipe the spot with a rag.", (C, D)),
    ("order", "Fasten a screw at the upper right, but only after you've drilled a hole there.", (D, I)),
    ("order", "Only after you have drilled a hole at the center, insert a screw.", (D, I)),
    ("order", "Clean the spot at the very end. Drill a hole at the bottom right and install a screw.", (D, I, C)),
    ("order", "Last thing, brush off the dust. To start off, drill a hole at the center.", (D, C)),
    ("order", "To wrap up, wipe the area. The first thing is to bore a hole at the upper right.", (D, C)),
    ("order", "Install a screw at the center prior to cleaning the spot.", (I, C)),
    ("order", "Right after drilling a hole at the center, clean away the chips.", (D, C)),
    ("order", "Once you have cleaned the bottom right spot, drill a hole there.", (C, D)),
    # 3. partial action sequences (checked on the steps' act, see below)
    ("act", "Install a screw at the center.", (I,)),
    ("act", "Place the driller at the upper right and drill.", (D,)),
    ("act", "Take a screw and install it in the hole at the bottom right.", (I,)),
    # 4. duplicates and distractors
    ("distractor", "Fix a screw into the hole at the center. Hmm, where have the screws gone?", (I,)),
    ("distractor", "Wipe the upper right spot. Is the brush still clean?", (C,)),
    ("distractor", "Drill a hole at the center. I will install a new brush on your arm tomorrow.", (D,)),
    ("distractor", "Clean the bottom right spot. Yesterday the old robot drilled too deep.", (C,)),
    ("distractor", "Could you drill a hole at the center?", (D,)),
    ("distractor", "Drill a hole at the center. Did you see where the driller went?", (D,)),
]


#: More of my own sentences, varied verbs and framings, to check that the rules keep real steps.
OOD: list[tuple[str, tuple[str, ...]]] = [
 ("Bore a hole in the middle of the board.", (D,)),
 ("Perforate the plate at the upper right and then wipe away the shavings.", (D, C)),
 ("We will drill a hole at the center now.", (D,)),
 ("Without delay, drill a hole at the bottom right.", (D,)),
 ("Leave no dust behind at the center spot.", (C,)),
 ("Are you able to bore a hole at the upper right?", (D,)),
 ("The first step is to drill a hole at the center, the second is to tighten a screw in it.", (D, I)),
 ("Your job is to clean the upper right spot.", (C,)),
 ("Never mind the dust on the floor, clean the spot at the center.", (C,)),
 ("Drop a screw into the hole at the center and tighten it.", (I,)),
 ("Ignore the clutter and wipe the bottom right spot.", (C,)),
 ("Make a hole at the center. Then bolt a screw into it.", (D, I)),
 ("Pop a screw into the existing hole at the upper right.", (I,)),
 ("Drill a hole, but do it slowly, at the bottom right.", (D,)),
 ("Robot, drill into the board at the center, and when that is done, clean up the chips.", (D, C)),
 ("Start with a hole at the center, then clean the spot.", (D, C)),
 ("The board needs a hole at the upper right; please bore one.", (D,)),
 ("There is dust at the center, wipe it off.", (C,)),
 ("A screw must be fastened at the center after a hole is drilled.", (D, I)),
 ("Could you tighten a screw at the bottom right once the hole is bored?", (D, I)),
 ("We need a hole at the upper right, so drill one please.", (D,)),
 ("I want a clean spot at the center.", (C,)),
 ("Clean the center spot and do not forget the corners.", (C,)),
 ("Drill the hole, then there is no more work.", (D,)),
 ("Is it possible to drill a hole at the center?", (D,)),
 ("First drill a hole at the center. After that, I will check it. Then insert a screw.", (D, I)),
]


#: Spoken remarks without a sub-goal keyword, as people say them to a robot between two steps. Each is put
#: between the two steps of each of :data:`REMARK_FRAMES`; a detector (through the planner's checks) that
#: makes a step of it has a false detection (the context features' pull on a clause with no keyword).
REMARKS: tuple[str, ...] = (
    "Move your arm back a little.", "Now wait a second.", "Okay, next.", "Go back to the start position.",
    "Lift it up.", "Look at the board.", "Careful there.", "Put everything back.", "Return to your home position.",
    "Let me think.", "Hmm, let's see.", "Good job.", "Perfect.", "You're doing great.", "Move to the left a bit.",
    "Rotate your wrist.", "Lower the arm.", "Raise the gripper.", "Step back.", "Turn around.", "Stop there.",
    "That looks fine.", "Wait until it stops spinning.", "Make sure nothing is in the way.", "Check that it worked.",
    "Now move over to the same spot.", "Bring the arm up.", "Put it down on the table.", "Release it.",
    "Let go of it.", "Hold it steady.", "Open your gripper.", "Close your gripper.", "Pull it out.",
    "Take your time.", "Watch out for the edge.", "Don't touch anything else.", "Be careful with the board.",
    "Right, moving on.", "Nice, that's done.", "Alright, now the next part.", "Then back off.",
    "Pick it up again.", "Set it aside.", "Put the tool back in the rack.", "Switch it off.", "Turn it on.",
    "Head to the next spot.", "Go to the upper right spot.", "Go over there.",
)
REMARK_FRAMES: tuple[tuple[str, str], ...] = (
    ("Drill a hole at the center.", "Then clean the spot."),
    ("Wipe the upper right spot.", "After that, drill a hole there."),
    ("Drill a hole at the bottom right.", "Then install a screw in it."),
)


def _remarks_made_steps(ws: Workspace, parser: Parser) -> dict[str, str]:
    """For each self-trained detector: of the remark instructions, how many have another sub-goal
    sequence than the same two steps without the remark."""
    texts = [f"{a} {r} {b}" for a, b in REMARK_FRAMES for r in REMARKS]
    bare = [f"{a} {b}" for a, b in REMARK_FRAMES for _ in REMARKS]
    with_remark = parser.parse_instructions(texts, ids=[str(i) for i in range(len(texts))])
    without = parser.parse_instructions(bare, ids=[str(i) for i in range(len(bare))])
    out = {}
    for clf in ("svm", "nb"):
        for feats in ("tc", "nontc"):
            path = selftrained_detector_path(ws, clf, feats)
            if path.exists():
                det = SubgoalDetector.load(path)
                got = [sk.subgoals for sk in disambiguate(det, with_remark, parser)]
                want = [sk.subgoals for sk in disambiguate(det, without, parser)]
                out[f"{clf}-{feats}"] = f"{sum(g != w for g, w in zip(got, want, strict=True))}/{len(texts)}"
    return out


def _half(worker: str) -> int:
    return int(hashlib.sha1(worker.encode()).hexdigest(), 16) % 2


def _table3_dev(ws: Workspace, dev: list, gold: list[list[str]], parser: Parser) -> dict[str, object]:
    """Average precision / recall of each self-trained detector on ``dev``, with and without the checks."""
    out: dict[str, object] = {}
    for clf in ("svm", "nb"):
        for feats in ("tc", "nontc"):
            path = selftrained_detector_path(ws, clf, feats)
            if not path.exists():
                continue
            det = SubgoalDetector.load(path)
            for check in (True, False):
                sks = disambiguate(det, dev, parser, keyword_check=check)
                avg = formula_detection([formulas_of(g) for g in gold], [sk.formulas for sk in sks])["Average"]
                key = f"{clf}-{feats}" + ("" if check else " (no checks)")
                out[key] = {k: round(v, 4) for k, v in avg.items()} | {
                    "mean": round((avg["precision"] + avg["recall"]) / 2, 4)}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("workspace")
    ap.add_argument("--out")
    args = ap.parse_args(argv)
    ws = Workspace(Path(args.workspace))
    parser = Parser(ws, progress=False)
    gold = pd.read_parquet(ws.crowd / "gold_instructions.parquet")
    gold = gold[~gold["is_spam"]]
    half = {str(a): _half(str(w)) for a, w in zip(gold["assignment_id"], gold["worker_id"], strict=True)}
    parsed = store_instructions(ws, parser)
    labels = match_gold(parsed, read_gold_units(ws))
    train_units = [u for p in parsed if half.get(p.instruction_id) == 0 for u in p.units if u.key in labels]
    detector = SubgoalDetector().fit(train_units, [labels[u.key] for u in train_units])
    weights = FormulaWeights.from_json(json.loads(weights_path(ws).read_text(encoding="utf-8")))
    planner = Planner(detector=detector, weights=weights, knowledge=KnowledgeBase.load(knowledge_path(ws)),
                      parser=parser)

    dev = [p for p in parsed if half.get(p.instruction_id) == 1]
    by_id = gold.set_index("assignment_id")
    plans = planner.plan_many([(p.instruction_id, p.text, json.loads(by_id.loc[p.instruction_id, "world_json"]))
                               for p in dev])
    seq = task = exe = 0
    wrong: list[dict[str, object]] = []
    not_executable: list[dict[str, object]] = []
    for p, plan in zip(dev, plans, strict=True):
        g = by_id.loc[p.instruction_id]
        ok_seq = tuple(plan.subgoals) == tuple(g["subgoals"])
        seq += ok_seq
        task += plan.task == g["task"]
        exe += plan.executable
        if not plan.executable:
            not_executable.append({"id": p.instruction_id, "text": p.text, "notice": plan.notice})
        if not ok_seq:
            wrong.append({"id": p.instruction_id, "text": p.text, "gold": list(g["subgoals"]),
                          "got": list(plan.subgoals)})
    n = len(dev)
    case_plans = planner.plan_many([(str(i), t, None) for i, (_, t, _) in enumerate(CASES)])
    per_class: dict[str, list[int]] = {}
    failed = []
    for (cls, text, want), plan in zip(CASES, case_plans, strict=True):
        ok = tuple(plan.subgoals) == want
        if cls == "act":
            from exeplan.vocabulary import ACTIONS_FOR
            ok = ok and all(s.mes.act == ACTIONS_FOR[s.subgoal] for s in plan.steps) and plan.executable
        per_class.setdefault(cls, [0, 0])
        per_class[cls][0] += ok
        per_class[cls][1] += 1
        if not ok:
            failed.append({"class": cls, "text": text, "want": list(want), "got": list(plan.subgoals),
                           "acts": [list(s.mes.act) for s in plan.steps]})
    ood_plans = planner.plan_many([(f"ood{i}", t, None) for i, (t, _) in enumerate(OOD)])
    ood_wrong = [{"text": t, "want": list(w), "got": list(p.subgoals)}
                 for (t, w), p in zip(OOD, ood_plans, strict=True) if tuple(p.subgoals) != w]
    table3 = _table3_dev(ws, dev, [list(by_id.loc[p.instruction_id, "subgoals"]) for p in dev], parser)
    result = {"dev_instructions": n, "own_sentences": f"{len(OOD) - len(ood_wrong)}/{len(OOD)}",
              "sequence_accuracy": round(seq / n, 4), "task_accuracy": round(task / n, 4),
              "executable": round(exe / n, 4), "cases": {k: f"{a}/{b}" for k, (a, b) in per_class.items()},
              "table3_dev": table3, "remarks_made_steps": _remarks_made_steps(ws, parser), "failed_cases": failed,
              "own_sentences_wrong": ood_wrong, "wrong_sequences": wrong,
              "not_executable": not_executable}
    print(json.dumps({k: v for k, v in result.items() if k not in ("wrong_sequences", "not_executable")}, indent=1))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
