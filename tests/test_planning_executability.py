"""Executability: hard constraints through exeplan.world (eq. 3) and the weighted score (eqs. 4-7)."""

from __future__ import annotations

import pytest

from exeplan.planning.executability import assess, score
from exeplan.planning.mln import FormulaWeights
from exeplan.plans import MES, Step
from exeplan.vocabulary import ACTIONS_FOR, FORMULAS, TASKS
from exeplan.world import World


def step(sg: str, loc: str | None = "center", tool: str | None = None, origin: str = "instructed") -> Step:
    tools = {"CleanSpot": "brush", "DrillHole": "driller", "InstallScrew": "screwdriver"}
    return Step(sg, origin, MES(loc=loc, tool=tool or tools[sg], act=ACTIONS_FOR[sg]))  # type: ignore[arg-type]


def paper_weights() -> FormulaWeights:
    """Eq. 6: Drill, TransitionFeasible, Clean weigh 0.3 each in the clean task's block."""
    row = {f: 0.0 for f in FORMULAS} | {"DrillHole": 0.3, "tranDC": 0.3, "CleanSpot": 0.3}
    table = tuple(tuple(row[f] for f in FORMULAS) for _ in TASKS)
    return FormulaWeights(table=table)


def test_eq5_6_drill_then_clean() -> None:
    w = paper_weights()
    plan = [step("DrillHole"), step("CleanSpot")]
    a = assess("clean", plan, World(), w)
    assert a.satisfied == ("CleanSpot", "DrillHole", "tranDC")
    # The paper's 0.3 + 0.3 + 0.3 = 0.9 is the numerator; normalised by the grounded weights it is 1.
    assert a.score == pytest.approx(0.9 / 0.9) and a.executable
    # The clean step cannot run (its tool is not on the rack): Clean and the transition are unsatisfied.
    no_brush = World.from_json({"tools": ["driller", "screwdriver"]})
    b = assess("clean", plan, no_brush, w)
    assert b.satisfied == ("DrillHole",)
    assert b.score == pytest.approx(0.3 / 0.9) and not b.executable
    assert "missing tool: brush is not on the rack" in (b.notice or "")


def test_world_evolves_through_the_plan() -> None:
    # Drilling leaves chips: a second drill elsewhere is fine, but an install needs the hole first.
    a = assess("install", [step("InstallScrew")], World())
    assert not a.executable and "spot center has no hole" in (a.notice or "")
    b = assess("install", [step("DrillHole"), step("InstallScrew")], World())
    assert b.executable and b.final_world.spots["center"].screw
    c = assess("drill", [step("DrillHole"), step("DrillHole")], World())
    assert not c.executable and "already has a hole" in (c.notice or "")


def test_incomplete_mes_and_goal() -> None:
    a = assess("drill", [step("DrillHole", loc=None)], World())
    assert not a.executable and "unknown spot" in (a.notice or "")
    b = assess("install", [step("DrillHole")], World())
    assert not b.executable and "no InstallScrew step" in (b.notice or "")


def test_negative_weights_lower_the_score() -> None:
    assert score("drill", ["DrillHole", "InstallScrew"], ["DrillHole", "InstallScrew"],
                 FormulaWeights(table=((0.0, 1.0, -1.0, 0, 0, 0, 0, 0, 0),) * 3)) == pytest.approx(0.5)
    assert score(None, [], [], None) == 0.0
