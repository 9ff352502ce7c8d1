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


def test_baseline_is_only_for_the_reproduce_benchmark() -> None:
    out = subprocess.run([sys.executable, "-m", "benchmarks", "parse", "--baseline", "HEAD"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "--baseline is for the reproduce benchmark" in out.stderr


def test_baseline_comparison_reads_stage_lines_and_table_differences(tmp_path: Path) -> None:
    from benchmarks.bench_reproduce import _differences, _export, stage_seconds

    log = "[1/8] crowd     done in 3.6 s (elapsed 4 s): x\n[4/8] selftrain running ...\n[4/8] selftrain done in 236.9 s"
    assert stage_seconds(log) == {"crowd": 3.6, "selftrain": 236.9}
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text('{"table3": {"SVM": {"TC": 0.9, "nonTC": 0.8}}, "lab": {"n": 3}}')
    b.write_text('{"table3": {"SVM": {"TC": 0.9, "nonTC": 0.7}}, "lab": {"n": 3}, "new": 1}')
    assert _differences(a, b) == ["new", "table3.SVM.nonTC"]
    tree = tmp_path / "tree"
    commit = _export(ROOT, "HEAD", tree)
    assert len(commit) == 40 and (tree / "exeplan" / "__init__.py").exists()
