"""Plans for the simulation tests, built from the ``exeplan.plans`` dataclasses (no planner needed)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from exeplan.plans import MES, Plan, Step
from exeplan.vocabulary import ACTIONS_FOR, PRECONDITIONS_FOR, SUBGOALS, TOOLS_FOR, formulas_of
from exeplan.world import World

DEFAULT_TOOL = {s: TOOLS_FOR[s][0] for s in SUBGOALS}


def step(subgoal: str, loc: str, tool: str | None = None, *, origin: str = "instructed",
         act: Sequence[str] | None = None, req: Sequence[str] = ()) -> Step:
    """A complete step with the sub-goal's canonical actions and (by default) its first tool."""
    return Step(subgoal, origin,  # type: ignore[arg-type]
                MES(precon=PRECONDITIONS_FOR[subgoal][:1], loc=loc,
                    act=tuple(ACTIONS_FOR[subgoal] if act is None else act),
                    tool=tool or DEFAULT_TOOL[subgoal], req=tuple(req)))


def plan(task: str, steps: Sequence[Step], world: Mapping[str, Any] | None = None, pid: str = "p") -> Plan:
    subgoals = tuple(s.subgoal for s in steps if s.origin == "instructed")
    return Plan(pid, "exeplan", task, subgoals, tuple(formulas_of(subgoals)), (), tuple(steps), 1.0, True,
                None, World.from_json(dict(world or {})))
