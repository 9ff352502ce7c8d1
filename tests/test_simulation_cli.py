"""``exeplan simulate`` end to end, through a real subprocess."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from sim_plans import plan, step

ROOT = Path(__file__).resolve().parents[1]


def _exeplan(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "exeplan.cli", *args], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


@pytest.mark.slow
def test_simulate_writes_a_failure_line_for_a_malformed_plan_and_goes_on(tmp_path: Path) -> None:
    good = plan("clean", [step("CleanSpot", "center", "sweeper")], {"spots": {"center": {"dirty": True}}}, "ok1")
    unreachable_tool = plan("drill", [step("DrillHole", "center")], {"tools": ["brush"]}, "nodrill")
    lines = [json.dumps(good.to_json()), "{this is not json", json.dumps({"id": "bad2", "steps": "nope"}),
             "", json.dumps(unreachable_tool.to_json())]
    inp = tmp_path / "plans.jsonl"
    inp.write_text("\n".join(lines) + "\n")
    out = tmp_path / "results.jsonl"
    proc = _exeplan("simulate", "--in", str(inp), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    results = [json.loads(x) for x in out.read_text().splitlines()]
    assert [r["id"] for r in results] == ["ok1", None, "bad2", "nodrill"]
    assert results[0]["success"] is True and results[0]["failure"] is None
    assert results[1]["success"] is False and results[1]["failure"].startswith("bad plan: line 2:")
    assert results[2]["failure"].startswith("bad plan:")
    assert results[3]["failure"].startswith("missing tool:")
    for r in results:
        assert list(r) == ["id", "success", "final_world", "failure", "events", "sim_seconds"]
    assert "1/4 plans validated" in proc.stderr


def test_simulate_reports_an_unreadable_input(tmp_path: Path) -> None:
    # In-process (the subprocess path is covered above): the command's own error for a missing file.
    import argparse

    from exeplan.commands import UserError
    from exeplan.commands.simulate import run

    args = argparse.Namespace(inp=str(tmp_path / "missing.jsonl"), out=str(tmp_path / "o.jsonl"), render=None,
                              viewer=False, no_preconditions=False, board_offset=None)
    with pytest.raises(UserError, match="cannot read"):
        run(args)
    assert not (tmp_path / "o.jsonl").exists()
