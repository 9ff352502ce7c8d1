"""The plan model: formulas as predicates, phi, Psi, MAP inference, the loss, the weight table."""

from __future__ import annotations

import numpy as np
import pytest

from exeplan.planning.mln import PREDICATES, EnumerationSolver, FormulaWeights, PlanModel, formula_holds, phi
from exeplan.vocabulary import FORMULAS, TASKS


def test_predicates_are_the_nine_formulas_of_table1() -> None:
    assert tuple(PREDICATES) == FORMULAS == (
        "CleanSpot", "DrillHole", "InstallScrew", "tranCD", "tranDC", "tranCI", "tranIC", "tranDI", "tranID")
    seq = ["DrillHole", "InstallScrew", "CleanSpot"]
    assert [f for f, p in PREDICATES.items() if p(seq)] == [
        "CleanSpot", "DrillHole", "InstallScrew", "tranIC", "tranDI"]
    assert not formula_holds("tranDC", seq)


def test_phi_counts_each_grounded_formula_once() -> None:
    x = phi(["CleanSpot", "DrillHole", "CleanSpot"])
    assert x.tolist() == [1, 1, 0, 1, 1, 0, 0, 0, 0]
    assert phi(["CleanSpot", "DrillHole", "tranCD"]).tolist() == phi(["CleanSpot", "DrillHole"]).tolist()
    with pytest.raises(ValueError):
        phi(["tranXY"])


def test_joint_feature_places_phi_in_the_task_block() -> None:
    m = PlanModel()
    x = phi(["DrillHole", "InstallScrew"])
    psi = m.joint_feature(x, "install").reshape(3, 9)
    assert psi[2].tolist() == x.tolist() and psi[:2].sum() == 0
    assert m.size_joint_feature == 27


def test_inference_is_argmax_and_loss_augmented_adds_delta() -> None:
    m = PlanModel()
    w = np.zeros(27)
    w[m.index("drill", "DrillHole")] = 1.0
    w[m.index("install", "InstallScrew")] = 2.0
    assert m.inference(phi(["DrillHole"]), w) == "drill"
    assert m.inference(phi(["DrillHole", "InstallScrew"]), w) == "install"
    # With a zero score gap the loss decides: any wrong task beats the right one.
    assert m.loss_augmented_inference(phi(["CleanSpot"]), "clean", np.zeros(27)) != "clean"


def test_loss_is_zero_for_the_same_task_and_the_executability_difference_otherwise() -> None:
    m = PlanModel()
    X = [phi(["DrillHole", "InstallScrew"]), phi(["InstallScrew"]), phi(["DrillHole"]), phi(["CleanSpot"])]
    Y = ["install", "install", "drill", "clean"]
    m.initialize(X, Y)
    assert m.loss("install", "install") == 0.0
    # Half of the install instructions also drill: reading them as a drill plan keeps a quarter.
    assert m.loss("install", "drill") == pytest.approx(1 - 0.5 * 0.5)
    assert m.loss("drill", "install") == pytest.approx(1.0)
    assert all(0.5 <= m.loss(a, b) <= 1.0 for a in TASKS for b in TASKS if a != b)


def test_enumeration_solver_breaks_ties_by_order() -> None:
    assert EnumerationSolver().argmax(["a", "b"], lambda c: 1.0) == "a"


def test_weight_table_round_trips_and_identifies_tasks() -> None:
    fw = FormulaWeights.from_vector(np.arange(27, dtype=float))
    assert FormulaWeights.from_json(fw.to_json()) == fw
    assert fw.row("clean")["CleanSpot"] == 9.0
    assert FormulaWeights.uniform().task_of(phi(["InstallScrew"])) == "install"
