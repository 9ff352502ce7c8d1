"""Shared helpers of the planning tests: a keyword detector stand-in and a ready workspace."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from exeplan.planning.knowledge import KnowledgeBase, knowledge_path
from exeplan.planning.mln import FormulaWeights
from exeplan.planning.planner import Planner, weights_path
from exeplan.vocabulary import LEXICON, OTHER
from exeplan.workspace import Workspace, atomic_write_json


class KeywordDetector:
    """Labels a unit with its first sub-goal keyword (the planning tests test planning, not the detector)."""

    def predict(self, units: Sequence[Any]) -> list[str]:
        out = []
        for u in units:
            kws = LEXICON.find("subgoal", u.text)
            out.append(kws[0].value if kws else OTHER)
        return out


C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741 - the sub-goals by initial
#: A board with every spot dirty and undrilled and every tool on the rack (the world the phrasing tests plan in).
DIRTY_WORLD = {"spots": {"center": {"dirty": True, "hole": False, "screw": False},
                         "upper-right": {"dirty": True, "hole": False, "screw": False},
                         "bottom-right": {"dirty": True, "hole": False, "screw": False}},
               "tools": ["air hose", "brush", "cloth", "rag", "driller", "screwdriver", "broom", "sweeper"]}


#: A weight table in the spirit of Fig. 9: each task's own sub-goal weighs most.
WEIGHTS = FormulaWeights(table=(
    (0.05, 0.9, -0.3, 0.3, 0.4, 0.0, 0.0, -0.2, 0.0),   # drill
    (0.9, 0.1, -0.1, 0.0, 0.2, 0.0, 0.1, -0.1, 0.0),    # clean
    (0.05, 0.3, 1.0, 0.1, 0.1, 0.2, 0.2, 0.3, 0.0),     # install
))


def keyword_planner() -> Planner:
    return Planner(detector=KeywordDetector(), weights=WEIGHTS, knowledge=KnowledgeBase())  # type: ignore[arg-type]


def ready_workspace(root: Path) -> Workspace:
    """A workspace with a (tiny) trained detector, the weights above and an empty knowledge base."""
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.annotation.parsing import Parser
    from exeplan.planning.planner import detector_path

    ws = Workspace(root)
    texts = ["Drill a hole.", "Clean the spot.", "Install a screw.", "Thank you.", "Wipe the dust.",
             "Bore a hole at the center.", "Fix a screw in the hole.", "Eh, the drill is missing.",
             "Sweep the chips away.", "Make a hole.", "Screw it in.", "Hello robot."]
    labels = ["DrillHole", "CleanSpot", "InstallScrew", "Other", "CleanSpot", "DrillHole", "InstallScrew",
              "Other", "CleanSpot", "DrillHole", "InstallScrew", "Other"]
    units = [u for p in Parser(progress=False).parse_instructions(texts) for u in p.units]
    SubgoalDetector().fit(units, labels[: len(units)]).save(detector_path(ws))
    atomic_write_json(weights_path(ws), WEIGHTS.to_json())
    KnowledgeBase().save(knowledge_path(ws))
    return ws
