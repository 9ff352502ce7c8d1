"""MLflow tracking: the workspace's own store, nesting, and the user's MLFLOW_TRACKING_URI."""

from __future__ import annotations

import os
from pathlib import Path

import mlflow
import pytest

from exeplan import tracking
from exeplan.workspace import Workspace


def test_each_workspace_keeps_its_own_store(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for var in ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME", "MLFLOW_RUN_ID"):
        monkeypatch.delenv(var, raising=False)
    a, b = Workspace(tmp_path / "a"), Workspace(tmp_path / "b")
    with tracking.run(a, "first", params={"x": 1}) as run_a, tracking.run(a, "child") as child:
        tracking.log_metrics({"m": 1.0})
    # MLflow's exports were undone: a child process would otherwise inherit this store's experiment id.
    assert "MLFLOW_TRACKING_URI" not in os.environ and "MLFLOW_EXPERIMENT_ID" not in os.environ
    with tracking.run(b, "second"):
        pass
    assert (tmp_path / "a" / "mlflow.db").exists() and (tmp_path / "b" / "mlflow.db").exists()
    client = mlflow.tracking.MlflowClient(tracking_uri=a.mlflow_uri)
    assert client.get_run(child.info.run_id).data.tags["mlflow.parentRunId"] == run_a.info.run_id
    assert client.get_run(run_a.info.run_id).data.params == {"x": "1"}
    assert "exeplan.code_version" in client.get_run(run_a.info.run_id).data.tags
    names = {r.info.run_name for r in mlflow.tracking.MlflowClient(tracking_uri=b.mlflow_uri).search_runs(
        [mlflow.tracking.MlflowClient(tracking_uri=b.mlflow_uri).get_experiment_by_name("exeplan").experiment_id])}
    assert names == {"second"}
