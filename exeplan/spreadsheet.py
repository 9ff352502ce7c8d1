"""Spreadsheet safety of the CSV files exeplan writes for people to open (CSV / formula injection).

A spreadsheet program runs a cell that starts with ``=``, ``+``, ``-`` or ``@`` as a formula, and some
treat a leading tab or carriage return the same way; a crowd worker's answer such as
``=HYPERLINK("http://evil.example/?"&A1, "click")`` would run on the requester's machine. As OWASP
advises, such a cell is written with a single quote in front (the spreadsheet shows the text, the quote
hidden). Plain numbers (``-3``, ``+1.5e3``) are left alone: they are not formulas, and machine readers
of the file need them as they are.

Every CSV writer meant for people goes through :func:`escape_cell` (the export's ``*.csv``, the review
file, the MLN weight table). Parquet and JSON Lines keep the values verbatim, and so do the files
machines read: the AMT batch *input* CSVs of ``exeplan collection hits`` (AMT pastes each cell into the
HIT page, where a quote would show to the worker) and the simulated crowd's batch-results files (they
are byte-for-byte what AMT writes).

Examples
--------
>>> escape_cell('=HYPERLINK("http://x.example","x")')
'\\'=HYPERLINK("http://x.example","x")'
>>> escape_cell("-3.5"), escape_cell("- drill slowly"), escape_cell("Drill a hole."), escape_cell(7)
('-3.5', "'- drill slowly", 'Drill a hole.', 7)
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Final

import pandas as pd

#: First characters that make a spreadsheet evaluate a cell (OWASP's list).
FORMULA_START: Final[tuple[str, ...]] = ("=", "+", "-", "@", "\t", "\r")
_NUMBER: Final = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def escape_cell(value: object) -> object:
    """``value`` with a ``'`` in front if a spreadsheet would run it as a formula; others unchanged."""
    if isinstance(value, str) and value.startswith(FORMULA_START) and not _NUMBER.fullmatch(value):
        return "'" + value
    return value


def escape_row(values: Iterable[object]) -> list[object]:
    """:func:`escape_cell` of every value of a row."""
    return [escape_cell(v) for v in values]


def escape_frame(df: pd.DataFrame) -> pd.DataFrame:
    """A copy of ``df`` with every text cell passed through :func:`escape_cell`."""
    out = df.copy()
    for col in out.columns:
        if out[col].dtype == object or pd.api.types.is_string_dtype(out[col]):
            out[col] = [escape_cell(v) for v in out[col]]
    return out
