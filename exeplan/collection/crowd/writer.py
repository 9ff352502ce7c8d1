"""Genuine AMT batch-results CSVs: the header, ids, times, rates and statuses as AMT writes them.

Every value is formatted through :mod:`exeplan.collection.amt_format`, so the files go through the
same ingest as downloads from the requester website. As in real downloads: every field is quoted,
answers may hold line breaks, reviewed batches mix Approved and Rejected assignments while the newest
one is still Submitted, and some rows stop before the empty ``Approve``/``Reject`` fields.

Examples
--------
>>> import io, csv
>>> from datetime import UTC, datetime
>>> hit = HitInfo("3ABC", "3TYPE", "T", "D", "k", 0.15, datetime(2019, 6, 3, tzinfo=UTC), 5, "BatchId:1;", 7)
>>> a = AssignmentRow(hit, "3ASG", "A1B2C3D4E5F6G", "Approved", datetime(2019, 6, 3, 1, tzinfo=UTC), 95,
...                   "100% (3/3)", "100% (3/3)", "100% (3/3)", {"task": "drill"}, {"instructions": "Drill."})
>>> buf = io.StringIO()
>>> write_batch(buf, [a], input_fields=("task",), answer_fields=("instructions",))
1
>>> rows = list(csv.reader(io.StringIO(buf.getvalue())))
>>> rows[0][-4:], rows[1][rows[0].index("Reward")], rows[1][rows[0].index("WorkTimeInSeconds")]
(['Input.task', 'Answer.instructions', 'Approve', 'Reject'], '$0.15', '95')
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import IO, Final

from exeplan.collection.amt_format import (
    ANSWER_PREFIX,
    HEADER_END,
    HEADER_START,
    INPUT_PREFIX,
    TASK_ANSWERS,
    format_amt_time,
    format_reward,
)

ASSIGNMENT_DURATION_S: Final = 3600
AUTO_APPROVAL_DELAY_S: Final = 259200  # three days, AMT's default


@dataclass(frozen=True, slots=True)
class HitInfo:
    """The HIT-level columns of a batch-results row."""

    hit_id: str
    hit_type_id: str
    title: str
    description: str
    keywords: str
    reward: float
    creation: datetime
    max_assignments: int
    annotation: str
    lifetime_days: int


@dataclass(frozen=True, slots=True)
class AssignmentRow:
    """One assignment: the HIT, who did it, when, its status, and the inputs and answers."""

    hit: HitInfo
    assignment_id: str
    worker_id: str
    status: str
    accept: datetime
    work_seconds: int
    lifetime_rate: str
    last30_rate: str
    last7_rate: str
    inputs: Mapping[str, str]
    answers: Mapping[str, str]
    reviewed_after_s: int = 86400
    feedback: str = ""
    short: bool = False  # the row stops before Approve/Reject
    extra: Mapping[str, str] = field(default_factory=dict)

    @property
    def submit(self) -> datetime:
        return self.accept + timedelta(seconds=self.work_seconds)

    def values(self) -> dict[str, str]:
        """The fixed columns, formatted as AMT writes them."""
        h = self.hit
        submit = self.submit
        auto = submit + timedelta(seconds=AUTO_APPROVAL_DELAY_S)
        decided = submit + timedelta(seconds=min(self.reviewed_after_s, AUTO_APPROVAL_DELAY_S))
        return {
            "HITId": h.hit_id,
            "HITTypeId": h.hit_type_id,
            "Title": h.title,
            "Description": h.description,
            "Keywords": h.keywords,
            "Reward": format_reward(h.reward),
            "CreationTime": format_amt_time(h.creation),
            "MaxAssignments": str(h.max_assignments),
            "RequesterAnnotation": h.annotation,
            "AssignmentDurationInSeconds": str(ASSIGNMENT_DURATION_S),
            "AutoApprovalDelayInSeconds": str(AUTO_APPROVAL_DELAY_S),
            "Expiration": format_amt_time(h.creation + timedelta(days=h.lifetime_days)),
            "NumberOfSimilarHITs": "",
            "LifetimeInSeconds": "",
            "AssignmentId": self.assignment_id,
            "WorkerId": self.worker_id,
            "AssignmentStatus": self.status,
            "AcceptTime": format_amt_time(self.accept),
            "SubmitTime": format_amt_time(submit),
            "AutoApprovalTime": format_amt_time(auto),
            "ApprovalTime": format_amt_time(decided) if self.status == "Approved" else "",
            "RejectionTime": format_amt_time(decided) if self.status == "Rejected" else "",
            "RequesterFeedback": self.feedback,
            "WorkTimeInSeconds": str(self.work_seconds),
            "LifetimeApprovalRate": self.lifetime_rate,
            "Last30DaysApprovalRate": self.last30_rate,
            "Last7DaysApprovalRate": self.last7_rate,
        }


def header(input_fields: Sequence[str], answer_fields: Sequence[str], *, task_answers: bool = False) -> list[str]:
    """The header of a batch-results file: AMT's fixed columns, inputs, answers, Approve, Reject."""
    answers = [TASK_ANSWERS] if task_answers else [ANSWER_PREFIX + f for f in answer_fields]
    return [*HEADER_START, *(INPUT_PREFIX + f for f in input_fields), *answers, *HEADER_END]


def task_answers_json(answers: Mapping[str, str]) -> str:
    """The crowd-html-elements answer cell: a JSON array with one object."""
    return json.dumps([dict(answers)], ensure_ascii=False, separators=(",", ":"))


def write_batch(out: IO[str], rows: Iterable[AssignmentRow], *, input_fields: Sequence[str],
                answer_fields: Sequence[str], task_answers: bool = False) -> int:
    """Write one batch-results CSV to ``out``; returns the number of rows written."""
    w = csv.writer(out, quoting=csv.QUOTE_ALL, lineterminator="\n")
    w.writerow(header(input_fields, answer_fields, task_answers=task_answers))
    n = 0
    for r in rows:
        fixed = r.values()
        cells = [fixed[c] for c in HEADER_START]
        cells += [r.inputs.get(f, "") for f in input_fields]
        if task_answers:
            cells.append(task_answers_json({f: r.answers.get(f, "") for f in answer_fields}))
        else:
            cells += [r.answers.get(f, "") for f in answer_fields]
        if not r.short:
            cells += ["", ""]
        w.writerow(cells)
        n += 1
    return n
