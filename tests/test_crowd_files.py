"""The simulated crowd's files: AMT batch-results CSVs, gold Parquet, determinism, the CLI."""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from exeplan.collection.amt_format import (
    HEADER_END,
    HEADER_START,
    STATUSES,
    TASK_ANSWERS,
    parse_amt_time,
    parse_approval_rate,
    parse_reward,
)
from exeplan.collection.crowd import simulate_crowd, simulate_lab
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import MES_TYPES, SPOTS, SUBGOALS, TASKS

ID30 = re.compile(r"^[123][0-9A-Z]{29}$")
WORKER = re.compile(r"^A[0-9A-Z]{12,13}$")
TIME_COLUMNS = ("CreationTime", "Expiration", "AcceptTime", "SubmitTime", "AutoApprovalTime")


@pytest.fixture(scope="module")
def crowd_dir(tmp_path_factory) -> Path:
    ws = tmp_path_factory.mktemp("ws")
    simulate_crowd(ws, workers=120, seed=11, volunteers=3)
    return ws / "crowd"


def _rows(path: Path) -> tuple[list[str], list[list[str]]]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def test_files_of_the_contract(crowd_dir):
    names = {p.name for p in crowd_dir.iterdir()}
    assert {"gold_instructions.parquet", "gold_units.parquet", "gold_mes_answers.parquet",
            "gold_workers.parquet", "lab.jsonl", "manifest.json"} <= names
    assert len([n for n in names if n.startswith("plan_batch_")]) >= 3
    assert len([n for n in names if n.startswith("mes_batch_")]) >= 1


def test_plan_batch_headers_and_values(crowd_dir):
    shapes = set()
    short = newlines = 0
    statuses = set()
    for path in sorted(crowd_dir.glob("plan_batch_*.csv")):
        head, rows = _rows(path)
        task_answers = TASK_ANSWERS in head
        shapes.add(task_answers)
        answers = [TASK_ANSWERS] if task_answers else ["Answer.instructions"]
        assert head == [*HEADER_START, "Input.task", "Input.spot", "Input.task_phrase", *answers, *HEADER_END]
        text_raw = path.read_text(encoding="utf-8")
        assert text_raw.startswith('"HITId","HITTypeId"')  # AMT quotes every field
        for row in rows:
            assert len(row) in (len(head), len(head) - 2)
            short += len(row) == len(head) - 2
            v = dict(zip(head, row, strict=False))
            assert ID30.match(v["HITId"]) and ID30.match(v["AssignmentId"]) and ID30.match(v["HITTypeId"])
            assert WORKER.match(v["WorkerId"])
            assert parse_reward(v["Reward"]) == 0.15 and v["Reward"] == "$0.15"
            accept, submit = parse_amt_time(v["AcceptTime"]), parse_amt_time(v["SubmitTime"])
            for col in TIME_COLUMNS:
                parse_amt_time(v[col])
            assert int(v["WorkTimeInSeconds"]) == (submit - accept).total_seconds() > 0
            for col in ("LifetimeApprovalRate", "Last30DaysApprovalRate", "Last7DaysApprovalRate"):
                rate, num, den = parse_approval_rate(v[col])
                assert num is not None and den is not None and num <= den and 0 <= rate <= 1
            assert v["AssignmentStatus"] in STATUSES
            statuses.add(v["AssignmentStatus"])
            if v["AssignmentStatus"] == "Approved":
                parse_amt_time(v["ApprovalTime"])
                assert v["RejectionTime"] == ""
            if v["AssignmentStatus"] == "Rejected":
                parse_amt_time(v["RejectionTime"])
            assert v["Input.task"] in TASKS and v["Input.spot"] in SPOTS
            if task_answers:
                parsed = json.loads(v[TASK_ANSWERS])
                assert isinstance(parsed, list) and len(parsed) == 1 and set(parsed[0]) == {"instructions"}
                text = parsed[0]["instructions"]
            else:
                text = v["Answer.instructions"]
            newlines += "\n" in text
    assert shapes == {True, False}
    assert short > 0 and newlines > 0
    assert statuses == set(STATUSES)


def test_answers_in_the_csvs_are_the_gold_texts(crowd_dir):
    gold = pd.read_parquet(crowd_dir / "gold_instructions.parquet").set_index("assignment_id")
    assert list(gold.columns) == ["worker_id", "task", "spot", "subgoals", "mes", "world_json", "is_spam"]
    seen = {}
    for path in sorted(crowd_dir.glob("plan_batch_*.csv")):
        head, rows = _rows(path)
        for row in rows:
            v = dict(zip(head, row, strict=False))
            text = (json.loads(v[TASK_ANSWERS])[0]["instructions"] if TASK_ANSWERS in v
                    else v["Answer.instructions"])
            seen[v["AssignmentId"]] = (text, v["WorkerId"], v["Input.task"], v["Input.spot"])
    assert set(seen) == set(gold.index)
    units = pd.read_parquet(crowd_dir / "gold_units.parquet")
    assert list(units.columns)[:5] == ["assignment_id", "sentence_index", "unit_index", "text", "label"]
    n_sent = units.groupby("assignment_id")["sentence_index"].max() + 1
    for aid, (text, worker, task, spot) in seen.items():
        g = gold.loc[aid]
        assert (g.worker_id, g.task, g.spot) == (worker, task, spot)
        assert n_sent[aid] == len(split_sentences(text))


def test_mes_batches(crowd_dir):
    gold = pd.read_parquet(crowd_dir / "gold_mes_answers.parquet")
    assert list(gold.columns) == ["assignment_id", "subgoal", "mes_type", "text", "values"]
    by_key = {(r.assignment_id, r.mes_type): r.text for r in gold.itertuples()}
    n = 0
    for path in sorted(crowd_dir.glob("mes_batch_*.csv")):
        head, rows = _rows(path)
        assert head == [*HEADER_START, "Input.subgoal", *(f"Answer.{t}" for t in MES_TYPES), *HEADER_END]
        for row in rows:
            v = dict(zip(head, row, strict=False))
            assert v["Input.subgoal"] in SUBGOALS and v["Reward"] == "$0.20"
            for t in MES_TYPES:
                assert by_key[(v["AssignmentId"], t)] == v[f"Answer.{t}"]
            n += 1
    assert n * 5 == len(gold)


def test_gold_workers(crowd_dir):
    w = pd.read_parquet(crowd_dir / "gold_workers.parquet")
    assert list(w.columns) == ["worker_id", "is_spammer", "habits_json"]
    assert len(w) == 120 and w["is_spammer"].sum() == 6
    habits = json.loads(w["habits_json"].iloc[0])
    assert {"verbosity", "split", "p_loc", "typo", "spam"} <= set(habits)


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path):
    def run(name: str, seed: int) -> dict[str, bytes]:
        simulate_crowd(tmp_path / name, workers=40, seed=seed, volunteers=2)
        return {p.name: p.read_bytes() for p in sorted((tmp_path / name / "crowd").iterdir())}

    a, b, c = run("a", 5), run("b", 5), run("c", 6)
    assert a == b
    assert a.keys() == c.keys()
    assert all(a[k] != c[k] for k in a if k != "manifest.json")


def test_a_smaller_run_removes_stale_batches(tmp_path):
    simulate_crowd(tmp_path, workers=40, seed=1, volunteers=0)
    (tmp_path / "crowd" / "plan_batch_09.csv").write_text("stale")
    simulate_crowd(tmp_path, workers=40, seed=1, volunteers=0)
    assert not (tmp_path / "crowd" / "plan_batch_09.csv").exists()


def test_simulate_lab_matches_the_crowds_lab(tmp_path):
    simulate_crowd(tmp_path / "a", workers=20, seed=4, volunteers=5)
    p = simulate_lab(tmp_path / "b", volunteers=5, seed=4)
    assert p.read_bytes() == (tmp_path / "a" / "crowd" / "lab.jsonl").read_bytes()


def test_the_store_ingests_the_crowd(crowd_dir, tmp_path):
    store_mod = pytest.importorskip("exeplan.collection.store")
    from exeplan.workspace import Workspace

    store = store_mod.CorpusStore(Workspace(tmp_path))
    store.ingest(sorted(crowd_dir.glob("*.csv")), progress=False)
    sentences = store.table("sentences")
    units = pd.read_parquet(crowd_dir / "gold_units.parquet")
    assert len(sentences) == units.groupby(["assignment_id", "sentence_index"]).ngroups


def test_cli_simulate(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "exeplan.cli", "collection", "simulate", "--workers", "30", "--seed", "3",
         "--workspace", str(tmp_path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "30 workers" in proc.stdout
    gold = pd.read_parquet(tmp_path / "crowd" / "gold_instructions.parquet")
    assert len(gold) == 90
    manifest = json.loads((tmp_path / "crowd" / "manifest.json").read_text())
    assert manifest["workers"] == 30 and manifest["seed"] == 3
    lab = (tmp_path / "crowd" / "lab.jsonl").read_text().splitlines()
    assert len(lab) == 60


def test_cli_simulate_rejects_bad_sizes(tmp_path, capsys):
    from exeplan.cli import main

    assert main(["collection", "simulate", "--workers", "30", "--instructions", "5",
                 "--workspace", str(tmp_path)]) == 2
    assert "--instructions" in capsys.readouterr().err


def test_csv_parses_with_the_ingest(crowd_dir):
    ingest = pytest.importorskip("exeplan.collection.ingest")
    for path in sorted(crowd_dir.glob("*.csv")):
        batch = ingest.read_batch(path)
        _, rows = _rows(path)
        assert len(batch.assignments) == len(rows) and batch.n_repeated_rows == 0
        assert not batch.warnings, batch.warnings
