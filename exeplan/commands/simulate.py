"""``exeplan simulate``: execute plans in the MuJoCo workcell and report what happened (DESIGN 5.3).

Each input line is an output line of ``exeplan plan``; each output line, in input order, is
``{"id", "success", "final_world", "failure", "events", "sim_seconds"}``. A line that is not a plan
gets a failure line and the run goes on (each line is checked against ``plan.schema.json``; a plan of
more than ``--max-steps`` steps is not run); the exit status is non-zero only when the files themselves
cannot be read or written. Results are written line by line beside the output and renamed onto it at
the end (``RESULTS.jsonl.partial`` keeps what was done if the run fails).

``--jobs N`` runs the plans on N processes (this one and N - 1 workers; default: all cores); the
output is the same bytes for any N, written in input order as soon as each line and those before it
are done. On a terminal a progress bar (counts, ETA) runs on stderr; where stderr is not a terminal
the per-plan lines and the summary line stay as before, and ``--quiet`` leaves the summary line only.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from typing import Any

from exeplan.commands import Reporter, UserError, add_report_arguments, is_stdout, needs, output_file, writing
from exeplan.distributed import add_engine_arguments
from exeplan.limits import MAX_LINE_BYTES, MAX_PLAN_STEPS, positive_int
from exeplan.lines import STDIO, dump_line, read_lines
from exeplan.parallel import bar_enabled, default_jobs, progress, write_above

#: ``exeplan simulate --help``: what the command does.
_DESCRIPTION = """\
Execute each plan (the output of 'exeplan plan') in a MuJoCo workcell - a board with three spots, a tool rack
and a Baxter-like arm - starting from the plan's world, and write one result line per plan: success, the final
world read from the simulation, the failure (unreachable, collision, missing tool, precondition violated,
effect not achieved, goal not reached, bad plan) and the events."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("simulate", help="execute plans in the simulated workcell and check that they reach their goal",
                       description=_DESCRIPTION)
    p.add_argument("--in", dest="inp", required=True, metavar="PLANS.jsonl",
                   help="output of 'exeplan plan' ('-': the standard input)")
    p.add_argument("--out", required=True, metavar="RESULTS.jsonl",
                   help="one result line per plan ('-': the standard output)")
    p.add_argument("--render", metavar="DIR", default=None,
                   help="write key frames (PNG) and an animated GIF per plan into DIR (headless: EGL or OSMesa; "
                        "default: no images)")
    p.add_argument("--viewer", action="store_true", help="show the runs in the MuJoCo viewer (needs a display)")
    p.add_argument("--board-offset", nargs=3, type=float, metavar=("DX", "DY", "DZ"), default=None,
                   help="move the board by this many metres (e.g. 0.6 0 0 puts it out of the arm's reach; "
                        "default: 0 0 0)")
    p.add_argument("--no-preconditions", action="store_true",
                   help="do not check hard preconditions before each step; let the physics show what happens")
    p.add_argument("--max-steps", type=positive_int, default=MAX_PLAN_STEPS, metavar="N",
                   help="a plan with more steps gets a failure line and is not run (default: %(default)s)")
    p.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help=f"processes simulating plans in parallel (default: all cores, {default_jobs()} "
                        f"here); the output does not depend on N")
    add_report_arguments(p)  # --quiet: no progress bar, no per-plan lines on stderr
    add_engine_arguments(p, "the plans simulated (--jobs N: N actors, default one per cluster CPU)")
    p.set_defaults(func=run)
    needs(p, lambda a: ("sim", "ray") if a.engine == "ray" else ("sim",))

#: Plans per batch an actor of the Ray engine gets (a plan takes 0.2-0.5 s: small batches balance the pool).
RAY_BATCH = 4


class SimulateActor:
    """An actor of the Ray engine: the workcell's set-up (GL backend, arm model) done once, then batches of plans."""

    def __init__(self, render_dir: str | None, kw: dict[str, Any]) -> None:
        from exeplan.simulation.render import select_gl_backend

        select_gl_backend()  # before mujoco is imported
        from exeplan.simulation.validate import warm_up

        warm_up()
        self.render_dir = render_dir
        self.kw = kw

    def __call__(self, batch: Any) -> dict[str, list[Any]]:
        from exeplan.distributed import line_of
        from exeplan.simulation.validate import _validate_item

        out: dict[str, list[Any]] = {"line": [], "id": [], "success": [], "failure": []}
        for r in batch.to_pylist():
            result = _validate_item(line_of(r), self.render_dir, self.kw)
            row = result.to_json()
            out["line"].append(dump_line(row, {**row, "id": None}))
            out["id"].append(None if result.id is None else str(result.id))
            out["success"].append(bool(result.success))
            out["failure"].append(None if result.failure is None else str(result.failure))
        return out


def _ray_results(args: argparse.Namespace, max_steps: int) -> Iterator[tuple[str, str | None, bool, str | None]]:
    """``(line, id, success, failure)`` per plan, in input order, from the Ray engine's actor pool."""
    from exeplan import distributed

    kw = {"check_preconditions": not args.no_preconditions, "board_offset": args.board_offset,
          "max_steps": max_steps}
    render = str(os.path.abspath(args.render)) if args.render else None
    try:
        for row in distributed.run_lines(args.inp, max(MAX_LINE_BYTES, 20_000 * max_steps), args.address,
                                         SimulateActor, {"render_dir": render, "kw": kw}, RAY_BATCH,
                                         actors=getattr(args, "jobs", None), on_error=_user_error):
            yield row["line"], row["id"], row["success"], row["failure"]
    except distributed.EngineError as e:
        raise UserError(str(e)) from None


def _user_error(e: BaseException) -> None:
    if isinstance(e, OSError):
        raise UserError(f"cannot read {e}") from None


def run(args: argparse.Namespace) -> int:
    # Both files are checked before the (long) work starts.
    out = output_file(args.out)
    max_steps = getattr(args, "max_steps", MAX_PLAN_STEPS)
    if getattr(args, "engine", "local") == "ray":
        if args.viewer:
            raise UserError("--viewer shows the runs on this machine: use it with --engine local")
        return _run_ray(args, out, max_steps)
    try:  # a step's JSON is a few hundred bytes; a line of many steps may be long
        lines = read_lines(args.inp, max(MAX_LINE_BYTES, 20_000 * max_steps))
    except OSError as e:
        raise UserError(f"cannot read {args.inp}: {e}") from None
    # The GL backend must be chosen before mujoco is imported, so the simulation is imported here.
    from exeplan.simulation.render import rendering_problem, select_gl_backend

    if args.render:
        backend = select_gl_backend(probe=True)
        problem = rendering_problem()
        if problem:
            raise UserError(f"--render: {problem}")
        if not backend and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise UserError("--render: neither EGL nor OSMesa could create an OpenGL context here (tried "
                            "MUJOCO_GL=egl and MUJOCO_GL=osmesa in a child process)")
        if not getattr(args, "quiet", False):
            print(f"rendering with MUJOCO_GL={backend or 'default'}", file=sys.stderr)
    from exeplan.simulation.validate import validate_lines

    jobs = 1 if args.viewer else getattr(args, "jobs", None)  # one viewer window, one process

    def results() -> Iterator[tuple[str, str | None, bool, str | None]]:
        for result in validate_lines(lines, args.render, jobs=jobs, viewer=args.viewer,
                                     check_preconditions=not args.no_preconditions,
                                     board_offset=args.board_offset, max_steps=max_steps):
            row = result.to_json()
            yield dump_line(row, {**row, "id": None}), result.id, result.success, result.failure

    return _write_results(args, out, results(), countable=True)


def _run_ray(args: argparse.Namespace, out: Any, max_steps: int) -> int:
    from exeplan.distributed import EngineError, input_files

    try:
        input_files(args.inp)  # before the output is opened: a missing input leaves no file
    except EngineError as e:
        raise UserError(str(e)) from None
    if args.render:
        from exeplan.simulation.render import rendering_problem, select_gl_backend

        select_gl_backend(probe=True)
        problem = rendering_problem()
        if problem:
            raise UserError(f"--render: {problem}")
    return _write_results(args, out, _ray_results(args, max_steps), countable=os.path.isfile(args.inp))


def _write_results(args: argparse.Namespace, out: Any, results: Iterator[tuple[str, str | None, bool, str | None]],
                   countable: bool) -> int:
    """Write each ``(line, plan id, success, failure)`` of ``results`` to ``out`` with a line (or a step of the
    bar) per plan, then the summary; ``countable``: the input can be read again for the bar's total."""
    quiet = getattr(args, "quiet", False)
    show_bar = bar_enabled(quiet)
    n = ok = 0
    with writing(out) as fh, progress(_count_lines(args.inp) if show_bar and countable else None,
                                      "simulate", enabled=show_bar) as bar:
        for line, plan_id, success, failure in results:
            fh.write(line)
            n += 1
            ok += success
            if not quiet:
                write_above(bar, f"{plan_id}: {'ok' if success else failure}")
            bar.update(1)
    _summary(args, n, ok)
    return 0


def _summary(args: argparse.Namespace, n: int, ok: int) -> None:
    """The summary line (always on stderr: it was there before ``--json``); with ``--json`` the object, on
    stdout unless the results go there."""
    report = Reporter(args, data_to_stdout=True)
    report.say(f"{ok}/{n} plans validated in simulation")
    report.stream = sys.stderr if is_stdout(args.out) else sys.stdout
    report.summary({"command": "simulate", "out": str(args.out), "plans": n, "validated": ok, "failed": n - ok})


def _count_lines(path: str) -> int | None:
    """The non-blank lines of ``path``, for the bar's total and ETA (``None`` if it cannot be read again)."""
    if path == STDIO:
        return None  # read once, as it comes
    try:
        with open(path, "rb") as fh:
            return sum(1 for raw in fh if raw.strip())
    except OSError:
        return None
