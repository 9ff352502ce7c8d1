"""What every dashboard page shares: the workspace, cache keys, safe text, and "not produced yet" notes.

The app is started as ``streamlit run app.py -- --workspace DIR`` (``exeplan dashboard`` does this);
``--workspace`` wins, else ``$EXEPLAN_WORKSPACE``, else ``./workspace`` (:meth:`Workspace.resolve`).

Caching: loaders are ``st.cache_data`` / ``st.cache_resource`` functions whose arguments include
:func:`mtimes` of the files they read, so an edit on disk (a new ingest, a new training run) is seen on
the next rerun without a stale cache, and an unchanged file is read once.

Safety: text that came from workers or from the person at the keyboard is shown through
:func:`md_escape` (Markdown with every special character escaped) or widgets that never interpret it
(``st.text``, ``st.code``, dataframes); no page passes such text with ``unsafe_allow_html``.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable, Iterable, Mapping
from functools import partial
from pathlib import Path
from typing import Any

import pandas as pd
import streamlit as st

from exeplan.extras import ExtraMissing
from exeplan.workspace import ENV_VAR, Workspace

#: Colours of the sub-goal labels (Streamlit's Markdown background colours), one place for every page.
LABEL_COLOURS: dict[str, str] = {"CleanSpot": "blue", "DrillHole": "orange", "InstallScrew": "green",
                                 "Other": "gray"}


def workspace_argument(argv: Iterable[str] | None = None) -> str | None:
    """The ``--workspace`` value among the script's arguments, if any (unknown arguments are ignored)."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--workspace", default=None)
    known, _ = parser.parse_known_args(list(sys.argv[1:] if argv is None else argv))
    return known.workspace


def current_workspace() -> Workspace:
    """The workspace the app was started on (see the module docstring)."""
    chosen = workspace_argument() or os.environ.get(ENV_VAR)
    return Workspace.resolve(chosen)


def mtimes(*paths: Path) -> tuple[tuple[str, int], ...]:
    """``((path, mtime_ns), ...)`` with ``-1`` for a missing file: the cache key of a loader.

    >>> mtimes(Path("/nonexistent/file"))
    (('/nonexistent/file', -1),)
    """
    out = []
    for p in paths:
        try:
            out.append((str(p), p.stat().st_mtime_ns))
        except OSError:
            out.append((str(p), -1))
    return tuple(out)


def tree_mtimes(folder: Path, pattern: str = "*") -> tuple[tuple[str, int], ...]:
    """:func:`mtimes` of every file matching ``pattern`` under ``folder`` (empty when it is missing)."""
    if not folder.exists():
        return ()
    return mtimes(*sorted(p for p in folder.rglob(pattern) if p.is_file()))


_MD_SPECIAL = re.compile(r"([\\`*_{}\[\]()#+\-.!|~<>$:=&\"'])")


def md_escape(text: str) -> str:
    """``text`` with every Markdown special character escaped, so that Markdown shows it literally.

    Streamlit already shows HTML tags in Markdown as text; escaping also stops emphasis, links,
    images (which would fetch a URL), colour directives and LaTeX in crowd or user text.

    >>> print(md_escape("*a* :red[b]"))
    \\*a\\* \\:red\\[b\\]
    """
    return _MD_SPECIAL.sub(r"\\\1", text).replace("\n", "  \n")


def highlight(text: str, label: str) -> str:
    """Markdown that shows escaped ``text`` on the background colour of sub-goal ``label``."""
    colour = LABEL_COLOURS.get(label, "gray")
    return f":{colour}-background[{md_escape(text)}]"


def not_yet(what: str, how: str) -> None:
    """Say plainly that something has not been produced yet and which command produces it."""
    st.info(f"Not produced yet: {what}. Run `{how}` first.", icon=":material/hourglass_empty:")


def produced(path: Path, what: str, how: str) -> bool:
    """Whether ``path`` exists; if not, say so with :func:`not_yet` (the page then leaves the part out)."""
    if path.exists():
        return True
    not_yet(what, how)
    return False


def tabbed(sections: Mapping[str, Callable[[], object]]) -> None:
    """One tab per section, in order, each drawn by its function (a page's parts side by side)."""
    for tab, draw in zip(st.tabs(list(sections)), sections.values(), strict=True):
        with tab:
            draw()


def workspace_page(title: str, sections: Mapping[str, Callable[[Workspace], object]]) -> None:
    """A page of the current workspace: its title, then one tab per section (each drawn from the workspace)."""
    ws = current_workspace()
    st.title(title)
    tabbed({name: partial(draw, ws) for name, draw in sections.items()})


def extra_missing(error: ExtraMissing) -> None:
    """Say which extra a part of the page needs (``error`` names it and the ``pip install`` line to run)."""
    st.warning(str(error), icon=":material/extension:")


# --- tables: one column naming style, rounded numbers -------------------------------------------------

#: Unit suffixes of snake_case column names, shown in parentheses ("work_time_s" -> "work time (s)").
_UNITS = {"s": "s", "ms": "ms", "usd": "USD", "mb": "MB", "pct": "%"}
_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])")


def column_label(name: object) -> str:
    """A column name in the dashboards' one style: lower-case words, the unit in parentheses.

    Names already in words are kept (they may hold acronyms: "MES", "SVM TC"); snake_case and
    CamelCase names of the stores' tables are turned into words; a leading ``n_`` (a count) is dropped.

    >>> [column_label(c) for c in ("work_time_s", "hourly_pay_usd", "n_words", "AssignmentId", "MES", "flag rate")]
    ['work time (s)', 'hourly pay (USD)', 'words', 'assignment id', 'MES', 'flag rate']
    """
    text = str(name)
    if "_" not in text and not _CAMEL.search(text):
        return text
    parts = [p for p in _CAMEL.sub("_", text).lower().split("_") if p]
    unit = _UNITS.get(parts[-1]) if len(parts) > 1 else None
    if unit is not None:
        parts = parts[:-1]
    if len(parts) > 1 and parts[0] == "n":
        parts = parts[1:]
    return " ".join(parts) + (f" ({unit})" if unit else "")


def readable(df: pd.DataFrame, digits: int = 2, rename: bool = True) -> pd.DataFrame:
    """``df`` with :func:`column_label` column names (unless not ``rename``: names that are identifiers,
    such as MLflow's metric names) and its float columns rounded to ``digits``."""
    out = df.rename(columns=column_label) if rename else df
    floats = [c for c in out.columns if pd.api.types.is_float_dtype(out[c])]
    return out.round(dict.fromkeys(floats, digits)) if floats else out


def show_table(df: pd.DataFrame, key: str, digits: int = 2, rename: bool = True, **kwargs: Any) -> None:
    """``st.dataframe`` of :func:`readable` ``df`` (no index, the page's width unless told otherwise).

    The numbers are rounded in the data *and* shown with ``digits`` decimals, so that a sort or a copy
    gives what the eye sees.
    """
    shown = readable(df, digits, rename)
    config = {c: st.column_config.NumberColumn(format=f"%.{digits}f") for c in shown.columns
              if pd.api.types.is_float_dtype(shown[c])}
    kwargs.setdefault("hide_index", True)
    kwargs.setdefault("width", "stretch")
    st.dataframe(shown, key=key, column_config={**config, **kwargs.pop("column_config", {})}, **kwargs)
