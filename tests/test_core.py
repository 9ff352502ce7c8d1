"""The core modules: vocabulary, world rules, plan JSON, workspace writes, AMT value formats."""

from __future__ import annotations

import doctest
import json
from pathlib import Path

import pytest

import exeplan
import exeplan.collection.amt_format as amt_format
import exeplan.collection.sentences as sentences
import exeplan.metrics as metrics
import exeplan.paper as paper
import exeplan.plans as plans
import exeplan.vocabulary as vocabulary
import exeplan.workspace as workspace
import exeplan.world as world
from exeplan.plans import MES, Plan, PlanFormatError, Step
from exeplan.vocabulary import (
    CLEAN,
    DRILL,
    FORMULAS,
    INSTALL,
    LEXICON,
    TRANSITIONS,
    formulas_of,
    transition,
    transition_ends,
)
from exeplan.workspace import StageCache, Workspace, atomic_write_text, content_hash
from exeplan.world import World, WorldError, apply, goal_holds, violations


@pytest.mark.parametrize("module", [exeplan, vocabulary, world, plans, workspace, amt_format, sentences, metrics,
                                    paper])
def test_doctests(module: object) -> None:
    result = doctest.testmod(module)  # type: ignore[arg-type]
    assert result.attempted > 0 and result.failed == 0


def test_formulas_are_table_1() -> None:
    assert FORMULAS == ("CleanSpot", "DrillHole", "InstallScrew", "tranCD", "tranDC", "tranCI", "tranIC",
                        "tranDI", "tranID")
    for name in TRANSITIONS:
        assert transition(*transition_ends(name)) == name
    with pytest.raises(ValueError):
        transition(DRILL, DRILL)


def test_formulas_of_counts_repeats_once() -> None:
    assert formulas_of([DRILL, CLEAN, DRILL, INSTALL]) == [CLEAN, DRILL, INSTALL, "tranCD", "tranDC", "tranDI"]
    assert formulas_of([CLEAN, CLEAN]) == [CLEAN]


@pytest.mark.parametrize(("category", "text", "value"), [
    ("subgoal", "bore one hole", DRILL),
    ("spot", "in the centre", "center"),
    ("spot", "at the lower right corner", "bottom-right"),
    ("spot", "top-right", "upper-right"),
    ("tool", "with the drilling machine", "driller"),
    ("tool", "a screw driver", "screwdriver"),
    ("req", "keep the unneeded tools away", "keep tools away"),
])
def test_lexicon_maps_expressions(category: str, text: str, value: str) -> None:
    assert {m.value for m in LEXICON.find(category, text)} == {value}


def test_lexicon_longest_match_and_extension() -> None:
    found = LEXICON.find("tool", "use the air hose and then a brush")
    assert [m.value for m in found] == ["air hose", "brush"]
    assert LEXICON.canonical("tool", "flux capacitor") is None
    extended = LEXICON.extended({"tool": {"brush": ["bristly thing"]}})
    assert extended.canonical("tool", "bristly thing") == "brush"
    assert LEXICON.canonical("tool", "bristly thing") is None  # the core is untouched


def test_world_defaults_and_round_trip() -> None:
    w = World.from_json({"spots": {"upper-right": {"dirty": True}}, "tools": ["brush", "driller"]})
    data = w.to_json()
    assert data["spots"]["upper-right"] == {"dirty": True, "hole": False, "screw": False}
    assert data["spots"]["center"] == {"dirty": False, "hole": False, "screw": False}
    assert data["tools"] == ["brush", "driller"]
    assert World.from_json(data) == w
    assert World.from_json(None).tools == World().tools and len(World().tools) == 8


@pytest.mark.parametrize("bad", [
    {"spots": {"left": {}}},
    {"spots": {"center": {"wet": True}}},
    {"spots": {"center": {"dirty": "yes"}}},
    {"tools": ["hammer"]},
    {"weather": "sunny"},
    [1, 2],
])
def test_world_rejects_bad_input(bad: object) -> None:
    with pytest.raises(WorldError):
        World.from_json(bad)  # type: ignore[arg-type]


def test_world_rules() -> None:
    w = World.from_json({"spots": {"center": {"dirty": True}}, "tools": ["brush", "driller"]})
    assert violations(DRILL, "center", "driller", w) == ["spot center is dirty"]
    assert violations(INSTALL, "center", "screwdriver", w)[0].startswith("missing tool")
    assert violations(CLEAN, "center", "driller", w) == ["driller is not a tool for CleanSpot"]
    w = apply(CLEAN, "center", w)
    assert violations(DRILL, "center", "driller", w) == []
    w = apply(DRILL, "center", w)
    assert w.spots["center"].hole and w.spots["center"].dirty  # chips
    assert goal_holds("drill", "center", w) and not goal_holds("clean", "center", w)
    assert "already has a hole" in violations(DRILL, "center", "driller", w)[-1]
    assert violations(DRILL, "left", "driller", w) == ["the board has no spot 'left'"]


def _plan() -> Plan:
    mes = MES(precon=("hole exists",), loc="center", act=("take screw", "place", "install", "leave"),
              tool="screwdriver", req=("firmly",))
    return Plan(id="a1", method="exeplan", task="install", subgoals=(DRILL, INSTALL),
                formulas=(DRILL, INSTALL, "tranDI"), mentioned_mes=((INSTALL, "req", "firmly"),),
                steps=(Step(DRILL, "inferred", MES(loc="center", tool="driller", act=("place", "drill", "leave"))),
                       Step(INSTALL, "instructed", mes)),
                executability=0.912345678, executable=True, notice=None, world=World())


def test_plan_json_follows_the_contract() -> None:
    data = _plan().to_json()
    assert list(data) == ["id", "method", "task", "subgoals", "formulas", "mentioned_mes", "steps",
                          "executability", "executable", "notice", "world"]
    assert list(data["steps"][1]) == ["subgoal", "origin", "mes"]
    assert list(data["steps"][1]["mes"]) == ["precon", "loc", "act", "tool", "req"]
    assert data["mentioned_mes"] == [["InstallScrew", "req", "firmly"]]
    back = Plan.from_json(json.loads(json.dumps(data)))
    assert back.steps == _plan().steps and back.world == World()


@pytest.mark.parametrize("bad", [{"steps": []}, {"id": "x", "steps": "no"}, {"id": "x", "error": "boom"},
                                 {"id": "x", "steps": [{"subgoal": "Fly"}]}, "text"])
def test_plan_from_json_rejects(bad: object) -> None:
    with pytest.raises(PlanFormatError):
        Plan.from_json(bad)  # type: ignore[arg-type]


def test_atomic_write_keeps_old_file_on_failure(tmp_path: Path) -> None:
    target = tmp_path / "t.txt"
    atomic_write_text(target, "old")
    with pytest.raises(RuntimeError), workspace.atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash mid-write")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.txt"]


def test_workspace_resolution_and_confinement(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("EXEPLAN_WORKSPACE", str(tmp_path / "ws"))
    monkeypatch.delenv("MLFLOW_TRACKING_URI", raising=False)
    ws = Workspace.resolve()
    assert ws.root == (tmp_path / "ws").resolve()
    assert ws.mlflow_uri.startswith("sqlite:///") and ws.mlflow_uri.endswith("mlflow.db")
    assert Workspace.resolve(tmp_path / "other").root == (tmp_path / "other").resolve()
    with pytest.raises(ValueError):
        ws.inside("../../etc/passwd")
    monkeypatch.setenv("MLFLOW_TRACKING_URI", "http://example:5000")
    assert ws.mlflow_uri == "http://example:5000"


def test_stage_cache_and_content_hash(tmp_path: Path) -> None:
    f = tmp_path / "in.txt"
    f.write_text("a")
    h1 = content_hash({"seed": 1}, f)
    assert h1 == content_hash({"seed": 1}, f)
    f.write_text("b")
    assert content_hash({"seed": 1}, f) != h1
    cache = StageCache(Workspace(tmp_path))
    cache.mark("parse", h1, rows=3)
    assert cache.is_fresh("parse", h1) and not cache.is_fresh("parse", "other")
    assert cache.info("parse")["rows"] == 3


def test_amt_time_round_trips_across_dst() -> None:
    for text in ("Thu Jul 02 03:27:28 PDT 2020", "Mon Jan 13 23:59:01 PST 2020"):
        assert amt_format.format_amt_time(amt_format.parse_amt_time(text)) == text
    with pytest.raises(ValueError):
        amt_format.parse_amt_time("2020-07-02T03:27:28")
    with pytest.raises(ValueError):
        amt_format.parse_reward("three cents")
    assert amt_format.parse_approval_rate("100%") == (1.0, None, None)


def test_the_python_api_names_are_importable_from_the_package_and_load_lazily() -> None:
    import subprocess
    import sys

    code = ("import sys, exeplan; assert 'spacy' not in sys.modules and 'sklearn' not in sys.modules; "
            "from exeplan import Plan, Planner, World, Workspace; "
            "print(Planner.__module__, Plan.__module__, World.__module__, Workspace.__module__)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["exeplan.planning.planner", "exeplan.plans", "exeplan.world", "exeplan.workspace"]
    with pytest.raises(AttributeError):
        exeplan.NoSuchThing  # type: ignore[attr-defined]  # noqa: B018


def test_python_dash_m_exeplan_is_the_command() -> None:
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-m", "exeplan", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"exeplan {exeplan.__version__}"


def test_the_package_says_it_is_typed() -> None:
    from pathlib import Path

    assert (Path(exeplan.__file__).parent / "py.typed").is_file()


def test_actions_and_preconditions_are_spelled_once() -> None:
    from exeplan.planning import knowledge
    from exeplan.simulation import validate

    exprs = vocabulary.ACT_PRECON_EXPRESSIONS
    # every canonical action and precondition has expressions, and nothing else does
    assert set(exprs["act"]) == {a for acts in vocabulary.ACTIONS_FOR.values() for a in acts}
    assert set(exprs["precon"]) == {p for ps in vocabulary.PRECONDITIONS_FOR.values() for p in ps}
    assert all(value in names for cat in exprs.values() for value, names in cat.items())  # names itself
    # the planner's lexicon and the simulator's aliases read them (issue 20: not spelled again)
    assert {cat: dict(knowledge.PLANNING_LEXICON.entries[cat]) for cat in ("act", "precon")} == {
        cat: {v: tuple(e) for v, e in d.items()} for cat, d in exprs.items()}
    assert validate.ACTION_ALIASES is vocabulary.ACTION_ALIASES
    assert vocabulary.ACTION_ALIASES["left"] == "leave" and vocabulary.ACTION_ALIASES["wipe"] == "sweep"
