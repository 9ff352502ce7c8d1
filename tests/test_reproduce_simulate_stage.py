"""The ``simulate`` stage of ``exeplan reproduce`` on worker processes (issue 16, items 2 and 3).

The stage alone, on plans files written here (the whole pipeline is ``tests/test_reproduce.py``'s).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from sim_plans import plan, step

from exeplan.evaluation.reproduce import lab_sets
from exeplan.pipeline.config import METHODS
from exeplan.pipeline.stages import Context, run_simulate
from exeplan.workspace import Workspace


def _workspace(tmp_path: Path) -> Workspace:
    """A workspace holding only the plans of both lab sets: two that run, one that fails, one not executable."""
    ws = Workspace(tmp_path)
    plans = [
        plan("clean", [step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}, "c1"),
        plan("drill", [step("DrillHole", "center")], {"tools": ["brush"]}, "nodrill"),
        plan("drill", [step("DrillHole", "bottom-right")], None, "d1"),
    ]
    rows = [p.to_json() for p in plans]
    rows.insert(1, {**rows[0], "id": "vague", "executable": False})
    for lab in lab_sets(ws):
        lab.out.mkdir(parents=True, exist_ok=True)
        for method in METHODS:
            mine = rows if method == "exeplan" else rows[:2]  # the lab sets' files differ in length
            lab.plans(method).write_text("".join(json.dumps(r) + "\n" for r in mine), encoding="utf-8")
    return ws


def _stage(ws: Workspace, jobs: int, progress: bool = False) -> dict[Path, bytes]:
    summary = run_simulate(Context(ws, jobs=jobs, progress=progress))
    assert "volunteers exeplan 2/4 succeeded" in summary
    return {lab.sims(m): lab.sims(m).read_bytes() for lab in lab_sets(ws) for m in METHODS}


@pytest.mark.slow
def test_simulate_stage_writes_the_same_bytes_with_one_and_two_jobs(tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    ws = _workspace(tmp_path)
    one = _stage(ws, jobs=1)
    assert capsys.readouterr().err == ""  # no bar unless asked for
    two = _stage(ws, jobs=2, progress=True)
    assert one == two
    drawn = capsys.readouterr().err
    # One bar over the stage's distinct executable plans: the 8 of both lab sets are 3 but for their ids
    # (the same file in both lab sets; the literal files repeat c1), each run once.
    assert "simulate" in drawn and "/3 [" in drawn
    for path, data in one.items():
        rows = [json.loads(x) for x in data.decode().splitlines()]
        ids = ["c1", "vague", "nodrill", "d1"] if path.name == "sim_exeplan.jsonl" else ["c1", "vague"]
        assert [r["id"] for r in rows] == ids
        assert rows[1]["failure"] == "not executable: not run"
        assert rows[0]["success"] is True


@pytest.mark.slow
def test_a_plan_equal_to_another_but_for_its_id_runs_once_and_keeps_its_id(tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    ws = Workspace(tmp_path)
    c1 = plan("clean", [step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}, "c1").to_json()
    for lab in lab_sets(ws):
        lab.out.mkdir(parents=True, exist_ok=True)
        for method in METHODS:
            lab.plans(method).write_text(json.dumps(c1) + "\n" + json.dumps({**c1, "id": "c2"}) + "\n",
                                         encoding="utf-8")
    run_simulate(Context(ws, jobs=1, progress=True))
    assert "/1 [" in capsys.readouterr().err  # one run for the eight lines
    for lab in lab_sets(ws):
        for method in METHODS:
            first, second = (json.loads(x) for x in lab.sims(method).read_text(encoding="utf-8").splitlines())
            assert first["success"] is True and first["id"] == "c1"
            assert second == {**first, "id": "c2"}
