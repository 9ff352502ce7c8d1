"""The benchmark suite cannot rot silently: every module imports and has ``run``, the runner has ``--help``.

Nothing heavy runs here; CI runs ``python -m benchmarks --quick`` separately.
"""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks.__main__ import BENCHMARKS

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", BENCHMARKS)
def test_benchmark_module_has_run(name: str) -> None:
    module = importlib.import_module(f"benchmarks.bench_{name.replace('-', '_')}")
    assert callable(module.run)
    assert "quick" in inspect.signature(module.run).parameters


def test_runner_help() -> None:
    out = subprocess.run([sys.executable, "-m", "benchmarks", "--help"], cwd=ROOT, capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0
    assert "--quick" in out.stdout and "--out" in out.stdout


def test_runner_rejects_an_unknown_benchmark() -> None:
    out = subprocess.run([sys.executable, "-m", "benchmarks", "no-such-benchmark"], cwd=ROOT, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode != 0
    assert "unknown benchmark" in out.stderr
