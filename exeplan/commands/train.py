"""``exeplan train``: the sub-goal detector, the MLN weights (SSVM) and the knowledge base."""

from __future__ import annotations

import argparse

from exeplan.commands import (
    Reporter,
    UserError,
    add_report_arguments,
    add_tracking_argument,
    add_workspace_argument,
    needs,
    use_tracking_uri,
    workspace_of,
)

#: ``exeplan train --help``: what the command does.
_DESCRIPTION = """\
Train the classifiers and the plan model on the workspace's corpus (the simulated crowd when there is none
yet), save them in WORKSPACE/models and log the run to MLflow."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("train", help="train the sub-goal detector, the MLN weights and the knowledge base",
                       description=_DESCRIPTION)
    p.add_argument("--C", type=float, default=1.0, help="SSVM trade-off C (default 1.0)")
    p.add_argument("--tol", type=float, default=1e-4, help="cutting-plane tolerance (default 1e-4)")
    p.add_argument("--max-iter", type=int, default=200, help="most cutting-plane iterations (default 200)")
    p.add_argument("--seed", type=int, default=7, help="random seed (default 7, the simulated crowd's)")
    p.add_argument("--labels", choices=("gold", "selftrain"), default="gold",
                   help="detector labels: the crowd's gold units, or 50 seeds + self-training (Algorithm 1) "
                        "(default: %(default)s)")
    p.add_argument("--no-track", action="store_true", help="do not log to MLflow")
    add_tracking_argument(p)
    add_workspace_argument(p)
    add_report_arguments(p, quiet=False)  # no progress bars to silence; the stage lines are the log
    p.set_defaults(func=run)
    needs(p, ("train",))  # cvxpy for the SSVM and matplotlib for its figure, even with --no-track


def run(args: argparse.Namespace) -> int:
    use_tracking_uri(args)
    from exeplan.training.pipeline import TrainConfig, train

    config = TrainConfig(C=args.C, tol=args.tol, max_iter=args.max_iter, seed=args.seed, labels=args.labels)
    report = Reporter(args)
    ws = workspace_of(args)
    try:
        result = train(ws, config, track=not args.no_track, log=report.log)
    except (FileNotFoundError, RuntimeError, ValueError) as e:
        raise UserError(str(e)) from None
    report.say(result.summary())
    if result.run_id:
        report.say(f"MLflow run {result.run_id}")
    report.summary({"command": "train", "workspace": ws.root, "models": ws.models,
                    **{k: getattr(result, k) for k in ("n_instructions", "n_units", "n_examples", "ssvm_iterations",
                                                       "ssvm_gap", "ssvm_objective", "ssvm_seconds",
                                                       "train_accuracy", "detector_accuracy", "data_hash",
                                                       "run_id")}})
    return 0
