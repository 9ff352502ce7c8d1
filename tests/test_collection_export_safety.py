"""Where an export may write (issue 18, point 2) and spreadsheet safety of the CSVs (point 8)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pandas as pd
import pytest
from amt_batches import plan_row, write_batch

from exeplan.cli import main
from exeplan.collection.export import export_dataset
from exeplan.collection.hits import write_hit_designs
from exeplan.collection.review import write_review
from exeplan.collection.store import CorpusStore
from exeplan.spreadsheet import escape_cell
from exeplan.workspace import Workspace

FIXTURES = Path(__file__).parent / "fixtures"
HYPERLINK = '=HYPERLINK("http://evil.example/?"&A1,"Click for the bonus")'
HOSTILE = {1: HYPERLINK, 2: "+cmd|' /C calc'!A0", 3: "-2+3+cmd|' /C calc'!A0", 4: "@SUM(1+1)*cmd|' /C calc'!A0",
           5: "\t=1+1", 6: "\r=1+1"}


@pytest.fixture
def ws(tmp_path: Path) -> Workspace:
    ws = Workspace(tmp_path / "ws")
    rows = [plan_row(i, f"W{i}", text) for i, text in HOSTILE.items()]
    rows.append(plan_row(7, "W7", "Drill a hole at the center, then clean it with the brush."))
    CorpusStore(ws).ingest([write_batch(tmp_path / "hostile.csv", rows)])
    return ws


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8-sig") as fh:
        return list(csv.DictReader(fh))


# --- point 2: --out ----------------------------------------------------------------------------------

@pytest.mark.parametrize("inside", ["store", "crowd", "models", "cache", "hits", "store/sub", "."])
def test_export_into_the_workspaces_data_is_refused(ws: Workspace, inside: str,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    store = CorpusStore(ws)
    before = {p: p.read_bytes() for p in ws.store.rglob("*") if p.is_file()}
    assert main(["export", "--workspace", str(ws.root), "--out", str(ws.root / inside)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    name = inside.split("/")[0]
    assert (f"inside the workspace's {name}/ folder" if name != "." else "is the workspace") in err
    assert {p: p.read_bytes() for p in ws.store.rglob("*") if p.is_file()} == before
    assert store.table("instructions")["worker_id"].notna().all()  # nothing anonymised in place


def test_a_symlink_into_the_store_is_refused(ws: Workspace, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    link = tmp_path / "looks-harmless"
    link.symlink_to(ws.store)
    assert main(["export", "--workspace", str(ws.root), "--out", str(link)]) == 2
    assert "inside the workspace's store/ folder" in capsys.readouterr().err


@pytest.mark.parametrize("under", [False, True])
def test_export_onto_a_regular_file_is_refused(ws: Workspace, tmp_path: Path, under: bool,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "notes.txt"
    target.write_text("keep me")
    out = target / "sub" if under else target
    assert main(["export", "--workspace", str(ws.root), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"{target} is a file, not a folder" in err
    assert target.read_text() == "keep me"


def test_export_onto_an_unwritable_path_is_refused(ws: Workspace, capsys: pytest.CaptureFixture[str]) -> None:
    # /sys refuses new entries even to root (a chmod'ed folder would not stop root).
    assert main(["export", "--workspace", str(ws.root), "--out", "/sys/exeplan-export"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "is not writable" in err and "Traceback" not in err


def test_the_default_and_an_outside_folder_still_work(ws: Workspace, tmp_path: Path) -> None:
    assert main(["export", "--workspace", str(ws.root)]) == 0
    assert (ws.export / "instructions" / "train.parquet").exists()
    assert main(["export", "--workspace", str(ws.root), "--out", str(tmp_path / "new" / "deep")]) == 0
    assert (tmp_path / "new" / "deep" / "README.md").exists()


# --- point 8: spreadsheet (CSV) injection --------------------------------------------------------------

def test_the_helper_escapes_what_owasp_lists_and_leaves_numbers() -> None:
    for text in HOSTILE.values():
        assert escape_cell(text) == "'" + text
    for text in ("-3", "+1.5", "-0.000123", "1e-5", "Drill a hole.", "", "a=b"):
        assert escape_cell(text) == text
    assert escape_cell(None) is None and escape_cell(-3.0) == -3.0


def test_csv_export_escapes_formulas_and_parquet_jsonl_keep_them(ws: Workspace, tmp_path: Path) -> None:
    for fmt in ("csv", "parquet", "jsonl"):
        export_dataset(ws, tmp_path / fmt, fmt=fmt)
    csv_texts = {r["text"] for r in read_csv(tmp_path / "csv" / "instructions" / "train.csv")}
    assert {"'" + t for t in HOSTILE.values()} <= csv_texts
    assert "Drill a hole at the center, then clean it with the brush." in csv_texts
    sentences = {r["text"] for r in read_csv(tmp_path / "csv" / "sentences" / "train.csv")}
    assert "'" + HYPERLINK in sentences and HYPERLINK not in sentences
    parquet = set(pd.read_parquet(tmp_path / "parquet" / "instructions" / "train.parquet")["text"])
    jsonl = {json.loads(line)["text"] for line in
             (tmp_path / "jsonl" / "instructions" / "train.jsonl").read_text(encoding="utf-8").splitlines()}
    assert set(HOSTILE.values()) <= parquet and set(HOSTILE.values()) <= jsonl
    # No cell of any exported CSV starts with a formula character unescaped (numbers aside).
    for path in (tmp_path / "csv").rglob("*.csv"):
        for row in read_csv(path):
            assert all(escape_cell(v) == v for v in row.values()), (path.name, row)


def test_the_review_file_escapes_answers(ws: Workspace, tmp_path: Path) -> None:
    out = tmp_path / "review.csv"
    write_review(CorpusStore(ws), out)
    answers = {r["Answer.instructions"] for r in read_csv(out)}
    assert "'" + HYPERLINK in answers and HYPERLINK not in answers
    assert all(r["Approve"] in ("X", "") for r in read_csv(out))  # what AMT reads is unchanged


def test_hit_batch_inputs_stay_verbatim_for_amt(tmp_path: Path) -> None:
    # AMT pastes these cells into the HIT page: they are machine input and are not escaped. The
    # designs' own values never start with a formula character.
    for path in write_hit_designs(tmp_path):
        if path.suffix == ".csv":
            for row in read_csv(path):
                assert all(escape_cell(v) == v for v in row.values())
