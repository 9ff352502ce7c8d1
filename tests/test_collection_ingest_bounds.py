"""Bounds on hostile ingest input (issue 18, point 4): file size, devices, binary files, answer length,
and line ends that differ from an ingested copy."""

from __future__ import annotations

import contextlib
import json
import os
import threading
from pathlib import Path

import pytest
from amt_batches import amt_row, plan_row, write_batch

from exeplan.cli import main
from exeplan.collection.ingest import IngestError, read_batch
from exeplan.collection.store import CorpusStore

FIXTURES = Path(__file__).parent / "fixtures"
FLAT = FIXTURES / "amt_plan_flat.csv"
MES_FIELDS = ("precon", "loc", "act", "tool", "req")


def store_bytes(store: CorpusStore) -> dict[str, bytes]:
    return {str(p.relative_to(store.folder)): p.read_bytes() for p in store.folder.rglob("*")
            if p.is_file() and p.name != ".lock"}


# --- the file -----------------------------------------------------------------------------------------

def test_dev_zero_is_refused_as_a_device() -> None:
    with pytest.raises(IngestError, match=r"^/dev/zero: a device, not a batch-results file"):
        read_batch("/dev/zero")


def test_a_huge_file_is_refused_unread(tmp_path: Path) -> None:
    huge = tmp_path / "huge.csv"
    with open(huge, "wb") as fh:
        fh.truncate(201 * 1024 * 1024)  # sparse: 201 MB claimed, nothing to read
    with pytest.raises(IngestError, match=r"huge.csv: the file has 210,763,776 bytes, more than the cap of "
                                          r"200 MB \(raise it with --max-file-mb"):
        read_batch(huge)


def test_a_pipe_is_read_no_further_than_the_cap(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)

    def feed() -> None:
        with contextlib.suppress(BrokenPipeError), open(fifo, "wb") as fh:  # the reader stops at the cap
            fh.write(b"x" * 1_000_000)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    with pytest.raises(IngestError, match=r"pipe.csv: more than the cap of 0.0625 MB could be read"):
        read_batch(fifo, max_bytes=64 * 1024)
    writer.join(timeout=10)


def test_the_cap_is_an_option_of_the_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ws = ["--workspace", str(tmp_path / "ws")]
    assert main(["collection", "ingest", "--quiet", "--max-file-mb", "0.001", *ws, str(FLAT)]) == 2
    err = capsys.readouterr().err
    assert "amt_plan_flat.csv: the file has" in err and "cap of 0.001 MB" in err and "unchanged" in err
    assert main(["collection", "ingest", "--quiet", "--max-file-mb", "1", *ws, str(FLAT)]) == 0


@pytest.mark.parametrize(("data", "what"), [
    (b"HITId,AssignmentId\x00\x01\x02\x03" + bytes(range(256)) * 4, "a binary file (a NUL byte at offset 18)"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "a PNG image"),
    (b"PK\x03\x04\x14\x00\x06\x00", "a ZIP archive (an Excel .xlsx workbook?)"),
])
def test_a_binary_file_is_called_binary(tmp_path: Path, data: bytes, what: str) -> None:
    path = tmp_path / "results.csv"
    path.write_bytes(data)
    with pytest.raises(IngestError) as e:
        read_batch(path)
    assert str(e.value).startswith(f"{path}, line 1: {what}, not a CSV text file")
    assert "UTF-16" not in str(e.value)


def test_utf16_is_still_called_utf16(tmp_path: Path) -> None:
    path = tmp_path / "u.csv"
    path.write_bytes(FLAT.read_text(encoding="utf-8-sig").encode("utf-16-le"))  # no byte-order mark
    with pytest.raises(IngestError, match="UTF-16 encoded"):
        read_batch(path)


# --- the answers ----------------------------------------------------------------------------------------

def test_an_answer_over_the_cap_is_flagged_and_kept_whole(tmp_path: Path) -> None:
    long = "Drill a hole at the center. " * 1000  # 28,000 characters
    path = write_batch(tmp_path / "b.csv", [plan_row(1, "W1", long), plan_row(2, "W2", "Drill a hole.")])
    store = CorpusStore(tmp_path / "ws")
    store.ingest([path])
    assert list(store.table("instructions")["instruction_id"]) == ["3ASG0000000002"]
    a = store.table("assignments").set_index("assignment_id")
    assert json.loads(a.loc["3ASG0000000001", "answers_json"])["instructions"] == long  # not truncated
    flags = store.table("qc_flags")
    reason = flags.loc[(flags["assignment_id"] == "3ASG0000000001") & (flags["flag"] == "oversized"), "reason"]
    assert list(reason) == ["the answer 'instructions' has 28,000 characters; at most 20,000 enter the corpus, "
                            "so it is left out of the corpus tables"]
    # A larger cap lets it in, whole, and unflagged.
    bigger = CorpusStore(tmp_path / "ws2", max_answer_chars=30_000)
    bigger.ingest([path])
    ins = bigger.table("instructions").set_index("instruction_id")
    assert ins.loc["3ASG0000000001", "text"] == long
    assert "oversized" not in set(bigger.table("qc_flags")["flag"])
    assert json.loads((bigger.snapshot().folder / "manifest.json").read_text())["max_answer_chars"] == 30_000


def mes_row(i: int, answers: dict[str, str]) -> dict[str, str]:
    row = amt_row(f"3MES{i:010d}", f"W{i}", hit_id="3HITmes")
    row.update({"Input.subgoal": "DrillHole", **{f"Answer.{k}": v for k, v in answers.items()}})
    return row


def test_oversized_means_left_out_and_left_out_means_oversized(tmp_path: Path) -> None:
    # Five MES fields of 5,000 characters each: every one is within the cap and enters the corpus, so
    # none is flagged (the old check flagged the assignment on the fields' total, yet kept them all).
    fair = {k: ("the spot at the center " * 220)[:5000] for k in MES_FIELDS}
    # One field of 25,000 characters: that field stays out, whole, and the assignment is flagged.
    paste = {**{k: "at the center" for k in MES_FIELDS}, "req": "x" * 25_000}
    path = write_batch(tmp_path / "mes.csv", [mes_row(1, fair), mes_row(2, paste)], inputs=("subgoal",),
                       answers=MES_FIELDS)
    store = CorpusStore(tmp_path / "ws")
    store.ingest([path])
    mes = store.table("mes_answers")
    assert (mes["assignment_id"] == "3MES0000000001").sum() == 5
    assert set(mes.loc[mes["assignment_id"] == "3MES0000000002", "mes_type"]) == set(MES_FIELDS) - {"req"}
    flags = store.table("qc_flags")
    oversized = flags[flags["flag"] == "oversized"]
    assert list(oversized["assignment_id"]) == ["3MES0000000002"]
    assert "'req' has 25,000 characters" in oversized["reason"].iloc[0]


# --- line ends ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("lf_first", [False, True])
def test_a_copy_with_other_line_ends_is_not_called_tampered(tmp_path: Path, lf_first: bool) -> None:
    raw = FLAT.read_bytes()
    assert b"\r\n\r\nThanks!" in raw  # CRLF everywhere, inside a multi-line answer too
    lf = tmp_path / "lf.csv"
    lf.write_bytes(raw.replace(b"\r\n", b"\n"))
    first, second = (lf, FLAT) if lf_first else (FLAT, lf)
    store = CorpusStore(tmp_path / "ws")
    store.ingest([first])
    before = store_bytes(store)
    report = store.ingest([second])
    assert (report.new, report.updated, report.unchanged) == (0, 0, 7)
    assert store_bytes(store) == before


def test_a_changed_answer_is_still_called_tampered(tmp_path: Path) -> None:
    changed = tmp_path / "changed.csv"
    changed.write_bytes(FLAT.read_bytes().replace(b"\r\n", b"\n").replace(b"Thanks!", b"Thanks?"))
    store = CorpusStore(tmp_path / "ws")
    store.ingest([FLAT])
    with pytest.raises(IngestError, match="with different content"):
        store.ingest([changed])
