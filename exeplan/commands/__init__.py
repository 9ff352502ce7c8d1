"""The ``exeplan`` subcommands, one module per job. Each module has ``register(subparsers)``.

These are faces over the stages' public functions: they parse arguments, call, and print.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from exeplan.workspace import OutputPathError, Workspace, check_output_file, incremental_open, partial_path


class UserError(Exception):
    """An error the user can fix (bad file, bad option); ``exeplan`` prints it without a traceback."""


def add_workspace_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--workspace DIR`` option every job shares."""
    parser.add_argument("--workspace", metavar="DIR", default=None,
                        help="workspace folder (default: $EXEPLAN_WORKSPACE or ./workspace)")


def add_tracking_argument(parser: argparse.ArgumentParser) -> None:
    """``--tracking-uri URI``: the MLflow store or server the runs go to (``MLFLOW_TRACKING_URI`` for short)."""
    parser.add_argument("--tracking-uri", metavar="URI", default=None,
                        help="MLflow tracking server or store for the runs, e.g. http://mlflow.lab:5000 "
                             "(default: $MLFLOW_TRACKING_URI, else the workspace's own mlflow.db)")


def use_tracking_uri(args: argparse.Namespace) -> None:
    """Make ``--tracking-uri`` this process's (and its workers') ``MLFLOW_TRACKING_URI``."""
    uri = getattr(args, "tracking_uri", None)
    if uri:
        os.environ["MLFLOW_TRACKING_URI"] = uri


def workspace_of(args: argparse.Namespace) -> Workspace:
    return Workspace.resolve(getattr(args, "workspace", None))


def output_file(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """The checked file an output option names (:func:`exeplan.workspace.check_output_file`), before any work.

    Write to the path returned: for a symlink it is the link's target, so the link is kept.
    """
    try:
        return check_output_file(path, option)
    except OutputPathError as e:
        raise UserError(str(e)) from None


@contextmanager
def writing(out: Path) -> Iterator[IO[str]]:
    """:func:`exeplan.workspace.incremental_open` for a command's JSON Lines output.

    A failure says where the lines written before it are kept (``OUT.partial``); an unreadable input
    (:class:`exeplan.lines.LineReadError`) or an unwritable output becomes a :class:`UserError`.
    """
    from exeplan.lines import LineReadError  # here: every command imports this module, few read lines

    try:
        with incremental_open(out) as fh:
            yield fh
    except BaseException as e:
        if partial_path(out).exists():
            print(f"exeplan: the lines written before the failure are kept in {partial_path(out)}", file=sys.stderr)
        if isinstance(e, LineReadError):
            raise UserError(str(e)) from None
        if isinstance(e, OSError):
            raise UserError(f"cannot write {out}: {e}") from None
        raise
