"""Shared fixtures.

``small_workspace``: one workspace per test session made by the real stages at a small size (the
simulated crowd with 30 workers and 5 lab volunteers, ingested, and ``exeplan train``, logged to the
workspace's MLflow store). Treat it as read-only; a test that writes copies it first (see
``tests/test_dashboards.py``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from exeplan.cli import main as exeplan


@pytest.fixture(scope="session")
def small_workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ws = tmp_path_factory.mktemp("small_workspace") / "ws"
    where = ["--workspace", str(ws)]
    assert exeplan(["collection", "simulate", "--workers", "30", "--volunteers", "5", *where]) == 0
    batches = sorted(str(p) for p in (ws / "crowd").glob("*.csv"))
    assert exeplan(["collection", "ingest", "--quiet", *batches, *where]) == 0
    assert exeplan(["train", *where]) == 0
    return ws
