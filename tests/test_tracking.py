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


def _clear_mlflow_env(monkeypatch: pytest.MonkeyPatch) -> None:
    for var in ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME", "MLFLOW_RUN_ID"):
        monkeypatch.delenv(var, raising=False)


def _snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _log_model_file(ws: Workspace, name: str, text: str) -> str:
    path = ws.models / name
    path.write_text(text, encoding="utf-8")
    with tracking.run(ws, "train") as active:
        mlflow.log_artifact(str(path), artifact_path="models")
    return active.info.run_id


def test_a_copied_workspace_writes_its_artifacts_into_itself(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Point 5 of issue 18: mlflow.db held the original's absolute artifact root, so the copy wrote there."""
    import shutil

    _clear_mlflow_env(monkeypatch)
    original = Workspace(tmp_path / "original")
    first = _log_model_file(original, "weights.json", "{}")
    copy = Workspace(tmp_path / "copy")
    shutil.copytree(original.root, copy.root)
    before = _snapshot(original.root)

    second = _log_model_file(copy, "weights.json", '{"copy": true}')

    assert _snapshot(original.root) == before  # not one byte of the original changed, mlflow.db included
    client = mlflow.tracking.MlflowClient(tracking_uri=copy.mlflow_uri)
    experiment = client.get_experiment_by_name(tracking.EXPERIMENT)
    assert experiment.artifact_location == copy.mlflow_artifacts.as_uri()
    for run_id, text in ((second, '{"copy": true}'), (first, "{}")):  # the new run and the copied one
        local = Path(client.download_artifacts(run_id, "models/weights.json", str(tmp_path / run_id)))
        assert local.read_text(encoding="utf-8") == text
        uri = client.get_run(run_id).info.artifact_uri
        assert uri.startswith(copy.mlflow_artifacts.as_uri() + "/"), uri
    assert (copy.mlflow_artifacts / second / "artifacts" / "models" / "weights.json").is_file()
    assert not (original.mlflow_artifacts / second).exists()


_INIT_SCRIPT = """
import sys, time
from pathlib import Path
from exeplan import tracking
from exeplan.workspace import Workspace
import mlflow  # imported before the start line: the race is in the store's creation, not in imports

ready, go, root = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
ready.touch()
while not go.exists():
    time.sleep(0.005)
tracking.use_workspace(Workspace(root))
print(mlflow.get_experiment_by_name(tracking.EXPERIMENT).experiment_id)
"""


def test_two_processes_initialise_a_fresh_store_at_once(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Point 6 of issue 18: two first uses of a store at once failed one ("duplicate column name: step")."""
    import subprocess
    import sys
    import time

    import exeplan

    _clear_mlflow_env(monkeypatch)
    code = Path(exeplan.__file__).resolve().parent.parent
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(code), os.environ.get("PYTHONPATH")])))
    root, go = tmp_path / "ws", tmp_path / "go"
    ready = [tmp_path / f"ready{i}" for i in range(2)]
    procs = [subprocess.Popen([sys.executable, "-c", _INIT_SCRIPT, str(r), str(go), str(root)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for r in ready]
    deadline = time.monotonic() + 120
    while not all(r.exists() for r in ready) and time.monotonic() < deadline:
        time.sleep(0.01)
    go.touch()  # both start creating the store together
    outs = [p.communicate(timeout=300) for p in procs]
    for proc, (_out, err) in zip(procs, outs, strict=True):
        assert proc.returncode == 0, err[-2000:]
    assert len({out.strip() for out, _ in outs}) == 1  # one experiment, found by both
