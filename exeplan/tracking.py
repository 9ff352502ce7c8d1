"""Experiment tracking in MLflow: one place that points MLflow at the workspace's store.

The default store is the SQLite file ``WORKSPACE/mlflow.db`` with artifacts in ``WORKSPACE/mlartifacts``;
``MLFLOW_TRACKING_URI`` overrides it (DESIGN section 8). Runs carry the code version from git.
"""

from __future__ import annotations

import logging
import os
import subprocess
import warnings
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from exeplan.workspace import Workspace

EXPERIMENT = "exeplan"


def code_version() -> str:
    """The git commit of the code (with ``-dirty`` when it has uncommitted changes), or ``unknown``."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                             check=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, check=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return f"{rev}-dirty" if dirty else rev


def _quiet_mlflow() -> None:
    # MLflow's SQLite store logs every schema migration at INFO on first use; users need none of it.
    for name in ("mlflow", "alembic", "alembic.runtime.migration"):
        logging.getLogger(name).setLevel(logging.WARNING)
    warnings.filterwarnings("ignore", module="mlflow")
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")


_MLFLOW_ENV = ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME")


def use_workspace(workspace: Workspace) -> str:
    """Point MLflow at the workspace's store and select the ``exeplan`` experiment; returns the URI.

    MLflow's ``set_tracking_uri`` and ``set_experiment`` also write ``MLFLOW_TRACKING_URI`` and
    ``MLFLOW_EXPERIMENT_ID`` into the environment (for child processes). They are put back as the user
    had them: otherwise the next workspace in this process, or a child process, would take this one's
    store or an experiment id its own store does not have.
    """
    import mlflow

    _quiet_mlflow()
    users = {k: os.environ.get(k) for k in _MLFLOW_ENV}
    uri = workspace.mlflow_uri
    try:
        mlflow.set_tracking_uri(uri)
        if os.environ.get("MLFLOW_RUN_ID") or users["MLFLOW_EXPERIMENT_ID"] or users["MLFLOW_EXPERIMENT_NAME"]:
            return uri  # launched by `mlflow run` (or told which experiment): keep the run and experiment it chose
        if mlflow.get_experiment_by_name(EXPERIMENT) is None:
            artifact_root = None if users["MLFLOW_TRACKING_URI"] else workspace.mlflow_artifacts.as_uri()
            mlflow.create_experiment(EXPERIMENT, artifact_location=artifact_root)
        mlflow.set_experiment(EXPERIMENT)
        return uri
    finally:
        for key, value in users.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextmanager
def run(workspace: Workspace, name: str, *, params: Mapping[str, Any] | None = None,
        nested: bool = False, tags: Mapping[str, str] | None = None) -> Iterator[Any]:
    """An MLflow run with params and the code version.

    The run is nested under the active run when there is one (so a stage logs the same way on its
    own and under ``exeplan reproduce``'s parent run), or when ``nested`` asks for it.
    """
    import mlflow

    if mlflow.active_run() is None:
        use_workspace(workspace)  # inside an active run the store is already chosen
    with mlflow.start_run(run_name=name, nested=nested or mlflow.active_run() is not None) as active:
        mlflow.set_tags({"exeplan.code_version": code_version(), **(tags or {})})
        if params:
            mlflow.log_params({k: v for k, v in params.items()})
        yield active


def log_metrics(metrics: Mapping[str, float | None], step: int | None = None) -> None:
    """Log numbers to the active run (names must follow MLflow's rules; see ``metric_name``).

    An undefined value (``None``: a Table 3 recall of a formula no gold instruction has) is not logged.
    """
    import mlflow

    mlflow.log_metrics({k: float(v) for k, v in metrics.items() if v is not None}, step=step)
