"""The planner as a registered MLflow model, the corpus as the train run's input, one metric naming scheme,
no 'None' parameters and no process-wide warning filter (issue 19 item 3), on the session's small workspace."""

from __future__ import annotations

import json
import re
import shutil
import warnings
from pathlib import Path
from typing import Any

import mlflow
import pandas as pd
import pytest
from mlflow.tracking import MlflowClient

from exeplan import tracking
from exeplan.cli import main as exeplan
from exeplan.mlflow_model import REGISTERED_NAME
from exeplan.workspace import Workspace


@pytest.fixture
def clean_mlflow_env(monkeypatch: pytest.MonkeyPatch) -> None:
    for var in ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME", "MLFLOW_RUN_ID"):
        monkeypatch.delenv(var, raising=False)


def _runs(ws: Path) -> list[Any]:
    client = MlflowClient(tracking_uri=Workspace(ws).mlflow_uri)
    exp = client.get_experiment_by_name(tracking.EXPERIMENT)
    return client.search_runs([exp.experiment_id], max_results=1000)


def _instructions(ws: Path, n: int) -> list[dict[str, Any]]:
    rows = [json.loads(line) for line in (ws / "crowd" / "lab.jsonl").read_text(encoding="utf-8").splitlines()]
    return [{"id": r["id"], "text": r["text"], "world": r["world"]} for r in rows[:n]]


def test_the_registered_model_plans_as_exeplan_plan_does(small_workspace: Path, tmp_path: Path,
                                                         clean_mlflow_env: None) -> None:
    ws = tmp_path / "ws"
    shutil.copytree(small_workspace, ws)  # this test trains again: never in the shared workspace
    assert exeplan(["train", "--workspace", str(ws)]) == 0
    client = MlflowClient(tracking_uri=Workspace(ws).mlflow_uri)
    versions = sorted(int(v.version) for v in client.search_model_versions(f"name='{REGISTERED_NAME}'"))
    assert versions == [1, 2]  # reproduce's training, then this one: a version per training

    rows = _instructions(ws, 12)
    rows[3] = {"id": rows[3]["id"], "text": rows[3]["text"], "world": json.dumps(rows[3]["world"])}  # JSON text too
    rows.append({"id": "no-text", "text": "", "world": None})  # an error line, as exeplan plan writes it
    lines = [{k: v for k, v in r.items() if v is not None} for r in rows]
    lines[3]["world"] = json.loads(lines[3]["world"])  # the same world, as an object in the file
    (tmp_path / "in.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines), encoding="utf-8")
    assert exeplan(["plan", "--workspace", str(ws), "--in", str(tmp_path / "in.jsonl"),
                    "--out", str(tmp_path / "out.jsonl")]) == 0
    expected = [json.loads(line) for line in (tmp_path / "out.jsonl").read_text(encoding="utf-8").splitlines()]

    mlflow.set_tracking_uri(Workspace(ws).mlflow_uri)
    try:
        model = mlflow.pyfunc.load_model(f"models:/{REGISTERED_NAME}/latest")
        got = model.predict(pd.DataFrame({"id": [r["id"] for r in rows], "text": [r["text"] for r in rows],
                                          "world": [r["world"] for r in rows]}))
        # Without ids the rows are named by number, as exeplan plan names lines without one.
        unnamed = model.predict(pd.DataFrame({"text": [rows[0]["text"]], "world": [rows[0]["world"]]}))
    finally:
        mlflow.set_tracking_uri(None)
    assert got == expected
    assert expected[-1]["error"] and expected[0]["executable"] in (True, False)
    assert unnamed == [{**expected[0], "id": "1"}]
    meta = model.metadata
    assert [c["name"] for c in meta.signature.inputs.to_dict()] == ["text", "world", "id"]
    assert meta.saved_input_example_info is not None

    # The train run behind the latest version records the corpus it learned from, and the English model.
    latest = client.get_model_version(REGISTERED_NAME, str(versions[-1]))
    run = client.get_run(latest.run_id)
    (dataset_input,) = run.inputs.dataset_inputs
    dataset = dataset_input.dataset
    assert dataset.name == "corpus" and len(dataset.digest) >= 8
    assert json.loads(dataset.source)["uri"].endswith("instructions.parquet")
    assert run.data.params["parser_model"] == expected[0]["provenance"]["parser_model"]
    assert run.data.params["parser_model_version"] == expected[0]["provenance"]["parser_model_version"]


def test_plans_carry_their_provenance(small_workspace: Path) -> None:
    plans = [json.loads(line) for line in
             (small_workspace / "reports" / "plans_exeplan.jsonl").read_text(encoding="utf-8").splitlines()]
    from exeplan import __version__
    from exeplan.annotation.parsing import model_provenance

    assert plans and all(p["provenance"] == {"exeplan": __version__, **dict(model_provenance())} for p in plans)


def test_one_metric_naming_scheme_and_no_none_params(small_workspace: Path, clean_mlflow_env: None) -> None:
    runs = _runs(small_workspace)
    names = {m for r in runs for m in r.data.metrics}
    assert "table3.SVM.TC.Average.recall" in names and "heldout.table3.SVM.TC.Average.recall" in names
    # No classifier and feature space glued into one part, no underscore-joined cell paths.
    glued = [m for m in names if re.search(r"(^|\.)(SVM|NB)_(TC|nonTC)|^lab_", m)]
    assert glued == []
    # Every name is dotted parts of word characters (and '-', as in "upper-right").
    assert all(re.fullmatch(r"[\w\-]+(\.[\w\-]+)*", m) for m in names), sorted(names)
    params = [(r.info.run_name, k) for r in runs for k, v in r.data.params.items() if v == "None"]
    assert params == []
    parent = next(r for r in runs if r.info.run_name == "reproduce")
    assert parent.data.params["parser_model"] and "instructions" not in parent.data.params  # its default: None


def test_mlflow_warnings_are_not_muted_for_the_process(tmp_path: Path, clean_mlflow_env: None) -> None:
    before = list(warnings.filters)
    with tracking.run(Workspace(tmp_path / "ws"), "probe"):
        pass
    assert warnings.filters == before
