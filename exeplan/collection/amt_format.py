"""Amazon Mechanical Turk batch-results CSV: the header and the value formats, as AMT writes them.

Both the ingest (which reads real files) and the simulated crowd (which writes files that must be
indistinguishable from real ones) use these definitions, so the two cannot drift apart.

Examples
--------
>>> parse_reward("$0.03")
0.03
>>> format_reward(0.5)
'$0.50'
>>> parse_approval_rate("88% (46/52)")
(0.88, 46, 52)
>>> format_approval_rate(46, 52)
'88% (46/52)'
>>> t = parse_amt_time("Thu Jul 02 03:27:28 PDT 2020")
>>> t.isoformat()
'2020-07-02T10:27:28+00:00'
>>> format_amt_time(t)
'Thu Jul 02 03:27:28 PDT 2020'
"""

from __future__ import annotations

import re
from datetime import UTC, datetime, timedelta, timezone
from typing import Final

#: The fixed columns of a batch-results CSV, in AMT's order; ``Input.*`` and ``Answer.*`` columns
#: follow them, then ``Approve`` and ``Reject``.
HEADER_START: Final[tuple[str, ...]] = (
    "HITId", "HITTypeId", "Title", "Description", "Keywords", "Reward", "CreationTime", "MaxAssignments",
    "RequesterAnnotation", "AssignmentDurationInSeconds", "AutoApprovalDelayInSeconds", "Expiration",
    "NumberOfSimilarHITs", "LifetimeInSeconds", "AssignmentId", "WorkerId", "AssignmentStatus",
    "AcceptTime", "SubmitTime", "AutoApprovalTime", "ApprovalTime", "RejectionTime", "RequesterFeedback",
    "WorkTimeInSeconds", "LifetimeApprovalRate", "Last30DaysApprovalRate", "Last7DaysApprovalRate",
)
HEADER_END: Final[tuple[str, ...]] = ("Approve", "Reject")
#: Columns an ingest cannot do without.
REQUIRED: Final[tuple[str, ...]] = ("HITId", "AssignmentId", "WorkerId", "AssignmentStatus", "Reward",
                                    "WorkTimeInSeconds")
STATUSES: Final[tuple[str, ...]] = ("Submitted", "Approved", "Rejected")
INPUT_PREFIX: Final = "Input."
ANSWER_PREFIX: Final = "Answer."
#: The single answer column of crowd-html-elements forms (a JSON array with one object per assignment).
TASK_ANSWERS: Final = "Answer.taskAnswers"

# AMT writes times in US Pacific time with the zone's abbreviation.
_ZONES: Final = {"PDT": -7, "PST": -8, "UTC": 0, "GMT": 0, "MDT": -6, "MST": -7, "CDT": -5, "CST": -6,
                 "EDT": -4, "EST": -5}
_TIME = re.compile(r"^\w{3} (\w{3}) (\d{2}) (\d{2}):(\d{2}):(\d{2}) ([A-Z]{3}) (\d{4})$")
_MONTHS: Final = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_RATE = re.compile(r"^\s*(\d+(?:\.\d+)?)%\s*(?:\((\d+)/(\d+)\))?\s*$")


def parse_reward(value: str) -> float:
    """``"$0.03"`` -> 0.03. Raises ValueError for anything else."""
    v = value.strip()
    if v.startswith("$"):
        v = v[1:]
    amount = float(v.replace(",", ""))
    if amount < 0:
        raise ValueError(f"negative reward {value!r}")
    return amount


def format_reward(amount: float) -> str:
    return f"${amount:.2f}"


def parse_amt_time(value: str) -> datetime:
    """``"Thu Jul 02 03:27:28 PDT 2020"`` -> an aware UTC datetime. Raises ValueError otherwise."""
    m = _TIME.match(value.strip())
    if not m:
        raise ValueError(f"not an AMT time: {value!r}")
    mon, day, hh, mm, ss, zone, year = m.groups()
    if zone not in _ZONES or mon not in _MONTHS:
        raise ValueError(f"not an AMT time: {value!r}")
    local = datetime(int(year), _MONTHS.index(mon) + 1, int(day), int(hh), int(mm), int(ss),
                     tzinfo=timezone(timedelta(hours=_ZONES[zone])))
    return local.astimezone(UTC)


def _pacific_is_dst(utc: datetime) -> bool:
    """US daylight saving time: second Sunday of March 10:00 UTC to first Sunday of November 09:00 UTC."""
    y = utc.year
    march = datetime(y, 3, 8, tzinfo=UTC)
    start = march + timedelta(days=(6 - march.weekday()) % 7, hours=10)
    nov = datetime(y, 11, 1, tzinfo=UTC)
    end = nov + timedelta(days=(6 - nov.weekday()) % 7, hours=9)
    return start <= utc < end


def format_amt_time(when: datetime) -> str:
    """An aware datetime in AMT's format, in US Pacific time (PDT or PST)."""
    utc = when.astimezone(UTC)
    dst = _pacific_is_dst(utc)
    local = utc.astimezone(timezone(timedelta(hours=-7 if dst else -8)))
    return local.strftime("%a %b %d %H:%M:%S ") + ("PDT" if dst else "PST") + local.strftime(" %Y")


def parse_approval_rate(value: str) -> tuple[float, int | None, int | None]:
    """``"88% (46/52)"`` -> (0.88, 46, 52); ``"100%"`` -> (1.0, None, None)."""
    m = _RATE.match(value)
    if not m:
        raise ValueError(f"not an approval rate: {value!r}")
    pct, num, den = m.groups()
    return float(pct) / 100.0, (int(num) if num else None), (int(den) if den else None)


def format_approval_rate(approved: int, total: int) -> str:
    pct = 100 if total == 0 else int(100 * approved / total)
    return f"{pct}% ({approved}/{total})"
