"""The Markov-logic plan model (paper section 3.2 (2), eqs. 4-8; DESIGN 4.3).

The 9 formulas of Table 1 are predicates over a plan (an ordered sequence of sub-goals): a sub-goal
formula holds when the sub-goal occurs, ``tranXY`` when X is directly followed by Y. ``phi(x)`` is the
0/1 vector of the formulas an instruction grounds (the paper: "when a logic clause is true the feature
function value is 1, otherwise 0"). The joint feature ``Psi(x, y)`` places ``phi(x)`` in the block of
task ``y``, so that the weights ``W`` are a 3 x 9 table (the paper's Fig. 9) and the score of task ``y``
is ``W_y . phi(x)`` (eq. 8); the task is the argmax (eq. 7).

:class:`PlanModel` is the structured model in the pystruct sense (``joint_feature``, ``inference``,
``loss_augmented_inference``, ``loss``); the learner that fits ``w`` lives in
:mod:`exeplan.training.ssvm` and knows nothing of plans. MAP inference is an object of its own
(:class:`EnumerationSolver`, enough for 3 tasks), which another with the same ``argmax`` can replace.

The loss
--------
``Delta(y, y')`` is 0 when ``y == y'``. Otherwise it is the executability difference between the
intended task ``y`` and the predicted task ``y'``: a plan made for the intended task is executable for
it (executability 1), and a plan made for ``y'`` keeps the part of it that a ``y``-instruction shares
with ``y'``, which we measure as ``E[y, y']``, the share of the training instructions of task ``y``
whose formulas include the defining sub-goal of ``y'`` (an install instruction nearly always drills,
so reading it as a drill plan keeps much of it). Halving that share keeps a margin between every pair
of tasks::

    Delta(y, y') = 0                         if y == y'
    Delta(y, y') = 1 - E[y, y'] / 2          otherwise       (so Delta is in [1/2, 1])

``E`` is estimated once, in :meth:`PlanModel.initialize`, from the training data, and is a constant
during learning (a loss that moved with ``w`` would make the QP non-convex). Without initialisation
``E`` is 0, i.e. the 0/1 loss.

Examples
--------
>>> model = PlanModel()
>>> x = phi(["DrillHole", "InstallScrew"])
>>> x.tolist()
[0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
>>> w = np.zeros(model.size_joint_feature); w[model.index("install", "InstallScrew")] = 1.0
>>> model.inference(x, w)
'install'
>>> model.loss("install", "install"), model.loss("install", "drill")
(0.0, 1.0)
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any

import numpy as np
from numpy.typing import NDArray

from exeplan.modelfiles import check_finite, model_file, read_model_json
from exeplan.vocabulary import FORMULAS, SUBGOAL_OF_TASK, SUBGOALS, TASKS, formulas_of, transition_ends

FloatArray = NDArray[np.float64]


# --- the formulas as predicates over a plan ----------------------------------------------------------

def formula_holds(formula: str, subgoals: Sequence[str]) -> bool:
    """Whether the Table 1 ``formula`` is grounded by the ordered sub-goal sequence.

    >>> formula_holds("tranDC", ["DrillHole", "CleanSpot"]), formula_holds("tranCD", ["DrillHole", "CleanSpot"])
    (True, False)
    """
    if formula in SUBGOALS:
        return formula in subgoals
    first, second = transition_ends(formula)
    return any(a == first and b == second for a, b in pairwise(subgoals))


#: The 9 formulas of Table 1 as predicates ``plan -> bool``, in the paper's order.
PREDICATES: dict[str, Callable[[Sequence[str]], bool]] = {
    f: (lambda seq, _f=f: formula_holds(_f, seq)) for f in FORMULAS
}


def phi(formulas_or_subgoals: Iterable[str]) -> FloatArray:
    """The formula vector of an instruction: 1.0 for each Table 1 formula it grounds, in FORMULAS order.

    Accepts either the formula names (as disambiguation reports them) or the ordered sub-goal
    sequence (then the transitions are derived with :func:`exeplan.vocabulary.formulas_of`).

    >>> phi(["CleanSpot", "DrillHole", "tranCD"]).tolist() == phi(["CleanSpot", "DrillHole"]).tolist()
    True
    """
    items = list(formulas_or_subgoals)
    names = set(items) if any(i not in SUBGOALS for i in items) else set(formulas_of(items))
    unknown = names - set(FORMULAS)
    if unknown:
        raise ValueError(f"unknown formula(s): {', '.join(sorted(unknown))}")
    return np.array([1.0 if f in names else 0.0 for f in FORMULAS])


# --- MAP inference ----------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class EnumerationSolver:
    """Exact MAP by scoring every candidate (the task set has 3 members); ties go to the first."""

    def argmax(self, candidates: Sequence[Any], score: Callable[[Any], float]) -> Any:
        best, best_score = None, -np.inf
        for c in candidates:
            s = score(c)
            if s > best_score + 1e-12:
                best, best_score = c, s
        return best


# --- the structured model ------------------------------------------------------------------------------

class PlanModel:
    """Task identification as a structured model: ``x`` a formula vector, ``y`` a task name.

    Parameters
    ----------
    tasks : sequence of str
        The candidate outputs (default: the three tasks, in canonical order).
    solver : EnumerationSolver, optional
        The MAP inference method (default :class:`EnumerationSolver`).

    Attributes
    ----------
    size_joint_feature : int
        ``len(tasks) * 9``; ``w`` reshaped to ``(len(tasks), 9)`` is the Fig. 9 table.
    share_ : ndarray of shape (n_tasks, n_tasks)
        ``E[y, y']`` of the loss (module docstring); zeros until :meth:`initialize`.

    Examples
    --------
    >>> m = PlanModel()
    >>> m.joint_feature(phi(["CleanSpot"]), "clean").reshape(3, 9)[1].tolist()[:3]
    [1.0, 0.0, 0.0]
    """

    def __init__(self, tasks: Sequence[str] = TASKS, solver: EnumerationSolver | None = None) -> None:
        self.tasks = tuple(tasks)
        self.solver = solver if solver is not None else EnumerationSolver()
        self.n_formulas = len(FORMULAS)
        self.size_joint_feature = len(self.tasks) * self.n_formulas
        self.share_ = np.zeros((len(self.tasks), len(self.tasks)))

    def __repr__(self) -> str:
        return f"PlanModel(tasks={self.tasks!r})"

    # pystruct's hook: called by the learner before fitting.
    def initialize(self, X: Sequence[FloatArray], Y: Sequence[str]) -> None:
        """Estimate ``E`` of the loss from the training data (module docstring)."""
        share = np.zeros((len(self.tasks), len(self.tasks)))
        for i, y in enumerate(self.tasks):
            rows = [np.asarray(x) for x, t in zip(X, Y, strict=True) if t == y]
            if not rows:
                continue
            xs = np.vstack(rows)
            for j, t in enumerate(self.tasks):
                share[i, j] = float(xs[:, FORMULAS.index(SUBGOAL_OF_TASK[t])].mean())
        np.fill_diagonal(share, 1.0)
        self.share_ = share

    def index(self, task: str, formula: str) -> int:
        """Position of (task, formula) in ``w``."""
        return self.tasks.index(task) * self.n_formulas + FORMULAS.index(formula)

    def joint_feature(self, x: FloatArray, y: str) -> FloatArray:
        """``Psi(x, y)``: ``phi(x)`` in the block of task ``y``, zeros elsewhere."""
        out = np.zeros(self.size_joint_feature)
        k = self.tasks.index(y)
        out[k * self.n_formulas:(k + 1) * self.n_formulas] = x
        return out

    def scores(self, x: FloatArray, w: FloatArray) -> FloatArray:
        """``W_y . phi(x)`` for every task (eq. 8)."""
        return np.asarray(w, dtype=float).reshape(len(self.tasks), self.n_formulas) @ np.asarray(x, float)

    def inference(self, x: FloatArray, w: FloatArray) -> str:
        """MAP task ``argmax_y W_y . phi(x)`` (eq. 7)."""
        s = self.scores(x, w)
        return self.solver.argmax(self.tasks, lambda y: float(s[self.tasks.index(y)]))

    def loss(self, y: str, y_hat: str) -> float:
        """``Delta(y, y_hat)`` (module docstring)."""
        if y == y_hat:
            return 0.0
        return 1.0 - 0.5 * float(self.share_[self.tasks.index(y), self.tasks.index(y_hat)])

    def loss_augmented_inference(self, x: FloatArray, y: str, w: FloatArray) -> str:
        """The most violating task ``argmax_y' W_y' . phi(x) + Delta(y, y')`` (eq. 11)."""
        s = self.scores(x, w)
        return self.solver.argmax(self.tasks, lambda t: float(s[self.tasks.index(t)]) + self.loss(y, t))

    # pystruct's batch hooks: the learner calls these once per cutting-plane iteration instead of one
    # Python call per example (that loop was most of the SSVM's time).
    def batch_loss_augmented_inference(self, X: Sequence[FloatArray], Y: Sequence[str],
                                       w: FloatArray) -> list[str]:
        """:meth:`loss_augmented_inference` for every example at once (the same outputs)."""
        if not isinstance(self.solver, EnumerationSolver):  # another MAP method: ask it per example
            return [self.loss_augmented_inference(x, y, w) for x, y in zip(X, Y, strict=True)]
        y_idx = self._task_indices(Y)
        loss = 1.0 - 0.5 * self.share_
        np.fill_diagonal(loss, 0.0)
        values = np.asarray(X, dtype=float) @ np.asarray(w, dtype=float).reshape(len(self.tasks), -1).T
        values += loss[y_idx]
        # EnumerationSolver's rule, column by column: a later task wins only by more than 1e-12.
        best, best_value = np.zeros(len(y_idx), dtype=int), values[:, 0].copy()
        for k in range(1, len(self.tasks)):
            better = values[:, k] > best_value + 1e-12
            best[better], best_value[better] = k, values[better, k]
        return [self.tasks[k] for k in best]

    def batch_joint_feature(self, X: Sequence[FloatArray], Y: Sequence[str]) -> FloatArray:
        """``sum_i Psi(x_i, y_i)``."""
        out = np.zeros((len(self.tasks), self.n_formulas))
        np.add.at(out, self._task_indices(Y), np.asarray(X, dtype=float))
        return out.ravel()

    def batch_loss(self, Y: Sequence[str], Y_hat: Sequence[str]) -> FloatArray:
        """``Delta(y_i, y_hat_i)`` for every example."""
        loss = 1.0 - 0.5 * self.share_
        np.fill_diagonal(loss, 0.0)
        return loss[self._task_indices(Y), self._task_indices(Y_hat)]

    def _task_indices(self, Y: Sequence[str]) -> NDArray[np.intp]:
        pos = {t: k for k, t in enumerate(self.tasks)}  # a dict: tuple.index per example was a third of the time
        return np.fromiter((pos[y] for y in Y), dtype=np.intp, count=len(Y))

    def weight_table(self, w: FloatArray) -> dict[str, dict[str, float]]:
        """``w`` as ``{task: {formula: weight}}`` (the Fig. 9 table, JSON-ready)."""
        W = np.asarray(w, dtype=float).reshape(len(self.tasks), self.n_formulas)
        return {t: {f: float(W[i, j]) for j, f in enumerate(FORMULAS)} for i, t in enumerate(self.tasks)}


# --- the learned weights, as the planner reads them -----------------------------------------------------

@dataclass(frozen=True, slots=True)
class FormulaWeights:
    """The learned MLN weight table ``W`` (tasks x formulas), as stored in ``models/mln_weights.json``.

    Examples
    --------
    >>> fw = FormulaWeights.uniform()
    >>> fw.task_of(phi(["DrillHole"]))
    'drill'
    """

    table: tuple[tuple[float, ...], ...]
    tasks: tuple[str, ...] = TASKS
    formulas: tuple[str, ...] = FORMULAS

    @classmethod
    def uniform(cls) -> FormulaWeights:
        """A hand-made fallback: each task's own sub-goal weighs 1, every other formula 1/9."""
        rows = []
        for t in TASKS:
            rows.append(tuple(1.0 if f == SUBGOAL_OF_TASK[t] else 1 / 9 for f in FORMULAS))
        return cls(table=tuple(rows))

    @classmethod
    def from_vector(cls, w: FloatArray, tasks: Sequence[str] = TASKS) -> FormulaWeights:
        W = np.asarray(w, dtype=float).reshape(len(tasks), len(FORMULAS))
        return cls(table=tuple(tuple(float(v) for v in row) for row in W), tasks=tuple(tasks))

    @property
    def matrix(self) -> FloatArray:
        return np.array(self.table, dtype=float)

    def row(self, task: str) -> dict[str, float]:
        return dict(zip(self.formulas, self.table[self.tasks.index(task)], strict=True))

    def task_of(self, x: FloatArray) -> str:
        """``argmax_y W_y . phi(x)`` (ties go to the first task in canonical order)."""
        s = self.matrix @ np.asarray(x, dtype=float)
        return self.tasks[int(np.argmax(s))]

    def to_json(self) -> dict[str, Any]:
        return {"tasks": list(self.tasks), "formulas": list(self.formulas),
                "weights": {t: dict(zip(self.formulas, row, strict=True))
                            for t, row in zip(self.tasks, self.table, strict=True)}}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> FormulaWeights:
        tasks = tuple(data["tasks"])
        formulas = tuple(data["formulas"])
        if formulas != FORMULAS:
            raise ValueError("the weight table's formulas are not the 9 of Table 1 in order")
        if sorted(tasks) != sorted(TASKS):
            raise ValueError(f"the weight table's tasks are {list(tasks)}, not the 3 tasks {list(TASKS)}")
        table = tuple(tuple(float(data["weights"][t][f]) for f in formulas) for t in tasks)
        return cls(table=table, tasks=tasks, formulas=formulas)


def load_weights(path: str | os.PathLike[str]) -> FormulaWeights:
    """The weight table stored at ``path`` (``models/mln_weights.json``).

    Raises :class:`~exeplan.modelfiles.ModelError`, naming the file, if it is unreadable, truncated, of
    the wrong tasks or formulas, or holds a non-finite weight (a NaN row made every plan "drill").
    """
    data = read_model_json(path)
    with model_file(path):
        weights = FormulaWeights.from_json(data)
    for task, row in zip(weights.tasks, weights.table, strict=True):
        check_finite(row, path, f"the row of task {task!r}")
    return weights
