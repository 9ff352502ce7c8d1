"""The ``exeplan`` subcommands, one module per job. Each module has ``register(subparsers)``.

These are faces over the stages' public functions: they parse arguments, call, and print.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from exeplan.workspace import OutputPathError, Workspace, check_output_file, incremental_open, partial_path

#: The path that means the standard input or output, as :data:`exeplan.lines.STDIO` (not imported from
#: there: every command imports this module, and ``exeplan.lines`` loads the schemas).
STDIO = "-"


class UserError(Exception):
    """An error the user can fix (bad file, bad option); ``exeplan`` prints it without a traceback."""


def add_workspace_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--workspace DIR`` option every job shares."""
    parser.add_argument("--workspace", metavar="DIR", default=None,
                        help="workspace folder (default: $EXEPLAN_WORKSPACE or ./workspace)")


#: What a command needs: extra names, or a function of the parsed arguments giving them.
Needs = tuple[str, ...] | Callable[[argparse.Namespace], Sequence[str]]


def needs(parser: argparse.ArgumentParser, extras: Needs) -> None:
    """Declare the extras (:mod:`exeplan.extras`) a command needs; ``exeplan`` checks them before it runs.

    ``extras`` is a tuple of names, or a function of the parsed arguments (``plan`` needs ``sim`` only
    with ``--simulate``).
    """
    parser.set_defaults(extras=extras, extras_for=parser.prog)


def extras_needed(args: argparse.Namespace) -> tuple[str, ...]:
    """The extras the parsed command needs (none when it declared none)."""
    declared: Any = getattr(args, "extras", ())
    return tuple(declared(args) if callable(declared) else declared)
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

    Write to the path returned: for a symlink it is the link's target, so the link is kept. ``-``
    (:data:`exeplan.lines.STDIO`) is the standard output, returned as ``Path("-")`` (see :func:`writing`).
    """
    if str(path) == STDIO:
        return Path(STDIO)
    try:
        return check_output_file(path, option)
    except OutputPathError as e:
        raise UserError(str(e)) from None


def is_stdout(out: str | os.PathLike[str] | None) -> bool:
    """Whether an output option names the standard output (``-``)."""
    return out is not None and str(out) == STDIO


def report_stream(out: str | os.PathLike[str] | None) -> IO[str]:
    """Where a command prints its summary: stderr when its output goes to stdout, else stdout."""
    return sys.stderr if is_stdout(out) else sys.stdout


@contextmanager
def writing(out: Path) -> Iterator[IO[str]]:
    """:func:`exeplan.workspace.incremental_open` for a command's JSON Lines output.

    A failure says where the lines written before it are kept (``OUT.partial``); an unreadable input
    (:class:`exeplan.lines.LineReadError`) or an unwritable output becomes a :class:`UserError`. For
    ``Path("-")`` the lines go to the standard output as they come (no partial file).
    """
    from exeplan.lines import LineReadError  # here: every command imports this module, few read lines

    if is_stdout(out):
        try:
            yield sys.stdout
            sys.stdout.flush()
        except LineReadError as e:
            raise UserError(str(e)) from None
        return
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
