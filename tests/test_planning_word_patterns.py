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
    # steps.json (tests/test_planning_step_patterns.py), normalise.json, breaks.json and refused.json
    # (tests/test_planning_goals_restated.py) have tests of their own.
    others = {"steps.json", "normalise.json", "breaks.json", "refused.json"}
    assert {p.name for p in here.glob("*.json")} == word_pattern_files | others


def _matcher_spans(patterns: WordPatterns, text: str) -> list[tuple[str, int, int]]:
    """The matcher's own matches, run whatever the words (what ``spans`` gave before its prefilter)."""
    from spacy.tokens import Doc

    toks = patterns.tokens(text)
    if not toks:
        return []
    vocab, matcher = patterns._matcher
    return [(patterns.patterns[int(vocab.strings[key])]["name"], s, e) for key, s, e in matcher(Doc(vocab, words=toks))]


#: Every example and counterexample of every file, each text tried against every file's patterns.
ALL_TEXTS = sorted({t for wp in FILES.values() for p in wp.patterns for t in (*p["examples"], *p["counterexamples"])})


@pytest.mark.parametrize("patterns", FILES.values(), ids=list(FILES))
def test_the_prefilter_skips_only_texts_the_matcher_matches_nothing_in(patterns: WordPatterns) -> None:
    skipped = 0
    for text in ALL_TEXTS:
        want = _matcher_spans(patterns, text)
        assert [(p["name"], s, e) for p, s, e in patterns.spans(text)] == want, text
        toks = patterns.tokens(text)
        assert patterns.tail(text) == (" ".join(toks[min(s for _, s, _ in want):]) if want else None), text
        if not patterns._may_match(toks):
            assert want == [], text
            skipped += 1
    if all(patterns._required):  # (a file with a pattern of no required word runs its matcher on every text)
        assert skipped > 0  # the prefilter does skip texts (the other files' examples are mostly not this file's)


def test_every_word_pattern_file_has_required_words() -> None:
    # A file with a pattern without a required word would always run its matcher (the prefilter gives up).
    # (but the cue file's lead slots: punctuation marks, list markers, adverbs in -ly match by shape, not by word)
    free = {(name, wp.patterns[k]["name"]) for name, wp in FILES.items() for k, r in enumerate(wp._required) if not r}
    assert free == {("cues", "marks"), ("cues", "list marker"), ("cues", "adverb in -ly")}
