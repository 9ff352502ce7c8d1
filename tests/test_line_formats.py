"""Issue 18, points 3, 4 and 9: the line schemas, hostile lines, the caps, incremental output, --out checks.

The commands run as a user runs them (a subprocess of ``exeplan.cli``), mostly with the literal method,
which needs no trained model: the checks sit in front of both planners.
"""

from __future__ import annotations

import doctest
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from jsonschema import Draft202012Validator
from sim_plans import plan, step

import exeplan.limits as limits
import exeplan.lines as lines
import exeplan.schemas as schemas
from exeplan.cli import main
from exeplan.planning.literal import LiteralPlanner
from exeplan.plans import error_line
from exeplan.schemas import problem
from exeplan.vocabulary import MES_TYPES, SPOTS, SUBGOALS, TOOLS

ROOT = Path(__file__).resolve().parents[1]
RESULT_KEYS = ["id", "success", "final_world", "failure", "events", "sim_seconds"]


def exeplan(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "exeplan.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def read_rows(path: Path) -> list[dict[str, Any]]:
    # Strict UTF-8: an output line that is not valid text fails here.
    return [json.loads(x) for x in path.read_bytes().decode("utf-8").splitlines()]


def good_plan(pid: str = "ok1") -> dict[str, Any]:
    return plan("clean", [step("CleanSpot", "center", "sweeper")], {"spots": {"center": {"dirty": True}}},
                pid).to_json()


@pytest.mark.parametrize("module", [limits, lines, schemas])
def test_doctests(module: object) -> None:
    result = doctest.testmod(module)  # type: ignore[arg-type]
    assert result.attempted > 0 and result.failed == 0


# --- the schemas ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", schemas.NAMES)
def test_the_shipped_schemas_are_draft_2020_12(name: str) -> None:
    s = schemas.schema(name)
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(s)


def test_the_schemas_spell_the_vocabulary() -> None:
    world = schemas.schema("world")
    assert world["properties"]["spots"]["propertyNames"]["enum"] == list(SPOTS)
    assert world["properties"]["tools"]["items"]["enum"] == list(TOOLS)
    defs = schemas.schema("plan")["$defs"]
    assert defs["step"]["properties"]["subgoal"]["enum"] == list(SUBGOALS)
    assert list(defs["mes"]["properties"]) == list(MES_TYPES)


@pytest.mark.parametrize("line", [
    {"id": "a1", "text": "Drill a hole.", "world": {"spots": {"center": {"dirty": True}}, "tools": ["driller"]}},
    {"id": "a1", "text": "Drill a hole.", "gold": {"task": "drill"}, "volunteer": 3},  # other keys are ignored
    {"id": 17, "text": "Drill a hole."},  # a numeric id is written as its string
    {"text": "Drill a hole.", "world": None},  # no id: the line number; no world: the default one
    {"id": None, "text": "Drill a hole.", "world": {"spots": None}},
    {"id": "a1", "text": "Drill a hole.", "world": {}},
])
def test_instruction_lines_valid_today_stay_valid(line: dict[str, Any]) -> None:
    assert problem("instruction", line) is None


def test_what_the_planners_write_is_valid_against_the_plan_schema() -> None:
    literal = LiteralPlanner().plan("Drill a hole at the center, then clean the dust with the brush.", id="x")
    assert problem("plan", literal.to_json()) is None
    assert problem("plan", good_plan()) is None
    assert problem("plan", error_line(None, "line 2: the line is not JSON")) is None
    minimal = {"id": "m", "steps": [{"subgoal": "DrillHole"}]}  # what Plan.from_json reads with defaults
    assert problem("plan", minimal) is None


@pytest.mark.parametrize(("name", "line", "expected"), [
    ("instruction", [], "the line must be an object, got an array"),
    ("instruction", {"id": "a"}, "the line needs 'text'"),
    ("instruction", {"id": "a", "text": ""}, "text must be a non-empty string"),
    ("instruction", {"id": {"x": 1}, "text": "Drill."}, "id must be a string, a number or null, got an object"),
    ("instruction", {"text": "Drill.", "world": []}, "world must be an object or null, got an array"),
    ("instruction", {"text": "Drill.", "world": {"tools": "driller"}}, "world.tools must be an array, got a string"),
    ("instruction", {"text": "Drill.", "world": {"spots": {"center": {"hole": "yes"}}}},
     "world.spots.center.hole must be a boolean, got a string"),
    ("plan", {"id": "p", "steps": [{"subgoal": "DrillHole", "mes": ["loc"]}]},
     "steps[0].mes must be an object or null, got an array"),
    ("plan", {"id": "p", "steps": ["DrillHole"]}, "steps[0] must be an object, got a string"),
    ("plan", {"id": "p", "steps": [], "executability": "high"}, "executability must be a number, got a string"),
    ("plan", {"id": "p", "steps": [{"subgoal": "CleanSpot", "mes": {"loc": 3}}]},
     "steps[0].mes.loc must be a string or null, got a number"),
    ("plan", {"steps": []}, "the line needs 'id'"),
])
def test_a_bad_line_is_named_by_its_field(name: schemas.SchemaName, line: Any, expected: str) -> None:
    assert problem(name, line) == expected  # type: ignore[arg-type]


# --- exeplan plan: hostile lines, the caps --------------------------------------------------------------

HOSTILE_INSTRUCTIONS: list[tuple[str, str | None, str]] = [
    # (line, id in the error line, what the error says)
    ('{"id": "deep", "text": "Drill.", "x": ' + "[" * 100_000 + "]" * 100_000 + "}", None,
     "line 1: the line is not JSON (nested too deeply)"),
    ('{"id": "\\ud800", "text": "Drill a hole."}', None, "line 2: id holds a lone surrogate (U+D800)"),
    ('{"id": "s2", "text": "Drill a hole at \\udfff."}', "s2", "line 3: text holds a lone surrogate (U+DFFF)"),
    ("[1, 2]", None, "line 4: the line must be an object, got an array"),
    ('"Drill a hole."', None, "line 5: the line must be an object, got a string"),
    ("null", None, "line 6: the line must be an object, got null"),
    ('{"id": "t", "text": ["Drill a hole."]}', "t", "line 7: text must be a string, got an array"),
    ('{"id": true, "text": "Drill a hole."}', None, "line 8: id must be a string, a number or null"),
    ('{"id": "w", "text": "Drill.", "world": {"tools": "driller"}}', "w", "line 9: world.tools must be an array"),
    ('{"id": "nan", "text": "Drill.", "x": NaN}', None, "line 10: the line is not JSON (NaN is not a JSON number)"),
    (json.dumps({"id": "long", "text": "Drill a hole. " * 500}), "long",
     "line 11: the instruction has 7,000 characters; at most 5,000 are planned (--max-instruction-chars)"),
]


def _write_instructions(path: Path, extra: list[str] = ()) -> None:  # type: ignore[assignment]
    body = [line for line, _, _ in HOSTILE_INSTRUCTIONS] + list(extra)
    path.write_bytes(("\n".join(body) + "\n").encode("utf-8", "surrogatepass"))


@pytest.mark.slow
@pytest.mark.parametrize("method", ["literal", "exeplan"])
def test_hostile_instruction_lines_become_error_lines_and_the_run_goes_on(tmp_path: Path, method: str) -> None:
    from planning_helpers import ready_workspace

    inp, out = tmp_path / "in.jsonl", tmp_path / "out.jsonl"
    good = [json.dumps({"id": "ok", "text": "Drill a hole at the center."}),
            json.dumps({"id": 7, "text": "Clean the center."})]
    _write_instructions(inp, good)
    with inp.open("ab") as fh:  # a line that is not UTF-8, then the good lines once more
        fh.write(b'{"id": "latin", "text": "caf\xe9"}\n' + "\n".join(good).encode() + b"\n")
    extra = ["--workspace", str(ready_workspace(tmp_path / "ws").root)] if method == "exeplan" else []
    r = exeplan("plan", "--in", str(inp), "--out", str(out), "--method", method, *extra, timeout=300)
    assert r.returncode == 0, r.stderr
    rows = read_rows(out)
    assert len(rows) == len(HOSTILE_INSTRUCTIONS) + 5
    for row, (_, line_id, message) in zip(rows, HOSTILE_INSTRUCTIONS, strict=False):
        assert list(row) == ["id", "error"] and row["id"] == line_id and row["error"].startswith(message), row
    ok, seven, latin, ok2, seven2 = rows[len(HOSTILE_INSTRUCTIONS):]
    assert latin == {"id": None, "error": "line 14: the line is not UTF-8 (byte 0xe9 at byte 29)"}
    for row in (ok, seven, ok2, seven2):
        assert "error" not in row and row["method"] == method and problem("plan", row) is None
    assert [ok["id"], seven["id"]] == ["ok", "7"] and ok["subgoals"] == ["DrillHole"]
    assert f"{len(rows)} lines" in r.stdout and f"{len(HOSTILE_INSTRUCTIONS) + 1} errors" in r.stdout


def test_the_instruction_cap_is_configurable(tmp_path: Path) -> None:
    inp, out = tmp_path / "in.jsonl", tmp_path / "out.jsonl"
    inp.write_text(json.dumps({"id": "long", "text": "Drill a hole at the center. " * 250}) + "\n")  # 7,000
    r = exeplan("plan", "--in", str(inp), "--out", str(out), "--method", "literal",
                "--max-instruction-chars", "8000")
    assert r.returncode == 0, r.stderr
    [row] = read_rows(out)
    assert "error" not in row and row["task"] == "drill"
    r = exeplan("plan", "--in", str(inp), "--out", str(out), "--method", "literal", "--max-instruction-chars", "0")
    assert r.returncode == 2 and "--max-instruction-chars" in r.stderr


def test_a_two_megabyte_instruction_is_refused_at_once(tmp_path: Path) -> None:
    inp, out = tmp_path / "in.jsonl", tmp_path / "out.jsonl"
    inp.write_text(json.dumps({"id": "huge", "text": "Drill a hole. " * 150_000}) + "\n"
                   + json.dumps({"id": "ok", "text": "Drill a hole."}) + "\n")
    t0 = time.perf_counter()
    r = exeplan("plan", "--in", str(inp), "--out", str(out), "--method", "literal", timeout=60)
    assert r.returncode == 0, r.stderr
    assert time.perf_counter() - t0 < 30  # 222 s before (with the exePlan method)
    huge, ok = read_rows(out)
    assert huge["id"] is None and huge["error"] == "line 1: the line is longer than 1,000,000 bytes; not read"
    assert ok["id"] == "ok" and "error" not in ok


# --- exeplan simulate: hostile lines, the step cap ------------------------------------------------------

@pytest.mark.slow
def test_hostile_plan_lines_become_failure_lines_and_the_run_goes_on(tmp_path: Path) -> None:
    good = good_plan()
    mes_list = {**good, "id": "mes-list", "steps": [{**good["steps"][0], "mes": ["loc", "center"]}]}
    many = {**good, "id": "many", "steps": good["steps"] * 500}
    surrogate = json.dumps({**good, "id": "sur"}).replace('"loc": "center"', '"loc": "\\udc80"')
    body = [json.dumps(mes_list), json.dumps(many), surrogate,
            '{"id": "deep", "steps": ' + "[" * 100_000 + "]" * 100_000 + "}",
            json.dumps({**good, "id": "step-str", "steps": ["CleanSpot"]}),
            json.dumps({**good, "id": "exe-str", "executability": "0.9"}),
            '"a plan"', json.dumps(good)]
    inp, out = tmp_path / "plans.jsonl", tmp_path / "results.jsonl"
    inp.write_text("\n".join(body) + "\n")
    r = exeplan("simulate", "--in", str(inp), "--out", str(out))
    assert r.returncode == 0, r.stderr
    rows = read_rows(out)
    assert [x["id"] for x in rows] == ["mes-list", "many", "sur", None, "step-str", "exe-str", None, "ok1"]
    assert all(list(x) == RESULT_KEYS for x in rows)
    failures = [x["failure"] for x in rows[:-1]]
    assert failures == [
        "bad plan: line 1: steps[0].mes must be an object or null, got an array",
        "bad plan: line 2: the plan has 500 steps; at most 50 are simulated (--max-steps)",
        "bad plan: line 3: steps[0].mes.loc holds a lone surrogate (U+DC80), which is not text",
        "bad plan: line 4: the line is not JSON (nested too deeply)",
        "bad plan: line 5: steps[0] must be an object, got a string",
        "bad plan: line 6: executability must be a number, got a string",
        "bad plan: line 7: the line must be an object, got a string",
    ]
    assert rows[-1]["success"] is True and "1/8 plans validated" in r.stderr


@pytest.mark.slow
def test_the_step_cap_is_configurable(tmp_path: Path) -> None:
    good = good_plan()
    two = {**good, "steps": good["steps"] * 2}
    inp, out = tmp_path / "plans.jsonl", tmp_path / "results.jsonl"
    inp.write_text(json.dumps(two) + "\n")
    assert exeplan("simulate", "--in", str(inp), "--out", str(out), "--max-steps", "1").returncode == 0
    [row] = read_rows(out)
    assert row["failure"] == "bad plan: line 1: the plan has 2 steps; at most 1 are simulated (--max-steps)"
    assert exeplan("simulate", "--in", str(inp), "--out", str(out)).returncode == 0
    [row] = read_rows(out)
    assert row["success"] is True


# --- incremental output ---------------------------------------------------------------------------------

def test_a_crash_late_in_a_file_keeps_what_was_done(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    from exeplan.commands import plan as plan_command

    inp, out = tmp_path / "in.jsonl", tmp_path / "out.jsonl"
    inp.write_text("".join(json.dumps({"id": f"a{i}", "text": "Drill a hole."}) + "\n" for i in range(300)))
    out.write_text("the previous run's output\n")
    real = LiteralPlanner.plan

    def crash_at_a280(self: LiteralPlanner, text: str, world: Any = None, id: str = "") -> Any:
        if id == "a280":
            raise KeyboardInterrupt  # the user's Ctrl-C late in the file
        return real(self, text, world, id=id)

    monkeypatch.setattr(LiteralPlanner, "plan", crash_at_a280)
    monkeypatch.setattr(plan_command, "BATCH", 10)
    assert main(["plan", "--in", str(inp), "--out", str(out), "--method", "literal"]) == 130
    assert out.read_text() == "the previous run's output\n"  # the target only ever holds a complete output
    kept = read_rows(tmp_path / "out.jsonl.partial")
    assert [r["id"] for r in kept] == [f"a{i}" for i in range(280)]
    assert "out.jsonl.partial" in capsys.readouterr().err
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".partial") and p.name != "out.jsonl.partial"]
    monkeypatch.setattr(LiteralPlanner, "plan", real)
    assert main(["plan", "--in", str(inp), "--out", str(out), "--method", "literal"]) == 0
    assert len(read_rows(out)) == 300 and not (tmp_path / "out.jsonl.partial").exists()


@pytest.mark.slow
def test_simulate_killed_outright_leaves_its_flushed_lines_beside_the_target(tmp_path: Path) -> None:
    inp, out = tmp_path / "plans.jsonl", tmp_path / "results.jsonl"
    inp.write_text("".join(json.dumps(good_plan(f"p{i}")) + "\n" for i in range(200)))
    proc = subprocess.Popen([sys.executable, "-m", "exeplan.cli", "simulate", "--in", str(inp), "--out", str(out)],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            partial = [p for p in tmp_path.iterdir() if p.name.startswith("results.jsonl.") and
                       p.name.endswith(".partial")]
            if partial and partial[0].read_text().count("\n") >= 3:
                break
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(30)
    assert not out.exists()
    [partial_file] = partial
    rows = read_rows(partial_file)  # whole lines only: each was flushed as written
    assert len(rows) >= 3 and [r["id"] for r in rows] == [f"p{i}" for i in range(len(rows))]


# --- output paths ---------------------------------------------------------------------------------------

@pytest.fixture
def instructions(tmp_path: Path) -> Path:
    inp = tmp_path / "in.jsonl"
    inp.write_text(json.dumps({"id": "a", "text": "Drill a hole at the center."}) + "\n")
    # Devices are reached through links and pipes in tmp_path only: code that wrongly replaced its --out
    # would replace these, never a real /dev/full (as root, the old code's rename did exactly that).
    (tmp_path / "to-full").symlink_to("/dev/full")
    os.mkfifo(tmp_path / "fifo")
    return inp


@pytest.mark.parametrize(("out", "message"), [
    ("{tmp}/to-full", "cannot write --out {tmp}/to-full (the symlink {tmp}/to-full points to /dev/full): "
                      "it is not a regular file"),
    ("{tmp}/fifo", "cannot write --out {tmp}/fifo: it is not a regular file"),
    ("{tmp}", "it is a folder, not a file"),
    ("{tmp}/missing/out.jsonl", "the folder {tmp}/missing does not exist"),
])
def test_plan_refuses_a_bad_out_before_any_work(tmp_path: Path, instructions: Path, out: str, message: str) -> None:
    # No trained model in the workspace: before, plan trained one for minutes and then failed to write.
    ws = tmp_path / "empty-ws"
    r = exeplan("plan", "--in", str(instructions), "--out", out.format(tmp=tmp_path), "--workspace", str(ws),
                timeout=60)
    assert r.returncode == 2 and message.format(tmp=tmp_path) in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and not (ws / "models").exists()
    assert (tmp_path / "to-full").is_symlink() and stat.S_ISFIFO((tmp_path / "fifo").lstat().st_mode)


def test_a_symlink_out_is_written_through_and_stays_a_link(tmp_path: Path, instructions: Path) -> None:
    target, link = tmp_path / "real.jsonl", tmp_path / "link.jsonl"
    target.write_text("old\n")
    link.symlink_to(target)
    dangling = tmp_path / "dangling.jsonl"
    dangling.symlink_to(tmp_path / "new.jsonl")
    for out in (link, dangling):
        r = exeplan("plan", "--in", str(instructions), "--out", str(out), "--method", "literal")
        assert r.returncode == 0, r.stderr
        assert out.is_symlink()
    assert read_rows(target)[0]["id"] == "a" and read_rows(tmp_path / "new.jsonl")[0]["id"] == "a"


def test_a_symlink_into_a_device_is_refused(tmp_path: Path, instructions: Path) -> None:
    link = tmp_path / "to-full"
    r = exeplan("plan", "--in", str(instructions), "--out", str(link), "--method", "literal")
    assert r.returncode == 2 and f"the symlink {link} points to /dev/full" in r.stderr
    assert "not a regular file" in r.stderr and link.is_symlink()


@pytest.mark.parametrize("command", [
    ["simulate", "--in", "{inp}", "--out", "{tmp}/to-full"],
    ["plan", "--in", "{inp}", "--method", "literal", "--out", "{tmp}/p.jsonl", "--simulate", "--sim-out", "{tmp}/fifo"],
    ["evaluate", "--gold", "{inp}", "--plans", "{inp}", "--out", "{tmp}/fifo"],
    ["collection", "review", "--workspace", "{tmp}/ws", "--out", "{tmp}/to-full"],
])
def test_every_command_with_an_out_file_checks_it_first(tmp_path: Path, instructions: Path,
                                                        command: list[str]) -> None:
    args = [a.format(inp=instructions, tmp=tmp_path) for a in command]
    r = exeplan(*args)
    option = "--sim-out" if "--sim-out" in args else "--out"
    assert r.returncode == 2 and f"cannot write {option} {args[-1]}" in r.stderr, r.stderr
    assert "it is not a regular file" in r.stderr
    assert not (tmp_path / "p.jsonl").exists()  # plan --simulate checked --sim-out before planning
    assert (tmp_path / "to-full").is_symlink() and stat.S_ISFIFO((tmp_path / "fifo").lstat().st_mode)
