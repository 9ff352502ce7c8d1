"""A CLI that explains itself (issue 19 item 5): every subcommand and option has help text that shows its
default, and ``plan``, ``simulate`` and ``evaluate`` read ``-`` as stdin and write ``-`` as stdout."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from exeplan.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]


def _walk(parser: argparse.ArgumentParser, path: tuple[str, ...] = ("exeplan",)
          ) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _walk(sub, (*path, name))


def _commands() -> list[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    return list(_walk(build_parser()))


def test_the_tree_is_walked() -> None:
    names = {" ".join(p) for p, _ in _commands()}
    assert {"exeplan plan", "exeplan annotate selftrain", "exeplan collection ingest", "exeplan reproduce"} <= names


def test_every_subcommand_has_help() -> None:
    missing = []
    for path, parser in _commands():
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                helps = {a.dest: a.help for a in action._choices_actions}
                missing += [f"{' '.join(path)} {name}" for name in action.choices if not helps.get(name)]
    assert missing == []


def test_every_option_has_help_and_shows_its_default() -> None:
    no_help, no_default = [], []
    for path, parser in _commands():
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction | argparse._HelpAction | argparse._VersionAction):
                continue
            name = f"{' '.join(path)} {'/'.join(action.option_strings) or action.dest}"
            text = action.help or ""
            if not text.strip():
                no_help.append(name)
            # A flag (default False) and a required option have no default to show; any other option says
            # what it is when not given (its value, or what None means).
            elif not action.required and action.default is not False and "default" not in text:
                no_default.append(name)
    assert no_help == [] and no_default == []


def test_help_renders_the_defaults() -> None:
    parser = dict(_commands())[("exeplan", "annotate", "selftrain")]
    text = " ".join(parser.format_help().split())  # lines are wrapped
    assert "(default: 4000)" in text and "(default: fast)" in text


# --- '-' for stdin and stdout --------------------------------------------------------------------------

GOLD = {"id": "g1", "text": "Drill a hole at the center.",
        "gold": {"task": "drill", "subgoals": ["DrillHole"], "mes": [["DrillHole", "loc", "center"]],
                 "goal": {"spots": {"center": {"hole": True}}}}}


def _exeplan(*args: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "exeplan", *args], input=stdin, capture_output=True, text=True,
                          env=env, timeout=600, check=False)


def test_plan_evaluate_and_simulate_pipe_through_stdin_and_stdout(tmp_path: Path) -> None:
    instructions = json.dumps({"id": "g1", "text": GOLD["text"]}) + "\n" + "not json\n"
    planned = _exeplan("plan", "--method", "literal", "--in", "-", "--out", "-", stdin=instructions)
    assert planned.returncode == 0, planned.stderr
    rows = [json.loads(line) for line in planned.stdout.splitlines()]  # stdout holds only the plan lines
    assert [r["id"] for r in rows] == ["g1", None] and "error" in rows[1]  # a line that is not JSON has no id
    assert "2 lines -> stdout" in planned.stderr

    gold = tmp_path / "gold.jsonl"
    gold.write_text(json.dumps(GOLD) + "\n", encoding="utf-8")
    scored = _exeplan("evaluate", "--gold", str(gold), "--plans", "-", "--out", "-", stdin=planned.stdout)
    assert scored.returncode == 0, scored.stderr
    result = json.loads(scored.stdout)
    assert result["n"] == 1 and result["plan_identification"]["drill"]["recall"] == 1.0
    assert "Plan identification" in scored.stderr

    plan_line = json.dumps(rows[0]) + "\n"
    simulated = _exeplan("simulate", "--in", "-", "--out", "-", "--quiet", "--jobs", "1", stdin=plan_line)
    assert simulated.returncode == 0, simulated.stderr
    (result_line,) = simulated.stdout.splitlines()
    assert json.loads(result_line)["id"] == "g1" and "/1 plans validated" in simulated.stderr  # the summary: stderr


@pytest.mark.parametrize(("argv", "message"), [
    (["plan", "--method", "literal", "--in", "-", "--out", "-", "--simulate"], "give --sim-out"),
    (["evaluate", "--gold", "-", "--plans", "-"], "cannot both be the standard input"),
])
def test_ambiguous_uses_of_the_standard_streams_are_refused(argv: list[str], message: str) -> None:
    done = _exeplan(*argv)
    assert done.returncode == 2 and message in done.stderr


def test_one_default_seed_everywhere() -> None:
    seeds = {" ".join(path): action.default for path, parser in _commands() for action in parser._actions
             if "--seed" in action.option_strings}
    assert seeds and set(seeds.values()) == {7}, seeds
