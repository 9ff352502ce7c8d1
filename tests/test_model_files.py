"""Model files are validated on load (issue 18, point 7): a damaged file names itself and what is wrong.

Every loader of a trained model (the sub-goal detector, the MLN weights, the knowledge base, and
``Planner.load`` over the three) raises :class:`~exeplan.modelfiles.ModelError` with the file's path for a
truncated file, another format or version, a table of the wrong shape and NaN or infinite weights; the
CLI turns it into one line and exit code 2, and ``exeplan plan`` never trains in place of a missing model.
"""

from __future__ import annotations

import doctest
import json
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from planning_helpers import ready_workspace

import exeplan.modelfiles as modelfiles
from exeplan.annotation.detector import SubgoalDetector
from exeplan.modelfiles import ModelError
from exeplan.planning.knowledge import FORMAT as KB_FORMAT
from exeplan.planning.knowledge import KnowledgeBase, knowledge_path
from exeplan.planning.mln import load_weights
from exeplan.planning.planner import ModelsMissing, Planner, detector_path, weights_path
from exeplan.workspace import Workspace

Edit = Callable[[dict[str, Any]], None]


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A workspace with the three model files (a tiny detector); tests copy it before damaging it."""
    return ready_workspace(tmp_path_factory.mktemp("models") / "ws").root


@pytest.fixture
def ws(trained: Path, tmp_path: Path) -> Workspace:
    shutil.copytree(trained, tmp_path / "ws")
    return Workspace(tmp_path / "ws")


def _edit(path: Path, change: Edit) -> None:
    data = json.loads(path.read_text(encoding="utf-8"))
    change(data)
    path.write_text(json.dumps(data), encoding="utf-8")  # json writes NaN and Infinity as such


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def test_the_module_examples() -> None:
    result = doctest.testmod(modelfiles)
    assert result.attempted > 0 and result.failed == 0


def _drop_intercept(d: dict[str, Any]) -> None:
    d["intercept"].pop()


def _nan_weight(d: dict[str, Any]) -> None:
    d["coef"][0]["value"][0] = float("nan")


def _index_out_of_range(d: dict[str, Any]) -> None:
    d["coef"][1]["index"][0] = d["n_features"] + 5


def _newer_format(d: dict[str, Any]) -> None:
    d["format"] = "exeplan.subgoal-detector/2"


def _no_classes(d: dict[str, Any]) -> None:
    del d["classes"]


@pytest.mark.parametrize(("change", "what"), [
    (_drop_intercept, "wrong shape"), (_nan_weight, "non-finite"), (_index_out_of_range, "wrong shape"),
    (_newer_format, "format"), (_no_classes, "missing")])
def test_a_damaged_detector_names_its_file(ws: Workspace, change: Edit, what: str) -> None:
    path = detector_path(ws)
    _edit(path, change)
    with pytest.raises(ModelError, match=what) as err:
        SubgoalDetector.load(path)
    assert str(err.value).startswith(f"{path}: ")


@pytest.mark.parametrize("loader", [SubgoalDetector.load, load_weights, KnowledgeBase.load])
def test_a_truncated_model_file_names_itself(ws: Workspace, loader: Callable[[Path], Any]) -> None:
    path = {SubgoalDetector.load: detector_path, load_weights: weights_path,
            KnowledgeBase.load: knowledge_path}[loader](ws)  # type: ignore[index]
    _truncate(path)
    with pytest.raises(ModelError, match="not valid JSON") as err:
        loader(path)
    assert str(err.value).startswith(f"{path}: ")


def _nan_mln_weight(d: dict[str, Any]) -> None:
    d["weights"]["drill"]["DrillHole"] = float("nan")


def _inf_mln_weight(d: dict[str, Any]) -> None:
    d["weights"]["clean"]["tranDC"] = float("inf")


def _a_task_less(d: dict[str, Any]) -> None:
    d["tasks"] = ["drill", "clean"]


def _a_formula_less(d: dict[str, Any]) -> None:
    del d["weights"]["install"]["InstallScrew"]


@pytest.mark.parametrize(("change", "what"), [
    (_nan_mln_weight, "non-finite"), (_inf_mln_weight, "non-finite"), (_a_task_less, "tasks"),
    (_a_formula_less, "missing")])
def test_damaged_mln_weights_name_their_file(ws: Workspace, change: Edit, what: str) -> None:
    path = weights_path(ws)
    _edit(path, change)
    with pytest.raises(ModelError, match=what) as err:
        load_weights(path)
    assert str(err.value).startswith(f"{path}: ")
    with pytest.raises(ModelError, match=r"mln_weights\.json"):  # the planner's loader checks the same
        Planner.load(ws)


def _knowledge(count: Any) -> dict[str, Any]:
    return {"format": KB_FORMAT, "n_answers": {"DrillHole": {"tool": 3}},
            "values": {"DrillHole": {"tool": {"driller": {"count": count, "expressions": {"drill": 3}}}}}}


@pytest.mark.parametrize(("data", "what"), [
    (_knowledge(-1), "count"), ({**_knowledge(3), "format": "exeplan.knowledge/9"}, "format"),
    ({**_knowledge(3), "n_answers": {"DrillHole": {"tool": 2.5}}}, "whole number"), ([1, 2], "not an object")])
def test_a_damaged_knowledge_base_names_its_file(ws: Workspace, data: Any, what: str) -> None:
    path = knowledge_path(ws)
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(ModelError, match=what) as err:
        KnowledgeBase.load(path)
    assert str(err.value).startswith(f"{path}: ")


def test_a_good_knowledge_base_still_loads(ws: Workspace) -> None:
    path = knowledge_path(ws)
    path.write_text(json.dumps(_knowledge(3)), encoding="utf-8")
    assert KnowledgeBase.load(path).n_answers == {"DrillHole": {"tool": 3}}


def test_a_missing_model_says_which_command_makes_it(ws: Workspace) -> None:
    knowledge_path(ws).unlink()
    with pytest.raises(ModelsMissing, match=r"knowledge\.json missing.*exeplan train"):
        Planner.load(ws)


def _plan(ws: Workspace, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    inp = tmp_path / "in.jsonl"
    inp.write_text(json.dumps({"id": "a", "text": "Drill a hole."}) + "\n", encoding="utf-8")
    return subprocess.run([sys.executable, "-m", "exeplan.cli", "plan", "--in", str(inp),
                           "--out", str(tmp_path / "out.jsonl"), "--workspace", str(ws.root)],
                          capture_output=True, text=True, timeout=300)


def test_plan_with_a_truncated_detector_is_one_line_and_exit_2(ws: Workspace, tmp_path: Path) -> None:
    _truncate(detector_path(ws))
    r = _plan(ws, tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip() == r.stderr.strip().splitlines()[0]  # one line, no traceback
    assert r.stderr.startswith(f"exeplan: error: {detector_path(ws)}: not valid JSON")
    assert not (tmp_path / "out.jsonl").exists()


def test_plan_never_trains_in_place_of_a_missing_model(ws: Workspace, tmp_path: Path) -> None:
    """Before: a missing knowledge.json made `plan` train the default models and overwrite the others."""
    knowledge_path(ws).unlink()
    before = {p.name: p.read_bytes() for p in ws.models.iterdir()}
    r = _plan(ws, tmp_path)
    assert r.returncode == 2 and "exeplan train" in r.stderr and "knowledge.json" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
    assert {p.name: p.read_bytes() for p in ws.models.iterdir()} == before
    assert not (ws.root / "store").exists() and not (tmp_path / "out.jsonl").exists()
