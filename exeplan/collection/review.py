"""The approve/reject decisions, in the CSV format AMT takes back on a batch's "Review results" page.

AMT's re-upload format is the batch-results file itself with the two last columns filled: ``Approve``
holds an ``X`` for an assignment to approve, ``Reject`` holds the reason (shown to the worker) for
one to reject, and exactly one of them is filled per row. The columns are those of the downloaded
file (the fixed AMT columns, ``Input.*``, ``Answer.*``), rebuilt from the rows the store kept.
Only assignments still ``Submitted`` are listed: AMT refuses to review an assignment twice.

An assignment is rejected when quality control gave it a rejecting flag
(:data:`~exeplan.collection.quality.REJECT_FLAGS`); warnings such as a low approval rate alone
never reject work alone, since it says nothing about this piece of work.

Examples
--------
>>> reject_reason(["rushed", "gibberish"])
'Rejected: the answer is not readable English instructions; the work time was far below what the task needs.'
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Final

from exeplan.collection.amt_format import ANSWER_PREFIX, HEADER_END, HEADER_START, INPUT_PREFIX
from exeplan.collection.quality import REJECT_FLAGS
from exeplan.spreadsheet import escape_cell
from exeplan.workspace import atomic_open

if TYPE_CHECKING:
    from exeplan.collection.store import CorpusStore

#: What the worker reads for each rejecting flag (polite, specific, no internal jargon).
REASONS: Final = {
    "empty": "the answer is empty or has only a word or two",
    "gibberish": "the answer is not readable English instructions",
    "off_topic": "the answer does not describe how to do the task",
    "copied_prompt": "the answer repeats the question instead of giving instructions",
    "duplicate": "the answer is a copy of another worker's answer",
    "oversized": "the answer is a paste far longer than any instructions",
    "rushed": "the work time was far below what the task needs",
}
#: AMT limits the requester feedback to 1024 characters.
MAX_FEEDBACK: Final = 1024


def reject_reason(flags: Iterable[str]) -> str:
    """The text under ``Reject`` for an assignment with these flags (content reasons first)."""
    order = list(REASONS)
    chosen = sorted({f for f in flags if f in REASONS}, key=order.index)
    text = "Rejected: " + "; ".join(REASONS[f] for f in chosen) + "."
    return text[:MAX_FEEDBACK]


def review_rows(store: CorpusStore, batch: str | None = None) -> tuple[list[str], list[dict[str, str]]]:
    """(columns, rows) of the review file: the Submitted assignments with ``Approve`` or ``Reject``."""
    version = store.snapshot()  # both tables from one committed version
    assignments = store.table("assignments", version)
    if batch is not None:
        assignments = assignments[assignments["batch_file"] == Path(batch).name]
    assignments = assignments[assignments["status"] == "Submitted"]
    flags = store.table("qc_flags", version)
    rejecting = flags[flags["flag"].isin(REJECT_FLAGS)].groupby("assignment_id")["flag"].agg(list).to_dict()
    raws = [json.loads(r) for r in assignments["raw_json"]]
    extra: dict[str, None] = {}
    for raw in raws:
        extra.update(dict.fromkeys(c for c in raw if c not in HEADER_START))
    # AMT's order: the fixed columns, then inputs, then answers, then the two review columns.
    inputs = [c for c in extra if c.startswith(INPUT_PREFIX)]
    answers = [c for c in extra if c.startswith(ANSWER_PREFIX)]
    others = [c for c in extra if c not in inputs and c not in answers]
    columns = [*HEADER_START, *others, *inputs, *answers, *HEADER_END]
    rows = []
    for aid, raw in zip(assignments["assignment_id"], raws, strict=True):
        row = {c: raw.get(c, "") for c in columns}
        if aid in rejecting:
            row["Approve"], row["Reject"] = "", reject_reason(rejecting[aid])
        else:
            row["Approve"], row["Reject"] = "X", ""
        rows.append(row)
    return columns, rows


def check_decision(row: dict[str, str]) -> None:
    """Raise ValueError unless the row has exactly one decision: ``X`` under Approve or a reason under Reject.

    >>> check_decision({"AssignmentId": "A1", "Approve": "X", "Reject": ""})
    >>> check_decision({"AssignmentId": "A2", "Approve": "", "Reject": ""})
    Traceback (most recent call last):
    ...
    ValueError: assignment A2: give either an X under Approve or a reason under Reject (AMT needs exactly one)
    """
    approve, reject = row.get("Approve", "").strip(), row.get("Reject", "").strip()
    aid = row.get("AssignmentId", "?")
    if bool(approve) == bool(reject):
        raise ValueError(f"assignment {aid}: give either an X under Approve or a reason under Reject "
                         "(AMT needs exactly one)")
    if approve and approve.upper() != "X":
        raise ValueError(f"assignment {aid}: Approve must be X, not {approve!r}")
    if len(reject) > MAX_FEEDBACK:
        raise ValueError(f"assignment {aid}: the reject reason has {len(reject)} characters; AMT takes at most "
                         f"{MAX_FEEDBACK}")


def write_review_rows(out: str | Path, columns: Sequence[str], rows: Sequence[dict[str, str]]) -> dict[str, int]:
    """Write review rows (e.g. :func:`review_rows` edited by a person) after checking every decision.

    Raises ValueError, before writing anything, if a row has no decision or two (see
    :func:`check_decision`). Returns ``{"approve": n, "reject": m}``.
    """
    for row in rows:
        check_decision(row)
    with atomic_open(out, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(columns), quoting=csv.QUOTE_ALL, lineterminator="\r\n",
                                extrasaction="ignore")
        writer.writeheader()
        # People open the review file in a spreadsheet before uploading it: answers that would run as
        # formulas are escaped (exeplan.spreadsheet); AMT reads only AssignmentId, Approve and Reject.
        writer.writerows({k: escape_cell(v) for k, v in row.items()} for row in rows)
    n_reject = sum(1 for r in rows if r.get("Reject", "").strip())
    return {"approve": len(rows) - n_reject, "reject": n_reject}


def write_review(store: CorpusStore, out: str | Path, batch: str | None = None) -> dict[str, int]:
    """Write quality control's decisions as the review CSV (UTF-8, every field quoted, as AMT writes it).

    Returns
    -------
    dict
        ``{"approve": n, "reject": m}``.
    """
    columns, rows = review_rows(store, batch)
    return write_review_rows(out, columns, rows)
