"""The examples in the docstrings of the language path's components and of the volunteers' corpus run."""

from __future__ import annotations

import doctest

import pytest

import exeplan.annotation.tfidf_baseline as tfidf_baseline
import exeplan.collection.volunteers as volunteers
import exeplan.collection.volunteers.agreement as agreement
import exeplan.planning.conditions as conditions
import exeplan.planning.disambiguation as disambiguation
import exeplan.planning.interpretation as interpretation
import exeplan.planning.normaliser as normaliser
import exeplan.planning.resolver as resolver
import exeplan.planning.spot_scope as spot_scope
import exeplan.planning.step_patterns as step_patterns
import exeplan.planning.word_patterns as word_patterns

LANGUAGE_PATH = [normaliser, step_patterns, conditions, spot_scope, word_patterns, resolver, disambiguation,
                 interpretation]


@pytest.mark.parametrize("module", [*LANGUAGE_PATH, volunteers, agreement, tfidf_baseline], ids=lambda m: m.__name__)
def test_doctests(module: object) -> None:
    result = doctest.testmod(module)  # type: ignore[arg-type]
    assert result.attempted > 0 and result.failed == 0
