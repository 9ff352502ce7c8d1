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
        out = pd.read_parquet(root / "export" / "instructions" / "train.parquet").set_index("instruction_id")
        assert len(out) == len(texts)
        for row, text in zip(rows, texts, strict=True):
            assert out.loc[row["AssignmentId"], "text"] == text
            assert out.loc[row["AssignmentId"], "task"] == "install"


def test_the_simulated_crowd_round_trips(tmp_path: Path) -> None:
    """Every instruction the simulated crowd wrote, read back by pandas' own CSV parser, is exported."""
    import json

    from exeplan.collection.crowd import simulate_crowd

    ws = Workspace(tmp_path / "ws")
    simulate_crowd(ws, workers=40, seed=5, volunteers=0)
    files = sorted(ws.crowd.glob("plan_batch_*.csv"))
    expected: dict[str, str] = {}
    shapes = set()
    for f in files:
        df = pd.read_csv(f, dtype=str, keep_default_na=False, encoding="utf-8-sig")
        for _, r in df.iterrows():
            if "Answer.taskAnswers" in df and r["Answer.taskAnswers"]:
                shapes.add("task_answers")
                expected[r["AssignmentId"]] = json.loads(r["Answer.taskAnswers"])[0]["instructions"]
            else:
                shapes.add("flat")
                expected[r["AssignmentId"]] = r["Answer.instructions"]
    assert shapes == {"flat", "task_answers"}  # the crowd writes both answer shapes (CONTRACTS.md)
    CorpusStore(ws).ingest(sorted(ws.crowd.glob("*_batch_*.csv")))
    export_dataset(ws, tmp_path / "export")
    out = pd.read_parquet(tmp_path / "export" / "instructions" / "train.parquet").set_index("instruction_id")["text"]
    assert len(out) == len(expected) == 120
    assert {k: out[k] for k in expected} == {k: scrub(v) for k, v in expected.items()}
