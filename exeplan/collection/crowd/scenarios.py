"""What an instruction is about: the HIT's task and spot, the plan the worker has in mind, the world.

Plan variants follow the paper's section 4 ("clean a spot, drill a hole, install a screw, drill a
hole -> clean the dust, install a screw -> clean the dust, drill a hole -> install a screw, ...") with
task-dependent frequencies: a drill HIT is often answered "drill", "clean -> drill" or "drill ->
clean"; an install HIT "drill -> install", "drill -> clean -> install" or "install -> clean"; a clean
HIT mostly "clean". The world is drawn so that the plan is feasible under :mod:`exeplan.world`
("clean, then drill" at a dirty spot; an install without a drill step at a spot that has a hole).

Examples
--------
>>> import numpy as np
>>> from exeplan.world import World
>>> rng = np.random.default_rng(0)
>>> plan = ("CleanSpot", "DrillHole")
>>> world = sample_world(rng, plan, "center", tools={})
>>> world.spots["center"].dirty
True
>>> feasible(plan, "center", {}, world)
True
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Final

import numpy as np

from exeplan.collection.crowd.text import chance, pick
from exeplan.vocabulary import CLEAN, DRILL, INSTALL, TOOLS, TOOLS_FOR
from exeplan.world import SpotState, World, apply, violations

C, D, I = CLEAN, DRILL, INSTALL  # noqa: E741  (the paper's letters)

#: Plan variants per HIT task, with relative frequencies (execution order).
PLAN_VARIANTS: Final[dict[str, tuple[tuple[tuple[str, ...], float], ...]]] = {
    "drill": (((D,), 0.36), ((C, D), 0.20), ((D, C), 0.28), ((C, D, C), 0.11), ((D, I), 0.05)),
    "clean": (((C,), 0.90), ((D, C), 0.04), ((I, C), 0.03), ((C, C), 0.03)),
    "install": (((D, I), 0.30), ((D, C, I), 0.18), ((I,), 0.12), ((I, C), 0.10), ((D, I, C), 0.14),
                ((C, I), 0.06), ((C, D, I), 0.06), ((C, D, C, I), 0.04)),
}


def sample_plan(rng: np.random.Generator, task: str,
                variants: Mapping[str, Sequence[tuple[tuple[str, ...], float]]] = PLAN_VARIANTS,
                ) -> tuple[str, ...]:
    """A plan (sub-goals in execution order) for a HIT of ``task``."""
    options = variants[task]
    w = np.array([p for _, p in options])
    return options[int(rng.choice(len(options), p=w / w.sum()))][0]


def tool_for_step(subgoal: str, stated: str | None, world: World) -> str | None:
    """The tool a step runs with: the stated one, else the first the world has for the sub-goal."""
    if stated is not None:
        return stated
    return next((t for t in TOOLS_FOR[subgoal] if world.has_tool(t)), None)


def feasible(plan: Sequence[str], spot: str, tools: Mapping[int, str], world: World) -> bool:
    """Whether every step of ``plan`` at ``spot`` may run in turn (``tools``: step -> stated tool)."""
    w = world
    for i, sg in enumerate(plan):
        if violations(sg, spot, tool_for_step(sg, tools.get(i), w), w):
            return False
        w = apply(sg, spot, w)
    return True


def final_world(plan: Sequence[str], spot: str, world: World) -> World:
    """The world after the plan ran."""
    for sg in plan:
        world = apply(sg, spot, world)
    return world


def goal_of(plan: Sequence[str], spot: str) -> dict[str, dict[str, dict[str, bool]]]:
    """The spot states a correct plan's final world must have (the lab set's ``gold.goal``).

    Each instructed sub-goal's effect counts unless a later step undoes it (cleaning before drilling
    is a precondition, not a final state: drilling leaves chips).

    >>> goal_of(["DrillHole", "InstallScrew", "CleanSpot"], "center")
    {'spots': {'center': {'hole': True, 'screw': True, 'dirty': False}}}
    >>> goal_of(["CleanSpot", "DrillHole"], "center")
    {'spots': {'center': {'hole': True}}}
    """
    attrs: dict[str, bool] = {}
    for i, sg in enumerate(plan):
        later = plan[i + 1:]
        if sg == DRILL:
            attrs["hole"] = True
        elif sg == INSTALL:
            attrs["screw"] = True
        elif sg == CLEAN and DRILL not in later:
            attrs["dirty"] = False
    order = {"hole": 0, "screw": 1, "dirty": 2}
    return {"spots": {spot: dict(sorted(attrs.items(), key=lambda kv: order[kv[0]]))}}


def _first_state(rng: np.random.Generator, plan: Sequence[str]) -> SpotState:
    first = plan[0]
    has_drill, has_install = DRILL in plan, INSTALL in plan
    if first == DRILL:
        return SpotState(dirty=False, hole=False, screw=False)
    if first == INSTALL:
        return SpotState(dirty=chance(rng, 0.3), hole=True, screw=False)
    # A worker who starts by cleaning has a dirty spot in mind (almost always).
    dirty = chance(rng, 0.92)
    if has_drill:
        return SpotState(dirty=dirty, hole=False, screw=False)
    if has_install:
        return SpotState(dirty=dirty, hole=True, screw=False)
    hole = chance(rng, 0.3)
    return SpotState(dirty=dirty, hole=hole, screw=hole and chance(rng, 0.4))


def _needs_nothing(rng: np.random.Generator, first: str) -> SpotState:
    """A spot where the sub-goal ``first`` has nothing to do (clean already; holed; no empty hole)."""
    if first == CLEAN:
        hole = chance(rng, 0.3)
        return SpotState(dirty=False, hole=hole, screw=hole and chance(rng, 0.5))
    if first == DRILL:
        return SpotState(dirty=chance(rng, 0.3), hole=True, screw=chance(rng, 0.5))
    hole = chance(rng, 0.5)
    return SpotState(dirty=chance(rng, 0.3), hole=hole, screw=hole)


def sample_world(rng: np.random.Generator, plan: Sequence[str], spot: str, tools: Mapping[int, str],
                 p_all_tools: float = 0.85, *, sensor_singles_out: bool = False) -> World:
    """A world in which ``plan`` at ``spot`` is feasible, with the stated ``tools`` on the rack.

    The other spots are in random states; usually every tool is on the rack, sometimes a few cleaning
    tools (never a stated one, never the last one) are missing.

    With ``sensor_singles_out`` (for an instruction that names no spot), the world is one in which the
    sensor singles the target out, as the paper's Kinect did: only ``spot`` needs the plan's first
    sub-goal (the only dirty spot for a clean, the only one without a hole for a drill, the only empty
    hole for an install). Without that, a spot-less instruction has no right answer.
    """
    for _ in range(100):
        spots: dict[str, SpotState] = {}
        for s in ("center", "upper-right", "bottom-right"):
            if s == spot:
                spots[s] = _first_state(rng, plan)
                if sensor_singles_out and plan[0] == CLEAN:
                    spots[s] = replace(spots[s], dirty=True)
            elif sensor_singles_out:
                spots[s] = _needs_nothing(rng, plan[0])
            else:
                hole = chance(rng, 0.3)
                spots[s] = SpotState(dirty=chance(rng, 0.3), hole=hole, screw=hole and chance(rng, 0.5))
        rack = list(TOOLS)
        if not chance(rng, p_all_tools):
            keep = set(tools.values())
            cleaners = [t for t in TOOLS_FOR[CLEAN] if t not in keep]
            for _ in range(int(rng.integers(1, 4))):
                if len([t for t in rack if t in TOOLS_FOR[CLEAN]]) <= 1 or not cleaners:
                    break
                gone = pick(rng, cleaners)
                cleaners.remove(gone)
                rack.remove(gone)
        world = World(spots=spots, tools=tuple(rack))
        if feasible(plan, spot, tools, world):
            return world
    raise RuntimeError(f"no feasible world for plan {plan} at {spot}")  # pragma: no cover
