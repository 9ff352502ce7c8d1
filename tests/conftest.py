"""Shared fixtures.

``small_workspace``: one workspace per test session made by the real stages at a small size:
``exeplan reproduce`` with a simulated crowd of 30 workers, 5 lab volunteers, 60 unlabelled units for
self-training and 50 bootstrap resamples, without the MuJoCo validation (store, models, MLflow runs,
``reports/`` with tables.json, intervals.json, plans and figures). Treat it as read-only; a test that
writes copies it first (see ``tests/test_dashboards.py``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from exeplan.cli import main as exeplan


@pytest.fixture(scope="session")
def small_workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ws = tmp_path_factory.mktemp("small_workspace") / "ws"
    assert exeplan(["reproduce", "--workspace", str(ws), "--workers", "30", "--volunteers", "5",
                    "--n-unlabelled", "60", "--bootstrap", "50", "--no-simulate"]) == 0
    return ws
