"""Evaluation of plans against gold, for any set of instructions (``exeplan evaluate``).

The gold file has the input format of ``exeplan plan`` plus ``gold``::

    {"id": "v03-drill", "text": "...", "world": {...},
     "gold": {"task": "drill", "subgoals": ["CleanSpot", "DrillHole"],
              "mes": [["DrillHole", "loc", "center"]],
              "goal": {"spots": {"center": {"hole": true}}}}}

``goal`` lists the spot states a correct plan's final world must have. The plans file is the output of
``exeplan plan``. Lines are matched by ``id``.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from exeplan.metrics import formula_detection, mes_mapping, plan_identification
from exeplan.plans import Plan, PlanFormatError
from exeplan.vocabulary import LABELS, MENTIONED_MES_TYPES, SPOTS, TASKS, formulas_of
from exeplan.world import World, WorldError, apply, violations


class EvaluationInputError(ValueError):
    """A gold or plans file that cannot be used; the message names the file, line and field."""


@dataclass(frozen=True, slots=True)
class Gold:
    """The gold of one instruction."""

    id: str
    text: str
    world: World
    task: str
    subgoals: tuple[str, ...]
    mes: frozenset[tuple[str, str, str]]
    goal: Mapping[str, Mapping[str, bool]]
    writer: str | None = None  # who wrote the text, where the gold file says (the volunteers' corpus does)

    @property
    def formulas(self) -> list[str]:
        return formulas_of(self.subgoals)


def _read_jsonl(path: Path) -> list[tuple[int, Any]]:
    """The JSON lines of ``path`` (``-``: the standard input), with their numbers."""
    try:
        lines = (sys.stdin.buffer.read().decode("utf-8") if str(path) == "-" else
                 path.read_text(encoding="utf-8")).splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise EvaluationInputError(f"{path}: cannot read: {e}") from None
    out = []
    for no, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            out.append((no, json.loads(line)))
        except json.JSONDecodeError as e:
            raise EvaluationInputError(f"{path}:{no}: not JSON ({e.msg}, column {e.colno})") from None
    return out


def parse_gold(obj: Any, where: str = "gold") -> Gold:
    """One gold line; raises :class:`EvaluationInputError` naming the field that is wrong."""
    if not isinstance(obj, Mapping):
        raise EvaluationInputError(f"{where}: a line must be a JSON object")
    for key in ("id", "text", "gold"):
        if key not in obj:
            raise EvaluationInputError(f"{where}: field '{key}' is missing")
    g = obj["gold"]
    if not isinstance(g, Mapping):
        raise EvaluationInputError(f"{where}: field 'gold' must be an object")
    if g.get("task") not in TASKS:
        raise EvaluationInputError(f"{where}: field 'gold.task' must be one of {', '.join(TASKS)}")
    subgoals = g.get("subgoals", [])
    if not isinstance(subgoals, list) or any(s not in LABELS[:-1] for s in subgoals):
        raise EvaluationInputError(f"{where}: field 'gold.subgoals' must list sub-goals")
    mes: set[tuple[str, str, str]] = set()
    for i, t in enumerate(g.get("mes", [])):
        if not (isinstance(t, list | tuple) and len(t) == 3 and t[1] in MENTIONED_MES_TYPES):
            raise EvaluationInputError(f"{where}: field 'gold.mes[{i}]' must be [subgoal, loc|tool|req, value]")
        mes.add((str(t[0]), str(t[1]), str(t[2])))
    goal = (g.get("goal") or {}).get("spots", {})
    if not isinstance(goal, Mapping) or any(s not in SPOTS for s in goal):
        raise EvaluationInputError(f"{where}: field 'gold.goal.spots' must map board spots to states")
    try:
        world = World.from_json(obj.get("world"))
    except WorldError as e:
        raise EvaluationInputError(f"{where}: field 'world': {e}") from None
    writer = obj.get("writer")
    return Gold(id=str(obj["id"]), text=str(obj["text"]), world=world, task=g["task"],
                subgoals=tuple(subgoals), mes=frozenset(mes), goal=goal,
                writer=None if writer is None else str(writer))


def read_gold(path: str | Path) -> list[Gold]:
    path = Path(path)
    golds = [parse_gold(obj, f"{path}:{no}") for no, obj in _read_jsonl(path)]
    seen: set[str] = set()
    for g in golds:
        if g.id in seen:
            raise EvaluationInputError(f"{path}: id {g.id!r} appears twice")
        seen.add(g.id)
    return golds


def read_plans(path: str | Path) -> dict[str, Plan | str]:
    """Plans by id; a line the planner could not plan maps to its error message."""
    path = Path(path)
    plans: dict[str, Plan | str] = {}
    for no, obj in _read_jsonl(path):
        pid = str(obj.get("id")) if isinstance(obj, Mapping) else None
        if isinstance(obj, Mapping) and "error" in obj:
            plans[str(pid)] = str(obj["error"])
            continue
        try:
            plan = Plan.from_json(obj)
        except PlanFormatError as e:
            raise EvaluationInputError(f"{path}:{no}: {e}") from None
        plans[plan.id] = plan
    return plans


def reaches_goal(plan: Plan, gold: Gold) -> bool:
    """Whether the plan's steps run in order (hard preconditions, DESIGN section 3) and reach ``gold.goal``."""
    world = plan.world
    for step in plan.steps:
        if step.mes.loc is None or violations(step.subgoal, step.mes.loc, step.mes.tool, world):
            return False
        world = apply(step.subgoal, step.mes.loc, world)
    return goal_met(world, gold)


def goal_met(world: World, gold: Gold) -> bool:
    """Whether ``world`` has every spot state of ``gold.goal``."""
    return all(getattr(world.spots[s], attr) == want for s, state in gold.goal.items()
               for attr, want in state.items())


def evaluate(golds: Sequence[Gold], plans: Mapping[str, Plan | str]) -> dict[str, Any]:
    """Tables 4 and 5 and the formula detection of one set of plans, plus executability and goal checks.

    An instruction without a plan (or whose line was an error) counts as an empty, non-executable plan.
    """
    got = [plans.get(g.id) for g in golds]
    ok = [p if isinstance(p, Plan) else None for p in got]
    tasks = [p.task if p else None for p in ok]
    mentioned = [p.mentioned_mes if p else () for p in ok]
    executable = [bool(p and p.executable) for p in ok]
    reached = [bool(p and p.executable and reaches_goal(p, g)) for p, g in zip(ok, golds, strict=True)]
    n = len(golds)
    return {
        "n": n,
        "missing": sum(p is None for p in ok),
        "formulas": formula_detection([g.formulas for g in golds], [p.formulas if p else () for p in ok]),
        "plan_identification": plan_identification([g.task for g in golds], tasks),
        "mes_mapping": mes_mapping([g.task for g in golds], [g.mes for g in golds], mentioned, executable),
        "executable_proportion": sum(executable) / n if n else 0.0,
        "correct_executable_proportion": sum(reached) / n if n else 0.0,
        "exact_subgoal_sequence": sum(bool(p) and tuple(p.subgoals) == g.subgoals
                                      for p, g in zip(ok, golds, strict=True)) / n if n else 0.0,
    }


def summary_line(name: str, result: Mapping[str, Any], width: int = 24) -> str:
    """One line of :func:`evaluate`'s headline numbers for ``name``: exact sub-goal sequence, executable and reaching
    the goal, formula detection, plan identification and MES mapping (precision / recall), executable share."""
    f, t, m = result["formulas"]["Average"], result["plan_identification"]["Average"], result["mes_mapping"]["Average"]
    return (f"{name:<{width}} n {result['n']:>4}  exact {result['exact_subgoal_sequence']:.3f}  reach "
            f"{result['correct_executable_proportion']:.3f}  formulas {f['precision']:.3f}/{f['recall']:.3f}  plan "
            f"{t['precision']:.3f}/{t['recall']:.3f}  MES {m['mes_precision']:.3f}/{m['mes_recall']:.3f}  "
            f"executable {result['executable_proportion']:.3f}")


def disagreements(golds: Sequence[Gold], plans: Mapping[str, Plan]) -> list[dict[str, Any]]:
    """One row per instruction whose plan differs from its gold in sub-goals, in reaching the goal or in the MES
    the text states, for reading (``scripts/volunteers_dev.py``, ``scripts/blind_sets.py``; never on a lab set):
    ``{"id", "text", "gold", "got", "reached", "notice", "mes_missed", "mes_extra"}``."""
    out = []
    for g in golds:
        p = plans[g.id]
        stated = {tuple(x) for x in p.mentioned_mes}
        reached = p.executable and reaches_goal(p, g)
        if tuple(p.subgoals) != g.subgoals or not reached or stated != set(g.mes):
            out.append({"id": g.id, "text": g.text, "gold": list(g.subgoals), "got": list(p.subgoals),
                        "reached": reached, "notice": p.notice, "mes_missed": sorted(set(g.mes) - stated),
                        "mes_extra": sorted(stated - set(g.mes))})
    return out


#: What ``exeplan evaluate --by`` can group instructions by.
GROUPINGS: tuple[str, ...] = ("writer", "task")


def group_key(gold: Gold, by: str, kinds: Mapping[str, str] | None = None) -> str:
    """The group of one instruction: its gold task, or its writer's kind (``kinds``: writer id -> kind; a
    writer not in it is its own group, an instruction without a writer is ``unknown writer``)."""
    if by == "task":
        return gold.task
    if by == "writer":
        if gold.writer is None:
            return "unknown writer"
        return (kinds or {}).get(gold.writer, f"writer {gold.writer}")
    raise ValueError(f"cannot group by {by!r} (one of {', '.join(GROUPINGS)})")


def evaluate_by(golds: Sequence[Gold], plans: Mapping[str, Plan | str], by: str,
                kinds: Mapping[str, str] | None = None) -> dict[str, dict[str, Any]]:
    """:func:`evaluate` per group of :func:`group_key`, groups in sorted order."""
    groups: dict[str, list[Gold]] = {}
    for g in golds:
        groups.setdefault(group_key(g, by, kinds), []).append(g)
    return {k: evaluate(groups[k], plans) for k in sorted(groups)}
