"""Control of the arm: damped-least-squares inverse kinematics, minimum-jerk trajectories, execution.

The IK runs on a model of the arm alone (compiled once) so that solving never disturbs the simulation;
the arm is the same MJCF as in the workcell, so the solutions are exact for it. Trajectories are planned
in Cartesian space (the flange's pose, z pointing down), sampled every :data:`IK_SAMPLE` seconds with a
minimum-jerk time law and solved point by point (each solve warm-started from the previous), and played
back by the joint-position actuators at the control rate :data:`CONTROL_DT`.

Examples
--------
>>> import numpy as np
>>> from exeplan.simulation.workcell import down_quat
>>> sol = solve_ik(np.array([0.55, 0.0, 1.0]), down_quat(0.0))
>>> sol.ok, sol.pos_err < 1e-3
(True, True)
>>> float(minimum_jerk(0.5))
0.5
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from exeplan.simulation.workcell import HOME_Q, JOINT_LIMITS, JOINTS, REST_Q, Workcell, _arm_xml, down_quat

#: The controller updates the actuator set-points at 100 Hz (5 physics steps of 2 ms).
CONTROL_DT: float = 0.01
#: Cartesian trajectories are solved by IK at this spacing and interpolated in joint space in between.
IK_SAMPLE: float = 0.05
#: IK tolerances: a pose the solver cannot reach within these is out of the arm's reach.
POS_TOL: float = 0.003
ROT_TOL: float = 0.03

_LO = np.array([JOINT_LIMITS[j][0] for j in JOINTS])
_HI = np.array([JOINT_LIMITS[j][1] for j in JOINTS])


class StepFailure(Exception):
    """A step could not be carried out; ``kind`` is one of :data:`exeplan.simulation.validate.KINDS`."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(f"{kind}: {message}")
        self.kind = kind
        self.message = message


@dataclass(frozen=True, slots=True)
class IKSolution:
    """Joint angles for a flange pose and how far they are from it (metres, radians)."""

    q: np.ndarray
    pos_err: float
    rot_err: float

    @property
    def ok(self) -> bool:
        return self.pos_err <= POS_TOL and self.rot_err <= ROT_TOL


@functools.lru_cache(maxsize=1)
def _ik_model() -> tuple[mujoco.MjModel, mujoco.MjData, int]:
    xml = f'<mujoco><compiler angle="radian" autolimits="true"/><worldbody>{_arm_xml()}</worldbody></mujoco>'
    m = mujoco.MjModel.from_xml_string(xml)
    return m, mujoco.MjData(m), m.site("flange").id


def flange_pose(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward kinematics: the flange's position and rotation matrix for joint angles ``q``."""
    m, d, site = _ik_model()
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    return d.site_xpos[site].copy(), d.site_xmat[site].reshape(3, 3).copy()


def solve_ik(pos: np.ndarray, quat: np.ndarray, q0: np.ndarray | None = None, *, max_iter: int = 80,
             damping: float = 0.03, rest: np.ndarray = REST_Q) -> IKSolution:
    """Damped least squares on the flange site's Jacobian (``mj_jacSite``), within the joint limits.

    ``dq = J^T (J J^T + lambda^2 I)^-1 e`` for the 6-D pose error ``e``; the arm's 7th degree of freedom
    is used in the null space to stay near the ``rest`` posture (elbow up, wrist rolls at zero), which
    keeps successive solutions of a trajectory on one branch. Each iterate is clipped to the joint limits.

    >>> from exeplan.simulation.workcell import down_quat
    >>> solve_ik(np.array([1.6, 0.0, 1.0]), down_quat(0.0)).ok  # far beyond the arm's reach
    False
    """
    # The same poses recur from plan to plan (each tool's slot, each spot's approach), and a solve depends
    # on its arguments only: the solution is kept, keyed by their exact bytes.
    key = (np.asarray(pos, dtype=float).tobytes(), np.asarray(quat, dtype=float).tobytes(),
           None if q0 is None else np.asarray(q0, dtype=float).tobytes(), max_iter, damping,
           np.asarray(rest, dtype=float).tobytes())
    sol = _IK_SOLVED.get(key)
    if sol is None:
        if len(_IK_SOLVED) >= IK_MEMO_SIZE:
            _IK_SOLVED.clear()
        sol = _IK_SOLVED[key] = _solve_ik(pos, quat, q0, max_iter, damping, rest)
    return IKSolution(sol.q.copy(), sol.pos_err, sol.rot_err)


#: Solutions :func:`solve_ik` keeps (all dropped when full).
IK_MEMO_SIZE: int = 1 << 16
_IK_SOLVED: dict[tuple[Any, ...], IKSolution] = {}


def _solve_ik(pos: np.ndarray, quat: np.ndarray, q0: np.ndarray | None, max_iter: int, damping: float,
              rest: np.ndarray) -> IKSolution:
    m, d, site = _ik_model()
    q = np.array(HOME_Q if q0 is None else q0, dtype=float)
    jacp = np.zeros((3, m.nv))
    jacr = np.zeros((3, m.nv))
    cur = np.zeros(4)
    dv = np.zeros(3)
    reg = damping**2 * np.eye(6)
    w = np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])  # orientation weighted like 0.3 m of lever arm
    jac = np.empty((6, 7))
    pe = re = math.inf
    for it in range(max_iter):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        ep = pos - d.site_xpos[site]
        mat = d.site_xmat[site]
        mujoco.mju_mat2Quat(cur, mat)
        mujoco.mju_subQuat(dv, quat, cur)  # rotation taking cur to quat, in the flange's frame
        er = mat.reshape(3, 3) @ dv  # the same in the world frame, as the Jacobian is
        pe, re = math.sqrt(ep @ ep), math.sqrt(er @ er)
        if pe < 5e-4 and re < 5e-3:
            break
        mujoco.mj_jacSite(m, d, jacp, jacr, site)
        jac[:3], jac[3:] = jacp, jacr
        jac *= w[:, None]
        err = np.concatenate([ep, er]) * w
        # The posture pull leaks into the task error through the damping: stop it once close.
        null = 0.05 * (rest - q) if it < 8 else np.zeros(7)
        # dq = J+ e + (I - J+ J) null, with J+ = J^T (J J^T + lambda^2 I)^-1: one solve, two right sides.
        y = np.linalg.solve(jac @ jac.T + reg, np.column_stack([err, jac @ null]))
        dq = jac.T @ (y[:, 0] - y[:, 1]) + null
        step = float(np.abs(dq).max())
        if step > 0.3:  # limit the step so that the linearisation stays valid
            dq *= 0.3 / step
        q = np.clip(q + dq, _LO, _HI)
    return IKSolution(q, pe, re)


def minimum_jerk(s: float | np.ndarray) -> float | np.ndarray:
    """The minimum-jerk time law 10 s^3 - 15 s^4 + 6 s^5 on [0, 1] (zero velocity and acceleration at ends)."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def _yaw_of(mat: np.ndarray) -> float:
    return math.atan2(mat[1, 0], mat[0, 0])


Monitor = Callable[[Workcell, float], None]


class Arm:
    """Plans and executes the arm's motions in a :class:`Workcell`, checking collisions as it goes.

    Parameters
    ----------
    cell : Workcell
        The simulation to act in.
    on_tick : callable, optional
        Called after every control tick with the cell (e.g. to record frames or sync a viewer).
    """

    def __init__(self, cell: Workcell, on_tick: Callable[[Workcell], None] | None = None) -> None:
        self.cell = cell
        self.q_cmd = cell.arm_q()
        self.on_tick = on_tick
        self.steps_per_tick = max(1, round(CONTROL_DT / cell.model.opt.timestep))
        self.monitors: list[Monitor] = []
        #: The tool in the hand; while crossing at the safe height any contact of it is a collision too.
        self.held_tool: str | None = None
        self._guard_tool = False

    @property
    def time(self) -> float:
        return float(self.cell.data.time)

    def pose(self) -> tuple[np.ndarray, float]:
        """The commanded flange position and yaw (the target the arm is tracking)."""
        p, mat = flange_pose(self.q_cmd)
        return p, _yaw_of(mat)

    def plan_line(self, goal: np.ndarray, yaw: float, duration: float, what: str) -> np.ndarray:
        """Joint waypoints for a straight flange move to ``goal`` at ``yaw``, minimum-jerk in time.

        Raises
        ------
        StepFailure
            ``unreachable`` when some point of the line cannot be reached by the arm.
        """
        p0, yaw0 = self.pose()
        dyaw = (yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi
        n = max(2, math.ceil(duration / IK_SAMPLE))
        qs = [self.q_cmd.copy()]
        q = self.q_cmd.copy()
        for s in minimum_jerk(np.linspace(0, 1, n + 1)[1:]):
            sol = solve_ik(p0 + s * (goal - p0), down_quat(yaw0 + s * dyaw), q, max_iter=40)
            if not sol.ok:
                sol = solve_ik(p0 + s * (goal - p0), down_quat(yaw0 + s * dyaw), q, max_iter=300)
            if not sol.ok:
                raise StepFailure("unreachable", f"{what}: out of the arm's reach (the IK leaves "
                                  f"{sol.pos_err * 1000:.0f} mm, {math.degrees(sol.rot_err):.1f} deg at "
                                  f"({', '.join(f'{v:.3f}' for v in goal)}))")
            q = sol.q
            qs.append(q)
        return np.array(qs)

    def run(self, waypoints: np.ndarray, duration: float, *, guard_tool: bool = False) -> None:
        """Play joint waypoints (equally spaced in time over ``duration``) through the actuators.

        With ``guard_tool``, a contact of the held tool with the board, rack or table is a collision
        (it is not while the tool works on a spot or sits down in its slot).
        """
        self._guard_tool = guard_tool
        try:
            self._run(waypoints, duration)
        finally:
            self._guard_tool = False

    def _run(self, waypoints: np.ndarray, duration: float) -> None:
        n_ticks = max(1, math.ceil(duration / CONTROL_DT))
        seg = len(waypoints) - 1
        for k in range(1, n_ticks + 1):
            u = k / n_ticks * seg
            i = min(int(u), seg - 1)
            f = u - i
            self.q_cmd = (1 - f) * waypoints[i] + f * waypoints[i + 1]
            self._tick()

    def hold(self, duration: float) -> None:
        """Keep the current set-point for ``duration`` seconds (dwell, settle)."""
        for _ in range(max(1, math.ceil(duration / CONTROL_DT))):
            self._tick()

    def _tick(self) -> None:
        cell = self.cell
        cell.data.ctrl[:] = self.q_cmd
        mujoco.mj_step(cell.model, cell.data, nstep=self.steps_per_tick)
        if cell.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            # MuJoCo resets a diverged state silently; a result read after that would be meaningless.
            raise StepFailure("error", "the physics became unstable (bad accelerations); the run was stopped")
        hits = cell.arm_collisions()
        if hits:
            link, body = hits[0]
            raise StepFailure("collision", f"the arm ({link.removeprefix('g_')}) hit the {body}")
        if self._guard_tool and self.held_tool is not None:
            body = cell.tool_collision(self.held_tool)
            if body is not None:
                raise StepFailure("collision", f"the held {self.held_tool} hit the {body} while crossing")
        for mon in self.monitors:
            mon(cell, CONTROL_DT)
        if self.on_tick is not None:
            self.on_tick(cell)

    def line(self, goal: np.ndarray, yaw: float, duration: float, what: str) -> None:
        """Move the flange along a straight line to ``goal`` (planned fully before moving)."""
        self.run(self.plan_line(goal, yaw, duration, what), duration)

    def travel(self, goal: np.ndarray, yaw: float, *, heights: Sequence[float], slow: float = 1.0,
               what: str) -> None:
        """Lift, cross over at a safe height, then descend to ``goal``.

        The first of ``heights`` at which all three legs are reachable is used (far corners of the
        board are below the arm's reach at the highest one). Everything is planned before the arm
        moves, so an unreachable goal fails before any motion.
        """
        failure: StepFailure | None = None
        for height in heights:
            try:
                legs = self._plan_travel(goal, yaw, height, slow, what)
            except StepFailure as f:
                failure = f  # the lowest height's, the closest the arm came
                continue
            for wp, t, cross in legs:
                self.run(wp, t, guard_tool=cross)
            return
        assert failure is not None
        raise failure

    def lift(self, heights: Sequence[float], slow: float, what: str) -> None:
        """Straight up to the first reachable of ``heights``."""
        p0, yaw = self.pose()
        failure: StepFailure | None = None
        for h in heights:
            if h <= p0[2] + 0.005:
                return
            t = max(0.2, (h - p0[2]) * 1.8) * slow
            try:
                wp = self.plan_line(np.array([p0[0], p0[1], h]), yaw, t, what)
            except StepFailure as f:
                failure = f
                continue
            self.run(wp, t)
            return
        assert failure is not None
        raise failure

    def _plan_travel(self, goal: np.ndarray, yaw: float, height: float, slow: float,
                     what: str) -> list[tuple[np.ndarray, float, bool]]:
        p0, yaw0 = self.pose()
        q_save = self.q_cmd.copy()
        plan: list[tuple[np.ndarray, float, bool]] = []
        try:
            if abs(height - p0[2]) > 0.005:
                t = max(0.15, abs(height - p0[2]) * 1.8) * slow
                wp = self.plan_line(np.array([p0[0], p0[1], height]), yaw0, t, what)
                plan.append((wp, t, False))
                self.q_cmd = wp[-1]
            above = np.array([goal[0], goal[1], height])
            t = max(0.25, float(np.linalg.norm(above - self.pose()[0])) * 1.25) * slow
            wp = self.plan_line(above, yaw, t, what)
            plan.append((wp, t, True))
            self.q_cmd = wp[-1]
            if abs(goal[2] - height) > 0.005:
                t = max(0.15, abs(height - goal[2]) * 1.8) * slow
                plan.append((self.plan_line(goal, yaw, t, what), t, False))
        finally:
            self.q_cmd = q_save
        return plan
