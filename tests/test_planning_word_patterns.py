"""Every word-pattern file of the language path: each pattern matches its examples and none of its
counterexamples (at least two of the one and one of the other), and its names are unique."""

from __future__ import annotations

import pytest

from exeplan.planning.conditions import CONDITIONS
from exeplan.planning.disambiguation import CUES, NEGATION, REMINDERS
from exeplan.planning.goals import GOALS
from exeplan.planning.planner import ANAPHORA
from exeplan.planning.repeats import REPEATS
from exeplan.planning.requirements import REQUIREMENTS
from exeplan.planning.resolver import INSTRUMENTS
from exeplan.planning.retractions import RETRACTIONS
from exeplan.planning.spot_scope import STATES
from exeplan.planning.word_patterns import WordPatterns

FILES = {"conditions": CONDITIONS, "states": STATES, "instruments": INSTRUMENTS, "anaphora": ANAPHORA,
         "goals": GOALS, "retractions": RETRACTIONS,
         "repeats": REPEATS, "requirements": REQUIREMENTS, "negation": NEGATION,
         "reminders": REMINDERS, "cues": CUES}
CASES = [(name, p) for name, wp in FILES.items() for p in wp.patterns]


@pytest.mark.parametrize(("file", "pattern"), CASES, ids=[f"{n}: {p['name']}" for n, p in CASES])
def test_every_pattern_matches_its_examples_and_not_its_counterexamples(file: str, pattern: dict) -> None:
    patterns = FILES[file]
    assert len(pattern["examples"]) >= 2 and pattern["counterexamples"]
    for text in pattern["examples"]:
        assert patterns.match_one(pattern, text), text
        assert pattern in patterns.matches(text)
    for text in pattern["counterexamples"]:
        assert not patterns.match_one(pattern, text), text


@pytest.mark.parametrize("patterns", FILES.values(), ids=list(FILES))
def test_pattern_names_are_unique(patterns: WordPatterns) -> None:
    names = [p["name"] for p in patterns.patterns]
    assert len(names) == len(set(names))


def test_every_pattern_file_of_the_language_path_is_tested() -> None:
    from pathlib import Path

    import exeplan.planning

    here = Path(exeplan.planning.__file__).parent / "patterns"
    word_pattern_files = {wp.path.name for wp in FILES.values()}
    # steps.json (tests/test_planning_step_patterns.py), normalise.json and breaks.json have tests of their own.
    others = {"steps.json", "normalise.json", "breaks.json"}
    assert {p.name for p in here.glob("*.json")} == word_pattern_files | others
