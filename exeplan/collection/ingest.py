"""Read Amazon Mechanical Turk batch-results CSV files into validated assignment records.

A batch-results file is what the requester website's "Download CSV" gives: the header of
:mod:`exeplan.collection.amt_format`, one row per assignment, ``Input.*`` columns (the batch input
row) and the answers either flattened into ``Answer.<field>`` columns or, for crowd-html-elements
forms, held in one ``Answer.taskAnswers`` column as a JSON array with one object. This module reads
one file completely, checks every row, and returns its assignments, or raises :class:`IngestError`
naming the file, the line and the column. It writes nothing; :mod:`exeplan.collection.store` merges
the records into the corpus store.

What real files do, and how it is handled:

- a UTF-8 byte-order mark (Excel adds one): stripped;
- quoted fields with line breaks (multi-line answers): kept, line numbers stay physical lines;
- rows shorter than the header (AMT omits the empty trailing ``Approve``/``Reject`` fields): padded;
- values as AMT writes them (``"$0.03"``, ``"Thu Jul 02 03:27:28 PDT 2020"``, ``"88% (46/52)"``);
  ``"0% (0/0)"`` is a worker without history, stored as a missing rate, not as 0;
- HTML or script in an answer: kept verbatim in ``answers_json`` (the audit record), converted to
  plain text (tags dropped, script and style contents dropped) wherever the text is used;
- answers far longer than any instruction (a 1 MB paste): read, kept in ``answers_json``, flagged
  by quality control and left out of the corpus tables (see :data:`MAX_TEXT_CHARS`);
- a file over :data:`MAX_FILE_BYTES`, a device (``/dev/zero``), a binary file (NUL bytes; an Excel
  workbook), UTF-16 or Latin-1 bytes, an empty file, an unterminated quote: :class:`IngestError`;
- CRLF, LF or CR line ends: the same content (:func:`hash_content` compares values with their line
  breaks normalised, so a copy saved with other line ends is not mistaken for a changed answer).

Examples
--------
>>> import tempfile, pathlib
>>> from exeplan.collection.amt_format import HEADER_START
>>> path = pathlib.Path(tempfile.mkdtemp()) / "batch.csv"
>>> row = {c: "" for c in HEADER_START} | {"HITId": "H1", "AssignmentId": "A1", "WorkerId": "W1",
...        "AssignmentStatus": "Submitted", "Reward": "$0.10", "WorkTimeInSeconds": "95",
...        "LifetimeApprovalRate": "88% (46/52)"}
>>> header = [*HEADER_START, "Input.task", "Input.spot", "Answer.instructions"]
>>> values = [row[c] for c in HEADER_START] + ["drill", "center", "Drill a hole.\\nThen clean it."]
>>> _ = path.write_text(",".join(header) + "\\n" + ",".join(f'"{v}"' for v in values) + "\\n")
>>> batch = read_batch(path)
>>> a = batch.assignments[0]
>>> a.assignment_id, a.question_type, a.reward_usd, a.lifetime_approval_rate
('A1', 'plan', 0.1, 0.88)
>>> a.answers["instructions"]
'Drill a hole.\\nThen clean it.'
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import re
import stat
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime
from html.parser import HTMLParser
from pathlib import Path
from typing import Any, Final, Literal

from exeplan.collection.amt_format import (
    ANSWER_PREFIX,
    HEADER_END,
    INPUT_PREFIX,
    REQUIRED,
    STATUSES,
    TASK_ANSWERS,
    parse_amt_time,
    parse_approval_rate,
    parse_reward,
)
from exeplan.vocabulary import MES_TYPES

QuestionType = Literal["plan", "mes", "label", "unknown"]

#: Longest answer text that enters the corpus tables. Real instructions are a few hundred characters;
#: anything this long is a paste, and spaCy (max_length 1,000,000) would refuse the biggest ones.
MAX_TEXT_CHARS: Final = 20_000
#: Largest CSV field read at all (the csv module's default limit, 128 KiB, would crash on a 1 MB answer).
MAX_FIELD_CHARS: Final = 64 * 1024 * 1024
#: Largest batch file read (``exeplan collection ingest --max-file-mb``): real batch-results files are a
#: few MB; a bigger one is refused before it is read, and no read goes past the cap (a pipe, a growing file).
MAX_FILE_BYTES: Final = 200 * 1024 * 1024

#: Columns AMT may change between two downloads of the same assignment: a change here is an update
#: (status after review, the worker's current approval rates, HIT extensions), not a conflict.
MUTABLE_COLUMNS: Final[frozenset[str]] = frozenset({
    "AssignmentStatus", "AutoApprovalTime", "ApprovalTime", "RejectionTime", "RequesterFeedback",
    "LifetimeApprovalRate", "Last30DaysApprovalRate", "Last7DaysApprovalRate", "Expiration",
    "NumberOfSimilarHITs", "LifetimeInSeconds", "MaxAssignments", *HEADER_END,
})

# Answer fields that identify the question type (CONTRACTS.md): the plan HIT asks for
# ``instructions``, the MES HIT for the five MES types, a labelling HIT for a ``label``.
_PLAN_ANSWERS: Final = frozenset({"instructions"})
_MES_ANSWERS: Final = frozenset(MES_TYPES)
_LABEL_ANSWERS: Final = frozenset({"label", "labels", "subgoal_label"})


class IngestError(ValueError):
    """A batch file that cannot be ingested, with where: file, line (1-based, physical) and column.

    >>> str(IngestError("b.csv", "bad reward '$x'", line=4, column="Reward"))
    "b.csv, line 4, column 'Reward': bad reward '$x'"
    """

    def __init__(self, file: str | Path, message: str, *, line: int | None = None,
                 column: str | int | None = None) -> None:
        self.file = str(file)
        self.message = message
        self.line = line
        self.column = column
        where = self.file
        if line is not None:
            where += f", line {line}"
        if column is not None:
            where += f", column {column!r}" if isinstance(column, str) else f", column {column}"
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True, slots=True)
class Assignment:
    """One assignment of a batch-results file, with typed values (times in UTC)."""

    assignment_id: str
    hit_id: str
    hit_type_id: str
    worker_id: str
    batch_file: str
    line: int
    title: str
    reward_usd: float
    status: str
    accept_time: datetime | None
    submit_time: datetime | None
    work_time_s: int
    lifetime_approval_rate: float | None
    question_type: QuestionType
    inputs: Mapping[str, str]
    answers: Mapping[str, str]
    #: The row as AMT wrote it (without ``Approve``/``Reject``), for the review file.
    raw: Mapping[str, str]
    #: SHA-256 of the columns AMT never changes (all but :data:`MUTABLE_COLUMNS`).
    content_hash: str


@dataclass(frozen=True, slots=True)
class Batch:
    """A validated batch-results file: its header and its assignments, in file order."""

    path: Path
    columns: tuple[str, ...]
    assignments: tuple[Assignment, ...]
    #: Rows that repeated an earlier row of the same file exactly (AMT never does; merges of files do).
    n_repeated_rows: int = 0
    warnings: tuple[str, ...] = field(default=())


# --- text ---------------------------------------------------------------------------------------------

_TAG: Final = re.compile(r"<[a-zA-Z!/][^<>]*>")


def has_markup(text: str) -> bool:
    """Whether ``text`` contains something that looks like an HTML tag.

    >>> has_markup("Drill <b>here</b>"), has_markup("a < b and 3 > 2")
    (True, False)
    """
    return bool(_TAG.search(text))


class _TextOnly(HTMLParser):
    _SKIP: Final = frozenset({"script", "style", "noscript", "template"})
    _BREAK: Final = frozenset({"br", "p", "div", "li", "tr", "h1", "h2", "h3", "h4", "h5", "h6"})

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.parts: list[str] = []
        self._skipping = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in self._SKIP:
            self._skipping += 1
        elif tag in self._BREAK:
            self.parts.append("\n")

    def handle_endtag(self, tag: str) -> None:
        if tag in self._SKIP:
            self._skipping = max(0, self._skipping - 1)
        elif tag in self._BREAK:
            self.parts.append("\n")

    def handle_data(self, data: str) -> None:
        if not self._skipping:
            self.parts.append(data)


def plain_text(text: str) -> str:
    """The answer as plain text: unchanged unless it contains markup, else tags and scripts removed.

    Answers without tags are returned verbatim (a worker's "&" stays "&").

    >>> plain_text('Drill <b>here</b>.<script>alert("x")</script> Then stop.')
    'Drill here. Then stop.'
    >>> plain_text("Use 2 < 3 screws")
    'Use 2 < 3 screws'
    """
    if not has_markup(text):
        return text
    parser = _TextOnly()
    parser.feed(text)
    parser.close()
    out = "".join(parser.parts)
    # Tags that stood between words leave runs of blanks; line breaks are kept (they split sentences).
    out = re.sub(r"[ \t]+", " ", out)
    return re.sub(r" *\n[ \n]*", "\n", out).strip()


# --- reading ------------------------------------------------------------------------------------------

@contextmanager
def _field_limit(limit: int) -> Iterator[None]:
    # The csv module's limit is process-global; restore it so other users of csv are unaffected.
    old = csv.field_size_limit(limit)
    try:
        yield
    finally:
        csv.field_size_limit(old)


def read_bounded(path: Path, max_bytes: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of ``path``, refusing a device, a file over ``max_bytes``, or a read that passes it."""
    try:
        info = path.stat()
        if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode):
            raise IngestError(path, "a device, not a batch-results file")
        if stat.S_ISREG(info.st_mode) and info.st_size > max_bytes:
            raise IngestError(path, f"the file has {info.st_size:,} bytes, more than the cap of "
                                    f"{_mb(max_bytes)} (raise it with --max-file-mb if the file is genuine)")
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)  # never more than the cap, whatever the file claims
    except OSError as e:
        raise IngestError(path, f"cannot read the file: {e.strerror or e}") from None
    if len(data) > max_bytes:
        raise IngestError(path, f"more than the cap of {_mb(max_bytes)} could be read (a pipe or a growing "
                                "file?); raise it with --max-file-mb if the file is genuine")
    return data


def _mb(n: int) -> str:
    return f"{n / 1024 / 1024:.4g} MB"


def _is_utf16(sample: bytes) -> bool:
    """A UTF-16 byte-order mark, or text where every other byte is NUL (ASCII as UTF-16 without one)."""
    if sample.startswith((b"\xff\xfe", b"\xfe\xff")):
        return True
    even, odd = sample[0::2], sample[1::2]
    return len(odd) >= 2 and max(even.count(0) / len(even), odd.count(0) / len(odd)) > 0.9


#: Signatures of files people send instead of a CSV.
_MAGIC: Final = ((b"PK\x03\x04", "a ZIP archive (an Excel .xlsx workbook?)"),
                 (b"\xd0\xcf\x11\xe0", "an old Excel .xls workbook"), (b"%PDF", "a PDF document"),
                 (b"\x89PNG", "a PNG image"), (b"\x1f\x8b", "a gzip archive"))


def _binary_kind(data: bytes) -> str | None:
    """What a binary file is (None: it looks like text). UTF-16 text is not binary."""
    for magic, what in _MAGIC:
        if data.startswith(magic):
            return what
    nul = data.find(b"\x00")
    if nul >= 0 and not _is_utf16(data[:4096]):
        return f"a binary file (a NUL byte at offset {nul:,})"
    return None


def _decode(path: Path, data: bytes) -> str:
    kind = _binary_kind(data)
    if kind is not None:
        raise IngestError(path, f"{kind}, not a CSV text file; AMT's batch results are a CSV file "
                                "(download it again, or save it as 'CSV UTF-8')", line=1)
    if _is_utf16(data[:4096]):
        raise IngestError(path, "the file is UTF-16 encoded (it has a UTF-16 byte-order mark or every "
                                "other byte is NUL); AMT writes UTF-8: save it again as 'CSV UTF-8'", line=1)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
        byte = data[e.start]
        raise IngestError(path, f"not UTF-8: byte 0x{byte:02X} at character {col} cannot be decoded "
                                "(Latin-1 or Windows-1252 text?); AMT writes UTF-8: save it again "
                                "as 'CSV UTF-8'", line=line) from None


def _records(path: Path, text: str) -> Iterator[tuple[int, list[str]]]:
    """(first physical line, fields) for each CSV record."""
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    while True:
        start = reader.line_num + 1
        try:
            fields = next(reader)
        except StopIteration:
            return
        except csv.Error as e:
            hint = ("; a quoted field is never closed (truncated file?)" if "end of data" in str(e)
                    or "EOF" in str(e) else "")
            raise IngestError(path, f"malformed CSV: {e}{hint}", line=start) from None
        yield start, fields


def _flatten(obj: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    """crowd-html-elements answers as strings: nested objects (check boxes, radio groups) dotted."""
    out: dict[str, str] = {}
    for key, value in obj.items():
        name = f"{prefix}{key}"
        if isinstance(value, str):
            out[name] = value
        elif isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = json.dumps(value, ensure_ascii=False)
    return out


def _task_answers(path: Path, line: int, value: str) -> dict[str, str]:
    try:
        parsed = json.loads(value)
    except json.JSONDecodeError as e:
        raise IngestError(path, f"not a JSON array: {e.msg} at character {e.pos + 1}", line=line,
                          column=TASK_ANSWERS) from None
    if isinstance(parsed, Mapping):
        parsed = [parsed]
    if not isinstance(parsed, list) or not all(isinstance(x, Mapping) for x in parsed):
        raise IngestError(path, "expected a JSON array of objects (crowd-html-elements answers)",
                          line=line, column=TASK_ANSWERS)
    merged: dict[str, str] = {}
    # AMT writes one object per assignment; should a form produce several, later fields win.
    for obj in parsed:
        merged.update(_flatten(obj))
    return merged


def question_type(inputs: Mapping[str, str], answers: Mapping[str, str]) -> QuestionType:
    """The HIT's question type, from its answer fields, else its input fields (CONTRACTS.md).

    >>> question_type({"task": "drill", "spot": "center"}, {"instructions": "..."})
    'plan'
    >>> question_type({"subgoal": "DrillHole"}, {"loc": "", "tool": "a drill"})
    'mes'
    >>> question_type({}, {"comment": "hi"})
    'unknown'
    """
    keys = set(answers)
    if keys & _PLAN_ANSWERS:
        return "plan"
    if keys & _MES_ANSWERS:
        return "mes"
    if keys & _LABEL_ANSWERS:
        return "label"
    if {"task", "spot"} <= set(inputs) or "task_phrase" in inputs:
        return "plan"
    if "subgoal" in inputs:
        return "mes"
    if "sentence" in inputs:
        return "label"
    return "unknown"


def same_line_ends(value: str) -> str:
    r"""``value`` with CRLF and CR line breaks as LF (a file saved on another system has other ones).

    >>> same_line_ends("Drill.\r\nClean.\rDone.")
    'Drill.\nClean.\nDone.'
    """
    return value.replace("\r\n", "\n").replace("\r", "\n")


def hash_content(raw: Mapping[str, str]) -> str:
    """SHA-256 of the columns AMT never changes for an assignment (all but :data:`MUTABLE_COLUMNS`),
    line ends normalised (:func:`same_line_ends`): a CRLF copy of a file has the same content."""
    stable = {k: same_line_ends(v) for k, v in raw.items() if k not in MUTABLE_COLUMNS}
    return hashlib.sha256(json.dumps(stable, sort_keys=True, ensure_ascii=False).encode()).hexdigest()


class _Row:
    """Typed access to one record's fields, raising :class:`IngestError` with the column's name."""

    def __init__(self, path: Path, line: int, values: dict[str, str]) -> None:
        self.path, self.line, self.values = path, line, values

    def error(self, column: str, message: str) -> IngestError:
        return IngestError(self.path, message, line=self.line, column=column)

    def text(self, column: str, *, required: bool = False) -> str:
        value = self.values.get(column, "").strip()
        if required and not value:
            raise self.error(column, "empty, but every assignment needs it")
        return value

    def parse(self, column: str, parser: Any, what: str) -> Any:
        value = self.text(column)
        if not value:
            return None
        try:
            return parser(value)
        except (ValueError, OverflowError):
            raise self.error(column, f"{value[:60]!r} is not {what}") from None


def _int(value: str) -> int:
    number = float(value)
    if number < 0 or number != int(number):
        raise ValueError(value)
    return int(number)


def _rate(value: str) -> float | None:
    rate, _, total = parse_approval_rate(value)
    # "0% (0/0)" is a worker without reviewed work yet: no evidence, not a 0% approval rate.
    return None if total == 0 else rate


def read_batch(path: str | Path, *, max_bytes: int = MAX_FILE_BYTES) -> Batch:
    """Read and validate one batch-results CSV file; raise :class:`IngestError` on the first problem.

    Parameters
    ----------
    path : str or Path
        The file.
    max_bytes : int
        The largest file read (:data:`MAX_FILE_BYTES`); a larger one is refused unread.

    Returns
    -------
    Batch
        Its header and assignments; nothing is written anywhere.
    """
    path = Path(path)
    data = read_bounded(path, max_bytes)
    if not data.strip(b" \t\r\n\xef\xbb\xbf"):
        raise IngestError(path, "the file is empty (no header, no rows)", line=1)
    text = _decode(path, data)
    with _field_limit(MAX_FIELD_CHARS):
        try:
            records = list(_records(path, text))
        except csv.Error as e:  # pragma: no cover - _records converts the csv module's errors
            raise IngestError(path, f"malformed CSV: {e}") from None
    header_line, header = records[0]
    columns = tuple(h.strip() for h in header)
    seen: set[str] = set()
    for i, name in enumerate(columns, start=1):
        if not name:
            raise IngestError(path, f"header field {i} is empty", line=header_line, column=i)
        if name in seen:
            raise IngestError(path, f"the header names column {name!r} twice", line=header_line, column=name)
        seen.add(name)
    missing = [c for c in REQUIRED if c not in seen]
    if missing:
        raise IngestError(path, "not an AMT batch-results file: missing required column(s) "
                                + ", ".join(missing), line=header_line, column=missing[0])
    answer_columns = [c for c in columns if c.startswith(ANSWER_PREFIX)]
    if not answer_columns:
        raise IngestError(path, "no answer columns (Answer.<field> or Answer.taskAnswers)",
                          line=header_line)
    # AMT leaves out trailing empty fields only for the review columns it appends last.
    optional_tail = 0
    for name in reversed(columns):
        if name not in HEADER_END:
            break
        optional_tail += 1

    assignments: list[Assignment] = []
    by_id: dict[str, Assignment] = {}
    repeated = 0
    for line, fields in records[1:]:
        if not any(f.strip() for f in fields):
            continue  # blank line (often the very last one)
        if len(fields) > len(columns):
            extra = fields[len(columns):]
            if any(f.strip() for f in extra):
                raise IngestError(path, f"the row has {len(fields)} fields but the header has "
                                        f"{len(columns)}", line=line, column=len(columns) + 1)
            fields = fields[:len(columns)]
        elif len(fields) < len(columns) - optional_tail:
            raise IngestError(path, f"the row has {len(fields)} fields but the header has {len(columns)} "
                                    f"(column {columns[len(fields)]!r} and later are missing)",
                              line=line, column=columns[len(fields)])
        values = dict(zip(columns, fields + [""] * (len(columns) - len(fields)), strict=True))
        assignment = _assignment(path, line, values)
        earlier = by_id.get(assignment.assignment_id)
        if earlier is not None:
            if earlier.raw == assignment.raw:
                repeated += 1
                continue
            differ = sorted(k for k in set(earlier.raw) | set(assignment.raw)
                            if earlier.raw.get(k) != assignment.raw.get(k))
            raise IngestError(path, f"AssignmentId {assignment.assignment_id!r} appears twice with "
                                    f"different content (line {earlier.line} and line {line} differ in "
                                    + ", ".join(differ[:5]) + ")", line=line, column="AssignmentId")
        by_id[assignment.assignment_id] = assignment
        assignments.append(assignment)
    return Batch(path=path, columns=columns, assignments=tuple(assignments), n_repeated_rows=repeated)


def _assignment(path: Path, line: int, values: dict[str, str]) -> Assignment:
    row = _Row(path, line, values)
    status = row.text("AssignmentStatus", required=True)
    if status not in STATUSES:
        raise row.error("AssignmentStatus", f"{status!r} is not one of {', '.join(STATUSES)}")
    reward = row.parse("Reward", parse_reward, 'a reward like "$0.03"')
    if reward is None:
        raise row.error("Reward", "empty, but every assignment needs it")
    work_time = row.parse("WorkTimeInSeconds", _int, "a whole number of seconds")
    if work_time is None:
        raise row.error("WorkTimeInSeconds", "empty, but every assignment needs it")
    accept = row.parse("AcceptTime", parse_amt_time, 'an AMT time like "Thu Jul 02 03:27:28 PDT 2020"')
    submit = row.parse("SubmitTime", parse_amt_time, 'an AMT time like "Thu Jul 02 03:27:28 PDT 2020"')
    rate = row.parse("LifetimeApprovalRate", _rate, 'an approval rate like "88% (46/52)"')

    inputs = {c[len(INPUT_PREFIX):]: v for c, v in values.items() if c.startswith(INPUT_PREFIX)}
    answers = {c[len(ANSWER_PREFIX):]: v for c, v in values.items()
               if c.startswith(ANSWER_PREFIX) and c != TASK_ANSWERS}
    task_answers = values.get(TASK_ANSWERS, "").strip()
    if task_answers:
        answers.update(_task_answers(path, line, task_answers))
    raw = {c: v for c, v in values.items() if c not in HEADER_END}
    return Assignment(
        assignment_id=row.text("AssignmentId", required=True),
        hit_id=row.text("HITId", required=True),
        hit_type_id=row.text("HITTypeId"),
        worker_id=row.text("WorkerId", required=True),
        batch_file=path.name,
        line=line,
        title=row.text("Title"),
        reward_usd=reward,
        status=status,
        accept_time=accept,
        submit_time=submit,
        work_time_s=work_time,
        lifetime_approval_rate=rate,
        question_type=question_type(inputs, answers),
        inputs=inputs,
        answers=answers,
        raw=raw,
        content_hash=hash_content(raw),
    )
