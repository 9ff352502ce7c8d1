"""Executability assessment (paper section 3.3, eqs. 3-7; DESIGN 4.4).

Hard constraints (eq. 3)
------------------------
A step is executable only when its MES is complete (:meth:`exeplan.plans.MES.is_complete`: a location,
a tool and an action sequence, and the sequence holds every action of the sub-goal's canonical one,
:data:`exeplan.vocabulary.ACTIONS_FOR`, since the robot cannot run a fragment) and its hard
preconditions hold in the world *as the plan has changed it so far* (:func:`exeplan.world.violations`,
then :func:`exeplan.world.apply`). The plan must also
reach its task's goal (:func:`exeplan.world.goal_holds`) at the spot of its last step of the task's
sub-goal. These are the MLN's infinite-weight formulas (Fig. 8): one failure makes the plan
non-executable whatever its score.

Soft constraints (eqs. 4-7): the executability score
----------------------------------------------------
Let ``t`` be the plan's task, ``w_f = W[t, f]`` the learned weight of formula ``f`` in task ``t``'s
block (Fig. 9), ``G`` the Table 1 formulas the plan's step sequence grounds
(:func:`exeplan.vocabulary.formulas_of`), and ``S`` the grounded formulas that are *satisfied*: a
sub-goal formula when every step of that sub-goal is executable, a transition ``tranXY`` when both
steps of every consecutive X -> Y pair are executable. Then::

    executability = sum_{f in S} max(w_f, 0) / sum_{f in G} |w_f|

(``0`` when the plan grounds no formula; when every grounded weight is 0, each grounded formula
counts 1, i.e. ``|S| / |G|``). So a formula contributes its positive weight only when satisfied
(eq. 6: "0.3 + 0.3 + 0.3 => 0.9"), and a grounded formula that task ``t``'s model weighs against
(negative weight: an instructed logic that is inconsistent with the learned one) lowers the score
without making the plan impossible, as the paper's soft constraints do. The score is in [0, 1].

A plan is **executable** iff ``executability >= 0.5`` (the paper's threshold ``∂0``) and every hard
constraint holds. Otherwise the planner triggers interpretation; if the plan is still not executable
the instructor gets :attr:`Assessment.notice`, which says why.

Examples
--------
>>> from exeplan.plans import MES, Step
>>> from exeplan.world import World
>>> drill = Step("DrillHole", "instructed", MES(loc="center", tool="driller", act=("place", "drill", "leave")))
>>> a = assess("drill", [drill], World())
>>> a.executable, a.score
(True, 1.0)
>>> a = assess("drill", [drill], World.from_json({"spots": {"center": {"dirty": True}}}))
>>> a.executable, a.notice
(False, 'step 1 (DrillHole at center): spot center is dirty')
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

from exeplan.planning.mln import FormulaWeights
from exeplan.plans import Step
from exeplan.vocabulary import ACTIONS_FOR, FORMULAS, SUBGOAL_OF_TASK, SUBGOALS, formulas_of, transition
from exeplan.world import World, apply, goal_holds, violations

#: The paper's executability threshold ∂0.
THRESHOLD: float = 0.5


@dataclass(frozen=True, slots=True)
class StepCheck:
    """The hard-constraint check of one step, in the world as the plan left it before the step."""

    index: int
    subgoal: str
    loc: str | None
    problems: tuple[str, ...]

    @property
    def executable(self) -> bool:
        return not self.problems

    def describe(self) -> str:
        where = f" at {self.loc}" if self.loc else ""
        return f"step {self.index + 1} ({self.subgoal}{where}): {'; '.join(self.problems)}"


@dataclass(frozen=True, slots=True)
class Assessment:
    """What :func:`assess` found: per-step checks, formulas, the score, and the verdict."""

    task: str | None
    checks: tuple[StepCheck, ...]
    grounded: tuple[str, ...]
    satisfied: tuple[str, ...]
    score: float
    goal_problem: str | None
    final_world: World

    @property
    def hard_ok(self) -> bool:
        return all(c.executable for c in self.checks) and self.goal_problem is None and bool(self.checks)

    @property
    def executable(self) -> bool:
        return self.hard_ok and self.score >= THRESHOLD

    @property
    def notice(self) -> str | None:
        """Why the plan is not executable (None when it is)."""
        if self.executable:
            return None
        if not self.checks:
            return "no sub-goal found in the instruction (nothing to do)"
        # The first cause is what the instructor can act on; later failures often follow from it.
        reasons = [c.describe() for c in self.checks if not c.executable]
        if not reasons and self.goal_problem:
            reasons.append(self.goal_problem)
        if not reasons:
            reasons.append(f"executability {self.score:.2f} is below {THRESHOLD}: the instructed steps "
                           f"({', '.join(self.grounded)}) do not fit the {self.task} task")
        return "; ".join(reasons)


def check_steps(steps: Sequence[Step], world: World) -> tuple[list[StepCheck], World]:
    """Eq. 3 for each step in order; the world evolves by the effects of the steps that can run.

    A step that cannot run changes nothing, so the later checks see the world the robot would see.
    """
    checks: list[StepCheck] = []
    state = world
    for i, step in enumerate(steps):
        problems: list[str] = []
        if step.mes.loc is None:
            problems.append("unknown spot (no location)")
        if not step.mes.act:
            problems.append("no action sequence")
        else:
            # The robot runs the act literally: a fragment ("install" without "take screw") fails in the
            # workcell, so an incomplete sequence breaks the hard constraints as a missing one does.
            lacking = [a for a in ACTIONS_FOR[step.subgoal] if a not in step.mes.act]
            if lacking:
                problems.append("the action sequence lacks " + ", ".join(f"'{a}'" for a in lacking))
        if step.mes.loc is not None:
            problems.extend(violations(step.subgoal, step.mes.loc, step.mes.tool, state))
        elif step.mes.tool is None:
            problems.append(f"no tool for {step.subgoal}")
        checks.append(StepCheck(i, step.subgoal, step.mes.loc, tuple(dict.fromkeys(problems))))
        if not problems:
            state = apply(step.subgoal, step.mes.loc, state)  # type: ignore[arg-type]
    return checks, state


def satisfied_formulas(steps: Sequence[Step], checks: Sequence[StepCheck]) -> tuple[list[str], list[str]]:
    """``(G, S)``: the formulas the step sequence grounds, and those that are satisfied (see module)."""
    seq = [s.subgoal for s in steps]
    grounded = formulas_of(seq)
    ok = [c.executable for c in checks]
    bad: set[str] = set()
    for sg, good in zip(seq, ok, strict=True):
        if not good:
            bad.add(sg)
    for (a, b), (ga, gb) in zip(pairwise(seq), pairwise(ok), strict=True):
        if a != b and not (ga and gb):
            bad.add(transition(a, b))
    return grounded, [f for f in grounded if f not in bad]


def score(task: str | None, grounded: Sequence[str], satisfied: Sequence[str],
          weights: FormulaWeights | None) -> float:
    """The executability score of the module docstring (uniform weights when ``weights`` is None)."""
    if not grounded:
        return 0.0
    row = {f: 1.0 for f in FORMULAS} if weights is None or task is None else weights.row(task)
    denom = sum(abs(row[f]) for f in grounded)
    if denom <= 0:
        return len(satisfied) / len(grounded)
    return float(min(1.0, max(0.0, sum(max(row[f], 0.0) for f in satisfied) / denom)))


def goal_problem(task: str | None, steps: Sequence[Step], final_world: World) -> str | None:
    """None when the plan reaches ``task``'s goal, else why not."""
    if task is None:
        return "no task identified"
    subgoal = SUBGOAL_OF_TASK[task]
    spots = [s.mes.loc for s in steps if s.subgoal == subgoal and s.mes.loc in final_world.spots]
    if not spots:
        return f"the plan has no {subgoal} step, so the {task} task's goal is not reached"
    spot = spots[-1]
    if not goal_holds(task, spot, final_world):
        return f"the {task} task's goal is not reached at {spot}"
    return None


def assess(task: str | None, steps: Sequence[Step], world: World,
           weights: FormulaWeights | None = None) -> Assessment:
    """Check the hard constraints and compute the executability score of a plan (module docstring).

    Parameters
    ----------
    task : str or None
        The plan's task (its block of ``W`` is used).
    steps : sequence of Step
        The plan's steps in execution order.
    world : World
        The world before the first step.
    weights : FormulaWeights, optional
        The learned MLN weights; uniform weights when omitted (the LI baseline has none).
    """
    for s in steps:
        if s.subgoal not in SUBGOALS:
            raise ValueError(f"unknown sub-goal {s.subgoal!r}")
    checks, final = check_steps(steps, world)
    grounded, satisfied = satisfied_formulas(steps, checks)
    return Assessment(task=task, checks=tuple(checks), grounded=tuple(grounded), satisfied=tuple(satisfied),
                      score=score(task, grounded, satisfied, weights),
                      goal_problem=goal_problem(task, steps, final), final_world=final)
