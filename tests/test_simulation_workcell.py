"""The workcell's model: layout, Baxter's limits, state read-back, inverse kinematics, collision checks."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from exeplan.simulation.control import POS_TOL, Arm, StepFailure, flange_pose, minimum_jerk, solve_ik
from exeplan.simulation.workcell import (
    HOME_Q,
    JOINT_LIMITS,
    JOINTS,
    CellConfig,
    Usage,
    Workcell,
    build_mjcf,
    down_quat,
    spot_position,
    tool_slot,
)
from exeplan.vocabulary import SPOTS, TOOLS
from exeplan.world import World

BAXTER = {"s0": (-1.7016, 1.7016), "s1": (-2.147, 1.047), "e0": (-3.0541, 3.0541), "e1": (-0.05, 2.618),
          "w0": (-3.059, 3.059), "w1": (-1.5707, 2.094), "w2": (-3.059, 3.059)}


def test_arm_has_baxters_joint_limits_and_link_lengths() -> None:
    cell = Workcell(World())
    m = cell.model
    assert JOINT_LIMITS == BAXTER
    for j in JOINTS:
        assert tuple(m.jnt_range[m.joint(j).id]) == pytest.approx(BAXTER[j])
        assert m.jnt_limited[m.joint(j).id]
    mujoco.mj_kinematics(m, cell.data)
    cell.data.qpos[cell.arm_qadr] = 0
    mujoco.mj_kinematics(m, cell.data)
    pos = {j: cell.data.xanchor[m.joint(j).id].copy() for j in JOINTS}
    assert np.linalg.norm(pos["e1"] - pos["s1"]) == pytest.approx(0.37, abs=0.01)
    assert np.linalg.norm(pos["w1"] - pos["e1"]) == pytest.approx(0.37, abs=0.01)
    assert np.linalg.norm(cell.data.site_xpos[cell.flange_site] - pos["w1"]) == pytest.approx(0.23, abs=0.01)
    assert m.nu == 7


def test_model_is_primitives_only_and_tools_follow_the_world() -> None:
    xml = build_mjcf(World.from_json({"tools": ["brush", "driller"]}))
    assert "mesh" not in xml and "file=" not in xml
    cell = Workcell(World.from_json({"tools": ["brush", "driller"]}))
    assert set(cell.tool_bodies) == {"brush", "driller"}
    for spot in SPOTS:
        site = cell.model.site(f"spot_{spot.replace('-', '_')}").id
        assert cell.data.site_xpos[site][:2] == pytest.approx(spot_position(spot)[:2])


@pytest.mark.parametrize("usage", [Usage(), Usage(tools=frozenset({"brush"}), drill_spots=frozenset(), screws=0)])
def test_read_world_returns_the_initial_world(usage: Usage) -> None:
    world = World.from_json({"spots": {"center": {"dirty": True}, "upper-right": {"hole": True, "screw": True},
                                       "bottom-right": {"hole": True}},
                             "tools": ["brush", "rag", "screwdriver"]})
    cell = Workcell(world, usage=usage)
    assert cell.read_world() == world
    mujoco.mj_step(cell.model, cell.data, nstep=250)  # half a second: nothing drifts
    assert cell.read_world() == world


def test_ik_reaches_spots_and_rack_within_limits() -> None:
    lo = np.array([JOINT_LIMITS[j][0] for j in JOINTS])
    hi = np.array([JOINT_LIMITS[j][1] for j in JOINTS])
    targets = [spot_position(s) + np.array([0, 0, 0.2]) for s in SPOTS]
    targets += [tool_slot(t)[0] for t in TOOLS]
    for p in targets:
        sol = solve_ik(p, down_quat(0.0 if p[1] < 0.3 else math.pi / 2), max_iter=300)
        assert sol.ok, (p, sol)
        assert np.all(sol.q >= lo - 1e-9) and np.all(sol.q <= hi + 1e-9)
        fp, mat = flange_pose(sol.q)
        assert np.linalg.norm(fp - p) < POS_TOL
        assert mat[2, 2] < -0.99  # the flange points down


def test_ik_reports_an_unreachable_pose() -> None:
    sol = solve_ik(np.array([1.5, 0.0, 0.8]), down_quat(0.0), max_iter=200)
    assert not sol.ok and sol.pos_err > 0.1


def test_minimum_jerk_profile() -> None:
    s = np.linspace(0, 1, 11)
    v = minimum_jerk(s)
    assert v[0] == 0 and v[-1] == 1 and np.all(np.diff(v) >= 0)
    assert float(minimum_jerk(0.01)) < 1e-4  # starts with zero velocity


def test_trajectories_are_tracked_closely() -> None:
    cell = Workcell(World(), usage=Usage(tools=frozenset()))
    arm = Arm(cell)
    goal = spot_position("center") + np.array([0, 0, 0.25])
    arm.line(goal, 0.0, 1.0, "test")
    arm.hold(0.2)
    assert np.linalg.norm(cell.data.site_xpos[cell.flange_site] - goal) < 0.003


def test_driving_the_arm_into_the_board_is_a_collision() -> None:
    cell = Workcell(World(), usage=Usage(tools=frozenset()))
    arm = Arm(cell)
    with pytest.raises(StepFailure) as e:
        arm.travel(spot_position("center") - np.array([0, 0, 0.01]), 0.0, heights=(1.1,), what="crash")
    assert e.value.kind == "collision"
    assert "board" in e.value.message


def test_home_posture_is_collision_free() -> None:
    cell = Workcell(World(), CellConfig())
    assert cell.arm_q() == pytest.approx(HOME_Q)
    mujoco.mj_step(cell.model, cell.data, nstep=100)
    assert cell.arm_collisions() == []
