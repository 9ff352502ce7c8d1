"""The paper's published numbers (Liu & Zhang, Tables 3, 4, 5 and section 4.3), for side-by-side reports.

Keys follow the shape of ``tables.json`` (DESIGN section 5.2) so that a cell of ours and the paper's
cell are found by the same path.
"""

from __future__ import annotations

from typing import Any, Final

_T3_ROWS: Final = ("CleanSpot", "DrillHole", "InstallScrew", "tranCD", "tranDC", "tranCI", "tranIC", "tranDI",
                   "Average")
# Columns: SVM-TC (p, r), SVM-nonTC (p, r), NB-TC (p, r), NB-nonTC (p, r).
_T3_VALUES: Final = (
    (0.95, 1.00, 0.90, 1.00, 0.94, 1.00, 0.85, 1.00),
    (1.00, 0.93, 1.00, 0.90, 0.88, 1.00, 0.83, 0.89),
    (0.98, 0.98, 0.97, 0.98, 1.00, 0.85, 0.92, 0.76),
    (0.98, 0.97, 0.95, 0.95, 0.97, 1.00, 0.89, 0.95),
    (1.00, 0.93, 1.00, 0.88, 0.97, 1.00, 0.88, 0.95),
    (1.00, 1.00, 1.00, 1.00, 0.97, 0.93, 0.89, 0.88),
    (1.00, 1.00, 0.94, 1.00, 0.97, 1.00, 0.89, 0.88),
    (1.00, 1.00, 0.93, 1.00, 1.00, 1.00, 1.00, 0.83),
    (0.99, 0.98, 0.96, 0.96, 0.96, 0.97, 0.89, 0.89),
)


def _table3() -> dict[str, Any]:
    out: dict[str, Any] = {"SVM": {"TC": {}, "nonTC": {}}, "NB": {"TC": {}, "nonTC": {}}}
    cols = (("SVM", "TC"), ("SVM", "nonTC"), ("NB", "TC"), ("NB", "nonTC"))
    for row, values in zip(_T3_ROWS, _T3_VALUES, strict=True):
        for i, (clf, space) in enumerate(cols):
            out[clf][space][row] = {"precision": values[2 * i], "recall": values[2 * i + 1]}
    return out


PAPER: Final[dict[str, Any]] = {
    "table3": _table3(),
    "table4": {
        "literal": {"drill": {"precision": 0.80, "recall": 0.47}, "clean": {"precision": 0.25, "recall": 1.00},
                    "install": {"precision": 0.96, "recall": 0.55}, "Average": {"precision": 0.67, "recall": 0.67}},
        "exeplan": {"drill": {"precision": 0.95, "recall": 0.92}, "clean": {"precision": 0.87, "recall": 1.00},
                    "install": {"precision": 0.96, "recall": 0.92}, "Average": {"precision": 0.93, "recall": 0.95}},
    },
    "table5": {
        "literal": {
            "drill": {"mes_precision": 0.94, "mes_recall": 0.75, "executable_proportion": 0.00},
            "clean": {"mes_precision": 1.00, "mes_recall": 0.88, "executable_proportion": 0.00},
            "install": {"mes_precision": 0.91, "mes_recall": 0.85, "executable_proportion": 0.08},
            "Average": {"mes_precision": 0.95, "mes_recall": 0.83, "executable_proportion": 0.03},
        },
        "exeplan": {
            "drill": {"mes_precision": 0.95, "mes_recall": 1.00, "executable_proportion": 1.00},
            "clean": {"mes_precision": 1.00, "mes_recall": 0.93, "executable_proportion": 0.92},
            "install": {"mes_precision": 0.98, "mes_recall": 0.98, "executable_proportion": 0.92},
            "Average": {"mes_precision": 0.98, "mes_recall": 0.97, "executable_proportion": 0.95},
        },
    },
    # Section 4.3: "only 3% of the plans are executable ... increased to 95%".
    "executability": {"literal": 0.03, "exeplan": 0.95},
}


def paper_value(path: tuple[str, ...]) -> float | None:
    """The paper's number at a ``tables.json`` path, or None where the paper has none.

    >>> paper_value(("table4", "exeplan", "Average", "recall"))
    0.95
    >>> paper_value(("table3", "SVM", "TC", "tranID", "precision")) is None
    True
    """
    node: Any = PAPER
    for key in path:
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return float(node) if isinstance(node, int | float) else None
