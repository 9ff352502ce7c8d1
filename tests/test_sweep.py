"""``exeplan sweep`` and shared tracking (issue 17, items 3 and 4), through the real CLI.

A sweep of two small seeds (the small workspace's sizes) on local processes into the sweep's own store;
then a real ``mlflow server`` on 127.0.0.1 that ``exeplan train`` and a sweep on the session's Ray
instance (``--address``) log to, read back through the server.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from exeplan.evaluation.sweep import HEADLINES, metric_key

ROOT = Path(__file__).resolve().parents[1]
SMALL = ["--crowd-workers", "30", "--volunteers", "5", "--n-unlabelled", "60", "--bootstrap", "50", "--no-simulate"]


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("MLFLOW_")}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    return {**env, **extra}


def _exeplan(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run([sys.executable, "-m", "exeplan.cli", *args], capture_output=True, text=True,
                          env=env or _env(), cwd=ROOT, timeout=900, check=False)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    return proc


def _runs(client, experiment_id: str) -> list:  # type: ignore[no-untyped-def]
    return client.search_runs([experiment_id], max_results=1000)


@pytest.mark.slow
def test_sweep_on_processes_summarises_the_seeds_and_logs_child_runs(tmp_path: Path) -> None:
    from mlflow import MlflowClient

    ws = tmp_path / "sweep"
    proc = _exeplan("sweep", "--workspace", str(ws), "--seeds", "3", "4", "--workers", "2", *SMALL)
    data = json.loads((ws / "sweep.json").read_text(encoding="utf-8"))
    assert data["seeds"] == [3, 4] and data["engine"] == "local" and data["workers"] == 2
    for label, path in HEADLINES:  # each summary is of the numbers in the seeds' own tables.json
        values = []
        for seed in (3, 4):
            tree = json.loads((ws / f"seed-{seed}" / "reports" / "tables.json").read_text(encoding="utf-8"))
            for key in path:
                tree = tree[key]
            values.append(float(tree))
            assert data["per_seed"][str(seed)][label] == pytest.approx(float(tree))
        s = data["summary"][label]
        assert (s["min"], s["max"], s["n"]) == (min(values), max(values), 2)
        assert s["mean"] == pytest.approx(sum(values) / 2)
        png = ws / "figures" / f"{metric_key(label)}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert data["summary"]["exePlan validated in MuJoCo"]["n"] == 0  # --no-simulate: not made, not invented
    md = (ws / "sweep.md").read_text(encoding="utf-8")
    assert md.startswith("| number (2 seeds: 3 4) | mean | min | max |")
    assert md in proc.stdout

    client = MlflowClient(f"sqlite:///{ws / 'mlflow.db'}")
    runs = _runs(client, client.get_experiment_by_name("exeplan").experiment_id)
    by_name = {}
    for r in runs:
        by_name.setdefault(r.info.run_name, []).append(r)
    (sweep_run,) = by_name["sweep"]
    seeds = {r.info.run_name: r for r in runs if r.data.tags.get("mlflow.parentRunId") == sweep_run.info.run_id}
    assert set(seeds) == {"seed-3", "seed-4"}
    assert seeds["seed-3"].data.metrics["table_4_exeplan_precision"] == pytest.approx(
        data["per_seed"]["3"]["Table 4 exePlan precision"])
    assert sweep_run.data.metrics["table_4_exeplan_precision_max"] == pytest.approx(
        data["summary"]["Table 4 exePlan precision"]["max"])
    # Each seed's reproduce run (and its stages) sits under that seed's run, in the same experiment.
    reproduce = by_name["reproduce"]
    assert {r.data.tags["mlflow.parentRunId"] for r in reproduce} == {r.info.run_id for r in seeds.values()}
    assert len(by_name["reproduce-train"]) == 2


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def mlflow_server(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    """A real MLflow tracking server on 127.0.0.1 (SQLite backend, proxied artifacts in a folder)."""
    port = _free_port()
    artifacts = tmp_path / "server-artifacts"
    log = (tmp_path / "server.log").open("w")
    proc = subprocess.Popen([sys.executable, "-m", "mlflow", "server", "--host", "127.0.0.1", "--port", str(port),
                             "--backend-store-uri", f"sqlite:///{tmp_path / 'server.db'}",
                             "--artifacts-destination", str(artifacts), "--workers", "1"],
                            stdout=log, stderr=subprocess.STDOUT, env=_env(), cwd=tmp_path)
    uri = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(f"{uri}/health", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            assert proc.poll() is None, (tmp_path / "server.log").read_text()[-3000:]
            assert time.monotonic() < deadline, "the MLflow server did not come up in 120 s"
            time.sleep(0.5)
        yield uri, artifacts
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


@pytest.mark.slow
def test_train_and_a_ray_sweep_log_to_a_tracking_server(small_workspace: Path, ray_session, mlflow_server,
                                                        tmp_path: Path) -> None:
    from mlflow import MlflowClient

    uri, artifacts = mlflow_server
    ws = tmp_path / "ws"
    shutil.copytree(small_workspace, ws)
    local_runs = _local_run_count(ws)
    _exeplan("train", "--workspace", str(ws), "--tracking-uri", uri)
    address = ray_session.get_runtime_context().gcs_address  # the sweep joins the session's Ray instance
    sweep_ws = tmp_path / "sweep"
    _exeplan("sweep", "--workspace", str(sweep_ws), "--seeds", "5", "6", "--engine", "ray", "--address", address,
             *SMALL, env=_env(MLFLOW_TRACKING_URI=uri))  # the environment variable, this time

    client = MlflowClient(uri)
    runs = _runs(client, client.get_experiment_by_name("exeplan").experiment_id)
    # The one top-level train run (each seed's reproduce has a nested one too).
    (train_run,) = [r for r in runs if r.info.run_name == "train" and "mlflow.parentRunId" not in r.data.tags]
    assert train_run.data.metrics  # the training's numbers, read back through the server
    (sweep_run,) = [r for r in runs if r.info.run_name == "sweep"]
    assert sweep_run.data.params["engine"] == "ray"
    children = {r.info.run_name for r in runs if r.data.tags.get("mlflow.parentRunId") == sweep_run.info.run_id}
    assert children == {"seed-5", "seed-6"}
    summary = json.loads((sweep_ws / "sweep.json").read_text(encoding="utf-8"))["summary"]
    assert sweep_run.data.metrics["table_4_exeplan_recall_mean"] == pytest.approx(
        summary["Table 4 exePlan recall"]["mean"])
    # Nothing went to the workspaces' own stores; the artifacts went through the server to its folder.
    assert _local_run_count(ws) == local_runs
    assert not (sweep_ws / "mlflow.db").exists()
    logged = [a.path for a in client.list_artifacts(sweep_run.info.run_id, "sweep")]
    assert "sweep/sweep.json" in logged
    assert list(artifacts.rglob("sweep.json"))


def _local_run_count(ws: Path) -> int:
    """The runs in the workspace's own store (the small workspace's reproduce made some)."""
    from mlflow import MlflowClient

    client = MlflowClient(f"sqlite:///{ws / 'mlflow.db'}")
    return sum(len(_runs(client, e.experiment_id)) for e in client.search_experiments())
