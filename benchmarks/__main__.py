"""Run the benchmarks, print a readable table, write machine-readable results (see the package doc)."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import platform
import sys
import time
import traceback
from importlib import metadata
from pathlib import Path
from typing import Any

#: In the order they run (cheap first).
BENCHMARKS: tuple[str, ...] = ("import", "parse", "selftrain", "ssvm", "plan", "simulate", "scale", "scale-out",
                               "reproduce")
_LIBRARIES = ("numpy", "scipy", "scikit-learn", "spacy", "cvxpy", "mujoco", "mlflow", "pandas", "pyarrow", "ray")


def machine() -> dict[str, Any]:
    """The machine the figures were measured on."""
    versions = {}
    for lib in _LIBRARIES:
        try:
            versions[lib] = metadata.version(lib)
        except metadata.PackageNotFoundError:
            versions[lib] = None
    return {"cores": os.cpu_count(), "python": platform.python_version(), "platform": platform.platform(),
            "processor": platform.processor() or platform.machine(), "libraries": versions}


def _print_row(name: str, result: dict[str, Any], file: Any = None) -> None:
    """One benchmark: its time and first figures, then one line per target with the measured value.

    A benchmark's own ``table`` (a readable summary of all its figures) follows, on stderr.
    """
    file = file or sys.stdout
    figures = {k: v for k, v in result.items() if isinstance(v, int | float) and not isinstance(v, bool)
               and k != "seconds"}
    shown = ", ".join(f"{k}={v:.4g}" for k, v in list(figures.items())[:8])
    print(f"{name:<10} {result.get('seconds', 0):7.1f}s  {shown}", file=file)
    for t, ok in result.get("targets", {}).items():
        measured = ok.get("measured", ok.get("value"))
        value = f"{measured:.4g}" if isinstance(measured, int | float) else str(measured)
        print(f"{'':<20}{'met   ' if ok.get('met') else 'MISSED'} {t}: {value} (target {ok.get('target')})",
              file=file)
    file.flush()
    if isinstance(result.get("table"), str):
        print(result["table"], file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"benchmarks to run (default: all of "
                        f"{', '.join(BENCHMARKS)})")
    parser.add_argument("--quick", action="store_true", help="the smallest sizes (what CI runs)")
    parser.add_argument("--out", default="results.json",
                        help="where to write the JSON results ('-': the standard output, which then holds the "
                             "JSON only; the table goes to stderr)")
    parser.add_argument("--baseline", metavar="REF", default=None,
                        help="reproduce only: compare a fresh run of commit REF with this checkout's, stage by stage")
    args = parser.parse_args(argv)
    names = args.names or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        parser.error(f"unknown benchmark(s): {', '.join(unknown)}")
    if args.baseline and "reproduce" not in names:
        parser.error("--baseline is for the reproduce benchmark: python -m benchmarks reproduce --baseline REF")
    results: dict[str, Any] = {"machine": machine(), "quick": args.quick, "benchmarks": {}}
    failed = 0
    for name in names:
        print(f"running {name}{' (quick)' if args.quick else ''} ...", file=sys.stderr, flush=True)
        module = importlib.import_module(f"benchmarks.bench_{name.replace('-', '_')}")
        start = time.perf_counter()
        try:
            extra = {"baseline": args.baseline} if name == "reproduce" and args.baseline else {}
            result = module.run(quick=args.quick, **extra)
        except Exception as e:  # a broken benchmark is reported and fails the run, but the others still run
            result = {"error": f"{type(e).__name__}: {e}"}
            traceback.print_exc()  # where it broke, on stderr; the JSON keeps the one-line error
            failed += 1
        result["seconds"] = time.perf_counter() - start
        results["benchmarks"][name] = result
        _print_row(name, result, sys.stderr if args.out == "-" else sys.stdout)
        if "error" in result:
            print(f"           error: {result['error']}", file=sys.stderr)
    text = json.dumps(results, indent=2) + "\n"
    if args.out == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        from exeplan.workspace import atomic_write_text

        atomic_write_text(out, text)
        print(f"results written to {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
