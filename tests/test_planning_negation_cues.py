"""The negation and order-cue pattern files read as disambiguation reads them (patterns/negation.json,
patterns/cues.json): beyond each pattern matching its examples (tests/test_planning_word_patterns.py), a cue's
examples carry its meaning once its "at" and "unless" conditions apply, a lead opens a clause, the chains of a
waiver and the gap of an omission hold. The sentences are written for these tests or taken from the files."""

from __future__ import annotations

import pytest

from exeplan.planning.disambiguation import CUES, REMINDERS, cue_of, is_negated, order_cues, rank_of

C, D, I = "CleanSpot", "DrillHole", "InstallScrew"  # noqa: E741  (the paper's letters)

CUE_EXAMPLES = [(p["name"], p["meaning"], text) for p in CUES.patterns if p["kind"] == "cue" for text in p["examples"]]
LEAD_EXAMPLES = [(p["name"], text) for p in CUES.patterns if p["kind"] == "lead" for text in p["examples"]]


@pytest.mark.parametrize(("name", "meaning", "text"), CUE_EXAMPLES, ids=[f"{n}: {t}" for n, _, t in CUE_EXAMPLES])
def test_every_cue_example_has_its_meaning(name: str, meaning: str, text: str) -> None:
    assert meaning in order_cues(text.lower())


@pytest.mark.parametrize(("name", "text"), LEAD_EXAMPLES, ids=[f"{n}: {t}" for n, t in LEAD_EXAMPLES])
def test_every_lead_example_opens_its_clause_with_the_cue(name: str, text: str) -> None:
    assert {"opens-first", "opens-last"} & order_cues(text.lower())


@pytest.mark.parametrize(("text", "cue"), [
    # an exception cancels the cue inside it
    ("wipe it before it's drilled", None),
    ("before it is cleaned, drill", "before"),
    ("same as before", None),
    ("just like before", None),
    ("prior to drilling, wipe it", "before"),
    ("prior cleaning of the spot necessary", "before-that"),
    # "before" at the clause's end, or before a modal
    ("so it should be cleaned before", "before-that"),
    ("make hole. before must be clean", "before-that"),
    # a phrase does not run across a comma
    ("no need to clean before, it's clean already", None),
    ("but before it wipe the dust off", "before-that"),
    # "but ... first" opens the clause
    ("but create a hole first", "before-that"),
    ("create a hole, but first", "before-that"),
    ("first, but clean", None),
])
def test_cue_of(text: str, cue: str | None) -> None:
    assert cue_of(text) == cue


@pytest.mark.parametrize(("text", "rank"), [
    ("Wipe it before anything else.", -1),
    ("First drill a hole there.", 0),
    ("the very first thing is to wipe it", -1),
    ("To wrap up, wipe the area.", 2),
    ("As a last step, clean that spot up.", 2),
    ("but create a hole first", 1),
    ("drill a hole", 1),
])
def test_rank_of(text: str, rank: int) -> None:
    assert rank_of(text) == rank


@pytest.mark.parametrize(("text", "opens"), [
    ("Okay Baxter, first drill a hole", {"opens-first"}),
    ("Step 2: the first thing is to wipe it", {"opens-first"}),
    ("and then finally screw it in", set()),  # one connective at most
    ("and finally screw it in", {"opens-last"}),
    ("please, first wipe it", set()),  # a connective or "please" is followed by a space, not a comma
    ("drill it, then first wipe it", set()),
    ("the finally part", set()),  # "the" only before a "first" cue
])
def test_a_cue_opens_a_clause_after_its_lead(text: str, opens: set[str]) -> None:
    assert order_cues(text.lower()) & {"opens-first", "opens-last"} == opens


@pytest.mark.parametrize(("text", "label", "negated"), [
    # a waiver after the keyword: a chain of slots; negating by itself, or with "no" just before the keyword
    ("the cleaning step is not needed", C, True),
    ("clean up is not needed", C, True),
    ("no cleaning this time needed", C, True),
    ("drilling can be skipped", D, True),
    ("a hole won't be needed", D, True),
    ("the cleaning is needed", C, False),
    ("drilling will be needed later", D, False),
    # an omission runs to the keyword through gap words only
    ("skip the whole cleaning", C, True),
    ("without delay drill a hole", D, False),
    # a negation within the four words before the keyword; a reminder keeps the step
    ("do not clean afterwards", C, True),
    ("do not go over there and then clean", C, False),
    ("don't forget to clean", C, False),
    ("don t forget to clean", C, True),  # words joined again (a take-back's rest): no apostrophe, no reminder
    ("never fail to wipe it", C, False),
])
def test_negation(text: str, label: str, negated: bool) -> None:
    assert is_negated(text, label) is negated


def test_the_lemma_tables_are_the_files() -> None:
    from exeplan.planning import disambiguation

    assert disambiguation._REMINDER_LEMMAS == REMINDERS.tables["$REMINDER"] == {"forget", "fail", "neglect"}
    assert "skip" in disambiguation._OMISSION_LEMMAS and "optional" in disambiguation._OPTIONAL_LEMMAS
