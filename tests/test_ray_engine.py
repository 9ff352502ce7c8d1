"""``--engine ray`` (issue 17): the same bytes as the local engine, bad lines included, through the real CLI.

The CLI runs in this process, on the session's one Ray instance (``ray_session``: 2 CPUs); the local
engine's output on the same input is the reference.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest
from sim_plans import plan, step

from exeplan.cli import main as exeplan
from exeplan.distributed import input_files, parquet_row_text


def _instructions(small_workspace: Path) -> list[str]:
    """The lab set's instructions as input lines (text and world), with a line without an id."""
    records = [json.loads(line) for line in (small_workspace / "crowd" / "lab.jsonl").read_text().splitlines()]
    lines = [json.dumps({"id": r["id"], "text": r["text"], "world": r["world"]}) for r in records]
    lines.insert(2, json.dumps({"text": "Drill a hole in the center, then put a screw in it."}))
    return lines


#: Lines that must each become an error line (not JSON, a bad world, no text, not UTF-8 - as bytes).
BAD_LINES: tuple[bytes, ...] = (b"{broken", json.dumps({"id": "w", "text": "Drill.", "world": {"spots": {
    "middle": {}}}}).encode(), b'{"id": 5}', b"\xff\xfe not text")


def _plan(ws: Path, inp: Path, out: Path, *extra: str) -> None:
    assert exeplan(["plan", "--workspace", str(ws), "--in", str(inp), "--out", str(out), *extra]) == 0


@pytest.mark.slow
def test_plan_on_ray_writes_the_local_engines_bytes_bad_lines_included(small_workspace: Path, ray_session,
                                                                      tmp_path: Path, capsys) -> None:
    good = [line.encode() for line in _instructions(small_workspace)]
    lines = good[:4] + list(BAD_LINES[:2]) + good[4:] + list(BAD_LINES[2:])
    inp = tmp_path / "instructions.jsonl"
    inp.write_bytes(b"\n".join(lines) + b"\n\n")  # a blank line at the end is skipped by both
    _plan(small_workspace, inp, tmp_path / "local.jsonl")
    local_summary = capsys.readouterr().out.replace("local.jsonl", "OUT")
    _plan(small_workspace, inp, tmp_path / "ray.jsonl", "--engine", "ray")
    assert capsys.readouterr().out.replace("ray.jsonl", "OUT") == local_summary
    local = (tmp_path / "local.jsonl").read_bytes()
    assert (tmp_path / "ray.jsonl").read_bytes() == local
    rows = [json.loads(line) for line in local.splitlines()]
    assert len(rows) == len(lines)
    assert sum("error" in r for r in rows) == len(BAD_LINES)  # each bad line, and only they, an error line
    assert rows[2]["id"] == "3"  # the line without an id is named by its number, as locally
    assert rows[-1]["error"].startswith(f"line {len(lines)}: the line is not UTF-8")


@pytest.mark.slow
def test_plan_on_ray_reads_a_directory_and_parquet(small_workspace: Path, ray_session, tmp_path: Path) -> None:
    lines = _instructions(small_workspace)
    whole = tmp_path / "whole.jsonl"
    whole.write_text("\n".join(lines) + "\n", encoding="utf-8")
    _plan(small_workspace, whole, tmp_path / "local.jsonl")
    local = (tmp_path / "local.jsonl").read_text(encoding="utf-8").splitlines()

    parts = tmp_path / "parts"
    parts.mkdir()
    (parts / "part-1.jsonl").write_text("\n".join(lines[:7]) + "\n", encoding="utf-8")
    (parts / "part-2.jsonl").write_text("{broken\n" + "\n".join(lines[7:]) + "\n", encoding="utf-8")
    (parts / "notes.txt").write_text("not an input\n", encoding="utf-8")
    assert [p.name for p in input_files(parts)] == ["part-1.jsonl", "part-2.jsonl"]
    _plan(small_workspace, parts, tmp_path / "dir.jsonl", "--engine", "ray")
    got = (tmp_path / "dir.jsonl").read_text(encoding="utf-8").splitlines()
    assert json.loads(got[7]) == {"id": None, "error": "part-2.jsonl line 1: the line is not JSON "
                                  "(Expecting property name enclosed in double quotes)"}
    # Every other line as planned locally, in order (line 3 has no id: in part-1 it is still its line 3).
    assert got[:7] + got[8:] == local

    objs = [json.loads(line) for line in lines if "world" in json.loads(line)]
    table = pd.DataFrame({"id": [o["id"] for o in objs], "text": [o["text"] for o in objs],
                          "world": [json.dumps(o["world"]) for o in objs]})
    table.to_parquet(tmp_path / "instructions.parquet", index=False)
    as_lines = tmp_path / "from-parquet.jsonl"
    as_lines.write_text("".join(parquet_row_text(r) + "\n" for r in pq.read_table(tmp_path / "instructions.parquet")
                                .to_pylist()), encoding="utf-8")
    _plan(small_workspace, as_lines, tmp_path / "local-pq.jsonl")
    _plan(small_workspace, tmp_path / "instructions.parquet", tmp_path / "ray-pq.jsonl", "--engine", "ray")
    assert (tmp_path / "ray-pq.jsonl").read_bytes() == (tmp_path / "local-pq.jsonl").read_bytes()
    assert [json.loads(r)["id"] for r in (tmp_path / "ray-pq.jsonl").read_text().splitlines()] == list(table["id"])


def test_plan_on_ray_without_models_says_what_the_local_engine_says(ray_session, tmp_path: Path, capsys) -> None:
    inp = tmp_path / "in.jsonl"
    inp.write_text('{"id": "a", "text": "Drill a hole."}\n', encoding="utf-8")
    messages = []
    for engine in ("local", "ray"):
        code = exeplan(["plan", "--workspace", str(tmp_path / "empty"), "--in", str(inp),
                        "--out", str(tmp_path / f"{engine}.jsonl"), "--engine", engine])
        assert code == 2
        messages.append(capsys.readouterr().err)
    assert messages[0] == messages[1]
    assert "no trained models" in messages[0]


@pytest.mark.slow
def test_simulate_on_ray_writes_the_local_engines_bytes(ray_session, tmp_path: Path, capsys) -> None:
    plans = [
        plan("clean", [step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}, "c1"),
        plan("drill", [step("DrillHole", "bottom-right")], None, "d1"),
        plan("drill", [step("DrillHole", "center")], {"tools": ["brush"]}, "nodrill"),
        plan("install", [step("InstallScrew", "center")], {"spots": {"center": {"hole": True}}}, "i1"),
        plan("drill", [step("DrillHole", "upper-right")], None, "d2"),
    ]
    texts = [json.dumps(p.to_json()).encode() for p in plans]
    texts[2:2] = [b"{not a plan", b"\xc3 not utf-8"]
    inp = tmp_path / "plans.jsonl"
    inp.write_bytes(b"\n".join(texts) + b"\n")
    for engine in ("local", "ray"):
        assert exeplan(["simulate", "--in", str(inp), "--out", str(tmp_path / f"{engine}.jsonl"), "--engine", engine,
                        "--jobs", "1" if engine == "local" else "2"]) == 0
    err = capsys.readouterr().err
    local = (tmp_path / "local.jsonl").read_bytes()
    assert (tmp_path / "ray.jsonl").read_bytes() == local
    rows = [json.loads(line) for line in local.splitlines()]
    assert [r["success"] for r in rows] == [True, True, False, False, False, True, True]
    assert rows[3]["failure"].startswith("bad plan: line 4: the line is not UTF-8")
    assert err.count("4/7 plans validated in simulation") == 2  # the same summary from both engines


@pytest.mark.slow
def test_annotate_parse_on_ray_fills_the_cache_as_the_local_engine(small_workspace: Path, ray_session,
                                                                    tmp_path: Path, capsys) -> None:
    caches, outs = {}, {}
    for engine in ("local", "ray"):
        ws = tmp_path / engine
        ws.mkdir()
        for part in ("store", "crowd"):  # the corpus, without the parse cache
            shutil.copytree(small_workspace / part, ws / part)
        assert exeplan(["annotate", "parse", "--workspace", str(ws), "--engine", engine, "--show", "5"]) == 0
        outs[engine] = capsys.readouterr().out.replace(str(ws), "WS")
        shards = sorted((ws / "cache" / "parse").glob("shard-*.parquet"))
        assert len(shards) == 1
        caches[engine] = pq.read_table(shards[0])
    assert outs["ray"] == outs["local"]
    assert caches["local"].num_rows > 50
    assert caches["ray"].equals(caches["local"])  # the same sentences, in order, with the same token rows


@pytest.mark.slow
def test_plan_simulate_on_ray_simulates_on_the_actors(small_workspace: Path, ray_session, tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch, capsys) -> None:
    lines = [*_instructions(small_workspace)[:5], "{broken"]
    inp = tmp_path / "instructions.jsonl"
    inp.write_text("\n".join(lines) + "\n", encoding="utf-8")
    _plan(small_workspace, inp, tmp_path / "local.jsonl", "--simulate")
    local_err = capsys.readouterr()

    from exeplan.commands import plan as plan_command

    def in_this_process(*_a: object, **_k: object) -> None:
        raise AssertionError("the Ray engine simulated in the driver")

    monkeypatch.setattr(plan_command, "_simulate", in_this_process)
    _plan(small_workspace, inp, tmp_path / "ray.jsonl", "--simulate", "--engine", "ray")
    ray_err = capsys.readouterr()
    assert (tmp_path / "ray.jsonl").read_bytes() == (tmp_path / "local.jsonl").read_bytes()
    local_sim = (tmp_path / "local.sim.jsonl").read_bytes()
    assert (tmp_path / "ray.sim.jsonl").read_bytes() == local_sim
    assert len(local_sim.splitlines()) == len(lines)  # the error line has its failure line too
    assert ray_err.out.replace("ray.", "OUT.") == local_err.out.replace("local.", "OUT.")


@pytest.mark.slow
def test_a_local_instance_started_by_the_command_prints_only_the_summary(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    inp = tmp_path / "plans.jsonl"
    inp.write_text(json.dumps(plan("drill", [step("DrillHole", "bottom-right")], None, "d1").to_json()) + "\n",
                   encoding="utf-8")
    env = {k: v for k, v in os.environ.items() if k not in ("RAY_ADDRESS", "RAY_BACKEND_LOG_LEVEL")}
    out = subprocess.run([sys.executable, "-m", "exeplan", "simulate", "--in", str(inp), "--out",
                          str(tmp_path / "out.jsonl"), "--engine", "ray", "--quiet"], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    # Not Ray's token notice, nor its core worker's line for each actor: the command's summary alone.
    assert out.stderr.strip().splitlines() == ["1/1 plans validated in simulation"]
