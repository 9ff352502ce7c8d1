"""Replaced by ``exeplan sweep`` (issue 17); kept so that the commands in older notes still run.

``python scripts/seeds.py [--seeds 1 2 3 4 5] [--root DIR]`` runs ``exeplan sweep --workspace DIR --seeds ...
--workers 1`` (one seed after another, as this script did); ``exeplan sweep --workers N`` or ``--engine ray``
runs them side by side. The per-seed numbers and the mean / min / max table are in ``DIR/sweep.json`` and
``DIR/sweep.md``.
"""

from __future__ import annotations

import argparse
import tempfile

from exeplan.cli import main as exeplan


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--root", default=None, help="where the workspaces go (default: a temp dir)")
    args = ap.parse_args(argv)
    root = args.root or tempfile.mkdtemp(prefix="exeplan-seeds-")
    return exeplan(["sweep", "--workspace", root, "--seeds", *map(str, args.seeds), "--workers", "1"])


if __name__ == "__main__":
    raise SystemExit(main())
