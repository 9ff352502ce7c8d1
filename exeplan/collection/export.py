"""Export the corpus and its labels as a shareable dataset, with a data card.

What is exported (one file per table, Parquet, JSON Lines or CSV):

- ``instructions``, ``sentences``, ``mes_answers``: the corpus store's tables, plus each instruction's
  AMT status and quality-control flags (so that users can filter as they see fit);
- ``workers``: the per-worker quality summary;
- ``gold_instructions``, ``gold_units``, ``gold_mes_answers``, ``gold_workers``: the simulated crowd's
  gold labels, where ``WORKSPACE/crowd/gold_*.parquet`` exist;
- ``labels``: the labels people made (``WORKSPACE/store/labels.parquet``), if present.

Privacy: every ``worker_id`` column becomes ``worker_hash``, an HMAC-SHA256 of the ID under a salt
that is created once per workspace (``WORKSPACE/store/worker_id_salt``, never exported), so hashes
are stable across exports but cannot be reversed by anyone without the salt. E-mail addresses and
phone numbers in free text are replaced by ``[email]`` and ``[phone]``.

The data card ``README.md`` has a Hugging Face YAML header (``configs`` point at the exported files)
and the sections of Datasheets for Datasets (Gebru et al.), with numbers computed from the data.

Examples
--------
>>> scrub("mail me at jane.doe@example.com or call +1 (555) 123-4567, drill 2.5 mm deep")
'mail me at [email] or call [phone], drill 2.5 mm deep'
>>> WorkerHasher(b"salt").hash("A1B2C3D4E5F6G7")
'w_b465ecb994d54f8d'
"""

from __future__ import annotations

import hashlib
import hmac
import json
import re
import secrets
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, Literal

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan import __version__
from exeplan.collection.quality import REJECT_FLAGS
from exeplan.collection.store import CorpusStore
from exeplan.spreadsheet import escape_frame
from exeplan.workspace import Workspace, atomic_open, atomic_path, atomic_write_bytes, atomic_write_text

Format = Literal["parquet", "jsonl", "csv"]
FORMATS: Final[tuple[str, ...]] = ("parquet", "jsonl", "csv")
SALT_FILE: Final = "worker_id_salt"
GOLD_TABLES: Final[tuple[str, ...]] = ("gold_instructions", "gold_units", "gold_mes_answers", "gold_workers")
#: Free-text columns that are scrubbed of e-mail addresses and phone numbers.
TEXT_COLUMNS: Final[frozenset[str]] = frozenset({"text"})

_EMAIL: Final = re.compile(r"[A-Za-z0-9._%+-]+@[A-Za-z0-9-]+(?:\.[A-Za-z0-9-]+)*\.[A-Za-z]{2,}")
# A phone number: an optional +, then at least 9 digits with the usual separators between them
# (spaces, dots, dashes, brackets). Sizes like "2.5 mm" or "3 x 4" have far fewer digits.
_PHONE: Final = re.compile(r"(?<![\w.])\+?\(?\d(?:[\s().-]{0,2}\d){8,14}(?![\w])")


def scrub(text: str) -> str:
    """``text`` with e-mail addresses and phone numbers replaced by ``[email]`` and ``[phone]``."""
    return _PHONE.sub("[phone]", _EMAIL.sub("[email]", text))


@dataclass(frozen=True, slots=True)
class WorkerHasher:
    """Salted, keyed hashes of worker IDs (HMAC-SHA256, first 16 hex digits, prefixed ``w_``)."""

    salt: bytes

    def hash(self, worker_id: str) -> str:
        return "w_" + hmac.new(self.salt, worker_id.encode(), hashlib.sha256).hexdigest()[:16]

    @classmethod
    def of_workspace(cls, workspace: Workspace) -> WorkerHasher:
        """The workspace's hasher; its salt is created (with :mod:`secrets`) on first use."""
        path = workspace.store / SALT_FILE
        if not path.exists():
            # The salt must be unpredictable (a seeded generator would let anyone with the seed
            # reverse the hashes by trying IDs), so it comes from the OS, not from the run's seed.
            atomic_write_text(path, secrets.token_hex(32) + "\n")
            path.chmod(0o600)
        return cls(bytes.fromhex(path.read_text().strip()))


@dataclass(frozen=True, slots=True)
class ExportResult:
    """What :func:`export_dataset` wrote: the folder, the files and each table's row count."""

    out: Path
    files: tuple[Path, ...]
    counts: Mapping[str, int] = field(default_factory=dict)


def _anonymise(df: pd.DataFrame, hasher: WorkerHasher) -> pd.DataFrame:
    df = df.copy()
    if "worker_id" in df:
        pos = list(df.columns).index("worker_id")
        hashed = [None if pd.isna(w) else hasher.hash(str(w)) for w in df.pop("worker_id")]
        df.insert(pos, "worker_hash", hashed)
    for col in TEXT_COLUMNS & set(df.columns):
        df[col] = [v if not isinstance(v, str) else scrub(v) for v in df[col]]
    return df


def corpus_tables(workspace: Workspace) -> dict[str, pd.DataFrame]:
    """The tables to export, before anonymisation (store tables, gold where present, labels)."""
    store = CorpusStore(workspace)
    version = store.snapshot()  # every table from one committed version
    assignments, flags, instructions = (store.table(n, version) for n in ("assignments", "qc_flags",
                                                                          "instructions"))
    per = flags.groupby("assignment_id")["flag"].agg(lambda f: sorted(set(f))).to_dict()
    status = dict(zip(assignments["assignment_id"], assignments["status"], strict=True))
    instructions["status"] = [status.get(i) for i in instructions["instruction_id"]]
    instructions["qc_flags"] = [per.get(i, []) for i in instructions["instruction_id"]]
    instructions["rejecting_flag"] = [bool(set(f) & REJECT_FLAGS) for f in instructions["qc_flags"]]
    tables = {"instructions": instructions, "sentences": store.table("sentences", version),
              "mes_answers": store.table("mes_answers", version), "workers": store.table("workers", version)}
    for name in GOLD_TABLES:
        p = workspace.root / "crowd" / f"{name}.parquet"
        if p.exists():
            tables[name] = pd.read_parquet(p)
    labels = workspace.root / "store" / "labels.parquet"
    if labels.exists():
        tables["labels"] = pd.read_parquet(labels)
    return tables


#: Workspace folders an export must never write into (``store/`` would be overwritten with the
#: anonymised tables, losing every worker ID; the others hold inputs and models).
PROTECTED_FOLDERS: Final[tuple[str, ...]] = ("store", "crowd", "models", "cache", "hits", "mlartifacts")


class ExportTargetError(ValueError):
    """An ``--out`` the export refuses: inside the workspace's data, a file, or not writable."""


def check_export_target(workspace: Workspace, out: str | Path) -> Path:
    """The export folder ``out``, created, after checking it is a place an export may write.

    Refused (:class:`ExportTargetError`, one line naming the path): the workspace root itself, a
    folder in or under one of :data:`PROTECTED_FOLDERS` (symbolic links followed), an existing
    regular file (or a path under one), and a folder that cannot be created or written to.

    >>> import tempfile, pathlib
    >>> ws = Workspace(pathlib.Path(tempfile.mkdtemp()))
    >>> check_export_target(ws, ws.root / "store" / "x")
    Traceback (most recent call last):
    ...
    exeplan.collection.export.ExportTargetError: --out ... is inside the workspace's store/ folder; ...
    """
    given = Path(out).expanduser()
    target = given.resolve()
    root = workspace.root.resolve()
    if target == root:
        raise ExportTargetError(f"--out {given} is the workspace {root} itself; export into a folder of its "
                                "own (default: WORKSPACE/export)")
    for name in PROTECTED_FOLDERS:
        folder = (root / name).resolve()
        if target == folder or folder in target.parents:
            raise ExportTargetError(f"--out {given} is inside the workspace's {name}/ folder; the export would "
                                    f"overwrite its data: choose another folder (default: {root / 'export'})")
    existing = next(p for p in (target, *target.parents) if p.exists())
    if not existing.is_dir():
        raise ExportTargetError(f"--out {given}: {existing} is a file, not a folder; give a folder to "
                                "export into")
    try:
        target.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=target):
            pass  # can files be created here? (os.access alone is wrong for root and read-only mounts)
    except OSError as e:
        raise ExportTargetError(f"--out {given} is not writable: {e.strerror or e}") from None
    return target


def _jsonable(v: object) -> object:
    if isinstance(v, np.ndarray):
        return [_jsonable(x) for x in v.tolist()]
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    if isinstance(v, pd.Timestamp):
        return v.isoformat()
    if isinstance(v, float) and np.isnan(v):
        return None
    if v is pd.NA or v is pd.NaT:
        return None
    if isinstance(v, np.generic):
        return v.item()
    return v


def _write_table(df: pd.DataFrame, path: Path, fmt: str) -> None:
    if fmt == "parquet":
        table = pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(None)
        with atomic_path(path) as tmp:
            pq.write_table(table, tmp, compression="zstd")
        return
    records = [{k: _jsonable(v) for k, v in r.items()} for r in df.to_dict("records")]
    if fmt == "jsonl":
        text = "".join(json.dumps(r, ensure_ascii=False) + "\n" for r in records)
        atomic_write_bytes(path, text.encode("utf-8"))
        return
    # CSV: lists and objects as JSON, so that they survive the round trip; cells a spreadsheet would
    # run as formulas escaped (exeplan.spreadsheet), since people open this file in one.
    flat = pd.DataFrame([{k: json.dumps(v, ensure_ascii=False) if isinstance(v, list | dict) else v
                          for k, v in r.items()} for r in records], columns=df.columns)
    with atomic_open(path, "w", newline="") as fh:
        # CRLF (RFC 4180) also makes the writer quote a lone carriage return inside a value.
        escape_frame(flat).to_csv(fh, index=False, lineterminator="\r\n")


def export_dataset(workspace: Workspace | str | Path, out: str | Path | None = None,
                   fmt: Format = "parquet") -> ExportResult:
    """Export the corpus, its labels and the data card into ``out`` (default ``WORKSPACE/export``).

    Parameters
    ----------
    workspace : Workspace or path
    out : path, optional
        Checked first by :func:`check_export_target` (raises :class:`ExportTargetError`).
    fmt : {"parquet", "jsonl", "csv"}

    Returns
    -------
    ExportResult
    """
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
    out = check_export_target(ws, out) if out is not None else ws.export
    hasher = WorkerHasher.of_workspace(ws)
    raw = corpus_tables(ws)
    tables = {name: _anonymise(df, hasher) for name, df in raw.items()}
    files = []
    for name, df in tables.items():
        path = out / f"{name}.{fmt}"
        _write_table(df, path, fmt)
        files.append(path)
    card = data_card(ws, raw, tables, fmt)
    files.append(atomic_write_text(out / "README.md", card))
    return ExportResult(out=out, files=tuple(files), counts={n: len(t) for n, t in tables.items()})


# --- the data card ----------------------------------------------------------------------------------

def _size_category(n: int) -> str:
    for limit, name in ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"),
                        (1_000_000, "100K<n<1M")):
        if n < limit:
            return name
    return "n>1M"


def _md_table(rows: list[tuple[object, ...]], header: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _counts(series: pd.Series) -> list[tuple[object, ...]]:
    vc = series.value_counts(dropna=False)
    total = int(vc.sum())
    return [(k, int(v), f"{v / total:.1%}") for k, v in vc.items()]


def _money(x: float) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"${x:.2f}"


def data_card(workspace: Workspace, raw: Mapping[str, pd.DataFrame], tables: Mapping[str, pd.DataFrame],
              fmt: str) -> str:
    """The data card (README.md) of an export: HF YAML header and Datasheets sections."""
    store = CorpusStore(workspace)
    a = store.table("assignments")
    flags = store.table("qc_flags")
    instructions, sentences, mes = raw["instructions"], raw["sentences"], raw["mes_answers"]
    workers = raw["workers"]
    simulated = any(name in raw for name in GOLD_TABLES)
    creators = "machine-generated" if simulated else "crowdsourced"
    n_main = len(instructions) + len(mes)

    yaml = ["---", "language:", "- en", "license: cc-by-4.0",
            f"pretty_name: exePlan robot instructions{' (simulated crowd)' if simulated else ''}",
            "annotations_creators:", f"- {creators}", "language_creators:", f"- {creators}",
            "multilinguality:", "- monolingual", "size_categories:", f"- {_size_category(n_main)}",
            "source_datasets:", "- original", "task_categories:", "- text-classification",
            "- text-generation", "task_ids:", "- multi-class-classification", "tags:", "- robotics",
            "- instruction-following", "- crowdsourcing", "- amazon-mechanical-turk", "configs:"]
    for i, name in enumerate(tables):
        yaml += [f"- config_name: {name}", "  data_files:", "  - split: train", f"    path: {name}.{fmt}"]
        if i == 0:
            yaml.append("  default: true")
    yaml.append("---")

    plan = a[a["question_type"] == "plan"]
    mes_a = a[a["question_type"] == "mes"]
    secs = a["work_time_s"].astype(float)
    total_hours = secs.sum() / 3600
    pay_overall = a["reward_usd"].sum() / total_hours if total_hours else float("nan")
    pay_workers = workers["hourly_pay_usd"].dropna()
    rewards = a.groupby("question_type")["reward_usd"].agg(["min", "max", "count"])
    times = a.groupby("question_type")["work_time_s"].agg(["median", "mean"])
    when = a["submit_time"].dropna()
    reject_share = (flags[flags["flag"].isin(REJECT_FLAGS)]["assignment_id"].nunique() / len(a)) if len(a) else 0
    n_sent = len(sentences)

    parts = ["\n".join(yaml), "",
             f"# exePlan robot instructions{' (simulated crowd)' if simulated else ''}", "",
             "Natural-language instructions for an industrial robot (drill a hole, clean a spot, install a "
             "screw at one of three spots of a board), collected with the two Amazon Mechanical Turk HITs of "
             "Liu & Zhang, *Generating machine-executable plans from end-user's natural-language "
             f"instructions*, and exported by exeplan {__version__}.", ""]
    if simulated:
        parts += ["> **Simulated data.** These answers were written by exeplan's simulated crowd (a "
                  "population of workers with their own habits, including spammers) and went through the "
                  "same ingest as real AMT batch results. Report results on it as \"on the simulated crowd\".",
                  ""]
    parts += ["## Motivation", "",
              "The corpus trains and evaluates systems that turn end users' instructions into "
              "machine-executable robot plans: sentence-level sub-goal classification (DrillHole, CleanSpot, "
              "InstallScrew, Other), plan (task) identification and the extraction of the method execution "
              "specification (MES: location, actions, tool, requirement, precondition). It was made to "
              "reproduce the paper's evaluation; there is no public copy of the paper's own corpus.", "",
              "## Composition", "",
              _md_table([("instructions (plan-level answers)", len(instructions)),
                         ("sentences of the instructions", n_sent),
                         ("MES answers (one per MES type and assignment)", len(mes)),
                         ("assignments (all HITs)", len(a)), ("workers", len(workers))],
                        ("table", "rows")), ""]
    if len(instructions):
        by = instructions.groupby(["task", "spot"], dropna=False).size().reset_index(name="n")
        parts += ["Instructions per task and spot:", "",
                  _md_table([(t, s, n) for t, s, n in by.itertuples(index=False)], ("task", "spot", "n")), "",
                  f"Sentences per instruction: mean {n_sent / len(instructions):.2f}; characters per "
                  f"instruction: median {int(instructions['text'].str.len().median())}.", ""]
    if len(mes):
        parts += ["MES answers per sub-goal and type:", "",
                  _md_table([(g, t, n) for (g, t), n in mes.groupby(["subgoal", "mes_type"], dropna=False)
                             .size().items()], ("subgoal", "mes_type", "n")), ""]
    parts += ["### Labels", ""]
    if "gold_units" in raw:
        parts += ["Gold clause labels (`gold_units`, written by the simulator):", "",
                  _md_table(_counts(raw["gold_units"]["label"]), ("label", "units", "share")), ""]
    if "gold_instructions" in raw:
        g = raw["gold_instructions"]
        parts += ["Gold plan type (`gold_instructions.task`):", "",
                  _md_table(_counts(g["task"]), ("task", "instructions", "share")), ""]
        if "is_spam" in g:
            parts += [f"Spam instructions by construction: {int(g['is_spam'].sum())} of {len(g)}.", ""]
    if "gold_workers" in raw:
        gw = raw["gold_workers"]
        parts += [f"Spammers among the workers (gold): {int(gw['is_spammer'].sum())} of {len(gw)}.", ""]
    if "labels" in raw and "label" in raw["labels"]:
        parts += ["Labels made by people (`labels`):", "",
                  _md_table(_counts(raw["labels"]["label"]), ("label", "units", "share")), ""]
    if not any(n in raw for n in (*GOLD_TABLES, "labels")):
        parts += ["No labels are included in this export.", ""]
    per_flag = flags.groupby("flag")["assignment_id"].nunique().sort_values(ascending=False)
    parts += ["Quality-control flags (an assignment may have several; share of all assignments):", "",
              _md_table([(f, int(n), f"{n / len(a):.1%}", "reject" if f in REJECT_FLAGS else "warn")
                         for f, n in per_flag.items()], ("flag", "assignments", "share", "severity")), "",
              "## Collection process", "",
              "Two HIT types: plan level (\"For instructing a robot to perform the task '<task> at the <spot> "
              "spot', please give your step-by-step instructions\", one batch row per task x spot) and MES "
              "level (the five MES types for one sub-goal). "
              f"{len(plan)} plan-level and {len(mes_a)} MES-level assignments"
              + (f", submitted {when.min():%Y-%m-%d} to {when.max():%Y-%m-%d}" if len(when) else "") + ".", "",
              _md_table([(q, _money(r["min"]) + ("" if r["min"] == r["max"] else f" to {_money(r['max'])}"),
                          int(r["count"]), f"{times.loc[q, 'median']:.0f} s", f"{times.loc[q, 'mean']:.0f} s")
                         for q, r in rewards.iterrows()],
                        ("question type", "reward", "assignments", "median time", "mean time")), "",
              f"Effective pay: {_money(pay_overall)} per hour over all assignments (total reward "
              f"{_money(float(a['reward_usd'].sum()))} for {total_hours:.1f} hours of work); per worker, median "
              f"{_money(float(pay_workers.median()) if len(pay_workers) else float('nan'))} per hour. "
              f"Median time per assignment: {secs.median():.0f} s.", "",
              "Statuses: " + ", ".join(f"{k} {v}" for k, v in a["status"].value_counts().items()) + ".", "",
              "## Preprocessing and labelling", "",
              "Batch-results CSVs were ingested with `exeplan collection ingest` (validation of every row, "
              "assignments keyed by AssignmentId). HTML in answers was reduced to plain text; answers longer "
              "than 20,000 characters were kept out of the corpus. Instructions were split into sentences at "
              "., ! or ? followed by white space, and at line breaks. Quality control flagged "
              f"{reject_share:.1%} of the assignments with a rejecting flag (rushed, i.e. too fast with a low "
              "approval rate; empty, gibberish, off "
              "topic, copied prompt, near duplicate, oversized); flagged rows are kept and marked "
              "(`instructions.qc_flags`, `rejecting_flag`), not removed. "
              + ("Gold labels come from the simulator, which knows what each generated clause says. "
                 if simulated else "")
              + ("Human labels (`labels`) were made in exeplan's annotation tool. " if "labels" in raw else ""),
              "",
              "Privacy: worker IDs are replaced by salted HMAC-SHA256 hashes (`worker_hash`, stable within "
              "this workspace); e-mail addresses and phone numbers in free text are replaced by `[email]` and "
              "`[phone]`.", "",
              "## Uses", "",
              "Training and evaluating sub-goal classifiers, plan identification and MES extraction for "
              "instruction-to-plan systems; studying crowd quality control. Not suitable for judging "
              "real workers, and (being about one robot workcell) not a general instruction corpus.", "",
              "## Distribution", "",
              f"Files: {', '.join(f'`{n}.{fmt}`' for n in tables)}. License: CC BY 4.0.", "",
              "## Maintenance", "",
              "Regenerate with `exeplan export --format " + fmt + "` from the workspace's store; the "
              "exeplan project maintains the code. Re-exports from the same workspace keep the same worker "
              "hashes.", ""]
    return "\n".join(parts)
