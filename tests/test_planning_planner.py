"""The planner end to end on the paper's worked examples (with a keyword stand-in for the detector)."""

from __future__ import annotations

import json

from exeplan.planning.literal import LiteralPlanner
from exeplan.plans import Plan
from exeplan.world import World

KEYS_5_1 = ["id", "method", "task", "subgoals", "formulas", "mentioned_mes", "steps", "executability",
            "executable", "notice", "world",
            "provenance"]  # beyond DESIGN 5.1: what made the plan (issue 19: the English model and its version)



def test_fig10_drill_install_clean(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("please drill a hole at the middle, install a screw. Keep the surface clean", id="fig10")
    assert p.subgoals == ("DrillHole", "InstallScrew", "CleanSpot")
    assert p.task == "install"
    assert [s.subgoal for s in p.steps] == ["DrillHole", "InstallScrew", "CleanSpot"]
    assert all(s.origin == "instructed" and s.mes.is_complete() and s.mes.loc == "center" for s in p.steps)
    assert p.steps[0].mes.act == ("place", "drill", "leave") and p.steps[0].mes.tool == "driller"
    assert p.steps[1].mes.tool == "screwdriver" and p.steps[2].mes.precon
    assert p.executable and p.executability >= 0.5 and p.notice is None
    assert ("DrillHole", "loc", "center") in p.mentioned_mes
    assert p.steps[0].stated == ("loc",)


def test_json_line_has_exactly_the_5_1_keys_and_provenance(planner) -> None:  # type: ignore[no-untyped-def]
    line = planner.plan("Drill a hole at the upper right corner.", id="a17").to_json()
    assert list(line) == KEYS_5_1
    assert list(line["steps"][0]) == ["subgoal", "origin", "mes"]
    assert list(line["steps"][0]["mes"]) == ["precon", "loc", "act", "tool", "req"]
    assert Plan.from_json(json.loads(json.dumps(line))).to_json() == line


def test_install_without_hole_gets_an_inferred_drill(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Install a screw at the bottom right.", id="x")
    assert [(s.subgoal, s.origin) for s in p.steps] == [("DrillHole", "inferred"), ("InstallScrew", "instructed")]
    assert p.executable and p.subgoals == ("InstallScrew",)
    # With a hole already there nothing is inferred.
    w = World.from_json({"spots": {"bottom-right": {"hole": True}}})
    assert [s.origin for s in planner.plan("Install a screw at the bottom right.", w).steps] == ["instructed"]


def test_drill_at_dirty_spot_gets_an_inferred_clean(planner) -> None:  # type: ignore[no-untyped-def]
    w = World.from_json({"spots": {"center": {"dirty": True}}})
    p = planner.plan("Drill a hole at the center with the driller.", w)
    assert [(s.subgoal, s.origin) for s in p.steps] == [("CleanSpot", "inferred"), ("DrillHole", "instructed")]
    assert p.executable


def test_reversed_order_cue_and_coreference(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Before you drill, wipe the upper right spot. After you drill a hole, fix a screw there.")
    assert p.subgoals == ("CleanSpot", "DrillHole", "InstallScrew")
    assert {s.mes.loc for s in p.steps} == {"upper-right"} and p.task == "install"


def test_negation_is_dropped(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Drill a hole at the center. Do not clean afterwards.")
    assert p.subgoals == ("DrillHole",) and p.task == "drill" and p.executable


def test_location_from_the_world(planner) -> None:  # type: ignore[no-untyped-def]
    w = World.from_json({"spots": {"bottom-right": {"dirty": True}}})
    p = planner.plan("Please clean the dirty spot with a cloth.", w)
    assert p.steps[0].mes.loc == "bottom-right" and p.steps[0].mes.tool == "cloth" and p.executable
    assert ("CleanSpot", "tool", "cloth") in p.mentioned_mes


def test_unknown_spot_gives_a_notice(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Drill a hole at the upper left corner.", id="u")
    assert not p.executable and p.steps[0].mes.loc is None
    assert "upper left" in (p.notice or "") and "unknown spot" in (p.notice or "")


def test_missing_tool_gives_a_notice(planner) -> None:  # type: ignore[no-untyped-def]
    w = World.from_json({"tools": ["brush", "screwdriver"]})
    p = planner.plan("Drill a hole at the center.", w)
    assert not p.executable and "missing tool: driller" in (p.notice or "")
    # A cleaning tool that is missing is replaced by one the rack has when the text names none.
    p2 = planner.plan("Clean the center.", World.from_json({"tools": ["rag"]}))
    assert p2.steps[0].mes.tool == "rag" and p2.executable


def test_nothing_to_do(planner) -> None:  # type: ignore[no-untyped-def]
    p = planner.plan("Hello robot, how are you?")
    assert p.task is None and p.steps == () and not p.executable and p.notice


def test_literal_baseline_states_only_what_is_said() -> None:
    lp = LiteralPlanner()
    p = lp.plan("Drill a hole at the center, then install a screw.", id="l")
    assert p.subgoals == ("DrillHole",) and p.task == "drill" and not p.executable
    q = lp.plan("Place the driller at the center, drill and leave.", id="m")
    assert q.executable and q.steps[0].mes.act == ("place", "drill", "leave")
    # An install stated action by action: "take" is the sequence's "take screw".
    world = {"spots": {"center": {"dirty": False, "hole": True, "screw": False}}}
    s = lp.plan("Take a screw, put it at the center, install it with the screwdriver, and then retract it.", world)
    assert s.steps[0].mes.act == ("take screw", "place", "install", "leave") and s.executable
    r = lp.plan("Wipe the spot. Then drill a hole.")
    assert r.task == "drill" and r.method == "literal" and all(s.origin == "instructed" for s in r.steps)
