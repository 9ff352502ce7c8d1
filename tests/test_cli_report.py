"""``--quiet`` and ``--json`` (issue 19 item 5): on every long command, with one meaning everywhere."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from exeplan.cli import build_parser, main
from exeplan.commands import JSON_HELP, QUIET_HELP, Reporter, plain

#: The commands without ``--json``, and why: a server and an interactive session.
WITHOUT_JSON = {"exeplan dashboard", "exeplan annotate label"}
#: The commands with ``--json`` but no ``--quiet``: they print nothing but their summary.
WITHOUT_QUIET = {"exeplan plan", "exeplan evaluate", "exeplan train", "exeplan collection review",
                 "exeplan collection verify"}


def _leaves(parser: argparse.ArgumentParser, path: tuple[str, ...] = ("exeplan",)
            ) -> list[tuple[str, argparse.ArgumentParser]]:
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        return [(" ".join(path), parser)]
    return [leaf for a in subs for name, sub in a.choices.items() for leaf in _leaves(sub, (*path, name))]


def _option(parser: argparse.ArgumentParser, flag: str) -> argparse.Action | None:
    return next((a for a in parser._actions if flag in a.option_strings), None)


def test_every_long_command_has_json_and_quiet_with_the_same_meaning() -> None:
    leaves = dict(_leaves(build_parser()))
    assert len(leaves) >= 18 and set(leaves) >= WITHOUT_JSON | WITHOUT_QUIET
    wrong = []
    for name, parser in leaves.items():
        js, quiet = _option(parser, "--json"), _option(parser, "--quiet")
        if (js is None) != (name in WITHOUT_JSON) or (js is not None and js.help != JSON_HELP):
            wrong.append(f"{name} --json")
        has_quiet = name not in WITHOUT_JSON | WITHOUT_QUIET
        if (quiet is None) == has_quiet or (quiet is not None and (quiet.help != QUIET_HELP or
                                                                   quiet.option_strings != ["--quiet", "-q"])):
            wrong.append(f"{name} --quiet")
    assert wrong == []


def test_summary_values_are_plain_json() -> None:
    got = plain({"nan": float("nan"), "f": np.float64(0.25), "i": np.int64(3), "p": Path("/x"), "t": (1, 2),
                 "a": np.array([0.5, np.inf]), 7: {"s": {"b", "a"}}})
    assert got == {"nan": None, "f": 0.25, "i": 3, "p": "/x", "t": [1, 2], "a": [0.5, None], "7": {"s": ["a", "b"]}}
    assert json.dumps(got, allow_nan=False)


def test_the_reporter_keeps_stdout_for_the_json_object(capsys) -> None:
    r = Reporter(argparse.Namespace(json=True, quiet=False))
    r.say("a readable line")
    r.detail("a file written")
    r.log("stage 1 done")
    r.summary({"n": 1})
    out, err = capsys.readouterr()
    assert out == '{"n": 1}\n' and err == "stage 1 done\n"
    r = Reporter(argparse.Namespace(json=False, quiet=True), data_to_stdout=True)
    r.say("summary")
    r.detail("dropped")
    r.summary({"n": 1})
    out, err = capsys.readouterr()
    assert out == "" and err == "summary\n"


@pytest.fixture(scope="module")
def crowd_ws(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ws = tmp_path_factory.mktemp("report") / "ws"
    assert main(["collection", "simulate", "--workspace", str(ws), "--workers", "10", "--volunteers", "2",
                 "--quiet"]) == 0
    return ws


def _one_object(text: str) -> dict:
    (line,) = text.splitlines()  # exactly one line: the object
    return json.loads(line)


def test_collection_commands_print_one_object_with_json(crowd_ws: Path, tmp_path: Path, capsys) -> None:
    capsys.readouterr()
    ws = tmp_path / "ws"
    shutil.copytree(crowd_ws, ws)
    assert main(["collection", "simulate", "--workspace", str(ws), "--workers", "10", "--volunteers", "2",
                 "--json"]) == 0
    sim = _one_object(capsys.readouterr().out)
    assert sim["command"] == "collection simulate" and sim["workers"] == 10 and "lab.jsonl" in sim["files"]
    files = sorted(str(p) for p in (ws / "crowd").glob("*_batch_*.csv"))
    assert main(["collection", "ingest", "--workspace", str(ws), *files, "--json", "--quiet"]) == 0
    out, err = capsys.readouterr()
    ingest = _one_object(out)
    assert ingest["n_instructions"] == sim["instructions"] and ingest["errors"] == [] and err == ""
    assert main(["collection", "verify", "--workspace", str(ws), "--json"]) == 0
    assert _one_object(capsys.readouterr().out) == {"command": "collection verify", "ok": True,
                                                    "version": "v000001", "problems": [], "repaired": None,
                                                    "remaining": []}
    assert main(["collection", "hits", "--workspace", str(ws), "--quiet"]) == 0
    (line,) = capsys.readouterr().out.splitlines()  # --quiet: the count, not every file
    assert line.startswith("wrote ") and line.endswith(str(ws / "hits"))


def test_plan_with_json_and_out_dash_keeps_stdout_for_the_plans(crowd_ws: Path, tmp_path: Path, capsys) -> None:
    lines = [json.loads(x) for x in (crowd_ws / "crowd" / "lab.jsonl").read_text().splitlines()]
    inp = tmp_path / "in.jsonl"
    inp.write_text("".join(json.dumps({"id": r["id"], "text": r["text"]}) + "\n" for r in lines) + "not json\n")
    capsys.readouterr()
    assert main(["plan", "--method", "literal", "--in", str(inp), "--out", "-", "--json"]) == 0
    out, err = capsys.readouterr()
    plans = [json.loads(x) for x in out.splitlines()]
    assert [p["id"] for p in plans] == [r["id"] for r in lines] + [None]
    assert _one_object(err) == {"command": "plan", "method": "literal", "out": "-", "lines": len(lines) + 1,
                                "plans": len(lines), "executable": sum(bool(p.get("executable")) for p in plans),
                                "errors": 1}
    assert main(["plan", "--method", "literal", "--in", str(inp), "--out", str(tmp_path / "p.jsonl"), "--json"]) == 0
    out, err = capsys.readouterr()
    assert _one_object(out)["out"] == str(tmp_path / "p.jsonl") and err == ""


def test_evaluate_json_is_the_headline_and_out_the_whole_result(crowd_ws: Path, tmp_path: Path, capsys) -> None:
    gold = crowd_ws / "crowd" / "lab.jsonl"
    plans = tmp_path / "plans.jsonl"
    assert main(["plan", "--method", "literal", "--in", str(gold), "--out", str(plans)]) == 0
    capsys.readouterr()
    out = tmp_path / "r.json"
    assert main(["evaluate", "--gold", str(gold), "--plans", str(plans), "--json", "--out", str(out)]) == 0
    summary = _one_object(capsys.readouterr().out)
    whole = json.loads(out.read_text())
    assert summary["n"] == whole["n"] == 6 and summary["plan_identification"] == whole["plan_identification"]["Average"]
    assert summary["executable_proportion"] == whole["executable_proportion"]
