"""exePlan: crowd-collected natural-language robot instructions turned into machine-executable plans.

The subpackages follow the pipeline: ``collection`` -> ``annotation`` -> ``planning`` (with its
learner in ``training``) -> ``evaluation`` and ``simulation``; ``dashboards`` and the ``exeplan``
command (``exeplan.cli`` with one module per job in ``exeplan.commands``) are faces over them.

The Python API's main names are here, loaded when first used (so that ``import exeplan`` stays cheap)::

    >>> from exeplan import Plan, Planner, World
    >>> World.from_json({"spots": {"center": {"dirty": True}}}).spots["center"].dirty
    True
    >>> planner = Planner.load("workspace")          # doctest: +SKIP
    >>> planner.plan("drill a hole in the middle", World()).subgoals  # doctest: +SKIP
    ('DrillHole',)
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: The public names and the modules they live in.
_API = {"Planner": "exeplan.planning.planner", "Plan": "exeplan.plans", "Step": "exeplan.plans",
        "MES": "exeplan.plans", "World": "exeplan.world", "Workspace": "exeplan.workspace"}

if TYPE_CHECKING:
    from exeplan.planning.planner import Planner
    from exeplan.plans import MES, Plan, Step
    from exeplan.workspace import Workspace
    from exeplan.world import World


def __getattr__(name: str) -> Any:
    if name in _API:
        return getattr(import_module(_API[name]), name)
    raise AttributeError(f"module 'exeplan' has no attribute {name!r}")


__all__ = ["MES", "Plan", "Planner", "Step", "Workspace", "World", "__version__"]
