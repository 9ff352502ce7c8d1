"""The dashboards, page by page, with Streamlit's AppTest on a small workspace made by the real stages."""

from __future__ import annotations

import base64
import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import pytest
from streamlit.testing.v1 import AppTest

import exeplan.dashboards as dashboards
from exeplan.annotation.data import read_labels
from exeplan.cli import main as exeplan
from exeplan.collection.volunteers import read_split
from exeplan.commands.dashboard import app_path, streamlit_command
from exeplan.dashboards.app import PAGES
from exeplan.dashboards.common import md_escape, workspace_argument
from exeplan.workspace import ENV_VAR, Workspace

APP = Path(dashboards.__file__).resolve().parent / "app.py"
TIMEOUT = 60  # seconds per script run: the first runs load spaCy and MLflow


@pytest.fixture(scope="module")
def workspace(small_workspace: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the shared small workspace (these tests write labels, reviews, exports and frames), with
    simulated crowd labels for the agreement view."""
    ws = tmp_path_factory.mktemp("dashboards") / "ws"
    shutil.copytree(small_workspace, ws)
    assert exeplan(["annotate", "crowdlabel", "--n-units", "30", "--workers", "8", "--workspace", str(ws)]) == 0
    return ws


def open_page(monkeypatch: pytest.MonkeyPatch, ws: Path, page: str) -> AppTest:
    """The app on ``ws``, switched to ``views/<page>.py`` and run once."""
    monkeypatch.setenv(ENV_VAR, str(ws))
    # mlflow.set_tracking_uri (the fixture's reproduce run) exports MLFLOW_TRACKING_URI; the pages must
    # read the workspace's own store, as in a fresh dashboard process.
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    at = AppTest.from_file(str(APP), default_timeout=TIMEOUT)
    at.run()
    at.switch_page(f"views/{page}.py")
    at.run()
    assert not at.exception, [e.value for e in at.exception]
    return at


def texts(at: AppTest, kind: str) -> list[str]:
    return [str(e.value) for e in getattr(at, kind)]


def frames(at: AppTest, first_column: str) -> list[pd.DataFrame]:
    """The dataframes shown whose first column is ``first_column``, in page order."""
    return [d.value for d in at.dataframe if list(getattr(d.value, "columns", []))[:1] == [first_column]]


def mes_tables(at: AppTest) -> list[pd.DataFrame]:
    return frames(at, "MES")


@pytest.mark.parametrize(("script", "title"), [(s, t) for s, t, _ in PAGES])
def test_every_page_renders(monkeypatch: pytest.MonkeyPatch, workspace: Path, script: str, title: str) -> None:
    at = open_page(monkeypatch, workspace, Path(script).stem)
    assert texts(at, "title") == [title if script != "overview.py" else "exeplan"]


@pytest.mark.parametrize(("script", "title"), [(s, t) for s, t, _ in PAGES])
def test_pages_say_what_is_missing_in_an_empty_workspace(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                         script: str, title: str) -> None:
    at = open_page(monkeypatch, tmp_path, Path(script).stem)
    assert texts(at, "title") == [title if script != "overview.py" else "exeplan"]
    if script == "overview.py":  # the overview lists what is missing and the command that makes it
        status = at.table[0].value
        assert set(status["present"]) == {"no"} and status["made by"].str.startswith(("exeplan", "the ")).all()
    else:
        assert any("Not produced yet" in t for t in texts(at, "info")), texts(at, "info")


def test_collection_shows_flags_pay_and_writes_the_review(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "collection")
    flags = next(f for f in frames(at, "assignment id") if "flag" in f)
    assert len(flags) and flags["answer"].notna().all() and flags["reason"].str.len().gt(0).all()
    workers = frames(at, "worker id")[0]
    assert "hourly pay (USD)" in workers and workers["hourly pay (USD)"].notna().any()
    proposal = next(f for f in frames(at, "assignment id") if "approve" in f)
    # A person overrides the first decision: reject, with a reason (the data editor's edit state).
    at.session_state["review.editor"] = {"edited_rows": {0: {"approve": False, "reject reason": "Rejected: test."}},
                                         "added_rows": [], "deleted_rows": []}
    at.button(key="review.write").click().run()
    assert not at.exception
    review = pd.read_csv(workspace / "reports" / "review.csv", dtype=str, keep_default_na=False)
    assert len(review) == len(proposal) and ((review["Approve"] == "X") ^ (review["Reject"] != "")).all()
    first = review.set_index("AssignmentId").loc[proposal["assignment id"][0]]
    assert (first["Approve"], first["Reject"]) == ("", "Rejected: test.")
    assert any("to approve" in t for t in texts(at, "success"))
    # Rejecting without a reason is refused (AMT needs one), and the file is left as it was.
    at.session_state["review.editor"] = {"edited_rows": {1: {"approve": False, "reject reason": ""}},
                                         "added_rows": [], "deleted_rows": []}
    at.button(key="review.write").click().run()
    assert any(proposal["assignment id"][1] in t for t in texts(at, "error"))
    assert pd.read_csv(workspace / "reports" / "review.csv", dtype=str, keep_default_na=False).equals(review)


def test_label_a_unit_skip_and_undo(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "annotation")
    tree = at.image[0].proto.imgs[0]  # the dependency tree, displaCy's SVG shown as an image
    assert tree.url.startswith("data:image/svg+xml") and "displaCy" in tree.caption
    assert "displacy" in base64.b64decode(tree.url.split(",", 1)[1]).decode()
    first = texts(at, "caption")[0]
    at.button(key="label.DrillHole").click().run()
    assert not at.exception
    labels = read_labels(Workspace(workspace))
    assert list(labels["label"]) == ["DrillHole"]
    assert labels["unit_key"][0] in first
    assert texts(at, "caption")[0] != first  # the next unit
    second = texts(at, "caption")[0]
    at.button(key="label.skip").click().run()
    assert texts(at, "caption")[0] != second
    at.button(key="label.undo").click().run()
    assert not at.exception
    assert read_labels(Workspace(workspace)).empty
    assert texts(at, "caption")[0] == first  # the undone unit comes back


def test_learning_curve_and_training(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "annotation")
    assert not any("self-training report" in t for t in texts(at, "info"))
    assert frames(at, "model"), "the self-training runs"
    alpha = float(texts(at, "metric")[2])  # labelled, to label, then Krippendorff's alpha
    assert -1.0 <= alpha <= 1.0
    at = open_page(monkeypatch, workspace, "training")
    runs = frames(at, "run")[0]
    assert len(runs) and runs["status"].eq("FINISHED").any()
    weights = frames(at, "CleanSpot")
    assert weights and weights[0].shape == (3, 9)


def test_plan_an_instruction_and_change_the_world(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "planner")
    at.text_area(key="instruction").input("Drill a hole at the center. Then clean the dust with a brush.").run()
    assert not at.exception
    md = texts(at, "markdown")
    assert "Execution order: **DrillHole** → **CleanSpot**" in md
    assert [m for m in md if m.startswith("**Step ")] == ["**Step 1: DrillHole** (instructed)",
                                                         "**Step 2: CleanSpot** (instructed)"]
    step1 = mes_tables(at)[0].set_index("MES")
    assert step1.loc["loc", "value"] == "center" and step1.loc["loc", "source"] == "stated"
    assert step1.loc["tool", "value"] == "driller" and step1.loc["tool", "source"] == "filled in"
    assert texts(at, "metric")[1] == "yes"
    # A dirty centre: drilling needs a clean spot first, so interpretation inserts one.
    at.checkbox(key="world.center.dirty").check().run()
    md = texts(at, "markdown")
    assert "**Step 1: CleanSpot** (inferred by interpretation)" in md
    # No driller on the rack: the plan cannot be executed and the notice says why.
    tools = at.multiselect(key="world.tools")
    tools.unselect("driller").run()
    assert not at.exception
    assert texts(at, "metric")[1] == "no"
    assert any("driller" in w for w in texts(at, "warning"))


def test_user_text_is_shown_escaped(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "planner")
    at.text_area(key="instruction").input("Drill a hole **now** ![x](http://example.com/a.png) <b>hi</b>.").run()
    assert not at.exception
    shown = [m for m in texts(at, "markdown") if "now" in m]
    assert shown and all("\\*\\*now\\*\\*" in m and "\\!\\[x\\]" in m and "\\<b\\>" in m for m in shown)


def error_table(at: AppTest) -> pd.DataFrame:
    return next(f for f in frames(at, "method") if "gold task" in f)


def test_evaluation_tables_beside_the_paper(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "evaluation")
    assert not any("tables.json" in t for t in texts(at, "info"))
    table4 = [f for f in frames(at, "") if "precision (paper)" in f and "drill" in set(f[""])]
    assert table4, "Table 4 with the paper's numbers"
    t4 = table4[0].set_index("")
    assert t4.loc["drill", "precision (paper)"] in (0.80, 0.95)
    assert t4["precision 95% CI"].str.match(r"^\[\d\.\d\d, \d\.\d\d\]$").all()
    assert len(texts(at, "metric")) == 2  # executable plans, literal and exePlan
    orders = frames(at, "ordering")
    assert orders and "Table 4: exePlan above LI" in set(orders[0]["ordering"])
    assert set(orders[0]["verdict"]) <= {"holds", "does not hold", "tie (no errors)"}
    assert any("difference" in n for n in orders[0]["numbers"])  # the paired interval of a difference
    detectors = {"SVM TC", "SVM nonTC", "NB TC", "NB nonTC"}
    unchecked = [f for f in frames(at, "detector") if "recall" in f and "recall 95% CI" not in f]
    assert unchecked and set(unchecked[0]["detector"]) == detectors
    heldout = [f for f in frames(at, "detector") if "recall 95% CI" in f]
    assert heldout and set(heldout[0]["detector"]) == detectors
    assert heldout[0]["recall 95% CI"].str.match(r"^\[\d\.\d{3}, \d\.\d{3}\]$").all()
    huric = [f for f in frames(at, "detector") if "through the planner's checks" in f]
    if json.loads((workspace / "reports" / "intervals.json").read_text()).get("huric_detections"):
        assert huric and set(huric[0]["detector"]) == detectors
        assert huric[0]["through the planner's checks"].between(0, 1).all()
    else:  # reproduce found no HuRIC: no table, rather than an empty one
        assert not huric
    assert any("bound of plan identification" in t for t in texts(at, "caption"))
    assert any(t.startswith("On the volunteers lab set (") for t in texts(at, "caption"))
    side = [f for f in frames(at, "number") if "generated" in f]
    assert side and {"volunteers", "volunteers 95% CI", "generated"} <= set(side[0])
    assert "executable and reaching the gold goal, exePlan" in set(side[0]["number"])
    kinds = frames(at, "kind of writer")
    assert kinds and kinds[0]["n"].sum() == len(read_split("lab"))


def test_evaluation_error_browser_filters(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "evaluation")
    assert any("plans_exeplan.jsonl" in t for t in texts(at, "caption"))
    at.toggle(key="err.only").set_value(False).run()
    table = error_table(at)
    assert set(table["method"]) == {"exeplan", "literal"} and len(table) == 2 * 15
    at.multiselect(key="err.task").select("install").run()
    table = error_table(at)
    assert len(table) and set(table["gold task"]) == {"install"}
    at.multiselect(key="err.formula").select("tranDI").run()
    table = error_table(at)
    assert all("tranDI" in (g + ", " + p) for g, p in zip(table["gold formulas"], table["predicted formulas"],
                                                          strict=True))


def test_evaluation_plans_the_lab_set_before_reproduce(monkeypatch: pytest.MonkeyPatch, workspace: Path,
                                                       tmp_path: Path) -> None:
    ws = tmp_path / "ws"
    shutil.copytree(workspace, ws, ignore=shutil.ignore_patterns("plans_*.jsonl", "tables.json"))
    at = open_page(monkeypatch, ws, "evaluation")
    assert any("reports/tables.json" in t for t in texts(at, "info"))
    at.toggle(key="eval.plan_now").set_value(True).run()
    assert not at.exception
    assert len(error_table(at))


def test_export_writes_the_dataset_and_card(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "export")
    at.selectbox(key="export.format").select("jsonl").run()
    at.button(key="export.run").click().run()
    assert not at.exception
    out = workspace / "export" / "jsonl"
    assert (out / "README.md").exists() and (out / "instructions" / "train.jsonl").exists()
    assert any(m.startswith("# exePlan robot instructions") for m in texts(at, "markdown"))
    assert at.get("download_button")
    # the tables of every config folder can be previewed
    assert "instructions/train.jsonl" in [str(o) for o in at.selectbox(key="export.preview").options]


def test_cli_starts_streamlit_headless_on_localhost(tmp_path: Path) -> None:
    cmd = streamlit_command(tmp_path, 8765)
    assert cmd[1:4] == ["-m", "streamlit", "run"] and Path(cmd[4]) == app_path() == APP
    assert cmd[cmd.index("--server.headless") + 1] == "true"
    assert cmd[cmd.index("--server.address") + 1] == "127.0.0.1"
    assert cmd[cmd.index("--server.port") + 1] == "8765"
    assert cmd[-3:] == ["--", "--workspace", str(tmp_path)]
    assert workspace_argument(cmd[cmd.index("--") + 1:]) == str(tmp_path)


def test_md_escape_neutralises_markdown() -> None:
    assert md_escape("**a** [l](u) :red[x] $y$") == r"\*\*a\*\* \[l\]\(u\) \:red\[x\] \$y\$"


def test_validate_the_plan_in_simulation(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    at = open_page(monkeypatch, workspace, "planner")
    at.text_area(key="instruction").input("Clean the center with a brush.").run()
    at.checkbox(key="world.center.dirty").check().run()
    at.button(key="simulate").click().run(timeout=120)
    assert not at.exception, [e.value for e in at.exception]
    assert any(t.startswith("Validated: the plan reached its goal") for t in texts(at, "success")), texts(at, "error")
    frames_dir = workspace / "cache" / "dashboard" / "frames"
    assert len(list(frames_dir.rglob("*.png"))) >= 2
    assert len(at.image) >= 2  # the GIF and the key frames are shown


def test_try_a_lab_instruction_with_its_world(monkeypatch: pytest.MonkeyPatch, workspace: Path) -> None:
    import json

    first = json.loads((workspace / "crowd" / "lab.jsonl").read_text(encoding="utf-8").splitlines()[0])
    at = open_page(monkeypatch, workspace, "planner")
    at.selectbox(key="example").select(first["id"]).run()
    assert not at.exception
    assert at.text_area(key="instruction").value == first["text"]
    for spot, state in (first.get("world") or {}).get("spots", {}).items():
        for attr, value in state.items():
            assert at.checkbox(key=f"world.{spot}.{attr}").value == value
    assert [m for m in texts(at, "markdown") if m.startswith("**Step 1:")]


def test_error_browser_shows_simulation_failures(monkeypatch: pytest.MonkeyPatch, workspace: Path,
                                                 tmp_path: Path) -> None:
    import json

    ws = tmp_path / "ws"
    shutil.copytree(workspace, ws)
    # The error browser is the generated lab set's (the volunteers' lab set is read through its numbers only).
    generated = ws / "reports" / "generated_lab"
    plans = [json.loads(line) for line in (generated / "plans_exeplan.jsonl").read_text().splitlines()]
    executable = next(p for p in plans if p.get("executable"))
    (generated / "sim_exeplan.jsonl").write_text(json.dumps(
        {"id": executable["id"], "success": False, "final_world": None, "failure": "collision: test",
         "events": [], "sim_seconds": 1.0}) + "\n")
    at = open_page(monkeypatch, ws, "evaluation")
    at.toggle(key="err.only").set_value(False).run()
    table = error_table(at).set_index(["method", "id"])
    row = table.loc[("exeplan", executable["id"])]
    assert row["simulation"] == "failed: collision: test" and "failed in simulation" in row["problems"]


def test_half_written_files_give_errors_not_exceptions(monkeypatch: pytest.MonkeyPatch, workspace: Path,
                                                       tmp_path: Path) -> None:
    ws = tmp_path / "ws"
    shutil.copytree(workspace, ws)
    (ws / "models" / "mln_weights.json").write_text('{"tasks": [')
    with (ws / "reports" / "generated_lab" / "plans_exeplan.jsonl").open("a") as fh:
        fh.write("{not json\n")
    (ws / "reports" / "tables.json").write_text("{")
    for script, _, _ in PAGES:
        at = open_page(monkeypatch, ws, Path(script).stem)  # asserts that no exception was raised
        if script in ("training.py", "evaluation.py", "planner.py"):
            assert texts(at, "error"), script


def test_cli_refuses_a_missing_workspace_and_a_bad_port(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert exeplan(["dashboard", "--workspace", str(tmp_path / "nowhere")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert exeplan(["dashboard", "--workspace", str(tmp_path), "--port", "0"]) == 2
    assert "--port" in capsys.readouterr().err


def _children(pid: int) -> set[int]:
    """The PIDs whose parent is ``pid`` (from /proc)."""
    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # the process ended meanwhile
            continue
        if int(fields[1]) == pid:
            found.add(int(stat.parent.name))
    return found


def _answers(port: int) -> bool:
    import socket

    try:
        with socket.create_connection(("127.0.0.1", port), timeout=1):
            return True
    except OSError:
        return False


def _wait_for(condition: Callable[[], bool], seconds: float) -> bool:
    import time

    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.2)
    return condition()


@pytest.mark.slow
def test_sigterm_to_the_dashboard_stops_the_server(tmp_path: Path) -> None:
    """Point 10 of issue 18: ``kill`` on the PID of ``exeplan dashboard`` left its Streamlit child serving."""
    import contextlib
    import os
    import signal
    import socket
    import subprocess
    import sys

    with socket.socket() as s:  # a free port
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        filter(None, [str(Path(dashboards.__file__).resolve().parents[2]), os.environ.get("PYTHONPATH")])))
    (tmp_path / "ws").mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "exeplan.cli", "dashboard", "--workspace", str(tmp_path / "ws"),
                             "--port", str(port)], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        assert _wait_for(lambda: _answers(port), 90), "the dashboard never answered"
        children = _children(proc.pid)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        assert _wait_for(lambda: not _answers(port), 30), "the port still answers after SIGTERM"
        assert _wait_for(lambda: not any(Path(f"/proc/{c}").exists() for c in children), 30), children
    finally:  # on failure, end what this test started (its own session), nothing else
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
