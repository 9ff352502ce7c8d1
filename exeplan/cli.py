"""The ``exeplan`` command: one subcommand per job (``exeplan --help`` lists them).

Each job lives in its own module under :mod:`exeplan.commands`, which adds its parser with
``register(subparsers)`` and sets ``func``; this module only assembles them and reports errors.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from exeplan import __version__
from exeplan.collection.versions import StoreError
from exeplan.commands import UserError, extras_needed
from exeplan.extras import ExtraMissing, extra_of, require
from exeplan.modelfiles import ModelError

#: The modules of :mod:`exeplan.commands`, in the order ``--help`` lists them (the pipeline's order).
COMMAND_MODULES: tuple[str, ...] = (
    "collection",
    "export",
    "annotate",
    "train",
    "plan",
    "simulate",
    "evaluate",
    "reproduce",
    "sweep",
    "dashboard",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="exeplan",
        description="Turn crowd-collected natural-language robot instructions into machine-executable plans.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"exeplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        importlib.import_module(f"exeplan.commands.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        require(*extras_needed(args), what=getattr(args, "extras_for", None))  # before any work
        return int(args.func(args) or 0)
    except ExtraMissing as e:
        print(f"exeplan: error: {e}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as e:  # an optional module imported past the up-front check
        missing = extra_of(e)
        if missing is None:
            raise
        print(f"exeplan: error: {missing}", file=sys.stderr)
        return 2
    except (UserError, ModelError) as e:  # a damaged model file is the user's to fix (retrain), as a bad option
        print(f"exeplan: error: {e}", file=sys.stderr)
        return 2
    except StoreError as e:  # a damaged corpus store, wherever it is read: say how to repair it
        print(f"exeplan: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("exeplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
