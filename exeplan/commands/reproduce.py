"""``exeplan reproduce``: the paper's evaluation end to end on the embedded simulated crowd."""

from __future__ import annotations

import argparse

from exeplan.commands import (
    Reporter,
    add_huric_argument,
    add_report_arguments,
    add_tracking_argument,
    add_workspace_argument,
    huric_of,
    needs,
    use_tracking_uri,
    workspace_of,
)
from exeplan.limits import positive_int, share
from exeplan.parallel import bar_enabled, default_jobs


def add_reproduce_settings(p: argparse.ArgumentParser, crowd_option: str = "--workers") -> None:
    """The settings of one reproduce, which ``exeplan sweep`` gives every seed (there ``--workers`` is the
    parallelism, so the crowd size is ``crowd_option`` = ``--crowd-workers``)."""
    p.add_argument(crowd_option, dest=crowd_option.lstrip("-").replace("-", "_"), type=int, default=800,
                   help="simulated crowd size (default 800, the paper's)")
    p.add_argument("--instructions", type=int, default=None,
                   help="plan-level instructions (default 3 per worker: 2400)")
    p.add_argument("--volunteers", type=int, default=20, help="lab volunteers, 3 instructions each (default 20)")
    p.add_argument("--styles", type=share, default=0.0, metavar="SHARE",
                   help="share of the crowd's honest workers who write in a style of their own: fragments, "
                        "speech, non-native, goal statements (default 0: none; e.g. 0.25)")
    p.add_argument("--n-unlabelled", type=int, default=4000, help="Algorithm 1's unlabelled units (default 4000)")
    p.add_argument("--C", type=float, default=1.0, help="structural SVM trade-off C (default 1.0)")
    p.add_argument("--bootstrap", type=int, default=1000,
                   help="bootstrap resamples for the intervals (default: %(default)s)")
    p.add_argument("--no-simulate", action="store_true", help="skip validating the plans in MuJoCo")
    p.add_argument("--no-track", action="store_true", help="do not log to MLflow")
    add_tracking_argument(p)
    add_huric_argument(p)


#: ``exeplan reproduce --help``: what the command does.
_DESCRIPTION = """\
Simulate the crowd, ingest it with quality control, parse, self-train the detectors (SVM and NB, TC and
nonTC), learn the MLN weights with the structural SVM, plan the lab set with exePlan and the literal baseline,
validate the plans in the MuJoCo workcell, and write WORKSPACE/reports (tables.json, tables.md, figures).
Stages whose inputs and parameters did not change are reused. Everything is logged to MLflow."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("reproduce", help="run every stage on the simulated crowd and reproduce the paper's tables",
                       description=_DESCRIPTION)
    add_workspace_argument(p)
    p.add_argument("--seed", type=int, default=7, help="the run's one seed (default 7)")
    add_reproduce_settings(p)
    p.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help=f"processes for the independent work (the four self-trained detectors, the plans "
                        f"simulated, the report's resamples; default: "
                        f"all cores, {default_jobs()} here); the outputs do not depend on N")
    add_report_arguments(p)  # --quiet: no progress bars on stderr, the stage lines stay
    p.set_defaults(func=run)
    needs(p, lambda a: ("train",) if a.no_simulate else ("train", "sim"))


def run(args: argparse.Namespace) -> int:
    use_tracking_uri(args)
    from exeplan.evaluation.reproduce import ReproduceConfig, reproduce
    from exeplan.evaluation.tables_md import print_tables

    ws = workspace_of(args)
    config = ReproduceConfig(seed=args.seed, workers=args.workers, instructions=args.instructions,
                             volunteers=args.volunteers, styles=args.styles, n_unlabelled=args.n_unlabelled, C=args.C,
                             bootstrap=args.bootstrap, simulate=not args.no_simulate, huric=huric_setting(args))
    report = Reporter(args)
    report.log(f"exeplan reproduce: workspace {ws.root}, seed {config.seed}")
    result = reproduce(ws, config, log=report.log, track=not args.no_track, jobs=args.jobs,
                       progress=bar_enabled(args.quiet))
    report.say()
    report.say(print_tables(result.tables))
    reused = result.reused
    seconds = sum(s.seconds for s in result.stages)
    report.say(f"\nstages reused: {', '.join(reused) if reused else 'none'}; total {seconds:.1f} s")
    report.say(f"reports: {ws.reports / 'tables.md'}")
    if result.run_id:
        report.say(f"MLflow run {result.run_id} (mlflow ui --backend-store-uri {ws.mlflow_uri})")
    report.summary({"command": "reproduce", "workspace": ws.root, "seed": config.seed, "stages": result.stages,
                    "reused": reused, "seconds": seconds, "reports": ws.reports, "run_id": result.run_id,
                    "tables": result.tables})
    return 0


def huric_setting(args: argparse.Namespace) -> str | None:
    """``--huric`` or ``$EXEPLAN_HURIC`` as the config's path (checked before any work)."""
    found = huric_of(args)
    return None if found is None else str(found)
