"""Dashboard readability (issue 19 item 7), with Streamlit's AppTest: labelled flag bars, a zoomed learning
curve, the run tree, the suggested label preselected, one column naming style, rounded numbers.

The screenshots of every page are ``tests/test_dashboards_browser.py``'s (headless Chromium).
"""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest
from test_dashboards import open_page, texts, workspace  # noqa: F401  (the module's workspace fixture)

from exeplan.dashboards.common import column_label, readable
from exeplan.dashboards.views.annotation import zoomed_domain

#: snake_case or CamelCase: the names of the stores' tables, not the pages' style.
_NOT_WORDS = re.compile(r"_|[a-z][A-Z]")


def _charts(at) -> list[dict]:  # type: ignore[no-untyped-def]
    return [json.loads(c.proto.spec) for c in at.get("vega_lite_chart")]


def _layers(spec: dict) -> list[dict]:
    return spec.get("layer", [spec])


def _chart_of(at, field: str) -> dict:  # type: ignore[no-untyped-def]
    """The chart whose y channel is ``field``."""
    return next(s for s in _charts(at) if any(layer["encoding"].get("y", {}).get("field") == field
                                              for layer in _layers(s)))


@pytest.mark.parametrize("page", ["collection", "annotation", "training", "planner"])
def test_one_column_style_and_rounded_numbers(monkeypatch: pytest.MonkeyPatch, workspace, page: str) -> None:  # noqa: F811
    at = open_page(monkeypatch, workspace, page)
    if page == "planner":
        at.text_area(key="instruction").input("Drill a hole at the center.").run()
    shown = [d.value for d in at.dataframe]
    assert shown
    for df in shown:
        # MLflow's metric and parameter names are identifiers, shown as logged.
        names = [c for c in map(str, df.columns) if not c.startswith(("metric.", "param."))]
        assert [c for c in names if _NOT_WORDS.search(c) and c not in ("tranCD", "tranDC", "tranCI", "tranIC",
                                                                      "tranDI", "tranID", "CleanSpot",
                                                                      "DrillHole", "InstallScrew")] == []
        floats = df.select_dtypes("float")
        assert (floats.round(3).fillna(-1) == floats.fillna(-1)).all().all(), list(floats.columns)


def test_every_quality_flag_bar_is_labelled(monkeypatch: pytest.MonkeyPatch, workspace) -> None:  # noqa: F811
    at = open_page(monkeypatch, workspace, "collection")
    spec = _chart_of(at, "flag")
    bars, labels = _layers(spec)
    assert bars["mark"]["type"] == "bar" and labels["mark"]["type"] == "text"
    assert labels["encoding"]["text"]["field"] == "assignments"  # the count at each bar's end
    assert bars["encoding"]["y"]["axis"]["labelLimit"] == 0  # no flag name cut short
    from exeplan.collection.store import CorpusStore
    from exeplan.dashboards.views.collection import flag_chart
    from exeplan.workspace import Workspace

    flags = CorpusStore(Workspace(workspace)).table("qc_flags")
    drawn = flag_chart(flags).to_dict()  # the page's chart, with its data
    data = pd.DataFrame(next(iter(drawn["datasets"].values())))
    assert dict(zip(data["flag"], data["assignments"], strict=True)) == flags["flag"].value_counts().to_dict()
    assert drawn["layer"][1]["mark"] == labels["mark"]


def test_the_learning_curve_is_zoomed_to_the_data(monkeypatch: pytest.MonkeyPatch, workspace) -> None:  # noqa: F811
    at = open_page(monkeypatch, workspace, "annotation")
    spec = _chart_of(at, "test precision")
    y = _layers(spec)[0]["encoding"]["y"]
    report = json.loads((workspace / "reports" / "annotation_table3.json").read_text())
    values = pd.Series([p for run in report["selftrain"].values() for _, p in run["curve"]])
    lo, hi = y["scale"]["domain"]
    assert [lo, hi] == zoomed_domain(values) and lo <= values.min() and values.max() <= hi
    assert hi - lo < 1 or values.max() - values.min() > 0.9  # not the fixed 0..1 axis of before


def test_zoomed_domain_stays_inside_the_range() -> None:
    assert zoomed_domain(pd.Series([1.0, 1.0])) == [0.98, 1.0]
    assert zoomed_domain(pd.Series([0.0, 1.0])) == [0.0, 1.0]


def test_the_models_suggestion_is_preselected(monkeypatch: pytest.MonkeyPatch, workspace) -> None:  # noqa: F811
    at = open_page(monkeypatch, workspace, "annotation")
    said = next(t for t in texts(at, "caption") if t.startswith("The trained detector says: "))
    guess = said.removeprefix("The trained detector says: ").split(" ")[0]
    primary = [b.key for b in at.button if b.key.startswith("label.") and b.proto.type == "primary"]
    assert primary == [f"label.{guess}"]  # one preselected button, the model's label
    at.button(key=f"label.{guess}").click().run()  # accepting it saves the model's label
    from exeplan.annotation.data import read_labels
    from exeplan.workspace import Workspace

    assert list(read_labels(Workspace(workspace))["label"])[-1] == guess
    at.button(key="label.undo").click().run()


def test_training_opens_on_the_parent_run_with_its_tree(monkeypatch: pytest.MonkeyPatch, workspace) -> None:  # noqa: F811
    at = open_page(monkeypatch, workspace, "training")
    runs = next(d.value for d in at.dataframe if list(d.value.columns)[:1] == ["run"])
    names = list(runs["run"])
    assert not names[0].lstrip().startswith("└")  # a top-level run first
    children = [n for n in names if n.lstrip().startswith("└")]
    assert children and names.index(children[0]) == 1  # its children right under it
    assert at.selectbox(key="runs.run").value is not None
    chosen = at.selectbox(key="runs.run")
    assert chosen.format_func(chosen.value).startswith(names[0] + " (")


def test_column_labels_and_rounding() -> None:
    assert column_label("median_work_time_s") == "median work time (s)"
    assert column_label("WorkerId") == "worker id" and column_label("n_flagged") == "flagged"
    df = readable(pd.DataFrame({"flag_rate": [0.123456], "n": [3]}))
    assert list(df.columns) == ["flag rate", "n"] and df["flag rate"][0] == 0.12
