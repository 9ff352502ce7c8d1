"""Bounds on hostile input: how long an instruction, a line and a plan may be (issue 18, point 4).

Over a bound, a line gets an error line with a message that names the bound and the option that
moves it; the run goes on. Nothing is ever truncated silently.

Examples
--------
>>> check_instruction("Drill a hole.")
>>> check_instruction("Drill a hole.", limit=5)
Traceback (most recent call last):
...
exeplan.limits.InputTooLarge: the instruction has 13 characters; at most 5 are planned (--max-instruction-chars)
"""

from __future__ import annotations

from typing import Final

#: Characters of an instruction's text that ``exeplan plan`` plans (a 2 MB text took 222 s before).
MAX_INSTRUCTION_CHARS: Final = 5_000
#: Steps of a plan that ``exeplan simulate`` runs (500 valid steps took 117 s before).
MAX_PLAN_STEPS: Final = 50
#: Bytes of one input line read at all (the text, its JSON escapes and a world fit many times over);
#: a longer line is skipped unread, so one line cannot fill the memory.
MAX_LINE_BYTES: Final = 1_000_000

class InputTooLarge(ValueError):
    """An input over one of the bounds; the message names the bound and the option that moves it."""


def check_instruction(text: str, limit: int = MAX_INSTRUCTION_CHARS) -> None:
    """Raise :class:`InputTooLarge` if ``text`` is longer than ``limit`` characters.

    ``exeplan plan`` checks every line with it before planning. :meth:`Planner.plan
    <exeplan.planning.planner.Planner.plan>` itself plans what it is given (the evaluation plans stored
    answers of up to 20,000 characters); a program that plans untrusted text calls this first.
    """
    if len(text) > limit:
        raise InputTooLarge(f"the instruction has {len(text):,} characters; at most {limit:,} are planned "
                            "(--max-instruction-chars)")


def check_steps(n_steps: int, limit: int = MAX_PLAN_STEPS) -> None:
    """Raise :class:`InputTooLarge` if a plan of ``n_steps`` steps is longer than ``limit``.

    >>> check_steps(500)
    Traceback (most recent call last):
    ...
    exeplan.limits.InputTooLarge: the plan has 500 steps; at most 50 are simulated (--max-steps)
    """
    if n_steps > limit:
        raise InputTooLarge(f"the plan has {n_steps:,} steps; at most {limit:,} are simulated (--max-steps)")


def positive_int(text: str) -> int:
    """An ``argparse`` type: a whole number of at least 1."""
    value = int(text)
    if value < 1:
        raise ValueError(f"must be at least 1, got {value}")
    return value


def share(text: str) -> float:
    """An ``argparse`` type: a share between 0 and 1.

    >>> share("0.25")
    0.25
    """
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"must be between 0 and 1, got {value}")
    return value
