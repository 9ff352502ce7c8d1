"""The crowd's writing styles: labels and steps of every device, MES by the guide, and a crowd unchanged
around them (styles=0 is the crowd without styles; the lab set never changes)."""

from __future__ import annotations

import hashlib
import itertools

import numpy as np
import pytest

from exeplan.collection.crowd import generate_crowd, simulate_crowd
from exeplan.collection.crowd import styles as S
from exeplan.collection.crowd.styles import STYLE_KINDS, Style, sample_style, styled_answer
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import CLEAN, DRILL, INSTALL, OTHER, SPOTS, TOOLS_FOR

PLANS = ((DRILL,), (CLEAN,), (INSTALL,), (CLEAN, DRILL), (DRILL, CLEAN), (DRILL, INSTALL),
         (CLEAN, DRILL, INSTALL), (DRILL, CLEAN, INSTALL), (CLEAN, DRILL, CLEAN))


def _answers(kind: str, n: int = 300, seed: int = 0, **rates: float):
    """``n`` answers of ``kind`` over every plan and spot, with their plan, spot and tools."""
    rng = np.random.default_rng(seed)
    style = Style(kind, use=1.0, **rates)
    out = []
    for i, (plan, spot) in enumerate(itertools.islice(itertools.cycle(itertools.product(PLANS, SPOTS)), n)):
        tools = {k: TOOLS_FOR[sg][i % len(TOOLS_FOR[sg])] for k, sg in enumerate(plan) if i % 2}
        out.append((plan, spot, tools, styled_answer(rng, style, plan, spot, tools)))
    return out


def _units(a):
    return [u for s in a.sentences for u in s.units]


@pytest.mark.parametrize("kind", STYLE_KINDS)
def test_every_style_labels_its_steps_in_execution_order(kind):
    for plan, _spot, tools, a in _answers(kind, repeat=0.3, waiver=0.3, correction=0.3, false_start=0.3):
        assert split_sentences(a.text) == [s.text for s in a.sentences]
        for s in a.sentences:
            assert s.template.startswith(f"style/{kind}")
            assert all(u.text in s.text for u in s.units)
        steps = [u for u in _units(a) if u.label != OTHER]
        # every step has a unit, labelled with its sub-goal; mentions follow execution order
        assert sorted({u.step for u in steps}) == list(range(len(plan)))
        assert all(u.label == plan[u.step] for u in steps)
        assert [u.step for u in steps] == sorted(u.step for u in steps)
        assert all(u.step == -1 for u in _units(a) if u.label == OTHER)
        # MES: canonical, at most one of a type per step, tools only those the world has
        for sg, typ, _value in a.mes:
            assert sg in plan and typ in ("loc", "tool", "req")
            assert sum(t[:2] == (sg, typ) for t in a.mes) <= plan.count(sg)
        assert set(a.tools.items()) <= set(tools.items())


@pytest.mark.parametrize("kind", STYLE_KINDS)
def test_a_repeat_has_the_step_of_its_step(kind):
    repeats = 0
    for plan, _spot, _tools, a in _answers(kind, repeat=1.0, correction=0.0, false_start=0.0, waiver=0.0):
        units = [u for u in _units(a) if u.label != OTHER]
        for step in range(len(plan)):
            mine = [u for u in units if u.step == step]
            assert len({u.label for u in mine}) == 1
            repeats += len(mine) > 1
        # the second mention is one of the repeat phrases (never a second step of the plan)
        assert len(units) >= len(plan)
    assert repeats > 100


@pytest.mark.parametrize("kind", STYLE_KINDS)
def test_a_false_start_is_other_and_the_step_follows(kind):
    seen = 0
    for _plan, _spot, _tools, a in _answers(kind, false_start=1.0, repeat=0.0, correction=0.0, waiver=0.0):
        units = _units(a)
        others = [k for k, u in enumerate(units) if u.label == OTHER]
        # (a terse list under one spot phrase, "UR: sweep, drill", has no false start)
        assert len(others) == 1 or (kind == "terse" and not others)
        if not others:
            continue
        k = others[0]
        fs, nxt = units[k], units[k + 1]
        assert nxt.label != OTHER
        # the false start is another sub-goal's verb (after a spoken opening: "uh so clean")
        assert any(fs.text.lower().endswith(v) for sg, vs in S._FALSE_START_VERBS.items() if sg != nxt.label
                   for v in vs), fs.text
        seen += 1
    assert seen > (150 if kind == "terse" else 299)


@pytest.mark.parametrize("kind", STYLE_KINDS)
def test_a_waiver_is_other_and_only_of_a_step_the_plan_lacks(kind):
    for plan, _spot, _tools, a in _answers(kind, waiver=1.0, repeat=0.0, correction=0.0, false_start=0.0):
        others = [u for u in _units(a) if u.label == OTHER]
        absent = {CLEAN, DRILL, INSTALL} - set(plan)
        if not absent:
            assert not others
            continue
        assert len(others) == 1
        bank = {"terse": S._TERSE_WAIVERS, "non-native": S._NN_WAIVERS}.get(kind, S._WAIVERS)
        said = others[0].text.lower()
        assert any(said == w.lower().replace(",", "").replace("'", "") or said == w.lower()
                   for sg in absent for w in bank[sg])


@pytest.mark.parametrize("kind", STYLE_KINDS)
def test_a_corrected_spot_is_the_one_said_last(kind):
    corrected = 0
    for plan, spot, _tools, a in _answers(kind, correction=1.0, repeat=0.0, false_start=0.0, waiver=0.0):
        for s in a.sentences:
            units = list(s.units)
            for k, u in enumerate(units[1:], 1):
                if u.label == OTHER:  # the correction: after the step's unit with the wrong spot
                    assert units[k - 1].label != OTHER
                    step = units[k - 1].step
                    assert (plan[step], "loc", spot) in a.mes
                    corrected += 1
        assert all(v == spot for _sg, t, v in a.mes if t == "loc")
    assert corrected > 100


def test_the_guide_s_examples_are_written():
    texts = [a.text.lower() for kind in STYLE_KINDS for *_, a in _answers(kind, 200, seed=5, repeat=0.3,
                                                                            waiver=0.3, correction=0.3)]
    joined = "\n".join(texts)
    for piece in ("ctr", "ur", "lwr rt", " -> ", "1) ", "whole", "write", "please to", "is wanted", "spotless",
                  "no cleanup", "the screw is for tomorrow", "sorry", "right-hand side at the top"):
        assert piece in joined, piece
    speech = [a.text for *_, a in _answers("speech", 100)]
    assert all(t == t.lower() and not any(c in t for c in ".!?") for t in speech)


def test_a_spot_is_stated_only_where_it_is_named():
    """Steps whose units name no spot (a later step, "there", "their") have no loc."""
    for plan, spot, _tools, a in _answers("speech", correction=0.0):
        named = {sg: 0 for sg in plan}
        for step in range(len(plan)):
            text = " ".join(u.text for u in _units(a) if u.step == step)
            named[plan[step]] += any(p in text for ps in S._SPEECH_SPOTS.values() for p in ps) or any(
                p in text for ps in S._DESCRIBED_SPOTS.values() for p in ps)
        for sg, n in named.items():
            assert sum(t == (sg, "loc", spot) for t in a.mes) == n, a.text


def test_style_is_validated_and_sampled():
    with pytest.raises(ValueError, match="use must be in"):
        Style("terse", use=1.5)
    rng = np.random.default_rng(2)
    kinds = {sample_style(rng).kind for _ in range(200)}
    assert kinds == set(STYLE_KINDS)


# --- the crowd around the styles ------------------------------------------------------------------------

def _seed_rng() -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([3, 0]))


def test_styles_replace_answers_and_change_nothing_else():
    plain = generate_crowd(_seed_rng(), workers=200, styles=0.0)
    styled = generate_crowd(_seed_rng(), workers=200, styles=0.5)
    assert all(s is None for s in plain.styles)
    assert not any(s.template.startswith("style/") for r in plain.instructions for s in r["sentences"])
    assert plain.workers == styled.workers and plain.mes_answers == styled.mes_answers
    changed = 0
    for a, b in zip(plain.instructions, styled.instructions, strict=True):
        # the same HIT, worker, plan and world: the crowd's own stream is consumed the same
        for key in ("assignment_id", "worker_id", "task", "spot", "subgoals", "world_json", "is_spam"):
            assert a[key] == b[key]
        if a["text"] != b["text"]:
            changed += 1
            assert all(s.template.startswith("style/") for s in b["sentences"])
            assert not b["is_spam"]
    n_styled = sum(s is not None for s in styled.styles)
    assert 0.3 * 190 < n_styled < 0.7 * 190 and changed > 0.25 * len(plain.instructions) * 0.5
    assert all(s is None for w, s in zip(styled.workers, styled.styles, strict=True) if w.is_spammer)


def _digests(directory) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((directory / "crowd").iterdir())}


def test_styles_zero_writes_the_crowd_of_a_run_without_styles_and_the_lab_never_changes(tmp_path):
    simulate_crowd(tmp_path / "none", workers=40, seed=4, volunteers=3, styles=0.0)
    simulate_crowd(tmp_path / "some", workers=40, seed=4, volunteers=3, styles=0.5)
    simulate_crowd(tmp_path / "again", workers=40, seed=4, volunteers=3, styles=0.0)
    none, some, again = (_digests(tmp_path / n) for n in ("none", "some", "again"))
    assert none == again
    for name in ("lab.jsonl", "mes_batch_01.csv", "mes_batch_02.csv", "gold_mes_answers.parquet"):
        assert none[name] == some[name], name
    assert none["gold_units.parquet"] != some["gold_units.parquet"]
