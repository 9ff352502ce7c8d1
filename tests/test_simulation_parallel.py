"""``exeplan simulate --jobs N`` (issue 16, item 2) and its progress bar (item 3), through the real CLI."""

from __future__ import annotations

import fcntl
import json
import os
import pty
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import pytest
from sim_plans import plan, step

from exeplan.parallel import bar_enabled, ordered_map

ROOT = Path(__file__).resolve().parents[1]
#: What a tqdm bar draws (its frame, its fill, its rate); none of it is in a per-plan or summary line.
BAR_MARKS: tuple[str, ...] = ("\r", "%|", "plan/s", "s/plan", "\u2588")


def _env() -> dict[str, str]:
    # The worktree's package first (the installed one may be another checkout), in the workers too.
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def _simulate(*args: str, **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "exeplan.cli", "simulate", *args], text=True, timeout=300,
                          cwd=ROOT, env=_env(), **kw)  # type: ignore[call-overload]


def _plans_file(tmp_path: Path) -> Path:
    """Five lines: three short plans that run, one that fails at once, one that is not a plan."""
    lines = [
        plan("clean", [step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}, "c1"),
        plan("drill", [step("DrillHole", "bottom-right")], None, "d1"),
        plan("drill", [step("DrillHole", "center")], {"tools": ["brush"]}, "nodrill"),
        plan("install", [step("InstallScrew", "center")], {"spots": {"center": {"hole": True}}}, "i1"),
    ]
    texts = [json.dumps(p.to_json()) for p in lines]
    texts.insert(2, "{not a plan")
    path = tmp_path / "plans.jsonl"
    path.write_text("\n".join(texts) + "\n", encoding="utf-8")
    return path


@pytest.mark.slow
def test_simulate_writes_the_same_bytes_with_one_and_two_jobs(tmp_path: Path) -> None:
    plans = _plans_file(tmp_path)
    outs = {}
    for jobs in (1, 2):
        outs[jobs] = tmp_path / f"results-{jobs}.jsonl"
        proc = _simulate("--in", str(plans), "--out", str(outs[jobs]), "--jobs", str(jobs), capture_output=True)
        assert proc.returncode == 0, proc.stderr
        assert "3/5 plans validated in simulation" in proc.stderr
    one, two = outs[1].read_bytes(), outs[2].read_bytes()
    assert one == two
    rows = [json.loads(x) for x in one.decode().splitlines()]
    assert [r["id"] for r in rows] == ["c1", "d1", None, "nodrill", "i1"]  # input order, whatever finished first
    assert [r["success"] for r in rows] == [True, True, False, False, True]
    assert rows[1]["events"] and rows[1]["sim_seconds"] > 0  # a plan that really ran, in a worker


@pytest.mark.slow
def test_simulate_without_a_terminal_prints_lines_and_no_bar(tmp_path: Path) -> None:
    plans = _plans_file(tmp_path)
    proc = _simulate("--in", str(plans), "--out", str(tmp_path / "r.jsonl"), "--jobs", "2", capture_output=True)
    assert proc.returncode == 0, proc.stderr
    assert not [m for m in BAR_MARKS if m in proc.stderr], proc.stderr
    lines = proc.stderr.splitlines()
    assert lines[-1] == "3/5 plans validated in simulation"
    assert lines[:2] == ["c1: ok", "d1: ok"]  # one line per plan, in input order, as before
    assert any(x.startswith("nodrill: missing tool:") for x in lines)


def _run_on_a_terminal(*args: str) -> str:
    """Run ``exeplan simulate`` with stderr on a pseudo-terminal; what it drew there."""
    master, slave = pty.openpty()
    # A new pseudo-terminal is 0 columns wide, where tqdm draws nothing: give it a real terminal's size.
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    chunks: list[bytes] = []

    def drain() -> None:
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # the child closed the terminal
                return
            if not data:
                return
            chunks.append(data)

    reader = threading.Thread(target=drain, daemon=True)
    reader.start()
    try:
        proc = _simulate(*args, stderr=slave, stdout=subprocess.DEVNULL)
    finally:
        os.close(slave)
    reader.join(timeout=10)
    os.close(master)
    assert proc.returncode == 0
    return b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.slow
def test_simulate_on_a_terminal_draws_a_bar_unless_quiet(tmp_path: Path) -> None:
    plans = _plans_file(tmp_path)
    shown = _run_on_a_terminal("--in", str(plans), "--out", str(tmp_path / "a.jsonl"), "--jobs", "1")
    assert "simulate:" in shown and "/5" in shown, shown  # the bar: its name and the count out of the total
    assert "3/5 plans validated in simulation" in shown
    quiet = _run_on_a_terminal("--in", str(plans), "--out", str(tmp_path / "b.jsonl"), "--jobs", "1", "--quiet")
    assert "simulate:" not in quiet and "/5 [" not in quiet, quiet
    assert quiet.strip().splitlines() == ["3/5 plans validated in simulation"]


def test_ordered_map_keeps_input_order_across_processes() -> None:
    # Items that finish out of order (the first is the slowest) still come back in input order, and
    # both this process and the spawned worker computed some of them.
    # (2.4 s of work in all: the worker is up well before the end, whatever the machine's load.)
    out = list(ordered_map(_slow_square, [3, 0, 1, 2] * 4, jobs=2))
    assert [r for r, _ in out] == [9, 0, 1, 4] * 4
    assert os.getpid() in {pid for _, pid in out} and len({pid for _, pid in out}) == 2


def _slow_square(x: int) -> tuple[int, int]:
    import time

    time.sleep(0.1 * x)
    return x * x, os.getpid()


def test_bar_enabled_needs_a_terminal_and_no_quiet() -> None:
    class Tty:
        def isatty(self) -> bool:
            return True

    class Pipe:
        def isatty(self) -> bool:
            return False

    assert bar_enabled(False, Tty())  # type: ignore[arg-type]
    assert not bar_enabled(True, Tty())  # type: ignore[arg-type]
    assert not bar_enabled(False, Pipe())  # type: ignore[arg-type]


def test_parallel_doctests() -> None:
    import doctest

    import exeplan.parallel

    result = doctest.testmod(exeplan.parallel)
    assert result.attempted > 0 and result.failed == 0


def test_simulate_refuses_zero_jobs(capsys: pytest.CaptureFixture[str]) -> None:
    from exeplan.cli import build_parser

    with pytest.raises(SystemExit):
        build_parser().parse_args(["simulate", "--in", "a", "--out", "b", "--jobs", "0"])
    assert "argument --jobs: invalid positive_int value: '0'" in capsys.readouterr().err


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (read from /proc)."""
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # gone meanwhile
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
def test_workers_end_when_simulate_is_killed_outright(tmp_path: Path) -> None:
    # SIGKILL leaves the pool no chance to shut down: the workers must notice and go, not wait for ever.
    one = plan("clean", [step("CleanSpot", "center", "brush")], {"spots": {"center": {"dirty": True}}}, "c")
    inp = tmp_path / "plans.jsonl"
    inp.write_text("".join(json.dumps({**one.to_json(), "id": f"p{i}"}) + "\n" for i in range(200)))
    proc = subprocess.Popen([sys.executable, "-m", "exeplan.cli", "simulate", "--in", str(inp), "--out",
                             str(tmp_path / "r.jsonl"), "--jobs", "2"], cwd=ROOT, env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not workers:
            workers = [k for k in _children(proc.pid)
                       if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()]
            time.sleep(0.1)
        assert workers, "no worker process was started"
        time.sleep(1.0)  # let the worker start its work
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(30)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.2)
    left = [w for w in workers if _alive(w)]
    for w in left:  # do not leave them behind even when the test fails
        os.kill(w, signal.SIGKILL)
    assert not left


@pytest.mark.slow
def test_bench_simulate_reports_the_two_job_ratio_machine_readably() -> None:
    from benchmarks.bench_simulate import parallel_ratio, plans

    figures = parallel_ratio(plans()[:3])
    assert figures["plans"] == 3 and figures["identical"] is True
    ratio = figures["jobs_2_wall_seconds"] / figures["jobs_1_wall_seconds"]  # of the rounded times: about
    assert figures["jobs2_over_jobs1_wall"] == pytest.approx(ratio, rel=0.01)
    assert 0 < figures["cpu_share_jobs_1"] <= 1.05 and 0 < figures["cpu_share_jobs_2"] <= 1.05
    json.dumps(figures)  # plain JSON for the suite's results file


def test_a_one_item_input_starts_no_worker(monkeypatch: pytest.MonkeyPatch) -> None:
    # One plan on all cores must not pay a worker's start-up (about a second) for nothing.
    import exeplan.parallel

    def no_pool(*_a: object, **_k: object) -> None:
        raise AssertionError("a pool was started")

    monkeypatch.setattr(exeplan.parallel, "ProcessPoolExecutor", no_pool)
    assert list(ordered_map(abs, [-4], jobs=2)) == [4]
    assert list(ordered_map(abs, [], jobs=2)) == []
