"""``exeplan plan``: instructions (JSONL) -> plans (JSONL), exactly as DESIGN section 5.1 fixes it."""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from typing import Any

from exeplan.commands import UserError, add_workspace_argument, workspace_of
from exeplan.plans import error_line
from exeplan.workspace import atomic_open
from exeplan.world import World, WorldError

#: Instructions planned per batch (parsing and detection run once per batch).
BATCH = 256


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "plan", help="turn instructions into machine-executable plans",
        description="Read one instruction per line ({\"id\", \"text\", \"world\"}) and write one plan per line, "
                    "in input order (DESIGN section 5.1). A bad line gets {\"id\", \"error\"} and the run goes "
                    "on. The models come from the workspace (made by 'exeplan train' or 'exeplan reproduce'); "
                    "without them, or with a damaged model file, the command stops and says so.")
    p.add_argument("--in", dest="inp", required=True, metavar="instructions.jsonl")
    p.add_argument("--out", required=True, metavar="plans.jsonl")
    p.add_argument("--method", choices=("exeplan", "literal"), default="exeplan",
                   help="exePlan (default) or the Literal Interpretation baseline")
    p.add_argument("--simulate", action="store_true",
                   help="also validate each plan in the MuJoCo workcell (results as 'exeplan simulate' writes them)")
    p.add_argument("--sim-out", metavar="RESULTS.jsonl", default=None,
                   help="where --simulate writes its results (default: OUT with .sim.jsonl)")
    add_workspace_argument(p)
    p.set_defaults(func=run)


def _read(path: str) -> list[str]:
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise UserError(f"cannot read {path}: {e}") from None


def parse_line(line: str, number: int) -> tuple[str | None, str | None, World | None, str | None]:
    """``(id, text, world, error)`` of one input line; ``error`` says what is wrong with a bad line."""
    try:
        obj = json.loads(line)
    except json.JSONDecodeError as e:
        return None, None, None, f"line {number} is not JSON: {e.msg}"
    if not isinstance(obj, dict):
        return None, None, None, f"line {number} is not a JSON object"
    line_id = obj.get("id")
    line_id = str(line_id) if line_id is not None else str(number)
    text = obj.get("text")
    if not isinstance(text, str) or not text.strip():
        return line_id, None, None, "no text (the line needs a non-empty string \"text\")"
    try:
        world = World.from_json(obj.get("world"))
    except WorldError as e:
        return line_id, None, None, f"bad world: {e}"
    return line_id, text, world, None


def _chunks(items: list[Any], n: int) -> Iterator[list[Any]]:
    for i in range(0, len(items), n):
        yield items[i:i + n]


def run(args: argparse.Namespace) -> int:
    # Imported here, not at the top: every ``exeplan`` command imports this module to build its parser.
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.planning.planner import ModelsMissing, Planner

    lines = _read(args.inp)
    ws = workspace_of(args)
    if args.method == "literal":
        planner: Any = LiteralPlanner()
    else:
        # Never trained here: training would overwrite the workspace's other models behind the user's back.
        try:
            planner = Planner.load(ws)
        except ModelsMissing as e:
            raise UserError(str(e)) from None

    rows: list[dict[str, Any] | None] = []
    todo: list[tuple[int, str, str, World]] = []
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        line_id, text, world, error = parse_line(line, n)
        if error is not None:
            rows.append(error_line(line_id, error))
        else:
            rows.append(None)
            todo.append((len(rows) - 1, line_id, text, world))  # type: ignore[arg-type]

    for chunk in _chunks(todo, BATCH):
        items = [(i, t, w) for _, i, t, w in chunk]
        try:
            plans = planner.plan_many(items) if hasattr(planner, "plan_many") else \
                [planner.plan(t, w, id=i) for i, t, w in items]
            for (pos, *_), plan in zip(chunk, plans, strict=True):
                rows[pos] = plan.to_json()
        except Exception:  # one bad instruction must not lose the batch: retry one by one
            for pos, i, t, w in chunk:
                try:
                    rows[pos] = planner.plan(t, w, id=i).to_json()
                except Exception as e:  # reported in the line; the run goes on
                    rows[pos] = error_line(i, f"planning failed: {type(e).__name__}: {e}")

    try:
        with atomic_open(args.out) as fh:
            for row in rows:
                fh.write(json.dumps(row, ensure_ascii=False) + "\n")
    except OSError as e:
        raise UserError(f"cannot write {args.out}: {e}") from None
    n_err = sum(1 for r in rows if r is not None and "error" in r)
    n_exec = sum(1 for r in rows if r is not None and r.get("executable"))
    print(f"{len(rows)} lines -> {args.out}: {n_exec} executable plans, {n_err} errors ({args.method})")
    if args.simulate:
        _simulate([r for r in rows if r is not None], args.sim_out or _sim_path(args.out))
    return 0


def _sim_path(out: str) -> str:
    return (out[: -len(".jsonl")] if out.endswith(".jsonl") else out) + ".sim.jsonl"


def _simulate(rows: list[dict[str, Any]], out: str) -> None:
    """Validate the plans in the workcell; a line that was an error gets a failure line, as in ``simulate``."""
    from exeplan.simulation.render import select_gl_backend

    select_gl_backend()  # before mujoco is imported
    from exeplan.simulation.validate import validate_json

    results = [validate_json(row, where=f"line {n}: ").to_json() for n, row in enumerate(rows, start=1)]
    try:
        with atomic_open(out) as fh:
            for r in results:
                fh.write(json.dumps(r, ensure_ascii=False) + "\n")
    except OSError as e:
        raise UserError(f"cannot write {out}: {e}") from None
    print(f"simulated {len(results)} plans -> {out}: {sum(r['success'] for r in results)} reached their goal")
