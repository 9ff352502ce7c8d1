"""``python -m exeplan.pipeline``: the stage graph as Mermaid, or written into ``docs/ARCHITECTURE.md``.

``--mermaid`` prints the diagram; ``--write PAGE`` replaces what stands between the page's two markers
(:data:`BEGIN`, :data:`END`) with the diagram and the tables of stages and artefacts, drawn from
:data:`exeplan.pipeline.stages.STAGES` now; ``--check PAGE`` exits 1 when the page is not what
``--write`` would make it.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from exeplan.pipeline.artifacts import ARTIFACTS, BATCH_PATTERN, Artifacts
from exeplan.pipeline.graph import mermaid
from exeplan.pipeline.stages import SOURCES, STAGES
from exeplan.workspace import Workspace, atomic_write_text

BEGIN = "<!-- stage graph: drawn by `python -m exeplan.pipeline --write docs/ARCHITECTURE.md`; do not edit -->"
END = "<!-- end of the stage graph -->"


def _files(name: str) -> str:
    """The files of artefact ``name`` as a reader finds them: relative to the workspace or the package."""
    if name == "crowd batches":
        return f"`crowd/{BATCH_PATTERN}`"
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp).resolve()
        package = Path(__file__).resolve().parents[1]
        out = []
        for p in Artifacts(Workspace(root)).paths(name):
            p = p.resolve()
            out.append(f"`{p.relative_to(root).as_posix()}`" if root in p.parents
                       else f"`exeplan/{p.relative_to(package).as_posix()}` (package data)")
        return ", ".join(out)


def section() -> str:
    """The page's generated part: the diagram, the stages and the artefacts (between the markers)."""
    lines = [BEGIN, "", "```mermaid", mermaid(STAGES, SOURCES).rstrip("\n"), "```", "",
             "| stage | what it does | reads | writes | its cache key's parameters |", "|---|---|---|---|---|"]
    lines += [f"| `{s.name}` | {s.doc} | {', '.join(s.inputs) or '–'} | {', '.join(s.outputs)} | "
              f"{', '.join(f'`{p}`' for p in s.params) or '–'} |" for s in STAGES]
    used = {a for s in STAGES for a in (*s.inputs, *s.outputs)}
    lines += ["", "| artefact | files (in the workspace unless said) |", "|---|---|"]
    lines += [f"| {name} | {_files(name)} |" for name in ARTIFACTS if name in used]
    return "\n".join([*lines, "", END])


def rewritten(page: str) -> str:
    """``page`` with its generated part replaced by :func:`section`; ValueError without the markers."""
    start, end = page.find(BEGIN), page.find(END)
    if start < 0 or end < start:
        raise ValueError(f"the page has no generated part: put the lines\n{BEGIN}\n{END}\nwhere it goes")
    return page[:start] + section() + page[end + len(END):]


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit status."""
    parser = argparse.ArgumentParser(prog="python -m exeplan.pipeline", description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--mermaid", action="store_true", help="print the stage graph as a Mermaid flowchart")
    group.add_argument("--write", metavar="PAGE", type=Path, help="draw the graph into PAGE between its markers")
    group.add_argument("--check", metavar="PAGE", type=Path, help="exit 1 unless PAGE's graph is drawn from now's")
    args = parser.parse_args(argv)
    if args.mermaid:
        sys.stdout.write(mermaid(STAGES, SOURCES))
        return 0
    page = (args.write or args.check).read_text(encoding="utf-8")
    try:
        new = rewritten(page)
    except ValueError as e:
        parser.error(f"{args.write or args.check}: {e}")
    if args.check:
        if new != page:
            print(f"{args.check}: the stage graph is out of date: run python -m exeplan.pipeline --write "
                  f"{args.check}", file=sys.stderr)
            return 1
        return 0
    atomic_write_text(args.write, new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
