"""``exeplan evaluate``: the metrics of DESIGN section 6 for any instructions with gold."""

from __future__ import annotations

import argparse
import json
from typing import Any

from exeplan.commands import Reporter, UserError, add_report_arguments, is_stdout, output_file
from exeplan.evaluation.evaluate import GROUPINGS, EvaluationInputError, evaluate, evaluate_by, read_gold, read_plans
from exeplan.evaluation.report import markdown_table
from exeplan.workspace import atomic_write_json

#: ``exeplan evaluate --help``: what the command does.
_DESCRIPTION = """\
Compute the paper's metrics (DESIGN section 6) for plans made by 'exeplan plan' against a gold file: the input
of 'exeplan plan' plus "gold": {task, subgoals, mes, goal}. Lines are matched by id."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("evaluate", help="score plans against gold (plan identification, MES mapping, executability)",
                       description=_DESCRIPTION)
    p.add_argument("--gold", required=True, metavar="FILE.jsonl", help="instructions with gold ('-': stdin)")
    p.add_argument("--plans", required=True, metavar="FILE.jsonl", help="output of 'exeplan plan' ('-': stdin)")
    p.add_argument("--out", metavar="FILE.json",
                   help="also write the results as JSON ('-': the standard output, the tables then go to stderr; "
                        "default: none)")
    p.add_argument("--by", choices=GROUPINGS,
                   help="also a table per group: 'writer' (kind of writer, from each line's \"writer\"; the "
                        "volunteers' corpus names its writers' kinds) or 'task' (the gold task; default: no groups)")
    add_report_arguments(p, quiet=False)  # the summary: the headline numbers (the whole result: --out)
    p.set_defaults(func=run)


def _group_table(groups: dict[str, dict[str, Any]]) -> str:
    """One row per group: its size and headline numbers."""
    rows = {}
    for name, r in groups.items():
        f, t, m = r["formulas"]["Average"], r["plan_identification"]["Average"], r["mes_mapping"]["Average"]
        rows[name] = {"n": r["n"], "formulas P": f.get("precision"), "formulas R": f.get("recall"),
                      "plan P": t.get("precision"), "plan R": t.get("recall"),
                      "MES P": m.get("mes_precision"), "MES R": m.get("mes_recall"),
                      "exact sequence": r["exact_subgoal_sequence"], "executable": r["executable_proportion"],
                      "reaching goal": r["correct_executable_proportion"]}
    cols = ("n", "formulas P", "formulas R", "plan P", "plan R", "MES P", "MES R", "exact sequence",
            "executable", "reaching goal")
    return markdown_table(rows, cols)


def run(args: argparse.Namespace) -> int:
    out = output_file(args.out) if args.out else None  # checked before the work starts
    if args.gold == "-" and args.plans == "-":
        raise UserError("--gold and --plans cannot both be the standard input")
    try:
        golds, plans = read_gold(args.gold), read_plans(args.plans)
    except EvaluationInputError as e:
        raise UserError(str(e)) from None
    result: dict[str, Any] = evaluate(golds, plans)
    report = Reporter(args, data_to_stdout=is_stdout(out))  # the tables: stderr when the JSON goes to stdout
    say = report.say

    say(f"{result['n']} instructions, {result['missing']} without a plan\n")
    say("Plan identification (Table 4)\n")
    say(markdown_table(result["plan_identification"], ("precision", "recall")))
    say("\nMES mapping and executable plans (Table 5)\n")
    say(markdown_table(result["mes_mapping"], ("mes_precision", "mes_recall", "executable_proportion")))
    say("\nFormula detection (Table 3)\n")
    say(markdown_table(result["formulas"], ("precision", "recall")))
    say(f"\nexecutable: {result['executable_proportion']:.3f}   "
          f"executable and reaching the gold goal: {result['correct_executable_proportion']:.3f}   "
          f"exact sub-goal sequence: {result['exact_subgoal_sequence']:.3f}")
    if args.by:
        from exeplan.collection.volunteers import writer_kinds

        result["by"] = {"grouping": args.by, "groups": evaluate_by(golds, plans, args.by, writer_kinds())}
        say(f"\nBy {args.by}{' kind' if args.by == 'writer' else ''}\n")
        say(_group_table(result["by"]["groups"]))
    report.summary({"command": "evaluate", "n": result["n"], "missing": result["missing"],
                    **{k: result[k] for k in ("executable_proportion", "correct_executable_proportion",
                                              "exact_subgoal_sequence")},
                    **{k: result[k]["Average"] for k in ("plan_identification", "mes_mapping", "formulas")},
                    "out": None if out is None else str(out)})
    if is_stdout(out):
        print(json.dumps(result, indent=2, ensure_ascii=False))
    elif out is not None:
        atomic_write_json(out, result)
    else:
        json.dumps(result)  # fail loudly here, not later, if the result is not serialisable
    return 0
