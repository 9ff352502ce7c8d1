"""Review CSV (AMT's re-upload format) and the dataset export with its data card."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pandas as pd
import pytest
from amt_batches import plan_row, write_batch

from exeplan.collection.export import WorkerHasher, export_dataset, scrub
from exeplan.collection.review import write_review
from exeplan.collection.store import CorpusStore
from exeplan.workspace import Workspace

FIXTURES = Path(__file__).parent / "fixtures"
FILES = [FIXTURES / n for n in ("amt_plan_flat.csv", "amt_plan_taskanswers.csv", "amt_mes_flat.csv")]


@pytest.fixture
def ws(tmp_path: Path) -> Workspace:
    ws = Workspace(tmp_path / "ws")
    CorpusStore(ws).ingest(FILES)
    return ws


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="", encoding="utf-8-sig") as fh:
        reader = csv.DictReader(fh)
        return list(reader.fieldnames or []), list(reader)


# --- review ------------------------------------------------------------------------------------------

def test_review_file_is_amts_format_with_one_decision_per_row(ws: Workspace, tmp_path: Path) -> None:
    out = tmp_path / "review.csv"
    counts = write_review(CorpusStore(ws), out, batch="amt_plan_flat.csv")
    columns, rows = read_csv(out)
    original, _ = read_csv(FIXTURES / "amt_plan_flat.csv")
    assert original == columns  # the downloaded file's columns, in order
    # Only Submitted assignments: AMT refuses to review the Approved and Rejected ones again.
    assert {r["AssignmentStatus"] for r in rows} == {"Submitted"} and len(rows) == 5
    for r in rows:
        assert (r["Approve"] == "X") != bool(r["Reject"]), r  # exactly one of the two
    decisions = {r["AssignmentId"]: r["Reject"] for r in rows}
    assert decisions["3ZAK8W07I4DQ0005"].startswith("Rejected: the answer is empty")  # empty and quick
    assert decisions["3ZAK8W07I4DQ0003"] == ""  # HTML in an answer is only a warning
    assert counts == {"approve": 4, "reject": 1}
    # The rebuilt rows keep AMT's values, multi-line answers included.
    by_id = {r["AssignmentId"]: r for r in rows}
    assert by_id["3ZAK8W07I4DQ0001"]["Answer.instructions"].endswith("\r\n\r\nThanks!")
    assert by_id["3ZAK8W07I4DQ0001"]["Reward"] == "$0.10"


def test_review_of_all_batches_has_the_union_of_columns(ws: Workspace, tmp_path: Path) -> None:
    write_review(CorpusStore(ws), tmp_path / "r.csv")
    columns, rows = read_csv(tmp_path / "r.csv")
    assert {"Answer.instructions", "Answer.taskAnswers", "Answer.precon"} <= set(columns)
    assert columns[-2:] == ["Approve", "Reject"] and len(rows) == 9


# --- export ------------------------------------------------------------------------------------------

def test_scrub_removes_emails_and_phones_but_not_measures() -> None:
    assert scrub("write to bob_smith+amt@mail.co.uk now") == "write to [email] now"
    assert scrub("call 555-867-5309 or (303) 273-3000") == "call [phone] or [phone]"
    assert scrub("+44 20 7946 0958") == "[phone]"
    keep = "Drill 12 mm deep, 3 holes, 2.5 cm apart, at 1500 rpm, step 10 of 12, on 2020-07-02."
    assert scrub(keep) == keep


def test_export_parquet_anonymises_and_keeps_text(ws: Workspace, tmp_path: Path) -> None:
    out = tmp_path / "export"
    result = export_dataset(ws, out, fmt="parquet")
    ins = pd.read_parquet(out / "instructions" / "train.parquet")
    assert "worker_id" not in ins and ins["worker_hash"].str.fullmatch(r"w_[0-9a-f]{16}").all()
    store_ins = CorpusStore(ws).table("instructions")
    assert sorted(ins["text"]) == sorted(store_ins["text"])  # no PII in the fixture: texts unchanged
    raw_ids = set(CorpusStore(ws).table("assignments")["worker_id"])
    exported = "".join(p.read_bytes().decode("latin-1") for p in out.rglob("*") if p.is_file())
    assert not any(w in exported for w in raw_ids)  # no raw WorkerId anywhere in the export
    assert (ws.store / "worker_id_salt").exists() and not (out / "worker_id_salt").exists()
    assert result.counts["instructions"] == 9 and result.counts["mes_answers"] == 10
    assert result.splits["gold_instructions"] == {"validation": 330, "test": 330}  # the volunteers' dev and lab
    flags = ins.set_index("instruction_id")["qc_flags"]
    assert list(flags["3ZAK8W07I4DQ0005"]) == ["empty", "too_fast"]


def test_hashes_are_stable_across_exports_and_salted(ws: Workspace, tmp_path: Path) -> None:
    export_dataset(ws, tmp_path / "a")
    export_dataset(ws, tmp_path / "b", fmt="jsonl")
    a = pd.read_parquet(tmp_path / "a" / "workers" / "train.parquet")["worker_hash"]
    b = pd.read_json(tmp_path / "b" / "workers" / "train.jsonl", lines=True)["worker_hash"]
    assert list(a) == list(b)
    other = WorkerHasher(b"another salt")
    assert other.hash("A1B2C3D4E5F6G7") not in set(a)
    assert WorkerHasher.of_workspace(ws).hash("A1B2C3D4E5F6G7") in set(a)


def test_pii_in_answers_is_scrubbed(tmp_path: Path) -> None:
    ws = Workspace(tmp_path / "ws")
    text = "Drill a hole at the center. Questions? Mail jane.doe@example.com or call +1 (555) 123-4567."
    CorpusStore(ws).ingest([write_batch(tmp_path / "b.csv", [plan_row(1, "W1", text)])])
    out = tmp_path / "export"
    export_dataset(ws, out, fmt="csv")
    _, rows = read_csv(out / "instructions" / "train.csv")
    assert rows[0]["text"] == "Drill a hole at the center. Questions? Mail [email] or call [phone]."
    _, sentences = read_csv(out / "sentences" / "train.csv")
    assert "jane" not in " ".join(r["text"] for r in sentences)


def test_gold_and_human_labels_are_included_and_hashed(ws: Workspace, tmp_path: Path) -> None:
    (ws.crowd).mkdir(exist_ok=True)
    pd.DataFrame({"worker_id": ["A1B2C3D4E5F6G7", "A1QWERTY000001"], "is_spammer": [False, True],
                  "habits_json": ["{}", "{}"]}).to_parquet(ws.crowd / "gold_workers.parquet")
    pd.DataFrame({"assignment_id": ["3ZAK8W07I4DQ0000"] * 2, "sentence_index": [0, 1], "unit_index": [0, 0],
                  "text": ["Go to the center of the board.", "First clean the spot with the brush."],
                  "label": ["Other", "CleanSpot"]}).to_parquet(ws.crowd / "gold_units.parquet")
    pd.DataFrame({"unit_key": ["3ZAK8W07I4DQ0000:1:0"], "text": ["First clean the spot with the brush."],
                  "label": ["CleanSpot"], "annotator": ["me"]}).to_parquet(ws.store / "labels.parquet")
    out = tmp_path / "export"
    export_dataset(ws, out)
    gw = pd.read_parquet(out / "gold_workers" / "train.parquet")
    assert "worker_id" not in gw and gw["is_spammer"].tolist() == [False, True]
    assert len(pd.read_parquet(out / "gold_units" / "train.parquet")) == 2
    assert len(pd.read_parquet(out / "labels" / "train.parquet")) == 1
    card = (out / "README.md").read_text()
    assert "| CleanSpot | 1 | 50.0% |" in card and "Spammers among the workers (gold): 1 of 2." in card
    assert "machine-generated" in card  # gold from the simulator: the card says the data is simulated


def test_data_card_header_and_numbers(ws: Workspace, tmp_path: Path) -> None:
    yaml = pytest.importorskip("yaml")
    out = tmp_path / "export"
    export_dataset(ws, out, fmt="jsonl")
    card = (out / "README.md").read_text()
    assert card.startswith("---\n")
    header = yaml.safe_load(card.split("---\n")[1])
    assert header["language"] == ["en"] and header["license"] == "cc-by-4.0"
    assert header["size_categories"] == ["n<1K"] and header["annotations_creators"] == ["machine-generated"]
    assert header["language_creators"] == ["crowdsourced", "machine-generated"]  # the crowd's and the volunteers' texts
    assert "text-classification" in header["task_categories"]
    configs = {c["config_name"]: {f["split"]: f["path"] for f in c["data_files"]} for c in header["configs"]}
    assert configs["instructions"] == {"train": "instructions/train.jsonl"}
    assert configs["gold_instructions"] == {"validation": "gold_instructions/validation.jsonl",
                                            "test": "gold_instructions/test.jsonl"}  # no crowd gold: no train
    for splits in configs.values():
        for path in splits.values():
            assert (out / path).exists()
    for section in ("## Motivation", "## Composition", "## Collection process", "## Preprocessing and labelling",
                    "## Uses", "## Distribution", "## Maintenance", "## Dataset structure", "### Field dictionary",
                    "## Bias, risks and limitations", "## Version", "## Citation", "## Contact"):
        assert section in card
    # Real numbers: 9 instructions, rewards of both HITs, pay = total reward / total time.
    assert "| instructions (plan-level answers) | 9 |" in card
    assert "| mes | $0.15 | 2 | 240 s | 240 s |" in card
    a = CorpusStore(ws).table("assignments")
    pay = a["reward_usd"].sum() / a["work_time_s"].sum() * 3600
    assert f"Effective pay: ${pay:.2f} per hour" in card
    lines = (out / "instructions" / "train.jsonl").read_text().splitlines()
    assert len(lines) == 9 and json.loads(lines[0])["instruction_id"] == "3ZAK8W07I4DQ0000"


def test_csv_export_round_trips_lists(ws: Workspace, tmp_path: Path) -> None:
    export_dataset(ws, tmp_path / "e", fmt="csv")
    df = pd.read_csv(tmp_path / "e" / "instructions" / "train.csv")
    flags = {i: json.loads(f) for i, f in zip(df["instruction_id"], df["qc_flags"], strict=True)}
    assert flags["3ZAK8W07I4DQ0005"] == ["empty", "too_fast"] and flags["3ZAK8W07I4DQ0000"] == ["low_approval"]


def test_edited_review_rows_are_checked_before_writing(ws: Workspace, tmp_path: Path) -> None:
    from exeplan.collection.review import review_rows, write_review_rows

    columns, rows = review_rows(CorpusStore(ws))
    out = tmp_path / "edited.csv"
    bad = [{**rows[0], "Approve": "", "Reject": ""}, *rows[1:]]
    with pytest.raises(ValueError, match=f"assignment {rows[0]['AssignmentId']}: give either"):
        write_review_rows(out, columns, bad)
    with pytest.raises(ValueError, match="at most 1024"):
        write_review_rows(out, columns, [{**rows[0], "Approve": "", "Reject": "x" * 1025}])
    assert not out.exists()
    edited = [{**rows[0], "Approve": "", "Reject": "Rejected: no steps."}, *rows[1:]]
    counts = write_review_rows(out, columns, edited)
    assert counts["reject"] == 2 and read_csv(out)[1][0]["Reject"] == "Rejected: no steps."
