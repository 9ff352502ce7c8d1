"""Input lines of ``exeplan plan`` to its output lines (DESIGN 5.1), batch by batch.

The one path from instruction lines to plan lines: ``exeplan plan`` writes what :func:`plan_lines`
returns, and the MLflow model (:mod:`exeplan.mlflow_model`) predicts through it, so both give the same
records for the same lines (error lines included).
"""

from __future__ import annotations

from typing import Any

from exeplan.limits import MAX_INSTRUCTION_CHARS, InputTooLarge, check_instruction
from exeplan.lines import InputLine, line_id, parse_object
from exeplan.plans import error_line
from exeplan.world import World, WorldError

#: Instructions planned per batch (parsing and detection run once per batch).
BATCH = 256


def parse_line(line: InputLine, max_chars: int = MAX_INSTRUCTION_CHARS
               ) -> tuple[str | None, str | None, World | None, str | None]:
    """``(id, text, world, error)`` of one input line; ``error`` says what is wrong with a bad line.

    The line is checked against ``instruction.schema.json`` (:mod:`exeplan.schemas`) and its text
    against ``max_chars`` (:func:`exeplan.limits.check_instruction`); ``id`` is the line's id as a
    string (the line number when it has none).
    """
    where = line.where  # "line 3", or "part-2.jsonl line 3" when the input is several files
    if line.text is None:
        return None, None, None, f"{where}: {line.problem}"
    obj, why = parse_object(line.text, "instruction")
    given = obj.get("id") if obj is not None else None
    # A line without an id is named by its number; one whose id is unusable carries none.
    the_id = line_id(obj, default=str(line.number) if obj is not None and given is None else None)
    if why is not None:
        return the_id, None, None, f"{where}: {why}"
    assert obj is not None
    text = obj["text"]
    try:
        check_instruction(text, max_chars)
        world = World.from_json(obj.get("world"))
    except InputTooLarge as e:
        return the_id, None, None, f"{where}: {e}"
    except WorldError as e:
        return the_id, None, None, f"{where}: bad world: {e}"
    return the_id, text, world, None


def plan_lines(planner: Any, lines: list[InputLine], max_chars: int = MAX_INSTRUCTION_CHARS) -> list[dict[str, Any]]:
    """The output rows of a batch of input lines, in their order: a plan or an error line each.

    What ``exeplan plan`` writes for these lines (the MLflow model predicts through it too).
    """
    rows: list[dict[str, Any] | None] = []
    todo: list[tuple[int, str, str, World]] = []
    for line in lines:
        line_id_, text, world, error = parse_line(line, max_chars)
        if error is not None:
            rows.append(error_line(line_id_, error))
        else:
            rows.append(None)
            todo.append((len(rows) - 1, line_id_, text, world))  # type: ignore[arg-type]
    if not todo:
        return rows  # type: ignore[return-value]
    items = [(i, t, w) for _, i, t, w in todo]
    try:
        plans = planner.plan_many(items) if hasattr(planner, "plan_many") else \
            [planner.plan(t, w, id=i) for i, t, w in items]
        for (pos, *_), plan in zip(todo, plans, strict=True):
            rows[pos] = plan.to_json()
    except Exception:  # one bad instruction must not lose the batch: retry one by one
        for pos, i, t, w in todo:
            try:
                rows[pos] = planner.plan(t, w, id=i).to_json()
            except Exception as e:  # reported in the line; the run goes on
                rows[pos] = error_line(i, f"planning failed: {type(e).__name__}: {e}")
    return rows  # type: ignore[return-value]
