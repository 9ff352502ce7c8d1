"""Each sub-goal's effect in the simulated workcell, and the precise failures of plans that cannot work."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from sim_plans import plan, step

from exeplan.plans import Plan
from exeplan.simulation import CellConfig, SimResult, validate_json, validate_plan
from exeplan.simulation.validate import goal_spot

DIRTY_CENTER = {"spots": {"center": {"dirty": True}}}


def test_cleaning_sweeps_the_dust_out_of_the_spot() -> None:
    r = validate_plan(plan("clean", [step("CleanSpot", "center", "broom")], DIRTY_CENTER))
    assert r.success, r.failure
    assert r.final_world["spots"]["center"]["dirty"] is False
    sweep = next(e for e in r.events if e["action"] == "sweep")
    assert sweep["grains_left"] == 0
    assert r.final_world["tools"] == json.loads(json.dumps(plan("x", []).world.to_json()))["tools"]


def test_drilling_makes_a_hole_and_chips() -> None:
    r = validate_plan(plan("drill", [step("DrillHole", "bottom-right")]))
    assert r.success, r.failure
    assert r.final_world["spots"]["bottom-right"] == {"dirty": True, "hole": True, "screw": False}
    drill = next(e for e in r.events if e["action"] == "drill")
    assert drill["contact_seconds"] >= 0.25 and drill["chips"] > 0


def test_screw_seats_in_an_existing_hole() -> None:
    r = validate_plan(plan("install", [step("InstallScrew", "center")], {"spots": {"center": {"hole": True}}}))
    assert r.success, r.failure
    assert r.final_world["spots"]["center"] == {"dirty": False, "hole": True, "screw": True}


def test_three_step_plan_drill_clean_install_within_budget() -> None:
    p = plan("install", [step("DrillHole", "upper-right"), step("CleanSpot", "upper-right"),
                         step("InstallScrew", "upper-right")])
    t0 = time.process_time()
    r = validate_plan(p)
    cpu = time.process_time() - t0
    assert r.success, r.failure
    assert r.final_world["spots"]["upper-right"] == {"dirty": False, "hole": True, "screw": True}
    assert r.sim_seconds > 5
    assert cpu < 2.0  # the brief's budget: a three-step plan in <= 2 s on one core (CPU time: shared box)


def test_install_without_hole_fails_on_its_precondition() -> None:
    r = validate_plan(plan("install", [step("InstallScrew", "bottom-right")]))
    assert not r.success
    assert r.failure_kind == "precondition violated"
    assert r.failure.startswith("precondition violated:") and "has no hole" in r.failure
    assert r.final_world["spots"]["bottom-right"]["screw"] is False


def test_without_the_check_the_screw_falls_over() -> None:
    r = validate_plan(plan("install", [step("InstallScrew", "bottom-right")]), check_preconditions=False)
    assert r.failure_kind == "effect not achieved"
    assert "fell over" in r.failure and "no hole" in r.failure
    install = next(e for e in r.events if e["action"] == "install")
    assert install["seated"] is False and install["tilt_deg"] > 30
    assert r.final_world["spots"]["bottom-right"]["screw"] is False


def test_drilling_a_dirty_spot_violates_a_precondition() -> None:
    r = validate_plan(plan("drill", [step("DrillHole", "center")], DIRTY_CENTER))
    assert r.failure_kind == "precondition violated" and "is dirty" in r.failure


def test_unreachable_spot_when_the_board_is_moved_away() -> None:
    p = plan("drill", [step("DrillHole", "center")])
    r = validate_plan(p, board_offset=(0.6, 0.0, 0.0))
    assert r.failure_kind == "unreachable", r.failure
    assert "out of the arm's reach" in r.failure and "mm" in r.failure
    assert r.final_world["spots"]["center"]["hole"] is False


def test_missing_tool() -> None:
    r = validate_plan(plan("drill", [step("DrillHole", "center")], {"tools": ["brush", "screwdriver"]}))
    assert r.failure_kind == "missing tool"
    assert r.failure == "missing tool: step 1 (DrillHole at center with the driller): driller is not on the rack"


def test_goal_is_checked_in_the_final_world() -> None:
    # A drill task whose only step cleans: every step runs, but no hole appears.
    r = validate_plan(plan("drill", [step("CleanSpot", "center")], DIRTY_CENTER))
    assert r.failure_kind == "goal not reached"


def test_goal_spot_is_the_last_instructed_step_of_the_tasks_subgoal() -> None:
    p = plan("clean", [step("CleanSpot", "center", origin="inferred"), step("DrillHole", "center"),
                       step("CleanSpot", "bottom-right")])
    assert goal_spot(p) == "bottom-right"
    assert goal_spot(plan("clean", [step("CleanSpot", "center", origin="inferred")])) == "center"
    assert goal_spot(plan("install", [step("DrillHole", "center")])) is None


def test_bad_plans_become_failures() -> None:
    p = plan("clean", [step("CleanSpot", "center")], DIRTY_CENTER)
    data = p.to_json()
    data["steps"][0]["mes"]["tool"] = None
    r = validate_json(data)
    assert r.failure_kind == "bad plan" and "incomplete MES" in r.failure
    data["steps"][0]["mes"]["tool"] = "brush"
    data["steps"][0]["mes"]["act"] = ["place", "dance"]
    assert "unknown action" in validate_json(data).failure
    assert validate_json({"id": "x", "steps": [{"subgoal": "Fly"}]}).failure_kind == "bad plan"
    assert validate_json("[1, 2]").failure_kind == "bad plan"
    r = validate_json(json.dumps({"id": "e", "error": "no text"}))
    assert r.id == "e" and not r.success and r.final_world is None


def test_result_json_has_the_contract_keys() -> None:
    r = validate_plan(plan("clean", [step("CleanSpot", "center")]))  # a clean spot: nothing to sweep
    assert r.success
    line = r.to_json()
    assert list(line) == ["id", "success", "final_world", "failure", "events", "sim_seconds"]
    assert json.loads(json.dumps(line)) == line
    assert isinstance(r, SimResult) and isinstance(p_id := line["id"], str) and p_id == "p"


@pytest.mark.parametrize("req", [("slowly",), ("firmly", "precisely")])
def test_requirements_change_how_not_whether(req: tuple[str, ...]) -> None:
    base = validate_plan(plan("drill", [step("DrillHole", "center")]))
    r = validate_plan(plan("drill", [step("DrillHole", "center", req=req)]))
    assert r.success and base.success
    if "slowly" in req:
        assert r.sim_seconds > base.sim_seconds * 1.3


def test_plan_from_planner_json_round_trip() -> None:
    p = plan("clean", [step("CleanSpot", "upper-right", "air hose")], {"spots": {"upper-right": {"dirty": True}}})
    r = validate_json(json.dumps(p.to_json()))
    assert r.success, r.failure
    assert Plan.from_json(p.to_json()) == p


@pytest.mark.parametrize(("lift", "what"), [(0.30, "the held driller hit the board"), (0.36, "the arm (")])
def test_board_raised_into_the_arms_path_is_a_collision(lift: float, what: str) -> None:
    r = validate_plan(plan("drill", [step("DrillHole", "center")]), config=CellConfig(board_offset=(0, 0, lift)))
    assert r.failure_kind == "collision", r.failure
    assert what in r.failure and "board" in r.failure


def test_runs_are_deterministic() -> None:
    p = plan("clean", [step("DrillHole", "center"), step("CleanSpot", "center", "rag")])
    a, b = validate_plan(p), validate_plan(p)
    assert a == b


def test_an_action_sequence_without_place_or_leave_still_works() -> None:
    r = validate_plan(plan("clean", [step("CleanSpot", "center", "air hose", act=("sweep",))], DIRTY_CENTER))
    assert r.success, r.failure
    place = next(e for e in r.events if e["action"] == "place")
    assert place.get("implied") is True


def test_a_screw_off_the_hole_does_not_seat(monkeypatch: pytest.MonkeyPatch) -> None:
    from exeplan.simulation import validate as v

    real = v._Execution._surface
    monkeypatch.setattr(v._Execution, "_surface", lambda self, spot: real(self, spot) + np.array([0.008, 0, 0]))
    r = validate_plan(plan("install", [step("InstallScrew", "center")], {"spots": {"center": {"hole": True}}}))
    assert r.failure_kind == "effect not achieved"
    assert "mm off the hole" in r.failure
    install = next(e for e in r.events if e["action"] == "install")
    assert install["seated"] is False and install["misalignment_mm"] > 4
    assert r.final_world["spots"]["center"] == {"dirty": False, "hole": True, "screw": False}


def test_a_plan_with_nothing_to_do_succeeds_only_when_it_is_executable() -> None:
    board = {"spots": {"center": {"dirty": False}}}
    done = Plan.from_json({"id": "n", "method": "exeplan", "task": "clean", "steps": [], "executable": True,
                           "executability": 1.0, "notice": "nothing to do: the board already is as asked (CleanSpot)",
                           "world": board})
    result = validate_plan(done)
    assert result.success and result.failure is None
    assert any(e["action"] == "nothing to do" for e in result.events)
    empty = Plan.from_json({"id": "e", "method": "exeplan", "task": None, "steps": [], "executable": False,
                            "executability": 0.0, "world": board})
    assert not validate_plan(empty).success
