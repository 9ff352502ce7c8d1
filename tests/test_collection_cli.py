"""End to end through the real CLI: the `exeplan` process for ingest, `main()` in-process for the rest.

Starting the CLI imports every stage's command module, which takes seconds on a loaded machine, so
only the steps whose process-level behaviour matters (exit status, stdout/stderr, no traceback) run as
subprocesses; the others call the same entry point, ``exeplan.cli.main``, in-process.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from exeplan.cli import main

FIXTURES = Path(__file__).parent / "fixtures"
FILES = [str(FIXTURES / n) for n in ("amt_plan_flat.csv", "amt_plan_taskanswers.csv", "amt_mes_flat.csv")]

pytestmark = pytest.mark.slow


def run(*args: str, ws: Path, check: bool = True) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "EXEPLAN_WORKSPACE": str(ws)}
    proc = subprocess.run([sys.executable, "-m", "exeplan.cli", *args], capture_output=True, text=True, env=env,
                          timeout=300)
    if check and proc.returncode != 0:
        raise AssertionError(f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc


def snapshot(ws: Path) -> dict[str, bytes]:
    """Every file of the store but its lock (pointer, versions, manifests), by path."""
    store = ws / "store"
    return {str(p.relative_to(store)): p.read_bytes() for p in store.rglob("*") if p.is_file() and p.name != ".lock"}


def test_cli_end_to_end(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    ws = tmp_path / "ws"
    w = ["--workspace", str(ws)]
    assert main(["collection", "hits", *w]) == 0
    assert "wrote 18 files" in capsys.readouterr().out
    assert (ws / "hits" / "plan" / "questions" / "drill_center.xml").exists()

    # A malformed file among good ones: exit status 2, a clear message, nothing written.
    bad = tmp_path / "bad.csv"
    bad.write_bytes("Déplacez".encode("latin-1"))
    failed = run("collection", "ingest", FILES[0], str(bad), ws=ws, check=False)
    assert failed.returncode == 2, failed.stderr
    assert "bad.csv, line 1: not UTF-8" in failed.stderr and "Traceback" not in failed.stderr
    assert "the store is unchanged" in failed.stderr
    assert snapshot(ws) == {}

    first = run("collection", "ingest", "--quiet", *FILES, ws=ws)
    assert "assignments: 11 new, 0 updated, 0 unchanged" in first.stdout
    assert "9 instructions, 15 sentences, 10 MES answers, 11 workers" in first.stdout
    store = snapshot(ws)
    assert set(store) == {"CURRENT", "versions/v000001/manifest.json"} | {
        f"versions/v000001/{t}.parquet" for t in ("assignments", "instructions", "sentences", "mes_answers",
                                                  "qc_flags", "workers")}
    assert main(["collection", "verify", *w]) == 0
    assert "version v000001: consistent" in capsys.readouterr().out

    assert main(["collection", "ingest", "--quiet", *w, *FILES]) == 0
    assert "0 new, 0 updated, 11 unchanged (store not rewritten)" in capsys.readouterr().out
    assert snapshot(ws) == store

    assert main(["collection", "review", *w]) == 0
    assert "8 to approve, 1 to reject" in capsys.readouterr().out
    decisions = pd.read_csv(ws / "reports" / "review.csv", dtype=str, keep_default_na=False)
    assert len(decisions) == 9 and ((decisions["Approve"] == "X") != (decisions["Reject"] != "")).all()

    assert main(["export", *w, "--format", "jsonl"]) == 0
    stdout = capsys.readouterr().out
    assert "instructions: 9 rows\n" in stdout and "gold_instructions: 660 rows (validation 330, test 330)" in stdout
    card = (ws / "export" / "README.md").read_text()
    assert card.startswith("---\n") and "\nlanguage:\n- en\n" in card.split("\n---\n")[0]
    out = tmp_path / "ds"
    assert main(["export", *w, "--out", str(out)]) == 0
    assert len(pd.read_parquet(out / "sentences" / "train.parquet")) == 15


@pytest.mark.parametrize(("args", "expected"), [
    (["collection"], "HIT"), (["collection", "ingest"], "AssignmentId"), (["collection", "review"], "Approve"),
    (["collection", "hits"], "HTMLQuestion"), (["export"], "salted hashes")])
def test_every_subcommand_explains_itself(args: list[str], expected: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main([*args, "--help"])
    assert e.value.code == 0
    assert expected in capsys.readouterr().out


def test_review_of_an_empty_store_is_a_user_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["collection", "review", "--workspace", str(tmp_path / "empty")]) == 2
    assert "run `exeplan collection ingest" in capsys.readouterr().err
