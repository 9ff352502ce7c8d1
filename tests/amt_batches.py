"""Test helpers: write AMT batch-results CSVs, and a small synthetic crowd with known spammers.

The synthetic crowd is the collection tests' own fixture for quality control, independent of the
simulated crowd (``exeplan.collection.crowd``), so that the checks are not only tuned to one generator.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np

from exeplan.collection.amt_format import (
    HEADER_START,
    format_amt_time,
    format_approval_rate,
    format_reward,
)

PLAN_INPUTS = ("task", "spot", "task_phrase")
TASK_PHRASES = {"drill": "drill a hole", "clean": "clean the spot", "install": "install a screw"}


def amt_row(assignment_id: str, worker_id: str, *, hit_id: str = "3HIT0000000001", status: str = "Submitted",
            seconds: int = 120, approved: int = 95, total: int = 100, reward: float = 0.10,
            title: str = "Give a robot step-by-step instructions for a simple task",
            when: datetime | None = None) -> dict[str, str]:
    """The fixed AMT columns of one assignment, with AMT's value formats."""
    submit = when or datetime(2020, 7, 2, 10, 27, 28, tzinfo=UTC)
    row = dict.fromkeys(HEADER_START, "")
    row.update({
        "HITId": hit_id, "HITTypeId": "3TYPE000000001", "Title": title,
        "Description": "Write, in your own words, how a robot arm should drill, clean or install a screw.",
        "Keywords": "robot, instructions", "Reward": format_reward(reward),
        "CreationTime": format_amt_time(submit - timedelta(hours=1)), "MaxAssignments": "9",
        "AssignmentDurationInSeconds": "1800", "AutoApprovalDelayInSeconds": "259200",
        "AssignmentId": assignment_id, "WorkerId": worker_id, "AssignmentStatus": status,
        "AcceptTime": format_amt_time(submit - timedelta(seconds=seconds)), "SubmitTime": format_amt_time(submit),
        "WorkTimeInSeconds": str(seconds), "LifetimeApprovalRate": format_approval_rate(approved, total),
    })
    return row


def write_batch(path: Path, rows: Sequence[Mapping[str, str]], *, inputs: Sequence[str] = PLAN_INPUTS,
                answers: Sequence[str] = ("instructions",), shape: str = "flat", bom: bool = False,
                review_columns: bool = True, short_rows: bool = True) -> Path:
    """Write a batch-results CSV the way AMT does (every field quoted, CRLF).

    Each row holds the fixed columns plus ``Input.<name>`` and ``Answer.<name>`` keys (plain names for
    answers are accepted too). ``shape="task_answers"`` writes the answers as one JSON array column.
    With ``short_rows``, rows leave out the empty trailing Approve/Reject fields, as AMT does.
    """
    cols = [*HEADER_START, *(f"Input.{i}" for i in inputs)]
    cols += ["Answer.taskAnswers"] if shape == "task_answers" else [f"Answer.{a}" for a in answers]
    if review_columns:
        cols += ["Approve", "Reject"]
    buf = io.StringIO()
    writer = csv.writer(buf, quoting=csv.QUOTE_ALL, lineterminator="\r\n")
    writer.writerow(cols)
    for r in rows:
        def answer(a: str, r: Mapping[str, str] = r) -> str:
            return r.get(f"Answer.{a}", r.get(a, ""))
        values = dict(r)
        if shape == "task_answers":
            values["Answer.taskAnswers"] = json.dumps([{a: answer(a) for a in answers}])
        else:
            values.update({f"Answer.{a}": answer(a) for a in answers})
        fields = [values.get(c, "") for c in cols]
        if short_rows and review_columns and not values.get("Approve") and not values.get("Reject"):
            fields = fields[:-2]
        writer.writerow(fields)
    data = buf.getvalue().encode("utf-8")
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
    return path


def plan_row(i: int, worker: str, text: str, task: str = "drill", spot: str = "center",
             **kw: object) -> dict[str, str]:
    """A plan-level assignment with its inputs and answer."""
    row = amt_row(f"3ASG{i:010d}", worker, hit_id=f"3HIT{task}{spot}", **kw)  # type: ignore[arg-type]
    row.update({"Input.task": task, "Input.spot": spot, "Input.task_phrase": TASK_PHRASES[task],
                "Answer.instructions": text})
    return row


# --- a synthetic crowd with known spammers -------------------------------------------------------------

_VERBS = {"drill": ["drill a hole", "make a hole", "bore a hole", "drill into the board"],
          "clean": ["clean the spot", "wipe the area", "sweep away the dust", "brush off the chips"],
          "install": ["install a screw", "fasten the screw", "screw in a screw", "put in the screw"]}
_SPOTS = {"center": ["at the center", "in the middle", "at the centre point"],
          "upper-right": ["at the upper right corner", "at the top right", "in the upper-right spot"],
          "bottom-right": ["at the bottom right", "in the lower right corner", "at the bottom-right spot"]}
_TOOLS = {"drill": ["with the driller", "using the drilling machine", "with a power drill"],
          "clean": ["with the brush", "using a cloth", "with the air hose", "with a rag"],
          "install": ["with the screwdriver", "using a screw driver"]}
_PLANS = {"drill": [["drill"], ["clean", "drill"], ["drill", "clean"]],
          "clean": [["clean"], ["drill", "clean"]],
          "install": [["install"], ["drill", "install"], ["drill", "clean", "install"]]}
_OPEN = ["", "Hello robot. ", "Please listen. ", "Ok, ", ""]
_ORDER = ["First", "Then", "After that", "Finally", "Next"]
_REQ = ["", " slowly", " carefully", " firmly", " precisely", ""]
_CLOSE = ["", " Thank you!", " Be careful.", " That is all."]
_LAZY = ["do the task", "just do it", "robot do task", "I dont know", "no idea", "very good task", "great hit"]
_GIB = ["asdf", "qwer", "zxcv", "hjkl", "sdfg", "lorem", "ipsum", "xyz", "bbb", "hmm"]


def honest_text(rng: np.random.Generator, task: str, spot: str) -> str:
    plan = _PLANS[task][int(rng.integers(len(_PLANS[task])))]
    parts = [_OPEN[int(rng.integers(len(_OPEN)))]]
    for k, step in enumerate(plan):
        order = _ORDER[min(k, len(_ORDER) - 1)] if len(plan) > 1 and rng.random() < 0.7 else ""
        verb = _VERBS[step][int(rng.integers(len(_VERBS[step])))]
        sentence = f"{order} {verb}" if order else verb.capitalize()
        if rng.random() < 0.7:
            sentence += " " + _SPOTS[spot][int(rng.integers(3))] if k == 0 else " there"
        if rng.random() < 0.5:
            tools = _TOOLS[step]
            sentence += " " + tools[int(rng.integers(len(tools)))]
        sentence += _REQ[int(rng.integers(len(_REQ)))] + "."
        parts.append(sentence + " ")
    parts.append(_CLOSE[int(rng.integers(len(_CLOSE)))])
    return "".join(parts).strip()


def spam_text(rng: np.random.Generator, kind: str, task: str, spot: str) -> str:
    if kind == "copy":
        return (f"For instructing a robot to perform the task '{TASK_PHRASES[task]} at the {spot} spot', please "
                "give your step-by-step instructions")
    if kind == "gibberish":
        return " ".join(_GIB[int(rng.integers(len(_GIB)))] for _ in range(int(rng.integers(2, 7))))
    return _LAZY[int(rng.integers(len(_LAZY)))]


def synthetic_crowd(rng: np.random.Generator, n_workers: int = 120, spam_share: float = 0.1,
                    per_worker: tuple[int, int] = (2, 6)) -> tuple[list[dict[str, str]], dict[str, bool]]:
    """Plan-level assignments of a crowd and the gold ``{worker_id: is_spammer}``.

    Spammers answer with one bad kind (copy, gibberish, lazy), quickly, with poor approval rates; a
    few honest workers are fast or have a modest approval rate too, so that no single signal suffices.
    """
    rows: list[dict[str, str]] = []
    gold: dict[str, bool] = {}
    n_spam = round(spam_share * n_workers)
    spam_ids = set(rng.permutation(n_workers)[:n_spam].tolist())
    i = 0
    tasks, spots = list(_VERBS), list(_SPOTS)
    for w in range(n_workers):
        worker = f"A{w:05d}SYNTH{int(rng.integers(1e6)):06d}"
        spammer = w in spam_ids
        gold[worker] = spammer
        kind = ["copy", "gibberish", "lazy"][int(rng.integers(3))]
        median = float(rng.uniform(6, 28)) if spammer else float(np.exp(rng.normal(np.log(140), 0.45)))
        total = int(rng.integers(30, 900))
        rate = float(rng.uniform(0.45, 0.86)) if spammer else (
            0.88 + 0.1 * float(rng.random()) if rng.random() < 0.1 else 0.97 + 0.03 * float(rng.random()))
        for _ in range(int(rng.integers(*per_worker))):
            task, spot = tasks[int(rng.integers(3))], spots[int(rng.integers(3))]
            text = spam_text(rng, kind, task, spot) if spammer else honest_text(rng, task, spot)
            seconds = max(3, round(median * float(np.exp(rng.normal(0, 0.3)))))
            rows.append(plan_row(i, worker, text, task, spot, seconds=seconds, approved=round(rate * total),
                                 total=total))
            i += 1
    return rows, gold
