"""Training: the workspace's MLflow runs, the MLN weight table (Fig. 9), top features per classifier (Fig. 7).

Runs are read from the workspace's tracking store (:attr:`exeplan.workspace.Workspace.mlflow_uri`, the
one :mod:`exeplan.tracking` writes) with MLflow's client. The weights are
``models/mln_weights.json`` (:class:`exeplan.planning.mln.FormulaWeights`); the features are the
detectors' own :meth:`~exeplan.annotation.detector.SubgoalDetector.top_features`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import altair as alt
import pandas as pd
import streamlit as st

from exeplan.dashboards.common import (
    md_escape,
    mtimes,
    not_yet,
    produced,
    show_table,
    workspace_page,
)
from exeplan.pipeline.artifacts import Artifacts
from exeplan.planning.mln import load_weights
from exeplan.tracking import EXPERIMENT
from exeplan.workspace import Workspace


def _store_file(ws: Workspace) -> Path | None:
    """The SQLite file of the default tracking store; None when ``MLFLOW_TRACKING_URI`` points elsewhere."""
    return None if os.environ.get("MLFLOW_TRACKING_URI") else Artifacts(ws).tracking_store()


@st.cache_data(show_spinner="Reading MLflow runs ...", max_entries=4)
def mlflow_runs(uri: str, key: tuple[tuple[str, int], ...]) -> pd.DataFrame:
    """Every run of the ``exeplan`` experiment: name, status, times, parameters and latest metrics."""
    from mlflow.tracking import MlflowClient

    client = MlflowClient(tracking_uri=uri)
    exp = client.get_experiment_by_name(EXPERIMENT)
    if exp is None:
        return pd.DataFrame()
    rows = []
    for run in client.search_runs([exp.experiment_id], max_results=500, order_by=["attributes.start_time DESC"]):
        row: dict[str, Any] = {"run_id": run.info.run_id, "name": run.info.run_name, "status": run.info.status,
                               "start": pd.to_datetime(run.info.start_time, unit="ms", utc=True),
                               "parent": run.data.tags.get("mlflow.parentRunId", "")}
        row.update({f"param.{k}": v for k, v in run.data.params.items()})
        row.update({f"metric.{k}": v for k, v in run.data.metrics.items()})
        rows.append(row)
    return pd.DataFrame(rows)


@st.cache_data(show_spinner=False, max_entries=32)
def metric_history(uri: str, run_id: str, metric: str, key: tuple[tuple[str, int], ...]) -> pd.DataFrame:
    from mlflow.tracking import MlflowClient

    history = MlflowClient(tracking_uri=uri).get_metric_history(run_id, metric)
    return pd.DataFrame({"step": [m.step for m in history], metric: [m.value for m in history]})


def run_tree(runs: pd.DataFrame) -> pd.DataFrame:
    """The runs in tree order: each top-level run (newest first) followed by its descendants (oldest
    first, in the order they ran), with ``depth`` and ``run`` (the name indented by its depth).

    A run whose parent is not among ``runs`` is a top-level one.

    >>> t = pd.Timestamp
    >>> runs = pd.DataFrame({"run_id": ["c1", "p", "c2", "q"], "name": ["a", "P", "b", "Q"],
    ...                      "parent": ["p", "", "p", ""],
    ...                      "start": [t(2), t(1), t(3), t(0)]})
    >>> run_tree(runs)[["run", "depth"]].values.tolist()
    [['P', 0], ['└ a', 1], ['└ b', 1], ['Q', 0]]
    """
    ids = set(runs["run_id"])
    children: dict[str, list[int]] = {}
    roots = []
    for i, r in runs.iterrows():
        parent = r["parent"] if isinstance(r["parent"], str) else ""
        if parent and parent in ids and parent != r["run_id"]:
            children.setdefault(parent, []).append(i)
        else:
            roots.append(i)
    order: list[tuple[int, int]] = []
    seen: set[int] = set()

    def visit(i: int, depth: int) -> None:
        if i in seen:  # a cycle in the tags: show each run once
            return
        seen.add(i)
        order.append((i, depth))
        for j in sorted(children.get(runs.at[i, "run_id"], []), key=lambda k: runs.at[k, "start"]):
            visit(j, depth + 1)

    for i in sorted(roots, key=lambda k: runs.at[k, "start"], reverse=True):
        visit(i, 0)
    out = runs.loc[[i for i, _ in order]].reset_index(drop=True)
    out["depth"] = [d for _, d in order]
    out["run"] = ["\u2003" * (d - 1) + "└ " + n if d else n for n, d in zip(out["name"], out["depth"], strict=True)]
    return out


def runs_section(ws: Workspace) -> None:
    st.subheader("MLflow runs")
    db = _store_file(ws)
    if db is not None and not db.exists():
        not_yet("the MLflow tracking store (mlflow.db)", "exeplan train")
        return
    uri = ws.mlflow_uri
    key = mtimes(db) if db is not None else ()
    runs = mlflow_runs(uri, key)
    if runs.empty:
        not_yet(f"an MLflow run in experiment '{EXPERIMENT}'", "exeplan train")
    else:
        runs = run_tree(runs)
        base = ["run", "status", "start"]
        params = sorted(c for c in runs.columns if c.startswith("param."))
        metrics = sorted(c for c in runs.columns if c.startswith("metric."))
        st.caption("Each parent run (a reproduce, a training, a sweep) with its child runs under it, the newest "
                   "first.")
        show_table(runs[base + metrics + params].assign(start=runs["start"].dt.strftime("%Y-%m-%d %H:%M:%S")),
                   key="runs", digits=3, rename=False)  # MLflow's names are identifiers: shown as logged
        labels = {r.run_id: f"{r.run} ({r.start:%Y-%m-%d %H:%M}, {r.run_id[:8]})" for r in runs.itertuples()}
        # Opens on the newest parent run: the run a person started, not the last of its children.
        run_id = st.selectbox("Run", list(labels), index=0, format_func=labels.get, key="runs.run")
        run = runs.set_index("run_id").loc[run_id]
        c1, c2 = st.columns(2)
        with c1:
            st.markdown("**Parameters**")
            st.dataframe(run[params].dropna().rename(lambda c: c[6:]).to_frame("value"), key="runs.params",
                         width="stretch")
        with c2:
            st.markdown("**Metrics (latest value)**")
            values = pd.to_numeric(run[metrics].dropna(), errors="coerce").round(3)
            st.dataframe(values.rename(lambda c: c[7:]).to_frame("value"), key="runs.metrics", width="stretch",
                         column_config={"value": st.column_config.NumberColumn(format="%.3f")})
        names = [c[7:] for c in metrics if pd.notna(run[c])]
        if names:
            metric = st.selectbox("Metric history", names, key="runs.metric")
            hist = metric_history(uri, run_id, metric, key)
            if len(hist) > 1:
                st.line_chart(hist, x="step", y=metric, height=250)
            else:
                st.caption("This metric has a single value.")
    backend = uri if db is None else f"sqlite:///{db}"
    st.markdown("**MLflow UI**: run the command below, then open "
                "[http://127.0.0.1:5000](http://127.0.0.1:5000).")
    st.code(f"mlflow ui --backend-store-uri {backend} --host 127.0.0.1 --port 5000", language="bash")


def weights_section(ws: Workspace) -> None:
    st.subheader("MLN formula weights per task (paper Fig. 9)")
    path = Artifacts(ws).mln_weights()
    if not produced(path, "the MLN weights (models/mln_weights.json)", "exeplan train"):
        return
    try:
        weights = load_weights(path)
    except (OSError, ValueError, KeyError) as e:  # half-written, or of another version
        st.error(f"{path} cannot be read ({type(e).__name__}: {md_escape(str(e))}); run `exeplan train` again.")
        return
    table = pd.DataFrame(weights.matrix, index=list(weights.tasks), columns=list(weights.formulas))
    long = table.reset_index(names="task").melt(id_vars="task", var_name="formula", value_name="weight")
    lim = float(max(abs(long["weight"]).max(), 1e-9))
    base = alt.Chart(long).encode(x=alt.X("formula:N", sort=list(weights.formulas)), y=alt.Y("task:N",
                                                                                           sort=list(weights.tasks)))
    heat = base.mark_rect().encode(color=alt.Color("weight:Q", scale=alt.Scale(scheme="redblue", domain=[lim, -lim])),
                                   tooltip=["task", "formula", alt.Tooltip("weight:Q", format=".3f")])
    labels = base.mark_text(fontSize=11).encode(text=alt.Text("weight:Q", format=".2f"))
    st.altair_chart((heat + labels).properties(height=200), width="stretch")
    st.dataframe(table.round(3).style.format("{:.3f}"), key="weights")  # the data as shown, for a copy
    info_path = Artifacts(ws).training_report()
    if info_path.exists():
        with st.expander("What the weights were trained on (models/training.json)"):
            st.json(json.loads(info_path.read_text(encoding="utf-8")))
    fig = Artifacts(ws).fig9()
    if fig.exists():
        with st.expander("The report figure (reports/fig9_mln_weights.png)"):
            st.image(str(fig))


@st.cache_resource(show_spinner=False, max_entries=8)
def _detector(path: str, key: tuple[tuple[str, int], ...]) -> Any:
    from exeplan.annotation.detector import SubgoalDetector

    return SubgoalDetector.load(path)


def detector_files(ws: Workspace) -> list[Path]:
    """The planner's detector and the annotation stage's four Table 3 detectors (in the table's order), where
    they exist (:class:`exeplan.pipeline.artifacts.Artifacts`)."""
    art = Artifacts(ws)
    return [f for f in (art.planner_detector(), *art.detectors().values()) if f.exists()]


def features_section(ws: Workspace) -> None:
    st.subheader("Top influential features per classifier (paper Fig. 7)")
    files = detector_files(ws)
    if not files:
        not_yet("a trained sub-goal detector (models/detector.json)", "exeplan train")
        return
    names = {str(f): str(f.relative_to(ws.models)) for f in files}
    c1, c2 = st.columns([3, 1])
    chosen = c1.selectbox("Detector", list(names), format_func=names.get, key="features.detector")
    k = c2.slider("Features per label", 5, 30, 10, key="features.k")
    try:
        det = _detector(chosen, mtimes(Path(chosen)))
    except (OSError, ValueError, KeyError) as e:
        st.error(f"{names[chosen]} cannot be read ({type(e).__name__}: {md_escape(str(e))}).")
        return
    st.caption(f"classifier {det.classifier}, feature space {det.features}, {len(det.feature_names_)} features")
    rows = [{"label": str(label), "feature": name, "weight": w, "type": det.feature_type(name)}
            for label in det.classes_ for name, w in det.top_features(str(label), k)]
    df = pd.DataFrame(rows)
    cols = st.columns(2)
    for i, label in enumerate(det.classes_):
        part = df[df["label"] == str(label)]
        chart = (alt.Chart(part).mark_bar().encode(
            x=alt.X("weight:Q"),
            y=alt.Y("feature:N", sort="-x", title=None, axis=alt.Axis(labelOverlap=False, labelLimit=240)),
            color=alt.Color("type:N", legend=alt.Legend(labelLimit=160)),
            tooltip=["feature", "type", alt.Tooltip("weight:Q", format=".3f")])
            .properties(title=str(label), height=24 * len(part) + 30))
        cols[i % 2].altair_chart(chart, width="stretch")
    fig = Artifacts(ws).fig7()  # as the report stage drew it (the SVM-TC detector)
    if fig.exists():
        with st.expander(f"The report figure (reports/{fig.name})"):
            st.image(str(fig))


def main() -> None:
    workspace_page("Training", {"MLflow runs": runs_section, "MLN weights (Fig. 9)": weights_section,
                                "Top features (Fig. 7)": features_section})


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
