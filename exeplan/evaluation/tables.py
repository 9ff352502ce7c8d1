"""The report stage's numbers: ``tables.json`` of one lab set, its intervals and the numbers beyond the paper.

:func:`build_tables` reads the lab set's gold, the plans of every method and the simulation's results,
puts the four self-trained detectors through the planner's disambiguation (:func:`detected_formulas`, the
same Table 3 ``exeplan annotate evaluate`` reports), and bootstraps every cell's 95% interval (BCa,
Wilson at 0 or 1).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from exeplan.evaluation.evaluate import Gold, goal_met, parse_gold, reaches_goal
from exeplan.metrics import (
    Trials,
    bootstrap_ci,
    detection_from_counts,
    formula_detection,
    identification_from_counts,
    mes_from_counts,
    metric_name,
)
from exeplan.pipeline.artifacts import Artifacts, LabSet
from exeplan.pipeline.config import BASELINE, METHODS, PLANNED, ReproduceConfig
from exeplan.plans import Plan
from exeplan.vocabulary import FORMULAS, LABELS, TASKS
from exeplan.workspace import Workspace
from exeplan.world import World


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The records of a JSON Lines file (blank lines skipped)."""
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _round(tree: Any, digits: int = 4) -> Any:
    if isinstance(tree, dict):
        return {k: _round(v, digits) for k, v in tree.items()}
    if isinstance(tree, float):
        return round(tree, digits)
    return tree


def _indicators(rows: Sequence[Any], values: Sequence[str]) -> np.ndarray:
    """``(n, len(values))`` 0/1 matrix: row ``i`` marks the values in ``rows[i]`` (a set, or one value)."""
    out = np.zeros((len(rows), len(values)), dtype=np.int64)
    for i, row in enumerate(rows):
        have = set(row) if isinstance(row, list | tuple | set | frozenset) else {row}
        for j, v in enumerate(values):
            out[i, j] = v in have
    return out


@dataclass(frozen=True)
class _Counts:
    """Per instruction (rows), the 0/1 and count columns the tables' cells sum; see :meth:`_Evidence._counts`."""

    gold_formulas: np.ndarray  # (n, formulas)
    detected: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]  # column -> (predicted, right) (n, formulas)
    unchecked: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]
    gold_tasks: np.ndarray  # (n, tasks)
    tasks: dict[str, tuple[np.ndarray, np.ndarray]]  # method -> (predicted, right) (n, tasks)
    gold_formula_tasks: tuple[np.ndarray, np.ndarray]
    mes: dict[str, tuple[np.ndarray, ...]]  # method -> (right, extracted, stated MES, executable), (n, tasks)
    executable: dict[str, np.ndarray]  # method -> (n,) bool

    @classmethod
    def of(cls, ev: _Evidence) -> _Counts:
        gold_f = _indicators([list(g.formulas) for g in ev.golds], FORMULAS)
        gold_t = _indicators([g.task for g in ev.golds], TASKS)

        def detection(columns: Mapping[tuple[str, str], list[tuple[str, ...]]]
                      ) -> dict[tuple[str, str], tuple[np.ndarray, np.ndarray]]:
            out = {}
            for column, detected in columns.items():
                pred = _indicators([list(d) for d in detected], FORMULAS)
                out[column] = (pred, pred & gold_f)
            return out

        def identification(predicted: Sequence[str | None]) -> tuple[np.ndarray, np.ndarray]:
            pred = _indicators(list(predicted), TASKS)
            return pred, pred & gold_t

        mes: dict[str, tuple[np.ndarray, ...]] = {}
        for m in PLANNED:
            per = np.zeros((len(ev.golds), 4), dtype=np.int64)  # right, extracted, stated, executable
            for i, (g, p) in enumerate(zip(ev.golds, ev.plans[m], strict=True)):
                gm, pm = {tuple(x) for x in g.mes}, {tuple(x) for x in p.mentioned_mes}
                per[i] = (len(gm & pm), len(pm), len(gm), bool(p.executable))
            mes[m] = tuple(gold_t * per[:, k:k + 1] for k in range(4))
        return cls(gold_f, detection(ev.detected), detection(ev.unchecked), gold_t,
                   {m: identification([p.task for p in ev.plans[m]]) for m in PLANNED},
                   identification(ev.gold_formula_tasks), mes,
                   {m: np.array([p.executable for p in ev.plans[m]], dtype=bool) for m in PLANNED})


@dataclass(frozen=True)
class _Evidence:
    """Per lab instruction, what every number of the tables is computed from (for the bootstrap)."""

    golds: list[Gold]
    detected: dict[tuple[str, str], list[tuple[str, ...]]]  # Table 3 column -> formulas per instruction
    unchecked: dict[tuple[str, str], list[tuple[str, ...]]]  # the same without the planner's keyword checks
    plans: dict[str, list[Plan]]
    validated: dict[str, list[bool]]
    gold_formula_tasks: list[str | None]  # the MLN's task for each instruction's *gold* formulas
    kinds: list[str | None]  # the kind of writer of each instruction (None on the generated lab set)

    def tables(self, idx: Sequence[int]) -> dict[str, Any]:
        c = self._counts()
        w = np.bincount(np.asarray(idx, dtype=np.intp), minlength=len(self.golds))  # draws per instruction
        n_gold = w @ c.gold_formulas
        t3: dict[str, Any] = {"SVM": {}, "NB": {}}
        for (clf, space), (pred, hit) in c.detected.items():
            t3.setdefault(clf, {})[space] = detection_from_counts(n_gold, w @ pred, w @ hit)
        t4: dict[str, Any] = {}
        t5: dict[str, Any] = {}
        execut: dict[str, float] = {}
        gold_tasks = w @ c.gold_tasks
        for m in PLANNED:
            pred, hit = c.tasks[m]
            t4[m] = identification_from_counts(w @ hit, w @ pred, gold_tasks)
            t5[m] = mes_from_counts(*(w @ x for x in c.mes[m]), gold_tasks)
            execut[m] = float(np.mean(c.executable[m][idx])) if len(idx) else 0.0
        return {"table3": t3, "table4": t4, "table5": t5, "executability": execut}

    def _counts(self) -> _Counts:
        """Per instruction, the indicators every count of :meth:`tables` and :meth:`beyond` sums (computed
        once: a resample's count is then one weighted sum, the same integers as counting the drawn
        instructions one by one, so the same numbers as :func:`~exeplan.metrics.formula_detection` and the
        other metrics give)."""
        cache = self.__dict__.setdefault("_count_cache", {})
        if "counts" not in cache:
            cache["counts"] = _Counts.of(self)
        return cache["counts"]

    def counts(self) -> dict[str, str]:
        """Per table cell, the counts behind it (``"4 of 8 detections"``), for the report's explanations."""
        out: dict[str, str] = {}
        gold_f = [set(g.formulas) for g in self.golds]
        for (clf, space), detected in self.detected.items():
            det = [set(d) for d in detected]
            for f in {f for s in gold_f + det for f in s}:
                hit = sum(f in g and f in d for g, d in zip(gold_f, det, strict=True))
                out[f"table3.{clf}.{space}.{f}.precision"] = f"{hit} of {sum(f in d for d in det)} detections right"
                out[f"table3.{clf}.{space}.{f}.recall"] = f"{hit} of {sum(f in g for g in gold_f)} instructions found"
        for m in PLANNED:
            plans = self.plans[m]
            for t in TASKS:
                hit = sum(g.task == t and p.task == t for g, p in zip(self.golds, plans, strict=True))
                out[f"table4.{m}.{t}.precision"] = f"{hit} of {sum(p.task == t for p in plans)} plans right"
                out[f"table4.{m}.{t}.recall"] = f"{hit} of {sum(g.task == t for g in self.golds)} found"
                pairs = [(g, p) for g, p in zip(self.golds, plans, strict=True) if g.task == t]
                right = sum(len(g.mes & {tuple(x) for x in p.mentioned_mes}) for g, p in pairs)
                out[f"table5.{m}.{t}.mes_precision"] = (f"{right} of {sum(len(p.mentioned_mes) for _, p in pairs)} "
                                                         "extracted MES right")
                out[f"table5.{m}.{t}.mes_recall"] = f"{right} of {sum(len(g.mes) for g, _ in pairs)} stated MES found"
                out[f"table5.{m}.{t}.executable_proportion"] = (f"{sum(p.executable for _, p in pairs)} of "
                                                                 f"{len(pairs)} plans executable")
            out[f"executability.{m}"] = f"{sum(p.executable for p in plans)} of {len(plans)} plans executable"
        return out

    def trials(self) -> tuple[Trials, Trials]:
        """The ``(successes, trials)`` of every proportion among the numbers of :meth:`tables` and of
        :meth:`beyond`, on the whole lab set, as :func:`exeplan.metrics.bootstrap_ci` reads them (a cell
        at 0 or 1 gets the Wilson interval). An ``Average`` pools its defined cells: it is 0 or 1 only when
        every one of them is, and then it is the pooled share."""
        tables: dict[tuple[str, ...], tuple[int, int]] = {}
        beyond: dict[tuple[str, ...], tuple[int, int]] = {}
        gold_f = [set(g.formulas) for g in self.golds]

        def detection(out: dict[tuple[str, ...], tuple[int, int]], prefix: tuple[str, ...] | None,
                      detected: Sequence[Sequence[str]], average: tuple[str, ...]) -> None:
            det = [set(d) for d in detected]
            pooled = {"precision": [0, 0], "recall": [0, 0]}
            for f in {f for s in gold_f + det for f in s}:
                hit = sum(f in g and f in d for g, d in zip(gold_f, det, strict=True))
                for key, n in (("precision", sum(f in d for d in det)), ("recall", sum(f in g for g in gold_f))):
                    if n:
                        if prefix is not None:
                            out[(*prefix, f, key)] = (hit, n)
                        pooled[key][0] += hit
                        pooled[key][1] += n
            for key, (k, n) in pooled.items():
                out[(*average, key)] = (k, n)

        def identification(out: dict[tuple[str, ...], tuple[int, int]], prefix: tuple[str, ...] | None,
                           predicted: Sequence[str | None], average: tuple[str, ...]) -> None:
            pooled = {"precision": [0, 0], "recall": [0, 0]}
            for t in TASKS:
                hit = sum(g.task == t and p == t for g, p in zip(self.golds, predicted, strict=True))
                for key, n in (("precision", sum(p == t for p in predicted)),
                               ("recall", sum(g.task == t for g in self.golds))):
                    if prefix is not None:
                        out[(*prefix, t, key)] = (hit, n)
                    pooled[key][0] += hit
                    pooled[key][1] += n
            for key, (k, n) in pooled.items():
                out[(*average, key)] = (k, n)

        for (clf, space), detected in self.detected.items():
            detection(tables, ("table3", clf, space), detected, ("table3", clf, space, "Average"))
        for (clf, space), detected in self.unchecked.items():
            detection(beyond, None, detected, ("table3_without_checks", f"{clf} {space}"))
        identification(beyond, None, self.gold_formula_tasks, ("gold_formulas",))
        n = len(self.golds)
        for m in PLANNED:
            plans = self.plans[m]
            identification(tables, ("table4", m), [p.task for p in plans], ("table4", m, "Average"))
            pooled: dict[str, list[int]] = {}
            for t in TASKS:
                pairs = [(g, p) for g, p in zip(self.golds, plans, strict=True) if g.task == t]
                right = sum(len(g.mes & {tuple(x) for x in p.mentioned_mes}) for g, p in pairs)
                for key, k, of in (("mes_precision", right, sum(len(p.mentioned_mes) for _, p in pairs)),
                                   ("mes_recall", right, sum(len(g.mes) for g, _ in pairs)),
                                   ("executable_proportion", sum(bool(p.executable) for _, p in pairs), len(pairs))):
                    tables[("table5", m, t, key)] = (k, of)
                    pooled.setdefault(key, [0, 0])
                    pooled[key][0] += k
                    pooled[key][1] += of
            for key, (k, of) in pooled.items():
                tables[("table5", m, "Average", key)] = (k, of)
            tables[("executability", m)] = (sum(bool(p.executable) for p in plans), n)
            correct, exact = self._per_instruction(m)
            beyond[(m, "executable_and_correct")] = (int(correct.sum()), n)
            beyond[(m, "exact_subgoal_sequence")] = (int(exact.sum()), n)
            if self.validated.get(m):
                beyond[(m, "validated_proportion")] = (sum(self.validated[m]), n)
        return tables, beyond

    def beyond(self, idx: Sequence[int]) -> dict[str, Any]:
        """Numbers beyond the paper: correct executable plans, exact sub-goal sequences, the validated proportion."""
        out: dict[str, Any] = {}
        for m in PLANNED:
            out[m] = self._outcomes(m, idx)
        # Table 3's averages without the planner's keyword checks: what the detectors themselves contribute.
        c = self._counts()
        w = np.bincount(np.asarray(idx, dtype=np.intp), minlength=len(self.golds))
        n_gold = w @ c.gold_formulas
        out["table3_without_checks"] = {f"{clf} {space}": detection_from_counts(n_gold, w @ pred, w @ hit)["Average"]
                                        for (clf, space), (pred, hit) in c.unchecked.items()}
        # Plan identification with the gold sub-goals: what the MLN weights can reach from formulas alone
        # (some sub-goal sequences fit two tasks: "drill, then clean" is a drill task for most workers).
        pred, hit = c.gold_formula_tasks
        out["gold_formulas"] = identification_from_counts(w @ hit, w @ pred, w @ c.gold_tasks)["Average"]
        return out

    def _outcomes(self, method: str, idx: Sequence[int]) -> dict[str, Any]:
        """The share of ``method``'s plans that are executable and reach the gold goal, whose sub-goals are the
        gold's in order, and that the simulation validated."""
        correct, exact = self._per_instruction(method)
        return {
            "executable_and_correct": float(np.mean(correct[idx])),
            "exact_subgoal_sequence": float(np.mean(exact[idx])),
            "validated_proportion": float(np.mean(np.asarray(self.validated[method], dtype=bool)[idx]))
            if self.validated.get(method) else None,
        }

    def _per_instruction(self, method: str) -> tuple[np.ndarray, np.ndarray]:
        """Per instruction, whether ``method``'s plan is executable and reaches the gold goal, and whether its
        sub-goals are the gold's: computed once, then indexed by every resample (the goal check replays the
        plan in a world, which each of the thousand resamples used to redo for every instruction drawn)."""
        cache = self.__dict__.setdefault("_outcome_cache", {})
        if method not in cache:
            pairs = list(zip(self.plans[method], self.golds, strict=True))
            cache[method] = (np.array([bool(p.executable and reaches_goal(p, g)) for p, g in pairs], dtype=bool),
                             np.array([tuple(p.subgoals) == g.subgoals for p, g in pairs], dtype=bool))
        return cache[method]

    def by_kind(self) -> dict[str, dict[str, Any]]:
        """Per kind of writer: how many instructions, and for each method its plans' outcomes, executable share
        and formula detection (averages)."""
        out: dict[str, dict[str, Any]] = {}
        for kind in sorted({k for k in self.kinds if k is not None}):
            idx = [i for i, k in enumerate(self.kinds) if k == kind]
            row: dict[str, Any] = {"n": len(idx)}
            for m in PLANNED:
                plans = [self.plans[m][i] for i in idx]
                row[m] = {**self._outcomes(m, idx),
                          "executable": float(np.mean([p.executable for p in plans])),
                          "formulas": formula_detection([self.golds[i].formulas for i in idx],
                                                        [p.formulas for p in plans])["Average"]}
            out[kind] = row
        return out


Formulas = dict[tuple[str, str], list[tuple[str, ...]]]


def detected_formulas(golds: Sequence[Gold], parser: Any, detectors: Mapping[tuple[str, str], Any]
                      ) -> tuple[Formulas, Formulas]:
    """Per detector (its Table 3 column) and instruction, the formulas the planner finds with its labels,
    and the same without the planner's keyword checks.

    Parameters
    ----------
    golds : sequence of Gold
        The lab set's instructions with their gold.
    parser : Parser
        The parser (its cache makes a second lab set cheap).
    detectors : mapping
        ``(classifier name, feature space name) -> SubgoalDetector``, in the table's order.

    Returns
    -------
    detected, unchecked : dict
        ``(classifier, space) -> [formulas per instruction]``.
    """
    from exeplan.planning.normaliser import planner_normaliser
    from exeplan.planning.planner import disambiguate

    # Table 3 reads the instructions as the planner does (normalised), whichever detector labels them.
    normalise = planner_normaliser()
    parsed = parser.parse_instructions([normalise(g.text) for g in golds], ids=[g.id for g in golds])
    detected: Formulas = {}
    unchecked: Formulas = {}
    # Disambiguation (order cues, negation) is the planner's, whichever detector labels the units;
    # and the step resolver, with each instruction's world.
    worlds = [g.world for g in golds]
    for column, det in detectors.items():
        detected[column] = [s.formulas for s in disambiguate(det, parsed, parser, worlds=worlds)]
        unchecked[column] = [s.formulas for s in disambiguate(det, parsed, parser, keyword_check=False,
                                                              worlds=worlds)]
    return detected, unchecked


def read_golds(path: Path) -> tuple[list[dict[str, Any]], list[Gold]]:
    """A lab set's records and their gold (an error names the file and line)."""
    records = read_jsonl(path)
    return records, [parse_gold(r, f"{path}:{i}") for i, r in enumerate(records, 1)]


def load_detectors(ws: Workspace) -> dict[tuple[str, str], Any]:
    """The four self-trained detectors of Table 3 by their column, in the table's order."""
    from exeplan.annotation.detector import SubgoalDetector

    return {column: SubgoalDetector.load(path) for column, path in Artifacts(ws).detectors().items()}


def _validated(lab: LabSet, plans: Mapping[str, list[Plan]], golds: Sequence[Gold]) -> dict[str, list[bool]]:
    """Per method run in MuJoCo, whether each plan is executable, succeeded and reached the gold goal."""
    validated: dict[str, list[bool]] = {}
    for m in METHODS:
        sim = lab.sims(m)
        if sim.exists():
            by_id = {r["id"]: r for r in read_jsonl(sim)}
            validated[m] = [bool(p.executable and by_id.get(p.id, {}).get("success")
                                 and _final_reaches(by_id[p.id].get("final_world"), g))
                            for p, g in zip(plans[m], golds, strict=True)]
    return validated


def _evidence(ws: Workspace, parser: Any, lab: LabSet) -> _Evidence:
    from exeplan.collection.volunteers import writer_kinds
    from exeplan.planning.mln import load_weights, phi

    records, golds = read_golds(lab.gold)
    kind_of = writer_kinds()
    kinds = [kind_of.get(str(r["writer"])) if "writer" in r else None for r in records]
    detected, unchecked = detected_formulas(golds, parser, load_detectors(ws))
    plans = {m: [Plan.from_json(d) for d in read_jsonl(lab.plans(m))] for m in PLANNED}
    # The practitioner's baseline: its own clauses and labels, in mention order (no disambiguation).
    detected[(BASELINE, "words+chars")] = [p.formulas for p in plans[BASELINE]]
    validated = _validated(lab, plans, golds)
    weights = load_weights(Artifacts(ws).mln_weights())
    gold_tasks = [weights.task_of(phi(g.formulas)) if g.formulas else None for g in golds]
    return _Evidence(golds, detected, unchecked, plans, validated, gold_tasks, kinds)


def _final_reaches(final_world: Mapping[str, Any] | None, gold: Gold) -> bool:
    """Whether the world the simulation read back has the gold goal."""
    return bool(final_world) and goal_met(World.from_json(final_world), gold)


def build_tables(ws: Workspace, parser: Any, config: ReproduceConfig, lab: LabSet,
                 corpus_checks: bool = False, *, jobs: int | None = 1,
                 progress: bool = False) -> tuple[dict[str, Any], dict[str, Any]]:
    """``tables.json`` (DESIGN 5.2, rounded to 4 places, naming its lab set) and the extras: intervals,
    beyond-paper numbers, per kind of writer. ``corpus_checks`` adds what does not depend on the lab set
    (Table 3 on the crowd's held-out instructions, false detections on HuRIC), once per run. The bootstrap
    resamples (what dominates) are spread over ``jobs`` processes, the same intervals for any number;
    ``progress`` shows a bar of them."""
    from exeplan.parallel import progress as bar_of

    ev = _evidence(ws, parser, lab)
    n = len(ev.golds)
    everything = np.arange(n)
    tables = {**_round(ev.tables(everything)), "lab": {"name": lab.name, "n": n}}
    from exeplan.evaluation.tables_md import ordering_differences

    def tables_and_orderings(idx: np.ndarray) -> dict[str, Any]:
        # One pass per resample: the orderings' differences are paired with the tables they come from.
        t = ev.tables(idx)
        return {"tables": t, "orderings": ordering_differences(t)}

    rng = np.random.default_rng(config.seed)
    table_trials, beyond_trials = ev.trials()
    # Each bootstrap_ci computes its resamples and then its n jackknife samples (BCa's acceleration).
    with bar_of(2 * (config.bootstrap + n), f"report {lab.name}", enabled=progress, unit="resample") as bar:
        both_ci = bootstrap_ci(n, tables_and_orderings, rng=rng, n_resamples=config.bootstrap, jobs=jobs,
                               progress=bar, trials={("tables", *p): v for p, v in table_trials.items()})
        beyond_ci = bootstrap_ci(n, ev.beyond, rng=rng, n_resamples=config.bootstrap, jobs=jobs, progress=bar,
                                 trials=beyond_trials)
    ci = {p[1:]: v for p, v in both_ci.items() if p[0] == "tables"}
    ordering_ci = {p[1:]: v for p, v in both_ci.items() if p[0] == "orderings"}
    beyond = _round(ev.beyond(everything))
    confusion = {m: {"classes": list(TASKS), "gold": [g.task for g in ev.golds],
                     "predicted": [p.task for p in ev.plans[m]]} for m in PLANNED}
    extras = {"lab": lab.name, "n_lab_instructions": n,
              "intervals": {metric_name(p): [round(lo, 4), round(hi, 4)] for p, (lo, hi) in ci.items()},
              "beyond": beyond,
              "beyond_intervals": {metric_name(p): [round(lo, 4), round(hi, 4)] for p, (lo, hi) in beyond_ci.items()},
              "ordering_intervals": {name[0]: [round(lo, 4), round(hi, 4)] for name, (lo, hi) in ordering_ci.items()},
              "by_writer_kind": _round(ev.by_kind()),
              "confusion": confusion, "labels": list(LABELS), "counts": ev.counts()}
    if corpus_checks:
        from exeplan.evaluation.heldout import heldout_table3
        from exeplan.evaluation.out_of_domain import huric_false_detections

        extras["heldout_table3"] = heldout_table3(ws, parser, rng, n_resamples=config.bootstrap)
        extras["huric_detections"] = None if config.huric is None else huric_false_detections(ws, parser, config.huric)
    return tables, extras
