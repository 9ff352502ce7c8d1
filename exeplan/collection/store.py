"""The corpus store: Parquet tables in ``WORKSPACE/store/``, filled by ingesting AMT batch results.

Tables (schemas in :data:`SCHEMAS`, documented in docs/CONTRACTS.md):

- ``assignments`` (key ``assignment_id``): every assignment as ingested, the source of truth;
- ``instructions``, ``sentences``, ``mes_answers``: the corpus, derived from the assignments;
- ``qc_flags``, ``workers``: quality control (:mod:`exeplan.collection.quality`), derived too.

Ingesting is all-or-nothing per call: every file is read and validated first (and merged against
the stored assignments in memory); only then are the tables written, each atomically (a temporary
file renamed over the old one), the assignments last. A failure before that leaves every table as it
was. Should a crash fall between two renames, the derived tables are recomputed from the assignments
by the next ingest or by :meth:`CorpusStore.rebuild`. Tables are written only when something
changed, and deterministically, so ingesting a file twice leaves the store's bytes as they were.

Examples
--------
>>> import tempfile, pathlib
>>> from exeplan.workspace import Workspace
>>> store = CorpusStore(Workspace(pathlib.Path(tempfile.mkdtemp())))
>>> store.is_empty()
True
>>> sorted(SCHEMAS)
['assignments', 'instructions', 'mes_answers', 'qc_flags', 'sentences', 'workers']
>>> list(store.table("workers").columns)
['worker_id', 'n_assignments', 'n_flagged', 'flag_rate', 'median_work_time_s', 'hourly_pay_usd']
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Final, Literal

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan.collection.ingest import MAX_TEXT_CHARS, Assignment, IngestError, plain_text, read_batch
from exeplan.collection.quality import REJECT_FLAGS, QualityControl, WorkerSummary, prepare
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import MES_TYPES
from exeplan.workspace import Workspace, atomic_path

try:  # POSIX; elsewhere concurrent ingests are not guarded
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None  # type: ignore[assignment]

_TS: Final = pa.timestamp("us", tz="UTC")

#: The explicit schema of every table (column order is the contract's).
SCHEMAS: Final[Mapping[str, pa.Schema]] = {
    "assignments": pa.schema([
        ("assignment_id", pa.string()), ("hit_id", pa.string()), ("hit_type_id", pa.string()),
        ("worker_id", pa.string()), ("batch_file", pa.string()), ("line", pa.int64()),
        ("title", pa.string()), ("reward_usd", pa.float64()), ("status", pa.string()),
        ("accept_time", _TS), ("submit_time", _TS), ("work_time_s", pa.int64()),
        ("lifetime_approval_rate", pa.float64()), ("question_type", pa.string()),
        ("inputs_json", pa.string()), ("answers_json", pa.string()), ("content_hash", pa.string()),
        ("raw_json", pa.string()),
    ]),
    "instructions": pa.schema([
        ("instruction_id", pa.string()), ("worker_id", pa.string()), ("task", pa.string()),
        ("spot", pa.string()), ("text", pa.string()),
    ]),
    "sentences": pa.schema([
        ("sentence_id", pa.string()), ("instruction_id", pa.string()), ("sentence_index", pa.int64()),
        ("text", pa.string()),
    ]),
    "mes_answers": pa.schema([
        ("assignment_id", pa.string()), ("worker_id", pa.string()), ("subgoal", pa.string()),
        ("mes_type", pa.string()), ("text", pa.string()),
    ]),
    "qc_flags": pa.schema([
        ("assignment_id", pa.string()), ("worker_id", pa.string()), ("flag", pa.string()),
        ("reason", pa.string()),
    ]),
    "workers": pa.schema([
        ("worker_id", pa.string()), ("n_assignments", pa.int64()), ("n_flagged", pa.int64()),
        ("flag_rate", pa.float64()), ("median_work_time_s", pa.float64()), ("hourly_pay_usd", pa.float64()),
    ]),
}
#: Derived tables, in the order they are written (the assignments, the source of truth, come last).
DERIVED: Final[tuple[str, ...]] = ("instructions", "sentences", "mes_answers", "qc_flags", "workers")


@dataclass(frozen=True, slots=True)
class FileReport:
    """What one ingested file contributed."""

    path: str
    rows: int
    new: int
    updated: int
    unchanged: int


@dataclass(frozen=True, slots=True)
class IngestReport:
    """The outcome of :meth:`CorpusStore.ingest`."""

    files: tuple[FileReport, ...]
    errors: tuple[str, ...]
    n_assignments: int
    n_instructions: int
    n_sentences: int
    n_mes_answers: int
    n_flags: int
    n_flagged_assignments: int
    n_rejecting: int
    n_workers: int
    n_predicted_spammers: int
    written: bool

    @property
    def new(self) -> int:
        return sum(f.new for f in self.files)

    @property
    def updated(self) -> int:
        return sum(f.updated for f in self.files)

    @property
    def unchanged(self) -> int:
        return sum(f.unchanged for f in self.files)

    def summary(self) -> str:
        """A few lines for people (what ``exeplan collection ingest`` prints)."""
        lines = [f"{f.path}: {f.rows} rows, {f.new} new, {f.updated} updated, {f.unchanged} unchanged"
                 for f in self.files]
        lines += [f"error: {e}" for e in self.errors]
        lines.append(f"files: {len(self.files)} ingested, {len(self.errors)} rejected; assignments: "
                     f"{self.new} new, {self.updated} updated, {self.unchanged} unchanged"
                     + ("" if self.written else " (store not rewritten)"))
        lines.append(f"store: {self.n_assignments} assignments, {self.n_instructions} instructions, "
                     f"{self.n_sentences} sentences, {self.n_mes_answers} MES answers, {self.n_workers} "
                     f"workers")
        lines.append(f"quality: {self.n_flags} flags on {self.n_flagged_assignments} assignments, "
                     f"{self.n_rejecting} assignments to reject; {self.n_predicted_spammers} workers with a "
                     "flag rate of 50% or more")
        return "\n".join(lines)


def _record(a: Assignment) -> dict[str, object]:
    return {
        "assignment_id": a.assignment_id, "hit_id": a.hit_id, "hit_type_id": a.hit_type_id,
        "worker_id": a.worker_id, "batch_file": a.batch_file, "line": a.line, "title": a.title,
        "reward_usd": a.reward_usd, "status": a.status, "accept_time": a.accept_time,
        "submit_time": a.submit_time, "work_time_s": a.work_time_s,
        "lifetime_approval_rate": a.lifetime_approval_rate, "question_type": a.question_type,
        "inputs_json": json.dumps(dict(a.inputs), ensure_ascii=False),
        "answers_json": json.dumps(dict(a.answers), ensure_ascii=False),
        "content_hash": a.content_hash, "raw_json": json.dumps(dict(a.raw), ensure_ascii=False),
    }


def _frame(name: str, rows: Sequence[Mapping[str, object]] | pd.DataFrame) -> pd.DataFrame:
    """Rows as a DataFrame with exactly the table's columns and pandas types."""
    schema = SCHEMAS[name]
    df = rows if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows), columns=schema.names)
    return pa.Table.from_pandas(df[schema.names], schema=schema, preserve_index=False).to_pandas()


def derive_tables(assignments: pd.DataFrame, qc: QualityControl | None = None,
                  summary: WorkerSummary | None = None) -> dict[str, pd.DataFrame]:
    """The corpus and quality tables computed from the assignments table.

    Plan answers become ``instructions`` (plain text, see :func:`~exeplan.collection.ingest.plain_text`)
    and their ``sentences``; MES answers become ``mes_answers`` (one row per MES field present).
    Answers longer than :data:`~exeplan.collection.ingest.MAX_TEXT_CHARS` stay out of the corpus
    (quality control flags them ``oversized``).
    """
    instructions, sentences, mes = [], [], []
    for a in assignments.itertuples(index=False):
        answers = json.loads(a.answers_json)
        inputs = json.loads(a.inputs_json)
        if a.question_type == "plan":
            text = plain_text(answers.get("instructions", ""))
            if len(text) > MAX_TEXT_CHARS:
                continue
            instructions.append({"instruction_id": a.assignment_id, "worker_id": a.worker_id,
                                 "task": inputs.get("task") or None, "spot": inputs.get("spot") or None,
                                 "text": text})
            sentences += [{"sentence_id": f"{a.assignment_id}:{i}", "instruction_id": a.assignment_id,
                           "sentence_index": i, "text": s} for i, s in enumerate(split_sentences(text))]
        elif a.question_type == "mes":
            for mes_type in MES_TYPES:
                if mes_type in answers:
                    text = plain_text(answers[mes_type])
                    if len(text) <= MAX_TEXT_CHARS:
                        mes.append({"assignment_id": a.assignment_id, "worker_id": a.worker_id,
                                    "subgoal": inputs.get("subgoal") or None, "mes_type": mes_type,
                                    "text": text})
    data = prepare(assignments)
    flags = (qc or QualityControl()).fit_predict(data)
    workers = (summary or WorkerSummary()).fit(data, flags).summary_.reset_index()
    return {"instructions": _frame("instructions", instructions), "sentences": _frame("sentences", sentences),
            "mes_answers": _frame("mes_answers", mes), "qc_flags": _frame("qc_flags", flags),
            "workers": _frame("workers", workers)}


OnError = Literal["raise", "skip"]


@dataclass
class CorpusStore:
    """The corpus store of one workspace.

    Parameters
    ----------
    workspace : Workspace or path
        The workspace (its ``store/`` folder holds the tables).
    qc : QualityControl, optional
        The checks run after each ingest (default: :func:`~exeplan.collection.quality.default_checks`).
    summary : WorkerSummary, optional
        The per-worker summary (its ``spam_rate`` decides predicted spammers).
    """

    workspace: Workspace | str | Path
    qc: QualityControl | None = None
    summary: WorkerSummary | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.workspace, Workspace):
            self.workspace = Workspace.resolve(self.workspace)

    @property
    def _spam_rate(self) -> float:
        return (self.summary or WorkerSummary()).spam_rate

    @property
    def folder(self) -> Path:
        assert isinstance(self.workspace, Workspace)
        return self.workspace.store

    def path(self, name: str) -> Path:
        """The Parquet file of table ``name``."""
        if name not in SCHEMAS:
            raise KeyError(f"no table {name!r}; tables: {', '.join(SCHEMAS)}")
        return self.folder / f"{name}.parquet"

    def table(self, name: str) -> pd.DataFrame:
        """Table ``name`` as a DataFrame (empty, with its columns, before the first ingest)."""
        p = self.path(name)
        if not p.exists():
            return _frame(name, [])
        return pq.read_table(p, schema=SCHEMAS[name]).to_pandas()

    def is_empty(self) -> bool:
        return not self.path("assignments").exists() or pq.ParquetFile(self.path("assignments")
                                                                       ).metadata.num_rows == 0

    # --- writing --------------------------------------------------------------------------------------

    def _write(self, tables: Mapping[str, pd.DataFrame]) -> None:
        # Write every table to a temporary file first, then rename them in DERIVED order with the
        # assignments last: a failure while writing leaves every old table in place.
        order = [n for n in (*DERIVED, "assignments") if n in tables]
        with _AtomicGroup([self.path(n) for n in order]) as tmps:
            for name, tmp in zip(order, tmps, strict=True):
                table = pa.Table.from_pandas(tables[name][SCHEMAS[name].names], schema=SCHEMAS[name],
                                             preserve_index=False).replace_schema_metadata(None)
                # No pandas metadata and fixed options: the same rows give the same bytes.
                pq.write_table(table, tmp, compression="zstd", write_statistics=False)

    @contextmanager
    def _locked(self) -> Iterator[None]:
        # One writer at a time (a CLI ingest and a dashboard, say): read, merge and write under an
        # exclusive lock so that neither overwrites the other's new rows. Readers need no lock, since
        # every table is replaced by a rename.
        with open(self.folder / ".lock", "a+") as fh:
            if fcntl is not None:
                fcntl.flock(fh, fcntl.LOCK_EX)
            try:
                yield
            finally:
                if fcntl is not None:
                    fcntl.flock(fh, fcntl.LOCK_UN)

    def rebuild(self) -> dict[str, int]:
        """Recompute the derived tables from the stored assignments; returns their row counts."""
        with self._locked():
            tables = derive_tables(self.table("assignments"), self.qc, self.summary)
            self._write(tables)
        return {n: len(t) for n, t in tables.items()}

    def ingest(self, paths: Iterable[str | Path], *, on_error: OnError = "raise",
               progress: bool = False) -> IngestReport:
        """Ingest batch-results CSV files.

        Parameters
        ----------
        paths : iterable of path
            The files, in order (a later file may update what an earlier one added).
        on_error : {"raise", "skip"}
            ``"raise"``: a malformed file raises :class:`~exeplan.collection.ingest.IngestError` and
            nothing is written. ``"skip"``: malformed files are left out, listed in ``errors``.
        progress : bool
            Show a progress bar (tqdm, on stderr).

        Returns
        -------
        IngestReport
        """
        with self._locked():
            return self._ingest([Path(p) for p in paths], on_error, progress)

    def _ingest(self, paths: list[Path], on_error: OnError, progress: bool) -> IngestReport:
        from tqdm.auto import tqdm

        stored = self.table("assignments")
        current: dict[str, dict[str, object]] = {r["assignment_id"]: r for r in stored.to_dict("records")}
        order = list(current)
        reports: list[FileReport] = []
        errors: list[str] = []
        for path in tqdm(paths, desc="ingest", unit="file", disable=not progress):
            try:
                batch = read_batch(path)
                staged, report = self._merge(path, batch.assignments, current)
            except IngestError as e:
                if on_error == "raise":
                    raise
                errors.append(str(e))
                continue
            for key, rec in staged.items():
                if key not in current:
                    order.append(key)
                current[key] = rec
            reports.append(report)
        changed = any(r.new or r.updated for r in reports)
        if changed:
            assignments = _frame("assignments", [current[k] for k in order])
            if progress:
                print(f"quality control and corpus tables over {len(assignments)} assignments ...",
                      file=sys.stderr)
            tables = {**derive_tables(assignments, self.qc, self.summary), "assignments": assignments}
            self._write(tables)
        else:
            tables = {n: self.table(n) for n in SCHEMAS}
        flags = tables["qc_flags"]
        return IngestReport(
            files=tuple(reports), errors=tuple(errors), n_assignments=len(tables["assignments"]),
            n_instructions=len(tables["instructions"]), n_sentences=len(tables["sentences"]),
            n_mes_answers=len(tables["mes_answers"]), n_flags=len(flags),
            n_flagged_assignments=flags["assignment_id"].nunique(),
            n_rejecting=flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"].nunique(),
            n_workers=len(tables["workers"]),
            n_predicted_spammers=int((tables["workers"]["flag_rate"] >= self._spam_rate).sum()),
            written=changed)

    @staticmethod
    def _merge(path: Path, assignments: Sequence[Assignment], current: Mapping[str, dict[str, object]],
               ) -> tuple[dict[str, dict[str, object]], FileReport]:
        """The records one file adds or changes, checked against what is stored (nothing applied)."""
        staged: dict[str, dict[str, object]] = {}
        new = updated = unchanged = 0
        for a in assignments:
            rec = _record(a)
            old = current.get(a.assignment_id)
            if old is None:
                staged[a.assignment_id] = rec
                new += 1
            elif old["content_hash"] != a.content_hash:
                raw_old = json.loads(str(old["raw_json"]))
                differ = sorted(k for k in set(raw_old) | set(a.raw) if raw_old.get(k) != a.raw.get(k))
                raise IngestError(path, f"AssignmentId {a.assignment_id!r} is already stored (from "
                                        f"{old['batch_file']}, line {old['line']}) with different content "
                                        f"(columns {', '.join(differ[:5])} differ); AMT never changes an "
                                        "answer, so one of the files is not what AMT wrote",
                                  line=a.line, column="AssignmentId")
            elif (old["raw_json"] != rec["raw_json"] or old["status"] != rec["status"]
                  or not _same_float(old["lifetime_approval_rate"], rec["lifetime_approval_rate"])):
                # Status, approval rates or HIT extensions changed: take the newer values, keep the
                # provenance (file and line) of the first ingest.
                staged[a.assignment_id] = {**rec, "batch_file": old["batch_file"], "line": old["line"]}
                updated += 1
            else:
                unchanged += 1
        return staged, FileReport(str(path), len(assignments), new, updated, unchanged)


def _same_float(a: object, b: object) -> bool:
    if a is None or b is None or pd.isna(a) or pd.isna(b):
        return (a is None or pd.isna(a)) and (b is None or pd.isna(b))
    return float(a) == float(b)


class _AtomicGroup:
    """Temporary paths for several targets, renamed onto them together on success."""

    def __init__(self, targets: Sequence[Path]) -> None:
        self.targets = list(targets)
        self._ctx = [atomic_path(t) for t in self.targets]

    def __enter__(self) -> list[Path]:
        self._entered = []
        for c in self._ctx:
            self._entered.append(c.__enter__())
        return self._entered

    def __exit__(self, *exc: object) -> None:
        # atomic_path renames on a clean exit and removes its temporary file on an error; exiting
        # the contexts in order makes the renames follow the targets' order.
        for c in self._ctx:
            c.__exit__(*exc)
