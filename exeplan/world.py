"""The world model (DESIGN section 3): the board's spots, the tools on the rack, and the rules.

The rules here are the single definition of each sub-goal's hard preconditions and effects; the
planner's checks and the simulation's precondition checks both call them.

Examples
--------
>>> w = World.from_json({"spots": {"center": {"dirty": True}}})
>>> violations(DRILL, "center", "driller", w)
['spot center is dirty']
>>> w2 = apply(CLEAN, "center", w)
>>> violations(DRILL, "center", "driller", w2)
[]
>>> goal_holds("drill", "center", apply(DRILL, "center", w2))
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

from exeplan.vocabulary import CLEAN, DRILL, INSTALL, SPOTS, SUBGOALS, TASKS, TOOLS, TOOLS_FOR


class WorldError(ValueError):
    """A world description that cannot be understood (unknown spot, tool or key)."""


@dataclass(frozen=True, slots=True)
class SpotState:
    """What the sensor reports of one working spot."""

    dirty: bool = False
    hole: bool = False
    screw: bool = False

    def to_json(self) -> dict[str, bool]:
        return {"dirty": self.dirty, "hole": self.hole, "screw": self.screw}


def _frozen(d: Mapping[str, SpotState]) -> Mapping[str, SpotState]:
    return MappingProxyType(dict(d))


@dataclass(frozen=True, slots=True)
class World:
    """The board's spots and the tools available on the rack.

    ``spots`` always holds the three spots of the board in canonical order; ``tools`` is a sorted tuple.
    """

    spots: Mapping[str, SpotState] = field(
        default_factory=lambda: _frozen({s: SpotState() for s in SPOTS}))
    tools: tuple[str, ...] = tuple(sorted(TOOLS))

    def __post_init__(self) -> None:
        object.__setattr__(self, "spots", _frozen({s: self.spots.get(s, SpotState()) for s in SPOTS}))
        object.__setattr__(self, "tools", tuple(sorted(set(self.tools))))

    def __hash__(self) -> int:
        return hash((tuple(self.spots.items()), self.tools))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, World) and dict(self.spots) == dict(other.spots)
                and self.tools == other.tools)

    @classmethod
    def from_json(cls, data: Mapping[str, Any] | None) -> World:
        """Read a world as DESIGN section 3 writes it; missing keys take the defaults.

        Raises
        ------
        WorldError
            For an unknown spot, spot attribute or tool, or a value of the wrong type.
        """
        if data is None:
            return cls()
        if not isinstance(data, Mapping):
            raise WorldError(f"world must be an object, got {type(data).__name__}")
        unknown = set(data) - {"spots", "tools"}
        if unknown:
            raise WorldError(f"unknown world key(s): {', '.join(sorted(unknown))}")
        spots: dict[str, SpotState] = {}
        raw_spots = data.get("spots") or {}
        if not isinstance(raw_spots, Mapping):
            raise WorldError("world.spots must be an object")
        for name, raw in raw_spots.items():
            if name not in SPOTS:
                raise WorldError(f"the board has no spot {name!r} (spots: {', '.join(SPOTS)})")
            if not isinstance(raw, Mapping):
                raise WorldError(f"world.spots.{name} must be an object")
            bad = set(raw) - {"dirty", "hole", "screw"}
            if bad:
                raise WorldError(f"unknown attribute(s) of spot {name}: {', '.join(sorted(bad))}")
            for k, v in raw.items():
                if not isinstance(v, bool):
                    raise WorldError(f"world.spots.{name}.{k} must be true or false, got {v!r}")
            spots[name] = SpotState(**raw)
        tools = data.get("tools", list(TOOLS))
        if not isinstance(tools, list | tuple) or not all(isinstance(t, str) for t in tools):
            raise WorldError("world.tools must be a list of tool names")
        bad_tools = [t for t in tools if t not in TOOLS]
        if bad_tools:
            raise WorldError(f"unknown tool(s): {', '.join(bad_tools)} (tools: {', '.join(TOOLS)})")
        return cls(spots=spots, tools=tuple(tools))

    def to_json(self) -> dict[str, Any]:
        """The world with every default filled in, in canonical order."""
        return {"spots": {s: st.to_json() for s, st in self.spots.items()},
                "tools": [t for t in TOOLS if t in self.tools]}

    def with_spot(self, spot: str, **changes: bool) -> World:
        """A copy with one spot's state changed."""
        spots = dict(self.spots)
        spots[spot] = replace(spots[spot], **changes)
        return World(spots=spots, tools=self.tools)

    def has_tool(self, tool: str | None) -> bool:
        return tool is not None and tool in self.tools


def violations(subgoal: str, spot: str, tool: str | None, world: World) -> list[str]:
    """The hard preconditions of ``subgoal`` at ``spot`` with ``tool`` that ``world`` violates.

    An empty list means the step may run. The messages are the failure reasons users see.
    """
    if subgoal not in SUBGOALS:
        raise ValueError(f"unknown sub-goal {subgoal!r}")
    if spot not in world.spots:
        return [f"the board has no spot {spot!r}"]
    problems: list[str] = []
    if tool is None:
        problems.append(f"no tool for {subgoal}")
    elif tool not in TOOLS_FOR[subgoal]:
        problems.append(f"{tool} is not a tool for {subgoal}")
    elif not world.has_tool(tool):
        problems.append(f"missing tool: {tool} is not on the rack")
    state = world.spots[spot]
    if subgoal == DRILL:
        if state.dirty:
            problems.append(f"spot {spot} is dirty")
        if state.hole:
            problems.append(f"spot {spot} already has a hole")
    elif subgoal == INSTALL:
        if not state.hole:
            problems.append(f"spot {spot} has no hole")
        if state.screw:
            problems.append(f"spot {spot} already has a screw")
    return problems


def apply(subgoal: str, spot: str, world: World) -> World:
    """The world after ``subgoal`` ran at ``spot`` (its effects, DESIGN section 3)."""
    if subgoal == CLEAN:
        return world.with_spot(spot, dirty=False)
    if subgoal == DRILL:
        return world.with_spot(spot, hole=True, dirty=True)  # drilling leaves chips
    if subgoal == INSTALL:
        return world.with_spot(spot, screw=True)
    raise ValueError(f"unknown sub-goal {subgoal!r}")


def goal_holds(task: str, spot: str, world: World) -> bool:
    """Whether the goal of ``task`` at ``spot`` holds in ``world``."""
    state = world.spots[spot]
    if task == "drill":
        return state.hole
    if task == "clean":
        return not state.dirty
    if task == "install":
        return state.screw
    raise ValueError(f"unknown task {task!r} (tasks: {', '.join(TASKS)})")
