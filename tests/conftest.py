"""Shared fixtures.

``small_workspace``: one workspace per test session made by the real stages at a small size:
``exeplan reproduce`` with a simulated crowd of 30 workers, 5 lab volunteers, 60 unlabelled units for
self-training and 50 bootstrap resamples, without the MuJoCo validation (store, models, MLflow runs,
``reports/`` with tables.json, intervals.json, plans and figures). Treat it as read-only; a test that
writes copies it first (see ``tests/test_dashboards.py``).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from exeplan.cli import main as exeplan

# Nothing fetches from the network: the Hugging Face libraries (the export's tests) read these when imported.
os.environ.setdefault("HF_DATASETS_OFFLINE", "1")
os.environ.setdefault("HF_HUB_OFFLINE", "1")


@pytest.fixture(scope="module")
def planner():  # type: ignore[no-untyped-def]
    """A planner with the keyword detector stand-in (:func:`planning_helpers.keyword_planner`): the phrasing tests
    test planning, not the detector."""
    from planning_helpers import keyword_planner

    return keyword_planner()


@pytest.fixture(scope="module")
def parser():  # type: ignore[no-untyped-def]
    """The real parser (the installed English model), without progress output."""
    from exeplan.annotation.parsing import Parser

    return Parser(progress=False)


@pytest.fixture(scope="session")
def small_workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ws = tmp_path_factory.mktemp("small_workspace") / "ws"
    assert exeplan(["reproduce", "--workspace", str(ws), "--workers", "30", "--volunteers", "5",
                    "--n-unlabelled", "60", "--bootstrap", "50", "--no-simulate"]) == 0
    return ws


@pytest.fixture(scope="session")
def ray_session():  # type: ignore[no-untyped-def]
    """One local Ray instance (2 CPUs, no dashboard, this host only) for every Ray test of the session.

    Starting Ray takes seconds; the engine (:func:`exeplan.distributed.connected`) uses an instance this
    process already has, so the CLI run in-process shares this one. Shut down at the end of the session.
    """

    import ray

    from exeplan.distributed import local_instance_settings

    local_instance_settings()  # as the engine's own local instance
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False,
             _node_ip_address="127.0.0.1")
    try:
        yield ray
    finally:
        ray.shutdown()
