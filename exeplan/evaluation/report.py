"""Reports: Markdown tables of ours beside the paper's numbers."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any


def _fmt(v: Any) -> str:
    return f"{v:.2f}" if isinstance(v, int | float) and not isinstance(v, bool) else "–"


def markdown_table(rows: Mapping[str, Mapping[str, Any]], columns: Sequence[str],
                   paper: Mapping[str, Mapping[str, Any]] | None = None,
                   ci: Mapping[str, Mapping[str, tuple[float, float]]] | None = None) -> str:
    """A Markdown table with one row per key of ``rows`` and one column per metric.

    With ``paper``, each cell reads ``ours (paper)``; with ``ci``, ``ours [lo, hi]``.

    >>> print(markdown_table({"drill": {"precision": 0.5}}, ["precision"], paper={"drill": {"precision": 0.8}}))
    | | precision |
    |---|---|
    | drill | 0.50 (paper 0.80) |
    """
    lines = ["| | " + " | ".join(columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for name, cells in rows.items():
        out = []
        for c in columns:
            text = _fmt(cells.get(c))
            if ci is not None and c in ci.get(name, {}):
                lo, hi = ci[name][c]
                text += f" [{lo:.2f}, {hi:.2f}]"
            if paper is not None:
                text += f" (paper {_fmt(paper.get(name, {}).get(c))})"
            out.append(text)
        lines.append(f"| {name} | " + " | ".join(out) + " |")
    return "\n".join(lines)
