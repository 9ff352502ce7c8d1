"""False sub-goal detections of Table 3's four detectors on HuRIC (beyond the paper).

HuRIC's 656 real commands to a house service robot ("bring the book to the kitchen") lie almost all
outside the drill / clean / install domain, so a detector that finds a sub-goal in one has most likely
made a false detection: the share is a precision measure on real, out-of-domain speech, which the
simulated lab set cannot give. Each detector is counted twice: its own unit labels ("raw"), and through
the planner's disambiguation and checks (what Table 3 scores). Evaluation only (DESIGN 7): nothing here
is trained or tuned on HuRIC.

Examples
--------
>>> class Always:
...     def predict(self, units): return ["DrillHole"] * len(units)
>>> from exeplan.annotation.parsing import Parser
>>> counts = false_detections({"always": Always()}, ["bring the book to the kitchen"], Parser(progress=False))
>>> counts["always"]["raw"], counts["always"]["n_commands"]
(1, 1)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from exeplan.workspace import Workspace


def false_detections(detectors: Mapping[str, Any], sentences: Sequence[str], parser: Any) -> dict[str, dict[str, int]]:
    """For each named detector: the commands in which it labels a unit with a sub-goal (``raw``) and
    those in which the planner's disambiguation keeps a sub-goal (``checked``), of ``n_commands``."""
    from exeplan.annotation.huric import subgoal_units
    from exeplan.planning.planner import disambiguate

    parsed = parser.parse_instructions(list(sentences), ids=[f"ood{i}" for i in range(len(sentences))])
    out = {}
    for name, det in detectors.items():
        raw = len(subgoal_units(parsed, det))
        checked = sum(bool(sk.subgoals) for sk in disambiguate(det, parsed, parser))
        out[name] = {"raw": int(raw), "checked": int(checked), "n_commands": len(parsed)}
    return out


def huric_false_detections(ws: Workspace, parser: Any, folder: Any = None) -> dict[str, dict[str, int]] | None:
    """:func:`false_detections` of the workspace's four self-trained detectors on HuRIC, keyed like the
    held-out table ("SVM TC"); None when neither ``folder`` nor ``$EXEPLAN_HURIC`` is given
    (:func:`exeplan.annotation.huric.huric_folder`)."""
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.annotation.huric import huric_folder, read_huric
    from exeplan.pipeline.artifacts import Artifacts

    root = huric_folder(folder)
    if root is None:
        return None
    detectors = {f"{c} {f}": SubgoalDetector.load(path) for (c, f), path in Artifacts(ws).detectors().items()}
    return false_detections(detectors, [c.sentence for c in read_huric(root)], parser)
