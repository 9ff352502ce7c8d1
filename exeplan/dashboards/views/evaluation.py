"""Evaluation: Tables 3, 4 and 5 beside the paper's numbers, confusion matrices, and an error browser.

The tables are ``reports/tables.json`` as ``exeplan reproduce`` writes it (DESIGN 5.2), with the
confidence intervals of ``reports/intervals.json`` where there is one; the paper's numbers come from
:data:`exeplan.paper.PAPER`. Before ``reproduce`` has run, Table 3 is taken from the
annotation stage's report (``reports/annotation_table3.json``) when that exists.

The tables are on the default lab set, the volunteers' (written blind; DESIGN 10); the generated lab set's
headline numbers stand beside them (``reports/tables_generated_lab.json``), and the default lab set's numbers
per kind of writer below. The volunteers' lab set is read only through aggregate numbers, so the confusion
matrices and the error browser are the *generated* lab set's: its gold (``crowd/lab.jsonl``, read with
:func:`exeplan.evaluation.evaluate.read_gold`) against the plan files ``reproduce`` wrote for it, or, on
request, plans made now with the workspace's models (:class:`exeplan.planning.planner.Planner` and the
:class:`~exeplan.planning.literal.LiteralPlanner` baseline).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import altair as alt
import pandas as pd
import streamlit as st

from exeplan.dashboards.common import current_workspace, md_escape, mtimes, not_yet, produced
from exeplan.metrics import metric_name
from exeplan.paper import paper_value
from exeplan.pipeline.artifacts import Artifacts
from exeplan.vocabulary import FORMULAS, TASKS
from exeplan.workspace import Workspace

METHODS = ("literal", "exeplan")
T3_ROWS = (*FORMULAS, "Average")
TASK_ROWS = (*TASKS, "Average")


# --- reading the reports ---------------------------------------------------------------------------

@st.cache_data(show_spinner=False, max_entries=16)
def _read_json(path: str, key: tuple[tuple[str, int], ...]) -> Any | None:
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def read_json(path: Path) -> Any | None:
    """A JSON report (cached until the file changes), or None when it does not exist or cannot be read."""
    return _read_json(str(path), mtimes(path))


def ci_file(ws: Workspace) -> Path | None:
    """The default lab set's ``intervals.json`` (:meth:`exeplan.pipeline.artifacts.Artifacts.intervals`),
    None before ``exeplan reproduce`` wrote it."""
    path = Artifacts(ws).intervals()
    return path if path.exists() else None


def ci_of(ci: Any, path: tuple[str, ...]) -> tuple[float, float] | None:
    """The interval at a ``tables.json`` path in an ``intervals.json``
    (:func:`exeplan.evaluation.tables_md.intervals_json`): its ``intervals`` are ``[lo, hi]`` keyed by
    :func:`exeplan.metrics.metric_name`. None where there is none (or ``ci`` is not such a file).

    >>> ci_of({"intervals": {"table4.exeplan.drill.precision": [0.5, 0.75]}}, ("table4", "exeplan", "drill",
    ...       "precision"))
    (0.5, 0.75)
    """
    intervals = ci.get("intervals") if isinstance(ci, Mapping) else None
    v = intervals.get(metric_name(path)) if isinstance(intervals, Mapping) else None
    if isinstance(v, list) and len(v) == 2 and all(isinstance(x, int | float) for x in v):
        return float(v[0]), float(v[1])
    return None


def side_by_side(ours: Mapping[str, Any], prefix: tuple[str, ...], rows: tuple[str, ...],
                 metrics: tuple[str, ...], ci: Any = None) -> pd.DataFrame:
    """One table: per row and metric, our value, its confidence interval and the paper's number."""
    out = []
    for r in rows:
        cells = ours.get(r)
        if not isinstance(cells, Mapping):
            continue
        row: dict[str, Any] = {"": r}
        for m in metrics:
            path = (*prefix, r, m)
            row[m] = cells.get(m)
            interval = ci_of(ci, path)
            if ci is not None:
                row[f"{m} 95% CI"] = f"[{interval[0]:.2f}, {interval[1]:.2f}]" if interval else "–"
            row[f"{m} (paper)"] = paper_value(path)
        out.append(row)
    return pd.DataFrame(out)


def orderings_frame(tables: Mapping[str, Any], intervals: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """The paper's orderings checked on ``tables`` (:func:`exeplan.evaluation.tables_md.orderings`), with
    the paired intervals of the differences when ``intervals`` has them."""
    from exeplan.evaluation.tables_md import VERDICTS, orderings

    return pd.DataFrame([{"ordering": name, "verdict": VERDICTS[holds], "numbers": numbers}
                         for name, holds, numbers in orderings(tables, intervals)])


def heldout_frame(held: Mapping[str, Any]) -> pd.DataFrame:
    """The four detectors on the crowd's held-out instructions, with their 95% intervals."""
    return pd.DataFrame([{"detector": name, "precision": avg["precision"],
                          "precision 95% CI": "[{:.3f}, {:.3f}]".format(*held["intervals"][name]["precision"]),
                          "recall": avg["recall"],
                          "recall 95% CI": "[{:.3f}, {:.3f}]".format(*held["intervals"][name]["recall"])}
                         for name, avg in held["averages"].items()])


def huric_frame(counts: Mapping[str, Mapping[str, int]]) -> pd.DataFrame:
    """The share of HuRIC's real commands in which each detector finds a sub-goal (false detections)."""
    return pd.DataFrame([{"detector": name, "HuRIC commands with a sub-goal (own labels)": c["raw"] / c["n_commands"],
                          "through the planner's checks": c["checked"] / c["n_commands"]}
                         for name, c in counts.items()])


def show_table(df: pd.DataFrame, key: str) -> None:
    if df.empty:
        st.caption("(no rows)")
        return
    numeric = [c for c in df.columns if c and df[c].dtype.kind == "f"]
    st.dataframe(df.style.format("{:.2f}", subset=numeric, na_rep="–"), hide_index=True, width="stretch", key=key)


def lab_sets_frame(sets: Mapping[str, tuple[Mapping[str, Any], Mapping[str, Any]]]) -> pd.DataFrame:
    """The headline numbers (:data:`exeplan.evaluation.tables_md.HEADLINES`) of each lab set, with intervals."""
    from exeplan.evaluation.tables_md import HEADLINES, headline

    rows = []
    for label, path in HEADLINES:
        row: dict[str, Any] = {"number": label}
        for name, (t, x) in sets.items():
            value, iv = headline(t, x, path)
            row[name] = value
            row[f"{name} 95% CI"] = f"[{iv[0]:.2f}, {iv[1]:.2f}]" if iv else ""
        rows.append(row)
    return pd.DataFrame(rows)


def writer_kind_frame(by_kind: Mapping[str, Mapping[str, Any]]) -> pd.DataFrame:
    """exePlan's numbers per kind of writer of the default lab set."""
    return pd.DataFrame([{"kind of writer": kind, "n": row["n"],
                          "formulas precision": row["exeplan"]["formulas"].get("precision"),
                          "formulas recall": row["exeplan"]["formulas"].get("recall"),
                          "exact sub-goal sequence": row["exeplan"]["exact_subgoal_sequence"],
                          "executable": row["exeplan"]["executable"],
                          "executable and reaching the goal": row["exeplan"]["executable_and_correct"]}
                         for kind, row in by_kind.items()])


def lab_sets_section(ws: Workspace, tables: Mapping[str, Any], ci: Any) -> None:
    """The default lab set beside the others ``reproduce`` reported, and per kind of writer."""
    if not isinstance(ci, Mapping) or not isinstance(tables.get("lab"), Mapping):
        return
    sets = {str(tables["lab"].get("name")): (tables, ci)}
    for lab in Artifacts(ws).lab_sets()[1:]:
        t, x = read_json(lab.tables), read_json(lab.intervals)
        if isinstance(t, Mapping) and isinstance(x, Mapping):
            sets[lab.name] = (t, x)
    if len(sets) > 1:
        st.markdown("**The lab sets side by side** (the same models; the volunteers wrote blind, the generated "
                    "lab set shares the simulated crowd's composer and lexicon)")
        show_table(lab_sets_frame(sets), key="labsets")
    by_kind = ci.get("by_writer_kind")
    if isinstance(by_kind, Mapping) and by_kind:
        st.markdown("**exePlan by kind of writer** (the default lab set)")
        show_table(writer_kind_frame(by_kind), key="bykind")


def tables_section(ws: Workspace) -> None:
    got = _tables_and_intervals(ws)
    if got is None:
        return
    tables, ci = got
    _headline(tables)
    lab_sets_section(ws, tables, ci)
    beyond = ci.get("beyond") if isinstance(ci, Mapping) else None
    _beyond_the_paper(tables, ci, beyond)
    t3, t4, t5 = st.tabs(["Table 3: formula detection", "Table 4: plan identification", "Table 5: MES mapping"])
    with t3:
        _table3_tab(tables, ci, beyond)
    with t4:
        _table4_tab(tables, ci, beyond)
    with t5:
        _table5_tab(tables, ci)
    st.caption("Our numbers are on the simulated crowd and lab set; the paper's are on its AMT corpus.")


def _tables_and_intervals(ws: Workspace) -> tuple[Any, Any] | None:
    """``tables.json`` (or the annotation stage's Table 3 in its place) and the intervals; None: nothing yet."""
    tables = read_json(Artifacts(ws).tables())
    ci_path = ci_file(ws)
    ci = read_json(ci_path) if ci_path else None
    if tables is None:
        not_yet("the reproduced tables (reports/tables.json)", "exeplan reproduce")
        annotation = read_json(Artifacts(ws).table3_report())
        if annotation and "table3" in annotation:
            st.caption("Table 3 below is the annotation stage's (reports/annotation_table3.json, on the simulated "
                       "lab set), without confidence intervals.")
            tables = {"table3": annotation["table3"]}
        else:
            return None
    elif ci is None:
        st.caption("No confidence-interval file in reports/ yet; intervals are left out.")
    return tables, ci


def _headline(tables: Any) -> None:
    """The executable share of each method, and the lab set the tables are on."""
    if isinstance(tables, Mapping) and isinstance(tables.get("executability"), Mapping):
        ex = tables["executability"]
        cols = st.columns(len(METHODS))
        for col, m in zip(cols, METHODS, strict=True):
            if m in ex:
                paper = paper_value(("executability", m))
                col.metric(f"executable plans ({m})", f"{ex[m]:.2f}",
                           help=f"the paper: {paper:.2f}" if paper is not None else None)
    lab = tables.get("lab") if isinstance(tables, Mapping) else None
    if isinstance(lab, Mapping):
        st.caption(f"On the {md_escape(str(lab.get('name')))} lab set ({lab.get('n')} instructions).")


def _beyond_the_paper(tables: Any, ci: Any, beyond: Any) -> None:
    """What the report adds to the paper: validated plans, the orderings, held-out Table 3, HuRIC."""
    if isinstance(beyond, Mapping):
        rows = [{"method": m, "executable and reaching the gold goal": v.get("executable_and_correct"),
                 "validated in simulation": v.get("validated_proportion")}
                for m, v in beyond.items() if isinstance(v, Mapping) and m in ("literal", "exeplan")]
        if rows:
            st.markdown("**Beyond the paper** (share of lab plans; validated = executable, run in the MuJoCo "
                        "workcell and reaching the gold goal; empty when reproduce ran without simulation)")
            show_table(pd.DataFrame(rows), key="beyond")
    if all(k in tables for k in ("table3", "table4", "table5", "executability")):
        st.markdown("**The paper's orderings** (each average is the mean of average precision and recall; the "
                    "difference's interval is a paired bootstrap)")
        ordering_ci = ci.get("ordering_intervals") if isinstance(ci, Mapping) else None
        show_table(orderings_frame(tables, ordering_ci), key="orderings")
    held = ci.get("heldout_table3") if isinstance(ci, Mapping) else None
    if isinstance(held, Mapping) and held.get("averages"):
        st.markdown(f"**Table 3 on the crowd's {held['n_instructions']} held-out instructions** (beyond the "
                    "paper: in-distribution, many instructions, so the orderings can be told apart from a tie)")
        show_table(heldout_frame(held), key="t3.heldout")
    huric = ci.get("huric_detections") if isinstance(ci, Mapping) else None
    if isinstance(huric, Mapping) and huric:
        n = next(iter(huric.values()))["n_commands"]
        st.markdown(f"**False detections on HuRIC's {n} real robot commands** (beyond the paper: almost all lie "
                    "outside the drill / clean / install domain, so a sub-goal found is nearly always false)")
        show_table(huric_frame(huric), key="t3.huric")


def _table3_tab(tables: Any, ci: Any, beyond: Any) -> None:
    table3 = tables.get("table3", {})
    if not table3:
        not_yet("Table 3", "exeplan reproduce")
    unchecked = beyond.get("table3_without_checks") if isinstance(beyond, Mapping) else None
    if isinstance(unchecked, Mapping) and unchecked:
        st.markdown("**Averages without the planner's keyword checks** (what each detector contributes itself)")
        show_table(pd.DataFrame([{"detector": k, "precision": v.get("precision"), "recall": v.get("recall")}
                                 for k, v in unchecked.items()]), key="t3.unchecked")
    for clf in ("SVM", "NB"):
        for space in ("TC", "nonTC"):
            ours = table3.get(clf, {}).get(space)
            if ours:
                st.markdown(f"**{clf}, {space} features**")
                show_table(side_by_side(ours, ("table3", clf, space), T3_ROWS, ("precision", "recall"), ci),
                           key=f"t3.{clf}.{space}")


def _table4_tab(tables: Any, ci: Any, beyond: Any) -> None:
    table4 = tables.get("table4", {})
    if not table4:
        not_yet("Table 4", "exeplan reproduce")
    bound = beyond.get("gold_formulas") if isinstance(beyond, Mapping) else None
    if isinstance(bound, Mapping):
        st.caption(f"With the gold sub-goals, the same MLN weights reach precision {bound['precision']:.2f} and "
                   f"recall {bound['recall']:.2f}: the bound of plan identification from formulas alone (some "
                   "sub-goal sequences fit two tasks).")
    for m in METHODS:
        if table4.get(m):
            st.markdown(f"**{m}**")
            show_table(side_by_side(table4[m], ("table4", m), TASK_ROWS, ("precision", "recall"), ci),
                       key=f"t4.{m}")


def _table5_tab(tables: Any, ci: Any) -> None:
    table5 = tables.get("table5", {})
    if not table5:
        not_yet("Table 5", "exeplan reproduce")
    for m in METHODS:
        if table5.get(m):
            st.markdown(f"**{m}**")
            show_table(side_by_side(table5[m], ("table5", m), TASK_ROWS,
                                    ("mes_precision", "mes_recall", "executable_proportion"), ci), key=f"t5.{m}")


# --- plans of the lab set ------------------------------------------------------------------------

def _generated(ws: Workspace) -> Any:
    """The generated lab set's files (the one whose errors the page shows)."""
    return Artifacts(ws).lab("generated")


def plan_files(ws: Workspace) -> dict[str, Path]:
    """The plan files ``reproduce`` wrote for the generated lab set, by method."""
    lab = _generated(ws)
    return {m: lab.plans(m) for m in METHODS if lab.plans(m).exists()}


def sim_results(ws: Workspace) -> dict[str, dict[str, dict[str, Any]]]:
    """``{method: {id: result line}}`` of the generated lab set's simulation (DESIGN 5.3), where they exist."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for m in METHODS:
        p = _generated(ws).sims(m)
        if p.exists():
            lines = [json.loads(line) for line in p.read_text(encoding="utf-8").splitlines() if line.strip()]
            out[m] = {str(r.get("id")): r for r in lines if isinstance(r, Mapping)}
    return out


@st.cache_data(show_spinner="Planning the lab set ...", max_entries=2)
def plan_lab_now(root: str, key: tuple[tuple[str, int], ...]) -> dict[str, list[dict[str, Any]]]:
    """Plans (JSON) of the lab set by both methods, made with the workspace's current models."""
    from exeplan.evaluation.evaluate import read_gold
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.planning.planner import Planner

    ws = Workspace(Path(root))
    golds = read_gold(Artifacts(ws).generated_lab())
    items = [(g.id, g.text, g.world) for g in golds]
    exeplan = Planner.load(ws).plan_many(items)
    literal = [LiteralPlanner().plan(text, world, id=i) for i, text, world in items]
    return {"exeplan": [p.to_json() for p in exeplan], "literal": [p.to_json() for p in literal]}


def lab_plans(ws: Workspace) -> dict[str, dict[str, Any]] | None:
    """``{method: {id: Plan or error}}`` from reproduce's files, else from planning now (on request)."""
    from exeplan.evaluation.evaluate import read_plans
    from exeplan.plans import Plan

    files = plan_files(ws)
    if files:
        st.caption("Plans: " + ", ".join(f"{m} from reports/{p.relative_to(ws.reports)}" for m, p in files.items()))
        return {m: read_plans(p) for m, p in files.items()}
    not_yet("plans of the lab set", "exeplan reproduce")
    from exeplan.planning.planner import models_present

    if not models_present(ws):
        return None
    if not st.toggle("Plan the lab set now with the workspace's models", key="eval.plan_now"):
        return None
    made = plan_lab_now(str(ws.root), mtimes(Artifacts(ws).generated_lab(), *Artifacts(ws).planner_models()))
    return {m: {p["id"]: Plan.from_json(p) for p in plans} for m, plans in made.items()}


def error_rows(golds: list[Any], plans: Mapping[str, Mapping[str, Any]],
               sims: Mapping[str, Mapping[str, Mapping[str, Any]]] | None = None) -> pd.DataFrame:
    """One row per lab instruction and method: gold against prediction, what is wrong, and (where the
    plans were executed) what the simulation said."""
    from exeplan.evaluation.evaluate import reaches_goal
    from exeplan.plans import Plan

    rows = []
    for method, by_id in plans.items():
        for g in golds:
            p = by_id.get(g.id)
            plan = p if isinstance(p, Plan) else None
            gold_f, pred_f = set(g.formulas), set(plan.formulas) if plan else set()
            problems = []
            if plan is None:
                problems.append("no plan" if p is None else f"error: {p}")
            else:
                if plan.task != g.task:
                    problems.append("wrong task")
                if gold_f != pred_f:
                    problems.append("wrong formulas")
                if not plan.executable:
                    problems.append("not executable")
                elif not reaches_goal(plan, g):
                    problems.append("goal not reached")
            sim = (sims or {}).get(method, {}).get(g.id)
            if sim is not None and plan is not None and plan.executable and not sim.get("success"):
                problems.append("failed in simulation")
            rows.append({"method": method, "id": g.id, "gold task": g.task,
                         "predicted task": plan.task if plan else None,
                         "gold formulas": ", ".join(f for f in FORMULAS if f in gold_f),
                         "predicted formulas": ", ".join(f for f in FORMULAS if f in pred_f),
                         "missed": ", ".join(f for f in FORMULAS if f in gold_f - pred_f),
                         "extra": ", ".join(f for f in FORMULAS if f in pred_f - gold_f),
                         "executable": bool(plan and plan.executable),
                         "simulation": ("" if sim is None else "validated" if sim.get("success")
                                        else f"failed: {sim.get('failure')}"),
                         "problems": ", ".join(problems),
                         "notice": plan.notice if plan else None, "text": g.text,
                         "_formulas": sorted(gold_f | pred_f)})
    return pd.DataFrame(rows)


def confusion_section(df: pd.DataFrame) -> None:
    from exeplan.evaluation.figures import confusion_counts

    st.subheader("Confusion matrices (plan identification, lab set)")
    classes = [*TASKS, "none"]
    cols = st.columns(max(1, df["method"].nunique()))
    for col, (method, part) in zip(cols, df.groupby("method", sort=False), strict=False):
        pred = [t if t in TASKS else "none" for t in part["predicted task"]]
        counts = confusion_counts(list(part["gold task"]), pred, classes)
        long = pd.DataFrame([{"gold": g, "predicted": p, "n": int(counts[i, j])}
                             for i, g in enumerate(classes) for j, p in enumerate(classes)])
        base = alt.Chart(long).encode(x=alt.X("predicted:N", sort=classes), y=alt.Y("gold:N", sort=classes))
        chart = (base.mark_rect().encode(color=alt.Color("n:Q", scale=alt.Scale(scheme="blues")))
                 + base.mark_text().encode(text="n:Q")).properties(title=method, height=220)
        col.altair_chart(chart, width="stretch")


def error_browser(df: pd.DataFrame) -> None:
    st.subheader("Error browser")
    c1, c2, c3, c4 = st.columns(4)
    methods = c1.multiselect("Method", sorted(df["method"].unique()), key="err.method", placeholder="all")
    tasks = c2.multiselect("Gold task", list(TASKS), key="err.task", placeholder="all")
    formulas = c3.multiselect("Formula", list(FORMULAS), key="err.formula", placeholder="all",
                              help="instructions whose gold or predicted formulas include it")
    only_wrong = c4.toggle("Only errors", value=True, key="err.only")
    d = df
    if methods:
        d = d[d["method"].isin(methods)]
    if tasks:
        d = d[d["gold task"].isin(tasks)]
    if formulas:
        d = d[[bool(set(f) & set(formulas)) for f in d["_formulas"]]]
    if only_wrong:
        d = d[d["problems"] != ""]
    st.caption(f"{len(d)} of {len(df)} rows")
    st.dataframe(d.drop(columns="_formulas"), hide_index=True, width="stretch", key="err.table")
    if len(d):
        labels = {i: f"{r.method} · {r.id} · {r.problems or 'ok'}" for i, r in d.iterrows()}
        pick = st.selectbox("Inspect", list(labels), format_func=labels.get, key="err.pick")
        r = d.loc[pick]
        st.markdown(f"**{md_escape(str(r['id']))}** ({r['method']}): {md_escape(r['problems'] or 'correct')}")
        st.text(r["text"])
        st.markdown(f"gold: task **{r['gold task']}**, formulas {md_escape(r['gold formulas'] or '(none)')}  \n"
                    f"predicted: task **{r['predicted task']}**, formulas "
                    f"{md_escape(r['predicted formulas'] or '(none)')}")
        if isinstance(r["notice"], str) and r["notice"]:
            st.caption(f"notice: {md_escape(str(r['notice']))}")


def lab_section(ws: Workspace) -> None:
    lab = Artifacts(ws).generated_lab()
    if not produced(lab, "the lab set (crowd/lab.jsonl)", "exeplan collection simulate"):
        return
    from exeplan.evaluation.evaluate import EvaluationInputError, read_gold

    try:
        plans = lab_plans(ws)
        if not plans:
            return
        df = error_rows(read_gold(lab), plans, sim_results(ws))
    except (EvaluationInputError, ValueError, OSError) as e:  # e.g. a plan file being rewritten
        st.error(f"The lab set or its plans cannot be read: {md_escape(str(e))}")
        return
    st.caption("The confusion matrices and the error browser are the generated lab set's: the volunteers' lab set "
               "is read only through aggregate numbers. To read errors on text written blind, plan the volunteers' "
               "dev set (exeplan/collection/volunteers/dev.jsonl) and run `exeplan evaluate --by writer`.")
    confusion_section(df)
    error_browser(df)


def figures_section(ws: Workspace) -> None:
    figs = sorted(ws.reports.glob("*.png"))
    if figs:
        with st.expander(f"Report figures ({len(figs)} in reports/)"):
            for f in figs:
                st.image(str(f), caption=f.name)


def main() -> None:
    ws = current_workspace()
    st.title("Evaluation")
    tables_section(ws)
    lab_section(ws)
    figures_section(ws)


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
