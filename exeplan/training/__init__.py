"""Training: sub-goal classifiers, the 1-slack structural SVM for MLN weights, MLflow tracking.

Public API
----------
- :func:`exeplan.training.pipeline.train` (``exeplan train``) with :class:`TrainConfig`: the detector,
  the MLN weights and the knowledge base, saved in ``WORKSPACE/models`` and logged to MLflow.
- :class:`exeplan.training.ssvm.OneSlackSSVM` -- the cutting-plane 1-slack SSVM (scikit-learn API), and
  :func:`~exeplan.training.ssvm.n_slack_objective`, the same objective solved directly (for checking).
- :func:`exeplan.training.figures.plot_weights` -- Fig. 9 as PNG.
"""

from exeplan.extras import require

require("train", what="exeplan.training")  # cvxpy, MLflow, matplotlib: the pip line to run when missing
