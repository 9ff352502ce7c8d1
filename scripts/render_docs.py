"""Regenerate the numbers of the documentation from what the runs wrote, so that numbers and prose agree.

It writes ``docs/results.md`` (from a reproduce workspace's ``reports/tables.json``,
``reports/intervals.json``, ``reports/tables_generated_lab.json`` and ``reports/generated_lab/intervals.json``),
``docs/performance.md`` (from a benchmark suite's JSON, ``python -m benchmarks --out FILE``) and the short
results table of ``README.md`` (between its ``<!-- results:begin -->`` and ``<!-- results:end -->`` marks)::

    python scripts/render_docs.py --workspace WORKSPACE [--benchmarks docs/benchmarks/2026-12-12.json]
    python scripts/render_docs.py --workspace WORKSPACE --check    # exit 1 where a page is out of date

The commit the numbers are from is read from the workspace's MLflow store (the reproduce run's
``mlflow.source.git.commit`` tag) unless ``--commit`` names it.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from a checkout without installing it

from exeplan.paper import paper_value  # noqa: E402
from exeplan.vocabulary import SUBGOALS  # noqa: E402

README_BEGIN = "<!-- results:begin (scripts/render_docs.py writes this block) -->"
README_END = "<!-- results:end -->"
DOCS = ROOT / "docs"
DEFAULT_BENCHMARKS = DOCS / "benchmarks" / "2026-12-12.json"


def _get(tree: Mapping[str, Any], path: str) -> Any:
    node: Any = tree
    for key in path.split("."):
        node = node[key]
    return node


def num(x: float | None, digits: int = 2) -> str:
    """A number as the pages show it: ``digits`` decimals, ``-`` where there is none."""
    return "-" if x is None else f"{x:.{digits}f}"


def interval(lo_hi: Sequence[float]) -> str:
    """``[lo, hi]`` to two decimals."""
    return f"[{lo_hi[0]:.2f}, {lo_hi[1]:.2f}]"


@dataclass(frozen=True)
class LabResults:
    """What one lab set's report says: the tables and the intervals file beside them."""

    tables: Mapping[str, Any]
    intervals: Mapping[str, Any]

    @property
    def n(self) -> int:
        """How many instructions the lab set has."""
        return int(self.tables["lab"]["n"])

    def beyond(self, method: str, key: str) -> float | None:
        """A number beyond the paper's tables (``executable_and_correct``, ``exact_subgoal_sequence``, ...)."""
        return self.intervals["beyond"][method][key]

    def beyond_interval(self, method: str, key: str) -> str:
        """That number's 95% interval."""
        return interval(self.intervals["beyond_intervals"][f"{method}.{key}"])


@dataclass(frozen=True)
class Results:
    """A reproduce workspace's reports on both lab sets, and the commit that made them."""

    volunteers: LabResults
    generated: LabResults
    commit: str | None
    seed: int | None = None


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise SystemExit(f"render_docs: {path}: missing (run `exeplan reproduce` into that workspace)") from None
    except json.JSONDecodeError as e:
        raise SystemExit(f"render_docs: {path}: line {e.lineno}: not JSON ({e.msg})") from None


def _newest(workspace: Path, sql: str) -> str | None:
    db = workspace / "mlflow.db"
    if not db.exists():
        return None
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
        row = con.execute(sql).fetchone()
    return row[0] if row else None


def commit_of(workspace: Path) -> str | None:
    """The git commit of the newest run in the workspace's MLflow store, or None without one."""
    commit = _newest(workspace, "SELECT t.value FROM tags t JOIN runs r ON r.run_uuid = t.run_uuid "
                                "WHERE t.key = 'mlflow.source.git.commit' ORDER BY r.start_time DESC LIMIT 1")
    return commit[:7] if commit else None


def seed_of(workspace: Path) -> int | None:
    """The seed of the newest run in the workspace's MLflow store, or None without one."""
    seed = _newest(workspace, "SELECT p.value FROM params p JOIN runs r ON r.run_uuid = p.run_uuid "
                              "WHERE p.key = 'seed' ORDER BY r.start_time DESC LIMIT 1")
    return int(seed) if seed is not None else None


def load_results(workspace: Path, commit: str | None = None, seed: int | None = None) -> Results:
    """Read a reproduce workspace's reports."""
    reports = workspace / "reports"
    return Results(
        volunteers=LabResults(_read_json(reports / "tables.json"), _read_json(reports / "intervals.json")),
        generated=LabResults(_read_json(reports / "tables_generated_lab.json"),
                             _read_json(reports / "generated_lab" / "intervals.json")),
        commit=commit or commit_of(workspace), seed=seed if seed is not None else seed_of(workspace))


# --- the results table ----------------------------------------------------------------------------

#: Rows of the short results table: label, then the cells as paths into tables.json (a pair is "P / R").
_PR = (".precision", ".recall")
_MES = (".mes_precision", ".mes_recall")
_TABLE_ROWS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Table 3, SVM TC (exePlan's detector) formula detection P / R", tuple("table3.SVM.TC.Average" + s for s in _PR)),
    ("Table 3, SVM nonTC", tuple("table3.SVM.nonTC.Average" + s for s in _PR)),
    ("Table 3, NB TC", tuple("table3.NB.TC.Average" + s for s in _PR)),
    ("Table 3, NB nonTC", tuple("table3.NB.nonTC.Average" + s for s in _PR)),
    ("Table 3, tfidf-svm (practitioner's baseline)", tuple("table3.tfidf-svm.words+chars.Average" + s for s in _PR)),
    ("Table 4, exePlan plan identification P / R", tuple("table4.exeplan.Average" + s for s in _PR)),
    ("Table 4, literal (LI)", tuple("table4.literal.Average" + s for s in _PR)),
    ("Table 4, tfidf-svm", tuple("table4.tfidf-svm.Average" + s for s in _PR)),
    ("Table 5, exePlan MES mapping P / R", tuple("table5.exeplan.Average" + s for s in _MES)),
    ("Table 5, LI MES P / R", tuple("table5.literal.Average" + s for s in _MES)),
    ("executable plans, LI / exePlan", ("executability.literal", "executability.exeplan")),
)
#: Rows beyond the paper's tables: label, (method, key) per cell.
_BEYOND_ROWS: tuple[tuple[str, tuple[tuple[str, str], ...]], ...] = (
    ("executable and reaching the gold goal, exePlan / tfidf-svm",
     (("exeplan", "executable_and_correct"), ("tfidf-svm", "executable_and_correct"))),
    ("exact sub-goal sequence, exePlan / tfidf-svm",
     (("exeplan", "exact_subgoal_sequence"), ("tfidf-svm", "exact_subgoal_sequence"))),
    ("exePlan plans validated in MuJoCo (share of all)", (("exeplan", "validated_proportion"),)),
)


def _paper(paths: Sequence[str]) -> str:
    values = [paper_value(tuple(p.split("."))) for p in paths]
    return "-" if any(v is None for v in values) else " / ".join(num(v) for v in values)


def results_table(r: Results) -> str:
    """The short results table: both lab sets beside the paper."""
    vol, gen = r.volunteers, r.generated
    lines = [f"| | volunteers' lab set ({vol.n}, default) | generated lab set ({gen.n}) | paper |", "|---|---|---|---|"]
    for label, paths in _TABLE_ROWS:
        cells = [" / ".join(num(_get(lab.tables, p)) for p in paths) for lab in (vol, gen)]
        lines.append(f"| {label} | {cells[0]} | {cells[1]} | {_paper(paths)} |")
    for label, keys in _BEYOND_ROWS:
        cells = [" / ".join(num(lab.beyond(m, k)) for m, k in keys) for lab in (vol, gen)]
        paper = "(Baxter)" if keys[0][1] == "validated_proportion" else "-"
        lines.append(f"| {label} | {cells[0]} | {cells[1]} | {paper} |")
    return "\n".join(lines) + "\n"


def headline(r: Results) -> str:
    """The two numbers to quote, with their intervals."""
    v = r.volunteers
    return (f"executable and reaching the goal {num(v.beyond('exeplan', 'executable_and_correct'))} "
            f"{v.beyond_interval('exeplan', 'executable_and_correct')}, exact sequence "
            f"{num(v.beyond('exeplan', 'exact_subgoal_sequence'))} "
            f"{v.beyond_interval('exeplan', 'exact_subgoal_sequence')}")


def writer_table(r: Results) -> str:
    """exePlan against tfidf-svm per kind of writer of the volunteers' lab set."""
    lines = ["| kind of writer | exact sequence, exePlan / tfidf-svm | executable and reaching the goal, "
             "exePlan / tfidf-svm |", "|---|---|---|"]
    for kind, row in sorted(r.volunteers.intervals["by_writer_kind"].items()):
        exact = " / ".join(num(row[m]["exact_subgoal_sequence"]) for m in ("exeplan", "tfidf-svm"))
        reach = " / ".join(num(row[m]["executable_and_correct"]) for m in ("exeplan", "tfidf-svm"))
        lines.append(f"| {kind} | {exact} | {reach} |")
    return "\n".join(lines) + "\n"


def _at(r: Results) -> str:
    seed = f"Seed {r.seed}{' (the default)' if r.seed == 7 else ''}" if r.seed is not None else "The run's seed"
    return f"{seed}, " + (f"commit {r.commit}" if r.commit else "the workspace's commit")


def readme_block(r: Results) -> str:
    """The README's results block (between its marks)."""
    return (f"{README_BEGIN}\n{_at(r)}; exePlan on the volunteers' lab set: {headline(r)} "
            f"(95% intervals; every cell's in `WORKSPACE/reports/tables.md`, and more in "
            f"[docs/results.md](docs/results.md)):\n\n{results_table(r)}{README_END}")


def update_readme(text: str, r: Results) -> str:
    """``text`` (the README) with its results block regenerated."""
    begin, end = text.find(README_BEGIN), text.find(README_END)
    if begin < 0 or end < begin:
        raise SystemExit(f"render_docs: README.md: the marks {README_BEGIN!r} ... {README_END!r} are missing")
    return text[:begin] + readme_block(r) + text[end + len(README_END):]


def render_results(r: Results) -> str:
    """``docs/results.md``."""
    v = r.volunteers
    t3 = v.tables["table3"]["SVM"]["TC"]["Average"]
    mes_recall = v.tables["table5"]["exeplan"]["Average"]["mes_recall"]
    svm_tc = v.tables["table3"]["SVM"]["TC"]
    sub = [svm_tc[sg][m] for sg in SUBGOALS for m in ("precision", "recall")]
    tran_ic = svm_tc["tranIC"]["precision"]
    return "\n".join([
        "# Results",
        "",
        "<!-- Generated by `python scripts/render_docs.py --workspace WS` from WS/reports (the numbers) and "
        "scripts/results_notes.md (the notes by commit, the honesty rules): edit those, not this page. -->",
        "",
        "`exeplan reproduce` reports every table on two lab sets with the same models (trained on the simulated",
        "crowd: 800 workers, 2400 instructions):",
        "",
        f"- **the volunteers' lab set** (the default, `tables.json`): {v.n} instructions written blind by 11 writers",
        "  of 11 kinds (first-time users, careful engineers, terse operators, non-native speakers, speech",
        "  dictation, goal describers, ramblers who correct themselves, very plain writers, list writers, writers",
        "  who refer to earlier work, writers of conditions, negations and order words). The writers are AI agents",
        "  given a persona, the HIT prompt, the domain (DESIGN sections 2 and 3) and a world, never the code, the",
        "  generator or the rules; a second reader wrote the gold again and a third settled the 63 disagreements.",
        "  They are not people: read `exeplan/collection/volunteers/DATA_CARD.md` before citing a number.",
        f"- **the generated lab set** (`tables_generated_lab.json`): {r.generated.n} instructions the simulated",
        "  crowd's composer wrote from held-back templates. It shares the composer and the lexicon with the",
        "  training crowd, so it shows how well the method inverts the generator, not how it reads people (its",
        "  history: [results-generated-lab.md](results-generated-lab.md)).",
        "",
        f"{_at(r)}; averages, 95% intervals (BCa, Wilson at 0 or 1) in",
        f"`WORKSPACE/reports/tables.md` (exePlan on the volunteers' lab set: {headline(r)}):",
        "",
        results_table(r),
        "Beside the paper's baselines, `tfidf-svm` is the baseline a practitioner would try first: TF-IDF word and",
        "character n-grams with a linear SVM trained fully supervised on the crowd's gold clause labels, clauses cut",
        "at punctuation, \"then\", arrows and list markers, sub-goals in mention order, then exePlan's own",
        "interpretation and MLN (`exeplan.annotation.tfidf_baseline`). Per kind of writer on the volunteers' lab set:",
        "",
        writer_table(r),
        f"The lab set's {num(v.beyond('exeplan', 'executable_and_correct'))} / "
        f"{num(v.beyond('exeplan', 'exact_subgoal_sequence'))} (executable and reaching the goal / exact sequence)",
        "is the number to quote. Where the volunteers' lab set is still short of the language issue's targets:",
        f"Table 3's averages ({num(t3['precision'])} / {num(t3['recall'])}: the sub-goals are at {num(min(sub))} to "
        f"{num(max(sub))}; the average counts `tranIC` at precision {num(tran_ic)}, a transition exePlan predicts",
        "in some instruction and the gold never has) and MES recall"
        f" ({num(mes_recall)}).",
        "",
        Path(__file__).with_name("results_notes.md").read_text(encoding="utf-8"),
    ])


# --- the benchmarks -------------------------------------------------------------------------------


def _met(b: Mapping[str, Any], *names: str) -> str:
    """"yes" / "**no**" per named target of a benchmark, joined."""
    return ", ".join("yes" if b["targets"][n]["met"] else "**no**" for n in names)


def _import_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``import`` benchmark's row: measured, target, met."""
    loaded = ", ".join(b["heavy_loaded"]) or "none of scikit-learn, SciPy, pandas, pyarrow, spaCy"
    when = f", {b['date']}" if "date" in b else ""  # a row measured on another day than the suite's
    return (f"`import exeplan.planning.planner` (cumulative, `python -X importtime`, best of "
            f"{b['rounds']} fresh interpreters){when}: {b['planner_import_ms']:.0f} ms against "
            f"{b['sklearn_import_ms']:.0f} ms for `import sklearn` alone: **{b['ratio']:.2f}x**; {loaded} "
            "loaded", "≤ 0.5x scikit-learn's, none loaded", _met(b, "import ratio", "no heavy library"))


def _parse_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``parse`` benchmark's row: measured, target, met."""
    return (f"{b['ours_sentences_per_second']:.0f} sentences/s for parsing, clause cutting and "
            f"TC features, against {b['spacy_sentences_per_second']:.0f}/s for spaCy's `nlp.pipe` alone: "
            f"**{b['ratio']:.2f}x** ({b['ratio_cpu']:.2f}x in CPU time)", "≥ 0.8x spaCy",
            _met(b, "rate_vs_spacy"))


def _selftrain_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``selftrain`` benchmark's row: measured, target, met."""
    return (f"Algorithm 1 on {b['n_unlabelled']} units: fast {b['fast_seconds']:.1f} s "
            f"({b['fast_fits']} refits), faithful {b['faithful_seconds']:.1f} s ({b['faithful_fits']}): "
            f"**{b['speedup_vs_faithful']:.1f}x**; labels {b['label_agreement']:.0%} equal to faithful",
            "≥ 20x, ≥ 99% agreement", "speed-up " + _met(b, "fast_vs_faithful_speedup") + ", agreement "
            + _met(b, "label_agreement"))


def _ssvm_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``ssvm`` benchmark's row: measured, target, met."""
    gap = f"{b['objective_gap_1x']:.1e}".replace("e-0", "e-")  # 1.5e-8, as a person writes it
    return (f"1-slack {b['one_slack_seconds_1x']:.3f} s ({b['iterations_1x']} iterations) at "
            f"{b['n_examples_1x']} examples, against {b['n_slack_seconds_1x']:.3f} s for the n-slack QP "
            f"solved directly in cvxpy (`n_slack_objective`): **{b['speedup_1x']:.2f}x**; "
            f"{b['speedup_16x']:.1f}x at {b['n_examples_16x']} examples. Objective within "
            f"{gap}; time exponent {b['time_exponent']:.2f} "
            f"({b['one_slack_seconds_4x']:.2f} s at {b['n_examples_4x']} examples, "
            f"{b['one_slack_seconds_16x']:.2f} s at {b['n_examples_16x']})",
            "≥ 5x at 2400, ≤ 1e-3, ≤ linear", _met(b, "speedup_at_1x", "objective", "linear_growth"))


def _plan_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``plan`` benchmark's row: measured, target, met."""
    return (f"`Planner.plan` after warm-up, {b['instructions']} unseen instructions, one BLAS "
            f"thread: p50 {b['p50_ms']:.1f} ms, p99 {b['p99_ms']:.1f} ms (CPU p50 {b['cpu_p50_ms']:.1f} ms, "
            f"p99 {b['cpu_p99_ms']:.1f} ms), {b['plans_per_second']:.0f} plans/s; the literal baseline: "
            f"p50 {b['literal_p50_ms']:.2f} ms", "p50 ≤ 15 ms, p99 ≤ 50 ms",
            _met(b, "p50_latency", "p99_latency") + _under(b, ("p50_latency", "p99_latency"),
                                                            (15 / b["p50_ms"], 50 / b["p99_ms"])))


def _simulate_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``simulate`` benchmark's row: measured, target, met."""
    return (f"{b['plans']} plans validated in {b['wall_seconds']:.1f} s "
            f"({b['plans_per_second']:.1f} plans/s), {b['real_time_factor']:.0f}x faster than real time; "
            f"the three-step plan in {b['three_step_wall_seconds']:.2f} s", "≤ 2 s",
            _met(b, "three_step_plan_under_2s") + _under(b, ("three_step_plan_under_2s",),
                                                          (2 / b["three_step_wall_seconds"],)))


def _scale_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``scale`` benchmark's row: measured, target, met."""
    sizes = ("1x", "4x", "16x")
    pools = ("pool_1_16x", "pool_1_4x", "pool_1x")
    return ("log-log exponent of time on size at 1x, 4x and 16x the default corpus: parse "
            f"{b['parse_exponent']:.2f} ("
            + ", ".join(f"{b['parse_seconds_' + s]:.1f} s" for s in sizes)
            + " for " + ", ".join(str(b["parse_size_" + s]) for s in sizes)
            + f" instructions); SSVM {b['ssvm_exponent']:.2f} ("
            + ", ".join(f"{b['ssvm_seconds_' + s]:.2f} s" for s in sizes)
            + f"); self-training (fast) **{b['selftrain_exponent']:.2f}** over pools of "
            + ", ".join(str(b["selftrain_size_" + p]) for p in pools) + " units ("
            + ", ".join(f"{b['selftrain_seconds_' + p]:.1f} s" for p in pools) + ")", "≤ linear",
            f"parse {_met(b, 'parse_linear')}, SSVM {_met(b, 'ssvm_linear')}, self-training "
            f"{_met(b, 'selftrain_linear')}")


def _reproduce_row(b: Mapping[str, Any]) -> tuple[str, str, str]:
    """The ``reproduce`` benchmark's row: measured, target, met."""
    return (f"`exeplan reproduce` on the default corpus in a fresh workspace: "
            f"{b['wall_seconds']:.0f} s and {b['peak_rss_mb']:.0f} MB peak RSS; the cached re-run took "
            f"{b['cached_wall_seconds']:.1f} s ({b['cached_peak_rss_mb']:.0f} MB) and reused "
            + ("every stage" if b["cached_all_reused"] else "not every stage"),
            "≤ 10 min and 4 GB; cached ≤ 15 s",
            _met(b, *_REPRODUCE_TARGETS) + _under(b, _REPRODUCE_TARGETS, (
                600 / b["wall_seconds"], 4096 / b["peak_rss_mb"], 15 / b["cached_wall_seconds"])))


_REPRODUCE_TARGETS = ("wall_under_10_min", "memory_under_4_GB", "cached_under_15_s")


#: The benchmarks the table shows, in its order, each with the function that writes its row.
_ROWS: dict[str, Any] = {
    "import": _import_row, "parse": _parse_row, "selftrain": _selftrain_row, "ssvm": _ssvm_row,
    "plan": _plan_row, "simulate": _simulate_row,
    "scale": _scale_row, "reproduce": _reproduce_row}


def _under(b: Mapping[str, Any], names: Sequence[str], margins: Sequence[float]) -> str:
    """": 2.1x and 2.6x under" (the margins by which the targets are met), only when all of them are."""
    if not all(b["targets"][n]["met"] for n in names):
        return ""
    parts = [f"{m:.1f}x" for m in margins]
    said = parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]
    return f": {said} under"


def _bench_rows(bs: Mapping[str, Any]) -> list[tuple[str, str, str, str]]:
    return [(name, *row(bs[name])) for name, row in _ROWS.items() if name in bs]


def benchmark_table(results: Mapping[str, Any]) -> str:
    """The table of one benchmark suite's figures, a row per benchmark it ran."""
    lines = ["| benchmark | measured | target | met |", "|---|---|---|---|"]
    lines += [f"| {name} | {measured} | {target} | {met} |" for name, measured, target, met in
              _bench_rows(results["benchmarks"])]
    return "\n".join(lines) + "\n"


def machine_line(results: Mapping[str, Any]) -> str:
    """The machine and library versions of a benchmark run, in one sentence."""
    m = results["machine"]
    libs = ", ".join(f"{k} {v}" for k, v in sorted(m.get("libraries", {}).items()))
    return (f"{m['cores']} cores ({m.get('processor', '?')}, {m.get('platform', '?')}), Python {m['python']}; "
            f"{libs}")


def render_performance(results: Mapping[str, Any], source: str) -> str:
    """``docs/performance.md`` from a benchmark suite's JSON (``source`` names the file)."""
    selftrain = results["benchmarks"].get("selftrain", {})
    notes = (Path(__file__).with_name("performance_notes.md")).read_text(encoding="utf-8")
    if selftrain:
        notes = notes.replace("{selftrain_batch}", (
            f"`mode=\"batch\"` takes {selftrain['batch_seconds']:.1f} s with {selftrain['batch_label_agreement']:.1%} "
            f"of labels equal to faithful's, and scikit-learn's `SelfTrainingClassifier` (calibrated LinearSVC, "
            f"threshold 0.75) takes {selftrain['sklearn_seconds']:.1f} s with "
            f"{selftrain['sklearn_label_agreement']:.1%}. Both have the same test precision "
            f"({selftrain['batch_test_precision']:.2f})"))
    return "\n".join([
        "# Performance",
        "",
        f"<!-- Generated by `python scripts/render_docs.py` from {source} (the table) and",
        "scripts/performance_notes.md (the notes): edit those, not this page. -->",
        "",
        "```bash",
        "python -m benchmarks --out results.json                 # the whole suite, reproduce last",
        "python -m benchmarks parse plan --out results.json      # some of them",
        "python -m benchmarks --quick                            # the small sizes CI runs (under a minute here)",
        "python -m benchmarks.bench_plan                         # one benchmark, JSON on stdout",
        "```",
        "",
        "The JSON holds every figure; each target is listed under `targets` as `{target, measured, met}`. Each",
        "comparison is measured in one process, with the baseline and ours run alternately.",
        "",
        f"## The benchmark suite ({source})",
        "",
        f"{results.get('note', '')}",
        "",
        f"Machine: {machine_line(results)}.",
        "",
        benchmark_table(results),
        notes,
    ])


# --- the command ----------------------------------------------------------------------------------


def pages(results: Results, benchmarks: Path) -> dict[Path, str]:
    """Every generated file and its new content."""
    readme = ROOT / "README.md"
    bench = _read_json(benchmarks)
    return {DOCS / "results.md": render_results(results),
            DOCS / "performance.md": render_performance(bench, benchmarks.relative_to(ROOT).as_posix()
                                                        if benchmarks.is_relative_to(ROOT) else benchmarks.name),
            readme: update_readme(readme.read_text(encoding="utf-8"), results)}


def main(argv: list[str] | None = None) -> int:
    """Write (or ``--check``) the generated pages."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--workspace", type=Path, required=True, help="a workspace `exeplan reproduce` wrote")
    ap.add_argument("--benchmarks", type=Path, default=DEFAULT_BENCHMARKS, help="a benchmark suite's JSON")
    ap.add_argument("--commit", help="the commit the workspace's numbers are from (default: from its MLflow store)")
    ap.add_argument("--seed", type=int, help="the seed of the workspace's run (default: from its MLflow store)")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 where a page differs")
    args = ap.parse_args(argv)
    stale = []
    for path, text in pages(load_results(args.workspace, args.commit, args.seed), args.benchmarks.resolve()).items():
        if path.exists() and path.read_text(encoding="utf-8") == text:
            continue
        stale.append(path)
        if not args.check:
            tmp = path.with_suffix(path.suffix + ".tmp")
            tmp.write_text(text, encoding="utf-8")
            tmp.replace(path)  # atomic: a reader sees the old page or the new one
    for path in stale:
        print(("out of date: " if args.check else "wrote ") + path.relative_to(ROOT).as_posix())
    return 1 if args.check and stale else 0


if __name__ == "__main__":
    raise SystemExit(main())
