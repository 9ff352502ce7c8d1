"""``exeplan sweep``: one ``exeplan reproduce`` per seed, in parallel, and the spread of the headline numbers."""

from __future__ import annotations

import argparse
from typing import Any

from exeplan.commands import (
    Reporter,
    UserError,
    add_report_arguments,
    add_workspace_argument,
    needs,
    use_tracking_uri,
    workspace_of,
)
from exeplan.commands.reproduce import add_reproduce_settings, huric_setting
from exeplan.distributed import add_engine_arguments
from exeplan.limits import positive_int

#: ``exeplan sweep --help``: what the command does.
_DESCRIPTION = """\
Run 'exeplan reproduce' once per seed, each in WORKSPACE/seed-N (kept: a re-run reuses its cached stages),
--workers at a time - spawned processes here, or Ray tasks with --engine ray - and write WORKSPACE/sweep.json
and sweep.md (mean, min and max of each headline number over the seeds) and WORKSPACE/figures (each number
over the seeds). The sweep is one MLflow run with a child run per seed."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("sweep",
                       help="reproduce once per seed (in parallel) and report the spread of the headline numbers",
                       description=_DESCRIPTION)
    add_workspace_argument(p)
    p.add_argument("--seeds", type=int, nargs="+", required=True, metavar="SEED", help="one reproduce per seed")
    p.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help="seeds run at once (default: all; locally at most one per core; on Ray one CPU each)")
    add_engine_arguments(p, "the seeds run as tasks")
    # The reproduce settings every seed shares (its own --workers is the crowd size: --crowd-workers here).
    add_reproduce_settings(p, "--crowd-workers")
    add_report_arguments(p)  # --quiet: no line per seed started and done
    p.set_defaults(func=run)
    # Each seed is a whole reproduce: every extra it needs, and Ray's with --engine ray.
    needs(p, lambda a: ("train", "sim", "ray") if a.engine == "ray" else ("train", "sim"))


def run(args: argparse.Namespace) -> int:
    from exeplan.evaluation.reproduce import ReproduceConfig
    from exeplan.evaluation.sweep import markdown, sweep

    use_tracking_uri(args)
    ws = workspace_of(args)
    config = ReproduceConfig(workers=args.crowd_workers, instructions=args.instructions, volunteers=args.volunteers,
                             styles=args.styles, n_unlabelled=args.n_unlabelled, C=args.C, bootstrap=args.bootstrap,
                             simulate=not args.no_simulate, huric=huric_setting(args))
    report = Reporter(args)
    report.log(f"exeplan sweep: {len(set(args.seeds))} seeds in {ws.root} ({args.engine})")

    def log(*parts: Any, **_: Any) -> None:
        if not report.quiet:
            report.log(" ".join(str(p) for p in parts))

    try:
        result = sweep(ws, args.seeds, config, workers=args.workers, engine=args.engine, address=args.address,
                       track=not args.no_track, log=log)
    except Exception as e:
        from exeplan.distributed import EngineError, unwrap

        cause = unwrap(e)
        if isinstance(e, EngineError | ValueError):
            raise UserError(str(e)) from None
        raise UserError(f"a seed's reproduce failed ({type(cause).__name__}: {cause}); its log is "
                        f"{ws.root}/seed-N.log") from e
    report.say()
    report.say(markdown(result.seeds, result.summary), end="")
    report.say(f"\n{len(result.seeds)} seeds in {result.seconds:.0f} s; wrote {ws.root / 'sweep.json'}, "
               f"{ws.root / 'sweep.md'} and {ws.root / 'figures'}")
    if result.run_id:
        report.say(f"MLflow sweep run {result.run_id}")
    report.summary({"command": "sweep", "workspace": ws.root, **{k: getattr(result, k) for k in (
        "seeds", "summary", "per_seed", "seconds", "files", "run_id")}})
    return 0
