"""Experiment tracking in MLflow: one place that points MLflow at the workspace's store.

The default store is the SQLite file ``WORKSPACE/mlflow.db`` with artifacts in ``WORKSPACE/mlartifacts``;
``MLFLOW_TRACKING_URI`` overrides it (DESIGN section 8). Runs carry the code version from git.
"""

from __future__ import annotations

import logging
import os
import sqlite3
import subprocess
from collections.abc import Iterator, Mapping
from contextlib import closing, contextmanager
from pathlib import Path
from typing import Any

from exeplan.workspace import Workspace, file_lock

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
    # Its warnings are left alone: they are MLflow's to give, and a filter here would hide them process-wide.
    for name in ("mlflow", "alembic", "alembic.runtime.migration"):
        logging.getLogger(name).setLevel(logging.WARNING)
    os.environ.setdefault("MLFLOW_ENABLE_ARTIFACTS_PROGRESS_BAR", "false")


_MLFLOW_ENV = ("MLFLOW_TRACKING_URI", "MLFLOW_EXPERIMENT_ID", "MLFLOW_EXPERIMENT_NAME")

#: The lock file beside ``mlflow.db`` under which the store is created, migrated and pointed at the workspace.
LOCK_FILE = ".mlflow.lock"

#: The columns of MLflow's SQL store that hold an absolute artifact location under the experiment's root.
_ARTIFACT_COLUMNS = (("runs", "artifact_uri"), ("logged_models", "artifact_location"))


def use_workspace(workspace: Workspace) -> str:
    """Point MLflow at the workspace's store and select the ``exeplan`` experiment; returns the URI.

    The first use of a store creates its tables and runs MLflow's migrations; two processes doing that
    at once fail one of them ("duplicate column name"), so it happens under a lock in the workspace
    (:data:`LOCK_FILE`). Under the same lock the experiment's artifact location is made this
    workspace's ``mlartifacts/`` (see :func:`_repoint_artifacts`).

    MLflow's ``set_tracking_uri`` and ``set_experiment`` also write ``MLFLOW_TRACKING_URI`` and
    ``MLFLOW_EXPERIMENT_ID`` into the environment (for child processes). They are put back as the user
    had them: otherwise the next workspace in this process, or a child process, would take this one's
    store or an experiment id its own store does not have.
    """
    import mlflow

    _quiet_mlflow()
    users = {k: os.environ.get(k) for k in _MLFLOW_ENV}
    uri = workspace.mlflow_uri
    own_store = not users["MLFLOW_TRACKING_URI"]
    try:
        with file_lock(workspace.root / LOCK_FILE):
            mlflow.set_tracking_uri(uri)
            experiment = mlflow.get_experiment_by_name(EXPERIMENT)  # the store's first use creates it
            if os.environ.get("MLFLOW_RUN_ID") or users["MLFLOW_EXPERIMENT_ID"] or users["MLFLOW_EXPERIMENT_NAME"]:
                return uri  # launched by `mlflow run` (or told which experiment): keep the run and experiment it chose
            root = workspace.mlflow_artifacts.as_uri()
            if experiment is None:
                mlflow.create_experiment(EXPERIMENT, artifact_location=root if own_store else None)
            elif own_store and experiment.artifact_location != root:
                _repoint_artifacts(workspace.mlflow_db, experiment.experiment_id, experiment.artifact_location, root)
            mlflow.set_experiment(EXPERIMENT)
        return uri
    finally:
        for key, value in users.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _repoint_artifacts(db: Path, experiment_id: str, old_root: str, new_root: str) -> None:
    """Make the experiment's artifact root ``new_root`` in the SQLite store ``db``.

    MLflow keeps an experiment's artifact root as an absolute URI, and gives each new run the URI
    under it, so a copied or moved workspace would write its new runs' artifacts into the original's
    ``mlartifacts/``. MLflow has no call to change an experiment's location, hence the SQL. The
    runs' (and logged models') URIs under the old root move too when that root was a workspace's
    ``mlartifacts`` (whose files the copy holds), so that the copy reads its own artifacts.
    """
    with closing(sqlite3.connect(db, timeout=60)) as con, con:
        con.execute("UPDATE experiments SET artifact_location = ? WHERE experiment_id = ?",
                    (new_root, int(experiment_id)))
        if not old_root.rstrip("/").endswith("/mlartifacts"):
            return
        tables = {row[0] for row in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        prefix = old_root.rstrip("/") + "/"
        for table, column in _ARTIFACT_COLUMNS:
            if table in tables:
                # The names are the fixed ones above; substr, not LIKE, since a path may hold LIKE's _ and %.
                con.execute(f"UPDATE {table} SET {column} = ? || substr({column}, ?) "
                            f"WHERE experiment_id = ? AND substr({column}, 1, ?) = ?",
                            (new_root.rstrip("/") + "/", len(prefix) + 1, int(experiment_id), len(prefix), prefix))


@contextmanager
def run(workspace: Workspace, name: str, *, params: Mapping[str, Any] | None = None,
        nested: bool = False, tags: Mapping[str, str] | None = None) -> Iterator[Any]:
    """An MLflow run with params and the code version.

    The run is nested under the active run when there is one (so a stage logs the same way on its
    own and under ``exeplan reproduce``'s parent run), or when ``nested`` asks for it. A parameter
    whose value is None (an option left to its default) is not logged: MLflow would store the string
    ``'None'``.
    """
    import mlflow

    if mlflow.active_run() is None:
        use_workspace(workspace)  # inside an active run the store is already chosen
    with mlflow.start_run(run_name=name, nested=nested or mlflow.active_run() is not None) as active:
        mlflow.set_tags({"exeplan.code_version": code_version(), **(tags or {})})
        if params:
            mlflow.log_params({k: v for k, v in params.items() if v is not None})
        yield active


def log_metrics(metrics: Mapping[str, float | None], step: int | None = None) -> None:
    """Log numbers to the active run (names must follow MLflow's rules; see ``metric_name``).

    An undefined value (``None``: a Table 3 recall of a formula no gold instruction has) is not logged.
    """
    import mlflow

    mlflow.log_metrics({k: float(v) for k, v in metrics.items() if v is not None}, step=step)
