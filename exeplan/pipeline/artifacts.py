"""Where every stage of ``exeplan reproduce`` keeps its files: one accessor per artefact.

The stages write through these paths and the commands and dashboards read through them, so a file's
name is spelled here (or, for the files a package of its own writes, in the one function of that package
this module calls: the detectors' :data:`exeplan.annotation.stage.DETECTORS` and
:func:`~exeplan.annotation.stage.selftrained_detector_path`). The simulated crowd, the planner and its
training write through these accessors too.

Examples
--------
>>> import tempfile, pathlib
>>> art = Artifacts(Workspace(pathlib.Path(tempfile.mkdtemp())))
>>> art.detector("svm", "tc").relative_to(art.ws.root).as_posix()
'models/annotation/detector-svm-tc.json'
>>> art.tables().name, art.tables("generated").name
('tables.json', 'tables_generated_lab.json')
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from exeplan.pipeline.config import METHODS, PLANNED
from exeplan.workspace import Workspace

#: The lab set ``tables.json`` reports (the others are reported beside it).
DEFAULT_LAB = "volunteers"
#: The simulated crowd's AMT batch-results CSVs in ``crowd/`` (as many as its size needs).
BATCH_PATTERN = "*_batch_*.csv"


def batch_name(level: str, number: int) -> str:
    """The file name of the simulated crowd's ``number``-th batch-results CSV of HIT ``level`` (``plan``, ``mes``)."""
    return f"{level}_batch_{number:02d}.csv"


#: The simulated crowd's gold tables in ``crowd/``, by their short names.
GOLD_TABLES = ("instructions", "units", "mes_answers", "workers")


@dataclass(frozen=True, slots=True)
class LabSet:
    """One evaluation set of ``reproduce``: where its gold is and where its plans, results and tables go.

    The first of :meth:`Artifacts.lab_sets` is the default lab set (``tables.json``); the others are
    reported beside it.
    """

    name: str
    gold: Path
    out: Path
    tables: Path
    intervals: Path

    def plans(self, method: str) -> Path:
        """The plans ``method`` made for this set (JSON Lines, one :class:`~exeplan.plans.Plan` a line)."""
        return self.out / f"plans_{method}.jsonl"

    def sims(self, method: str) -> Path:
        """The MuJoCo results of ``method``'s plans (JSON Lines, one result a line)."""
        return self.out / f"sim_{method}.jsonl"


@dataclass(frozen=True, slots=True)
class Artifacts:
    """The files of one workspace's stages.

    Parameters
    ----------
    ws : Workspace
        The workspace the stages write into.
    """

    ws: Workspace

    # --- crowd and ingest -------------------------------------------------------------------------

    def crowd_batches(self) -> list[Path]:
        """The AMT batch-results CSVs the simulated crowd wrote (as many as its size needs)."""
        return sorted(self.ws.crowd.glob(BATCH_PATTERN))

    def crowd_batch(self, level: str, number: int) -> Path:
        """The simulated crowd's ``number``-th batch-results CSV of HIT ``level`` (``plan`` or ``mes``)."""
        return self.ws.crowd / batch_name(level, number)

    def gold_table(self, name: str) -> Path:
        """One of the simulated crowd's gold tables (:data:`GOLD_TABLES`)."""
        if name not in GOLD_TABLES:
            raise ValueError(f"no gold table {name!r}: the gold tables are {', '.join(GOLD_TABLES)}")
        return self.ws.crowd / f"gold_{name}.parquet"

    def crowd_manifest(self) -> Path:
        """What the simulated crowd wrote, with its parameters."""
        return self.ws.crowd / "manifest.json"

    def gold_units(self) -> Path:
        """The simulated crowd's gold clause labels."""
        return self.gold_table("units")

    def gold_instructions(self) -> Path:
        """The simulated crowd's gold instructions (with ``is_spam``)."""
        return self.gold_table("instructions")

    def generated_lab(self) -> Path:
        """The generated lab set's gold (``crowd/lab.jsonl``)."""
        return self.ws.crowd / "lab.jsonl"

    def volunteers_lab(self) -> Path:
        """The volunteers' lab set (package data, written blind)."""
        from exeplan.collection.volunteers import split_path

        return split_path("lab")

    def store_instructions(self) -> Path:
        """The corpus store's instructions table (what ingest writes last)."""
        from exeplan.collection.store import CorpusStore

        return CorpusStore(self.ws).path("instructions")

    def parse_cache(self) -> Path:
        """The parse cache's folder."""
        return self.ws.cache / "parse"

    def store_pointer(self) -> Path:
        """The corpus store's pointer to its current version (what ingest moves last)."""
        from exeplan.collection.versions import POINTER

        return self.ws.store / POINTER

    # --- labels -----------------------------------------------------------------------------------

    def human_labels(self) -> Path:
        """The unit labels people made (the Annotation page, ``exeplan annotate label``)."""
        from exeplan.annotation.data import labels_path

        return labels_path(self.ws)

    def crowd_label_answers(self) -> Path:
        """The simulated crowd's answers to the unit-labelling HIT (``exeplan annotate crowdlabel``)."""
        return self.ws.crowd / "label_answers.parquet"

    def crowd_labels(self) -> Path:
        """Those answers aggregated into one label per unit."""
        return self.ws.store / "crowd_labels.parquet"

    def tracking_store(self) -> Path:
        """The workspace's own MLflow tracking store (used unless ``$MLFLOW_TRACKING_URI``)."""
        from exeplan.workspace import MLFLOW_DB

        return self.ws.root / MLFLOW_DB

    def export_dir(self, fmt: str | None = None) -> Path:
        """The dataset export's folder (of one format, ``parquet`` / ``jsonl`` / ``csv``, when given)."""
        out = self.ws.root / "export"
        return out / fmt if fmt else out

    # --- models -----------------------------------------------------------------------------------

    def detector(self, classifier: str = "svm", features: str = "tc") -> Path:
        """A self-trained detector of Table 3 (``classifier`` ``svm`` / ``nb``, ``features`` ``tc`` / ``nontc``)."""
        from exeplan.annotation.stage import DETECTORS, selftrained_detector_path

        known = [(c, f) for _, _, c, f in DETECTORS]
        if (classifier, features) not in known:
            raise ValueError(f"no detector {classifier}-{features}: Table 3's are "
                             + ", ".join(f"{c}-{f}" for c, f in known))
        return selftrained_detector_path(self.ws, classifier, features)

    def detectors(self) -> dict[tuple[str, str], Path]:
        """The four detectors of Table 3 by their column, ``("SVM", "TC") -> path``, in the table's order."""
        from exeplan.annotation.stage import DETECTORS

        return {(clf, space): self.detector(c, f) for clf, space, c, f in DETECTORS}

    def table3_report(self) -> Path:
        """The self-training report: Table 3 on the generated lab set, learning curves and the split."""
        from exeplan.annotation.stage import table3_report_path

        return table3_report_path(self.ws)

    def planner_detector(self) -> Path:
        """The planner's sub-goal detector."""
        return self.ws.models / "detector.json"

    def mln_weights(self) -> Path:
        """The MLN weights the structural SVM learned."""
        return self.ws.models / "mln_weights.json"

    def knowledge(self) -> Path:
        """The knowledge base learned from the MES-level answers."""
        return self.ws.models / "knowledge.json"

    def training_report(self) -> Path:
        """What the train stage reports about its fits (``models/training.json``)."""
        return self.ws.models / "training.json"

    def planner_models(self) -> list[Path]:
        """What the train stage writes for the planner: detector, MLN weights, knowledge base."""
        return [self.planner_detector(), self.mln_weights(), self.knowledge()]

    # --- lab sets, plans and reports --------------------------------------------------------------

    def lab_sets(self) -> tuple[LabSet, ...]:
        """The volunteers' lab set (written blind; the default, DESIGN 10) and the generated one beside it."""
        reports = self.ws.reports
        generated = reports / "generated_lab"
        return (LabSet(DEFAULT_LAB, self.volunteers_lab(), reports, reports / "tables.json",
                       reports / "intervals.json"),
                LabSet("generated", self.generated_lab(), generated, reports / "tables_generated_lab.json",
                       generated / "intervals.json"))

    def lab(self, name: str = DEFAULT_LAB) -> LabSet:
        """The lab set called ``name``."""
        for lab in self.lab_sets():
            if lab.name == name:
                return lab
        raise ValueError(f"no lab set {name!r}: the lab sets are "
                         + ", ".join(lab.name for lab in self.lab_sets()))

    def tables(self, lab: str = DEFAULT_LAB) -> Path:
        """A lab set's ``tables.json`` (DESIGN 5.2)."""
        return self.lab(lab).tables

    def intervals(self, lab: str = DEFAULT_LAB) -> Path:
        """A lab set's ``intervals.json``: the intervals keyed by :func:`exeplan.metrics.metric_name`, and
        the numbers beyond the paper (:func:`exeplan.evaluation.tables_md.intervals_json`)."""
        return self.lab(lab).intervals

    def plans(self, method: str, lab: str = DEFAULT_LAB) -> Path:
        """The plans ``method`` made for the lab set ``lab``."""
        return self.lab(lab).plans(method)

    def sims(self, method: str, lab: str = DEFAULT_LAB) -> Path:
        """The MuJoCo results of ``method``'s plans for the lab set ``lab``."""
        return self.lab(lab).sims(method)

    def all_plans(self) -> list[Path]:
        """Every plans file of the plan stage (each lab set, each method)."""
        return [lab.plans(m) for lab in self.lab_sets() for m in PLANNED]

    def all_sims(self) -> list[Path]:
        """Every results file of the simulate stage (each lab set, each method run in MuJoCo)."""
        return [lab.sims(m) for lab in self.lab_sets() for m in METHODS]

    def tables_md(self) -> Path:
        """The report beside the paper's numbers."""
        return self.ws.reports / "tables.md"

    def fig7(self) -> Path:
        """Fig. 7: the SVM-TC detector's top features per label."""
        return self.ws.reports / "fig7_top_features.png"

    def learning_curves(self) -> Path:
        """The self-training learning curves of the four detectors."""
        return self.ws.reports / "selftrain_learning_curve.png"

    def confusion(self) -> Path:
        """The task confusion matrices of the planning methods."""
        return self.ws.reports / "confusion_tasks.png"

    def figures(self) -> list[Path]:
        """The figures the report stage draws (Fig. 9 is the train stage's: :meth:`fig9`)."""
        return [self.fig7(), self.learning_curves(), self.confusion()]

    def fig9(self) -> Path:
        """The MLN weights' figure the train stage draws."""
        return self.ws.reports / "fig9_mln_weights.png"

    def selftrain_modes(self) -> Path:
        """What ``exeplan annotate selftrain --compare`` reports (the three modes of Algorithm 1 side by side)."""
        return self.ws.reports / "annotation_selftrain_modes.json"

    def annotation_evaluation(self) -> Path:
        """What ``exeplan annotate evaluate`` reports."""
        return self.ws.reports / "annotation_evaluation.json"

    # --- the stage graph's names --------------------------------------------------------------------

    def paths(self, name: str) -> list[Path]:
        """The files of the artefact ``name`` of the stage graph (:data:`ARTIFACTS`)."""
        if name not in ARTIFACTS:
            raise KeyError(f"no artefact {name!r}; the artefacts are {', '.join(ARTIFACTS)}")
        return ARTIFACTS[name](self)


def _one(get: Callable[[Artifacts], Path]) -> Callable[[Artifacts], list[Path]]:
    return lambda a: [get(a)]


#: The artefacts the stages read and write, by the names :mod:`exeplan.pipeline.stages` declares them with.
ARTIFACTS: dict[str, Callable[[Artifacts], list[Path]]] = {
    "volunteers lab": _one(Artifacts.volunteers_lab),
    "crowd batches": Artifacts.crowd_batches,
    "crowd manifest": _one(Artifacts.crowd_manifest),
    "crowd gold": lambda a: [a.gold_units(), a.gold_instructions()],
    "generated lab": _one(Artifacts.generated_lab),
    "store": _one(Artifacts.store_instructions),
    "parse cache": _one(Artifacts.parse_cache),
    "detectors": lambda a: list(a.detectors().values()),
    "table3 report": _one(Artifacts.table3_report),
    "planner models": Artifacts.planner_models,
    "plans": Artifacts.all_plans,
    "sims": Artifacts.all_sims,
    "tables": lambda a: [lab.tables for lab in a.lab_sets()] + [a.tables_md()],
    "intervals": lambda a: [lab.intervals for lab in a.lab_sets()],
    "figures": Artifacts.figures,
}
