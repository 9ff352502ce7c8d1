"""The volunteers' corpus: sizes, the split by writer, the gold's consistency, the agreement figures, the card."""

from __future__ import annotations

import json
from collections import Counter

import pytest

from exeplan.collection.volunteers import (
    HERE,
    SPLITS,
    gold_problems,
    read_annotations,
    read_split,
    step_spots,
    writers,
)
from exeplan.collection.volunteers.agreement import agreement, canonical, differences
from exeplan.evaluation.evaluate import parse_gold
from exeplan.vocabulary import SPOTS, TASKS

SPLIT = {s: read_split(s) for s in SPLITS}


def test_sizes_and_writers() -> None:
    assert len(SPLIT["lab"]) >= 300 and len(SPLIT["dev"]) >= 300
    ws = writers()
    assert len(ws) >= 12 and len({w.kind for w in ws}) >= 10
    for split, rows in SPLIT.items():
        counts = Counter(r["writer"] for r in rows)
        assert counts == {w.writer: w.n for w in ws if w.split == split}


def test_split_by_writer_every_kind_in_both_and_none_dominates_the_lab() -> None:
    ws = writers()
    by_split = {s: {r["writer"] for r in rows} for s, rows in SPLIT.items()}
    assert not by_split["lab"] & by_split["dev"]
    kind = {w.writer: w.kind for w in ws}
    assert {kind[w] for w in by_split["lab"]} == {kind[w] for w in by_split["dev"]} == {w.kind for w in ws}
    lab_kinds = Counter(kind[r["writer"]] for r in SPLIT["lab"])
    assert max(lab_kinds.values()) <= len(SPLIT["lab"]) / 8


def test_every_line_is_valid_gold_consistent_with_the_world_rules() -> None:
    ids = [r["id"] for rows in SPLIT.values() for r in rows]
    assert len(ids) == len(set(ids))
    for split, rows in SPLIT.items():
        for r in rows:
            parse_gold(r, f"{split}:{r['id']}")
            assert r["prompt"]["task"] in TASKS and r["prompt"]["location"] in SPOTS
            assert 2 <= len(r["text"].split()) <= 80, r["id"]
            assert gold_problems(r) == [], r["id"]


def test_prompts_cover_every_task_and_spot_in_both_splits() -> None:
    for rows in SPLIT.values():
        combos = Counter((r["prompt"]["task"], r["prompt"]["location"]) for r in rows)
        assert len(combos) == 9 and min(combos.values()) >= 10


@pytest.mark.parametrize(("gold", "world", "problem"), [
    ({"task": "drill", "subgoals": ["DrillHole"], "mes": [],
      "goal": {"spots": {"center": {"hole": True}}}}, {"spots": {"center": {"hole": True}}}, "already has a hole"),
    ({"task": "install", "subgoals": ["InstallScrew"], "mes": [],
      "goal": {"spots": {"center": {"screw": True, "dirty": False}}}}, {}, "center dirty should be False"),
    ({"task": "install", "subgoals": ["DrillHole"], "mes": [],
      "goal": {"spots": {"center": {"hole": True}}}}, {}, "lacks the install task's own goal"),
    ({"task": "clean", "subgoals": ["CleanSpot"], "mes": [], "goal": {"spots": {"center": {"dirty": False}}}},
     {"spots": {"center": {"dirty": True}}, "tools": ["driller", "screwdriver"]}, "no tool for it"),
])
def test_gold_problems_finds_inconsistent_golds(gold: dict, world: dict, problem: str) -> None:
    found = gold_problems({"world": world, "prompt": {"task": gold["task"], "location": "center"}, "gold": gold})
    assert any(problem in p for p in found), found


def test_gold_problems_infers_the_steps_a_planner_adds() -> None:
    # An install where there is no hole reaches its goal through the inferred drill (and the clean before it).
    record = {"world": {"spots": {"bottom-right": {"dirty": True}}},
              "prompt": {"task": "install", "location": "bottom-right"},
              "gold": {"task": "install", "subgoals": ["InstallScrew"], "mes": [],
                       "goal": {"spots": {"bottom-right": {"screw": True}}}}}
    assert gold_problems(record) == []


def test_step_spots_per_occurrence() -> None:
    gold = {"subgoals": ["CleanSpot", "DrillHole", "CleanSpot"],
            "mes": [["CleanSpot", "loc", "center"], ["DrillHole", "loc", "upper-right"],
                    ["CleanSpot", "loc", "bottom-right"]]}
    assert step_spots(gold, None) == ["center", "upper-right", "bottom-right"]


def test_annotations_hold_both_readings_and_the_settled_gold() -> None:
    settled = {r["id"]: r["gold"] for rows in SPLIT.values() for r in rows}
    notes = read_annotations()
    assert {a["id"] for a in notes} == set(settled)
    for a in notes:
        assert a["differ_in"] == differences(a["first"], a["second"])
        if not a["differ_in"]:
            assert a["settled"] == "agreed" and canonical(settled[a["id"]]) == canonical(a["first"])
        else:
            assert a["settled"].startswith("third reader")
            if a["settled"].endswith(": A"):
                assert canonical(settled[a["id"]]) == canonical(a["first"])
            elif a["settled"].endswith(": B"):
                assert canonical(settled[a["id"]]) == canonical(a["second"])


def test_agreement_figures_are_recomputed_from_the_annotations() -> None:
    shipped = json.loads((HERE / "agreement.json").read_text(encoding="utf-8"))
    notes = read_annotations()
    pairs = [(a["id"], a["first"], a["second"]) for a in notes]
    assert agreement(pairs) == pytest.approx(shipped["all"])
    lab = [(a["id"], a["first"], a["second"]) for a in notes if a["split"] == "lab"]
    assert agreement(lab) == pytest.approx(shipped["lab"])
    card = (HERE / "DATA_CARD.md").read_text(encoding="utf-8")
    assert f"{shipped['all']['subgoal_sequence_exact']:.3f}" in card
    assert f"{shipped['all']['alpha_mes']:.3f}" in card


def test_agreement_counts_disagreements() -> None:
    a = {"task": "install", "subgoals": ["DrillHole", "InstallScrew"], "mes": [["InstallScrew", "loc", "center"]],
         "goal": {"spots": {"center": {"screw": True}}}}
    b = {**a, "subgoals": ["InstallScrew"]}
    r = agreement([("x", a, a), ("y", a, b), ("z", b, b)])
    assert r["subgoal_sequence_exact"] == pytest.approx(2 / 3)
    assert r["mes_exact"] == 1.0 and r["alpha_formulas"] < 1.0


def test_data_card_is_honest_about_who_wrote_the_texts() -> None:
    card = (HERE / "DATA_CARD.md").read_text(encoding="utf-8")
    assert "not people and not AMT workers" in card
    assert "AI language-model agent" in card
    assert "only through aggregate numbers" in card
    for name in ("BRIEF.md", "READER_BRIEF.md", "GUIDE.md", "DOMAIN.md"):
        assert (HERE / name).exists() and name in card
