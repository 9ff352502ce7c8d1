"""The benchmark suite cannot rot silently: every module imports and has ``run``, the runner has ``--help``.

Nothing heavy runs here; CI runs ``python -m benchmarks --quick`` separately.
"""

from __future__ import annotations

import importlib
import inspect
import json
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


def test_out_dash_writes_only_the_json_to_stdout() -> None:
    out = subprocess.run([sys.executable, "-m", "benchmarks", "import", "--quick", "--out", "-"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    results = json.loads(out.stdout)  # nothing else on stdout: the table and progress went to stderr
    assert results["quick"] is True and "planner_import_ms" in results["benchmarks"]["import"]
    assert "import " in out.stderr and "no heavy library" in out.stderr


def test_scale_out_table_shows_each_ratio_and_ray_start_apart() -> None:
    from benchmarks.bench_scale_out import table

    r = {"cores": 2, "ray_cpus": 2, "instructions": 600, "plans": 60, "ray_start_seconds": 12.0,
         "sweep_seeds": 4, "sweep_sequential_seconds": 400.0, "sweep_ray_seconds": 250.0, "sweep_local_seconds": 240.0,
         "sweep_ratio": 1.6, "sweep_local_ratio": 400 / 240}
    for name, wall, marginal in (("plan_local", 30.0, 32.0), ("plan_ray", 20.0, 50.0), ("simulate_local", 1.0, 1.1),
                                 ("simulate_jobs", 1.8, 2.0), ("simulate_ray", 1.5, 1.9)):
        r.update({f"{name}_per_second": wall, f"{name}_seconds": 600 / wall, f"{name}_marginal_per_second": marginal,
                  f"{name}_setup_seconds": 3.0})
    for key, base, other in (("plan_ratio", "plan_local", "plan_ray"), ("simulate_ratio", "simulate_local",
                                                                          "simulate_ray"),
                             ("simulate_jobs_ratio", "simulate_local", "simulate_jobs")):
        r[key] = r[f"{other}_per_second"] / r[f"{base}_per_second"]
        r[key + "_marginal"] = r[f"{other}_marginal_per_second"] / r[f"{base}_marginal_per_second"]
    r["plan_ratio_per_cpu"] = 0.8
    text = table(r)
    assert "0.80x per CPU second" in text
    assert "| Ray start (local instance, 2 CPUs), apart | | 12.0 s | |" in text
    assert "0.67x wall, **1.56x marginal**" in text  # plan: Ray over local
    assert "1.50x wall, **1.73x marginal**" in text  # simulate: Ray over one local job
    assert "**1.60x** |" in text  # the sweep: sequential over Ray


def test_scale_out_marginal_rates_per_second_and_per_cpu_second(tmp_path: Path) -> None:
    import benchmarks.bench_scale_out as bench

    full = tmp_path / "in.jsonl"
    full.write_text("".join(f"{i}\n" for i in range(8)), encoding="utf-8")
    # (wall, CPU) seconds of the full input and of its quarter (2 lines): 6 more lines cost 3 s and 1.5 CPU s
    runs = {"in.jsonl": (5.0, 4.0), "in-quarter.jsonl": (2.0, 2.5)}

    def command(inp: str, out: str) -> float:
        wall, cpu = runs[Path(inp).name]
        bench._LAST_CPU[0] = cpu
        return wall

    (f,) = bench._compare(8, False, {"x": command}, tmp_path, full).values()
    assert f["per_second"] == 8 / 5 and f["cores_used"] == 4 / 5
    assert f["marginal_per_second"] == 6 / 3 and f["setup_seconds"] == 1.0  # the quarter: 2 lines at 2/s + 1 s
    assert f["marginal_per_cpu_second"] == 6 / 1.5
