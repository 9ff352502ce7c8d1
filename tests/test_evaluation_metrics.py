"""Metrics of DESIGN section 6, the gold file reader and ``exeplan evaluate``."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from exeplan.evaluation.evaluate import EvaluationInputError, evaluate, parse_gold, reaches_goal, read_gold
from exeplan.metrics import bootstrap_ci, formula_detection, mes_mapping, metric_name, wilson_interval
from exeplan.paper import PAPER, paper_value
from exeplan.plans import MES, Plan, Step
from exeplan.world import World


def test_formula_detection_counts_per_instruction() -> None:
    gold = [["DrillHole", "CleanSpot", "tranDC"], ["DrillHole"], ["InstallScrew"]]
    pred = [["DrillHole", "CleanSpot"], ["DrillHole", "InstallScrew"], ["InstallScrew"]]
    t = formula_detection(gold, pred)
    assert t["DrillHole"] == {"precision": 1.0, "recall": 1.0}
    assert t["InstallScrew"] == {"precision": 0.5, "recall": 1.0}
    # Never predicted: no precision (null), and the average is over the defined cells.
    assert t["tranDC"] == {"precision": None, "recall": 0.0}
    assert "tranID" not in t  # neither in gold nor predicted: not scored
    assert t["Average"]["precision"] == pytest.approx((1 + 1 + 0.5) / 3)
    assert t["Average"]["recall"] == pytest.approx((1 + 1 + 1 + 0) / 4)


def test_a_false_detection_of_a_formula_no_gold_has_costs_precision_only() -> None:
    t = formula_detection([["DrillHole"], ["DrillHole"]], [["DrillHole"], ["DrillHole", "tranID"]])
    assert t["tranID"] == {"precision": 0.0, "recall": None}
    assert t["Average"] == {"precision": 0.5, "recall": 1.0}


def test_mes_mapping_is_micro_within_task() -> None:
    t = mes_mapping(["drill", "drill", "clean"],
                    [[("DrillHole", "loc", "center")], [("DrillHole", "tool", "driller")], []],
                    [[("DrillHole", "loc", "center"), ("DrillHole", "req", "slowly")], [], []],
                    [True, False, True])
    assert t["drill"] == {"mes_precision": 0.5, "mes_recall": 0.5, "executable_proportion": 0.5}
    assert t["clean"]["executable_proportion"] == 1.0
    assert t["install"]["executable_proportion"] == 0.0


def test_bootstrap_is_seeded_and_brackets_the_estimate() -> None:
    x = np.r_[np.zeros(20), np.ones(80)]
    stat = lambda idx: {"m": float(x[idx].mean())}  # noqa: E731
    a = bootstrap_ci(100, stat, rng=np.random.default_rng(1), n_resamples=300)
    b = bootstrap_ci(100, stat, rng=np.random.default_rng(1), n_resamples=300)
    assert a == b
    lo, hi = a[("m",)]
    assert lo < 0.8 < hi and hi - lo < 0.25


def test_bootstrap_is_bca_as_scipy_computes_it() -> None:
    # A skewed statistic, where BCa and the percentile interval differ: the same resamples (the same
    # seed draws the same indices) give scipy.stats.bootstrap's BCa interval to the last digit.
    from scipy import stats

    x = np.random.default_rng(3).exponential(size=50)
    ours = bootstrap_ci(50, lambda idx: {"m": float(x[idx].mean())}, rng=np.random.default_rng(7), n_resamples=999)
    bca = stats.bootstrap((x,), np.mean, n_resamples=999, method="BCa", rng=np.random.default_rng(7))
    percentile = stats.bootstrap((x,), np.mean, n_resamples=999, method="percentile", rng=np.random.default_rng(7))
    assert ours[("m",)] == pytest.approx(tuple(bca.confidence_interval), abs=1e-12)
    assert ours[("m",)][0] - percentile.confidence_interval.low > 0.01


def test_a_proportion_at_0_or_1_gets_the_wilson_interval_not_a_point() -> None:
    right = np.ones(60, dtype=bool)
    stat = lambda idx: {"recall": float(right[idx].mean()), "misses": float((~right[idx]).mean())}  # noqa: E731
    plain = bootstrap_ci(60, stat, rng=np.random.default_rng(0), n_resamples=200)
    assert plain[("recall",)] == (1.0, 1.0)  # what a bootstrap alone says: no uncertainty at all
    ci = bootstrap_ci(60, stat, rng=np.random.default_rng(0), n_resamples=200,
                      trials={("recall",): (60, 60), ("misses",): (0, 60)})
    lo, hi = ci[("recall",)]
    assert hi == 1.0 and round(lo, 4) == 0.9398 and (lo, hi) == wilson_interval(60, 60)
    assert ci[("misses",)] == (0.0, pytest.approx(1 - lo))
    # Fewer trials, a wider interval; a proportion inside (0, 1) keeps its bootstrap interval.
    assert wilson_interval(10, 10)[0] < lo
    half = np.r_[np.ones(30), np.zeros(30)]
    mid = bootstrap_ci(60, lambda idx: {"p": float(half[idx].mean())}, rng=np.random.default_rng(0),
                       n_resamples=200, trials={("p",): (30, 60)})
    assert 0.3 < mid[("p",)][0] < 0.5 < mid[("p",)][1] < 0.7


def test_bootstrap_falls_back_where_bca_does_not_apply() -> None:
    # A difference every resample agrees on (degenerate: BCa is undefined) is the point; a statistic
    # missing from some resamples (a Table 3 cell with no gold there) keeps a percentile interval.
    rare = np.zeros(40, dtype=bool)
    rare[0] = True

    def stat(idx: np.ndarray) -> dict[str, float]:
        out = {"zero_difference": 0.0}
        if rare[idx].any():
            out["share_when_present"] = float(rare[idx].mean())
        return out

    ci = bootstrap_ci(40, stat, rng=np.random.default_rng(2), n_resamples=300)
    assert ci[("zero_difference",)] == (0.0, 0.0)
    lo, hi = ci[("share_when_present",)]
    assert 0.0 < lo <= 0.025 <= hi < 0.2


def test_bootstrap_intervals_do_not_depend_on_the_number_of_processes() -> None:
    x = np.random.default_rng(5).normal(size=30)
    stat = lambda idx: {"m": float(x[idx].mean()), "q": float(np.quantile(x[idx], 0.9))}  # noqa: E731
    one = bootstrap_ci(30, stat, rng=np.random.default_rng(1), n_resamples=120, jobs=1)
    two = bootstrap_ci(30, stat, rng=np.random.default_rng(1), n_resamples=120, jobs=2)
    assert one == two


def test_paper_numbers_and_metric_names() -> None:
    assert paper_value(("table3", "NB", "nonTC", "InstallScrew", "recall")) == 0.76
    assert PAPER["executability"] == {"literal": 0.03, "exeplan": 0.95}
    assert metric_name(("table4", "exeplan", "drill", "precision")) == "table4.exeplan.drill.precision"


def _gold_line(**over: object) -> dict:
    line = {"id": "g1", "text": "Drill a hole in the middle.", "world": {},
            "gold": {"task": "drill", "subgoals": ["DrillHole"], "mes": [["DrillHole", "loc", "center"]],
                     "goal": {"spots": {"center": {"hole": True}}}}}
    line.update(over)
    return line


def _drill_plan(loc: str = "center", world: World | None = None) -> Plan:
    step = Step("DrillHole", "instructed", MES(precon=("point is clean",), loc=loc,
                                                act=("place", "drill", "leave"), tool="driller"))
    return Plan(id="g1", method="exeplan", task="drill", subgoals=("DrillHole",), formulas=("DrillHole",),
                mentioned_mes=(("DrillHole", "loc", "center"),), steps=(step,), executability=0.9,
                executable=True, notice=None, world=world or World())


def test_reaches_goal_checks_rules_and_goal() -> None:
    gold = parse_gold(_gold_line())
    assert reaches_goal(_drill_plan(), gold)
    assert not reaches_goal(_drill_plan(loc="upper-right"), gold)  # wrong spot: goal not reached
    dirty = World.from_json({"spots": {"center": {"dirty": True}}})
    assert not reaches_goal(_drill_plan(world=dirty), gold)  # precondition violated


@pytest.mark.parametrize(("line", "field"), [
    ({"id": "x", "text": "t"}, "'gold' is missing"),
    (_gold_line(gold={"task": "paint"}), "gold.task"),
    (_gold_line(world={"spots": {"left": {}}}), "'world'"),
])
def test_bad_gold_names_the_field(line: dict, field: str) -> None:
    with pytest.raises(EvaluationInputError, match=field):
        parse_gold(line, "f.jsonl:3")


def test_read_gold_names_file_and_line(tmp_path: Path) -> None:
    f = tmp_path / "gold.jsonl"
    f.write_text(json.dumps(_gold_line()) + "\n{not json\n")
    with pytest.raises(EvaluationInputError, match=r"gold.jsonl:2: not JSON"):
        read_gold(f)


def test_evaluate_cli(tmp_path: Path) -> None:
    gold = tmp_path / "gold.jsonl"
    plans = tmp_path / "plans.jsonl"
    gold.write_text(json.dumps(_gold_line()) + "\n" + json.dumps(_gold_line(id="g2")) + "\n")
    plans.write_text(json.dumps(_drill_plan().to_json()) + "\n" + json.dumps({"id": "g2", "error": "no text"}) + "\n")
    out = tmp_path / "r.json"
    proc = subprocess.run([sys.executable, "-m", "exeplan.cli", "evaluate", "--gold", str(gold), "--plans",
                           str(plans), "--out", str(out)], capture_output=True, text=True, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Plan identification" in proc.stdout
    result = json.loads(out.read_text())
    assert result["n"] == 2 and result["missing"] == 1
    assert result["plan_identification"]["drill"] == {"precision": 1.0, "recall": 0.5}
    assert result["correct_executable_proportion"] == 0.5
    direct = evaluate(read_gold(gold), {})
    assert direct["executable_proportion"] == 0.0


def test_orderings_report_holds_ties_and_failures() -> None:
    from exeplan.evaluation.tables_md import orderings

    def cols(p: float, r: float) -> dict:
        return {"Average": {"precision": p, "recall": r}}

    def mes(p: float, r: float) -> dict:
        return {"Average": {"mes_precision": p, "mes_recall": r}}

    tables = {"table3": {"SVM": {"TC": cols(1.0, 1.0), "nonTC": cols(1.0, 1.0)},
                         "NB": {"TC": cols(0.8, 0.9), "nonTC": cols(0.9, 0.9)}},
              "table4": {"exeplan": cols(0.95, 0.95), "literal": cols(0.7, 0.6)},
              "table5": {"exeplan": mes(1.0, 0.98), "literal": mes(0.9, 0.8)},
              "executability": {"literal": 0.0, "exeplan": 0.97}}
    got = {name: holds for name, holds, _ in orderings(tables)}
    assert got["Table 3: TC above nonTC (SVM)"] is None  # 1.00 against 1.00: a tie
    assert got["Table 3: TC above nonTC (NB)"] is False
    assert got["Table 3: SVM at least NB (TC)"] is True
    assert got["Table 4: exePlan above LI"] and got["Table 5: exePlan above LI (MES)"]
    assert got["Executable plans: LI at most 0.10, exePlan at least 0.95"] is True


def test_orderings_say_when_a_difference_is_within_the_noise() -> None:
    from exeplan.evaluation.tables_md import ordering_differences, orderings

    def cols(p: float, r: float) -> dict:
        return {"Average": {"precision": p, "recall": r}}

    tables = {"table3": {"SVM": {"TC": cols(0.98, 0.96), "nonTC": cols(0.9, 0.9)},
                         "NB": {"TC": cols(0.95, 0.95), "nonTC": cols(0.96, 0.95)}},
              "table4": {"exeplan": cols(0.95, 0.95), "literal": cols(0.7, 0.6)},
              "table5": {"exeplan": {"Average": {"mes_precision": 1.0, "mes_recall": 0.98}},
                         "literal": {"Average": {"mes_precision": 0.9, "mes_recall": 0.8}}},
              "executability": {"literal": 0.05, "exeplan": 0.97}}
    d = ordering_differences(tables)
    assert d["Table 3: TC above nonTC (SVM)"] == pytest.approx(0.07)
    assert d["Table 3: TC above nonTC (NB)"] == pytest.approx(-0.005)
    assert d["Table 3: SVM at least NB (TC)"] == pytest.approx(0.02)
    intervals = {"Table 3: TC above nonTC (SVM)": [0.03, 0.11], "Table 3: TC above nonTC (NB)": [-0.03, 0.02]}
    got = {name: (holds, numbers) for name, holds, numbers in orderings(tables, intervals)}
    holds, numbers = got["Table 3: TC above nonTC (SVM)"]
    assert holds and "difference +0.070 [+0.030, +0.110]" in numbers and "not distinguishable" not in numbers
    holds, numbers = got["Table 3: TC above nonTC (NB)"]
    assert holds is False and "difference -0.005 [-0.030, +0.020]" in numbers and "not distinguishable" in numbers
    assert "difference" not in got["Table 4: exePlan above LI"][1]  # no interval given for it


def test_evaluate_cli_by_writer_kind(tmp_path: Path) -> None:
    from exeplan.collection.volunteers import writers

    terse = next(w for w in writers() if w.kind == "terse operator")
    gold = tmp_path / "gold.jsonl"
    plans = tmp_path / "plans.jsonl"
    gold.write_text(json.dumps({**_gold_line(), "writer": terse.writer}) + "\n"
                    + json.dumps(_gold_line(id="g2")) + "\n")
    plans.write_text(json.dumps(_drill_plan().to_json()) + "\n" + json.dumps({"id": "g2", "error": "no text"}) + "\n")
    out = tmp_path / "r.json"
    proc = subprocess.run([sys.executable, "-m", "exeplan.cli", "evaluate", "--gold", str(gold), "--plans",
                           str(plans), "--out", str(out), "--by", "writer"], capture_output=True, text=True,
                          check=False)
    assert proc.returncode == 0, proc.stderr
    assert "By writer kind" in proc.stdout and "| terse operator |" in proc.stdout
    groups = json.loads(out.read_text())["by"]["groups"]
    assert set(groups) == {"terse operator", "unknown writer"}
    assert groups["terse operator"]["n"] == 1 and groups["terse operator"]["correct_executable_proportion"] == 1.0
    assert groups["unknown writer"]["executable_proportion"] == 0.0
    assert json.loads(out.read_text())["exact_subgoal_sequence"] == 0.5


def test_disagreements_list_the_instructions_a_plan_gets_wrong(planner) -> None:  # type: ignore[no-untyped-def]
    from exeplan.evaluation.evaluate import disagreements, evaluate, parse_gold, summary_line

    world = {"spots": {s: {"dirty": False, "hole": False, "screw": False}
                       for s in ("center", "upper-right", "bottom-right")}, "tools": ["driller", "brush"]}
    right = {"id": "a", "text": "Drill a hole at the center.", "world": world,
             "gold": {"task": "drill", "subgoals": ["DrillHole"], "mes": [["DrillHole", "loc", "center"]],
                      "goal": {"spots": {"center": {"hole": True}}}}}
    wrong = {**right, "id": "b", "gold": {**right["gold"], "subgoals": ["CleanSpot", "DrillHole"]}}
    golds = [parse_gold(r) for r in (right, wrong)]
    plans = {g.id: planner.plan(g.text, g.world, g.id) for g in golds}
    rows = disagreements(golds, plans)
    assert [r["id"] for r in rows] == ["b"]
    assert rows[0]["got"] == ["DrillHole"] and rows[0]["reached"] is True and rows[0]["mes_missed"] == []
    line = summary_line("both", evaluate(golds, plans))
    assert line.startswith("both ") and "n    2" in line and "exact 0.500" in line and "reach 1.000" in line
