"""Export the corpus and its labels as a shareable dataset, Hugging Face and Croissant ready.

Layout of an export folder (one subfolder per config, one file per split; Parquet, JSON Lines or CSV)::

    README.md               the data card: YAML header (huggingface_hub.DatasetCardData) and Datasheets sections
    croissant.json          the Croissant description (mlcroissant)
    instructions/train.parquet
    gold_instructions/train.parquet, validation.parquet, test.parquet
    ...

The configs (columns, label classes and the field dictionary: :mod:`exeplan.collection.export_schema`):

- ``instructions``, ``sentences``, ``mes_answers``: the corpus store's tables, plus each instruction's
  AMT status and quality-control flags (so that users can filter as they see fit);
- ``workers``: the per-worker quality summary;
- ``gold_instructions``: instruction-level gold with the text and its ``world`` (nested): ``train`` from
  the crowd (the simulated crowd's gold, where ``WORKSPACE/crowd/gold_instructions.parquet`` exists),
  ``validation`` and ``test`` from the volunteers' dev and lab sets (:mod:`exeplan.collection.volunteers`);
- ``gold_units``, ``gold_mes_answers``, ``gold_workers``: the simulated crowd's gold labels, where
  ``WORKSPACE/crowd/gold_*.parquet`` exist;
- ``labels``: the labels people made (``WORKSPACE/store/labels.parquet``), if present.

``datasets.load_dataset(folder, config)`` loads a config with its features (``ClassLabel`` for labels) and
splits; ``pyarrow.dataset.dataset(folder / config, format=...)`` reads all of a config's splits, and a
union of those (``pyarrow.dataset.dataset([...])``, the card's snippet) the whole folder: a column name has
one type across the configs, so their schemas unify.

Privacy: every ``worker_id`` column becomes ``worker_hash``, an HMAC-SHA256 of the ID under a salt
that is created once per workspace (``WORKSPACE/store/worker_id_salt``, never exported), so hashes
are stable across exports but cannot be reversed by anyone without the salt. E-mail addresses and
phone numbers in free text are replaced by ``[email]`` and ``[phone]``.

The card and the Croissant file need the ``export`` extra (``datasets``, ``huggingface_hub``,
``mlcroissant``); nothing is fetched from the network.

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
from datetime import datetime
from functools import cache
from pathlib import Path
from typing import Any, Final, Literal

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan.collection.datacard import data_card, dataset_croissant
from exeplan.collection.export_schema import CONFIGS, GOLD_TABLES, SPLITS
from exeplan.collection.hub import SplitFile
from exeplan.collection.quality import REJECT_FLAGS
from exeplan.collection.store import CorpusStore
from exeplan.extras import require
from exeplan.spreadsheet import escape_frame
from exeplan.vocabulary import SPOTS
from exeplan.workspace import Workspace, atomic_open, atomic_path, atomic_write_bytes, atomic_write_text
from exeplan.world import World

Format = Literal["parquet", "jsonl", "csv"]
FORMATS: Final[tuple[str, ...]] = ("parquet", "jsonl", "csv")
SALT_FILE: Final = "worker_id_salt"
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
    """What :func:`export_dataset` wrote: the folder, the files, each config's rows and its splits' rows."""

    out: Path
    files: tuple[Path, ...]
    counts: Mapping[str, int] = field(default_factory=dict)
    splits: Mapping[str, Mapping[str, int]] = field(default_factory=dict)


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


def _goal(goal: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """A gold ``goal`` (``{"spots": {spot: {attr: bool}}}``) as the export's struct: every spot, null where
    nothing is asked of it, and null states where the goal says nothing of them."""
    if goal is None:
        return None
    spots = goal.get("spots") or {}
    return {s: ({a: spots[s].get(a) for a in ("dirty", "hole", "screw")} if s in spots else None) for s in SPOTS}


def _triples(mes: Any) -> list[dict[str, str]]:
    return [{"subgoal": str(m[0]), "type": str(m[1]), "value": str(m[2])} for m in (mes if mes is not None else [])]


@cache
def _volunteer_rows() -> dict[str, tuple[dict[str, Any], ...]]:
    from exeplan.collection.volunteers import read_split, writer_kinds

    kinds = writer_kinds()
    return {split: tuple({"instruction_id": str(r["id"]), "source": "volunteers", "writer": r["writer"],
                          "writer_kind": kinds.get(r["writer"]), "task": r["gold"]["task"],
                          "spot": (r.get("prompt") or {}).get("location"), "text": scrub(r["text"]),
                          "world": World.from_json(r.get("world")).to_json(), "subgoals": list(r["gold"]["subgoals"]),
                          "mes": _triples(r["gold"].get("mes")), "goal": _goal(r["gold"].get("goal")),
                          "is_spam": False} for r in read_split(name))
            for split, name in (("validation", "dev"), ("test", "lab"))}


def volunteer_rows() -> dict[str, list[dict[str, Any]]]:
    """The volunteers' dev and lab sets as ``gold_instructions`` rows (``validation``, ``test``); package
    data, so made once per process (fresh copies returned)."""
    return {split: json.loads(json.dumps(rows)) for split, rows in _volunteer_rows().items()}


def gold_instruction_rows(raw: Mapping[str, pd.DataFrame], hasher: WorkerHasher) -> dict[str, list[dict[str, Any]]]:
    """The ``gold_instructions`` config's rows per split: the crowd's gold in ``train`` (where the workspace
    has it), the volunteers' dev set in ``validation`` and their lab set in ``test``."""
    from exeplan.collection.crowd.scenarios import goal_of

    out: dict[str, list[dict[str, Any]]] = {}
    if "gold_instructions" in raw:
        texts = dict(zip(raw["instructions"]["instruction_id"], raw["instructions"]["text"], strict=True))
        rows = []
        for r in raw["gold_instructions"].itertuples(index=False):
            subgoals = [str(x) for x in r.subgoals]
            text = texts.get(r.assignment_id)
            rows.append({"instruction_id": r.assignment_id, "source": "crowd", "writer": hasher.hash(str(r.worker_id)),
                         "writer_kind": "crowd worker", "task": r.task, "spot": r.spot,
                         "text": scrub(text) if isinstance(text, str) else None,
                         "world": World.from_json(json.loads(r.world_json)).to_json(), "subgoals": subgoals,
                         "mes": _triples(r.mes), "goal": None if r.is_spam else _goal(goal_of(subgoals, r.spot)),
                         "is_spam": bool(r.is_spam)})
        out["train"] = rows
    out.update(volunteer_rows())
    return out


def _arrow(df: pd.DataFrame | list[dict[str, Any]], config: str) -> pa.Table:
    """Rows as the config's Arrow table: its columns, in its order, with its types."""
    schema = CONFIGS[config]
    if isinstance(df, list):
        return pa.Table.from_pylist(df, schema=schema)
    frame = df.copy()
    for f in schema:
        if f.name not in frame:  # a table from an earlier release, without a newer column: null
            frame[f.name] = None
        elif pa.types.is_list(f.type):  # list columns as Python lists (pandas holds NumPy arrays or lists)
            frame[f.name] = [None if v is None else list(v) for v in frame[f.name]]
    return pa.Table.from_pandas(frame[schema.names], schema=schema, preserve_index=False).replace_schema_metadata(None)


def config_tables(raw: Mapping[str, pd.DataFrame], hasher: WorkerHasher) -> dict[str, dict[str, pa.Table]]:
    """Every config's split tables, anonymised and in the export's schemas (configs in the card's order)."""
    out: dict[str, dict[str, pa.Table]] = {}
    for name in CONFIGS:
        if name == "gold_instructions":
            out[name] = {split: _arrow(rows, name) for split, rows in gold_instruction_rows(raw, hasher).items()}
        elif name in raw:
            out[name] = {"train": _arrow(_anonymise(raw[name], hasher), name)}
    return out


def _json_default(v: object) -> object:
    if isinstance(v, datetime):
        return v.isoformat()
    raise TypeError(f"cannot write {type(v).__name__} as JSON")


def _write_table(table: pa.Table, path: Path, fmt: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if fmt == "parquet":
        with atomic_path(path) as tmp:
            pq.write_table(table, tmp, compression="zstd")
        return
    records = table.to_pylist()
    if fmt == "jsonl":  # lists and structs (the world) as JSON arrays and objects
        text = "".join(json.dumps(r, ensure_ascii=False, default=_json_default) + "\n" for r in records)
        atomic_write_bytes(path, text.encode("utf-8"))
        return
    # CSV: lists and structs as JSON, so that they survive the round trip; cells a spreadsheet would
    # run as formulas escaped (exeplan.spreadsheet), since people open this file in one.
    flat = pd.DataFrame([{k: json.dumps(v, ensure_ascii=False, default=_json_default) if isinstance(v, list | dict)
                          else v for k, v in r.items()} for r in records], columns=table.column_names)
    with atomic_open(path, "w", newline="") as fh:
        # CRLF (RFC 4180) also makes the writer quote a lone carriage return inside a value.
        escape_frame(flat).to_csv(fh, index=False, lineterminator="\r\n")


def _remove_stale(out: Path, keep: set[Path]) -> None:
    """Remove what an earlier export into ``out`` wrote and this one does not: the flat files of the layout
    before configs had folders (``instructions.parquet``) and split files of another format or of a config
    not exported now. Only those names: anything else in the folder is the user's."""
    for config in CONFIGS:
        for fmt in FORMATS:
            candidates = [out / f"{config}.{fmt}", *(out / config / f"{s}.{fmt}" for s in SPLITS)]
            for path in candidates:
                if path not in keep and path.is_file():
                    path.unlink()
        folder = out / config
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()


def export_dataset(workspace: Workspace | str | Path, out: str | Path | None = None,
                   fmt: Format = "parquet", *, contact: str | None = None) -> ExportResult:
    """Export the corpus, its labels, the data card and the Croissant file into ``out``.

    Parameters
    ----------
    workspace : Workspace or path
    out : path, optional
        Default ``WORKSPACE/export``; checked first by :func:`check_export_target` (raises
        :class:`ExportTargetError`).
    fmt : {"parquet", "jsonl", "csv"}
    contact : str, optional
        Who answers questions about the data (the card's Contact section); default: the exeplan
        project's issue tracker.

    Returns
    -------
    ExportResult

    Raises
    ------
    exeplan.extras.ExtraMissing
        Without the ``export`` extra (the card and the Croissant file need it).
    """
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    require("export", what="the dataset export")

    ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
    out = check_export_target(ws, out) if out is not None else ws.export
    hasher = WorkerHasher.of_workspace(ws)
    raw = corpus_tables(ws)
    configs = config_tables(raw, hasher)
    paths = {(c, s): out / c / f"{s}.{fmt}" for c, splits in configs.items() for s in splits}
    _remove_stale(out, set(paths.values()))
    files: list[SplitFile] = []
    for (config, split), path in paths.items():
        _write_table(configs[config][split], path, fmt)
        files.append(SplitFile(config, split, path.relative_to(out).as_posix(), configs[config][split].num_rows,
                               path.stat().st_size))
    card = data_card(ws, raw, out, files, fmt, contact=contact)
    written = [*paths.values(), atomic_write_text(out / "README.md", card)]
    written.append(atomic_write_text(out / "croissant.json", json.dumps(
        dataset_croissant(ws, raw, files, fmt), indent=2, ensure_ascii=False) + "\n"))
    return ExportResult(out=out, files=tuple(written),
                        counts={c: sum(t.num_rows for t in splits.values()) for c, splits in configs.items()},
                        splits={c: {s: t.num_rows for s, t in splits.items()} for c, splits in configs.items()})
