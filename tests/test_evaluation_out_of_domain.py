"""False detections on out-of-domain commands: each detector's own labels and through the planner's checks."""

from __future__ import annotations

from exeplan.annotation.parsing import Parser
from exeplan.evaluation.out_of_domain import false_detections
from exeplan.evaluation.tables_md import _huric_section


class _Always:
    def predict(self, units):  # type: ignore[no-untyped-def]
        return ["DrillHole"] * len(units)


class _Never:
    def predict(self, units):  # type: ignore[no-untyped-def]
        return ["Other"] * len(units)


def test_false_detections_count_commands_by_own_labels_and_through_the_checks() -> None:
    commands = ["bring the book to the kitchen", "clean the surface", "That's all."]
    got = false_detections({"always": _Always(), "never": _Never()}, commands, Parser(progress=False))
    # Every command has a DrillHole unit of its own; the checks keep the book (no keyword to contradict),
    # correct the surface to a clean (its keyword) and drop the clause without content.
    assert got["always"] == {"raw": 3, "checked": 2, "n_commands": 3}
    # The checks can also add one: "clean" in the imperative names its step whatever the detector says.
    assert got["never"] == {"raw": 0, "checked": 1, "n_commands": 3}


def test_a_step_verb_on_a_household_thing_is_no_false_detection() -> None:
    got = false_detections({"always": _Always(), "never": _Never()}, ["clean the mirror", "wash the dishes"],
                           Parser(progress=False))
    assert got["always"]["checked"] == 0 and got["never"]["checked"] == 0


def test_the_huric_section_gives_shares_or_says_why_not() -> None:
    lines = _huric_section({"NB TC": {"raw": 296, "checked": 282, "n_commands": 656}})
    assert "| NB TC | 0.451 (296) | 0.430 (282) |" in lines
    assert any("HuRIC was not given (`--huric DIR` or `$EXEPLAN_HURIC`" in line for line in _huric_section(None))
