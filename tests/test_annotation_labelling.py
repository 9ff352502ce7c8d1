"""The labelling loop, driven through its input stream; the labels file survives interruption."""

from __future__ import annotations

import io

import pandas as pd
import pytest

from exeplan.annotation.data import current_labels, read_labels
from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.labelling import label_session, uncertainty_order
from exeplan.annotation.parsing import Parser
from exeplan.workspace import Workspace


@pytest.fixture(scope="module")
def units() -> list:
    texts = ["Drill a hole at the center.", "Then clean the dust with a brush.", "Thank you.",
             "Install a screw.", "The drill is missing."]
    return [u for ins in Parser(progress=False).parse_instructions(texts) for u in ins.units]


def test_answers_skip_undo_quit(tmp_path, units: list) -> None:
    ws = Workspace(tmp_path)
    out = io.StringIO()
    # d (unit 0), x (bad key: help), s (skip unit 1), o (unit 2), u (undo unit 2), o (unit 2 again), q
    res = label_session(ws, units, input=io.StringIO("d\nx\ns\no\nu\no\nq\n"), output=out, annotator="t1")
    assert (res.answered, res.skipped, res.undone, res.quit) == (2, 1, 1, True)
    labels = current_labels(ws)
    assert labels == {units[0].key: "DrillHole", units[2].key: "Other"}
    df = read_labels(ws)
    assert list(df.columns) == ["unit_key", "text", "label", "annotator", "time"]
    assert set(df["annotator"]) == {"t1"} and df["time"].dt.tz is not None
    assert "[c]lean" in out.getvalue() and "undone" in out.getvalue()


def test_interrupted_session_keeps_answers_and_resumes(tmp_path, units: list) -> None:
    ws = Workspace(tmp_path)
    label_session(ws, units, input=io.StringIO("c\n"), output=io.StringIO())  # input ends: interrupted
    assert len(current_labels(ws)) == 1
    # A new session asks only for the units not yet labelled.
    out = io.StringIO()
    label_session(ws, units, input=io.StringIO("i\ni\no\no\n"), output=out)
    assert out.getvalue().startswith(f"{len(units) - 1} units to label")
    assert len(current_labels(ws)) == len(units)
    assert pd.read_parquet(ws.store / "labels.parquet").shape[0] == len(units)


def test_most_uncertain_first(tmp_path, units: list) -> None:
    det = SubgoalDetector().fit(units[:4], ["DrillHole", "CleanSpot", "Other", "InstallScrew"])
    order = uncertainty_order(units, det)
    gaps = det.margin(units)
    assert [round(float(gaps[i]), 9) for i in order] == sorted(round(float(g), 9) for g in gaps)
    out = io.StringIO()
    label_session(Workspace(tmp_path), units, detector=det, input=io.StringIO("q\n"), output=out)
    assert f"[{units[order[0]].key}]" in out.getvalue()


def test_skipping_everything_ends(tmp_path, units: list) -> None:
    res = label_session(Workspace(tmp_path), units, input=io.StringIO("s\n" * 50), output=io.StringIO())
    assert res.answered == 0 and not res.quit and res.skipped == len(units)
