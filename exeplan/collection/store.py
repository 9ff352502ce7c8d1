"""The corpus store: Parquet tables in ``WORKSPACE/store/``, filled by ingesting AMT batch results.

Tables (schemas in :data:`SCHEMAS`, documented in docs/CONTRACTS.md):

- ``assignments`` (key ``assignment_id``): every assignment as ingested, the source of truth;
- ``instructions``, ``sentences``, ``mes_answers``: the corpus, derived from the assignments;
- ``qc_flags``, ``workers``: quality control (:mod:`exeplan.collection.quality`), derived too.

Ingesting is all-or-nothing per call: every file is read and validated first (and merged against
the stored assignments in memory); only then are the tables written, all of them as one commit of a
new store version (:mod:`exeplan.collection.versions`: the tables and a manifest in a new folder, then
one atomic rename of the ``CURRENT`` pointer). A failure or a crash at any point leaves the store at
its old version or its new one, never a mix; readers resolve the pointer once and read one version.
The previous version is kept for repair (:meth:`CorpusStore.repair`, ``exeplan collection verify
--repair``); older ones and stale temporaries are removed after the next commit. Tables are written
only when something changed, and deterministically, so ingesting a file twice leaves the store's bytes
as they were. A store in the flat layout of earlier releases (``store/<table>.parquet``) is read as it
is and migrated by its next ingest.

Examples
--------
>>> import tempfile, pathlib
>>> from exeplan.workspace import Workspace, file_lock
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
from collections.abc import Iterable, Mapping, Sequence
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, Literal

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan.collection.ingest import (
    MAX_FILE_BYTES,
    MAX_TEXT_CHARS,
    Assignment,
    IngestError,
    hash_content,
    plain_text,
    read_batch,
    same_line_ends,
)
from exeplan.collection.quality import REJECT_FLAGS, QualityControl, WorkerSummary, default_checks, prepare
from exeplan.collection.sentences import split_sentences
from exeplan.collection.versions import Hook, StoreError, Version, VersionedFolder
from exeplan.vocabulary import MES_TYPES
from exeplan.workspace import Workspace, file_lock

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
    #: The store was in the flat layout of earlier releases and is now versioned.
    migrated: bool = False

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
                     + ("" if self.written else " (store not rewritten)")
                     + (" (store migrated to the versioned layout)" if self.migrated else ""))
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
                  summary: WorkerSummary | None = None, *, max_chars: int = MAX_TEXT_CHARS,
                  ) -> dict[str, pd.DataFrame]:
    """The corpus and quality tables computed from the assignments table.

    Plan answers become ``instructions`` (plain text, see :func:`~exeplan.collection.ingest.plain_text`)
    and their ``sentences``; MES answers become ``mes_answers`` (one row per MES field present).
    An answer longer than ``max_chars`` stays out of the corpus, whole (never truncated); it stays in
    the assignments, and the default checks flag it ``oversized``
    (:class:`~exeplan.collection.quality.Oversized`, with the same cap).
    """
    instructions, sentences, mes = [], [], []
    for a in assignments.itertuples(index=False):
        answers = json.loads(a.answers_json)
        inputs = json.loads(a.inputs_json)
        if a.question_type == "plan":
            text = plain_text(answers.get("instructions", ""))
            if len(text) > max_chars:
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
                    if len(text) <= max_chars:
                        mes.append({"assignment_id": a.assignment_id, "worker_id": a.worker_id,
                                    "subgoal": inputs.get("subgoal") or None, "mes_type": mes_type,
                                    "text": text})
    data = prepare(assignments)
    flags = (qc or QualityControl()).fit_predict(data)
    workers = (summary or WorkerSummary()).fit(data, flags).summary_.reset_index()
    return {"instructions": _frame("instructions", instructions), "sentences": _frame("sentences", sentences),
            "mes_answers": _frame("mes_answers", mes), "qc_flags": _frame("qc_flags", flags),
            "workers": _frame("workers", workers)}


def _read_table(version: Version, name: str) -> pd.DataFrame:
    """Table ``name`` of ``version``; a file missing from a committed version raises FileNotFoundError."""
    p = version.path(name)
    if not p.exists():
        if version.name is not None:
            raise FileNotFoundError(f"{p}: missing from store version {version.name}")
        return _frame(name, [])
    return pq.read_table(p, schema=SCHEMAS[name]).to_pandas()


def _missing(child: pd.Series, parent: Iterable[object]) -> list[str]:
    return sorted(set(child.dropna().astype(str)) - {str(x) for x in parent})


def _listed(ids: Sequence[str], n: int = 3) -> str:
    return ", ".join(ids[:n]) + (f" and {len(ids) - n} more" if len(ids) > n else "")


def consistency_problems(tables: Mapping[str, pd.DataFrame]) -> list[str]:
    """What contradicts between the store's tables (empty: consistent).

    Every instruction is a plan assignment of the same worker; every sentence belongs to an
    instruction; every MES answer and flag to an assignment; the workers table lists exactly the
    assignments' workers with their assignment counts; keys are unique.
    """
    a, out = tables["assignments"], []
    for name, key in (("assignments", "assignment_id"), ("instructions", "instruction_id"),
                      ("sentences", "sentence_id"), ("workers", "worker_id")):
        dup = tables[name][key][tables[name][key].duplicated()].astype(str).tolist()
        if dup:
            out.append(f"{name}: {len(dup)} repeated {key} ({_listed(dup)})")
    plans = a[a["question_type"] == "plan"]
    worker_of = dict(zip(a["assignment_id"], a["worker_id"], strict=True))
    for name, key, parents, what in (
            ("instructions", "instruction_id", plans["assignment_id"], "plan-level assignment"),
            ("sentences", "instruction_id", tables["instructions"]["instruction_id"], "instruction"),
            ("mes_answers", "assignment_id", a.loc[a["question_type"] == "mes", "assignment_id"],
             "MES-level assignment"),
            ("qc_flags", "assignment_id", a["assignment_id"], "assignment")):
        orphans = _missing(tables[name][key], parents)
        if orphans:
            out.append(f"{name}: {len(orphans)} {key} without their {what} ({_listed(orphans)})")
    for name, key in (("instructions", "instruction_id"), ("mes_answers", "assignment_id")):
        t = tables[name]
        wrong = sorted({str(k) for k, w in zip(t[key], t["worker_id"], strict=True)
                        if k in worker_of and worker_of[k] != w})
        if wrong:
            out.append(f"{name}: {len(wrong)} rows name another worker than their assignment ({_listed(wrong)})")
    counts = a["worker_id"].value_counts()
    listed = dict(zip(tables["workers"]["worker_id"], tables["workers"]["n_assignments"], strict=True))
    if set(listed) != set(counts.index):
        gone, extra = sorted(set(counts.index) - set(listed)), sorted(set(listed) - set(counts.index))
        out.append(f"workers: {len(gone)} workers of the assignments missing, {len(extra)} listed without "
                   f"assignments ({_listed(gone + extra)})")
    else:
        off = sorted(w for w, n in listed.items() if int(n) != int(counts[w]))
        if off:
            out.append(f"workers: n_assignments disagrees with the assignments for {len(off)} workers "
                       f"({_listed(off)})")
    return out


def version_problems(version: Version) -> list[str]:
    """Everything wrong with one store version: its files against the manifest (sizes, checksums, row
    counts), unreadable tables, and the tables' consistency with each other."""
    out = version.problems()
    tables: dict[str, pd.DataFrame] = {}
    for name in SCHEMAS:
        try:
            tables[name] = _read_table(version, name)
        except (OSError, pa.ArrowException, ValueError) as e:
            out.append(f"{version.path(name)}: cannot be read as table {name!r} ({e})")
            continue
        if version.manifest is not None:
            rows = version.manifest["tables"].get(name, {}).get("rows")
            if rows is not None and rows != len(tables[name]):
                out.append(f"{version.path(name)}: {len(tables[name])} rows, the manifest says {rows}")
    if len(tables) == len(SCHEMAS):
        out += consistency_problems(tables)
    return list(dict.fromkeys(out))


@dataclass(frozen=True, slots=True)
class VerifyReport:
    """The outcome of :meth:`CorpusStore.verify` or :meth:`CorpusStore.repair`."""

    #: The version checked (None: the flat layout of earlier releases, or an unreadable pointer).
    version: str | None
    #: What was wrong (empty: the store is consistent).
    problems: tuple[str, ...]
    #: What the repair did (None: no repair was made or none worked).
    repaired: str | None = None
    #: What is still wrong after a repair.
    remaining: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        """Consistent now (from the start, or after a repair that worked)."""
        return not self.problems or (self.repaired is not None and not self.remaining)

    def summary(self) -> str:
        where = f"version {self.version}" if self.version else "the store (flat layout or no version)"
        if not self.problems:
            return f"{where}: consistent"
        lines = [f"{where}: {len(self.problems)} problems"] + [f"  {p}" for p in self.problems]
        if self.repaired:
            lines.append(f"repaired: {self.repaired}")
        lines += [f"still wrong: {p}" for p in self.remaining]
        return "\n".join(lines)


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
    max_answer_chars : int
        The longest answer (plain text) that enters the corpus tables; longer ones stay in the
        assignments and are flagged ``oversized`` (the default checks use the same cap).
    hook : callable, optional
        Called after each step of a commit (:data:`~exeplan.collection.versions.Hook`; tests inject
        crashes with it).
    """

    workspace: Workspace | str | Path
    qc: QualityControl | None = None
    summary: WorkerSummary | None = None
    max_answer_chars: int = MAX_TEXT_CHARS
    hook: Hook | None = field(default=None, repr=False)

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

    def versions(self) -> VersionedFolder:
        """The store's versioned folder (the ``CURRENT`` pointer and ``versions/``)."""
        return VersionedFolder(self.folder, tuple(SCHEMAS), hook=self.hook)

    def snapshot(self) -> Version:
        """The current version: read several tables from it to see one consistent store."""
        return self.versions().current()

    def path(self, name: str, version: Version | None = None) -> Path:
        """The Parquet file of table ``name`` in the current version (or in ``version``)."""
        if name not in SCHEMAS:
            raise KeyError(f"no table {name!r}; tables: {', '.join(SCHEMAS)}")
        return (version or self.snapshot()).path(name)

    def table(self, name: str, version: Version | None = None) -> pd.DataFrame:
        """Table ``name`` as a DataFrame (empty, with its columns, before the first ingest).

        Without ``version``, of the current version; should a writer have removed that version
        between resolving the pointer and reading (two commits in the meantime), it is read again.
        """
        if version is not None:
            return _read_table(version, name)
        try:
            return _read_table(self.snapshot(), name)
        except FileNotFoundError:
            return _read_table(self.snapshot(), name)

    def tables(self, names: Iterable[str] | None = None) -> dict[str, pd.DataFrame]:
        """Several tables of one version (all of them by default)."""
        version = self.snapshot()
        return {n: self.table(n, version) for n in (names or SCHEMAS)}

    def is_empty(self) -> bool:
        p = self.path("assignments")
        return not p.exists() or pq.ParquetFile(p).metadata.num_rows == 0

    # --- writing --------------------------------------------------------------------------------------

    def _write(self, tables: Mapping[str, pd.DataFrame]) -> Version:
        """Commit ``tables`` (all of them) as the store's new version."""
        def write(name: str, path: Path) -> None:
            table = pa.Table.from_pandas(tables[name][SCHEMAS[name].names], schema=SCHEMAS[name],
                                         preserve_index=False).replace_schema_metadata(None)
            # No pandas metadata and fixed options: the same rows give the same bytes.
            pq.write_table(table, path, compression="zstd", write_statistics=False)

        return self.versions().commit(write, rows={n: len(t) for n, t in tables.items()},
                                      info={"max_answer_chars": self.max_answer_chars})

    def _derive(self, assignments: pd.DataFrame) -> dict[str, pd.DataFrame]:
        """Every table, the derived ones computed from ``assignments`` with this store's settings."""
        qc = self.qc or QualityControl(default_checks(max_answer_chars=self.max_answer_chars))
        return {**derive_tables(assignments, qc, self.summary, max_chars=self.max_answer_chars),
                "assignments": assignments}

    def _locked(self) -> AbstractContextManager[None]:
        # One writer at a time (a CLI ingest and a dashboard, say): read, merge and write under an
        # exclusive lock so that neither overwrites the other's new rows. Readers need no lock, since
        # a version is switched by one rename.
        return file_lock(self.folder / ".lock")

    def rebuild(self) -> dict[str, int]:
        """Recompute the derived tables from the stored assignments; returns their row counts."""
        with self._locked():
            tables = self._derive(self.table("assignments"))
            self._write(tables)
        return {n: len(t) for n, t in tables.items() if n != "assignments"}

    # --- checking and repairing -----------------------------------------------------------------------

    def verify(self) -> VerifyReport:
        """Check the current version: its files against the manifest and the tables against each other."""
        folder = self.versions()
        try:
            version = folder.current()
        except StoreError as e:
            return VerifyReport(None, (str(e),))
        return VerifyReport(version.name, tuple(version_problems(version)))

    def repair(self) -> VerifyReport:
        """Verify, and repair an inconsistent store.

        With the current version's assignments intact (their checksum matches the manifest), the
        derived tables are rebuilt from them and committed as a new version: nothing is lost.
        Otherwise the newest older version that verifies is made current again (the ingests since
        must be repeated; the report says so). Returns the report of the check before the repair,
        with ``repaired`` saying what was done (None: nothing could be) and ``remaining`` what is
        still wrong.
        """
        with self._locked():
            before = self.verify()
            if before.ok:
                return before
            action = self._rebuild_from_intact() or self._roll_back(before.version)
            after = self.verify()
            return VerifyReport(before.version, before.problems, action if after.ok else None, after.problems)

    def _rebuild_from_intact(self) -> str | None:
        try:
            version = self.versions().current()
        except StoreError:
            return None
        if any(p.startswith(str(version.path("assignments"))) for p in version.problems()):
            return None
        try:
            assignments = _read_table(version, "assignments")
        except (OSError, pa.ArrowException, StoreError):
            return None
        if assignments["assignment_id"].duplicated().any():
            return None
        new = self._write(self._derive(assignments))
        where = f"version {version.name}" if version.name else "the flat layout"
        return (f"rebuilt the derived tables from the {len(assignments)} assignments of {where} "
                f"(now version {new.name})")

    def _roll_back(self, broken: str | None) -> str | None:
        folder = self.versions()
        for name in folder.committed():
            if name == broken:
                continue
            try:
                candidate = folder.open(name)
            except StoreError:
                continue
            if not version_problems(candidate):
                folder.point(name)
                return (f"rolled back to version {name}, the last good one; ingests after it are lost: "
                        "ingest their batch files again")
        return None

    def ingest(self, paths: Iterable[str | Path], *, on_error: OnError = "raise",
               progress: bool = False, max_file_bytes: int = MAX_FILE_BYTES) -> IngestReport:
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
        max_file_bytes : int
            The largest batch file read (larger ones are malformed files, refused unread).

        Returns
        -------
        IngestReport
        """
        with self._locked():
            return self._ingest([Path(p) for p in paths], on_error, progress, max_file_bytes)

    def _ingest(self, paths: list[Path], on_error: OnError, progress: bool, max_file_bytes: int,
                ) -> IngestReport:
        from tqdm.auto import tqdm

        stored = self.table("assignments")
        current: dict[str, dict[str, object]] = {r["assignment_id"]: r for r in stored.to_dict("records")}
        order = list(current)
        reports: list[FileReport] = []
        errors: list[str] = []
        for path in tqdm(paths, desc="ingest", unit="file", disable=not progress):
            try:
                batch = read_batch(path, max_bytes=max_file_bytes)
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
        # A store in the flat layout of earlier releases is migrated by its first ingest (its derived
        # tables rebuilt from the assignments, which also mends what a crash between renames left).
        migrate = not stored.empty and self.versions().pointer() is None
        if changed or migrate:
            assignments = _frame("assignments", [current[k] for k in order])
            if progress:
                print(f"quality control and corpus tables over {len(assignments)} assignments ...",
                      file=sys.stderr)
            tables = self._derive(assignments)
            self._write(tables)
        else:
            tables = self.tables()
            # What a crash after an earlier commit left behind goes now, even when nothing is written.
            self.versions().clean()
        flags = tables["qc_flags"]
        return IngestReport(
            files=tuple(reports), errors=tuple(errors), n_assignments=len(tables["assignments"]),
            n_instructions=len(tables["instructions"]), n_sentences=len(tables["sentences"]),
            n_mes_answers=len(tables["mes_answers"]), n_flags=len(flags),
            n_flagged_assignments=flags["assignment_id"].nunique(),
            n_rejecting=flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"].nunique(),
            n_workers=len(tables["workers"]),
            n_predicted_spammers=int((tables["workers"]["flag_rate"] >= self._spam_rate).sum()),
            written=changed or migrate, migrated=migrate)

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
            elif old["content_hash"] != a.content_hash and hash_content(_raw(old)) != a.content_hash:
                # (The second test: a hash stored by an earlier release, before line ends were
                # normalised, is computed again from the stored row.)
                raw_old = _raw(old)
                differ = sorted(k for k in set(raw_old) | set(a.raw)
                                if same_line_ends(raw_old.get(k, "")) != same_line_ends(a.raw.get(k, "")))
                raise IngestError(path, f"AssignmentId {a.assignment_id!r} is already stored (from "
                                        f"{old['batch_file']}, line {old['line']}) with different content "
                                        f"(columns {', '.join(differ[:5])} differ); AMT never changes an "
                                        "answer, so one of the files is not what AMT wrote",
                                  line=a.line, column="AssignmentId")
            elif (not _same_raw(old, rec) or old["status"] != rec["status"]
                  or not _same_float(old["lifetime_approval_rate"], rec["lifetime_approval_rate"])):
                # Status, approval rates or HIT extensions changed: take the newer values, keep the
                # provenance (file and line) of the first ingest.
                staged[a.assignment_id] = {**rec, "batch_file": old["batch_file"], "line": old["line"]}
                updated += 1
            else:
                unchanged += 1
        return staged, FileReport(str(path), len(assignments), new, updated, unchanged)


def _raw(rec: Mapping[str, object]) -> dict[str, str]:
    return json.loads(str(rec["raw_json"]))


def _same_raw(old: Mapping[str, object], new: Mapping[str, object]) -> bool:
    """The same row, line ends aside (a copy of a file saved with CRLF instead of LF is no update)."""
    if old["raw_json"] == new["raw_json"]:
        return True
    a, b = _raw(old), _raw(new)
    return a.keys() == b.keys() and all(same_line_ends(a[k]) == same_line_ends(b[k]) for k in a)


def _same_float(a: object, b: object) -> bool:
    if a is None or b is None or pd.isna(a) or pd.isna(b):
        return (a is None or pd.isna(a)) and (b is None or pd.isna(b))
    return float(a) == float(b)
