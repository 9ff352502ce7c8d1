"""The exePlan planner: text (+ world) -> :class:`exeplan.plans.Plan` (DESIGN 4, 5.1).

Pipeline per instruction:

1. Disambiguation: parse into clause units (:class:`exeplan.annotation.parsing.Parser`), label each
   with the trained sub-goal detector, order the sub-goals (:mod:`exeplan.planning.disambiguation`).
2. Task identification: ``argmax_y W_y . phi(x)`` with the learned MLN weights (eq. 7); no task when
   the instruction grounds no formula.
3. The literal plan (what the text states) is assessed (:mod:`exeplan.planning.executability`); when
   it is not executable, interpretation is triggered (:mod:`exeplan.planning.interpretation`: MES
   filling, inferred steps) and the interpreted plan is assessed; if it is still not executable, the
   plan carries the notice that says why.

The learned state is read from the workspace (DESIGN 9: planning never imports training)::

    models/detector.json      the sub-goal detector (exeplan.annotation.detector format)
    models/mln_weights.json   the MLN weight table W (FormulaWeights.to_json)
    models/knowledge.json     the knowledge base (KnowledgeBase.to_json)
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.parsing import ParsedInstruction, Parser
from exeplan.planning.disambiguation import Skeleton, skeleton_from_labels, split_clause
from exeplan.planning.executability import assess
from exeplan.planning.interpretation import Interpreter
from exeplan.planning.knowledge import KnowledgeBase, knowledge_path
from exeplan.planning.mln import FormulaWeights, phi
from exeplan.plans import Plan
from exeplan.vocabulary import OTHER, SUBGOALS
from exeplan.workspace import Workspace
from exeplan.world import World

WorldLike = World | Mapping[str, Any] | None


class ModelsMissing(FileNotFoundError):
    """The workspace has no trained model (run ``exeplan train``)."""


def detector_path(workspace: Workspace) -> Path:
    return workspace.models / "detector.json"


def weights_path(workspace: Workspace) -> Path:
    return workspace.models / "mln_weights.json"


def models_present(workspace: Workspace) -> bool:
    """Whether the three model files the planner needs exist."""
    return all(p.exists() for p in (detector_path(workspace), weights_path(workspace), knowledge_path(workspace)))


def _world(world: WorldLike) -> World:
    return world if isinstance(world, World) else World.from_json(world)


@dataclass
class Planner:
    """The exePlan planner.

    Parameters
    ----------
    detector : SubgoalDetector
        The trained unit classifier.
    weights : FormulaWeights
        The learned MLN weight table.
    knowledge : KnowledgeBase
        The MES knowledge base.
    parser : Parser, optional
        The parser (default: one without a parse cache).

    Examples
    --------
    >>> planner = Planner.load(workspace)                                    # doctest: +SKIP
    >>> planner.plan("Drill a hole at the center, then clean it.", id="a1").task  # doctest: +SKIP
    'drill'
    """

    detector: SubgoalDetector
    weights: FormulaWeights
    knowledge: KnowledgeBase
    parser: Parser | None = None
    method: str = "exeplan"

    def __post_init__(self) -> None:
        if self.parser is None:
            self.parser = Parser(progress=False)
        self.interpreter = Interpreter(knowledge=self.knowledge)

    @classmethod
    def load(cls, workspace: Workspace | str | Path) -> Planner:
        """The planner with the models stored in ``workspace`` (raises :class:`ModelsMissing`)."""
        ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
        if not models_present(ws):
            raise ModelsMissing(f"no trained models in {ws.models} (run 'exeplan train')")
        detector = SubgoalDetector.load(detector_path(ws))
        weights = FormulaWeights.from_json(json.loads(weights_path(ws).read_text(encoding="utf-8")))
        knowledge = KnowledgeBase.load(knowledge_path(ws))
        return cls(detector=detector, weights=weights, knowledge=knowledge, parser=Parser(ws, progress=False))

    # -- the stages --------------------------------------------------------------------------------------
    def skeletons(self, parsed: Sequence[ParsedInstruction]) -> list[Skeleton]:
        """Disambiguation for parsed instructions (one detector call for all units).

        A sub-goal unit that still holds two steps joined by a connective (:func:`split_clause`) is
        cut, and each part is labelled by the detector on its own.
        """
        units = [u for p in parsed for u in p.units]
        labels = self.detector.predict(units) if units else []
        rows: list[list[tuple[str, str, int]]] = []
        pending: list[tuple[int, int, str]] = []  # (instruction, row position, part text)
        k = 0
        for pi, p in enumerate(parsed):
            row: list[tuple[str, str, int]] = []
            for u in p.units:
                label = labels[k]
                k += 1
                parts = split_clause(u.text) if label in SUBGOALS else [u.text]
                if len(parts) == 1:
                    row.append((u.text, label, u.sentence_index))
                    continue
                for part in parts:
                    pending.append((pi, len(row), part))
                    row.append((part, label, u.sentence_index))
            rows.append(row)
        if pending:
            assert self.parser is not None
            sub = self.parser.parse_instructions([t for _, _, t in pending])
            sub_units = [list(s.units) for s in sub]
            flat = [u for us in sub_units for u in us]
            sub_labels = self.detector.predict(flat) if flat else []
            j = 0
            for (pi, pos, text), us in zip(pending, sub_units, strict=True):
                got = sub_labels[j:j + len(us)]
                j += len(us)
                label = next((g for g in got if g in SUBGOALS), OTHER)
                _, _, sent = rows[pi][pos]
                rows[pi][pos] = (text, label, sent)
        return [skeleton_from_labels([t for t, _, _ in r], [lab for _, lab, _ in r], [s for _, _, s in r])
                for r in rows]

    def task_of(self, skeleton: Skeleton) -> str | None:
        """``argmax_y W_y . phi(x)``; None when the instruction grounds no formula."""
        if not skeleton.subgoals:
            return None
        return self.weights.task_of(phi(skeleton.formulas))

    def plan_skeleton(self, skeleton: Skeleton, text: str, world: WorldLike = None, id: str = "") -> Plan:
        """Interpretation and executability for one disambiguated instruction."""
        w = _world(world)
        task = self.task_of(skeleton)
        stated = self.interpreter.extract(skeleton, text)
        steps = stated.literal_steps()
        a = assess(task, steps, w, self.weights)
        if not a.executable:  # interpretation is triggered (paper 3.3)
            steps = self.interpreter.fill(stated, w)
            a = assess(task, steps, w, self.weights)
        notice = a.notice
        if notice is not None and stated.unknown_spots:
            notice = (f"unknown spot: the board has no '{stated.unknown_spots[0]}' spot "
                      f"(spots: center, upper-right, bottom-right); {notice}")
        elif notice is not None and any(s.mes.loc is None for s in steps):
            fits = self.interpreter.fitting_spots([s.subgoal for s in stated.steps], w)
            which = f" (spots that fit: {', '.join(fits)})" if len(fits) > 1 else ""
            notice = f"no spot named: please say where{which}; {notice}"
        return Plan(id=id, method=self.method, task=task, subgoals=skeleton.subgoals,
                    formulas=skeleton.formulas, mentioned_mes=stated.mentioned_mes, steps=tuple(steps),
                    executability=a.score, executable=a.executable, notice=notice, world=w)

    def plan_many(self, items: Sequence[tuple[str, str, WorldLike]]) -> list[Plan]:
        """Plans for ``(id, text, world)`` items, parsing and detecting in one batch."""
        assert self.parser is not None
        parsed = self.parser.parse_instructions([t for _, t, _ in items], ids=[i for i, _, _ in items])
        return [self.plan_skeleton(sk, text, world, id)
                for sk, (id, text, world) in zip(self.skeletons(parsed), items, strict=True)]

    def plan(self, text: str, world: WorldLike = None, id: str = "") -> Plan:
        """The plan for one instruction (DESIGN 5.1)."""
        return self.plan_many([(id, text, world)])[0]
