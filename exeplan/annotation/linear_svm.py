"""A warm-startable linear SVM: the dual problem of liblinear's solver, keeping its dual variables between fits.

:class:`WarmLinearSVC` solves the problem scikit-learn's ``LinearSVC(loss="hinge", dual=True)`` solves
(liblinear's ``L2R_L1LOSS_SVC_DUAL``, Hsieh et al. 2008): one-vs-rest (one problem for two classes), for
each class ``c`` the L1-loss (hinge) SVM ``min 1/2 |w|^2 + 1/2 b^2 + C sum_i max(0, 1 - t_i (w . x_i + b))``
with ``t_i = +1`` for the class and ``-1`` otherwise; the intercept is a feature of constant value 1
(``intercept_scaling=1``), so it is regularised as liblinear's is. Its dual is the box-constrained
quadratic programme

    min_a  1/2 a^T Q a - sum_i a_i,   0 <= a_i <= C,   Q_ij = t_i t_j (x_i . x_j + 1),

and the stopping rule is liblinear's: the spread of the projected gradient over every sample (with 0 in
it), at most ``tol``. The primal optimum ``w`` is unique, so any solver that meets the rule returns the
same hyperplanes up to that tolerance (the tests compare with ``LinearSVC``).

Why another solver: with ``warm_start=True`` a fit starts from the previous fit's dual variables (the
first rows of ``X`` are taken to be the previous fit's samples; new rows start at 0). Self-training adds
one unit at a time and the optimum barely moves, so a refit is a small correction instead of a solve
from zero. Any feasible start gives the same optimum, so a warm start changes only the time.

Why not liblinear's coordinate descent itself: on these vectors it needs hundreds to thousands of sweeps
(``LinearSVC.n_iter_`` is 2750 on 4050 units) -- cheap in C, hopeless one coordinate at a time in
Python. The same dual is solved here by an active-set method whose steps are vectorised: the gradient of
every sample is one sparse product; the free variables and the violators are solved for together by
(preconditioned) conjugate gradients, a handful of matrix products; the step is cut at the first bound.

What a warm fit reuses, so that self-training's cost grows about linearly in the pool (issue 16: the fitted
exponent was 1.56 over 250 / 1000 / 4000 units): a one-vs-rest problem that the new rows do not violate is
not solved at all (liblinear's test over every row, from the previous fit's gradient range and the new rows'
gradients); the Gram rows of the samples that have been free, in a buffer that doubles; and a Cholesky
factor of a recent free set's ``K_FF + eps I``, which preconditions CG on the free sets near it (about 5
steps instead of 40) and is factorised anew once the free set has moved. BLAS runs on one thread in ``fit``.

Examples
--------
>>> import numpy as np
>>> X = np.array([[1.0, 0.0], [0.9, 0.1], [0.0, 1.0], [0.1, 0.9]])
>>> svm = WarmLinearSVC().fit(X, ["a", "a", "b", "b"])
>>> svm.predict(np.array([[1.0, 0.2], [0.0, 0.8]])).tolist()
['a', 'b']
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.linalg.lapack import dpotrf as _potrf
from scipy.linalg.lapack import dpotrs as _potrs
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.linear_model._base import LinearClassifierMixin

#: Free sets up to this size are solved with their dense ``Q_FF`` from the Gram cache (one BLAS product a
#: CG step instead of two sparse ones with their call overhead); larger ones matrix-free.
DENSE_BELOW: int = 2500
#: Most conjugate-gradient steps per sub-problem (a consistent one needs far fewer).
CG_MAX_ITER: int = 100


class WarmLinearSVC(LinearClassifierMixin, ClassifierMixin, BaseEstimator):
    """One-vs-rest hinge-loss linear SVM by dual coordinate descent, optionally warm-started.

    Parameters
    ----------
    C : float
        Trade-off between margin and errors (``LinearSVC``'s ``C``).
    tol : float
        Stop when the projected gradient's spread is at most ``tol`` (liblinear's ``eps``).
    max_iter : int
        Most outer iterations (working sets) per class.
    warm_start : bool
        Start from the previous fit's dual variables; the first rows of ``X`` must be the samples of that
        fit for it to help (any start is correct).

    Attributes
    ----------
    classes_ : ndarray
    coef_ : ndarray of shape (n_classes, n_features), or (1, n_features) for two classes
    intercept_ : ndarray of shape (n_classes,) or (1,)
    dual_coef_ : ndarray of shape (n_samples, n_problems)
        The dual variables ``a`` of each one-vs-rest problem (in ``[0, C]``).
    n_iter_ : int
        Outer iterations of the last fit, summed over the problems.
    """

    def __init__(self, C: float = 1.0, tol: float = 1e-5, max_iter: int = 20000, warm_start: bool = False) -> None:
        self.C = C
        self.tol = tol
        self.max_iter = max_iter
        self.warm_start = warm_start

    def fit(self, X: Any, y: Any) -> WarmLinearSVC:
        """Fit on ``X`` (dense or sparse) and labels ``y``; see ``warm_start``."""
        # One BLAS thread: the dense products and factorisations here are small (a few hundred rows), and
        # OpenBLAS's threads, waiting for each other on a busy shared machine, made a 130 x 130 Cholesky
        # 50x slower (12.7 ms against 0.27 ms).
        with _one_blas_thread():
            return self._fit(X, y)

    def _fit(self, X: Any, y: Any) -> WarmLinearSVC:
        X = sp.csr_matrix(X, dtype=np.float64)
        y = np.asarray(y)
        if X.shape[0] != len(y):
            raise ValueError(f"X has {X.shape[0]} rows but y has {len(y)} labels")
        classes, y_idx = np.unique(y, return_inverse=True)
        if len(classes) < 2:
            raise ValueError("WarmLinearSVC needs at least two classes")
        # liblinear: one problem for two classes (positive: classes_[1]), else one per class.
        targets = [1] if len(classes) == 2 else list(range(len(classes)))
        n, d = X.shape
        alpha = np.zeros((n, len(targets)))
        prev = getattr(self, "dual_coef_", None)
        if (self.warm_start and prev is not None and prev.shape[1] == len(targets)
                and np.array_equal(getattr(self, "classes_", None), classes) and prev.shape[0] <= n):
            alpha[: prev.shape[0]] = prev
        T = np.where(y_idx[:, None] == np.asarray(targets)[None, :], 1.0, -1.0)
        # A warm fit on the previous rows plus new ones (self-training's case): the previous problems'
        # optima still hold for those rows, so a problem the new rows do not violate needs no solve at all.
        warm = getattr(self, "_warm", None) if self.warm_start else None
        same = warm is not None and warm.extends(X, y_idx, classes, len(targets))
        gram = warm.gram if same else _Gram()
        gram.resize(X)
        coef = np.empty((len(targets), d))
        intercept = np.empty(len(targets))
        bounds = np.zeros((len(targets), 2))
        converged = np.zeros(len(targets), dtype=bool)
        self.n_iter_ = 0
        for k in range(len(targets)):
            if same and warm.converged[k]:
                m = warm.n_rows
                g_new = T[m:, k] * (X[m:] @ warm.coef[k] + warm.intercept[k]) - 1.0
                lo = min(warm.bounds[k, 0], float(g_new.min(initial=0.0)), 0.0)  # a = 0: pg = min(g, 0)
                hi = max(warm.bounds[k, 1], 0.0)
                if hi - lo <= self.tol:  # liblinear's test over every row holds at the previous optimum
                    coef[k], intercept[k], bounds[k], converged[k] = warm.coef[k], warm.intercept[k], (lo, hi), True
                    continue
            coef[k], intercept[k], its, bounds[k] = _solve(X, T[:, k], alpha[:, k], float(self.C), float(self.tol),
                                                           int(self.max_iter), gram, gram.factor(k))
            converged[k] = its < self.max_iter or bounds[k, 1] - bounds[k, 0] <= self.tol
            self.n_iter_ += its
        self.classes_ = classes
        self.coef_, self.intercept_, self.dual_coef_ = coef, intercept, alpha
        self._warm = (_WarmState(X, y_idx, classes, coef, intercept, bounds, converged, gram) if self.warm_start
                      else None)
        return self


_CONTROLLER: list[Any] = []


def _one_blas_thread() -> Any:
    """A context limiting BLAS to one thread (the threadpoolctl controller is made once, on first use)."""
    if not _CONTROLLER:
        from threadpoolctl import ThreadpoolController

        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0].limit(limits=1, user_api="blas")


class _WarmState:
    """What a warm fit keeps of the previous one: its rows, labels, optima and liblinear's gradient range."""

    def __init__(self, X: sp.csr_matrix, y_idx: np.ndarray, classes: np.ndarray, coef: np.ndarray,
                 intercept: np.ndarray, bounds: np.ndarray, converged: np.ndarray, gram: _Gram) -> None:
        # Copies: a caller changing its X in place between fits must not pass the check below.
        self.indptr, self.indices, self.data = X.indptr.copy(), X.indices.copy(), X.data.copy()
        self.n_rows, self.n_features = X.shape
        self.y_idx, self.classes, self.gram = y_idx, classes, gram
        self.coef, self.intercept, self.bounds, self.converged = coef, intercept, bounds, converged

    def extends(self, X: sp.csr_matrix, y_idx: np.ndarray, classes: np.ndarray, n_problems: int) -> bool:
        """Whether ``X``, ``y`` start with exactly the previous fit's rows and labels (one memory compare)."""
        m = self.n_rows
        if (X.shape[0] < m or X.shape[1] != self.n_features or len(self.converged) != n_problems
                or not np.array_equal(classes, self.classes) or not np.array_equal(y_idx[:m], self.y_idx)):
            return False
        nnz = self.indptr[m]
        return (np.array_equal(X.indptr[: m + 1], self.indptr) and np.array_equal(X.indices[:nnz], self.indices)
                and np.array_equal(X.data[:nnz], self.data))


class _Gram:
    """``x_i . x_j + 1`` for the samples that have been free, computed once and kept between warm fits.

    The free set moves by a few samples per refit; its ``Q_FF`` is then a lookup instead of a sparse
    product. The matrix lives in a buffer that doubles when full, so a sample joining costs its own row
    (one sparse product with the cached samples), not a copy of the whole matrix. The caller keeps the
    cache only while the rows it was computed from are unchanged (:meth:`_WarmState.extends`).
    """

    #: Beyond this many cached samples the cache starts over (its buffer is this squared, in floats).
    MAX_ROWS: int = 6000

    def __init__(self) -> None:
        self.rows = np.zeros(0, dtype=np.int64)  # sample index of each cached row
        self.pos = np.zeros(0, dtype=np.int64)  # cache row of each sample, -1 if none
        self._buf = np.zeros((0, 0))  # K is its top-left m x m block
        self._factors: dict[int, _Factor] = {}

    def factor(self, k: int) -> _Factor:
        """The preconditioner of problem ``k`` (kept with the cache: both hold while the rows are unchanged)."""
        return self._factors.setdefault(k, _Factor())

    def resize(self, X: sp.csr_matrix) -> None:
        n = X.shape[0]
        if len(self.pos) < n:
            self.pos = np.concatenate([self.pos, np.full(n - len(self.pos), -1, dtype=np.int64)])

    def block(self, X: sp.csr_matrix, F: np.ndarray) -> np.ndarray:
        """``K[F, F]`` (dense), computing the rows of the samples not cached yet."""
        new = F[self.pos[F] < 0]
        if len(new):
            m = len(self.rows)
            if m + len(new) > self.MAX_ROWS:
                self.__init__()  # type: ignore[misc]
                self.resize(X)
                new, m = F, 0
            if m + len(new) > len(self._buf):
                cap = min(self.MAX_ROWS, max(2 * len(self._buf), m + len(new), 256))
                buf = np.empty((cap, cap))
                buf[:m, :m] = self._buf[:m, :m]
                self._buf = buf
            Xn = X[new]
            rows = np.concatenate([self.rows, new])
            self._buf[m: m + len(new), : m + len(new)] = (Xn @ X[rows].T).toarray() + 1.0
            self._buf[: m, m: m + len(new)] = self._buf[m: m + len(new), : m].T
            self.pos[new] = np.arange(m, m + len(new))
            self.rows = rows
        ix = self.pos[F]
        return self._buf[np.ix_(ix, ix)]


class _Factor:
    """A Cholesky factor of ``K_SS + eps I`` for a recent free set ``S``: the preconditioner of the free sets
    near it.

    Without it conjugate gradients takes some 40 steps on ``Q_FF`` (repeated and near-repeated vectors make
    it ill-conditioned). ``(Q_FF + eps I)^-1 = T (K_FF + eps I)^-1 T``; for a free set ``F`` that differs
    from ``S`` by a few samples, the block of ``(K_SS + eps I)^-1`` on ``F & S`` (and Jacobi on the rest) is
    a symmetric positive definite preconditioner that differs from the exact inverse by a matrix of low
    rank, so CG needs a few steps more than that rank. The free set moves by a sample or two per refit, so
    one factorisation serves many refits; when ``F`` has moved too far it is factorised anew. A
    preconditioner changes how fast CG converges, never what it converges to.
    """

    #: Factorise anew when ``F`` and ``S`` differ by more than this many samples (or share of ``|F|``).
    MIN_MISMATCH: int = 8
    SHARE_MISMATCH: float = 0.05
    #: The ridge, relative to the largest diagonal entry (repeated samples make ``K_FF`` singular).
    RIDGE: float = 1e-9

    def __init__(self) -> None:
        self.S: np.ndarray | None = None
        self.pos = np.zeros(0, dtype=np.int64)  # position of each sample in S, -1 if none
        self.chol: np.ndarray | None = None  # lower triangular

    def preconditioner(self, F: np.ndarray, K: np.ndarray, n: int) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
        """``r -> M r`` for the free set ``F`` (``K = K_FF``; ``n`` samples in all)."""
        if len(self.pos) < n:
            self.pos = np.concatenate([self.pos, np.full(n - len(self.pos), -1, dtype=np.int64)])
        at = self.pos[F]
        inside = at >= 0
        n_in = int(inside.sum())
        mismatch = (len(F) - n_in) + (0 if self.S is None else len(self.S) - n_in)
        if self.S is None or mismatch > max(self.MIN_MISMATCH, self.SHARE_MISMATCH * len(F)):
            try:
                ridge = self.RIDGE * float(np.diag(K).max())
                chol, info = _potrf(K + ridge * np.eye(len(F)), lower=1, clean=1)
                self.chol = chol if info == 0 else None
            except np.linalg.LinAlgError:
                self.chol = None
            if self.S is not None:
                self.pos[self.S] = -1
            self.S = F.copy()
            self.pos[F] = np.arange(len(F))
            at, inside = self.pos[F], np.ones(len(F), dtype=bool)
        inv = 1.0 / np.diag(K)
        chol, size = self.chol, len(self.S)
        if chol is None:
            return lambda r, tF: inv * r
        idx = at[inside]

        def apply(r: np.ndarray, tF: np.ndarray) -> np.ndarray:
            z = inv * r
            u = np.zeros(size)
            u[idx] = (tF * r)[inside]
            z[inside] = tF[inside] * _potrs(chol, u, lower=1)[0][idx]
            return z

        return apply


def _projected(g: np.ndarray, a: np.ndarray, C: float) -> np.ndarray:
    """The projected gradient: 0 where a bound blocks the descent direction."""
    pg = g.copy()
    pg[(a <= 0.0) & (g > 0.0)] = 0.0
    pg[(a >= C) & (g < 0.0)] = 0.0
    return pg


def _spread(pg: np.ndarray) -> float:
    """liblinear's ``PGmax - PGmin``, with 0 in the range: a gradient uniform but non-zero (at the start,
    all -1) is no optimum; liblinear sees it move within its first sweep, a check at one point must not."""
    return float(max(pg.max(), 0.0) - min(pg.min(), 0.0))


def _solve(X: sp.csr_matrix, t: np.ndarray, a: np.ndarray, C: float, tol: float,
           max_iter: int, gram: _Gram, factor: _Factor) -> tuple[np.ndarray, float, int, tuple[float, float]]:
    """One binary problem from the dual start ``a`` (updated in place): ``(w, b, outer iterations, (min, max)
    of the final projected gradient)`` (the range is infinite when ``max_iter`` ran out).

    An active-set method: the free variables (and the violators, which join them) are solved for exactly
    by conjugate gradients on ``Q_FF a_F = 1 - Q_F,rest a_rest`` (matrix-free, two sparse products a step),
    then the step from the current point towards that solution is cut at the first bound it crosses (the
    objective falls along the whole segment, the dual stays feasible); a variable that reaches a bound
    leaves the free set. Each outer iteration ends with liblinear's test on every sample.
    """
    at = a * t
    w = np.asarray(X.T @ at).ravel()
    b = float(at.sum())
    for it in range(1, max_iter + 1):
        g = t * (X @ w + b) - 1.0
        pg = _projected(g, a, C)
        if _spread(pg) <= tol:
            return w, b, it, (float(pg.min()), float(pg.max()))
        free = (a > 0.0) & (a < C)
        F = np.flatnonzero(free | (np.abs(pg) > tol / 2.0))
        while True:
            tF, aF = t[F], a[F]
            if len(F) <= DENSE_BELOW:
                K = gram.block(X, F)
                step = _newton_step(None, None, tF, aF, g[F], tol, K, factor.preconditioner(F, K, len(a)), 10.0 * C)
            else:
                XF = X[F]
                step = _newton_step(XF, XF.T.tocsr(), tF, aF, g[F], tol, None, None)
            # The largest s in (0, 1] keeping aF + s * step inside [0, C].
            with np.errstate(divide="ignore", invalid="ignore"):
                lim = np.where(step < 0.0, -aF / step, np.where(step > 0.0, (C - aF) / step, np.inf))
            out = lim <= 0.0  # on a bound and pushed beyond it: it stays there; solve again without it
            if not out.any():
                break
            F = F[~out]
        # First the projected full step: many variables may reach a bound at once (in the keyword-only
        # space, repeated vectors with other labels put many at C). Kept if the dual objective falls;
        # otherwise the step cut at the first bound it crosses, along which the objective always falls.
        new = np.clip(aF + step, 0.0, C)
        delta = np.zeros(len(a))
        delta[F] = (new - aF) * tF
        dw = X.T @ delta
        db = float(delta.sum())
        if _dual(w + dw, b + db, a.sum() + float((new - aF).sum())) > _dual(w, b, a.sum()):
            s_max = float(min(1.0, lim.min()))
            new = np.clip(aF + s_max * step, 0.0, C)
            if s_max < 1.0:  # the blocking variables sit on their bounds exactly
                hit = lim <= s_max * (1.0 + 1e-12)
                new[hit & (step < 0.0)] = 0.0
                new[hit & (step > 0.0)] = C
            delta[F] = (new - aF) * tF
            dw = X.T @ delta  # one transposed product over all rows: cheaper than slicing out the rows of F
            db = float(delta.sum())
        a[F] = new
        w += dw
        b += db
    return w, b, max_iter, (-np.inf, np.inf)


def _dual(w: np.ndarray, b: float, a_sum: float) -> float:
    """The dual objective ``1/2 a^T Q a - sum a`` from ``w~ = (w, b) = sum a_i t_i (x_i, 1)``."""
    return 0.5 * (float(w @ w) + b * b) - a_sum


def _newton_step(XF: sp.csr_matrix | None, XFT: sp.csr_matrix | None, tF: np.ndarray, aF: np.ndarray, gF: np.ndarray,
                 tol: float, K: np.ndarray | None,
                 precondition: Callable[[np.ndarray, np.ndarray], np.ndarray] | None,
                 limit: float = np.inf) -> np.ndarray:
    """``x - a_F`` for ``x`` minimising the dual over the variables ``F`` (the others fixed).

    Conjugate gradients from ``a_F`` (so the step is the correction of the residual ``g_F``) with a Jacobi
    preconditioner, ``Q_FF`` applied matrix-free (``Q_FF v = t_F (X_F (X_F^T (t_F v)) + sum(t_F v))``).
    ``Q_FF`` is singular when samples repeat, but the system is consistent and CG reaches one of its
    solutions (all give the same ``w``). Written out rather than ``scipy.sparse.linalg.cg``: at these
    sizes the per-iteration checks of the library cost more than the two sparse products.
    """
    n = len(aF)
    if n == 0:
        return np.zeros(0)
    if K is not None:  # Q_FF = T K_FF T itself: one BLAS product a step instead of two sparse ones
        def apply(v: np.ndarray) -> np.ndarray:
            return tF * (K @ (tF * v))

        diag = np.diag(K).copy()
    else:
        assert XF is not None and XFT is not None

        def apply(v: np.ndarray) -> np.ndarray:
            u = tF * v
            return tF * (XF @ (XFT @ u) + u.sum())

        diag = np.asarray(XF.multiply(XF).sum(axis=1)).ravel() + 1.0
    inv = 1.0 / diag

    def jacobi(r: np.ndarray, tF: np.ndarray) -> np.ndarray:
        return inv * r

    if precondition is not None:
        x, solved = _cg(apply, precondition, tF, gF, tol)
        # Kept only when it solves the system. An inconsistent one (repeated vectors with both labels) has
        # no solution: the near-exact inverse blows its null-space part up (or stalls on it), where
        # Jacobi's capped CG drifts along it and the projected step then puts those variables on bounds.
        if solved and float(np.abs(x).max(initial=0.0)) <= limit:
            return x
    return _cg(apply, jacobi, tF, gF, tol)[0]


def _cg(apply: Callable[[np.ndarray], np.ndarray], precondition: Callable[[np.ndarray, np.ndarray], np.ndarray],
        tF: np.ndarray, gF: np.ndarray, tol: float) -> tuple[np.ndarray, bool]:
    """Preconditioned conjugate gradients for ``Q_FF x = -g_F`` from ``x = 0``: ``(x, whether it converged)``."""
    n = len(gF)
    x = np.zeros(n)  # the step
    r = -gF  # residual of Q_FF (a_F + x) = rhs at x = 0
    z = precondition(r, tF)
    p = z.copy()
    rz = float(r @ z)
    atol = tol / 4.0
    # Capped: with repeated vectors of both labels among the free variables the system is inconsistent,
    # CG then runs off along the null space, and the projected step puts those variables on their bounds.
    for _ in range(min(10 * n + 100, CG_MAX_ITER)):
        if float(np.abs(r).max()) <= atol:  # the stopping rule is on the largest gradient, not the norm
            return x, True
        q = apply(p)
        pq = float(p @ q)
        if pq <= 0.0:  # a direction of zero curvature: nothing more to gain along the Krylov space
            break
        step = rz / pq
        x += step * p
        r -= step * q
        z = precondition(r, tF)
        rz, rz_old = float(r @ z), rz
        p = z + (rz / rz_old) * p
    return x, float(np.abs(r).max()) <= atol
