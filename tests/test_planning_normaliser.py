"""The normaliser's rule table: every rule changes its examples and leaves its counterexamples alone."""

from __future__ import annotations

import pytest

from exeplan.planning.normaliser import Normaliser, Rewrite, _tokenizer, load_rules

RULES = load_rules()
NORM = Normaliser(spelling=None)


def _fires(rule: Rewrite, text: str) -> bool:
    words = [t.text for t in _tokenizer()(text)]
    return any(rule.matches(words, i) for i in range(len(words)))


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
])
def test_rewrites(text: str, expected: str) -> None:
    assert NORM.rewrite(text) == expected


def test_spelling_runs_after_the_rewrites() -> None:
    norm = Normaliser(spelling=lambda t: t.replace("drll", "drill"))
    assert norm("drll BR pls") == "drill bottom right please"
