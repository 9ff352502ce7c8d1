"""The normaliser's rule table: every rule changes its examples and leaves its counterexamples alone."""

from __future__ import annotations

import pytest
from planning_helpers import keyword_planner

from exeplan.planning.normaliser import ClauseBreaks, Normaliser, Rewrite, _tokenizer, load_rules

RULES = load_rules()
NORM = Normaliser(spelling=None)


def _fires(rule: Rewrite, text: str) -> bool:
    doc = _tokenizer()(text)
    words, spaces = [t.text for t in doc], [bool(t.whitespace_) for t in doc]
    return any(rule.matches(words, i, spaces) for i in range(len(words)))


@pytest.mark.parametrize("rule", RULES, ids=[r.name for r in RULES])
def test_every_rule_has_examples_that_fire_and_counterexamples_that_do_not(rule: Rewrite) -> None:
    assert len(rule.examples) >= 2 and rule.counterexamples
    for text in rule.examples:
        assert _fires(rule, text), text
        assert NORM.rewrite(text) != text, text
    for text in rule.counterexamples:
        assert not _fires(rule, text), text


@pytest.mark.parametrize(("text", "expected"), [
    ("drill BR n screw in w/ driver pls", "drill bottom right and screw in with driver please"),
    ("wipe ctr -> drill", "wipe center, then drill"),
    ("um, drill a whole in the bottom write", "drill a hole in the bottom right"),
    ("clean btm rt → drill", "clean bottom right, then drill"),
    ("Drill a hole at the center.", "Drill a hole at the center."),
    ("Upper right is dirty - wipe it. Then drill the upper-right spot.",
     "Upper right is dirty, wipe it. Then drill the upper-right spot."),
])
def test_rewrites(text: str, expected: str) -> None:
    assert NORM.rewrite(text) == expected


def test_spelling_runs_after_the_rewrites() -> None:
    norm = Normaliser(spelling=lambda t: t.replace("drll", "drill"))
    assert norm("drll BR pls") == "drill bottom right please"


BREAKS = ClauseBreaks.load()


@pytest.mark.parametrize("rule", BREAKS.rules, ids=[r["name"] for r in BREAKS.rules])
def test_every_clause_break_rule_makes_its_examples_and_leaves_its_counterexamples(rule: dict) -> None:
    assert len(rule["examples"]) >= 2 and rule["counterexamples"]
    for text, expected in rule["examples"]:
        assert BREAKS(text) == expected
    for text in rule["counterexamples"]:
        assert BREAKS(text) == text


def test_clause_breaks_leave_punctuated_text_alone() -> None:
    text = "Drill the center, then wipe it. Clean it drill it, don't touch the rest, screw it in."
    assert BREAKS(text) == text


DIRTY = {"spots": {"center": {"dirty": True}, "upper-right": {"dirty": True}}}


@pytest.mark.parametrize(("text", "world", "expected"), [
    ("upper right clean it off drill it then screw it in dont touch the center", DIRTY,
     ("CleanSpot", "DrillHole", "InstallScrew")),
    ("center is a mess clean it with the cloth dont touch the screw", DIRTY, ("CleanSpot",)),
    ("center spot drill it once and then get out of there dont do nothing else", None, ("DrillHole",)),
])
def test_run_on_speech_is_read_clause_by_clause(text: str, world: dict | None, expected: tuple) -> None:
    assert keyword_planner().plan(text, world).subgoals == expected


def test_a_normalised_text_is_kept_and_equal_to_a_fresh_normalisers_and_the_memo_is_bounded(monkeypatch) -> None:
    import exeplan.planning.normaliser as normaliser

    calls: list[str] = []

    def spelling(t: str) -> str:
        calls.append(t)
        return t.replace("drll", "drill")

    monkeypatch.setattr(normaliser, "MEMO_SIZE", 2)
    norm = Normaliser(spelling=spelling)
    assert norm("drll BR pls") == norm("drll BR pls") == Normaliser(spelling=spelling)("drll BR pls")
    assert len(calls) == 2  # the second call was kept; the fresh normaliser computed it again
    for text in ("um wipe ctr", "drill BR n screw", "clean the whole spot"):
        norm(text)
    assert len(norm._memo) <= 2
