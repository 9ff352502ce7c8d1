"""The ``exeplan`` subcommands, one module per job. Each module has ``register(subparsers)``.

These are faces over the stages' public functions: they parse arguments, call, and print.
"""

from __future__ import annotations

import argparse

from exeplan.workspace import Workspace


class UserError(Exception):
    """An error the user can fix (bad file, bad option); ``exeplan`` prints it without a traceback."""


def add_workspace_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--workspace DIR`` option every job shares."""
    parser.add_argument("--workspace", metavar="DIR", default=None,
                        help="workspace folder (default: $EXEPLAN_WORKSPACE or ./workspace)")


def workspace_of(args: argparse.Namespace) -> Workspace:
    return Workspace.resolve(getattr(args, "workspace", None))
