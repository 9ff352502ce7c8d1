"""The corpus store as one commit: a crash at every step of a write, the flat layout, verify and repair.

The store's writer calls a hook after each step (``CorpusStore.hook``). A subprocess ingests with a hook
that ends the process with ``os._exit`` at step k (no clean-up handlers run, as with ``kill -9``), for
every k; afterwards the store must be consistent and hold either the old version or the new one, and
the next ingest must complete and leave no temporaries behind.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pandas as pd
import pytest
from amt_batches import plan_row, write_batch

from exeplan.cli import main
from exeplan.collection.store import SCHEMAS, CorpusStore
from exeplan.collection.versions import POINTER, VERSIONS

FIXTURES = Path(__file__).parent / "fixtures"
FLAT, TASK_ANSWERS, MES = (FIXTURES / n for n in ("amt_plan_flat.csv", "amt_plan_taskanswers.csv",
                                                   "amt_mes_flat.csv"))
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A store with two committed versions (7, then 9 assignments) and the debris of earlier crashes."""
    ws = tmp_path_factory.mktemp("base") / "ws"
    store = CorpusStore(ws)
    store.ingest([FLAT])
    store.ingest([TASK_ANSWERS])
    (store.folder / f".{POINTER}.x1.tmp").write_text("v000099\n")             # a pointer never renamed
    half = store.folder / VERSIONS / ".v000007.x2.tmp"                          # a version never finished
    half.mkdir()
    (half / "assignments.parquet").write_bytes(b"PAR1 half")
    (store.folder / VERSIONS / "v000005").mkdir()                               # renamed, never committed
    return ws


def fresh(base: Path, where: Path) -> CorpusStore:
    shutil.copytree(base, where)
    return CorpusStore(where)


def steps_of_an_ingest(base: Path, tmp_path: Path) -> list[str]:
    seen: list[str] = []
    store = fresh(base, tmp_path / "record")
    store.hook = seen.append
    store.ingest([MES])
    return seen


def crash_at(ws: Path, k: int) -> subprocess.CompletedProcess[str]:
    """Ingest MES in a subprocess that dies (``os._exit``, no clean-up) right after step ``k``."""
    script = textwrap.dedent(f"""
        import os, sys
        from exeplan.collection.store import CorpusStore
        calls = []
        def hook(step):
            calls.append(step)
            if len(calls) == {k + 1}:
                os._exit(9)
        CorpusStore({str(ws)!r}, hook=hook).ingest([{str(MES)!r}])
        sys.exit(0)
    """)
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


def leftovers(store: CorpusStore) -> list[str]:
    """Temporaries and versions that are neither current nor previous."""
    current = store.snapshot()
    keep = {current.name, current.previous}
    junk = [p.name for p in store.folder.rglob("*.tmp")]
    junk += [p.name for p in (store.folder / VERSIONS).iterdir() if p.name not in keep]
    return junk


def test_the_writer_has_the_steps_the_test_covers(base: Path, tmp_path: Path) -> None:
    steps = steps_of_an_ingest(base, tmp_path)
    assert steps[:9] == ["mkdir", *(f"write:{t}" for t in SCHEMAS), "manifest", "rename"][:9]
    assert steps.index("pointer") + 1 == steps.index("commit")
    # The debris is cleaned after the commit, and so is the oldest version (v000001).
    assert {s for s in steps if s.startswith("clean:")} == {
        f"clean:.{POINTER}.x1.tmp", "clean:.v000007.x2.tmp", "clean:v000005", "clean:v000001"}


def test_a_kill_at_every_step_leaves_a_consistent_store(base: Path, tmp_path: Path) -> None:
    steps = steps_of_an_ingest(base, tmp_path)
    committed_from = steps.index("commit")  # the pointer is renamed within this step
    for k, step in enumerate(steps):
        store = fresh(base, tmp_path / f"k{k}")
        proc = crash_at(store.folder.parent, k)
        assert proc.returncode == 9, (step, proc.stderr)
        report = store.verify()
        assert report.ok, (step, report.summary())
        n = len(store.table("assignments"))
        assert n == (11 if k >= committed_from else 9), step
        instructions = store.table("instructions")
        assert set(instructions["instruction_id"]) <= set(store.table("assignments")["assignment_id"])
        # The next ingest completes, and leaves no temporaries and no stale versions.
        again = store.ingest([MES])
        assert len(store.table("assignments")) == 11 and (again.new == (0 if k >= committed_from else 2)), step
        assert store.verify().ok
        assert leftovers(store) == [], step


def test_an_error_at_every_step_leaves_the_old_version(base: Path, tmp_path: Path) -> None:
    steps = steps_of_an_ingest(base, tmp_path)
    for k, step in enumerate(steps[:steps.index("commit")]):
        store = fresh(base, tmp_path / f"e{k}")
        before = store.snapshot().name

        def fail(s: str, at: str = step) -> None:
            if s == at:
                raise OSError(f"disk full at {s}")

        store.hook = fail
        with pytest.raises(OSError, match="disk full"):
            store.ingest([MES])
        store.hook = None
        assert store.snapshot().name == before and store.verify().ok, step
        assert not [p for p in (store.folder / VERSIONS).glob(".v*.tmp") if "x2" not in p.name], step


def test_readers_see_one_version(base: Path, tmp_path: Path) -> None:
    store = fresh(base, tmp_path / "r")
    pinned = store.snapshot()
    store.ingest([MES])
    # A reader that resolved the pointer before the commit reads the old version, whole.
    assert len(store.table("assignments", pinned)) == 9 and len(store.table("assignments")) == 11
    assert store.table("mes_answers", pinned).empty and len(store.table("mes_answers")) == 10


# --- the flat layout of earlier releases -------------------------------------------------------------

def flat_store(tmp_path: Path, orphan: bool) -> CorpusStore:
    """A store as earlier releases wrote it, optionally after a crash between renames (an instruction
    without its assignment, as the issue found it)."""
    store = CorpusStore(tmp_path / "flat")
    store.ingest([FLAT])
    version = store.snapshot()
    for name in SCHEMAS:
        shutil.copy(store.path(name, version), store.folder / f"{name}.parquet")
    shutil.rmtree(store.folder / VERSIONS)
    (store.folder / POINTER).unlink()
    (store.folder / ".assignments.parquet.abc.tmp").write_bytes(b"a full copy, WorkerIds included")
    if orphan:
        newer = CorpusStore(tmp_path / "newer")
        newer.ingest([FLAT, TASK_ANSWERS])
        shutil.copy(newer.path("instructions"), store.folder / "instructions.parquet")
    return store


def test_a_flat_store_opens_and_migrates(tmp_path: Path) -> None:
    store = flat_store(tmp_path, orphan=False)
    assert store.snapshot().name is None and len(store.table("assignments")) == 7
    before = store.table("instructions")
    report = store.ingest([FLAT])  # nothing new, but the first ingest migrates the layout
    assert report.migrated and report.written and "migrated" in report.summary()
    assert store.snapshot().name == "v000001" and store.verify().ok
    pd.testing.assert_frame_equal(store.table("instructions"), before)
    assert sorted(p.name for p in store.folder.iterdir()) == [".lock", POINTER, VERSIONS]


def test_verify_finds_the_orphan_and_repair_mends_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    store = flat_store(tmp_path, orphan=True)
    w = ["--workspace", str(store.folder.parent)]
    assert main(["collection", "verify", *w]) == 1
    out = capsys.readouterr().out
    assert "instructions: 2 instruction_id without their plan-level assignment" in out
    assert main(["collection", "verify", "--repair", *w]) == 0
    out = capsys.readouterr().out
    assert "repaired: rebuilt the derived tables from the 7 assignments of the flat layout" in out
    assert main(["collection", "verify", *w]) == 0
    clean = CorpusStore(tmp_path / "clean")
    clean.ingest([FLAT])
    pd.testing.assert_frame_equal(store.table("instructions"), clean.table("instructions"))
    assert not list(store.folder.glob("*.tmp")) and not (store.folder / "instructions.parquet").exists()


def test_a_damaged_table_is_found_and_rebuilt(base: Path, tmp_path: Path) -> None:
    store = fresh(base, tmp_path / "d")
    path = store.path("sentences")
    path.write_bytes(path.read_bytes()[:-20] + b"\0" * 20)  # bit rot / a stray write
    report = store.verify()
    assert not report.ok and any("checksum" in p and "sentences" in p for p in report.problems)
    repaired = store.repair()
    assert repaired.ok and repaired.repaired and "rebuilt" in repaired.repaired
    assert store.verify().ok and len(store.table("assignments")) == 9


def test_damaged_assignments_roll_back_to_the_last_good_version(base: Path, tmp_path: Path) -> None:
    store = fresh(base, tmp_path / "b")
    store.path("assignments").write_bytes(b"not parquet")
    report = store.repair()
    assert report.ok and report.repaired and "rolled back to version v000001" in report.repaired
    assert store.snapshot().name == "v000001" and len(store.table("assignments")) == 7
    assert store.ingest([TASK_ANSWERS]).new == 2 and store.verify().ok  # ingest the lost batch again


def test_a_dangling_pointer_is_a_clear_error_and_repairable(base: Path, tmp_path: Path) -> None:
    store = fresh(base, tmp_path / "p")
    (store.folder / POINTER).write_text("v000042\n")
    proc = subprocess.run([sys.executable, "-m", "exeplan.cli", "collection", "ingest", "--quiet",
                           "--workspace", str(store.folder.parent), str(MES)], capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=300)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "v000042/manifest.json: missing" in proc.stderr and "verify --repair" in proc.stderr
    report = store.repair()
    assert report.ok and "rolled back to version v000002" in str(report.repaired)


def test_the_manifest_records_rows_sizes_and_checksums(base: Path, tmp_path: Path) -> None:
    store = fresh(base, tmp_path / "m")
    manifest = json.loads((store.snapshot().folder / "manifest.json").read_text())
    assert manifest["previous"] == "v000001" and manifest["max_answer_chars"] == 20_000
    assert manifest["tables"]["assignments"]["rows"] == 9
    assert len(manifest["tables"]["workers"]["sha256"]) == 64
    # A row count that disagrees with the manifest is found (a table swapped for another version's).
    shutil.copy(store.path("workers", store.versions().open("v000001")), store.path("workers"))
    problems = store.verify().problems
    assert any("rows, the manifest says" in p for p in problems)


def test_a_crash_between_renames_in_the_old_writer_cannot_recur(tmp_path: Path) -> None:
    # The case: a later no-op ingest said "store not rewritten" and kept the orphan. Now the
    # no-op ingest of a versioned store cannot find one, and the flat store's first ingest mends it.
    store = flat_store(tmp_path, orphan=True)
    rows = [plan_row(90, "W90", "Drill a hole at the center.")]
    store.ingest([write_batch(tmp_path / "b.csv", rows)])
    assert store.verify().ok
