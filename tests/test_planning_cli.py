"""``exeplan plan`` as a user runs it: a subprocess, a file with bad lines, the 5.1 output."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from planning_helpers import ready_workspace

KEYS_5_1 = ["id", "method", "task", "subgoals", "formulas", "mentioned_mes", "steps", "executability",
            "executable", "notice", "world",
            "provenance"]  # beyond DESIGN 5.1: what made the plan (issue 19: the English model and its version)


def run_plan(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "exeplan.cli", "plan", *args], capture_output=True, text=True,
                          timeout=300)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["exeplan", "literal"])
def test_plan_file_with_bad_lines(tmp_path: Path, method: str) -> None:
    ws = ready_workspace(tmp_path / "ws")
    inp = tmp_path / "in.jsonl"
    lines = [
        json.dumps({"id": "a1", "text": "Drill a hole at the center. Then clean the dust.", "extra": 1}),
        "this is not json",
        json.dumps({"id": "a2"}),
        json.dumps({"id": "a3", "text": "Install a screw at the upper right.",
                    "world": {"spots": {"upper-right": {"hole": True}}}}),
        json.dumps({"id": "a4", "text": "Drill a hole.", "world": {"spots": {"left": {}}}}),
    ]
    inp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out = tmp_path / "out.jsonl"
    r = run_plan("--in", str(inp), "--out", str(out), "--method", method, "--workspace", str(ws.root))
    assert r.returncode == 0, r.stderr
    rows = [json.loads(x) for x in out.read_text(encoding="utf-8").splitlines()]
    assert [row.get("id") for row in rows] == ["a1", None, "a2", "a3", "a4"]
    assert list(rows[0]) == KEYS_5_1 and rows[0]["method"] == method
    assert list(rows[3]) == KEYS_5_1 and rows[3]["world"]["spots"]["upper-right"]["hole"] is True
    assert "error" in rows[1] and "not JSON" in rows[1]["error"]
    assert "error" in rows[2] and "text" in rows[2]["error"]
    assert "error" in rows[4] and "spot" in rows[4]["error"]
    if method == "exeplan":
        assert rows[0]["task"] == "drill" and rows[0]["executable"] is True
        assert rows[0]["subgoals"] == ["DrillHole", "CleanSpot"]
        assert rows[3]["steps"][0]["subgoal"] == "InstallScrew" and rows[3]["executable"] is True


def test_unreadable_input_is_an_error(tmp_path: Path) -> None:
    r = run_plan("--in", str(tmp_path / "missing.jsonl"), "--out", str(tmp_path / "o.jsonl"),
                 "--method", "literal")
    assert r.returncode != 0 and "cannot read" in r.stderr


def test_unwritable_output_is_an_error(tmp_path: Path) -> None:
    inp = tmp_path / "in.jsonl"
    inp.write_text(json.dumps({"id": "a", "text": "Drill a hole."}) + "\n", encoding="utf-8")
    (tmp_path / "file").write_text("x")
    r = run_plan("--in", str(inp), "--out", str(tmp_path / "file" / "o.jsonl"), "--method", "literal")
    assert r.returncode != 0 and "cannot write" in r.stderr


@pytest.mark.slow
def test_plan_with_simulate_validates_every_line(tmp_path: Path) -> None:
    ws = ready_workspace(tmp_path / "ws")
    inp = tmp_path / "in.jsonl"
    inp.write_text("\n".join([
        json.dumps({"id": "d1", "text": "Drill a hole at the center.", "world": {}}),
        json.dumps({"id": "x"}),
        json.dumps({"id": "i1", "text": "Install a screw at the upper right.",
                    "world": {"spots": {"upper-right": {"hole": True}}}}),
    ]) + "\n", encoding="utf-8")
    out = tmp_path / "plans.jsonl"
    r = run_plan("--in", str(inp), "--out", str(out), "--workspace", str(ws.root), "--simulate")
    assert r.returncode == 0, r.stderr
    results = [json.loads(x) for x in (tmp_path / "plans.sim.jsonl").read_text().splitlines()]
    assert [x["id"] for x in results] == ["d1", "x", "i1"]
    assert results[0]["success"] is True and results[0]["final_world"]["spots"]["center"]["hole"] is True
    assert results[1]["success"] is False and results[1]["failure"]
    assert results[2]["success"] is True and results[2]["final_world"]["spots"]["upper-right"]["screw"] is True
    assert "reached their goal" in r.stdout
