"""End to end: ``exeplan reproduce`` on a small simulated crowd, through the real CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from exeplan.collection.volunteers import read_split, writer_kinds
from exeplan.vocabulary import TASKS

ARGS = ["--workers", "60", "--volunteers", "5", "--n-unlabelled", "150", "--bootstrap", "50"]


def _reproduce(ws: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "MLFLOW_TRACKING_URI": ""}
    env.pop("MLFLOW_TRACKING_URI")
    return subprocess.run([sys.executable, "-m", "exeplan.cli", "reproduce", "--workspace", str(ws), *ARGS, *extra],
                          capture_output=True, text=True, env=env, check=False, timeout=900)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, subprocess.CompletedProcess[str], bytes,
                                                           subprocess.CompletedProcess[str]]:
    ws = tmp_path_factory.mktemp("reproduce")
    first = _reproduce(ws, "--jobs", "2")  # test_one_job_writes_the_same_bytes runs it again with one
    assert first.returncode == 0, first.stderr[-3000:]
    tables = (ws / "reports" / "tables.json").read_bytes()
    second = _reproduce(ws)
    assert second.returncode == 0, second.stderr[-3000:]
    return ws, first, tables, second


def test_tables_json_has_every_key_of_the_contract(runs) -> None:  # type: ignore[no-untyped-def]
    ws, first, _, _ = runs
    t = json.loads((ws / "reports" / "tables.json").read_text())
    assert list(t) == ["table3", "table4", "table5", "executability", "lab"]
    # The default lab set is the volunteers' (written blind); the generated one is beside it, in the same shape.
    assert t["lab"] == {"name": "volunteers", "n": len(read_split("lab"))}
    generated = json.loads((ws / "reports" / "tables_generated_lab.json").read_text())
    assert list(generated) == list(t) and generated["lab"] == {"name": "generated", "n": 15}
    assert set(generated["table4"]["exeplan"]) == {*TASKS, "Average"}
    # The practitioner's baseline beside the paper's: a Table 3 column, a Table 4 and 5 method.
    baseline = t["table3"]["tfidf-svm"]["words+chars"]
    assert {"CleanSpot", "DrillHole", "InstallScrew", "Average"} <= set(baseline)
    assert set(t["table4"]["tfidf-svm"]) == {*TASKS, "Average"} and 0.0 <= t["executability"]["tfidf-svm"] <= 1.0
    for clf in ("SVM", "NB"):
        for space in ("TC", "nonTC"):
            col = t["table3"][clf][space]
            assert "Average" in col and {"CleanSpot", "DrillHole", "InstallScrew"} <= set(col)
            assert all(set(v) == {"precision", "recall"} for v in col.values())
    for method in ("literal", "exeplan"):
        assert set(t["table4"][method]) == {*TASKS, "Average"}
        assert all(set(v) == {"precision", "recall"} for v in t["table4"][method].values())
        assert set(t["table5"][method]) == {*TASKS, "Average"}
        assert all(set(v) == {"mes_precision", "mes_recall", "executable_proportion"}
                   for v in t["table5"][method].values())
        assert 0.0 <= t["executability"][method] <= 1.0
    for v in (x for m in t["table4"].values() for c in m.values() for x in c.values()):
        assert 0.0 <= v <= 1.0
    assert "Table 3" in first.stdout and "Executable plans" in first.stdout


def test_reports_and_figures_exist(runs) -> None:  # type: ignore[no-untyped-def]
    ws = runs[0]
    reports = ws / "reports"
    for name in ("fig7_top_features.png", "fig9_mln_weights.png", "selftrain_learning_curve.png",
                 "confusion_tasks.png"):
        data = (reports / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
    md = (reports / "tables.md").read_text()
    assert "(paper 0.99)" in md  # SVM-TC average precision of Table 3 beside ours
    assert "## Where we differ from the paper" in md
    assert "With the *gold* sub-goals in place of the detected ones" in md  # the bound of Table 4
    beyond = json.loads((reports / "intervals.json").read_text())["beyond"]
    ceiling = beyond["gold_formulas"]
    assert 0.0 < ceiling["precision"] <= 1.0 and 0.0 < ceiling["recall"] <= 1.0
    assert set(beyond["table3_without_checks"]) == {"SVM TC", "SVM nonTC", "NB TC", "NB nonTC"}
    assert "### Table 3 without the planner's keyword checks" in md
    assert "## The paper's orderings" in md and "- Table 4: exePlan above LI: " in md
    # Paired intervals of the orderings' differences, and Table 3 on the crowd's held-out instructions.
    saved = json.loads((reports / "intervals.json").read_text())
    assert set(saved["ordering_intervals"]) >= {"Table 3: TC above nonTC (NB)", "Table 4: exePlan above LI"}
    lo4, hi4 = saved["ordering_intervals"]["Table 4: exePlan above LI"]
    assert -1.0 <= lo4 <= hi4 <= 1.0 and "; difference " in md
    held = saved["heldout_table3"]
    split = json.loads((reports / "annotation_table3.json").read_text())["split"]
    assert split["labelled_instructions"] and held["n_instructions"] > 0
    assert set(held["averages"]) == set(held["intervals"]) == {"SVM TC", "SVM nonTC", "NB TC", "NB nonTC"}
    assert "### Table 3 on the crowd's held-out instructions" in md
    # False detections on HuRIC's real commands, per detector (or the reason they are missing).
    huric = saved["huric_detections"]
    if huric is None:
        assert "HuRIC was not given" in md
    else:
        assert set(huric) == {"SVM TC", "SVM nonTC", "NB TC", "NB nonTC"}
        assert all(0 <= c["raw"] <= c["n_commands"] and 0 <= c["checked"] <= c["n_commands"] > 600
                   for c in huric.values())
        assert "### False detections on HuRIC's real robot commands" in md
    intervals = json.loads((reports / "intervals.json").read_text())["intervals"]
    lo, hi = intervals["table4.exeplan.Average.precision"]
    assert 0.0 <= lo <= hi <= 1.0
    sims = [json.loads(line) for line in (reports / "sim_exeplan.jsonl").read_text().splitlines()]
    assert sims and set(sims[0]) == {"id", "success", "final_world", "failure", "events", "sim_seconds"}
    assert len(sims) == len(read_split("lab"))
    assert (reports / "generated_lab" / "sim_exeplan.jsonl").exists()
    # The lab sets side by side, and the volunteers' lab set per kind of writer.
    assert "## The lab sets side by side" in md and "| | volunteers | generated |" in md
    by_kind = saved["by_writer_kind"]
    lab_kinds = {writer_kinds()[r["writer"]] for r in read_split("lab")}
    assert set(by_kind) == lab_kinds and sum(k["n"] for k in by_kind.values()) == len(read_split("lab"))
    for row in by_kind.values():
        assert 0.0 <= row["exeplan"]["executable_and_correct"] <= row["exeplan"]["executable"] <= 1.0
    assert "## By kind of writer (exePlan)" in md
    assert 0.0 <= saved["beyond"]["exeplan"]["exact_subgoal_sequence"] <= 1.0
    assert 0.0 <= saved["beyond"]["tfidf-svm"]["exact_subgoal_sequence"] <= 1.0
    assert saved["beyond"]["tfidf-svm"]["validated_proportion"] is None  # only LI and exePlan go to MuJoCo
    assert "### The practitioner's baseline (tfidf-svm; beyond the paper)" in md
    assert "exact sub-goal sequence, tfidf-svm" in md


def test_no_interval_is_a_point_at_1(runs) -> None:  # type: ignore[no-untyped-def]
    # Issue 19 item 6: a cell at 1.0 (over N > 0 instructions, detections or MES) gets the Wilson score
    # interval, never [1.00, 1.00]; the other cells keep their bootstrap (BCa) intervals.
    from exeplan.metrics import flatten, metric_name

    reports = runs[0] / "reports"
    tables = json.loads((reports / "tables.json").read_text())
    saved = json.loads((reports / "intervals.json").read_text())
    cells = [(saved["intervals"], metric_name(p), v)
             for p, v in flatten({k: tables[k] for k in ("table3", "table4", "table5", "executability")}).items()]
    cells += [(saved["beyond_intervals"], metric_name(p), v) for p, v in flatten(saved["beyond"]).items()
              if metric_name(p) in saved["beyond_intervals"]]
    held = saved["heldout_table3"]
    at_one = [(name, iv[name]) for iv, name, v in cells if v == 1.0]
    at_one += [(f"heldout {d} {k}", held["intervals"][d][k]) for d, a in held["averages"].items()
               for k, v in a.items() if v == 1.0]
    assert at_one  # the small lab set has cells at 1.0
    for name, (lo, hi) in at_one:
        assert hi == 1.0 and lo < 1.0, name
    for iv, name, _ in cells:
        assert 0.0 <= iv[name][0] <= iv[name][1] <= 1.0, name


def test_mlflow_parent_run_with_nested_stages_and_metrics(runs) -> None:  # type: ignore[no-untyped-def]
    import mlflow

    ws = runs[0]
    client = mlflow.tracking.MlflowClient(tracking_uri=f"sqlite:///{ws / 'mlflow.db'}")
    exp = client.get_experiment_by_name("exeplan")
    assert exp is not None
    runs_ = client.search_runs([exp.experiment_id], max_results=500)
    parents = [r for r in runs_ if r.info.run_name == "reproduce"]
    assert len(parents) == 2  # one per reproduce
    parent = parents[-1]  # the first run did every stage
    children = {r.info.run_name for r in runs_ if r.data.tags.get("mlflow.parentRunId") == parent.info.run_id}
    assert {"reproduce-crowd", "reproduce-selftrain", "reproduce-train", "reproduce-report"} <= children
    metrics = parent.data.metrics
    tables = json.loads((ws / "reports" / "tables.json").read_text())
    assert metrics["table4.exeplan.drill.precision"] == pytest.approx(tables["table4"]["exeplan"]["drill"]["precision"])
    assert "table3.SVM.TC.Average.recall" in metrics
    held = json.loads((ws / "reports" / "intervals.json").read_text())["heldout_table3"]["averages"]
    assert metrics["heldout.table3.NB.nonTC.Average.precision"] == pytest.approx(held["NB nonTC"]["precision"])
    huric = json.loads((ws / "reports" / "intervals.json").read_text())["huric_detections"]
    if huric is not None:
        c = huric["NB TC"]
        assert metrics["huric.NB.TC.checked"] == pytest.approx(c["checked"] / c["n_commands"])
    generated = json.loads((ws / "reports" / "tables_generated_lab.json").read_text())
    assert metrics["generated_lab.table4.exeplan.Average.recall"] == pytest.approx(
        generated["table4"]["exeplan"]["Average"]["recall"])
    assert metrics["by_writer_kind.terse_operator.n"] == 30
    assert "by_writer_kind.conditions__negation__ordering.exeplan.executable_and_correct" in metrics
    assert parent.data.params["seed"] == "7"


def test_rerun_is_cached_and_byte_identical(runs) -> None:  # type: ignore[no-untyped-def]
    ws, _, first_tables, second = runs
    assert (ws / "reports" / "tables.json").read_bytes() == first_tables
    assert "stages reused: crowd, ingest, parse, selftrain, train, plan, simulate, report" in second.stdout


def test_changed_parameter_reruns_only_downstream(runs, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    ws = runs[0]
    third = _reproduce(ws, "--bootstrap", "60")  # later flags win: only the report stage changes
    assert third.returncode == 0, third.stderr[-3000:]
    assert "stages reused: crowd, ingest, parse, selftrain, train, plan, simulate;" in third.stdout


def test_mlproject_entry_point_uses_real_reproduce_options() -> None:
    import re

    import yaml

    from exeplan.cli import build_parser

    project = yaml.safe_load((Path(__file__).resolve().parents[1] / "MLproject").read_text())
    reproduce = build_parser()._subparsers._group_actions[0].choices["reproduce"]  # type: ignore[union-attr]
    known = {s for a in reproduce._actions for s in a.option_strings}
    for name in ("reproduce", "main"):
        entry = project["entry_points"][name]
        command = entry["command"]
        assert command.startswith("exeplan reproduce")
        assert set(re.findall(r"(--[a-zA-Z-]+)", command)) <= known
        assert set(re.findall(r"\{(\w+)\}", command)) == set(entry["parameters"])


def test_one_job_writes_the_same_bytes(runs, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    # The detectors self-trained side by side, the plans simulated and the report's resamples spread over
    # two processes (the fixture's first run) or done in one: the same reports, byte for byte.
    ws, _, tables, _ = runs
    # The report again with two processes and another --bootstrap (as test_changed_parameter_reruns_only_downstream
    # leaves it; cached if it ran), and with one from scratch: the same intervals too (BCa's jackknife included).
    two = _reproduce(ws, "--jobs", "2", "--bootstrap", "60")
    assert two.returncode == 0, two.stderr[-3000:]
    one = tmp_path / "ws"
    done = _reproduce(one, "--jobs", "1", "--bootstrap", "60")
    assert done.returncode == 0, done.stderr[-3000:]
    assert (one / "reports" / "tables.json").read_bytes() == tables
    for name in ("tables_generated_lab.json", "intervals.json", "intervals_generated_lab.json", "tables.md"):
        if (ws / "reports" / name).exists() or name in ("tables_generated_lab.json", "intervals.json"):
            assert (one / "reports" / name).read_bytes() == (ws / "reports" / name).read_bytes(), name
    for det in sorted((ws / "models" / "annotation").glob("detector-*.json")):
        assert (one / "models" / "annotation" / det.name).read_bytes() == det.read_bytes(), det.name
