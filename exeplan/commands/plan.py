"""``exeplan plan``: instructions (JSONL) -> plans (JSONL), exactly as DESIGN section 5.1 fixes it."""

from __future__ import annotations

import argparse
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from exeplan.commands import (
    Reporter,
    UserError,
    add_report_arguments,
    add_workspace_argument,
    is_stdout,
    needs,
    output_file,
    workspace_of,
    writing,
)
from exeplan.distributed import add_engine_arguments
from exeplan.limits import MAX_INSTRUCTION_CHARS, MAX_LINE_BYTES, MAX_PLAN_STEPS, positive_int
from exeplan.lines import InputLine, dump_line, read_lines
from exeplan.planlines import BATCH, plan_lines
from exeplan.plans import error_line

#: Instructions per batch an actor of the Ray engine gets (smaller: the batches are spread over the actors).
RAY_BATCH = 64


#: ``exeplan plan --help``: what the command does.
_DESCRIPTION = """\
Read one instruction per line ({"id", "text", "world"}) and write one plan per line, in input order (DESIGN
section 5.1). A bad line gets {"id", "error"} and the run goes on. The models come from the workspace (made by
'exeplan train' or 'exeplan reproduce'); without them, or with a damaged model file, the command stops and
says so."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("plan", help="turn instructions into machine-executable plans", description=_DESCRIPTION)
    p.add_argument("--in", dest="inp", required=True, metavar="instructions.jsonl",
                   help="one instruction per line: {\"id\", \"text\", \"world\"} ('-': the standard input)")
    p.add_argument("--out", required=True, metavar="plans.jsonl",
                   help="one plan per line, in input order ('-': the standard output; the summary goes to stderr)")
    p.add_argument("--method", choices=("exeplan", "literal"), default="exeplan",
                   help="exePlan (default) or the Literal Interpretation baseline")
    p.add_argument("--simulate", action="store_true",
                   help="also validate each plan in the MuJoCo workcell (results as 'exeplan simulate' writes them)")
    p.add_argument("--sim-out", metavar="RESULTS.jsonl", default=None,
                   help="where --simulate writes its results (default: OUT with .sim.jsonl; required when OUT "
                        "is '-')")
    p.add_argument("--max-instruction-chars", type=positive_int, default=MAX_INSTRUCTION_CHARS, metavar="N",
                   help="a longer instruction gets an error line instead of a plan (default: %(default)s)")
    p.add_argument("--max-steps", type=positive_int, default=MAX_PLAN_STEPS, metavar="N",
                   help="with --simulate: a plan with more steps gets a failure line (default: %(default)s)")
    add_engine_arguments(p, "the instructions planned")
    add_workspace_argument(p)
    add_report_arguments(p, quiet=False)  # nothing to silence: plan prints its summary line only
    p.set_defaults(func=run)
    needs(p, lambda a: (("sim",) if a.simulate else ()) + (("ray",) if a.engine == "ray" else ()))


def _batches(lines: Iterator[InputLine], n: int) -> Iterator[list[InputLine]]:
    batch: list[InputLine] = []
    for line in lines:
        batch.append(line)
        if len(batch) == n:
            yield batch
            batch = []
    if batch:
        yield batch


def _load_planner(args: argparse.Namespace) -> Any:
    # Imported here, not at the top: every ``exeplan`` command imports this module to build its parser.
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.planning.planner import ModelsMissing, Planner

    if args.method == "literal":
        return LiteralPlanner()
    # Never trained here: training would overwrite the workspace's other models behind the user's back.
    try:
        return Planner.load(workspace_of(args))
    except ModelsMissing as e:
        raise UserError(str(e)) from None


def _open_input(path: str, max_instruction_chars: int) -> Iterator[InputLine]:
    # A line holds the text JSON-escaped (up to 12 bytes a character, as a surrogate pair) and a world.
    try:
        return read_lines(path, max(MAX_LINE_BYTES, 12 * max_instruction_chars + 10_000))
    except OSError as e:
        raise UserError(f"cannot read {path}: {e}") from None


_UNWRITABLE = "the plan cannot be written as UTF-8"


def run(args: argparse.Namespace) -> int:
    if getattr(args, "engine", "local") == "ray" and args.simulate:
        # One Ray instance for the planning and the simulation (a local one starts in seconds, not twice).
        from exeplan import distributed

        try:
            with distributed.connected(args.address):
                return _run(args)
        except distributed.EngineError as e:
            raise UserError(str(e)) from None
    return _run(args)


def _run(args: argparse.Namespace) -> int:
    # Every path is checked before the (long) work starts.
    out = output_file(args.out)
    if args.simulate and is_stdout(args.out) and not args.sim_out:
        raise UserError("--simulate with --out -: give --sim-out FILE (the results have no default beside stdout)")
    if args.simulate and is_stdout(args.out) and is_stdout(args.sim_out):
        raise UserError("--out and --sim-out cannot both be the standard output")
    sim_out = output_file(args.sim_out or _sim_path(args.out), "--sim-out") if args.simulate else None
    on_ray = getattr(args, "engine", "local") == "ray"
    rows: list[dict[str, Any]] = []
    texts: list[str] = []  # the Ray engine simulates the written lines on its actors
    n = n_err = n_exec = 0
    planned = _planned_lines(args)
    with writing(out) as fh:
        for text, is_error, executable, row in planned:
            fh.write(text)
            n, n_err, n_exec = n + 1, n_err + is_error, n_exec + executable
            if args.simulate and on_ray:
                texts.append(text)
            elif args.simulate:
                rows.append(row if row is not None else json.loads(text))
    # Either output on stdout puts the summary on stderr (before, the line went to stdout before --sim-out -'s).
    report = Reporter(args, data_to_stdout=is_stdout(args.out) or (sim_out is not None and is_stdout(sim_out)))
    report.say(f"{n} lines -> {'stdout' if is_stdout(args.out) else args.out}: {n_exec} executable plans, "
               f"{n_err} errors ({args.method})")
    summary: dict[str, Any] = {"command": "plan", "method": args.method, "out": str(args.out), "lines": n,
                               "plans": n - n_err, "executable": n_exec, "errors": n_err}
    if sim_out is not None and on_ray:
        summary["simulation"] = _simulate_ray(texts, sim_out, args.max_steps, args.address,
                                              Reporter(args, is_stdout(sim_out)))
    elif sim_out is not None:
        summary["simulation"] = _simulate(rows, sim_out, args.max_steps, Reporter(args, is_stdout(sim_out)))
    report.summary(summary)
    return 0


def _planned_lines(args: argparse.Namespace) -> Iterator[tuple[str, bool, bool, dict[str, Any] | None]]:
    """``(output line, is an error line, is an executable plan, the row or None)`` per input line, in order.

    The Ray engine gives the written line only (the row is read back from it when ``--simulate`` needs it).
    The input is opened and the models loaded here, before the output is: a missing model leaves no file.
    """
    if getattr(args, "engine", "local") == "ray":
        return _planned_lines_ray(args)
    lines = _open_input(args.inp, args.max_instruction_chars)
    planner = _load_planner(args)
    return _planned_local(planner, lines, args.max_instruction_chars)


def _planned_local(planner: Any, lines: Iterator[InputLine], max_chars: int
                   ) -> Iterator[tuple[str, bool, bool, dict[str, Any] | None]]:
    for batch in _batches(lines, BATCH):
        for row in plan_lines(planner, batch, max_chars):
            yield dump_line(row, error_line(None, _UNWRITABLE)), "error" in row, bool(row.get("executable")), row


class PlanActor:
    """An actor of the Ray engine: the planner, loaded once, planning batches of numbered lines."""

    def __init__(self, workspace: str, method: str, max_chars: int) -> None:
        self.planner = _load_planner(argparse.Namespace(method=method, workspace=workspace))
        self.max_chars = max_chars

    def __call__(self, batch: Any) -> dict[str, list[Any]]:
        from exeplan.distributed import line_of

        rows = plan_lines(self.planner, [line_of(r) for r in batch.to_pylist()], self.max_chars)
        return {"line": [dump_line(row, error_line(None, _UNWRITABLE)) for row in rows],
                "error": ["error" in row for row in rows], "executable": [bool(row.get("executable")) for row in rows]}


def _planned_lines_ray(args: argparse.Namespace) -> Iterator[tuple[str, bool, bool, None]]:
    from exeplan import distributed
    from exeplan.planning.planner import models_present

    ws = workspace_of(args)
    if args.method == "exeplan" and not models_present(ws):
        _load_planner(args)  # raises the local engine's error, before any actor starts
    try:
        distributed.input_files(args.inp)
    except distributed.EngineError as e:
        raise UserError(str(e)) from None
    return _ray_rows(args, ws)


def _ray_rows(args: argparse.Namespace, ws: Any) -> Iterator[tuple[str, bool, bool, None]]:
    from exeplan import distributed

    max_bytes = max(MAX_LINE_BYTES, 12 * args.max_instruction_chars + 10_000)
    try:
        for row in distributed.run_lines(args.inp, max_bytes, args.address, PlanActor,
                                         {"workspace": str(ws.root.resolve()), "method": args.method,
                                          "max_chars": args.max_instruction_chars}, RAY_BATCH,
                                         on_error=_reraise_user_error):
            yield row["line"], row["error"], row["executable"], None
    except distributed.EngineError as e:
        raise UserError(str(e)) from None


def _reraise_user_error(e: BaseException) -> None:
    """An actor's failure the user can fix (a damaged model file, an unreadable input) as the local engine says it."""
    from exeplan.modelfiles import ModelError

    if isinstance(e, UserError | ModelError):
        raise UserError(str(e)) from None
    if isinstance(e, OSError):
        raise UserError(f"cannot read the input: {e}") from None


def _sim_path(out: str) -> str:
    return (out[: -len(".jsonl")] if out.endswith(".jsonl") else out) + ".sim.jsonl"


def _simulate_ray(lines: list[str], out: Path, max_steps: int, address: str | None, report: Reporter,
                  ) -> dict[str, Any]:
    """:func:`_simulate` on the Ray engine's actors (``exeplan simulate --engine ray``'s), the same bytes.

    The plan lines go to the actors through Ray's object store, not a file: on a cluster, a file this
    machine wrote is not on the others.
    """
    from exeplan import distributed
    from exeplan.commands.simulate import RAY_BATCH as SIM_BATCH
    from exeplan.commands.simulate import SimulateActor

    kw = {"check_preconditions": True, "board_offset": None, "max_steps": max_steps}
    n = ok = 0
    with distributed.connected(address) as ray, writing(out) as fh:
        items = [{"source": None, "number": i, "text": t.rstrip("\n"), "problem": None}
                 for i, t in enumerate(lines, start=1)]
        if items:
            dataset = ray.data.from_items(items, override_num_blocks=max(1, -(-len(items) // SIM_BATCH)))
            pool = distributed.PoolSize(distributed.cluster_cpus(ray), SIM_BATCH)
            for row in distributed.map_ordered(ray, dataset, SimulateActor, {"render_dir": None, "kw": kw}, pool):
                fh.write(row["line"])
                n, ok = n + 1, ok + bool(row["success"])
    report.say(f"simulated {n} plans -> {'stdout' if is_stdout(out) else out}: {ok} reached their goal")
    return {"out": str(out), "plans": n, "reached_goal": ok}


def _simulate(rows: list[dict[str, Any]], out: Path, max_steps: int, report: Reporter) -> dict[str, Any]:
    """Validate the plans in the workcell; a line that was an error gets a failure line, as in ``simulate``."""
    from exeplan.simulation.render import select_gl_backend

    select_gl_backend()  # before mujoco is imported
    from exeplan.simulation.validate import validate_json

    n = ok = 0
    with writing(out) as fh:
        for number, row in enumerate(rows, start=1):
            result = validate_json(row, where=f"line {number}: ", max_steps=max_steps).to_json()
            fh.write(dump_line(result, {**result, "id": None}))
            n, ok = n + 1, ok + result["success"]
    report.say(f"simulated {n} plans -> {'stdout' if is_stdout(out) else out}: {ok} reached their goal")
    return {"out": str(out), "plans": n, "reached_goal": ok}
