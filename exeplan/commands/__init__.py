"""The ``exeplan`` subcommands, one module per job. Each module has ``register(subparsers)``.

These are faces over the stages' public functions: they parse arguments, call, and print.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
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


#: ``--quiet``'s meaning, the same in every command that has it.
QUIET_HELP = "no progress bars and no per-item lines; the summary (and any error) is still printed"
#: ``--json``'s meaning, the same in every command that has it.
JSON_HELP = ("print the summary as one JSON object on stdout in place of the readable summary (on stderr "
             "when the output itself goes to the standard output, --out -); progress and log lines go to "
             "stderr")


def add_report_arguments(parser: argparse.ArgumentParser, quiet: bool = True) -> None:
    """``--quiet`` (unless ``quiet`` is False: a command with nothing to silence) and ``--json``.

    The two mean the same in every command (:data:`QUIET_HELP`, :data:`JSON_HELP`); a command prints
    through a :class:`Reporter`, which applies them.
    """
    if quiet:
        parser.add_argument("--quiet", "-q", action="store_true", help=QUIET_HELP)
    parser.add_argument("--json", action="store_true", help=JSON_HELP)


def plain(obj: Any) -> Any:
    """``obj`` as JSON values: dataclasses as objects, paths as strings, numpy numbers as numbers.

    For ``--json`` summaries made of a stage's report objects (which are frozen dataclasses).
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | set | frozenset):
        return [plain(v) for v in (sorted(obj) if isinstance(obj, set | frozenset) else obj)]
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if getattr(obj, "ndim", 0) and hasattr(obj, "tolist"):  # a numpy array
        return plain(obj.tolist())
    if hasattr(obj, "item") and callable(obj.item) and not isinstance(obj, bool | int | float | str):
        obj = obj.item()  # a numpy scalar
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None  # JSON has no NaN
    if obj is None or isinstance(obj, bool | int | str):
        return obj
    return str(obj)


class Reporter:
    """Prints a command's lines as ``--quiet`` and ``--json`` ask (:func:`add_report_arguments`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (``quiet`` and ``json`` are read if present).
    data_to_stdout : bool
        The command's output itself goes to the standard output (``--out -``): everything else then goes
        to stderr, the JSON summary included.

    Readable lines (:meth:`say`) go to stdout, or nowhere with ``--json``; per-item lines (:meth:`detail`)
    as readable lines, and not with ``--quiet``; log lines of the work (:meth:`log`) to stdout, or to
    stderr with ``--json``; :meth:`summary` prints the JSON object with ``--json`` and nothing without.
    """

    def __init__(self, args: argparse.Namespace, data_to_stdout: bool = False) -> None:
        self.json = bool(getattr(args, "json", False))
        self.quiet = bool(getattr(args, "quiet", False))
        self.stream: IO[str] = sys.stderr if data_to_stdout else sys.stdout

    def say(self, *parts: Any, end: str = "\n") -> None:
        """A readable line of the summary."""
        if not self.json:
            print(*parts, end=end, file=self.stream, flush=True)

    def detail(self, *parts: Any) -> None:
        """A per-item line (a file written, a plan simulated): dropped by ``--quiet`` and ``--json``."""
        if not self.quiet:
            self.say(*parts)

    def log(self, message: str) -> None:
        """A line of the work's progress (a stage started, a stage done): stderr with ``--json``."""
        print(message, file=sys.stderr if self.json else self.stream, flush=True)

    def summary(self, data: dict[str, Any]) -> None:
        """With ``--json``: ``data`` as one line of JSON (:func:`plain` values)."""
        if self.json:
            print(json.dumps(plain(data), ensure_ascii=False, allow_nan=False, default=str), file=self.stream,
                  flush=True)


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


#: ``--huric``'s meaning, the same in every command that has it.
HURIC_HELP = ("HuRIC 2.1 folder (holding en/), evaluation only: false sub-goal detections on real robot commands "
              "(default: $EXEPLAN_HURIC; HuRIC is not shipped with exeplan, and with neither the HuRIC numbers "
              "are skipped)")


def add_huric_argument(parser: argparse.ArgumentParser) -> None:
    """``--huric DIR`` (:data:`HURIC_HELP`); read it with :func:`huric_of`."""
    parser.add_argument("--huric", default=None, metavar="DIR", help=HURIC_HELP)


def huric_of(args: argparse.Namespace) -> Path | None:
    """The HuRIC folder ``--huric`` or ``$EXEPLAN_HURIC`` names (None: neither); a folder without HuRIC in it
    is the user's error, found before any work."""
    from exeplan.annotation.huric import huric_folder

    try:
        return huric_folder(getattr(args, "huric", None))
    except FileNotFoundError as e:
        raise UserError(str(e)) from None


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
