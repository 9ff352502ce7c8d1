"""The JSON Schemas (draft 2020-12) of the line formats of DESIGN section 5.1, shipped with the package.

- ``instruction.schema.json``: an input line of ``exeplan plan`` (``{"id", "text", "world"}``).
- ``plan.schema.json``: an output line of ``exeplan plan``, a plan or an error line (the input of
  ``exeplan simulate``).
- ``world.schema.json``: the world of DESIGN section 3, which both refer to.

docs/CONTRACTS.md documents them. :func:`problem` checks one parsed line against a schema and says
what is wrong in one short sentence that names the field (``steps[0].mes must be an object or null,
got an array``); the commands put that sentence into the line's error or failure.

Examples
--------
>>> problem("instruction", {"id": "a1", "text": "Drill a hole.", "extra": 1}) is None
True
>>> problem("instruction", {"id": "a1", "text": "  "})
'text must be a non-empty string'
>>> problem("plan", {"id": "p", "steps": [{"subgoal": "DrillHole", "mes": []}]})
'steps[0].mes must be an object or null, got an array'
>>> problem("plan", {"id": "p", "error": "no text"}) is None
True
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from functools import cache
from importlib import resources
from typing import TYPE_CHECKING, Any, Final, Literal

if TYPE_CHECKING:  # jsonschema is imported on first use: every ``exeplan`` command imports this module
    from jsonschema import Draft202012Validator
    from jsonschema.exceptions import ValidationError
    from referencing import Registry

SchemaName = Literal["instruction", "plan", "world"]
NAMES: Final[tuple[SchemaName, ...]] = ("instruction", "plan", "world")
#: A message quotes at most this many characters of a bad value (a value may be megabytes long).
QUOTE_CHARS: Final = 60

_JSON_TYPES: Final = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null",
                      int: "a number", float: "a number"}
_TYPE_WORDS: Final = {"object": "an object", "array": "an array", "string": "a string", "boolean": "a boolean",
                      "null": "null", "number": "a number", "integer": "an integer"}


def schema(name: SchemaName) -> dict[str, Any]:
    """The schema ``name`` as shipped (``exeplan/schemas/{name}.schema.json``)."""
    return json.loads(resources.files("exeplan.schemas").joinpath(f"{name}.schema.json").read_text(encoding="utf-8"))


@cache
def _registry() -> Registry:
    from referencing import Registry, Resource

    # The schemas refer to each other by their $id; resolving them here means no lookup ever leaves the package.
    resources_ = [Resource.from_contents(schema(n)) for n in NAMES]
    return Registry().with_resources((r.id(), r) for r in resources_)  # type: ignore[misc]


@cache
def validator(name: SchemaName) -> Draft202012Validator:
    """A validator of schema ``name`` (built once)."""
    from jsonschema import Draft202012Validator

    return Draft202012Validator(schema(name), registry=_registry())


def field_path(path: Iterable[str | int]) -> str:
    """``["steps", 0, "mes"]`` -> ``"steps[0].mes"`` (the way the messages name a field).

    >>> field_path(["world", "spots", "center", "dirty"])
    'world.spots.center.dirty'
    """
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _quote(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= QUOTE_CHARS else text[: QUOTE_CHARS - 3] + "..."


def _kind(value: Any) -> str:
    return _JSON_TYPES.get(type(value), type(value).__name__)


def _expected(types: str | Sequence[str]) -> str:
    words = [_TYPE_WORDS.get(t, t) for t in ([types] if isinstance(types, str) else types)]
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def describe(error: ValidationError) -> str:
    """One sentence for one schema violation, naming the field (the line's own key path)."""
    where = field_path(error.absolute_path) or "the line"
    kind, value, arg = error.validator, error.instance, error.validator_value
    if kind == "type":
        return f"{where} must be {_expected(arg)}, got {_kind(value)}"
    if kind == "required":
        missing = [k for k in arg if isinstance(value, dict) and k not in value]
        return f"{where} needs {', '.join(repr(k) for k in missing)}"
    if kind == "enum" and "propertyNames" in error.schema_path:
        return f"{where} has an unknown key {_quote(value)} (keys: {', '.join(map(str, arg))})"
    if kind == "enum":
        return f"{where} must be one of {', '.join(map(str, arg))}, got {_quote(value)}"
    if kind == "pattern" and where == "text":
        return "text must be a non-empty string"
    if kind == "additionalProperties":
        extra = sorted(k for k in value if k not in error.schema.get("properties", {}))
        return f"{where} has unknown key(s): {', '.join(_quote(k) for k in extra)}"
    if kind in ("minItems", "maxItems"):
        return f"{where} must have exactly {arg} items" if error.schema.get("minItems") == error.schema.get(
            "maxItems") else f"{where}: {kind} {arg}"
    return f"{where}: {error.message[:200]}"


def problem(name: SchemaName, obj: Any) -> str | None:
    """What is wrong with ``obj`` as a line of schema ``name``, or ``None`` when it is valid."""
    from jsonschema.exceptions import best_match

    error = best_match(validator(name).iter_errors(obj))
    return None if error is None else describe(error)
