"""Assemble the volunteers' corpus (exeplan/collection/volunteers/) from the blind writers' and readers' files.

Inputs under WORK (default /tmp/vol), as the helpers left them:

- ``wNN/assignments.jsonl`` (from ``assign.py``), ``wNN/texts.jsonl``, ``wNN/gold_writer.jsonl`` (the first reading);
- ``readers/rNN/gold_reader.jsonl`` (the second reading, by a reader who saw only text, world and domain);
- ``adjudication/*.jsonl``: the third reader's decision on every item the two readings disagree on
  (``{"item", "choice": "A"|"B"|"new", "gold"?: {...}, "note"}``; A is the first reading, B the second).

Writes ``lab.jsonl``, ``dev.jsonl``, ``writers.json``, ``annotations.jsonl``, ``agreement.json`` and the numbers of
``DATA_CARD.md``. Refuses to write when an item lacks a reading or a decision, or a settled gold breaks the
world rules.

    python scripts/volunteers/build.py [WORK]
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path
from typing import Any

from exeplan.collection.volunteers import HERE, gold_problems
from exeplan.collection.volunteers.agreement import agreement, canonical, differences
from exeplan.evaluation.evaluate import parse_gold

PERSONAS = Path(__file__).parent / "personas.json"


def _jsonl(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _by_item(paths: list[Path]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for p in paths:
        for row in _jsonl(p):
            out[row["item"]] = row
    return out


def build(work: Path) -> dict[str, Any]:
    personas = json.loads(PERSONAS.read_text(encoding="utf-8"))
    second = _by_item(sorted(work.glob("readers/*/gold_reader.jsonl")))
    third = _by_item(sorted(work.glob("adjudication/*.jsonl")))
    records: dict[str, list[dict[str, Any]]] = {"lab": [], "dev": []}
    annotations: list[dict[str, Any]] = []
    problems: list[str] = []
    writers = []
    for p in personas:
        w = p["writer"]
        assignments = _jsonl(work / w / "assignments.jsonl")
        texts = {r["item"]: r["text"] for r in _jsonl(work / w / "texts.jsonl")}
        first = {r["item"]: r["gold"] for r in _jsonl(work / w / "gold_writer.jsonl")}
        for a in assignments:
            item = a["item"]
            if item not in texts or item not in first or item not in second:
                problems.append(f"{item}: missing text, first or second reading")
                continue
            a_gold, b_gold = canonical(first[item]), canonical(second[item]["gold"])
            diff = differences(a_gold, b_gold)
            note = None
            if not diff:
                gold, settled = a_gold, "agreed"
            elif item in third:
                decision = third[item]
                gold = {"A": a_gold, "B": b_gold}.get(decision["choice"]) or canonical(decision["gold"])
                settled, note = f"third reader: {decision['choice']}", decision.get("note")
            else:
                problems.append(f"{item}: the readings differ in {diff} and there is no decision")
                continue
            record = {"id": item, "text": texts[item], "world": a["world"], "writer": w,
                      "prompt": a["prompt"], "gold": gold}
            parse_gold(record, item)
            problems += [f"{item}: {x}" for x in gold_problems(record)]
            records[p["split"]].append(record)
            annotations.append({"id": item, "writer": w, "split": p["split"], "first": a_gold, "second": b_gold,
                                "differ_in": diff, "settled": settled, "note": note})
        writers.append({"writer": w, "kind": p["kind"], "persona": p["persona"], "split": p["split"],
                        "n": len(assignments)})
    if problems:
        raise SystemExit("not written:\n" + "\n".join(problems))
    pairs = [(a["id"], a["first"], a["second"]) for a in annotations]
    figures = {"all": agreement(pairs)}
    for split in ("lab", "dev"):
        figures[split] = agreement([x for x, a in zip(pairs, annotations, strict=True) if a["split"] == split])
    figures["settled"] = dict(Counter(a["settled"].split(":")[0] for a in annotations))
    for split, rows in records.items():
        (HERE / f"{split}.jsonl").write_text("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in rows),
                                             encoding="utf-8")
    (HERE / "writers.json").write_text(json.dumps(writers, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    (HERE / "annotations.jsonl").write_text(
        "".join(json.dumps(a, ensure_ascii=False) + "\n" for a in annotations), encoding="utf-8")
    (HERE / "agreement.json").write_text(json.dumps(figures, indent=1) + "\n", encoding="utf-8")
    (HERE / "DATA_CARD.md").write_text(data_card(records, writers, figures, annotations), encoding="utf-8")
    return figures


def data_card(records: dict[str, list[dict[str, Any]]], writers: list[dict[str, Any]], figures: dict[str, Any],
              annotations: list[dict[str, Any]]) -> str:
    """``DATA_CARD.md`` with every number taken from the corpus itself."""
    n = {s: len(r) for s, r in records.items()}
    kinds = sorted({w["kind"] for w in writers})
    words = [len(r["text"].split()) for rows in records.values() for r in rows]
    steps = Counter(len(r["gold"]["subgoals"]) for rows in records.values() for r in rows)
    a = figures["all"]
    settled = figures["settled"]
    lines = [
        "# Data card: the volunteers' corpus (instructions written blind)", "",
        "## Motivation", "",
        "An evaluation set for exePlan that the project's own crowd generator did not write and the planner's rules "
        "were not written against. It replaces the generated lab set as the default lab set of `exeplan reproduce`; "
        "the generated lab set is reported beside it.", "",
        "## Who wrote the texts, and how (read this before citing a number)", "",
        f"**The writers are not people and not AMT workers.** Each of the {len(writers)} writers is an AI "
        "language-model agent (a helper of the development session) asked to write as one kind of person, "
        "given a persona of one sentence (`writers.json`). Each writer saw only its brief (`BRIEF.md`): the "
        "persona, the HIT prompt of each "
        "task (\"For instructing a robot to perform the task 'drill a hole at the center spot', please give your "
        "step-by-step instructions.\"), the domain (`DOMAIN.md`: DESIGN sections 2 and 3, the canonical names and "
        "the world rules) and the task's world (`scripts/volunteers/assign.py` drew 30 prompts and worlds per writer: "
        "every task x spot at least three times, dirty spots, existing holes and screws, missing cleaning tools). A "
        "writer saw nothing of the code, the crowd generator, its phrase banks, the planner's rules or any other "
        "writer's texts, and wrote all 30 texts before it read the annotation guide (`GUIDE.md`). Texts written so "
        "are more regular than a real crowd's and share whatever habits the underlying model has; they stand in for "
        "volunteers the project does not have, and should be replaced by human-written texts when there are some.", "",
        "| writer | kind | split | instructions |", "|---|---|---|---|",
        *[f"| {w['writer']} | {w['kind']} | {w['split']} | {w['n']} |" for w in writers], "",
        "Personas: see `writers.json`.", "",
        "## Composition", "",
        f"- {n['lab'] + n['dev']} instructions: `lab.jsonl` {n['lab']}, `dev.jsonl` {n['dev']}, split by writer "
        f"(no writer in both); {len(kinds)} kinds of writer, two writers of each kind, one in each split.",
        f"- {min(words)} to {max(words)} words (median {sorted(words)[len(words) // 2]}); instructed steps per "
        "instruction: " + ", ".join(f"{k}: {v}" for k, v in sorted(steps.items())) + ".",
        "- Each line: the input of `exeplan plan` (`id`, `text`, `world`) plus `writer`, `prompt` (`task`, "
        "`location`) and `gold` (the `exeplan evaluate` format: `task`, `subgoals` in execution order, the stated "
        "MES triples, `goal` as spot states).", "",
        "## Gold, read twice", "",
        "The first reading is the writer's own (what it meant, written after the texts). A second reader (another "
        "agent, one per two writers; brief in `READER_BRIEF.md`) saw only the text, the world, the domain and the "
        "guide, not the prompt or the writer, and wrote the gold again. Where the readings differ, a third reader "
        "saw both (unlabelled, as A and B) and chose one or wrote a new gold. `annotations.jsonl` holds both "
        "readings of every instruction, the fields they differ in and the decision with its reason.", "",
        f"Agreement of the first and second reading over all {a['n']} instructions (`agreement.json`):", "",
        "| | all | lab | dev |", "|---|---|---|---|",
        *[f"| {label} | {figures['all'][k]:.3f} | {figures['lab'][k]:.3f} | {figures['dev'][k]:.3f} |"
          for label, k in (("exact sub-goal sequence", "subgoal_sequence_exact"), ("same task", "task_exact"),
                           ("same MES triples", "mes_exact"), ("same goal", "goal_exact"),
                           ("the whole gold the same", "gold_exact"),
                           ("Krippendorff's alpha, task", "alpha_task"),
                           ("Krippendorff's alpha, formulas (instruction x formula)", "alpha_formulas"),
                           ("Krippendorff's alpha, MES (instruction x sub-goal x type)", "alpha_mes"))], "",
        "Alpha is nominal, computed with crowd-kit's `alpha_krippendorff`. Settled: "
        + ", ".join(f"{v} {k}" for k, v in sorted(settled.items())) + ". Disagreements, with the decision:", "",
        *[f"- `{x['id']}` ({', '.join(x['differ_in'])}): {x['settled']}" + (f"; {x['note']}" if x["note"] else "")
          for x in annotations if x["differ_in"]], "",
        "Every settled gold is consistent with the world rules (`exeplan.collection.volunteers.gold_problems`, "
        "checked by the tests): its steps run from the world, with the steps a planner infers, and reach its goal.", "",
        "## Uses and the honesty rules", "",
        "- `dev.jsonl`: for development; its errors may be read, and it may serve as labelled data.",
        "- `lab.jsonl`: the default lab set of `exeplan reproduce`. Read it only through aggregate numbers: no rule, "
        "threshold or parameter is chosen by looking at its instructions or its errors.", "",
        "## Licence", "",
        "Apache-2.0, as the project. The texts were made for this project; they contain no personal data.", "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(json.dumps(build(Path(sys.argv[1] if len(sys.argv) > 1 else "/tmp/vol")), indent=1))
