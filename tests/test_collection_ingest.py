"""Ingest of AMT batch-results CSVs into the corpus store: real-world quirks, bad input, idempotence."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest
from amt_batches import amt_row, plan_row, write_batch

from exeplan.collection.ingest import IngestError, plain_text, read_batch
from exeplan.collection.store import SCHEMAS, CorpusStore

FIXTURES = Path(__file__).parent / "fixtures"
FLAT, TASK_ANSWERS, MES = (FIXTURES / n for n in ("amt_plan_flat.csv", "amt_plan_taskanswers.csv",
                                                   "amt_mes_flat.csv"))


def store_bytes(store: CorpusStore) -> dict[str, bytes]:
    """Every file of the store (pointer, versions, manifests), by path: what an idempotent ingest keeps."""
    files = sorted(p for p in store.folder.rglob("*") if p.is_file() and p.name != ".lock")
    assert files, "the store has no files"
    return {str(p.relative_to(store.folder)): p.read_bytes() for p in files}


@pytest.fixture
def store(tmp_path: Path) -> CorpusStore:
    return CorpusStore(tmp_path / "ws")


@pytest.fixture
def filled(store: CorpusStore) -> CorpusStore:
    store.ingest([FLAT, TASK_ANSWERS, MES])
    return store


# --- the committed fixture and its quirks ------------------------------------------------------------

def test_fixture_has_the_quirks_it_claims() -> None:
    raw = FLAT.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf")  # BOM
    lines = raw.decode("utf-8-sig").split("\r\n")
    header = lines[0].split('","')
    assert header[-2:] == ["Approve", 'Reject"']
    # The second record is shorter than the header (no Approve/Reject), as AMT writes them.
    batch = read_batch(FLAT)
    assert len(batch.columns) == len(header)
    assert b"\r\n\r\nThanks!" in raw  # a quoted field with line breaks
    assert "Answer.taskAnswers" in TASK_ANSWERS.read_text().splitlines()[0]


def test_values_are_parsed_as_amt_writes_them() -> None:
    a = {x.assignment_id: x for x in read_batch(FLAT).assignments}
    first = a["3ZAK8W07I4DQ0000"]
    assert first.reward_usd == 0.10
    assert first.lifetime_approval_rate == 0.88  # "88% (46/52)"
    assert first.submit_time is not None and first.submit_time.isoformat() == "2020-07-02T10:27:28+00:00"
    assert first.status == "Approved" and first.work_time_s == 138
    assert first.line == 2
    assert {x.status for x in a.values()} == {"Submitted", "Approved", "Rejected"}
    assert a["3ZAK8W07I4DQ0003"].lifetime_approval_rate is None  # "0% (0/0)": no history, not 0
    # Records after multi-line answers start on their physical line (grep -n agrees).
    assert (a["3ZAK8W07I4DQ0001"].line, a["3ZAK8W07I4DQ0002"].line) == (5, 8)


def test_both_answer_shapes_give_the_same_fields(filled: CorpusStore) -> None:
    ins = filled.table("instructions").set_index("instruction_id")
    assert ins.loc["3ZAK8W07I4DQ0010", "text"] == ("Clean the center with the cloth.\n"
                                                   "After that, drill a hole in the middle slowly.")
    assert ins.loc["3ZAK8W07I4DQ0010", "task"] == "drill"
    a = filled.table("assignments").set_index("assignment_id")
    answers = json.loads(a.loc["3ZAK8W07I4DQ0011", "answers_json"])
    assert answers["confident.on"] == "true"  # nested crowd-html-elements objects are dotted
    assert set(a["question_type"]) == {"plan", "mes"}
    assert a.loc["3ZAK8W07I4DQ0020", "question_type"] == "mes"


def test_tables_follow_the_contract(filled: CorpusStore) -> None:
    for name, schema in SCHEMAS.items():
        df = filled.table(name)
        assert list(df.columns) == schema.names, name
    assert len(filled.table("assignments")) == 11
    assert len(filled.table("instructions")) == 9
    sentences = filled.table("sentences")
    first = sentences[sentences["instruction_id"] == "3ZAK8W07I4DQ0000"]
    assert list(first["text"]) == ["Go to the center of the board.", "First clean the spot with the brush.",
                                   "Then drill a hole there, slowly."]
    assert list(first["sentence_id"]) == [f"3ZAK8W07I4DQ0000:{i}" for i in range(3)]
    mes = filled.table("mes_answers")
    assert len(mes) == 10 and set(mes["mes_type"]) == {"precon", "loc", "act", "tool", "req"}
    assert mes.set_index(["assignment_id", "mes_type"]).loc[("3ZAK8W07I4DQ0021", "precon"), "text"] == \
        "the spot is dirty,\nfor example after drilling"
    workers = filled.table("workers").set_index("worker_id")
    assert workers.loc["A1B2C3D4E5F6G7", "hourly_pay_usd"] == pytest.approx(0.10 / 138 * 3600)


def test_unicode_and_punctuation_survive(filled: CorpusStore) -> None:
    texts = set(filled.table("instructions")["text"])
    assert "Déplacez-vous — move to the centre ✓. Use the drill, carefully, and make a “neat” hole." in texts
    assert 'Say "go", then: drill, clean, install; done, at the upper-right spot, "precisely".' in texts


def test_html_and_script_are_stored_as_plain_text(filled: CorpusStore) -> None:
    ins = filled.table("instructions").set_index("instruction_id")
    assert ins.loc["3ZAK8W07I4DQ0003", "text"] == "Sweep the bottom right spot with a broom. Then leave."
    a = filled.table("assignments").set_index("assignment_id")
    assert "<script>" in json.loads(a.loc["3ZAK8W07I4DQ0003", "answers_json"])["instructions"]  # audit copy
    flags = filled.table("qc_flags")
    assert ("3ZAK8W07I4DQ0003", "html_markup") in set(zip(flags["assignment_id"], flags["flag"], strict=True))
    assert "alert" not in " ".join(filled.table("sentences")["text"])


def test_readable_by_duckdb_and_pandas(filled: CorpusStore) -> None:
    duckdb = pytest.importorskip("duckdb")
    version = filled.snapshot()  # one committed version: its tables are plain Parquet files
    sentences, instructions, assignments = (filled.path(n, version) for n in ("sentences", "instructions",
                                                                                  "assignments"))
    (n,), = duckdb.sql(f"select count(*) from '{sentences}'").fetchall()
    assert n == len(pd.read_parquet(sentences))
    rows = duckdb.sql(f"""select i.task, count(*) from '{instructions}' i
                          join '{assignments}' a on a.assignment_id = i.instruction_id
                          group by i.task order by i.task""").fetchall()
    assert rows == [("clean", 2), ("drill", 3), ("install", 4)]
    ts = duckdb.sql(f"select submit_time from '{assignments}' limit 1").fetchall()[0][0]
    assert ts.tzinfo is not None


# --- idempotence and updates -------------------------------------------------------------------------

def test_ingesting_twice_changes_nothing(filled: CorpusStore) -> None:
    before = store_bytes(filled)
    report = filled.ingest([FLAT, TASK_ANSWERS, MES])
    assert (report.new, report.updated, report.unchanged) == (0, 0, 11)
    assert not report.written
    assert store_bytes(filled) == before


def test_writes_are_deterministic(tmp_path: Path) -> None:
    a, b = CorpusStore(tmp_path / "a"), CorpusStore(tmp_path / "b")
    a.ingest([FLAT, MES])
    b.ingest([FLAT, MES])
    assert store_bytes(a) == store_bytes(b)
    a.rebuild()
    assert store_bytes(a) == store_bytes(b)


def test_a_changed_status_updates_the_row(filled: CorpusStore, tmp_path: Path) -> None:
    text = FLAT.read_bytes().decode("utf-8-sig")
    # The re-download after review: one Submitted assignment is now Approved (with its approval time).
    old = '"3ZAK8W07I4DQ0001","A9Z8Y7X6W5V4U3","Submitted"'
    assert old in text
    changed = tmp_path / "amt_plan_flat_reviewed.csv"
    changed.write_text(text.replace(old, '"3ZAK8W07I4DQ0001","A9Z8Y7X6W5V4U3","Approved"'), encoding="utf-8")
    report = filled.ingest([changed])
    assert (report.new, report.updated, report.unchanged) == (0, 1, 6)
    a = filled.table("assignments").set_index("assignment_id")
    assert a.loc["3ZAK8W07I4DQ0001", "status"] == "Approved"
    assert a.loc["3ZAK8W07I4DQ0001", "batch_file"] == "amt_plan_flat.csv"  # provenance of the first ingest
    assert len(a) == 11


def test_duplicate_assignment_with_different_content_is_an_error(filled: CorpusStore, tmp_path: Path) -> None:
    text = FLAT.read_bytes().decode("utf-8-sig")
    forged = tmp_path / "forged.csv"
    forged.write_text(text.replace("Thanks!", "Thanks a lot!"), encoding="utf-8")
    before = store_bytes(filled)
    with pytest.raises(IngestError) as e:
        filled.ingest([forged])
    msg = str(e.value)
    assert "forged.csv" in msg and "3ZAK8W07I4DQ0001" in msg and "Answer.instructions" in msg
    assert e.value.line == 5 and e.value.column == "AssignmentId"
    assert store_bytes(filled) == before


def test_duplicate_within_one_file(tmp_path: Path, store: CorpusStore) -> None:
    rows = [plan_row(1, "W1", "Drill a hole at the center."), plan_row(1, "W1", "Drill two holes.")]
    path = write_batch(tmp_path / "dup.csv", rows)
    with pytest.raises(IngestError, match=r"dup\.csv, line 3.*appears twice.*line 2 and line 3"):
        store.ingest([path])
    assert store.is_empty()
    # An exact repeat of a row is harmless: it is read once.
    same = write_batch(tmp_path / "same.csv", [rows[0], rows[0]])
    assert store.ingest([same]).new == 1


# --- bad input ---------------------------------------------------------------------------------------

def bad_files(tmp_path: Path) -> dict[str, tuple[Path, str, int | None]]:
    """name -> (file, expected message part, expected line)."""
    good = FLAT.read_bytes().decode("utf-8-sig")
    files: dict[str, tuple[Path, str, int | None]] = {}

    def put(name: str, data: bytes, msg: str, line: int | None) -> None:
        p = tmp_path / name
        p.write_bytes(data)
        files[name] = (p, msg, line)

    put("empty.csv", b"", "empty", 1)
    put("blank.csv", b"\xef\xbb\xbf\r\n\r\n", "empty", 1)
    put("utf16.csv", good.encode("utf-16"), "UTF-16", 1)
    latin = good.replace("Déplacez", "D\u00e9placez").encode("utf-8").replace("é".encode(), b"\xe9")
    put("latin1.csv", latin, "not UTF-8: byte 0xE9", 10)
    cut = good[: good.index("Thanks!")]  # ends inside a quoted answer
    put("truncated.csv", cut.encode(), "never closed", 5)
    header_less = good.replace('"WorkerId",', '"Worker",', 1)
    put("missing_column.csv", header_less.encode(), "missing required column(s) WorkerId", 1)
    put("bad_reward.csv", good.replace('"$0.10"', '"ten cents"', 1).encode(), "'ten cents' is not a reward", 2)
    put("bad_time.csv", good.replace("Thu Jul 02 03:25:10 PDT 2020", "2020-07-02 03:25", 1).encode(),
        "is not an AMT time", 2)
    put("bad_status.csv", good.replace('"Rejected"', '"Pending"', 1).encode(), "'Pending' is not one of", 8)
    put("bad_json.csv", TASK_ANSWERS.read_text().replace('[{""instructions""', '[{instructions""', 1).encode(),
        "not a JSON array", 2)
    put("no_answers.csv", good.replace('"Answer.instructions"', '"Comment"').encode(), "no answer columns", 1)
    return files


@pytest.mark.parametrize("name", ["empty.csv", "blank.csv", "utf16.csv", "latin1.csv", "truncated.csv",
                                  "missing_column.csv", "bad_reward.csv", "bad_time.csv", "bad_status.csv",
                                  "bad_json.csv", "no_answers.csv"])
def test_bad_files_are_rejected_clearly_and_nothing_is_lost(name: str, filled: CorpusStore,
                                                            tmp_path: Path) -> None:
    path, msg, line = bad_files(tmp_path)[name]
    before = store_bytes(filled)
    with pytest.raises(IngestError) as e:
        filled.ingest([FLAT, path])  # a valid file first: it must not be written either
    assert msg in str(e.value)
    assert name in str(e.value)
    assert e.value.line == line
    assert store_bytes(filled) == before
    assert len(filled.table("assignments")) == 11


def test_errors_name_the_column(tmp_path: Path) -> None:
    path, _, _ = bad_files(tmp_path)["bad_reward.csv"]
    with pytest.raises(IngestError) as e:
        read_batch(path)
    assert e.value.column == "Reward"
    assert str(e.value).startswith(f"{path}, line 2, column 'Reward': ")


def test_skip_bad_ingests_the_valid_files(store: CorpusStore, tmp_path: Path) -> None:
    path, _, _ = bad_files(tmp_path)["truncated.csv"]
    report = store.ingest([path, MES], on_error="skip")
    assert len(report.errors) == 1 and "truncated.csv" in report.errors[0]
    assert report.new == 2 and len(store.table("assignments")) == 2


def test_row_too_short_or_too_long(tmp_path: Path) -> None:
    rows = [plan_row(1, "W1", "Drill a hole at the center.")]
    path = write_batch(tmp_path / "b.csv", rows)
    lines = path.read_bytes().decode().split("\r\n")
    short = tmp_path / "short.csv"
    short.write_text(lines[0] + "\r\n" + lines[1].rsplit(",", 2)[0] + "\r\n")
    with pytest.raises(IngestError, match=r"short\.csv, line 2, column 'Input\.task_phrase'.*fields"):
        read_batch(short)
    long = tmp_path / "long.csv"
    long.write_text(lines[0] + "\r\n" + lines[1] + ',"","","surprise"\r\n')
    with pytest.raises(IngestError, match=r"long\.csv, line 2.*has \d+ fields but the header"):
        read_batch(long)


def test_a_one_megabyte_answer_is_kept_and_flagged(store: CorpusStore, tmp_path: Path) -> None:
    huge = ("Drill a hole at the center. " * 40_000)[:1_048_576]
    rows = [plan_row(1, "W1", huge), plan_row(2, "W2", "Clean the upper right spot with a brush.")]
    path = write_batch(tmp_path / "huge.csv", rows)
    report = store.ingest([path])
    assert report.new == 2
    a = store.table("assignments").set_index("assignment_id")
    assert len(json.loads(a.loc["3ASG0000000001", "answers_json"])["instructions"]) == 1_048_576
    assert list(store.table("instructions")["instruction_id"]) == ["3ASG0000000002"]
    flags = store.table("qc_flags")
    assert "oversized" in set(flags.loc[flags["assignment_id"] == "3ASG0000000001", "flag"])


def test_plain_text_drops_scripts_and_keeps_text() -> None:
    assert plain_text("<p>Drill</p><p>then clean</p>") == "Drill\nthen clean"
    assert plain_text("<style>p{}</style>Install &amp; tighten") == "Install & tighten"
    assert plain_text("no tags & no entities &amp;") == "no tags & no entities &amp;"


def test_store_survives_a_failed_write(filled: CorpusStore, monkeypatch: pytest.MonkeyPatch,
                                       tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    rows = [plan_row(77, "W77", "Drill a hole at the upper right corner, then clean it.")]
    path = write_batch(tmp_path / "new.csv", rows)
    before = store_bytes(filled)
    calls = {"n": 0}
    real = pq.write_table

    def failing(table: object, where: object, **kw: object) -> None:
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError("disk full")
        real(table, where, **kw)

    monkeypatch.setattr(pq, "write_table", failing)
    with pytest.raises(OSError, match="disk full"):
        filled.ingest([path])
    monkeypatch.undo()
    assert store_bytes(filled) == before
    assert not list(filled.folder.glob("*.tmp"))
    assert filled.ingest([path]).new == 1


def test_no_review_columns_at_all(store: CorpusStore, tmp_path: Path) -> None:
    rows = [plan_row(1, "W1", "Drill a hole at the center.")]
    path = write_batch(tmp_path / "b.csv", rows, review_columns=False)
    assert store.ingest([path]).new == 1


def test_unknown_question_type(store: CorpusStore, tmp_path: Path) -> None:
    row = amt_row("3X", "W1")
    row["Answer.comment"] = "hello"
    path = write_batch(tmp_path / "b.csv", [row], inputs=(), answers=("comment",))
    store.ingest([path])
    assert list(store.table("assignments")["question_type"]) == ["unknown"]
    assert store.table("instructions").empty


def test_copy_of_a_file_under_another_name_adds_nothing(filled: CorpusStore, tmp_path: Path) -> None:
    copy = tmp_path / "copy.csv"
    shutil.copy(FLAT, copy)
    before = store_bytes(filled)
    assert filled.ingest([copy]).unchanged == 7
    assert store_bytes(filled) == before


def test_a_second_writer_waits_for_the_first(store: CorpusStore) -> None:
    import fcntl
    import threading

    store.folder.mkdir(parents=True, exist_ok=True)
    with open(store.folder / ".lock", "a+") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # another process is ingesting
        worker = threading.Thread(target=store.ingest, args=([MES],))
        worker.start()
        worker.join(timeout=0.5)
        assert worker.is_alive() and store.is_empty()  # blocked, nothing written
        fcntl.flock(held, fcntl.LOCK_UN)
    worker.join(timeout=30)
    assert not worker.is_alive() and len(store.table("assignments")) == 2
