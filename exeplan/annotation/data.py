"""The annotation stage's data: units of the store, their gold or human labels, the labels file.

- :func:`store_instructions` -- the store's instructions parsed into units (quality-flagged
  assignments left out).
- :func:`match_gold` -- labels for our units from the simulated crowd's ``gold_units`` (matched by
  instruction id and character overlap of the clause in its sentence, so that a clause cut a little
  differently -- "and then install a screw" vs "then install a screw" -- still finds its label).
- :func:`read_labels` / :func:`save_label` -- ``store/labels.parquet`` (``unit_key, text, label,
  annotator, time``), the labels a person made; every save rewrites the file atomically.
- :func:`formulas_in_mention_order` -- the formulas predicted unit labels ground; Table 3 itself is
  :func:`exeplan.metrics.formula_detection`, the one definition every stage scores with.

Examples
--------
>>> overlap((0, 10), (5, 20))
5
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan.annotation.parsing import ParsedInstruction, Parser, Unit
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import LABELS, SUBGOALS, formulas_of
from exeplan.workspace import Workspace, atomic_write_with

LABELS_SCHEMA = pa.schema([
    ("unit_key", pa.string()), ("text", pa.string()), ("label", pa.string()), ("annotator", pa.string()),
    ("time", pa.timestamp("us", tz="UTC")),
])


def overlap(a: tuple[int, int], b: tuple[int, int]) -> int:
    """Length of the overlap of two half-open character ranges."""
    return max(0, min(a[1], b[1]) - max(a[0], b[0]))


def flagged_assignments(workspace: Workspace) -> set[str]:
    """Assignment ids quality control would reject (empty if there is no ``qc_flags`` table).

    Only rejecting flags count (:data:`exeplan.collection.quality.REJECT_FLAGS`): a warning alone (a
    fast worker, a low approval rate) does not make an honest instruction spam.
    """
    from exeplan.collection.quality import REJECT_FLAGS
    from exeplan.collection.store import CorpusStore

    p = CorpusStore(workspace).path("qc_flags")  # through the store's pointer
    if not p.exists():
        return set()
    flags = pd.read_parquet(p, columns=["assignment_id", "flag"])
    return set(flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"].astype(str))


def store_instructions(workspace: Workspace, parser: Parser | None = None, *, drop_flagged: bool = True,
                       task: str | None = None) -> list[ParsedInstruction]:
    """The store's instructions parsed into units (``instruction_id`` as ids)."""
    from exeplan.collection.store import CorpusStore

    path = CorpusStore(workspace).path("instructions")  # through the store's pointer
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist: run the collection stage (simulate + ingest) first")
    df = pd.read_parquet(path)
    if drop_flagged:
        df = df[~df["instruction_id"].astype(str).isin(flagged_assignments(workspace))]
    if task is not None:
        df = df[df["task"] == task]
    parser = parser or Parser(workspace)
    return parser.parse_instructions(df["text"].astype(str).tolist(), df["instruction_id"].astype(str).tolist())


def match_gold(instructions: Sequence[ParsedInstruction], gold_units: pd.DataFrame,
               min_share: float = 0.5) -> dict[str, str]:
    """``{unit key: gold label}`` for the units that a gold unit covers.

    A unit takes the label of the gold unit (same instruction and sentence) with which it shares the
    most characters, if that covers at least ``min_share`` of the unit's non-space characters. When a
    unit covers two gold sub-goal units (the clause rule cut less than the generator), it is
    left out rather than given one of them.
    """
    by_sentence: dict[tuple[str, int], list[tuple[str, str]]] = {}
    for row in gold_units.sort_values(["assignment_id", "sentence_index", "unit_index"]).itertuples():
        by_sentence.setdefault((str(row.assignment_id), int(row.sentence_index)), []).append(
            (str(row.text), str(row.label)))
    out: dict[str, str] = {}
    for ins in instructions:
        sentences = split_sentences(ins.text)
        spans: dict[int, list[tuple[tuple[int, int], str]]] = {}
        for si, sent in enumerate(sentences):
            pos = 0
            for text, label in by_sentence.get((ins.instruction_id, si), []):
                k = sent.find(text, pos)
                if k < 0:
                    k = sent.find(text)
                if k < 0:
                    continue
                spans.setdefault(si, []).append(((k, k + len(text)), label))
                pos = k + len(text)
        for u in ins.units:
            mine = (u.start, u.start + len(u.text))
            cands = [(overlap(mine, g), lab) for g, lab in spans.get(u.sentence_index, [])]
            cands = [c for c in cands if c[0] > 0]
            if not cands:
                continue
            size = max(1, len(u.text.strip()))
            best = max(cands)
            sub = {lab for n, lab in cands if lab != "Other" and n >= 0.3 * min(size, n + 1)}
            if len(sub) > 1:
                continue
            if best[0] >= min_share * size:
                out[u.key] = best[1]
    return out


def read_gold_units(workspace: Workspace) -> pd.DataFrame:
    p = workspace.crowd / "gold_units.parquet"
    if not p.exists():
        raise FileNotFoundError(f"{p} does not exist: run the simulated crowd first")
    return pd.read_parquet(p)


# --- the labels file -------------------------------------------------------------------------------

#: The file of the unit labels people made, in the store's folder.
LABELS_FILE = "labels.parquet"


def labels_path(workspace: Workspace) -> Any:
    return workspace.store / LABELS_FILE


def read_labels(workspace: Workspace) -> pd.DataFrame:
    """``store/labels.parquet`` (empty with the right columns if absent); the latest label per unit wins."""
    p = labels_path(workspace)
    if not p.exists():
        return LABELS_SCHEMA.empty_table().to_pandas()
    return pq.read_table(p).to_pandas()


def write_labels(workspace: Workspace, df: pd.DataFrame) -> None:
    table = pa.Table.from_pandas(df[[f.name for f in LABELS_SCHEMA]], schema=LABELS_SCHEMA, preserve_index=False)
    atomic_write_with(labels_path(workspace), lambda p: pq.write_table(table, p))


def save_label(workspace: Workspace, unit_key: str, text: str, label: str, annotator: str,
               when: datetime | None = None) -> pd.DataFrame:
    """Add one answer and rewrite the file atomically (an interrupted session loses nothing saved)."""
    if label not in LABELS:
        raise ValueError(f"label must be one of {LABELS}, not {label!r}")
    df = read_labels(workspace)
    row = pd.DataFrame([{"unit_key": unit_key, "text": text, "label": label, "annotator": annotator,
                         "time": pd.Timestamp(when or datetime.now(UTC))}])
    df = pd.concat([df, row], ignore_index=True) if len(df) else row
    write_labels(workspace, df)
    return df


def remove_last_label(workspace: Workspace, unit_key: str) -> None:
    """Undo: drop the last answer for ``unit_key``."""
    df = read_labels(workspace)
    hits = np.flatnonzero(df["unit_key"].to_numpy() == unit_key)
    if len(hits):
        write_labels(workspace, df.drop(index=df.index[hits[-1]]).reset_index(drop=True))


def current_labels(workspace: Workspace) -> dict[str, str]:
    """``{unit_key: label}``, the latest answer per unit."""
    df = read_labels(workspace)
    return dict(zip(df["unit_key"].astype(str), df["label"].astype(str), strict=True))


# --- Table 3 ------------------------------------------------------------------------------------------

def mention_subgoals(units: Sequence[Unit], labels: Sequence[str]) -> list[str]:
    """The predicted sub-goals of an instruction's units in mention order (``Other`` dropped)."""
    return [lab for lab in labels if lab in SUBGOALS]


def formulas_in_mention_order(labels: Sequence[str]) -> list[str]:
    """Formulas grounded by the predicted unit labels of one instruction (transitions in mention order).

    >>> formulas_in_mention_order(["Other", "DrillHole", "DrillHole", "InstallScrew"])
    ['DrillHole', 'InstallScrew', 'tranDI']
    """
    # formulas_of skips consecutive repeats ("drill ... drill it slowly" is one step).
    return formulas_of(lab for lab in labels if lab in SUBGOALS)


def label_counts(labels: Mapping[str, str]) -> dict[str, int]:
    vals = list(labels.values())
    return {lab: vals.count(lab) for lab in LABELS}
