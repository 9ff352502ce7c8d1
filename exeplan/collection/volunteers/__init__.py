"""The volunteers' corpus: instructions written blind, by writers of many kinds (DESIGN section 10).

Unlike the simulated crowd, nothing here was produced by the project's generator: each writer saw only
the HIT prompt, the domain (``DOMAIN.md``: DESIGN sections 2 and 3), a world and their brief
(``BRIEF.md``), and wrote as one kind of person would; a second reader, who saw only the text, the world
and the domain, wrote the gold again; disagreements were settled by a third reader. ``DATA_CARD.md``
says who wrote what and how.

Files (package data, JSON Lines in the ``exeplan evaluate`` gold format plus ``writer`` and ``prompt``):

- ``lab.jsonl``: the default lab set of ``exeplan reproduce``; read it only through aggregate numbers.
- ``dev.jsonl``: the development set (other writers); its errors may be read.
- ``writers.json``: each writer's id, kind, persona, split and number of instructions.
- ``annotations.jsonl``: both readings of every instruction and how the gold was settled.

Examples
--------
>>> lab = read_split("lab")
>>> len(lab) >= 300 and {"id", "text", "world", "gold", "writer", "prompt"} <= set(lab[0])
True
>>> gold_problems(lab[0])
[]
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any, Final, Literal

from exeplan.vocabulary import CLEAN, DRILL, INSTALL, SPOTS, SUBGOAL_OF_TASK, TOOLS_FOR
from exeplan.world import World, apply

HERE: Final = Path(__file__).resolve().parent
SPLITS: Final[tuple[str, ...]] = ("lab", "dev")
Split = Literal["lab", "dev"]

#: The spot state each task's goal sets (DESIGN section 3).
_TASK_GOAL: Final[Mapping[str, tuple[str, bool]]] = {"drill": ("hole", True), "clean": ("dirty", False),
                                                      "install": ("screw", True)}


@dataclass(frozen=True, slots=True)
class Writer:
    """One writer of the corpus: who they wrote as, and which split their instructions are in."""

    writer: str
    kind: str
    persona: str
    split: str
    n: int


def split_path(split: Split | str) -> Path:
    """The JSON Lines file of a split (``lab`` or ``dev``)."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r} (splits: {', '.join(SPLITS)})")
    return HERE / f"{split}.jsonl"


@cache
def _read(path: Path) -> tuple[Mapping[str, Any], ...]:
    return tuple(json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip())


def read_split(split: Split | str) -> list[dict[str, Any]]:
    """The records of a split (fresh copies: callers may change them)."""
    return [json.loads(json.dumps(r)) for r in _read(split_path(split))]


def writers() -> list[Writer]:
    """Every writer, in id order."""
    return [Writer(**w) for w in json.loads((HERE / "writers.json").read_text(encoding="utf-8"))]


def writer_kinds() -> dict[str, str]:
    """Writer id -> kind of writer."""
    return {w.writer: w.kind for w in writers()}


def read_annotations() -> list[dict[str, Any]]:
    """Both readings of every instruction (``first``: the writer's, ``second``: the second reader's),
    the settled gold and how it was settled."""
    return [dict(r) for r in _read(HERE / "annotations.jsonl")]


def step_spots(gold: Mapping[str, Any], prompt_spot: str | None) -> list[str | None]:
    """The spot of each gold sub-goal: the k-th ``loc`` triple of its sub-goal for its k-th occurrence, else
    the previous step's spot, else the prompt's spot.

    >>> step_spots({"subgoals": ["CleanSpot", "DrillHole"], "mes": [["DrillHole", "loc", "center"]]}, "center")
    ['center', 'center']
    >>> step_spots({"subgoals": ["CleanSpot", "DrillHole"],
    ...             "mes": [["CleanSpot", "loc", "center"], ["DrillHole", "loc", "upper-right"]]}, None)
    ['center', 'upper-right']
    """
    locs: dict[str, list[str]] = {}
    for sg, kind, value in gold.get("mes", []):
        if kind == "loc":
            locs.setdefault(sg, []).append(value)
    seen: dict[str, int] = {}
    out: list[str | None] = []
    previous = prompt_spot
    for sg in gold.get("subgoals", []):
        k = seen.get(sg, 0)
        seen[sg] = k + 1
        stated = locs.get(sg, [])
        spot = stated[k] if k < len(stated) else previous
        out.append(spot)
        previous = spot
    return out


def gold_problems(record: Mapping[str, Any]) -> list[str]:
    """What makes a record's gold inconsistent with the world rules (DESIGN section 3); empty when none.

    The gold sub-goals run in order at their spots (:func:`step_spots`) from the record's world, with the
    steps a planner infers from hard preconditions (a clean before drilling a dirty spot, a drill before
    installing where there is no hole); the goal must then hold, include the task's own goal, and name only
    board spots. A step that cannot run (a drill where a hole is, a screw where one is, no tool for it) is a
    problem too.

    >>> gold_problems({"world": {}, "prompt": {"task": "drill", "location": "center"},
    ...                "gold": {"task": "drill", "subgoals": ["DrillHole"], "mes": [],
    ...                         "goal": {"spots": {"center": {"hole": True, "dirty": False}}}}})
    ['goal not reached: center dirty should be False']
    """
    gold = record["gold"]
    problems: list[str] = []
    goal = (gold.get("goal") or {}).get("spots", {})
    if set(goal) - set(SPOTS):
        problems.append(f"goal names unknown spots {sorted(set(goal) - set(SPOTS))}")
        return problems
    attr, want = _TASK_GOAL[gold["task"]]
    if not any(state.get(attr) is want for state in goal.values()):
        problems.append(f"the goal lacks the {gold['task']} task's own goal ({attr} {want})")
    world = World.from_json(record.get("world"))
    spots = step_spots(gold, (record.get("prompt") or {}).get("location"))
    for sg, spot in zip(gold.get("subgoals", []), spots, strict=True):
        if spot is None:
            problems.append(f"{sg}: no spot stated or given")
            continue
        state = world.spots[spot]
        if sg == DRILL and state.hole:
            problems.append(f"DrillHole at {spot}, which already has a hole")
        if sg == INSTALL and state.screw:
            problems.append(f"InstallScrew at {spot}, which already has a screw")
        if sg == DRILL and state.dirty:  # the clean a planner infers
            world = apply(CLEAN, spot, world)
        if sg == INSTALL and not world.spots[spot].hole:  # the drill a planner infers (and its clean)
            world = apply(DRILL, spot, apply(CLEAN, spot, world))
        if not any(world.has_tool(t) for t in TOOLS_FOR[sg]):
            problems.append(f"{sg}: no tool for it on the rack")
        world = apply(sg, spot, world)
    for spot, states in goal.items():
        for key, value in states.items():
            if getattr(world.spots[spot], key) != value:
                problems.append(f"goal not reached: {spot} {key} should be {value}")
    return problems


def exact_sequence(gold_subgoals: Sequence[str], predicted: Sequence[str]) -> bool:
    """Whether a plan's instructed sub-goals are the gold's, in order."""
    return tuple(gold_subgoals) == tuple(predicted)


__all__ = ["SPLITS", "SUBGOAL_OF_TASK", "Writer", "exact_sequence", "gold_problems", "read_annotations",
           "read_split", "split_path", "step_spots", "writer_kinds", "writers"]
