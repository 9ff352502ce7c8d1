"""Steps, plans and their JSON (DESIGN section 5.1).

The dataclasses are the planner's output; :meth:`Plan.to_json` is the exact line ``exeplan plan``
writes, and :meth:`Plan.from_json` reads it back (the simulation and evaluation read plans this way).

Examples
--------
>>> mes = MES(precon=("point is clean", "no hole exists"), loc="center",
...           act=("place", "drill", "leave"), tool="driller")
>>> step = Step(subgoal="DrillHole", origin="instructed", mes=mes)
>>> Step.from_json(step.to_json()) == step
True
>>> mes.is_complete()
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

from exeplan.vocabulary import MES_TYPES, SUBGOALS
from exeplan.world import World

Origin = Literal["instructed", "inferred"]
Triple = tuple[str, str, str]


class PlanFormatError(ValueError):
    """A plan line that does not follow DESIGN section 5.1."""


@dataclass(frozen=True, slots=True)
class MES:
    """Machine execution specification of one step: precondition, location, actions, tool, requirements."""

    precon: tuple[str, ...] = ()
    loc: str | None = None
    act: tuple[str, ...] = ()
    tool: str | None = None
    req: tuple[str, ...] = ()

    def is_complete(self) -> bool:
        """A step's MES is complete when it names a location, a tool and an action sequence.

        Preconditions are checked against the world (not stated), and requirements are optional.
        """
        return self.loc is not None and self.tool is not None and len(self.act) > 0

    def missing(self) -> list[str]:
        """The MES types that completeness needs and this MES lacks."""
        return [t for t, ok in (("loc", self.loc), ("act", self.act), ("tool", self.tool)) if not ok]

    def to_json(self) -> dict[str, Any]:
        return {"precon": list(self.precon), "loc": self.loc, "act": list(self.act), "tool": self.tool,
                "req": list(self.req)}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> MES:
        if not isinstance(data, Mapping):  # e.g. a list: it has no keys to read (an AttributeError before)
            raise PlanFormatError(f"a step's mes must be a JSON object, got {type(data).__name__}")
        unknown = set(data) - set(MES_TYPES)
        if unknown:
            raise PlanFormatError(f"unknown MES type(s): {', '.join(sorted(unknown))}")
        return cls(precon=tuple(data.get("precon") or ()), loc=data.get("loc"),
                   act=tuple(data.get("act") or ()), tool=data.get("tool"), req=tuple(data.get("req") or ()))


@dataclass(frozen=True, slots=True)
class Step:
    """One executable sub-goal of a plan.

    ``stated`` lists the MES types the instruction stated for this step (the others were filled in by
    interpretation); it is for people (the dashboard) and is not part of the JSON contract.
    """

    subgoal: str
    origin: Origin
    mes: MES
    stated: tuple[str, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        if self.subgoal not in SUBGOALS:
            raise PlanFormatError(f"unknown sub-goal {self.subgoal!r} (sub-goals: {', '.join(SUBGOALS)})")
        if self.origin not in ("instructed", "inferred"):
            raise PlanFormatError(f"origin must be 'instructed' or 'inferred', got {self.origin!r}")

    def to_json(self) -> dict[str, Any]:
        return {"subgoal": self.subgoal, "origin": self.origin, "mes": self.mes.to_json()}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Step:
        if not isinstance(data, Mapping):
            raise PlanFormatError(f"a step must be a JSON object, got {type(data).__name__}")
        try:
            return cls(subgoal=data["subgoal"], origin=data.get("origin", "instructed"),
                       mes=MES.from_json(data.get("mes") or {}))
        except KeyError as e:
            raise PlanFormatError(f"step without {e.args[0]!r}") from None


@dataclass(frozen=True, slots=True)
class Plan:
    """A plan for one instruction, as ``exeplan plan`` writes it (DESIGN section 5.1).

    Attributes
    ----------
    id, method : str
        The instruction's id; the planner that made the plan (``exeplan``, ``literal``, ...).
    task : str or None
        The task the plan model identified (None: the text grounds no formula).
    subgoals, formulas : tuple of str
        What disambiguation found in the text: the instructed sub-goals in execution order (one instructed
        twice is there twice) and the formulas they ground (each once).
    mentioned_mes : tuple of Triple
        The ``(subgoal, type, value)`` triples the text states (types loc, tool, req).
    steps : tuple of Step
        The executable plan after interpretation, in execution order.
    executability : float
        In [0, 1], from the learned weights of the formulas the plan grounds; ``executable`` when at least 0.5.
    notice : str or None
        What the instructor is told when the plan stays below the threshold (or asked, e.g. which spot).
    world : World
        The world the plan starts from.
    """

    id: str
    method: str
    task: str | None
    subgoals: tuple[str, ...]
    formulas: tuple[str, ...]
    mentioned_mes: tuple[Triple, ...]
    steps: tuple[Step, ...]
    executability: float
    executable: bool
    notice: str | None
    world: World
    #: Who made the plan, as ``(key, value)`` pairs: the exeplan version and the English model that
    #: parsed (``parser_model``, ``parser_model_version``); written as an object when not empty.
    provenance: tuple[tuple[str, str], ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The output line of DESIGN section 5.1, keys in the contract's order."""
        out: dict[str, Any] = {
            "id": self.id,
            "method": self.method,
            "task": self.task,
            "subgoals": list(self.subgoals),
            "formulas": list(self.formulas),
            "mentioned_mes": [list(t) for t in self.mentioned_mes],
            "steps": [s.to_json() for s in self.steps],
            "executability": round(float(self.executability), 6),
            "executable": bool(self.executable),
            "notice": self.notice,
            "world": self.world.to_json(),
        }
        if self.provenance:
            out["provenance"] = dict(self.provenance)
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Plan:
        """Read a plan line; raises :class:`PlanFormatError` naming what is wrong."""
        if not isinstance(data, Mapping):
            raise PlanFormatError("a plan must be a JSON object")
        if "error" in data:
            raise PlanFormatError(f"the planner could not plan this line: {data['error']}")
        missing = [k for k in ("id", "steps") if k not in data]
        if missing:
            raise PlanFormatError(f"plan without {', '.join(missing)}")
        steps = data["steps"]
        if not isinstance(steps, list):
            raise PlanFormatError("plan.steps must be a list")
        try:
            world = World.from_json(data.get("world"))
        except ValueError as e:
            raise PlanFormatError(f"plan.world: {e}") from None
        return cls(
            id=str(data["id"]),
            method=str(data.get("method", "exeplan")),
            task=data.get("task"),
            subgoals=tuple(data.get("subgoals") or ()),
            formulas=tuple(data.get("formulas") or ()),
            mentioned_mes=tuple(tuple(t) for t in data.get("mentioned_mes") or ()),  # type: ignore[misc]
            steps=tuple(Step.from_json(s) for s in steps),
            executability=float(data.get("executability", 0.0)),
            executable=bool(data.get("executable", False)),
            notice=data.get("notice"),
            world=world,
            provenance=_provenance(data.get("provenance")),
        )


def _provenance(value: Any) -> tuple[tuple[str, str], ...]:
    if value is None:
        return ()
    if not isinstance(value, Mapping):
        raise PlanFormatError("plan.provenance must be an object")
    return tuple((str(k), str(v)) for k, v in value.items())


def error_line(line_id: str | None, message: str) -> dict[str, Any]:
    """The output line for an input line that could not be planned (DESIGN section 5.1)."""
    return {"id": line_id, "error": message}
