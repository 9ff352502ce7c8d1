"""Figures of the reports: the paper's Fig. 7 (top features), learning curves, confusion matrices.

All figures are drawn with matplotlib's Agg backend (no display needed) and saved atomically as PNG.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from exeplan.workspace import atomic_path


def _save(fig: plt.Figure, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def top_features_figure(features: Mapping[str, Sequence[tuple[str, float]]], path: Path,
                        title: str = "Top influential features per sub-goal classifier (paper Fig. 7)") -> Path:
    """One horizontal bar chart per label: the features with the largest weights for that label."""
    labels = list(features)
    fig, axes = plt.subplots(1, len(labels), figsize=(4.2 * len(labels), 6.5), squeeze=False)
    for ax, label in zip(axes[0], labels, strict=True):
        items = list(features[label])[::-1]
        names = [n for n, _ in items]
        weights = [w for _, w in items]
        ax.barh(range(len(items)), weights, color=["#3b7dd8" if w >= 0 else "#d8613b" for w in weights])
        ax.set_yticks(range(len(items)), names, fontsize=7)
        ax.set_title(label)
        ax.set_xlabel("weight")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def learning_curve_figure(curves: Mapping[str, Sequence[tuple[int, float]]], path: Path) -> Path:
    """Test precision against the number of self-labelled sentences added (Algorithm 1), one line per model."""
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, points in curves.items():
        if points:
            xs, ys = zip(*points, strict=True)
            ax.plot(xs, ys, marker=".", label=name)
    ax.set_xlabel("unlabelled sentences added")
    ax.set_ylabel("test precision")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Self-training learning curve")
    return _save(fig, path)


def confusion_figure(matrices: Mapping[str, tuple[Sequence[str], np.ndarray]], path: Path) -> Path:
    """Confusion matrices side by side; each value is (class names, counts with gold rows, predicted columns)."""
    fig, axes = plt.subplots(1, len(matrices), figsize=(4.4 * len(matrices), 4), squeeze=False)
    for ax, (name, (classes, counts)) in zip(axes[0], matrices.items(), strict=True):
        ax.imshow(counts, cmap="Blues")
        ax.set_xticks(range(len(classes)), classes, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(len(classes)), classes, fontsize=8)
        for (i, j), v in np.ndenumerate(counts):
            ax.text(j, i, str(int(v)), ha="center", va="center",
                    color="white" if v > counts.max() / 2 else "black", fontsize=8)
        ax.set_xlabel("predicted")
        ax.set_ylabel("gold")
        ax.set_title(name)
    fig.tight_layout()
    return _save(fig, path)


def confusion_counts(gold: Sequence[str | None], predicted: Sequence[str | None],
                     classes: Sequence[str]) -> np.ndarray:
    """Counts with gold in rows and predictions in columns; a value outside ``classes`` is not counted.

    >>> confusion_counts(["a", "b", "b"], ["a", "a", "b"], ["a", "b"]).tolist()
    [[1, 0], [1, 1]]
    """
    index = {c: i for i, c in enumerate(classes)}
    counts = np.zeros((len(classes), len(classes)), dtype=int)
    for g, p in zip(gold, predicted, strict=True):
        if g in index and p in index:
            counts[index[g], index[p]] += 1
    return counts
