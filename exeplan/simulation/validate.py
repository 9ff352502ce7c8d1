"""Validation of plans by executing them in the simulated workcell (DESIGN section 5.3).

Each plan runs from its own world. Before a step runs, its hard preconditions are checked with the one
rule set of :func:`exeplan.world.violations`, applied to the world *read from the simulation*
(:meth:`~exeplan.simulation.workcell.Workcell.read_world`: dust grains inside the spot, the hole geom,
the tool hanging in its rack slot), not to the world the plan predicted. A step then runs as motion
primitives: take the tool from the rack, the step's action sequence (``act``: place, sweep / drill /
take screw, install, leave), and return the tool. Afterwards the step's effect is checked in the
simulation (the spot state :func:`exeplan.world.apply` promises must be what the simulation shows).

Success
-------
A plan succeeds when every step ran without failure and the task's goal holds in the final world read
back from the simulation: ``goal_holds(task, spot, final_world)``, where ``spot`` is the location of the
plan's *last instructed* step of the task's sub-goal (a drill task: the last instructed DrillHole). When
the plan has no instructed step of that sub-goal, its last inferred one is used; when it has none at all
the goal is not reached.

Failures
--------
``failure`` is ``null`` or ``"<kind>: <what happened>"``, where kind is one of :data:`KINDS`:

* ``bad plan`` - the line is not a plan, or a step's MES lacks loc / tool / act, or names an unknown
  action;
* ``unreachable`` - a pose on the way (above a spot, at a rack slot) is out of the arm's reach (the
  inverse kinematics leaves a residual above 3 mm / 0.03 rad);
* ``collision`` - an arm link touched the board, the rack or the table;
* ``missing tool`` - the step's tool is not on the rack (the world lacks it, or it was not returned);
* ``precondition violated`` - another hard precondition fails in the simulated state (a dirty spot
  to drill, no hole to install in, a hole already there, ...);
* ``effect not achieved`` - the step ran but the simulation does not show its effect (dust left in the
  spot, the drill never pressed on the board, the screw fell over because there is no hole);
* ``goal not reached`` - every step ran, but the task's goal does not hold at its spot;
* ``error`` - anything unexpected (reported, never raised: a plan never crashes the simulator).

Examples
--------
>>> from exeplan.plans import MES, Plan, Step
>>> from exeplan.world import World
>>> step = Step("CleanSpot", "instructed", MES(loc="center", act=("place", "sweep", "leave"), tool="brush"))
>>> plan = Plan("p1", "exeplan", "clean", ("CleanSpot",), ("CleanSpot",), (), (step,), 1.0, True, None,
...             World.from_json({"spots": {"center": {"dirty": True}}}))
>>> result = validate_plan(plan)
>>> result.success, result.final_world["spots"]["center"]["dirty"]
(True, False)
"""

from __future__ import annotations

import math
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from exeplan.limits import MAX_PLAN_STEPS, check_steps
from exeplan.lines import InputLine, check_object, loads
from exeplan.lines import line_id as dict_id
from exeplan.plans import Plan, PlanFormatError, Step
from exeplan.simulation.control import Arm, StepFailure
from exeplan.simulation.workcell import (
    HOME_Q,
    SCREW_HEAD,
    SCREW_LENGTH,
    SPOT_RADIUS,
    SWEEP_DIRECTION,
    TOOL_SPECS,
    CellConfig,
    Usage,
    Workcell,
    down_quat,
    tool_slot,
)
from exeplan.vocabulary import ACTION_ALIASES, ACTIONS_FOR, CLEAN, DRILL, INSTALL, SPOTS, SUBGOAL_OF_TASK, TASKS
from exeplan.world import apply, goal_holds, violations

if TYPE_CHECKING:  # rendering is imported only when asked for (it needs OpenGL)
    from exeplan.simulation.render import Recorder, RenderConfig, ViewerSync

KINDS: tuple[str, ...] = ("bad plan", "unreachable", "collision", "missing tool", "precondition violated",
                          "effect not achieved", "goal not reached", "error")
#: Flange heights for crossing between rack and board, highest first: a held tool (and screw) clears
#: every surface at the first; the lower ones are for the far corners, where the arm's reach is shorter.
TRAVEL_HEIGHTS: tuple[float, ...] = (1.16, 1.12, 1.08, 1.04)
TRAVEL_Z: float = TRAVEL_HEIGHTS[0]
DRILL_DWELL: float = 0.30  # seconds of bit-on-board contact that make a hole
SEAT_TOL: float = 0.004  # metres between screw axis and hole centre that still seat the screw


@dataclass(frozen=True, slots=True)
class SimResult:
    """The outcome of executing one plan (one line of ``exeplan simulate``'s output).

    ``failure_kind`` (one of :data:`KINDS`) and ``wall_seconds`` are for programs; the JSON line holds
    the contract's keys only.
    """

    id: str | None
    success: bool
    final_world: dict[str, Any] | None
    failure: str | None
    events: tuple[dict[str, Any], ...] = ()
    sim_seconds: float = 0.0
    failure_kind: str | None = None
    wall_seconds: float = field(default=0.0, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The output line of DESIGN section 5.3.

        >>> SimResult("a1", False, None, "bad plan: not JSON").to_json()["failure"]
        'bad plan: not JSON'
        """
        return {"id": self.id, "success": self.success, "final_world": self.final_world,
                "failure": self.failure, "events": list(self.events),
                "sim_seconds": round(self.sim_seconds, 3)}


def usage_of(plan: Plan) -> Usage:
    """What executing ``plan`` can move: its steps' tools, drilled spots and screws (for a smaller model)."""
    tools = frozenset(s.mes.tool for s in plan.steps if s.mes.tool is not None)
    return Usage(tools=tools, drill_spots=frozenset(s.mes.loc for s in plan.steps
                                                    if s.subgoal == DRILL and s.mes.loc is not None),
                 screws=sum(1 for s in plan.steps if s.subgoal == INSTALL))


def goal_spot(plan: Plan) -> str | None:
    """The spot where the plan's task goal is checked: its last instructed step of the task's sub-goal.

    >>> from exeplan.plans import MES
    >>> from exeplan.world import World
    >>> s1 = Step("DrillHole", "inferred", MES(loc="center"))
    >>> s2 = Step("InstallScrew", "instructed", MES(loc="center"))
    >>> goal_spot(Plan("x", "exeplan", "drill", (), (), (), (s1, s2), 1.0, True, None, World()))
    'center'
    """
    if plan.task not in TASKS:
        return None
    subgoal = SUBGOAL_OF_TASK[plan.task]
    for origin in ("instructed", "inferred"):
        for step in reversed(plan.steps):
            if step.subgoal == subgoal and step.origin == origin:
                return step.mes.loc
    return None


class _Execution:
    """One plan's run: the cell, the arm, the events, and the primitives of the three sub-goals."""

    def __init__(self, plan: Plan, config: CellConfig, *, check_preconditions: bool,
                 on_tick: Callable[[Workcell], None] | None,
                 on_key: Callable[[Workcell, str], None] | None) -> None:
        self.plan = plan
        self.cell = Workcell(plan.world, config, usage_of(plan))
        self.arm = Arm(self.cell, on_tick)
        self.check_preconditions = check_preconditions
        self.on_key = on_key
        self.events: list[dict[str, Any]] = []
        self.rng = np.random.default_rng(config.seed)
        self.step_index = -1
        self.held: str | None = None  # the tool in the arm's hand
        self.screw: str | None = None  # the screw on the screwdriver's tip
        self.tip_offset = np.zeros(3)  # the working point (tool tip, or the screw's tip) in the flange frame
        self.slow = 1.0
        self.off = np.asarray(config.board_offset, dtype=float)

    # --- bookkeeping ------------------------------------------------------------------------------

    def event(self, action: str, **info: Any) -> None:
        ev: dict[str, Any] = {"t": round(self.arm.time, 3), "step": self.step_index, "action": action}
        ev.update(info)
        self.events.append(ev)
        if self.on_key is not None:
            self.on_key(self.cell, f"{self.step_index:02d}_{action.replace(' ', '_')}")

    def _flange_for(self, tip: np.ndarray, yaw: float) -> np.ndarray:
        """The flange position that puts the working point at ``tip`` with the flange at ``yaw``."""
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, down_quat(yaw))
        return tip - mat.reshape(3, 3) @ self.tip_offset

    def _measure_tip_offset(self) -> None:
        """Where the working point sits in the flange frame (measured, so grasp errors do not matter)."""
        d, site = self.cell.data, self.cell.flange_site
        if self.screw is not None:
            b = self.cell.model.body(self.screw).id
            point = d.xpos[b] - d.xmat[b].reshape(3, 3)[:, 2] * SCREW_LENGTH
        elif self.held is not None:
            point = d.site_xpos[self.cell.model.site(f"{self.held.replace(' ', '_')}_tip").id]
        else:
            self.tip_offset = np.zeros(3)
            return
        self.tip_offset = d.site_xmat[site].reshape(3, 3).T @ (point - d.site_xpos[site])

    def _near_yaw(self, yaw: float) -> float:
        """``yaw`` or ``yaw + pi``, whichever is closer to the current one (tool heads are symmetric)."""
        cur = self.arm.pose()[1]
        best = min((yaw, yaw + math.pi, yaw - math.pi),
                   key=lambda y: abs((y - cur + math.pi) % (2 * math.pi) - math.pi))
        return (best + math.pi) % (2 * math.pi) - math.pi

    def _goto_tip(self, tip: np.ndarray, yaw: float, what: str) -> None:
        self.arm.travel(self._flange_for(tip, yaw), yaw, heights=TRAVEL_HEIGHTS, slow=self.slow, what=what)

    def _line_tip(self, tip: np.ndarray, yaw: float, duration: float, what: str) -> None:
        self.arm.line(self._flange_for(tip, yaw), yaw, duration * self.slow, what)

    def _leave(self, what: str) -> None:
        self.arm.lift(TRAVEL_HEIGHTS, self.slow, what)

    # --- tools ------------------------------------------------------------------------------------------

    def _to_slot(self, tool: str, doing: str) -> tuple[str, np.ndarray]:
        """Move the flange over ``tool``'s rack slot and settle there; the tool's name in the model and the
        slot's position."""
        pos, yaw = tool_slot(tool)
        yaw = self._near_yaw(yaw)
        self.arm.travel(pos, yaw, heights=TRAVEL_HEIGHTS, slow=self.slow, what=f"{doing} the {tool}")
        self.arm.hold(0.04)
        return tool.replace(" ", "_"), pos

    def take_tool(self, tool: str) -> None:
        n, _ = self._to_slot(tool, "taking")
        self.cell.switch(f"rack_{n}", False)
        self.cell.switch(f"hold_{n}", True)  # at the current relative pose: a rigid grasp
        self.held = self.arm.held_tool = tool
        self._measure_tip_offset()
        self.event("take tool", tool=tool)
        self._leave(f"lifting the {tool}")

    def return_tool(self) -> None:
        tool = self.held
        if tool is None:
            return
        n, pos = self._to_slot(tool, "returning")
        self.cell.switch(f"hold_{n}", False)
        # Back into the slot exactly (tracking errors of successive uses must not add up), as it is turned.
        _, quat = self.cell.relative_pose(self.cell.rack_body, self.cell.tool_bodies[tool])
        rack = self.cell.data.xmat[self.cell.rack_body].reshape(3, 3)
        self.cell.switch(f"rack_{n}", True, (rack.T @ (pos - self.cell.data.xpos[self.cell.rack_body]), quat))
        self.held = self.arm.held_tool = None
        self.tip_offset = np.zeros(3)
        self.event("return tool", tool=tool)
        self._leave("leaving the rack")

    # --- the actions of the three sub-goals -------------------------------------------------------------

    def _surface(self, spot: str) -> np.ndarray:
        return self.cell.spot_center(spot)

    def _sweep_line(self, spot: str) -> tuple[np.ndarray, np.ndarray, float]:
        """Start and end of the working point's sweep across ``spot``, and the flange yaw for it.

        The head (its wide side across the sweep) starts just outside the spot and ends beyond it, 2 mm
        above the board, so the grains (8 mm) are pushed, not run over.
        """
        spec = TOOL_SPECS[self.held or ""]
        d = np.array([*SWEEP_DIRECTION[spot], 0.0])
        c = self._surface(spot) + np.array([0, 0, 0.002])
        start = c - d * (SPOT_RADIUS + spec.head[1] + 0.012)
        end = c + d * (SPOT_RADIUS + spec.head[1] + 0.03)
        return start, end, self._near_yaw(math.atan2(d[1], d[0]) - math.pi / 2)

    def _implied_place(self, spot: str, near: np.ndarray, tol: float) -> None:
        """Run the step's ``place`` when the sequence skipped it (an action needs the tool at its spot)."""
        if np.linalg.norm(self._tip_now() - near) > tol:
            place = {"sweep": self.clean_place, "drill": self.drill_place,
                     "install": self.install_place}[TOOL_SPECS[self.held or ""].kind]
            place(spot, implied=True)

    def clean_place(self, spot: str, implied: bool = False) -> None:
        start, _, yaw = self._sweep_line(spot)
        self._goto_tip(start, yaw, f"placing the {self.held} at {spot}")
        self.event("place", spot=spot, **({"implied": True} if implied else {}))

    def sweep(self, spot: str) -> None:
        start, end, yaw = self._sweep_line(spot)
        self._implied_place(spot, start, 0.01)
        blow = self._air_jet(spot, end - start) if self.held == "air hose" else None
        if blow is not None:
            self.arm.monitors.append(blow)
        passes = 0
        try:
            for passes in range(1, 4):  # sweep again while grains are left, as a person would
                if passes > 1:
                    self._line_tip(self._tip_now() + np.array([0, 0, 0.03]), yaw, 0.15, "lifting for a new pass")
                    self._line_tip(start + np.array([0, 0, 0.03]), yaw, 0.35, "back to the sweep's start")
                    self._line_tip(start, yaw, 0.15, "down to the board")
                self._line_tip(end, yaw, 0.55, f"sweeping {spot}")
                self.arm.hold(0.1)
                if self.cell.particles_in(spot) == 0:
                    break
        finally:
            if blow is not None:
                self.arm.monitors.remove(blow)
                self.cell.data.xfrc_applied[:] = 0
        self.event("sweep", spot=spot, passes=passes, grains_left=self.cell.particles_in(spot))

    def _air_jet(self, spot: str, along: np.ndarray) -> Callable[[Workcell, float], None]:
        """The air hose blows: grains up to 6 cm ahead of its nozzle are pushed along the sweep.

        The jet is a force on each grain in a box in front of the nozzle (as wide as the nozzle), falling
        off with distance; the nozzle's flat lip still pushes what the air leaves.
        """
        d = along / np.linalg.norm(along)
        across = np.array([-d[1], d[0], 0.0])
        half_width = TOOL_SPECS["air hose"].head[0]
        site = self.cell.model.site("air_hose_tip").id
        bodies = [p.body for p in self.cell.particles]
        mass = self.cell.model.body_mass[bodies] if bodies else np.zeros(0)

        def blow(cell: Workcell, dt: float) -> None:
            if not bodies:
                return
            rel = cell.data.xpos[bodies] - cell.data.site_xpos[site]
            ahead, side, up = rel @ d, np.abs(rel @ across), rel[:, 2]
            hit = (ahead > 0) & (ahead < 0.06) & (side < half_width) & (up > -0.01) & (up < 0.02)
            strength = np.where(hit, 6.0 * (1 - ahead / 0.06), 0.0) * mass  # up to 6 m/s^2
            cell.data.xfrc_applied[bodies, :3] = strength[:, None] * d

        return blow

    def _tip_now(self) -> np.ndarray:
        p, yaw = self.arm.pose()
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, down_quat(yaw))
        return p + mat.reshape(3, 3) @ self.tip_offset

    def drill_place(self, spot: str, implied: bool = False) -> None:
        yaw = self._near_yaw(0.0)
        self._goto_tip(self._surface(spot) + np.array([0, 0, 0.03]), yaw, f"placing the driller at {spot}")
        self.event("place", spot=spot, **({"implied": True} if implied else {}))

    def drill(self, spot: str, firm: bool) -> None:
        c = self._surface(spot)
        self._implied_place(spot, c + np.array([0, 0, 0.03]), 0.015)
        yaw = self.arm.pose()[1]
        press = 0.006 if firm else 0.003  # the set-point goes below the surface so that the bit presses
        self._line_tip(c + np.array([0, 0, 0.01]), yaw, 0.2, f"approaching {spot}")
        self._line_tip(c - np.array([0, 0, press]), yaw, 0.15, f"pressing on {spot}")
        contact = [0.0]

        def monitor(cell: Workcell, dt: float) -> None:
            tip = cell.data.site_xpos[cell.model.site("driller_tip").id]
            if cell.tool_touches_board("driller", "_bit") and np.hypot(*(tip[:2] - c[:2])) < 0.005:
                contact[0] += dt

        self.arm.monitors.append(monitor)
        try:
            self.arm.hold(DRILL_DWELL * (1.5 if firm else 1.0) + 0.12)
        finally:
            self.arm.monitors.remove(monitor)
        if contact[0] < DRILL_DWELL * 0.8:
            raise StepFailure("effect not achieved", f"the driller's bit pressed on {spot} for only "
                              f"{contact[0]:.2f} s (needs {DRILL_DWELL:.2f} s): no hole")
        self.cell.show_hole(spot)
        self._line_tip(c + np.array([0, 0, 0.03]), yaw, 0.15, "pulling the bit out")
        chips = self.cell.spawn_chips(spot, self.rng)
        self.event("drill", spot=spot, contact_seconds=round(contact[0], 3), chips=chips)

    def take_screw(self) -> None:
        screw = self.cell.free_rack_screw()
        if screw is None:
            raise StepFailure("effect not achieved", "no screw is left in the rack's tray")
        head = self.cell.data.xpos[self.cell.model.body(screw).id].copy()
        yaw = self._near_yaw(0.0)
        self._goto_tip(head + np.array([0, 0, 0.001]), yaw, "taking a screw")
        self.arm.hold(0.04)
        self.cell.switch(f"carry_{screw}", True)
        self.cell.switch(f"tray_{screw}", False)
        self.screw = screw
        self._measure_tip_offset()
        self.event("take screw", screw=screw)
        self._leave("lifting the screw")

    def install_place(self, spot: str, implied: bool = False) -> None:
        yaw = self._near_yaw(0.0)
        self._goto_tip(self._surface(spot) + np.array([0, 0, 0.02]), yaw, f"placing the screw at {spot}")
        self.event("place", spot=spot, **({"implied": True} if implied else {}))

    def install(self, spot: str) -> None:
        if self.screw is None:
            raise StepFailure("effect not achieved", f"there is no screw on the screwdriver to install at {spot}"
                              " (the action sequence lacks 'take screw')")
        c = self._surface(spot)
        self._implied_place(spot, c + np.array([0, 0, 0.02]), 0.015)
        yaw = self.arm.pose()[1]
        self._line_tip(c + np.array([0, 0, 0.0015]), yaw, 0.3, f"lowering the screw onto {spot}")
        self.arm.hold(0.06)
        cell, screw = self.cell, self.screw
        b = cell.model.body(screw).id
        pos, zax = cell.data.xpos[b], cell.data.xmat[b].reshape(3, 3)[:, 2]
        hole = cell.hole_position(spot)  # where the hole is, not where the arm aimed
        miss = float(np.hypot(*(pos[:2] - hole[:2])))
        if cell.hole_at(spot) and miss < SEAT_TOL and zax[2] > math.cos(math.radians(10)):
            cell.set_screw_collisions(screw, False)  # the shaft goes into the hole
            board = cell.data.xmat[cell.board_body].reshape(3, 3)
            seat = np.array([hole[0], hole[1], c[2] + SCREW_HEAD])  # head on the surface, shaft in the hole
            rel = (board.T @ (seat - cell.data.xpos[cell.board_body]), np.array([1.0, 0, 0, 0]))
            cell.switch(f"seat_{screw}", True, rel)
            cell.switch(f"carry_{screw}", False)
            self.screw = None
            p, yaw = self.arm.pose()
            self.arm.line(p, yaw + math.pi / 2, 0.3 * self.slow, "driving the screw")  # a quarter turn
            self.arm.hold(0.05)
            self._measure_tip_offset()
            self.event("install", spot=spot, screw=screw, misalignment_mm=round(miss * 1000, 2))
            return
        # No hole (or far off it): the screw is let go on the flat board, and its round tip tips it over.
        cell.switch(f"carry_{screw}", False)
        self.screw = None
        self._measure_tip_offset()
        cell.data.xfrc_applied[b, 3:5] = (2e-4, 1e-4)  # the release's small twist
        self.arm.hold(0.02)
        cell.data.xfrc_applied[b, :] = 0
        self._line_tip(c + np.array([0, 0, 0.04]), yaw, 0.2, "pulling the screwdriver back")
        self.arm.hold(0.5)
        tilt = math.degrees(math.acos(float(np.clip(cell.data.xmat[b].reshape(3, 3)[2, 2], -1, 1))))
        why = ("there is no hole to seat it in" if not cell.hole_at(spot)
               else f"it was {miss * 1000:.1f} mm off the hole, more than {SEAT_TOL * 1000:.0f} mm")
        self.event("install", spot=spot, screw=screw, seated=False, tilt_deg=round(tilt, 1),
                   misalignment_mm=round(miss * 1000, 2))
        if tilt > 30:
            raise StepFailure("effect not achieved", f"the screw fell over at {spot} ({why})")
        raise StepFailure("effect not achieved", f"the screw did not seat at {spot} ({why})")

    # --- steps and plans --------------------------------------------------------------------------------

    def run_step(self, i: int, step: Step) -> None:
        self.step_index = i
        mes = step.mes
        what = f"step {i + 1} ({step.subgoal}"
        if mes.loc not in SPOTS or mes.tool is None or not mes.act:
            lacks = ", ".join(t for t, bad in (("loc", mes.loc not in SPOTS), ("tool", mes.tool is None),
                                               ("act", not mes.act)) if bad)
            raise StepFailure("bad plan", f"{what}) has an incomplete MES: no valid {lacks}")
        spot, tool = mes.loc, mes.tool
        what += f" at {spot} with the {tool})"
        acts = [ACTION_ALIASES.get(a.lower().strip(), a.lower().strip()) for a in mes.act]
        allowed = set(ACTIONS_FOR[step.subgoal])
        unknown = [a for a in acts if a not in allowed]
        if unknown:
            raise StepFailure("bad plan", f"{what}: unknown action(s) {', '.join(map(repr, unknown))} for "
                              f"{step.subgoal} (known: {', '.join(sorted(allowed))})")
        before = self.cell.read_world()
        problems = violations(step.subgoal, spot, tool, before)
        self.event("check", subgoal=step.subgoal, spot=spot, tool=tool, problems=problems)
        if problems and self.check_preconditions:
            kind = "missing tool" if any(p.startswith("missing tool") for p in problems) else \
                "precondition violated"
            msgs = [p.removeprefix("missing tool: ") for p in problems]
            raise StepFailure(kind, f"{what}: {'; '.join(msgs)}")
        if tool not in self.cell.tool_bodies or not self.cell.tool_on_rack(tool):
            raise StepFailure("missing tool", f"{what}: {tool} is not on the rack")
        self.slow = 1.6 if "slowly" in mes.req else 1.2 if "precisely" in mes.req else 1.0
        self.take_tool(tool)
        for a in acts:
            if a == "leave":
                self._leave(f"leaving {spot}")
                self.event("leave", spot=spot)
            elif a == "take screw":
                self.take_screw()
            elif a == "place":
                {CLEAN: self.clean_place, DRILL: self.drill_place, INSTALL: self.install_place}[step.subgoal](spot)
            elif a == "sweep":
                self.sweep(spot)
            elif a == "drill":
                self.drill(spot, firm="firmly" in mes.req)
            elif a == "install":
                self.install(spot)
        if self.arm.pose()[0][2] < TRAVEL_HEIGHTS[-1] - 0.01:
            self._leave(f"leaving {spot}")  # the sequence did not say "leave", but the arm must go
        self.return_tool()
        self.arm.hold(0.1)
        after = self.cell.read_world()
        want = apply(step.subgoal, spot, before).spots[spot]
        got = after.spots[spot]
        if step.subgoal == CLEAN and got.dirty:
            raise StepFailure("effect not achieved", f"{what}: {self.cell.particles_in(spot)} grain(s) left "
                              f"inside the spot")
        if step.subgoal == DRILL and not got.hole:
            raise StepFailure("effect not achieved", f"{what}: no hole at {spot}")
        if step.subgoal == INSTALL and got.screw != want.screw:
            raise StepFailure("effect not achieved", f"{what}: no screw seated at {spot}")
        self.event("effect", subgoal=step.subgoal, spot=spot, state=got.to_json())

    def run(self) -> tuple[str | None, str | None]:
        """Run every step; return (failure kind, failure message) or (None, None)."""
        try:
            for i, step in enumerate(self.plan.steps):
                self.run_step(i, step)
            self.step_index = len(self.plan.steps)
            self.arm.travel(_home_flange(), self.arm.pose()[1], heights=TRAVEL_HEIGHTS, what="going home")
        except StepFailure as f:
            self.event("failure", kind=f.kind, message=f.message)
            return f.kind, f.message
        if not self.plan.steps:
            if self.plan.executable:  # "nothing to do: the board already is as asked": the board is the goal
                self.event("nothing to do", notice=self.plan.notice)
                return None, None
            return "bad plan", "the plan has no steps"
        spot = goal_spot(self.plan)
        if spot is None or spot not in SPOTS:
            return "goal not reached", (f"the plan's task {self.plan.task!r} has no step of its sub-goal "
                                        f"to check the goal at")
        final = self.cell.read_world()
        if not goal_holds(str(self.plan.task), spot, final):
            return "goal not reached", f"the {self.plan.task} goal does not hold at {spot}"
        return None, None


def rendering_hint() -> str:
    """What to do about missing off-screen rendering."""
    return ("set MUJOCO_GL=egl or MUJOCO_GL=osmesa before mujoco is imported; Debian packages: libegl1 "
            "libegl-mesa0 libgl1-mesa-dri (EGL) or libosmesa6 (OSMesa)")


def _home_flange() -> np.ndarray:
    from exeplan.simulation.control import flange_pose

    p, _ = flange_pose(HOME_Q)
    return np.array([p[0], p[1], TRAVEL_Z])


def validate_plan(plan: Plan, render_dir: str | Path | None = None, *, config: CellConfig | None = None,
                  board_offset: tuple[float, float, float] | None = None, check_preconditions: bool = True,
                  viewer: bool = False, render_config: RenderConfig | None = None) -> SimResult:
    """Execute ``plan`` in a fresh workcell built from its world and report what happened.

    Parameters
    ----------
    plan : Plan
        A plan as ``exeplan plan`` writes it (:meth:`Plan.from_json`).
    render_dir : path, optional
        Write key frames (PNG) and an animated GIF of the run into this folder.
    config : CellConfig
        Physical settings (timestep, seed, board offset).
    board_offset : (dx, dy, dz), optional
        Move the board by this much (metres), e.g. ``(0.6, 0, 0)`` puts it out of the arm's reach;
        overrides ``config.board_offset``.
    check_preconditions : bool
        Check each step's hard preconditions in the simulated state first (the default). Switched off,
        the steps run regardless, and the physics shows what happens (e.g. a screw falls over).
    viewer : bool
        Show the run in ``mujoco.viewer`` (needs a display).
    render_config : RenderConfig, optional
        Frame rate, size and camera of the pictures (with ``render_dir``).

    Returns
    -------
    SimResult
        Never raises for a bad plan: every problem becomes a failure.
    """
    t0 = time.perf_counter()
    recorder: Recorder | None = None
    sync: ViewerSync | None = None
    config = config or CellConfig()
    if board_offset is not None:
        config = replace(config, board_offset=tuple(float(v) for v in board_offset))  # type: ignore[arg-type]
    try:
        on_tick = on_key = None
        if render_dir is not None:
            from exeplan.simulation.render import Recorder, RenderConfig

            recorder = Recorder(Path(render_dir), plan.id, render_config or RenderConfig())
            on_tick, on_key = recorder.tick, recorder.key
        run = _Execution(plan, config, check_preconditions=check_preconditions,
                         on_tick=on_tick, on_key=on_key)
        if recorder is not None:
            try:
                recorder.attach(run.cell)
            except Exception as e:  # pictures are a by-product: without OpenGL the validation still counts
                warnings.warn(f"cannot render ({type(e).__name__}: {e}); {rendering_hint()}", stacklevel=2)
                recorder = None
                run.arm.on_tick = run.on_key = None
        if viewer:
            from exeplan.simulation.render import ViewerSync

            sync = ViewerSync(run.cell)
            run.arm.on_tick = sync.chain(run.arm.on_tick)
        kind, message = run.run()
        final = run.cell.read_world().to_json()
        if recorder is not None:
            recorder.key(run.cell, "final")
            recorder.finish()
        return SimResult(plan.id, kind is None, final, None if kind is None else f"{kind}: {message}",
                         tuple(run.events), float(run.cell.data.time), kind, time.perf_counter() - t0)
    except Exception as e:  # a plan never crashes the simulator
        detail = "".join(traceback.format_exception_only(type(e), e)).strip()
        return SimResult(plan.id, False, None, f"error: {detail}", (), 0.0, "error", time.perf_counter() - t0)
    finally:
        if recorder is not None:
            recorder.close()
        if sync is not None:
            sync.close()


def validate_json(data: Mapping[str, Any] | str, render_dir: str | Path | None = None, *,
                  where: str = "", max_steps: int = MAX_PLAN_STEPS, **kw: Any) -> SimResult:
    """Validate one plan line (a JSON object or its text); a malformed line becomes a failure result.

    The line is checked against ``plan.schema.json`` (:mod:`exeplan.schemas`) first, and a plan of more
    than ``max_steps`` steps is not run (:func:`exeplan.limits.check_steps`). ``where`` (e.g.
    ``"line 3: "``) prefixes the messages of lines that are not plans.

    >>> validate_json("{not json").failure
    'bad plan: the line is not JSON (Expecting property name enclosed in double quotes)'
    >>> validate_json({"id": "p", "steps": [{"subgoal": "CleanSpot", "mes": ["loc"]}]}).failure
    'bad plan: steps[0].mes must be an object or null, got an array'
    """
    if isinstance(data, str):
        obj, why = loads(data)
        if why is not None:
            return _bad(None, f"{where}{why}")
        data = obj
    line_id = dict_id(data) if isinstance(data, Mapping) else None
    try:
        if isinstance(data, Mapping) and "error" in data:
            raise PlanFormatError(f"the planner could not plan this line: {data['error']}")
        why = check_object(data, "plan")
        if why is not None:
            raise PlanFormatError(why)
        check_steps(len(data["steps"]), max_steps)
        plan = Plan.from_json(data)
    except (PlanFormatError, ValueError, TypeError) as e:
        return _bad(line_id, f"{where}{e}")
    return validate_plan(plan, render_dir, **kw)


def _bad(line_id: str | None, message: str) -> SimResult:
    return SimResult(line_id, False, None, f"bad plan: {message}", failure_kind="bad plan")


def validate_lines(lines: Iterable[str | InputLine], render_dir: str | Path | None = None, *,
                   jobs: int | None = 1, **kw: Any) -> Iterator[SimResult]:
    """Validate JSON Lines (blank lines are skipped), in input order, on ``jobs`` processes; for ``exeplan simulate``.

    ``lines`` are texts (numbered from 1) or :class:`exeplan.lines.InputLine` (from :func:`read_lines`).
    They are read lazily and each result is yielded as soon as it and those before it are done
    (:func:`exeplan.parallel.ordered_map`); the results do not depend on ``jobs`` (default 1: this process).
    """
    from exeplan.parallel import ordered_map

    work = partial(_validate_item, render_dir=render_dir, kw=kw)
    yield from ordered_map(work, _numbered_lines(lines), jobs, initializer=warm_up)


def _numbered_lines(lines: Iterable[str | InputLine]) -> Iterator[InputLine]:
    for number, line in enumerate(lines, 1):
        if isinstance(line, InputLine):
            yield line
        elif line.strip():
            yield InputLine(number, line)


def _validate_item(line: InputLine, render_dir: str | Path | None, kw: Mapping[str, Any]) -> SimResult:
    """One input line's result (a worker's job: module level, so that it pickles)."""
    if line.text is None:
        return _bad(None, f"{line.where}: {line.problem}")
    return validate_json(line.text, render_dir, where=f"{line.where}: ", **kw)


def validate_plan_json(data: Mapping[str, Any]) -> dict[str, Any]:
    """A plan's JSON (as ``Plan.to_json`` wrote it) validated with the defaults; the result's JSON line.

    For the reproduce pipeline's workers: dicts in, dicts out, nothing else to pickle.
    """
    return validate_plan(Plan.from_json(data)).to_json()


def warm_up() -> None:
    """A worker's setup, once per process: the imports and the arm model the inverse kinematics uses.

    The workcell itself is compiled per plan (from the plan's world and what it moves, about 6 ms, and
    a run changes it), so it cannot be shared between plans.
    """
    from exeplan.simulation.control import _ik_model

    _ik_model()


def simulate_plans(plans: Iterable[Plan | Mapping[str, Any]], render_dir: str | Path | None = None,
                   **kw: Any) -> list[SimResult]:
    """Validate plans in simulation, for ``exeplan plan --simulate`` (the planner's hook).

    Accepts :class:`Plan` objects or their JSON dicts (error lines included: they become failures).
    """
    out = []
    for p in plans:
        out.append(validate_plan(p, render_dir, **kw) if isinstance(p, Plan) else validate_json(p, render_dir, **kw))
    return out
