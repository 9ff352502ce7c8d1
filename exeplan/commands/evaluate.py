"""``exeplan evaluate``: the metrics of DESIGN section 6 for any instructions with gold."""

from __future__ import annotations

import argparse
import json

from exeplan.commands import UserError
from exeplan.evaluation.evaluate import EvaluationInputError, evaluate, read_gold, read_plans
from exeplan.evaluation.report import markdown_table
from exeplan.workspace import atomic_write_json


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "evaluate", help="score plans against gold (plan identification, MES mapping, executability)",
        description="Compute the paper's metrics (DESIGN section 6) for plans made by 'exeplan plan' against a "
                    "gold file: the input of 'exeplan plan' plus \"gold\": {task, subgoals, mes, goal}. "
                    "Lines are matched by id.")
    p.add_argument("--gold", required=True, metavar="FILE.jsonl", help="instructions with gold")
    p.add_argument("--plans", required=True, metavar="FILE.jsonl", help="output of 'exeplan plan'")
    p.add_argument("--out", metavar="FILE.json", help="also write the results as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        result = evaluate(read_gold(args.gold), read_plans(args.plans))
    except EvaluationInputError as e:
        raise UserError(str(e)) from None
    print(f"{result['n']} instructions, {result['missing']} without a plan\n")
    print("Plan identification (Table 4)\n")
    print(markdown_table(result["plan_identification"], ("precision", "recall")))
    print("\nMES mapping and executable plans (Table 5)\n")
    print(markdown_table(result["mes_mapping"], ("mes_precision", "mes_recall", "executable_proportion")))
    print("\nFormula detection (Table 3)\n")
    print(markdown_table(result["formulas"], ("precision", "recall")))
    print(f"\nexecutable: {result['executable_proportion']:.3f}   "
          f"executable and reaching the gold goal: {result['correct_executable_proportion']:.3f}")
    if args.out:
        atomic_write_json(args.out, result)
    else:
        json.dumps(result)  # fail loudly here, not later, if the result is not serialisable
    return 0
