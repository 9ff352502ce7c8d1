"""The 1-slack structural SVM, trained by cutting planes (paper eqs. 8-11; Joachims, Finley & Yu 2009).

The learner knows nothing of plans. It fits ``w`` for any structured model that offers, as pystruct's
models do, ``size_joint_feature``, ``joint_feature(x, y)``, ``inference(x, w)``,
``loss_augmented_inference(x, y, w)``, ``loss(y, y_hat)`` and optionally ``initialize(X, Y)``.

The problem (eqs. 9-10)::

    min_{w, xi >= 0}  1/2 ||w||^2 + C xi
    s.t. for every (ybar_1, ..., ybar_n):
         1/n w . sum_i (Psi(x_i, y_i) - Psi(x_i, ybar_i)) >= 1/n sum_i Delta(y_i, ybar_i) - xi

Cutting planes: start with no constraint; each iteration finds every example's most violating output
(eq. 11, loss-augmented inference), adds the joint constraint they form to the working set, and
re-solves the QP over the working set. It stops when the new constraint is violated by at most
``tol`` beyond the current slack (then the solution is ``tol``-optimal for the full problem,
Joachims et al. Theorem 5). The working-set QP is one cvxpy problem built once with ``cp.Parameter``
matrices of ``max_iter`` rows; rows not yet in use hold the trivial constraint ``0 >= 0 - xi``.

Examples
--------
>>> import numpy as np
>>> from exeplan.planning.mln import PlanModel, phi
>>> X = [phi(["DrillHole"]), phi(["CleanSpot"]), phi(["DrillHole", "InstallScrew"])] * 3
>>> Y = ["drill", "clean", "install"] * 3
>>> svm = OneSlackSSVM(PlanModel(), C=10.0).fit(X, Y)
>>> svm.predict(X[:3])
['drill', 'clean', 'install']
>>> svm.score(X, Y)
1.0
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray
from sklearn.base import BaseEstimator

FloatArray = NDArray[np.float64]


class OneSlackSSVM(BaseEstimator):
    """1-slack structural SVM with cutting planes, scikit-learn style.

    Parameters
    ----------
    model : structured model
        Provides the joint feature, (loss-augmented) inference and the loss (module docstring).
    C : float
        Trade-off between the slack and the margin (eq. 9).
    tol : float
        Stop when the most violated constraint exceeds the slack by at most ``tol``.
    max_iter : int
        Most cutting-plane iterations (also the working set's capacity).
    solver : str
        The cvxpy solver for the working-set QP.
    verbose : bool
        Print one line per iteration.

    Attributes
    ----------
    w_ : ndarray of shape (model.size_joint_feature,)
        The learned weights.
    n_iter_ : int
        Cutting-plane iterations run.
    gap_ : float
        The last violation minus slack (``<= tol`` when converged).
    converged_ : bool
    objective_ : float
        ``1/2 ||w||^2 + C xi`` at the solution, with ``xi`` the exact 1-slack loss of ``w``.
    slack_ : float
        That exact slack, ``max(0, max_ybar mean(Delta) - w . mean(dPsi))``.
    history_ : list of dict
        Per iteration: ``iteration``, ``violation``, ``slack``, ``objective``, ``seconds``.
    fit_seconds_ : float
    """

    def __init__(self, model: Any, C: float = 1.0, tol: float = 1e-4, max_iter: int = 200,
                 solver: str = "CLARABEL", verbose: bool = False) -> None:
        self.model = model
        self.C = C
        self.tol = tol
        self.max_iter = max_iter
        self.solver = solver
        self.verbose = verbose

    # -- the most violated joint constraint ---------------------------------------------------------------
    def _cutting_plane(self, X: Sequence[Any], Y: Sequence[Any], psi_true: FloatArray,
                       w: FloatArray) -> tuple[FloatArray, float]:
        """``(g, h)`` of the most violated constraint ``w . g >= h - xi`` at ``w``."""
        n = len(X)
        m = self.model
        if all(hasattr(m, a) for a in ("batch_loss_augmented_inference", "batch_joint_feature", "batch_loss")):
            # One call per iteration rather than one per example (pystruct's batch hooks).
            Y_bar = m.batch_loss_augmented_inference(X, Y, w)
            g = psi_true.sum(axis=0) - m.batch_joint_feature(X, Y_bar)
            return g / n, float(np.sum(m.batch_loss(Y, Y_bar))) / n
        g = np.zeros_like(w)
        h = 0.0
        for x, y, pt in zip(X, Y, psi_true, strict=True):
            y_bar = self.model.loss_augmented_inference(x, y, w)
            g += pt - self.model.joint_feature(x, y_bar)
            h += self.model.loss(y, y_bar)
        return g / n, h / n

    def fit(self, X: Sequence[Any], Y: Sequence[Any]) -> OneSlackSSVM:
        """Learn ``w_`` from instances ``X`` and outputs ``Y`` by cutting planes."""
        X, Y = list(X), list(Y)
        if len(X) != len(Y) or not X:
            raise ValueError("X and Y must be non-empty and of the same length")
        if self.C <= 0 or self.tol <= 0 or self.max_iter < 1:
            raise ValueError("C and tol must be positive, max_iter at least 1")
        if hasattr(self.model, "initialize"):
            self.model.initialize(X, Y)
        d = int(self.model.size_joint_feature)
        psi_true = np.array([self.model.joint_feature(x, y) for x, y in zip(X, Y, strict=True)])

        # One QP for the whole run; each iteration only writes a new row into the parameters.
        cap = int(self.max_iter)
        G = cp.Parameter((cap, d), name="G", value=np.zeros((cap, d)))
        H = cp.Parameter(cap, name="H", value=np.zeros(cap))
        w_var = cp.Variable(d, name="w")
        xi = cp.Variable(nonneg=True, name="xi")
        problem = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(w_var) + self.C * xi),
                             [G @ w_var >= H - xi])

        w = np.zeros(d)
        slack = 0.0
        self.history_: list[dict[str, float]] = []
        self.converged_ = False
        start = time.perf_counter()
        g_rows, h_rows = np.zeros((cap, d)), np.zeros(cap)
        gap = np.inf
        for it in range(cap):
            g, h = self._cutting_plane(X, Y, psi_true, w)
            violation = h - float(w @ g)
            gap = violation - slack
            if it > 0 and gap <= self.tol:
                self.converged_ = True
                break
            g_rows[it], h_rows[it] = g, h
            G.value, H.value = g_rows, h_rows
            problem.solve(solver=self.solver)
            if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
                raise RuntimeError(f"working-set QP failed: {problem.status}")
            w = np.asarray(w_var.value, dtype=float)
            slack = max(0.0, float(xi.value))
            self.history_.append({"iteration": it + 1, "violation": float(violation), "slack": slack,
                                  "objective": float(problem.value),
                                  "seconds": time.perf_counter() - start})
            if self.verbose:
                print(f"iter {it + 1}: violation {violation:.6f} slack {slack:.6f} "
                      f"objective {problem.value:.6f}")
        self.n_iter_ = len(self.history_)
        self.gap_ = float(max(gap, 0.0)) if np.isfinite(gap) else float("nan")
        self.w_ = w
        # The exact 1-slack loss of the final w (the most violated constraint at w).
        g, h = self._cutting_plane(X, Y, psi_true, w)
        self.slack_ = max(0.0, h - float(w @ g))
        self.objective_ = 0.5 * float(w @ w) + self.C * self.slack_
        self.fit_seconds_ = time.perf_counter() - start
        return self

    def predict(self, X: Sequence[Any]) -> list[Any]:
        """MAP outputs for ``X`` under the learned ``w_``."""
        return [self.model.inference(x, self.w_) for x in X]

    def score(self, X: Sequence[Any], Y: Sequence[Any]) -> float:
        """Share of outputs predicted exactly."""
        pred = self.predict(X)
        return float(np.mean([p == y for p, y in zip(pred, Y, strict=True)]))


def n_slack_objective(model: Any, X: Sequence[Any], Y: Sequence[Any], C: float,
                      candidates: Sequence[Any], solver: str = "CLARABEL") -> tuple[FloatArray, float]:
    """Solve the same SVM directly as the n-slack QP, enumerating every output (for checking).

    ``min 1/2 ||w||^2 + C/n sum_i xi_i`` s.t. ``w . (Psi(x_i,y_i) - Psi(x_i,y)) >= Delta(y_i,y) - xi_i``
    for every ``i`` and candidate ``y``; its optimum equals the 1-slack optimum (Joachims et al.,
    Theorem 1). Returns ``(w, objective)``. The model must already be initialised as the 1-slack run was.
    """
    X, Y = list(X), list(Y)
    n, d = len(X), int(model.size_joint_feature)
    rows, lhs_index, rhs = [], [], []
    for i, (x, y) in enumerate(zip(X, Y, strict=True)):
        pt = model.joint_feature(x, y)
        for c in candidates:
            rows.append(pt - model.joint_feature(x, c))
            rhs.append(model.loss(y, c))
            lhs_index.append(i)
    # Each constraint's slack is picked by index (not through a dense rows x n selector matrix, which
    # grows with n^2 and would not fit at the benchmark's 16x size).
    w = cp.Variable(d)
    xi = cp.Variable(n, nonneg=True)
    prob = cp.Problem(cp.Minimize(0.5 * cp.sum_squares(w) + (C / n) * cp.sum(xi)),
                      [np.array(rows) @ w >= np.array(rhs) - xi[np.array(lhs_index)]])
    prob.solve(solver=solver)
    return np.asarray(w.value, dtype=float), float(prob.value)
