"""Agreement of two independent readings of the volunteers' gold (the writer's and a second reader's).

Reported in the data card and recomputed by the tests from ``annotations.jsonl``:

- exact match of the sub-goal sequences (and of the task, the MES sets, the goals, the whole gold);
- Krippendorff's alpha (nominal, crowd-kit's ``alpha_krippendorff``) over three kinds of units: the task of
  each instruction; each instruction x formula of Table 1 (present or not: sub-goals and transitions); each
  instruction x (sub-goal, MES type) that either reading fills (the set of values, or none).

Examples
--------
>>> a = {"task": "drill", "subgoals": ["DrillHole"], "mes": [["DrillHole", "loc", "center"]],
...      "goal": {"spots": {"center": {"hole": True}}}}
>>> b = {**a, "mes": []}
>>> r = agreement([("x", a, a), ("y", a, b)])
>>> r["subgoal_sequence_exact"], r["mes_exact"]
(1.0, 0.5)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from exeplan.vocabulary import FORMULAS, formulas_of

Reading = Mapping[str, Any]


def canonical(gold: Reading) -> dict[str, Any]:
    """A gold in one spelling: MES as sorted unique triples, goal states sorted, so equal golds compare equal."""
    goal = (gold.get("goal") or {}).get("spots", {})
    return {"task": gold["task"], "subgoals": list(gold.get("subgoals", [])),
            "mes": sorted({tuple(t) for t in gold.get("mes", [])}),
            "goal": {"spots": {s: dict(sorted(v.items())) for s, v in sorted(goal.items()) if v}}}


def differences(first: Reading, second: Reading) -> list[str]:
    """The fields in which two readings differ (``task``, ``subgoals``, ``mes``, ``goal``)."""
    a, b = canonical(first), canonical(second)
    return [k for k in ("task", "subgoals", "mes", "goal") if a[k] != b[k]]


def _alpha(rows: list[dict[str, Any]]) -> float:
    from crowdkit.metrics.data import alpha_krippendorff

    return float(alpha_krippendorff(pd.DataFrame.from_records(rows, columns=["task", "worker", "label"])))


def agreement(pairs: Sequence[tuple[str, Reading, Reading]]) -> dict[str, Any]:
    """Agreement of ``(id, first reading, second reading)`` pairs; see the module docstring."""
    n = len(pairs)
    diffs = [differences(a, b) for _, a, b in pairs]
    task_rows, formula_rows, mes_rows = [], [], []
    for pid, *readings in pairs:
        cans = [canonical(r) for r in readings]
        keys = {(t[0], t[1]) for c in cans for t in c["mes"]}
        for worker, c in zip(("first", "second"), cans, strict=True):
            task_rows.append({"task": pid, "worker": worker, "label": c["task"]})
            present = set(formulas_of(c["subgoals"]))
            formula_rows += [{"task": f"{pid}/{f}", "worker": worker, "label": f in present} for f in FORMULAS]
            for sg, kind in sorted(keys):
                values = ",".join(sorted(t[2] for t in c["mes"] if (t[0], t[1]) == (sg, kind))) or "none"
                mes_rows.append({"task": f"{pid}/{sg}/{kind}", "worker": worker, "label": values})
    exact = {f"{k}_exact": sum(k not in d for d in diffs) / n for k in ("task", "mes", "goal")}
    return {
        "n": n,
        "subgoal_sequence_exact": sum("subgoals" not in d for d in diffs) / n,
        **exact,
        "gold_exact": sum(not d for d in diffs) / n,
        "alpha_task": _alpha(task_rows),
        "alpha_formulas": _alpha(formula_rows),
        "alpha_mes": _alpha(mes_rows) if mes_rows else 1.0,
    }


__all__ = ["agreement", "canonical", "differences"]
