"""The README is a user's guide and the numbers of the docs are rendered, not typed (issue 20)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def _render_docs():
    spec = importlib.util.spec_from_file_location("render_docs", ROOT / "scripts" / "render_docs.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["render_docs"] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


rd = _render_docs()


def test_the_readme_is_a_guide_of_at_most_25000_characters_with_the_two_commands() -> None:
    text = README.read_text(encoding="utf-8")
    assert len(text) <= 25_000, f"README.md has {len(text)} characters"
    assert "bash scripts/setup && exeplan reproduce" in text
    assert "bash scripts/setup --test && python -m pytest" in text
    for page in ("docs/results.md", "docs/performance.md", "docs/method.md", "docs/reliability.md"):
        assert f"]({page})" in text and (ROOT / page).exists()


def _pr(p: float, r: float) -> dict[str, float]:
    return {"precision": p, "recall": r}


def _lab(name: str, n: int, base: float) -> tuple[dict, dict]:
    """A small report of one lab set: every number ``base`` plus a cell-specific offset."""
    t3 = {f: _pr(base, base) for f in ("CleanSpot", "DrillHole", "InstallScrew", "tranIC")}
    t3["Average"] = _pr(base + 0.01, base + 0.02)
    tables = {
        "table3": {"SVM": {"TC": t3, "nonTC": {"Average": _pr(base, base)}},
                   "NB": {"TC": {"Average": _pr(base, base)}, "nonTC": {"Average": _pr(base, base)}},
                   "tfidf-svm": {"words+chars": {"Average": _pr(0.5, 0.6)}}},
        "table4": {m: {"Average": _pr(base, base)} for m in ("exeplan", "literal", "tfidf-svm")},
        "table5": {m: {"Average": {"mes_precision": base, "mes_recall": 0.876, "executable_proportion": base}}
                   for m in ("exeplan", "literal")},
        "executability": {"literal": 0.0, "exeplan": 0.9848},
        "lab": {"name": name, "n": n},
    }
    beyond = {m: {"executable_and_correct": 0.9515, "exact_subgoal_sequence": 0.9061, "validated_proportion": 0.94}
              for m in ("exeplan", "literal", "tfidf-svm")}
    intervals = {"beyond": beyond,
                 "beyond_intervals": {"exeplan.executable_and_correct": [0.9212, 0.9697],
                                      "exeplan.exact_subgoal_sequence": [0.8697, 0.9333]},
                 "by_writer_kind": {"terse operator": {m: {"exact_subgoal_sequence": 0.7, "executable_and_correct": 0.8}
                                                       for m in ("exeplan", "tfidf-svm")}}}
    return tables, intervals


@pytest.fixture
def workspace(tmp_path: Path) -> Path:
    reports = tmp_path / "reports"
    (reports / "generated_lab").mkdir(parents=True)
    for (tables, intervals), t_name, i_name in ((_lab("volunteers", 12, 0.8), "tables.json", "intervals.json"),
                                               (_lab("generated", 5, 0.9), "tables_generated_lab.json",
                                                "generated_lab/intervals.json")):
        (reports / t_name).write_text(json.dumps(tables))
        (reports / i_name).write_text(json.dumps(intervals))
    return tmp_path


def test_the_results_render_from_a_workspaces_tables(workspace: Path) -> None:
    r = rd.load_results(workspace, commit="abc1234")
    table = rd.results_table(r)
    assert "| | volunteers' lab set (12, default) | generated lab set (5) | paper |" in table
    # the cells come from the two tables.json files, the paper's column from exeplan.paper
    svm_tc = "| Table 3, SVM TC (exePlan's detector) formula detection P / R |"
    assert f"{svm_tc} 0.81 / 0.82 | 0.91 / 0.92 | 0.99 / 0.98 |" in table
    assert "| Table 5, exePlan MES mapping P / R | 0.80 / 0.88 | 0.90 / 0.88 | 0.98 / 0.97 |" in table
    assert "| executable plans, LI / exePlan | 0.00 / 0.98 | 0.00 / 0.98 | 0.03 / 0.95 |" in table
    page = rd.render_results(r)
    assert "commit abc1234" in page and "executable and reaching the goal 0.95 [0.92, 0.97]" in page
    assert "| terse operator | 0.70 / 0.70 | 0.80 / 0.80 |" in page
    assert table in page
    assert "The run's seed, commit abc1234" in page  # no MLflow store in the fixture: neither is guessed
    assert "Seed 41, commit abc1234" in rd.render_results(rd.load_results(workspace, commit="abc1234", seed=41))


def test_the_readme_block_is_replaced_between_its_marks(workspace: Path) -> None:
    r = rd.load_results(workspace, commit="abc1234")
    text = f"intro\n{rd.README_BEGIN}\nold numbers\n{rd.README_END}\noutro\n"
    new = rd.update_readme(text, r)
    assert new.startswith("intro\n") and new.endswith("\noutro\n") and "old numbers" not in new
    assert rd.results_table(r) in new and rd.update_readme(new, r) == new  # idempotent
    with pytest.raises(SystemExit, match="marks"):
        rd.update_readme("no marks here", r)


def test_a_missing_report_is_named(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match=r"tables\.json: missing"):
        rd.load_results(tmp_path)


def test_the_committed_pages_are_what_the_script_renders() -> None:
    # docs/performance.md is the rendering of the committed benchmark record ...
    bench = rd.DEFAULT_BENCHMARKS
    expected = rd.render_performance(json.loads(bench.read_text()), bench.relative_to(ROOT).as_posix())
    assert (ROOT / "docs" / "performance.md").read_text(encoding="utf-8") == expected
    # ... and the README's results block is the table of docs/results.md (rendered from one workspace)
    readme = README.read_text(encoding="utf-8")
    block = readme[readme.index(rd.README_BEGIN):readme.index(rd.README_END)]
    rows = [line for line in block.splitlines() if line.startswith("|")]
    assert len(rows) == 16
    results = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    assert "\n".join(rows) in results


def test_a_benchmark_run_renders_as_the_suite_writes_it() -> None:
    plan = {"instructions": 30, "p50_ms": 16.0, "p99_ms": 25.0, "cpu_p50_ms": 16.0, "cpu_p99_ms": 25.0,
            "plans_per_second": 60.0, "literal_p50_ms": 0.2,
            "targets": {"p50_latency": {"met": False}, "p99_latency": {"met": True}}}
    run = {"machine": {"cores": 2, "python": "3.11.7"}, "quick": True, "benchmarks": {"plan": plan}}
    table = rd.benchmark_table(run)
    assert table.count("\n") == 3  # the header, its rule and the one benchmark that ran
    assert "p50 16.0 ms, p99 25.0 ms" in table and "| **no**, yes |" in table  # no margin for a missed target
    plan["p50_ms"], plan["targets"]["p50_latency"]["met"] = 7.5, True
    assert "| yes, yes: 2.0x and 2.0x under |" in rd.benchmark_table(run)
    assert "Machine: 2 cores" in rd.render_performance(run, "run.json")
