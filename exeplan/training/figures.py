"""The paper's Fig. 9: the learned MLN formula weights per task, as a heatmap (matplotlib, Agg).

Examples
--------
>>> import tempfile, pathlib
>>> from exeplan.planning.mln import FormulaWeights
>>> p = plot_weights(FormulaWeights.uniform(), pathlib.Path(tempfile.mkdtemp()) / "fig9.png")
>>> p.read_bytes()[:4] == b"\\x89PNG"
True
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: no display on servers and in CI
import matplotlib.pyplot as plt
import numpy as np

from exeplan.planning.mln import FormulaWeights
from exeplan.workspace import atomic_path


def plot_weights(weights: FormulaWeights, path: str | os.PathLike[str],
                 title: str = "MLN formula weights per task (Fig. 9)") -> Path:
    """Draw ``weights`` (tasks x formulas) as an annotated heatmap and write it as PNG."""
    W = weights.matrix
    lim = float(np.max(np.abs(W))) or 1.0
    fig, ax = plt.subplots(figsize=(9, 3.2), dpi=120)
    im = ax.imshow(W, cmap="RdBu_r", vmin=-lim, vmax=lim, aspect="auto")
    ax.set_xticks(range(len(weights.formulas)), labels=list(weights.formulas), rotation=30, ha="right")
    ax.set_yticks(range(len(weights.tasks)), labels=list(weights.tasks))
    for i in range(W.shape[0]):
        for j in range(W.shape[1]):
            ax.text(j, i, f"{W[i, j]:.3f}", ha="center", va="center", fontsize=8,
                    color="white" if abs(W[i, j]) > 0.6 * lim else "black")
    ax.set_title(title)
    fig.colorbar(im, ax=ax, fraction=0.03, pad=0.02)
    fig.tight_layout()
    target = Path(path)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return target
