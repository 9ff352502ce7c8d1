"""The reports of ``exeplan reproduce``: ``tables.json``, ``tables.md`` beside the paper, the figures.

``tables.md`` shows every cell as ``ours [95% interval] (paper)``, and lists, one line each, the cells
where the paper's number lies outside our interval, with the reason such a cell differs.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from exeplan.evaluation.figures import confusion_counts, confusion_figure, learning_curve_figure, top_features_figure
from exeplan.evaluation.report import markdown_table
from exeplan.metrics import flatten, metric_name
from exeplan.paper import paper_value
from exeplan.vocabulary import LABELS, TASKS
from exeplan.workspace import Workspace, atomic_write_json, atomic_write_text

# Why a cell of ours can differ from the paper's, by side ("higher", "lower" or "*" for either): the most
# specific matching pattern of that side wins ("*" = any key).
_EXECUTABLE_HIGHER = ("every lab world has the tools and spot states its steps need once interpretation has filled the "
                      "MES and added the inferred steps, so no plan is blocked")
_EXECUTABLE_LOWER = ("a plan is executable only with a complete MES for every step and its hard preconditions met; "
                     "LI fills nothing, so only an instruction that states every step's spot, tool and actions (one "
                     "volunteer in twenty does) can be, and with 60 lab plans one plan moves the share by 0.017")
_LITERAL_EXECUTABLE_HIGHER = ("one volunteer in twenty states every step's spot, tool and actions, and LI executes "
                              "what such an instruction says; with 60 lab plans one plan moves the share by 0.017")
_WHY: tuple[tuple[str, tuple[str, ...], str], ...] = (
    ("lower", ("table3",), "the lab set is simulated from phrasings the crowd never used, not the paper's volunteers' "
                           "speech, and with few instructions per formula one error moves a cell by 0.1 or more"),
    ("lower", ("table3", "*", "*", "tran*"), "a transition is right only when both sub-goals and their order are: "
                                             "one spurious or missed sub-goal makes a wrong transition"),
    ("lower", ("table3", "*", "nonTC"), "keyword-only features take distractors ('the drill is missing') for "
                                        "sub-goals and miss paraphrases without a keyword"),
    ("higher", ("table3",), "the planner's consistency checks (distractor vetoes, keyword corrections, imperative step "
                            "verbs) fix most of the detector's slips before a formula is counted (see the averages "
                            "without the checks), and 60 lab instructions leave few chances to err"),
    ("*", ("table4", "literal"), "LI takes the last sub-goal's task ('drill -> clean' reads as clean), so its numbers "
                                 "follow how often our lab plans end in another task's sub-goal"),
    ("*", ("table4", "exeplan"), "exePlan's task comes from the learned MLN weights over the detected formulas, and "
                                 "some sub-goal sequences fit two tasks (see the bound with the gold sub-goals above)"),
    ("*", ("table5", "literal"), "LI's MES are literal keyword matches over our lab set's phrasings"),
    ("higher", ("table5", "exeplan"), "the lab phrasings' spots, tools and requirements are in the lexicon or among "
                                      "the variants learned from the crowd's MES answers"),
    ("lower", ("table5", "exeplan"), "exePlan's MES precision and recall depend on the lexicon covering the lab "
                                     "phrasings"),
    ("higher", ("table5", "*", "*", "executable_proportion"), _EXECUTABLE_HIGHER),
    ("lower", ("table5", "*", "*", "executable_proportion"), _EXECUTABLE_LOWER),
    ("higher", ("table5", "literal", "*", "executable_proportion"), _LITERAL_EXECUTABLE_HIGHER),
    ("higher", ("executability",), _EXECUTABLE_HIGHER),
    ("higher", ("executability", "literal"), _LITERAL_EXECUTABLE_HIGHER),
    ("lower", ("executability",), _EXECUTABLE_LOWER),
)


#: Reasons that hold on one lab set only; on that set they win over :data:`_WHY`'s of the same pattern.
_WHY_ON: dict[str, tuple[tuple[str, tuple[str, ...], str], ...]] = {
    "volunteers": (
        ("lower", ("table3",), "the volunteers wrote blind, in styles the simulated training crowd does not have "
                               "(fragments, shorthand, lists, corrections, goal statements, dictation): see the "
                               "table by kind of writer"),
        ("lower", ("table5", "exeplan"), "the volunteers describe, abbreviate and compose spots, tools and "
                                         "requirements in ways the lexicon does not cover"),
        ("lower", ("table5", "*", "*", "executable_proportion"), "a plan is executable only with a complete MES and "
                                                                 "its hard preconditions met; a missed or spurious "
                                                                 "sub-goal or an unresolved spot blocks it"),
        ("lower", ("executability",), "a plan is executable only with a complete MES and its hard preconditions met; "
                                      "a missed or spurious sub-goal or an unresolved spot blocks it"),
    ),
}


def _matches(pattern: tuple[str, ...], path: tuple[str, ...]) -> bool:
    return len(path) >= len(pattern) and all(
        p == "*" or p == k or (p.endswith("*") and k.startswith(p[:-1])) for p, k in zip(pattern, path, strict=False))


def _why(path: tuple[str, ...], side: str = "lower", lab: str | None = None) -> str:
    """The reason of the most specific pattern that matches ``path`` for a cell ``side`` of the paper's.

    >>> _why(("table3", "SVM", "TC", "tranCD", "precision")).startswith("a transition")
    True
    >>> _why(("table3", "SVM", "TC", "tranCD", "precision"), "higher").startswith("the planner's")
    True
    >>> _why(("executability", "literal"), "higher").startswith("one volunteer in twenty")
    True
    >>> _why(("table3", "SVM", "TC", "Average", "recall"), "lower", "volunteers").startswith("the volunteers wrote")
    True
    """
    rules = [(0, *r) for r in _WHY] + [(1, *r) for r in _WHY_ON.get(lab or "", ())]
    fitting = [(sum(p != "*" for p in pattern), len(pattern), own, reason) for own, s, pattern, reason in rules
               if s in (side, "*") and _matches(pattern, path)]
    return max(fitting)[3] if fitting else ""


def _ci_rows(intervals: Mapping[str, list[float]],
             prefix: tuple[str, ...]) -> dict[str, dict[str, tuple[float, float]]]:
    """Intervals of one table as ``{row: {column: (lo, hi)}}``."""
    out: dict[str, dict[str, tuple[float, float]]] = {}
    head = metric_name(prefix) + "."
    for name, (lo, hi) in intervals.items():
        if name.startswith(head):
            rest = name[len(head):].split(".")
            if len(rest) == 2:
                out.setdefault(rest[0], {})[rest[1]] = (lo, hi)
    return out


def _paper_rows(prefix: tuple[str, ...], rows: Mapping[str, Mapping[str, Any]]) -> dict[str, dict[str, Any]]:
    return {r: {c: paper_value((*prefix, r, c)) for c in cols} for r, cols in rows.items()}


def differences(tables: Mapping[str, Any], intervals: Mapping[str, list[float]],
                counts: Mapping[str, str] | None = None, lab: str | None = None) -> list[str]:
    """One line per cell whose paper value lies outside our 95% interval: the counts behind it and why."""
    lines = []
    for path, ours in flatten(tables).items():
        paper = paper_value(path)
        name = metric_name(path)
        ci = intervals.get(name)
        if paper is None or ci is None:
            continue
        lo, hi = ci
        if not lo - 1e-9 <= paper <= hi + 1e-9:
            behind = f" ({counts[name]})" if counts and name in counts else ""
            side = "higher" if ours > paper else "lower"
            lines.append(f"- `{name}`: ours {ours:.2f}{behind} [{lo:.2f}, {hi:.2f}] is {side} than the paper's "
                         f"{paper:.2f}: {_why(path, side, lab)}.")
    return lines


def _mean_pr(cells: Mapping[str, Any], p: str = "precision", r: str = "recall") -> float:
    return (float(cells[p]) + float(cells[r])) / 2


#: Why an ordering of the paper may not hold on the simulated lab set (by ordering name).
_ORDER_WHY: dict[str, str] = {
    "Table 3: TC above nonTC (SVM)": "the planner's keyword checks veto most of the distractors that keyword-only "
                                     "features take for sub-goals, so at the instruction level nonTC catches up "
                                     "(see the averages without the checks)",
    "Table 3: TC above nonTC (NB)": "Naive Bayes counts the TC space's many correlated features (keyword, its "
                                    "dependencies, the neighbouring sub-goals) as independent evidence, so on a "
                                    "short clause the neighbours' features can outvote the clause's own words; "
                                    "with keyword features alone it has less to over-count",
    "Table 3: SVM at least NB (TC)": "with few lab instructions per formula one error moves an average by 0.02",
    "Table 4: exePlan above LI": "",
    "Table 5: exePlan above LI (MES)": "",
    "Executable plans: LI at most 0.10, exePlan at least 0.95": "a plan is executable only with a complete MES "
                                                                "and its hard preconditions met",
}


#: The Table 3 orderings of the paper: (first, second) detector, the first expected above (or, for
#: "at least", not below) the second.
TABLE3_ORDERINGS: dict[str, tuple[str, str]] = {"Table 3: TC above nonTC (SVM)": ("SVM TC", "SVM nonTC"),
                                                "Table 3: TC above nonTC (NB)": ("NB TC", "NB nonTC"),
                                                "Table 3: SVM at least NB (TC)": ("SVM TC", "NB TC")}


def table3_values(averages: Mapping[str, Mapping[str, float]]) -> dict[str, tuple[float, float]]:
    """Each Table 3 ordering's two means of (precision, recall), from ``{"SVM TC": Average, ...}``."""
    return {name: (_mean_pr(averages[a]), _mean_pr(averages[b])) for name, (a, b) in TABLE3_ORDERINGS.items()}


def table3_differences(averages: Mapping[str, Mapping[str, float]]) -> dict[str, float]:
    """The Table 3 orderings as "first minus second" of the mean of precision and recall."""
    return {name: a - b for name, (a, b) in table3_values(averages).items()}


def _table3_averages(tables: Mapping[str, Any]) -> dict[str, Mapping[str, float]]:
    return {f"{clf} {space}": tables["table3"][clf][space]["Average"] for clf in ("SVM", "NB")
            for space in ("TC", "nonTC")}


def ordering_differences(tables: Mapping[str, Any]) -> dict[str, float]:
    """Each comparative ordering of the paper as "first minus second" (mean of precision and recall):
    positive when the paper's ordering holds. Bootstrapped on the same resamples for both columns,
    it gives a paired interval of the difference (``extras["ordering_intervals"]``)."""
    return {name: a - b for name, (a, b) in _ordering_values(tables).items()}


def _ordering_values(tables: Mapping[str, Any]) -> dict[str, tuple[float, float]]:
    """The two sides of each comparative ordering (Tables 3, 4 and 5)."""
    t4, t5 = tables["table4"], tables["table5"]
    values = table3_values(_table3_averages(tables))
    values["Table 4: exePlan above LI"] = (_mean_pr(t4["exeplan"]["Average"]), _mean_pr(t4["literal"]["Average"]))
    values["Table 5: exePlan above LI (MES)"] = (_mean_pr(t5["exeplan"]["Average"], "mes_precision", "mes_recall"),
                                                 _mean_pr(t5["literal"]["Average"], "mes_precision", "mes_recall"))
    return values


#: How a verdict of :func:`orderings` reads (None: both columns error-free).
VERDICTS: dict[bool | None, str] = {True: "holds", False: "does not hold", None: "tie (no errors)"}

#: The orderings that allow a tie ("at least"); the others need the first above the second.
_AT_LEAST = frozenset({"Table 3: SVM at least NB (TC)"})


def _verdicts(values: Mapping[str, tuple[float, float]],
              intervals: Mapping[str, Sequence[float]] | None) -> list[tuple[str, bool | None, str]]:
    """``(ordering, holds, numbers)`` for each ``ordering: (first, second)``; with the paired interval of
    the difference when ``intervals`` has it."""
    out: list[tuple[str, bool | None, str]] = []
    for name, (a, b) in values.items():
        d = a - b
        holds: bool | None = None if a == b == 1.0 else (d >= 0 if name in _AT_LEAST else d > 0)
        numbers = f"{a:.3f} vs {b:.3f}"
        iv = (intervals or {}).get(name)
        if iv is not None and holds is not None:
            lo, hi = iv
            noise = " (0 is inside: not distinguishable on this set)" if lo <= 0 <= hi else ""
            numbers += f"; difference {d:+.3f} [{lo:+.3f}, {hi:+.3f}]{noise}"
        out.append((name, holds, numbers))
    return out


def orderings(tables: Mapping[str, Any],
              intervals: Mapping[str, Sequence[float]] | None = None) -> list[tuple[str, bool | None, str]]:
    """The paper's qualitative findings, checked on our tables: ``(ordering, holds, the numbers)``;
    ``holds`` is None for a tie of two error-free columns (1.00 against 1.00). With ``intervals`` (the
    paired bootstrap intervals of :func:`ordering_differences`), the numbers say whether the difference
    is distinguishable from 0."""
    ex = tables["executability"]
    values = _ordering_values(tables)
    out = _verdicts(values, intervals)
    out.append(("Executable plans: LI at most 0.10, exePlan at least 0.95",
                ex["literal"] <= 0.10 and ex["exeplan"] >= 0.95,
                f"LI {ex['literal']:.2f}, exePlan {ex['exeplan']:.2f}"))
    return out


#: How ``tables.md`` describes each lab set.
LAB_DESCRIPTIONS: dict[str, str] = {
    "volunteers": ("the volunteers' lab set ({n} instructions written blind by writers of many kinds who saw only "
                   "the HIT prompt, the domain and a world, never the generator or the rules; "
                   "`exeplan/collection/volunteers/DATA_CARD.md`)"),
    "generated": ("the generated lab set ({n} instructions the simulated crowd's composer wrote from templates the "
                  "training crowd never uses; it shares the composer and the lexicon, so it cannot show how the "
                  "method reads people)"),
}


#: The planning methods of Tables 4 and 5 and their titles, in the order the reports show them.
_METHOD_TITLES: tuple[tuple[str, str], ...] = (
    ("literal", "Literal interpretation (LI)"), ("exeplan", "exePlan"),
    ("tfidf-svm", "The practitioner's baseline (tfidf-svm: its clauses' sub-goals through exePlan's interpretation)"))


def render_markdown(tables: Mapping[str, Any], extras: Mapping[str, Any],
                    beside: Mapping[str, tuple[Mapping[str, Any], Mapping[str, Any]]] | None = None) -> str:
    """``tables.md``: each of the paper's tables beside ours, cell by cell; the lab sets of ``beside`` in a
    comparison of the headline numbers; the default lab set per kind of writer."""
    lab = extras.get("lab", "generated")
    out = [
        "# exePlan reproduced",
        "",
        f"All numbers are on {LAB_DESCRIPTIONS[lab].format(n=extras['n_lab_instructions'])}, with 95% intervals "
        "over instructions in brackets (bootstrap BCa; Wilson score intervals for a proportion at 0 or 1) and the "
        "paper's number in parentheses. The training corpus is the simulated crowd, not the paper's AMT workers.",
        *_table3_section(tables, extras),
        *_table4_section(tables, extras),
        *_table5_section(tables, extras),
        *_beyond_section(extras),
        *_orderings_section(tables, extras),
        *_heldout_section(extras.get("heldout_table3")),
        *_huric_section(extras.get("huric_detections")),
        *_beside_section(tables, extras, beside or {}),
        *_writer_kind_section(extras.get("by_writer_kind") or {}),
        "", "## Where we differ from the paper", "",
        *(differences(tables, extras["intervals"], extras.get("counts"), lab)
          or ["Every paper number lies inside our 95% interval."]),
        "", "## Figures", "",
        "- `fig7_top_features.png`: the top 20 features of each sub-goal classifier (SVM, TC; paper Fig. 7)",
        "- `fig9_mln_weights.png`: the learned MLN formula weights per task (paper Fig. 9)",
        "- `selftrain_learning_curve.png`: test precision during self-training (Algorithm 1)",
        "- `confusion_tasks.png`: plan identification confusion matrices (LI, exePlan, tfidf-svm)", "",
    ]
    return "\n".join(out)


def _table3_section(tables: Mapping[str, Any], extras: Mapping[str, Any]) -> list[str]:
    """Table 3 per detector and feature space, the tfidf-svm baseline, and the averages without the checks."""
    iv, biv = extras["intervals"], extras["beyond_intervals"]
    out = [
        "",
        "## Table 3: formula detection (instruction disambiguation)",
        "",
        "Each detector (self-trained by Algorithm 1 from the same 50 seed clauses) labels the lab clauses; the "
        "planner's disambiguation turns the labels into sub-goals in execution order (temporal cues, negation), "
        "whose consecutive pairs are the transitions. Scored per formula over instructions; \"–\" is an "
        "undefined cell (recall of a formula no lab instruction has, precision of one never predicted), left out "
        "of the Average.",
    ]
    for clf in ("SVM", "NB"):
        for space in ("TC", "nonTC"):
            rows = tables["table3"][clf][space]
            prefix = ("table3", clf, space)
            out += ["", f"### {clf}, {space} features", "",
                    markdown_table(rows, ("precision", "recall"), paper=_paper_rows(prefix, rows),
                                   ci=_ci_rows(iv, prefix))]
    baseline = tables["table3"].get("tfidf-svm", {}).get("words+chars")
    if baseline:
        out += ["", "### The practitioner's baseline (tfidf-svm; beyond the paper)", "",
                "TF-IDF word 1-2-grams and character 2-5-grams with a linear SVM, trained fully supervised on the "
                "simulated crowd's gold clause labels; clauses cut at punctuation, \"then\", arrows and list "
                "markers; sub-goals in mention order (`exeplan.annotation.tfidf_baseline`).", "",
                markdown_table(baseline, ("precision", "recall"),
                               ci=_ci_rows(iv, ("table3", "tfidf-svm", "words+chars")))]
    unchecked = extras["beyond"].get("table3_without_checks")
    if unchecked:
        out += ["", "### Table 3 without the planner's keyword checks (beyond the paper)", "",
                "The same detectors and disambiguation with the consistency checks off (distractor vetoes, keyword "
                "corrections, imperative step verbs): the averages show what each detector contributes itself.", "",
                "| | precision | recall |", "|---|---|---|"]
        for name, avg in unchecked.items():
            cells = []
            for k in ("precision", "recall"):
                lo, hi = biv.get(f"table3_without_checks.{name.replace(' ', '_')}.{k}", (float("nan"),) * 2)
                cells.append(f"{avg[k]:.2f} [{lo:.2f}, {hi:.2f}]")
            out.append(f"| {name} | " + " | ".join(cells) + " |")
    return out


def _table4_section(tables: Mapping[str, Any], extras: Mapping[str, Any]) -> list[str]:
    """Table 4 per method, and the bound the gold sub-goals give."""
    iv, biv = extras["intervals"], extras["beyond_intervals"]
    out = ["", "## Table 4: plan identification"]
    for m, title in _METHOD_TITLES:
        if m not in tables["table4"]:
            continue
        rows = tables["table4"][m]
        out += ["", f"### {title}", "", markdown_table(rows, ("precision", "recall"),
                                                        paper=_paper_rows(("table4", m), rows),
                                                        ci=_ci_rows(iv, ("table4", m)))]
    ceiling = extras["beyond"].get("gold_formulas")
    if ceiling:
        lo_p, hi_p = biv.get("gold_formulas.precision", (float("nan"),) * 2)
        lo_r, hi_r = biv.get("gold_formulas.recall", (float("nan"),) * 2)
        out += ["", f"With the *gold* sub-goals in place of the detected ones, the same MLN weights identify the "
                f"task with average precision {ceiling['precision']:.2f} [{lo_p:.2f}, {hi_p:.2f}] and recall "
                f"{ceiling['recall']:.2f} [{lo_r:.2f}, {hi_r:.2f}]: the bound of plan identification from formulas "
                "alone, since some sub-goal sequences fit two tasks (\"drill a hole, then clean the spot\" is a "
                "drill task for most of the crowd and a clean task for some)."]
    return out


def _table5_section(tables: Mapping[str, Any], extras: Mapping[str, Any]) -> list[str]:
    """Table 5 per method and the executability of section 4.3."""
    iv = extras["intervals"]
    out = ["", "## Table 5: MES mapping and executable plans"]
    cols = ("mes_precision", "mes_recall", "executable_proportion")
    for m, title in _METHOD_TITLES:
        if m not in tables["table5"]:
            continue
        rows = tables["table5"][m]
        out += ["", f"### {title}", "", markdown_table(rows, cols, paper=_paper_rows(("table5", m), rows),
                                                        ci=_ci_rows(iv, ("table5", m)))]
    ex = tables["executability"]
    out += ["", "## Executability (section 4.3)", "",
            "| | executable plans |", "|---|---|"]
    for m in ("literal", "exeplan"):
        lo, hi = iv.get(f"executability.{m}", (float("nan"), float("nan")))
        out.append(f"| {m} | {ex[m]:.2f} [{lo:.2f}, {hi:.2f}] (paper {paper_value(('executability', m)):.2f}) |")
    return out


def _beyond_section(extras: Mapping[str, Any]) -> list[str]:
    """The numbers beyond the paper: executable and reaching the goal, exact sequences, validated plans."""
    biv = extras["beyond_intervals"]
    out = ["", "## Beyond the paper", "",
           "| | executable and reaching the gold goal | exact sub-goal sequence | validated in simulation |",
           "|---|---|---|---|"]
    for m in (m for m, _ in _METHOD_TITLES if m in extras["beyond"]):
        b = extras["beyond"][m]
        cells = []
        for k in ("executable_and_correct", "exact_subgoal_sequence", "validated_proportion"):
            v = b.get(k)
            lo, hi = biv.get(f"{m}.{k}", (None, None))
            cells.append("not run" if v is None else f"{v:.2f} [{lo:.2f}, {hi:.2f}]")
        out.append(f"| {m} | " + " | ".join(cells) + " |")
    out += ["", "*Validated*: the plan is executable, ran in the MuJoCo workcell without a failure, and the "
            "world read back from the simulation has the gold goal."]
    return out


def _orderings_section(tables: Mapping[str, Any], extras: Mapping[str, Any]) -> list[str]:
    """Whether the paper's orderings of the columns hold, each with its paired-bootstrap interval."""
    n = extras["n_lab_instructions"]
    out = ["", "## The paper's orderings", "",
           "Each average below is the mean of the average precision and recall; the difference's interval "
           "is a paired bootstrap (both columns on the same resampled instructions).", ""]
    for name, holds, numbers in orderings(tables, extras.get("ordering_intervals")):
        if holds is None:
            out.append(f"- {name}: a tie ({numbers}): neither column errs on this lab set.")
            continue
        lo, hi = extras.get("ordering_intervals", {}).get(name, (1.0, 1.0))
        if holds:
            reason = ""
        elif lo <= 0 <= hi:
            reason = (f" Why not: the difference is within the bootstrap noise of {n} lab instructions"
                      + (" (see the crowd's held-out instructions below)." if name in TABLE3_ORDERINGS else "."))
        else:
            reason = f" Why not: {_ORDER_WHY.get(name) or 'see the tables above'}."
        out.append(f"- {name}: {VERDICTS[holds]} ({numbers}).{reason}")
    return out


def _heldout_section(held: Mapping[str, Any] | None) -> list[str]:
    """Table 3 on the crowd's held-out instructions, with its orderings."""
    out: list[str] = []
    if held:
        out += ["", "### Table 3 on the crowd's held-out instructions (beyond the paper)", "",
                f"The four detectors and the same disambiguation on the {held['n_instructions']} honest crowd "
                "instructions that hold none of self-training's labelled clauses (training phrasings, so "
                "in-distribution; the lab set above measures generalisation). With this many instructions the "
                "orderings can be told apart from a tie.", "",
                "| | precision | recall |", "|---|---|---|"]
        for name, avg in held["averages"].items():
            (plo, phi), (rlo, rhi) = held["intervals"][name]["precision"], held["intervals"][name]["recall"]
            out.append(f"| {name} | {avg['precision']:.3f} [{plo:.3f}, {phi:.3f}] | "
                       f"{avg['recall']:.3f} [{rlo:.3f}, {rhi:.3f}] |")
        out.append("")
        avgs = held["averages"]
        for name, holds, numbers in _verdicts(table3_values(avgs), held["difference_intervals"]):
            out.append(f"- {name}: {VERDICTS[holds]} ({numbers}).")
    return out


def _huric_section(counts: Mapping[str, Mapping[str, int]] | None) -> list[str]:
    """The false detections of the four detectors on HuRIC's real commands, or why there are none."""
    out = ["", "### False detections on HuRIC's real robot commands (beyond the paper)", ""]
    if not counts:
        return [*out, "HuRIC was not given (`--huric DIR` or `$EXEPLAN_HURIC`; it is not shipped with exeplan): "
                      "not measured."]
    n = next(iter(counts.values()))["n_commands"]
    out += [f"The share of HuRIC's {n} real commands to a house service robot (almost all outside the drill / "
            "clean / install domain, so nearly every sub-goal found is false) in which a detector finds a "
            "sub-goal: by its own unit labels, and through the planner's disambiguation and checks.", "",
            "| | own labels | through the checks |", "|---|---|---|"]
    for name, c in counts.items():
        out.append(f"| {name} | {c['raw'] / n:.3f} ({c['raw']}) | {c['checked'] / n:.3f} ({c['checked']}) |")
    return out


def intervals_json(extras: Mapping[str, Any]) -> dict[str, Any]:
    """The ``intervals.json`` of one lab set: intervals, beyond-paper numbers and the per-writer-kind table."""
    return {"lab": extras.get("lab"), "intervals": extras["intervals"], "beyond": extras["beyond"],
            "beyond_intervals": extras["beyond_intervals"],
            "ordering_intervals": extras.get("ordering_intervals", {}),
            "by_writer_kind": extras.get("by_writer_kind", {}),
            "heldout_table3": extras.get("heldout_table3"),
            "huric_detections": extras.get("huric_detections")}


#: The headline numbers compared across lab sets: (label, path in tables.json or ("beyond", ...) in extras).
HEADLINES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("formula detection P, SVM TC (exePlan)", ("table3", "SVM", "TC", "Average", "precision")),
    ("formula detection R, SVM TC (exePlan)", ("table3", "SVM", "TC", "Average", "recall")),
    ("plan identification P, exePlan", ("table4", "exeplan", "Average", "precision")),
    ("plan identification R, exePlan", ("table4", "exeplan", "Average", "recall")),
    ("MES mapping P, exePlan", ("table5", "exeplan", "Average", "mes_precision")),
    ("MES mapping R, exePlan", ("table5", "exeplan", "Average", "mes_recall")),
    ("executable, exePlan", ("executability", "exeplan")),
    ("executable, literal", ("executability", "literal")),
    ("executable and reaching the gold goal, exePlan", ("beyond", "exeplan", "executable_and_correct")),
    ("exact sub-goal sequence, exePlan", ("beyond", "exeplan", "exact_subgoal_sequence")),
    ("validated in simulation, exePlan", ("beyond", "exeplan", "validated_proportion")),
    ("formula detection P, tfidf-svm", ("table3", "tfidf-svm", "words+chars", "Average", "precision")),
    ("formula detection R, tfidf-svm", ("table3", "tfidf-svm", "words+chars", "Average", "recall")),
    ("executable and reaching the gold goal, tfidf-svm", ("beyond", "tfidf-svm", "executable_and_correct")),
    ("exact sub-goal sequence, tfidf-svm", ("beyond", "tfidf-svm", "exact_subgoal_sequence")),
)


def headline(tables: Mapping[str, Any], extras: Mapping[str, Any], path: tuple[str, ...]) -> tuple[Any, Any]:
    """A headline number of one lab set and its 95% interval (None where there is none)."""
    if path[0] == "beyond":
        tree: Any = extras["beyond"]
        for k in path[1:]:
            tree = (tree or {}).get(k)
        return tree, extras["beyond_intervals"].get(metric_name(path[1:]))
    tree = tables
    for k in path:
        tree = (tree or {}).get(k)
    return tree, extras["intervals"].get(metric_name(path))


def _cell(value: Any, ci: Any) -> str:
    if value is None:
        return "–"
    return f"{value:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci else f"{value:.2f}"


def _beside_section(tables: Mapping[str, Any], extras: Mapping[str, Any],
                    beside: Mapping[str, tuple[Mapping[str, Any], Mapping[str, Any]]]) -> list[str]:
    """The headline numbers of the default lab set with those of the lab sets reported beside it."""
    if not beside:
        return []
    sets = {extras.get("lab", "lab"): (tables, extras), **beside}
    out = ["", "## The lab sets side by side", "",
           "The same models on each lab set. " + " ".join(
               f"*{name}*: {LAB_DESCRIPTIONS.get(name, name).format(n=x['n_lab_instructions'])}."
               for name, (_, x) in sets.items()), "",
           "| | " + " | ".join(sets) + " |", "|---" * (len(sets) + 1) + "|"]
    for label, path in HEADLINES:
        out.append(f"| {label} | " + " | ".join(_cell(*headline(t, x, path)) for t, x in sets.values()) + " |")
    return out


def _writer_kind_section(by_kind: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """The default lab set per kind of writer (exePlan, and the literal baseline's executable share)."""
    if not by_kind:
        return []
    out = ["", "## By kind of writer (exePlan)", "",
           "| kind of writer | n | formulas P / R | exact sub-goal sequence | executable | executable and reaching "
           "the goal | tfidf-svm: exact / reaching the goal | literal: executable |", "|---" * 8 + "|"]
    for kind, row in by_kind.items():
        e, f = row["exeplan"], row["exeplan"]["formulas"]
        b = row.get("tfidf-svm")
        base = f"{b['exact_subgoal_sequence']:.2f} / {b['executable_and_correct']:.2f}" if b else "–"
        out.append(f"| {kind} | {row['n']} | {f['precision']:.2f} / {f['recall']:.2f} | "
                   f"{e['exact_subgoal_sequence']:.2f} | {e['executable']:.2f} | {e['executable_and_correct']:.2f} | "
                   f"{base} | {row['literal']['executable']:.2f} |")
    return out


def write_reports(ws: Workspace, tables: Mapping[str, Any], extras: Mapping[str, Any],
                  beside: Mapping[str, tuple[Mapping[str, Any], Mapping[str, Any]]] | None = None) -> None:
    """Write ``tables.json``, ``intervals.json``, ``tables.md`` and the figures into ``ws.reports``; the lab
    sets of ``beside`` (name -> (tables, extras)) are compared in ``tables.md`` (their files are the caller's)."""
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.pipeline.artifacts import Artifacts

    art = Artifacts(ws)
    atomic_write_json(art.tables(), tables)
    atomic_write_json(art.intervals(), intervals_json(extras))
    atomic_write_text(art.tables_md(), render_markdown(tables, extras, beside))

    detector = SubgoalDetector.load(art.detector("svm", "tc"))
    top_features_figure({label: detector.top_features(label, k=20) for label in LABELS}, art.fig7())
    selftrain = json.loads(art.table3_report().read_text(encoding="utf-8"))["selftrain"]
    learning_curve_figure({name: [tuple(p) for p in v["curve"]] for name, v in selftrain.items()},
                          art.learning_curves())
    confusion_figure({m: (list(TASKS), confusion_counts(c["gold"], c["predicted"], TASKS))
                      for m, c in extras["confusion"].items()}, art.confusion())
    # Fig. 9 is drawn by the training stage (reports/fig9_mln_weights.png) from the weights it learned.


def print_tables(tables: Mapping[str, Any]) -> str:
    """A compact text of the main numbers, for the end of ``exeplan reproduce``."""
    lines = ["Table 3 (Average precision / recall):"]
    for clf in ("SVM", "NB"):
        for space in ("TC", "nonTC"):
            a = tables["table3"][clf][space]["Average"]
            lines.append(f"  {clf:<4}{space:<6} {a['precision']:.2f} / {a['recall']:.2f}   "
                         f"(paper {paper_value(('table3', clf, space, 'Average', 'precision')):.2f} / "
                         f"{paper_value(('table3', clf, space, 'Average', 'recall')):.2f})")
    for t, cols in (("table4", ("precision", "recall")), ("table5", ("mes_precision", "mes_recall",
                                                                      "executable_proportion"))):
        lines.append(f"{'Table 4' if t == 'table4' else 'Table 5'} (Average {' / '.join(cols)}):")
        for m in ("literal", "exeplan"):
            a = tables[t][m]["Average"]
            ours = " / ".join(f"{a[c]:.2f}" for c in cols)
            paper = " / ".join(f"{paper_value((t, m, 'Average', c)):.2f}" for c in cols)
            lines.append(f"  {m:<10} {ours}   (paper {paper})")
    ex = tables["executability"]
    lines.append(f"Executable plans: literal {ex['literal']:.2f} (paper 0.03), exePlan {ex['exeplan']:.2f} "
                 f"(paper 0.95)")
    base = tables["table3"].get("tfidf-svm", {}).get("words+chars", {}).get("Average")
    if base:
        lines.append(f"Practitioner's baseline (tfidf-svm): formula detection {base['precision']:.2f} / "
                     f"{base['recall']:.2f}, executable {ex.get('tfidf-svm', 0.0):.2f}")
    lab = tables.get("lab")
    if isinstance(lab, Mapping):
        lines.insert(0, f"On the {lab['name']} lab set ({lab['n']} instructions):")
    return "\n".join(lines)


__all__ = ["differences", "headline", "intervals_json", "print_tables", "render_markdown", "write_reports"]
