"""Simulation: a MuJoCo workcell in which plans are executed and validated (DESIGN section 5.3).

The OpenGL backend is chosen before ``mujoco`` is imported (headless: EGL, else OSMesa), because
MuJoCo fixes it at import; see :mod:`exeplan.simulation.render`.

Public API: :class:`Workcell`, :class:`CellConfig`, :func:`validate_plan`, :func:`validate_json`,
:func:`validate_lines`, :func:`simulate_plans`, :class:`SimResult`.
"""

from exeplan.extras import require

require("sim", what="exeplan.simulation")  # without MuJoCo: the pip line to run, not a bare ImportError

from exeplan.simulation.render import select_gl_backend  # noqa: E402

select_gl_backend(probe=False)

from exeplan.simulation.validate import (  # noqa: E402  (mujoco must be imported after the GL choice)
    KINDS,
    SimResult,
    goal_spot,
    simulate_plans,
    validate_json,
    validate_lines,
    validate_plan,
)
from exeplan.simulation.workcell import CellConfig, Workcell  # noqa: E402

__all__ = ["KINDS", "CellConfig", "SimResult", "Workcell", "goal_spot", "select_gl_backend",
           "simulate_plans", "validate_json", "validate_lines", "validate_plan"]
