"""Crowd labelling of units: the annotation HIT, simulated workers, aggregation and agreement.

The annotation HIT shows one unit (the clause highlighted in its sentence) and asks which step it
instructs: CleanSpot, DrillHole, InstallScrew or Other (3-5 workers per unit). Its design is written
like the collection HITs, with their machinery (:mod:`exeplan.collection.hits`: ``template.html``,
``batch_input.csv``, ``questions/*.xml``, ``hit.json``) into ``WORKSPACE/hits/label/``.

The simulated crowd answers with per-worker confusion matrices: a worker has an accuracy drawn from a
Beta distribution, confuses a sub-goal mostly with ``Other`` (the distractor sentences) and ``Other``
with the keyword's sub-goal; a few spammers answer uniformly at random. Answers are aggregated with
crowd-kit (``MajorityVote``, ``DawidSkene``); agreement is Krippendorff's alpha (nominal, crowd-kit's
``alpha_krippendorff``) and each worker's accuracy against the aggregate.

Examples
--------
>>> answers = pd.DataFrame({"task": ["u1"] * 3 + ["u2"] * 3, "worker": ["a", "b", "c"] * 2,
...                         "label": ["DrillHole", "DrillHole", "Other", "Other", "Other", "Other"]})
>>> aggregate(answers, "mv").to_dict()
{'u1': 'DrillHole', 'u2': 'Other'}
>>> round(agreement(answers)["alpha"], 3)
0.375
"""

from __future__ import annotations

import html
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from exeplan.annotation.parsing import Unit
from exeplan.collection.hits import HitDesign, write_design
from exeplan.vocabulary import LABELS, OTHER

LABEL_DESCRIPTIONS: dict[str, str] = {
    "CleanSpot": "CleanSpot: tells the robot to clean a spot (sweep, wipe, blow or remove dust/chips)",
    "DrillHole": "DrillHole: tells the robot to drill a hole",
    "InstallScrew": "InstallScrew: tells the robot to install a screw",
    "Other": "Other: no step for the robot (a remark, a question, a tool mentioned in another role, "
             "a negation such as \"don't clean it\")",
}

_LABEL_FORM = """\
<crowd-form answer-format="flatten-objects">
  <crowd-classifier name="label" categories="['CleanSpot', 'DrillHole', 'InstallScrew', 'Other']"
    header="Which robot step does the highlighted part instruct?">
    <classification-target>
      <p>${before}<mark><strong>${unit}</strong></mark>${after}</p>
    </classification-target>
    <full-instructions header="Labelling instructions">
      <p>A person instructed a robot arm that works on a board (center, upper-right and bottom-right
      spots) with a driller, a screwdriver and cleaning tools. Read the highlighted part of their sentence
      and choose the step it tells the robot to do.</p>
      <ul>{descriptions}</ul>
    </full-instructions>
    <short-instructions>
      <p>"<b>Then install a screw at the created hole</b>" is InstallScrew;
      "<b>First I will install a drill on your arm</b>" is Other (no screw is installed);
      "<b>Eh, the drill is missing</b>" is Other; "<b>Remove the dust in the middle</b>" is CleanSpot.</p>
    </short-instructions>
  </crowd-classifier>
</crowd-form>
"""


def label_design(units: Sequence[Unit], sentences: Mapping[tuple[str, int], str] | None = None,
                 reward: str = "0.02", workers_per_unit: int = 3) -> HitDesign:
    """The annotation HIT: one batch row per unit (``unit_key``, ``before``, ``unit``, ``after``).

    ``sentences`` maps ``(instruction_id, sentence_index)`` to the sentence text, so that the unit can be
    shown in its sentence; without it the unit is shown alone.
    """
    from exeplan.collection.hits import _page

    rows = []
    for u in units:
        sent = (sentences or {}).get((u.instruction_id, u.sentence_index), u.text)
        start = u.start if sent[u.start:u.start + len(u.text)] == u.text else 0
        before, after = (sent[:start], sent[start + len(u.text):]) if sent != u.text else ("", "")
        rows.append({"unit_key": u.key, "before": before, "unit": u.text, "after": after})
    desc = "".join(f"<li>{html.escape(d)}</li>" for d in LABEL_DESCRIPTIONS.values())
    template = _page("Label a robot instruction", _LABEL_FORM.replace("{descriptions}", desc))
    return HitDesign(name="label", title="Which robot step does this sentence part instruct?",
                     description="Read part of an instruction to a robot arm and choose the step it asks "
                                 "for: clean, drill, install a screw, or none.",
                     keywords="robot, instructions, classification, English", reward=reward,
                     template=template, rows=tuple(rows), max_assignments=workers_per_unit,
                     assignment_duration_s=300)


def write_label_hit(units: Sequence[Unit], out: str | Path, **kwargs: Any) -> list[Path]:
    """Write the annotation HIT's files into ``out/label/`` (the layout of the collection HITs:
    ``template.html``, ``batch_input.csv``, ``hit.json`` and one ``questions/<unit>.xml`` per row)."""
    return write_design(label_design(units, **kwargs), out)


# --- simulated labellers ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Labeller:
    """A simulated worker: ``confusion[i, j]`` = P(answers LABELS[j] | truth LABELS[i])."""

    worker_id: str
    confusion: np.ndarray
    is_spammer: bool = False


def sample_labellers(rng: np.random.Generator, n: int, spam_rate: float = 0.08,
                     accuracy: tuple[float, float] = (12.0, 2.0)) -> list[Labeller]:
    """``n`` workers with Beta(``accuracy``) accuracies (mean ~0.86); ``spam_rate`` answer at random."""
    k = len(LABELS)
    other = LABELS.index(OTHER)
    out = []
    for w in range(n):
        if rng.random() < spam_rate:
            out.append(Labeller(f"LW{w:04d}", np.full((k, k), 1.0 / k), True))
            continue
        acc = float(rng.beta(*accuracy))
        m = np.zeros((k, k))
        for i in range(k):
            m[i, i] = acc
            err = np.full(k, 1.0)
            err[i] = 0.0
            # Sub-goals are mostly mistaken for Other (and Other for a sub-goal): the keyword confusions.
            if i != other:
                err[other] = 3.0
            err /= err.sum()
            m[i] += (1 - acc) * err
        out.append(Labeller(f"LW{w:04d}", m, False))
    return out


def simulate_answers(unit_keys: Sequence[str], truth: Sequence[str], rng: np.random.Generator,
                     labellers: Sequence[Labeller] | None = None, per_unit: tuple[int, int] = (3, 5),
                     ) -> pd.DataFrame:
    """Answers ``(task, worker, label)`` of 3-5 simulated workers per unit."""
    labellers = list(labellers) if labellers is not None else sample_labellers(rng, 40)
    rows = []
    for key, t in zip(unit_keys, truth, strict=True):
        n = int(rng.integers(per_unit[0], per_unit[1] + 1))
        chosen = rng.choice(len(labellers), size=min(n, len(labellers)), replace=False)
        i = LABELS.index(t)
        for c in chosen:
            lab = labellers[int(c)]
            rows.append({"task": key, "worker": lab.worker_id,
                         "label": LABELS[int(rng.choice(len(LABELS), p=lab.confusion[i]))]})
    return pd.DataFrame(rows, columns=["task", "worker", "label"])


# --- aggregation and agreement ----------------------------------------------------------------------

def aggregate(answers: pd.DataFrame, method: str = "ds") -> pd.Series:
    """One label per task: ``"mv"`` (crowd-kit MajorityVote) or ``"ds"`` (DawidSkene, 100 EM rounds)."""
    from crowdkit.aggregation import DawidSkene, MajorityVote

    if method == "mv":
        agg = MajorityVote()
    elif method == "ds":
        agg = DawidSkene(n_iter=100)
    else:
        raise ValueError(f"method must be 'mv' or 'ds', not {method!r}")
    with warnings.catch_warnings():
        # crowd-kit 1.4 uses pandas keywords that pandas 3 deprecates; the results are unaffected.
        warnings.simplefilter("ignore", category=FutureWarning)
        warnings.simplefilter("ignore", category=DeprecationWarning)
        out = agg.fit_predict(answers[["task", "worker", "label"]])
    return out.astype(object).rename("label")


def agreement(answers: pd.DataFrame, aggregated: pd.Series | None = None) -> dict[str, Any]:
    """Krippendorff's alpha (nominal) and each worker's accuracy against the aggregate.

    Returns ``{"alpha": float, "worker_accuracy": {worker: accuracy}, "n_answers": int, "n_tasks": int}``.
    """
    from crowdkit.metrics.data import alpha_krippendorff

    agg = aggregated if aggregated is not None else aggregate(answers, "mv")
    ref = answers["task"].map(agg)
    correct = (answers["label"] == ref).groupby(answers["worker"]).mean()
    return {"alpha": float(alpha_krippendorff(answers[["task", "worker", "label"]])),
            "worker_accuracy": {str(k): float(v) for k, v in correct.sort_index().items()},
            "n_answers": len(answers), "n_tasks": int(answers["task"].nunique())}


def crowd_label_report(answers: pd.DataFrame, truth: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Aggregates with both methods, agreement, and (if ``truth`` is known) each method's accuracy."""
    report: dict[str, Any] = {}
    for method in ("mv", "ds"):
        agg = aggregate(answers, method)
        entry: dict[str, Any] = {"labels": agg}
        if truth is not None:
            keys = [k for k in agg.index if k in truth]
            entry["accuracy"] = float(np.mean([agg[k] == truth[k] for k in keys])) if keys else float("nan")
        report[method] = entry
    report["agreement"] = agreement(answers, report["ds"]["labels"])
    return report
