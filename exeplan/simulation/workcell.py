"""The simulated workcell: a table with the board and its three spots, a tool rack, and a Baxter-like arm.

Everything is generated as MJCF from code (primitive shapes only, no mesh files). The workcell stands in
for the paper's Baxter lab setup (Fig. 6): the robot works on three spots of a board and takes its tools
from a rack.

Frames and layout (metres, world frame, z up; the arm's base is at the origin and faces +x):

* the table top is at z = 0.75; the board lies on it, its top at z = 0.77, centred at (0.55, 0);
* "upper" is away from the robot (+x) and "right" is the robot's right (-y), so the spots are
  ``center`` (0.55, 0), ``upper-right`` (0.70, -0.15) and ``bottom-right`` (0.40, -0.15); each spot is
  a site of radius :data:`SPOT_RADIUS`;
* the tool rack is a shelf on the robot's left (+y): the tools hang in a row at y = 0.38, the screws
  stand in a tray at y = 0.29.

The physical state of the board lives in the simulation, not in flags:

* dust and drilling chips are small free bodies; a spot is dirty while any of them lies inside the
  spot's radius on the board;
* a hole is a dark disc geom whose alpha is switched on when drilling succeeded;
* a screw is a free body; it is installed when it stands upright, seated in a hole, held by a weld
  constraint to the board;
* a tool is on the rack when its body is welded in its rack slot.

:meth:`Workcell.read_world` turns that state back into a :class:`~exeplan.world.World`.

Examples
--------
>>> from exeplan.world import World
>>> cell = Workcell(World.from_json({"spots": {"center": {"dirty": True}}, "tools": ["brush"]}))
>>> cell.read_world().spots["center"].dirty, cell.read_world().tools
(True, ('brush',))
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from exeplan.vocabulary import SPOTS, TOOLS
from exeplan.world import SpotState, World

# --- layout ---------------------------------------------------------------------------------------------

TABLE_TOP: float = 0.75
BOARD_THICKNESS: float = 0.02
BOARD_TOP: float = TABLE_TOP + BOARD_THICKNESS
BOARD_CENTER: tuple[float, float] = (0.55, 0.0)
BOARD_HALF: float = 0.23
#: Spot positions relative to the board's centre ("upper" = +x, away from the robot; "right" = -y).
SPOT_OFFSETS: dict[str, tuple[float, float]] = {
    "center": (0.0, 0.0), "upper-right": (0.15, -0.15), "bottom-right": (-0.15, -0.15)}
SPOT_RADIUS: float = 0.04
#: The direction in which a cleaning sweep pushes the dust: away from the other spots (the right spots'
#: dust goes over the board's right edge, the centre's towards the empty left half).
SWEEP_DIRECTION: dict[str, tuple[float, float]] = {
    "center": (0.0, 1.0), "upper-right": (0.0, -1.0), "bottom-right": (0.0, -1.0)}

RACK_TOP: float = BOARD_TOP
RACK_TOOL_Y: float = 0.38
RACK_SCREW_Y: float = 0.29
#: Tools hang 5 mm above the shelf so that the shelf never pushes against the weld that holds them.
RACK_CLEARANCE: float = 0.005
#: The arm's base (the S0 joint) stands on a pedestal at the origin.
ARM_BASE_Z: float = 0.80

DUST_PER_SPOT: int = 6
CHIPS_PER_SPOT: int = 6
SCREWS_ON_RACK: int = 3
PARTICLE_HALF: float = 0.004
HOLE_RADIUS: float = 0.007

# Baxter's published joint limits (rad), in chain order.
JOINTS: tuple[str, ...] = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
JOINT_LIMITS: dict[str, tuple[float, float]] = {
    "s0": (-1.7016, 1.7016), "s1": (-2.147, 1.047), "e0": (-3.0541, 3.0541), "e1": (-0.05, 2.618),
    "w0": (-3.059, 3.059), "w1": (-1.5707, 2.094), "w2": (-3.059, 3.059)}

#: The arm's home posture: flange pointing down at (0.40, 0.05, 1.10), above the table's near edge.
HOME_Q: np.ndarray = np.array([0.1, -1.62, 0.03, 1.92, 0.0, 1.27, 0.13])
#: The posture the IK's null space leans towards: elbow up, wrist rolls at zero (over the centre spot).
REST_Q: np.ndarray = np.array([0.0, -1.05, 0.0, 1.69, 0.0, 0.93, 0.0])

# Collision bits (MuJoCo collides two geoms when contype of one meets conaffinity of the other). The arm
# collides with the environment only (its own links never count as a collision), held tools with the
# environment and the dust, dust with the environment and the tools but not with itself (cheaper).
_ENV = (1, 1)
_ARM = (2, 1)
_TOOL = (4, 1)
_PARTICLE = (8, 5)
_SCREW = (16, 1)
_OFF = (0, 0)


@dataclass(frozen=True, slots=True)
class ToolSpec:
    """The shape of one tool, in the tool's frame (origin at the grasp face, +z towards the tip).

    ``kind`` says how the tool acts: ``sweep`` (cleaning tools), ``drill`` or ``screw``.
    ``width`` is the sweeping head's extent across the sweep (tool x), ``length`` the grasp-to-tip length.
    """

    name: str
    kind: str
    length: float
    rgba: tuple[float, float, float, float]
    head: tuple[float, float, float] = (0.0, 0.0, 0.0)  # half sizes of a sweeping head
    width: float = 0.0


TOOL_SPECS: dict[str, ToolSpec] = {
    "brush": ToolSpec("brush", "sweep", 0.16, (0.55, 0.35, 0.15, 1), (0.055, 0.014, 0.02), 0.11),
    "air hose": ToolSpec("air hose", "sweep", 0.16, (0.2, 0.6, 0.9, 1), (0.055, 0.008, 0.012), 0.11),
    "cloth": ToolSpec("cloth", "sweep", 0.15, (0.3, 0.45, 0.85, 1), (0.055, 0.022, 0.008), 0.11),
    "rag": ToolSpec("rag", "sweep", 0.15, (0.75, 0.2, 0.2, 1), (0.055, 0.02, 0.01), 0.11),
    "broom": ToolSpec("broom", "sweep", 0.18, (0.85, 0.7, 0.3, 1), (0.058, 0.012, 0.025), 0.116),
    "sweeper": ToolSpec("sweeper", "sweep", 0.16, (0.3, 0.7, 0.35, 1), (0.056, 0.016, 0.015), 0.112),
    "driller": ToolSpec("driller", "drill", 0.17, (0.9, 0.55, 0.1, 1)),
    "screwdriver": ToolSpec("screwdriver", "screw", 0.16, (0.6, 0.1, 0.6, 1)),
}

SCREW_LENGTH: float = 0.038  # head top to tip
SCREW_HEAD: float = 0.006  # head height


def spot_position(spot: str, board_offset: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """World position of a spot's centre on the board's top face.

    >>> spot_position("upper-right").round(3).tolist()
    [0.7, -0.15, 0.77]
    """
    dx, dy = SPOT_OFFSETS[spot]
    ox, oy, oz = (float(v) for v in board_offset)
    return np.array([BOARD_CENTER[0] + dx + ox, BOARD_CENTER[1] + dy + oy, BOARD_TOP + oz])


def tool_slot(tool: str) -> tuple[np.ndarray, float]:
    """Position of a tool's grasp frame on the rack and the yaw it hangs at.

    The tools hang in :data:`TOOLS` order with their wide heads along y so that eight fit in a row.
    """
    i = TOOLS.index(tool)
    x = 0.16 + 0.064 * i
    return np.array([x, RACK_TOOL_Y, RACK_TOP + RACK_CLEARANCE + TOOL_SPECS[tool].length]), math.pi / 2


def screw_slot(i: int) -> np.ndarray:
    """Position of the head top of the ``i``-th screw in the rack's tray."""
    return np.array([0.30 + 0.05 * i, RACK_SCREW_Y, RACK_TOP + RACK_CLEARANCE + SCREW_LENGTH])


def down_quat(yaw: float) -> np.ndarray:
    """Quaternion of a frame whose z axis points down and whose x axis points at ``yaw`` in the plane.

    This is the orientation of the flange (and so of a held tool) whenever the arm works on the board.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    mat = np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])  # columns: x, y = z cross x, z
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, mat.reshape(-1))
    return q


def _f(v: Sequence[float] | np.ndarray) -> str:
    return " ".join(f"{float(x):.6g}" for x in v)


def _look(pos: Sequence[float], target: Sequence[float]) -> str:
    """MJCF attributes of a camera at ``pos`` looking at ``target`` (z up)."""
    p, t = np.asarray(pos, dtype=float), np.asarray(target, dtype=float)
    f = (t - p) / np.linalg.norm(t - p)
    x = np.cross(f, (0.0, 0.0, 1.0))
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    return f'pos="{_f(p)}" xyaxes="{_f(x)} {_f(y)}"'


def _col(bits: tuple[int, int]) -> str:
    return f'contype="{bits[0]}" conaffinity="{bits[1]}"'


# --- MJCF generation -----------------------------------------------------------------------------------

#: The arm's links from the shoulder out, each inside the one before: its joint, its offset from the parent
#: link (none for the first), the joint's axis, the link's geom and its colour.
_ARM_LINKS: tuple[tuple[str, str | None, str, str, str], ...] = (
    ("s0", None, "0 0 1", 'type="cylinder" size="0.07 0.13" pos="0 0 0.135"', "red"),
    ("s1", "0.069 0 0.27", "0 1 0", 'type="sphere" size="0.065"', "dark"),
    ("e0", "0.102 0 0", "1 0 0", 'type="capsule" fromto="0.02 0 0 0.22 0 0" size="0.05"', "red"),
    ("e1", "0.268 0 0", "0 1 0", 'type="sphere" size="0.055"', "dark"),
    ("w0", "0.104 0 0", "1 0 0", 'type="capsule" fromto="0.0 0 0 0.21 0 0" size="0.045"', "red"),
    ("w1", "0.266 0 0", "0 1 0", 'type="sphere" size="0.045"', "dark"),
    ("w2", "0.10 0 0", "1 0 0", 'type="capsule" fromto="0.0 0 0 0.10 0 0" size="0.035"', "red"),
)
_ARM_COLOURS = {"red": 'rgba="0.75 0.12 0.12 1"', "dark": 'rgba="0.2 0.2 0.22 1"'}


def _arm_xml() -> str:
    """The Baxter-like arm: 7 revolute joints with Baxter's limits and link lengths, from primitives.

    At zero angles the arm points straight along +x. S0 is a yaw, S1/E1/W1 pitch (positive = down, as on
    Baxter), E0/W0/W2 roll about the link. Shoulder-elbow 0.37 m, elbow-wrist 0.37 m, wrist-flange 0.23 m.
    """
    col = _col(_ARM)
    opening: list[str] = []
    closing: list[str] = []
    for depth, (joint, pos, axis, geom, colour) in enumerate(_ARM_LINKS):
        pad = " " * (6 + 2 * depth)
        lo, hi = JOINT_LIMITS[joint]
        opening += [f'{pad}<body name="{joint}_link"' + (f' pos="{pos}">' if pos else ">"),
                    f'{pad}  <joint name="{joint}" axis="{axis}" range="{lo} {hi}"/>',
                    f'{pad}  <geom name="g_{joint}" {geom} {col} {_ARM_COLOURS[colour]}/>']
        closing.insert(0, f"{pad}</body>")
    pad = " " * (8 + 2 * (len(_ARM_LINKS) - 1))  # the flange: on the last link
    flange = [f'{pad}<geom name="g_flange" type="cylinder" size="0.035 0.006" pos="0.124 0 0"',
              f'{pad}      zaxis="1 0 0" {col} rgba="0.6 0.6 0.62 1"/>',
              f'{pad}<site name="flange" pos="0.13 0 0" quat="0 0.70710678 0 0.70710678" size="0.01"/>']
    chain = "\n".join([*opening, *flange, *closing])
    return f"""
    <body name="arm_base" pos="0 0 {ARM_BASE_Z}">
      <geom name="pedestal" type="cylinder" size="0.11 {ARM_BASE_Z / 2}" pos="0 0 {-ARM_BASE_Z / 2}"
            {_col(_ENV)} {_ARM_COLOURS["dark"]}/>
{chain}
    </body>"""


def _tool_geoms(spec: ToolSpec) -> str:
    """Geoms of one tool in its own frame (z from the grasp face to the tip)."""
    col = _col(_TOOL)
    rgba = f'rgba="{_f(spec.rgba)}"'
    grey = 'rgba="0.35 0.35 0.38 1"'
    n = spec.name.replace(" ", "_")
    out = [f'<geom name="{n}_mount" type="cylinder" size="0.03 0.006" pos="0 0 0.006" {col} {grey}/>']
    L = spec.length
    if spec.kind == "sweep":
        hx, hy, hz = spec.head
        out.append(f'<geom name="{n}_handle" type="capsule" fromto="0 0 0.015 0 0 {L - 2 * hz:.4f}" '
                   f'size="0.011" {col} {rgba}/>')
        out.append(f'<geom name="{n}_head" type="box" size="{hx} {hy} {hz}" pos="0 0 {L - hz:.4f}" '
                   f'{col} {rgba}/>')
    elif spec.kind == "drill":
        out.append(f'<geom name="{n}_body" type="cylinder" size="0.03 0.04" pos="0 0 0.052" {col} {rgba}/>')
        out.append(f'<geom name="{n}_chuck" type="cylinder" size="0.012 0.01" pos="0 0 0.1" {col} {grey}/>')
        out.append(f'<geom name="{n}_bit" type="cylinder" size="0.004 {(L - 0.11) / 2:.4f}" '
                   f'pos="0 0 {(L + 0.11) / 2:.4f}" {col} rgba="0.8 0.8 0.85 1"/>')
    else:  # screwdriver
        out.append(f'<geom name="{n}_body" type="cylinder" size="0.02 0.045" pos="0 0 0.057" {col} {rgba}/>')
        out.append(f'<geom name="{n}_shaft" type="cylinder" size="0.003 {(L - 0.102) / 2:.4f}" '
                   f'pos="0 0 {(L + 0.102) / 2:.4f}" {col} rgba="0.8 0.8 0.85 1"/>')
    out.append(f'<site name="{n}_tip" pos="0 0 {L}" size="0.004"/>')
    return "\n        ".join(out)


def _screw_body(name: str, pos: np.ndarray, *, visible: bool = True, fixed: bool = False) -> str:
    """A screw: frame at the head's top centre, z up along the screw; a round tip so it cannot stand."""
    col = _col(_SCREW)
    return f"""
    <body name="{name}" pos="{_f(pos)}">
      {"" if fixed else f'<freejoint name="{name}_free"/>'}
      <geom name="{name}_head" type="cylinder" size="0.008 {SCREW_HEAD / 2}" pos="0 0 {-SCREW_HEAD / 2}"
            mass="0.004" {col} rgba="0.75 0.75 0.8 {1 if visible else 0}"/>
      <geom name="{name}_shaft" type="capsule" fromto="0 0 {-SCREW_HEAD} 0 0 {-(SCREW_LENGTH - 0.003)}"
            size="0.003" mass="0.003" {col} rgba="0.65 0.65 0.7 {1 if visible else 0}"/>
    </body>"""


@dataclass(frozen=True, slots=True)
class CellConfig:
    """Physical settings of the workcell (frozen so one config always builds the same model).

    ``timestep`` 2 ms keeps the contacts of the 4 mm dust grains stable with the implicit integrator
    while a three-step plan still runs in well under a second of wall time.
    """

    timestep: float = 0.002
    board_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int = 0
    image_width: int = 480
    image_height: int = 360


@dataclass(frozen=True, slots=True)
class Usage:
    """What a run will move: the tools it takes, the spots it drills, the screws it installs.

    Everything else is built fixed (no joint, no weld), which keeps the dynamics small: a typical plan
    moves one to three tools, and a fixed tool still hangs on the rack and still counts as there.
    ``None`` means "anything may move".

    >>> Usage(tools=frozenset({"brush"})).moves_tool("driller")
    False
    """

    tools: frozenset[str] | None = None
    drill_spots: frozenset[str] | None = None
    screws: int | None = None

    def moves_tool(self, tool: str) -> bool:
        return self.tools is None or tool in self.tools

    def drills(self, spot: str) -> bool:
        return self.drill_spots is None or spot in self.drill_spots

    @property
    def n_screws(self) -> int:
        return SCREWS_ON_RACK if self.screws is None else min(SCREWS_ON_RACK, self.screws)


@dataclass(frozen=True, slots=True)
class _Particle:
    body: int
    qadr: int
    dadr: int
    geom: int
    spot: str
    chip: bool


def build_mjcf(world: World, config: CellConfig = CellConfig(), usage: Usage = Usage()) -> str:
    """The MJCF of the workcell for ``world``: its tools on the rack, its dust, holes and screws.

    Dust is spawned only on dirty spots; spots that may be drilled get parked chips; holes are
    pre-allocated and shown where the world has them; a spot with a screw gets a seated screw. Tools
    and tray screws that ``usage`` says will not move are built fixed in place.

    >>> xml = build_mjcf(World.from_json({"tools": ["driller"]}))
    >>> "tool_driller" in xml, "tool_brush" in xml
    (True, False)
    """
    off = np.asarray(config.board_offset, dtype=float)
    bx, by = BOARD_CENTER[0] + off[0], BOARD_CENTER[1] + off[1]
    btop = BOARD_TOP + off[2]
    parts = [_board_xml(world, bx, by, btop), _RACK_XML, *_tool_bodies(world, usage),
             *_screw_bodies(world, config, usage), *_particle_bodies(world, config, usage)]
    return f"""<mujoco model="exeplan_workcell">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{config.timestep}" integrator="implicitfast" cone="pyramidal" gravity="0 0 -9.81"/>
  <size memory="20M"/>
  <visual>
    <global offwidth="{config.image_width}" offheight="{config.image_height}"/>
    <quality shadowsize="1024"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>
  <default>
    <joint damping="4" armature="0.05"/>
    <geom density="400" friction="0.7 0.005 0.0001" solref="0.004 1"/>
    <position kp="1500" kv="60"/>
  </default>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.62 0.7 0.78" rgb2="0.16 0.18 0.22" width="128"
             height="128"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.86 0.87 0.88" rgb2="0.78 0.79 0.8"
             width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="6 6"/>
  </asset>
  <worldbody>
    <light pos="0.4 0.2 2.5" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <camera name="overview" {_look((1.62, -0.95, 1.78), (0.36, 0.06, 1.0))} fovy="45"/>
    <camera name="board" {_look((bx + 0.42, by - 0.42, btop + 0.5), (bx, by, btop))} fovy="40"/>
    <geom name="floor" type="plane" size="3 3 0.1" material="floor" {_col(_ENV)}/>
    <body name="table" pos="0.55 0.05 {TABLE_TOP / 2}">
      <geom name="table" type="box" size="0.36 0.56 {TABLE_TOP / 2}" {_col(_ENV)} rgba="0.55 0.55 0.58 1"/>
    </body>
    {_arm_xml()}
    {"".join(parts)}
  </worldbody>
  <actuator>
    {"".join(f'<position name="a_{j}" joint="{j}" ctrlrange="{lo} {hi}"/>' for j, (lo, hi) in
             JOINT_LIMITS.items())}
  </actuator>
  <equality>
    {_welds(world, usage)}
  </equality>
</mujoco>"""


def _board_xml(world: World, bx: float, by: float, btop: float) -> str:
    """The board (it may be moved by board_offset, e.g. out of reach in tests) with its spots and holes."""
    spot_xml = []
    for spot in SPOTS:
        dx, dy = SPOT_OFFSETS[spot]
        alpha = 1.0 if world.spots[spot].hole else 0.0
        n = spot.replace("-", "_")
        spot_xml.append(
            f'<site name="spot_{n}" pos="{dx} {dy} {BOARD_THICKNESS / 2}" size="{SPOT_RADIUS} 0.0005" '
            f'type="cylinder" rgba="0.2 0.5 0.9 0.25"/>\n'
            f'        <geom name="hole_{n}" type="cylinder" size="{HOLE_RADIUS} 0.0008" '
            f'pos="{dx} {dy} {BOARD_THICKNESS / 2 + 0.0002}" {_col(_OFF)} rgba="0.05 0.04 0.03 {alpha}"/>')
    return f"""
    <body name="board" pos="{bx} {by} {btop - BOARD_THICKNESS / 2}">
      <geom name="board" type="box" size="{BOARD_HALF} {BOARD_HALF} {BOARD_THICKNESS / 2}" {_col(_ENV)}
            rgba="0.82 0.72 0.55 1" friction="0.6 0.005 0.0001"/>
      {"".join(spot_xml)}
    </body>"""


#: The rack: a shelf with a back panel; tools and screws hang/stand above it (held by welds).
_RACK_XML: str = f"""
    <body name="rack" pos="0.40 0.36 {RACK_TOP - 0.01}">
      <geom name="rack_shelf" type="box" size="0.30 0.12 0.01" {_col(_ENV)} rgba="0.45 0.47 0.5 1"/>
      <geom name="rack_back" type="box" size="0.30 0.01 0.12" pos="0 0.13 0.11" {_col(_ENV)}
            rgba="0.4 0.42 0.45 1"/>
      <geom name="screw_tray" type="box" size="0.08 0.02 0.004" pos="-0.05 -0.07 0.014" {_col(_ENV)}
            rgba="0.3 0.3 0.32 1"/>
    </body>"""


def _tool_bodies(world: World, usage: Usage) -> list[str]:
    """A body per tool on the rack; one that ``usage`` says will move gets a free joint."""
    bodies = []
    for tool in world.tools:
        spec = TOOL_SPECS[tool]
        pos, yaw = tool_slot(tool)
        n = tool.replace(" ", "_")
        joint = f'<freejoint name="tool_{n}_free"/>' if usage.moves_tool(tool) else ""
        bodies.append(f"""
    <body name="tool_{n}" pos="{_f(pos)}" quat="{_f(down_quat(yaw))}" gravcomp="1">
      {joint}
      <inertial pos="0 0 0.05" mass="0.3" diaginertia="0.001 0.001 0.0005"/>
        {_tool_geoms(spec)}
    </body>""")
    return bodies


def _screw_bodies(world: World, config: CellConfig, usage: Usage) -> list[str]:
    """The tray's screws (the ones no step takes fixed) and a seated screw where the world has one."""
    bodies = [_screw_body(f"screw_rack{i}", screw_slot(i) + np.array([0, 0, 0.003]), fixed=i >= usage.n_screws)
              for i in range(SCREWS_ON_RACK)]
    for spot in SPOTS:
        if world.spots[spot].screw:
            p = spot_position(spot, config.board_offset) + np.array([0, 0, SCREW_HEAD])
            bodies.append(_screw_body(f"screw_{spot.replace('-', '_')}", p))
    return bodies


def _particle_bodies(world: World, config: CellConfig, usage: Usage) -> list[str]:
    """Dust on the dirty spots; chips parked far away, weightless and without contacts until drilling."""
    rng = np.random.default_rng(config.seed)
    bodies = []
    for si, spot in enumerate(SPOTS):
        n = spot.replace("-", "_")
        c = spot_position(spot, config.board_offset)
        if world.spots[spot].dirty:
            for k in range(DUST_PER_SPOT):
                r = 0.028 * math.sqrt(rng.uniform(0.05, 1.0))
                a = rng.uniform(0, 2 * math.pi)
                p = c + np.array([r * math.cos(a), r * math.sin(a), PARTICLE_HALF + 0.0005])
                bodies.append(_particle(f"dust_{n}_{k}", p, _PARTICLE, gravcomp=0.0, rgba="0.35 0.3 0.25 1"))
        for k in range(CHIPS_PER_SPOT if usage.drills(spot) else 0):
            p = np.array([-0.6 - 0.03 * k, -0.6 + 0.1 * si, 0.05])
            bodies.append(_particle(f"chip_{n}_{k}", p, _OFF, gravcomp=1.0, rgba="0.95 0.85 0.55 0"))
    return bodies


def _particle(name: str, pos: np.ndarray, bits: tuple[int, int], *, gravcomp: float, rgba: str) -> str:
    h = PARTICLE_HALF
    return f"""
    <body name="{name}" pos="{_f(pos)}" gravcomp="{gravcomp}">
      <freejoint/>
      <geom name="{name}" type="box" size="{h} {h} {h}" mass="0.0008" {_col(bits)} rgba="{rgba}"
            friction="0.6 0.005 0.0001"/>
    </body>"""


def _welds(world: World, usage: Usage) -> str:
    """One rack weld and one flange weld per tool; tray, carry and seat welds per screw.

    All relative poses are set at run time (:meth:`Workcell.attach`), so the XML only names the pairs.
    """
    out = []
    for tool in filter(usage.moves_tool, world.tools):
        n = tool.replace(" ", "_")
        out.append(f'<weld name="rack_{n}" body1="rack" body2="tool_{n}" active="true"/>')
        out.append(f'<weld name="hold_{n}" body1="w2_link" body2="tool_{n}" active="false"/>')
    screws = [f"screw_rack{i}" for i in range(usage.n_screws)]
    screws += [f"screw_{s.replace('-', '_')}" for s in SPOTS if world.spots[s].screw]
    for s in screws:
        out.append(f'<weld name="tray_{s}" body1="rack" body2="{s}" active="{str("rack" in s).lower()}"/>')
        if "screwdriver" in world.tools and usage.moves_tool("screwdriver"):
            out.append(f'<weld name="carry_{s}" body1="tool_screwdriver" body2="{s}" active="false"/>')
        out.append(f'<weld name="seat_{s}" body1="board" body2="{s}" active="{str("rack" not in s).lower()}"/>')
    return "\n    ".join(out)


# --- the workcell at run time ------------------------------------------------------------------------------

class Workcell:
    """The compiled workcell for one world, with accessors for its physical state.

    Parameters
    ----------
    world : World
        The state to start from: which tools hang on the rack, which spots are dirty, drilled, screwed.
    config : CellConfig
        Physical settings; ``config.board_offset`` moves the board (e.g. out of the arm's reach).
    usage : Usage
        What the run will move (the rest is built fixed, for speed); by default anything may move.

    Examples
    --------
    >>> cell = Workcell(World())
    >>> cell.tool_on_rack("driller"), cell.hole_at("center")
    (True, False)
    """

    def __init__(self, world: World, config: CellConfig = CellConfig(), usage: Usage = Usage()) -> None:
        self.world0 = world
        self.config = config
        self.usage = usage
        self.xml = build_mjcf(world, config, usage)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.arm_qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in JOINTS])
        self.arm_dadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in JOINTS])
        self.flange_site = m.site("flange").id
        self.board_body = m.body("board").id
        self.rack_body = m.body("rack").id
        self.board_geom = m.geom("board").id
        arm_bodies = {m.body(n).id for n in ("s0_link", "s1_link", "e0_link", "e1_link", "w0_link",
                                               "w1_link", "w2_link")}
        self.arm_geoms = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in arm_bodies])
        env_bodies = {self.board_body, self.rack_body, m.body("table").id}
        self.env_geoms = np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] in env_bodies])
        # Masks over geom ids make the per-tick contact scan a pair of lookups.
        self._arm_mask = np.zeros(m.ngeom, dtype=bool)
        self._arm_mask[self.arm_geoms] = True
        self._env_mask = np.zeros(m.ngeom, dtype=bool)
        self._env_mask[self.env_geoms] = True
        self.tool_bodies = {t: m.body(f"tool_{t.replace(' ', '_')}").id for t in world.tools}
        self.tool_geoms = {t: np.array([g for g in range(m.ngeom) if m.geom_bodyid[g] == b])
                           for t, b in self.tool_bodies.items()}
        self._tool_masks = {}
        for t, geoms in self.tool_geoms.items():
            self._tool_masks[t] = np.zeros(m.ngeom, dtype=bool)
            self._tool_masks[t][geoms] = True
        self.screws = [m.body(i).name for i in range(m.nbody) if m.body(i).name.startswith("screw_")]
        self.particles: list[_Particle] = []
        for i in range(m.nbody):
            name = m.body(i).name
            if name.startswith(("dust_", "chip_")):
                jnt = m.body_jntadr[i]
                spot = next(s for s in SPOTS if f"_{s.replace('-', '_')}_" in name)
                self.particles.append(_Particle(i, m.jnt_qposadr[jnt], m.jnt_dofadr[jnt],
                                                m.body_geomadr[i], spot, name.startswith("chip_")))
        for s in self.screws:
            if not s.startswith("screw_rack"):
                self.set_screw_collisions(s, False)  # a seated screw sits inside the board's hole
        # Pose the welds from the model's initial state, so that nothing jumps at the first step.
        mujoco.mj_kinematics(m, self.data)
        for e in range(m.neq):
            self._set_weld_from_current(e)
        self.data.qpos[self.arm_qadr] = HOME_Q
        self.data.ctrl[:] = HOME_Q
        mujoco.mj_forward(m, self.data)

    # --- welds -------------------------------------------------------------------------------------------

    def _eq(self, name: str) -> int:
        return self.model.equality(name).id

    def relative_pose(self, b1: int, b2: int) -> tuple[np.ndarray, np.ndarray]:
        """Pose of body ``b2`` in body ``b1``'s frame: (position, quaternion)."""
        d = self.data
        q1inv = np.zeros(4)
        mujoco.mju_negQuat(q1inv, d.xquat[b1])
        relpos = np.zeros(3)
        mujoco.mju_rotVecQuat(relpos, d.xpos[b2] - d.xpos[b1], q1inv)
        relquat = np.zeros(4)
        mujoco.mju_mulQuat(relquat, q1inv, d.xquat[b2])
        return relpos, relquat

    def _set_weld_from_current(self, e: int, rel: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Set weld ``e``'s relative pose (body2 in body1's frame) to the bodies' current one, or ``rel``."""
        m = self.model
        relpos, relquat = rel if rel is not None else self.relative_pose(m.eq_obj1id[e], m.eq_obj2id[e])
        # eq_data for a weld: anchor (3), relative pose (pos 3, quat 4), torque scale (1).
        m.eq_data[e, 0:3] = 0.0
        m.eq_data[e, 3:6] = relpos
        m.eq_data[e, 6:10] = relquat
        m.eq_data[e, 10] = 1.0

    def switch(self, name: str, active: bool, rel: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Switch a weld on (at the bodies' current relative pose, or ``rel``) or off."""
        e = self._eq(name)
        if active:
            self._set_weld_from_current(e, rel)
        self.data.eq_active[e] = active

    def weld_active(self, name: str) -> bool:
        try:
            return bool(self.data.eq_active[self._eq(name)])
        except KeyError:
            return False

    # --- reading the physical state --------------------------------------------------------------------

    def spot_center(self, spot: str) -> np.ndarray:
        return spot_position(spot, self.config.board_offset)

    def particles_in(self, spot: str) -> int:
        """How many active dust grains or chips lie on the board inside ``spot``'s radius."""
        c = self.spot_center(spot)
        n = 0
        for p in self.particles:
            if self.model.geom_contype[p.geom] == 0:
                continue  # a parked chip
            pos = self.data.xpos[p.body]
            if (np.hypot(pos[0] - c[0], pos[1] - c[1]) < SPOT_RADIUS
                    and c[2] - 0.002 < pos[2] < c[2] + 0.03):
                n += 1
        return n

    def hole_at(self, spot: str) -> bool:
        """Whether the spot's hole geom is shown (drilling switches it on)."""
        return bool(self.model.geom_rgba[self.model.geom(f"hole_{spot.replace('-', '_')}").id, 3] > 0.5)

    def hole_position(self, spot: str) -> np.ndarray:
        """World position of the spot's hole disc (on the board's surface)."""
        return self.data.geom_xpos[self.model.geom(f"hole_{spot.replace('-', '_')}").id].copy()

    def screw_seated_at(self, spot: str) -> bool:
        """Whether some screw stands upright in the spot's hole, held by its seat weld."""
        if not self.hole_at(spot):
            return False
        c = self.spot_center(spot)
        for s in self.screws:
            b = self.model.body(s).id
            pos, mat = self.data.xpos[b], self.data.xmat[b].reshape(3, 3)
            if (np.hypot(pos[0] - c[0], pos[1] - c[1]) < 0.004 and abs(pos[2] - c[2] - SCREW_HEAD) < 0.004
                    and mat[2, 2] > math.cos(math.radians(10)) and self.weld_active(f"seat_{s}")):
                return True
        return False

    def tool_on_rack(self, tool: str) -> bool:
        """Whether ``tool`` hangs in its rack slot (within 2 cm, held by the rack and not by the arm)."""
        if tool not in self.tool_bodies:
            return False
        if not self.usage.moves_tool(tool):
            return True  # built fixed in its slot
        n = tool.replace(" ", "_")
        pos = self.data.xpos[self.tool_bodies[tool]]
        return (bool(np.linalg.norm(pos - tool_slot(tool)[0]) < 0.02) and self.weld_active(f"rack_{n}")
                and not self.weld_active(f"hold_{n}"))

    def read_world(self) -> World:
        """The world as the simulation shows it (what the paper's Kinect would report)."""
        spots = {s: SpotState(dirty=self.particles_in(s) > 0, hole=self.hole_at(s),
                              screw=self.screw_seated_at(s)) for s in SPOTS}
        return World(spots=spots, tools=tuple(t for t in self.tool_bodies if self.tool_on_rack(t)))

    # --- changing it (the effects that physics alone cannot make) -------------------------------------

    def show_hole(self, spot: str) -> None:
        self.model.geom_rgba[self.model.geom(f"hole_{spot.replace('-', '_')}").id, 3] = 1.0

    def spawn_chips(self, spot: str, rng: np.random.Generator) -> int:
        """Make the spot's parked chips real: drop them around the hole, with contacts and weight."""
        c = self.spot_center(spot)
        k = 0
        for p in self.particles:
            if not (p.chip and p.spot == spot) or self.model.geom_contype[p.geom] != 0:
                continue
            r = rng.uniform(0.012, 0.028)
            a = rng.uniform(0, 2 * math.pi)
            # Chips do not collide with each other (see the collision bits), so all can lie on the board.
            self.data.qpos[p.qadr:p.qadr + 3] = c + np.array([r * math.cos(a), r * math.sin(a),
                                                               PARTICLE_HALF + 0.0005])
            self.data.qpos[p.qadr + 3:p.qadr + 7] = (1, 0, 0, 0)
            self.data.qvel[p.dadr:p.dadr + 6] = 0
            self.model.geom_contype[p.geom], self.model.geom_conaffinity[p.geom] = _PARTICLE
            # MuJoCo's broad phase filters by the body's union of its geoms' bits: update it too.
            self.model.body_contype[p.body], self.model.body_conaffinity[p.body] = _PARTICLE
            self.model.geom_rgba[p.geom, 3] = 1.0
            self.model.body_gravcomp[p.body] = 0.0
            k += 1
        mujoco.mj_forward(self.model, self.data)
        return k

    def set_screw_collisions(self, screw: str, on: bool) -> None:
        b = self.model.body(screw).id
        for g in range(self.model.body_geomadr[b], self.model.body_geomadr[b] + self.model.body_geomnum[b]):
            self.model.geom_contype[g], self.model.geom_conaffinity[g] = _SCREW if on else _OFF
        self.model.body_contype[b], self.model.body_conaffinity[b] = _SCREW if on else _OFF

    def free_rack_screw(self) -> str | None:
        """A screw still standing in the tray, if any."""
        for s in self.screws:
            if s.startswith("screw_rack") and self.weld_active(f"tray_{s}"):
                return s
        return None

    def arm_q(self) -> np.ndarray:
        return self.data.qpos[self.arm_qadr].copy()

    def arm_collisions(self) -> list[tuple[str, str]]:
        """Contacts between an arm link and the board, the rack or the table: (arm geom, other geom)."""
        d = self.data
        if d.ncon == 0:
            return []
        pairs = d.contact.geom[: d.ncon]
        a_in = self._arm_mask[pairs]
        e_in = self._env_mask[pairs]
        hit = (a_in[:, 0] & e_in[:, 1]) | (a_in[:, 1] & e_in[:, 0])
        out = []
        for g1, g2 in pairs[hit]:
            a, b = (g1, g2) if g1 in self.arm_geoms else (g2, g1)
            out.append((self.model.geom(int(a)).name, self.model.body(int(self.model.geom_bodyid[b])).name))
        return out

    def tool_collision(self, tool: str) -> str | None:
        """The body (board, rack, table) that a held tool touches, if any."""
        d = self.data
        if d.ncon == 0:
            return None
        mask = self._tool_masks[tool]
        pairs = d.contact.geom[: d.ncon]
        t_in, e_in = mask[pairs], self._env_mask[pairs]
        hit = (t_in[:, 0] & e_in[:, 1]) | (t_in[:, 1] & e_in[:, 0])
        if not hit.any():
            return None
        g1, g2 = pairs[hit][0]
        other = g2 if mask[g1] else g1
        return str(self.model.body(int(self.model.geom_bodyid[other])).name)

    def tool_touches_board(self, tool: str, geom_suffix: str | None = None) -> bool:
        """Whether a held tool's geoms (optionally only the one named ``..._suffix``) touch the board."""
        d = self.data
        if d.ncon == 0:
            return False
        geoms = self.tool_geoms[tool]
        if geom_suffix is not None:
            geoms = np.array([g for g in geoms if self.model.geom(int(g)).name.endswith(geom_suffix)])
        pairs = d.contact.geom[: d.ncon]
        hit = ((np.isin(pairs[:, 0], geoms) & (pairs[:, 1] == self.board_geom))
               | (np.isin(pairs[:, 1], geoms) & (pairs[:, 0] == self.board_geom)))
        return bool(hit.any())
