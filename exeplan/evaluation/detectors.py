"""The self-trained detectors evaluated on their own: what ``exeplan annotate evaluate`` reports.

Table 3 on the generated lab set as the report stage computes it (:func:`exeplan.evaluation.tables.
detected_formulas`: each detector's labels through the planner's disambiguation), the detectors alone
(sub-goals as labelled, transitions in mention order) and, when HuRIC is there, the parser's accuracy and
the false detections on its real commands. Written to ``reports/annotation_evaluation.json`` and, when
tracked, logged to MLflow under the names of ``tables.json``'s cells.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from exeplan.metrics import formula_detection, metric_name
from exeplan.pipeline.artifacts import Artifacts
from exeplan.workspace import Workspace, atomic_write_json


def lab_table3(ws: Workspace, parser: Any, detectors: Mapping[tuple[str, str], Any]) -> dict[str, Any]:
    """Table 3 of ``detectors`` (``(classifier, space) -> SubgoalDetector``) on the generated lab set, through
    the planner's disambiguation and alone: ``{"n", "table3", "detector_alone"}``."""
    from exeplan.annotation.stage import lab_table, read_lab
    from exeplan.evaluation.tables import detected_formulas, read_golds

    _, golds = read_golds(Artifacts(ws).generated_lab())
    detected, _ = detected_formulas(golds, parser, detectors)
    gold = [g.formulas for g in golds]
    records = read_lab(Artifacts(ws).generated_lab())
    tables: dict[str, Any] = {"SVM": {}, "NB": {}}
    alone: dict[str, Any] = {"SVM": {}, "NB": {}}
    for (clf, space), det in detectors.items():
        tables.setdefault(clf, {})[space] = formula_detection(gold, detected[(clf, space)])
        alone.setdefault(clf, {})[space] = lab_table(records, det, parser)
    return {"n": len(golds), "table3": tables, "detector_alone": alone}


def _metrics(report: Mapping[str, Any]) -> dict[str, float]:
    """The report's numbers as MLflow metrics (Table 3's cells named as in ``tables.json``)."""
    metrics: dict[str, float] = {}
    if "huric" in report:
        metrics.update({"huric.parser.pos_accuracy": report["huric"]["parser"]["pos_accuracy"],
                        "huric.parser.uas": report["huric"]["parser"]["uas"],
                        "huric.false_detection_share": report["huric"]["detections"]["share"]})
    for clf, cols in report.get("lab_table3", {}).items():
        for feats, table in cols.items():
            for f, v in table.items():
                for m in ("precision", "recall"):
                    metrics[metric_name(("table3", clf, feats, f, m))] = v[m]
    return metrics


def evaluate_detectors(ws: Workspace, parser: Any, detector: Any, *, detectors: Mapping[tuple[str, str], Any],
                       huric: Any = None, track: bool = True, name: str = "") -> dict[str, Any]:
    """Evaluate ``detectors`` on the generated lab set (when there is one) and ``detector`` on HuRIC.

    Parameters
    ----------
    ws : Workspace
        The workspace (its generated lab set, its reports folder, its MLflow store).
    parser : Parser
        The parser.
    detector : SubgoalDetector
        The detector HuRIC's false detections are counted for.
    detectors : mapping
        ``(classifier name, feature space name) -> SubgoalDetector``: the lab set's Table 3 columns.
    huric : path-like, optional
        HuRIC's folder (default: :func:`exeplan.annotation.huric.huric_folder`'s).
    track : bool
        Log the numbers to MLflow (a run ``annotation-evaluate``).
    name : str
        What ``detector`` is (the MLflow run's ``detector`` parameter).

    Returns
    -------
    dict
        ``lab_table3``, ``lab_table3_detector_alone`` and ``n_lab_instructions`` when the lab set exists,
        ``huric`` when HuRIC does; also written to ``reports/annotation_evaluation.json``.
    """
    from exeplan.annotation.stage import huric_report

    art = Artifacts(ws)
    report: dict[str, Any] = {}
    if art.generated_lab().exists():
        lab = lab_table3(ws, parser, detectors)
        report.update({"lab_table3": lab["table3"], "lab_table3_detector_alone": lab["detector_alone"],
                       "n_lab_instructions": lab["n"]})
    hur = huric_report(detector, parser, huric)
    if hur is not None:
        report["huric"] = hur
    atomic_write_json(art.annotation_evaluation(), report)
    if track:
        from exeplan import tracking

        with tracking.run(ws, "annotation-evaluate", params={"detector": name}):
            tracking.log_metrics(_metrics(report))
    return report
