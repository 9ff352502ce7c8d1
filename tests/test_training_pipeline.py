"""``exeplan train`` end to end on a small simulated crowd: models saved without pickles, MLflow run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from exeplan.planning.planner import Planner, models_present
from exeplan.training.pipeline import TrainConfig, train
from exeplan.workspace import Workspace


@pytest.mark.slow
def test_train_on_a_small_crowd_and_plan(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    ws = Workspace(tmp_path / "ws")
    result = train(ws, TrainConfig(seed=3, crowd_workers=40), log=lambda m: None)
    assert models_present(ws)
    for name in ("detector.json", "mln_weights.json", "mln_weights.csv", "knowledge.json", "training.json"):
        assert (ws.models / name).exists()
    assert not list(ws.models.glob("*.pkl")) and not list(ws.models.glob("*.pickle"))
    assert (ws.reports / "fig9_mln_weights.png").read_bytes()[:4] == b"\x89PNG"
    weights = json.loads((ws.models / "mln_weights.json").read_text())
    assert weights["tasks"] == ["drill", "clean", "install"] and len(weights["formulas"]) == 9
    assert result.ssvm_iterations >= 1 and result.train_accuracy > 0.8

    import mlflow

    mlflow.set_tracking_uri(ws.mlflow_uri)
    run = mlflow.get_run(result.run_id)
    assert {"C", "tol", "seed", "data_hash"} <= set(run.data.params)
    assert {"ssvm.iterations", "ssvm.final_gap", "ssvm.train_accuracy"} <= set(run.data.metrics)
    arts = {a.path for a in mlflow.MlflowClient().list_artifacts(result.run_id, "models")}
    assert {"models/mln_weights.json", "models/mln_weights.csv", "models/fig9_mln_weights.png",
            "models/detector.json"} <= arts

    plan = Planner.load(ws).plan("Drill a hole at the center, then clean the dust there.", id="t")
    assert plan.subgoals == ("DrillHole", "CleanSpot") and plan.executable


@pytest.mark.slow
def test_train_with_self_trained_labels(tmp_path: Path) -> None:
    ws = Workspace(tmp_path / "ws")
    result = train(ws, TrainConfig(seed=4, crowd_workers=40, labels="selftrain"), log=lambda m: None,
                   track=False)
    assert models_present(ws) and result.run_id is None
    info = json.loads((ws.models / "training.json").read_text())
    assert info["config"]["labels"] == "selftrain" and info["n_units"] > 100


@pytest.mark.slow
def test_train_in_a_copied_workspace_leaves_the_original_untouched(tmp_path: Path,
                                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Point 5 of issue 18: the copy's mlflow.db pointed at the original's mlartifacts/."""
    import shutil

    import mlflow

    for var in ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME", "MLFLOW_RUN_ID"):
        monkeypatch.delenv(var, raising=False)
    original, copy = Workspace(tmp_path / "original"), Workspace(tmp_path / "copy")
    train(original, TrainConfig(seed=3, crowd_workers=40), log=lambda m: None)
    shutil.copytree(original.root, copy.root)
    before = {p: p.read_bytes() for p in sorted(original.root.rglob("*")) if p.is_file()}

    result = train(copy, TrainConfig(seed=3, crowd_workers=40), log=lambda m: None)

    after = {p: p.read_bytes() for p in sorted(original.root.rglob("*")) if p.is_file()}
    assert after == before
    run = mlflow.MlflowClient(tracking_uri=copy.mlflow_uri).get_run(result.run_id)
    assert Path(run.info.artifact_uri.removeprefix("file://")).is_relative_to(copy.root)
    assert (copy.mlflow_artifacts / result.run_id / "artifacts" / "models" / "mln_weights.json").is_file()
