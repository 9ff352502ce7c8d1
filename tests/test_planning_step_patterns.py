"""The step patterns (patterns/steps.json): every pattern names its examples' steps and not its counterexamples'."""

from __future__ import annotations

import pytest

from exeplan.annotation.parsing import Parser
from exeplan.planning.planner import _vetoed
from exeplan.planning.step_patterns import load_patterns, matched_steps, pattern_step

PATTERNS = load_patterns()
PARSER = Parser(progress=False)


def _units(text: str) -> list:
    units = PARSER.parse_instructions([text])[0].units
    assert len(units) == 1, [u.text for u in units]
    return list(units)


@pytest.mark.parametrize("p", PATTERNS, ids=[p.name for p in PATTERNS])
def test_every_pattern_names_its_examples_and_not_its_counterexamples(p) -> None:  # type: ignore[no-untyped-def]
    assert len(p.examples) >= 2 and p.counterexamples
    for text, subgoal in p.examples:
        units = _units(text)
        assert (subgoal, p.name) in matched_steps(units), text
        assert pattern_step(text, units, vetoed=_vetoed) == subgoal, text
    for text in p.counterexamples:
        assert pattern_step(text, _units(text), vetoed=_vetoed) is None, text


def test_the_planners_checks_veto_a_matched_step() -> None:
    text = "the center does not need cleaning"
    assert ("CleanSpot", "a need of the gerund") in matched_steps(_units(text))  # the shape matches ...
    assert pattern_step(text, _units(text), vetoed=_vetoed) is None  # ... but the keyword is negated


def test_a_terse_piece_of_a_step_shape_is_cut_off_as_a_step() -> None:
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parent))
    from planning_helpers import keyword_planner

    planner = keyword_planner()
    assert planner.plan("center drill, clean up after with the rag").subgoals == ("DrillHole", "CleanSpot")
    assert planner.plan("upper right drill, then screw in").subgoals == ("DrillHole", "InstallScrew")


def test_the_matches_are_kept_per_clause_tokens_whatever_the_instruction() -> None:
    from exeplan.planning import step_patterns

    a, b = Parser(progress=False).parse_instructions(["Then sweep the upper right spot."] * 2, ids=["x", "y"])
    ua, ub = a.units[0], b.units[0]
    assert ua != ub and ua.tokens == ub.tokens  # two instructions, the same clause
    step_patterns._token_matches.cache_clear()
    first = matched_steps([ua])
    assert matched_steps([ub]) == first and first  # the second instruction's clause: the first's matches
    assert step_patterns._token_matches.cache_info().misses == 1
