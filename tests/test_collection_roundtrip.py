"""Property: generated batch files -> ingest -> export round-trips every instruction text."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pandas as pd
from amt_batches import plan_row, write_batch
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from exeplan.collection.export import export_dataset, scrub
from exeplan.collection.store import CorpusStore
from exeplan.workspace import Workspace

# Any text a worker can type: letters of every script, punctuation, quotes, commas, line breaks
# (also lone CR), tabs; not "<" (HTML is turned into plain text, tested elsewhere) and no control
# characters or surrogates (a browser form cannot submit them).
_TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs", "Cc"), blacklist_characters="<")
                | st.sampled_from(["\n", "\r", "\t", "\"", ",", " ", "é", "✓"]), max_size=300)


@st.composite
def batches(draw: st.DrawFn) -> tuple[list[str], str, bool, bool]:
    texts = draw(st.lists(_TEXT, min_size=1, max_size=6))
    for t in texts:
        assume(scrub(t) == t)  # e-mails and phone numbers are scrubbed on export, by design
    return (texts, draw(st.sampled_from(["flat", "task_answers"])), draw(st.booleans()), draw(st.booleans()))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(batches())
def test_ingest_then_export_round_trips_every_instruction(batch: tuple[list[str], str, bool, bool]) -> None:
    texts, shape, bom, short = batch
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        rows = [plan_row(i, f"W{i % 3}", t, "install", "bottom-right") for i, t in enumerate(texts)]
        path = write_batch(root / "batch.csv", rows, shape=shape, bom=bom, short_rows=short)
        ws = Workspace(root / "ws")
        report = CorpusStore(ws).ingest([path])
        assert report.new == len(texts)
        export_dataset(ws, root / "export")
        out = pd.read_parquet(root / "export" / "instructions.parquet").set_index("instruction_id")
        assert len(out) == len(texts)
        for row, text in zip(rows, texts, strict=True):
            assert out.loc[row["AssignmentId"], "text"] == text
            assert out.loc[row["AssignmentId"], "task"] == "install"
