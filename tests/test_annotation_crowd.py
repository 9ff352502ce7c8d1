"""Crowd labelling: the HIT design, simulated labellers, aggregation and agreement."""

from __future__ import annotations

import numpy as np
import pandas as pd

from exeplan.annotation.crowd_labels import (
    aggregate,
    agreement,
    crowd_label_report,
    label_design,
    sample_labellers,
    simulate_answers,
    write_label_hit,
)
from exeplan.annotation.parsing import Parser
from exeplan.vocabulary import LABELS


def small_table() -> pd.DataFrame:
    # Three reliable workers (a, b, c) and one who always says Other (z). Known answers:
    # u1 DrillHole (a, b; c and z dissent), u2 CleanSpot (a, b, c), u3 Other (all).
    rows = [("u1", "a", "DrillHole"), ("u1", "b", "DrillHole"), ("u1", "c", "CleanSpot"), ("u1", "z", "Other"),
            ("u2", "a", "CleanSpot"), ("u2", "b", "CleanSpot"), ("u2", "c", "CleanSpot"), ("u2", "z", "Other"),
            ("u3", "a", "Other"), ("u3", "b", "Other"), ("u3", "c", "Other"), ("u3", "z", "Other")]
    return pd.DataFrame(rows, columns=["task", "worker", "label"])


def test_aggregation_on_a_known_table() -> None:
    df = small_table()
    for method in ("mv", "ds"):
        assert aggregate(df, method).to_dict() == {"u1": "DrillHole", "u2": "CleanSpot", "u3": "Other"}


def test_agreement_known_values() -> None:
    # Nominal Krippendorff's alpha of a two-unit table, by hand: D_o = 2/6, D_e = 16/30, alpha = 0.375.
    df = pd.DataFrame({"task": ["t1"] * 3 + ["t2"] * 3, "worker": list("abcabc"),
                       "label": ["X", "X", "Y", "Y", "Y", "Y"]})
    assert abs(agreement(df)["alpha"] - 0.375) < 1e-9
    acc = agreement(small_table())["worker_accuracy"]
    assert acc == {"a": 1.0, "b": 1.0, "c": 2 / 3, "z": 1 / 3}


def test_simulated_crowd_is_seeded_and_aggregation_beats_workers() -> None:
    rng = np.random.default_rng(5)
    truth = list(rng.choice(LABELS, 200))
    keys = [f"u{i}" for i in range(200)]
    a1 = simulate_answers(keys, truth, np.random.default_rng(9), sample_labellers(np.random.default_rng(2), 30))
    a2 = simulate_answers(keys, truth, np.random.default_rng(9), sample_labellers(np.random.default_rng(2), 30))
    pd.testing.assert_frame_equal(a1, a2)
    assert a1.groupby("task").size().between(3, 5).all()
    rep = crowd_label_report(a1, dict(zip(keys, truth, strict=True)))
    worker_acc = (a1["label"] == a1["task"].map(dict(zip(keys, truth, strict=True)))).mean()
    assert rep["ds"]["accuracy"] > worker_acc and rep["mv"]["accuracy"] > worker_acc
    assert 0.3 < rep["agreement"]["alpha"] < 0.95


def test_hit_design_files(tmp_path) -> None:
    units = list(Parser(progress=False).parse_instructions(["Before you drill, wipe the spot."], ids=["a1"])[0].units)
    d = label_design(units, sentences={("a1", 0): "Before you drill, wipe the spot."})
    assert [r["unit"] for r in d.rows] == ["Before you drill", "wipe the spot."]
    assert d.rows[1]["before"] == "Before you drill, " and d.rows[1]["after"] == ""
    assert "crowd-classifier" in d.template and "${unit}" in d.template
    paths = write_label_hit(units, tmp_path)
    names = {p.name for p in paths}
    assert {"template.html", "batch_input.csv", "hit.json"} <= names
    assert sum(p.suffix == ".xml" for p in paths) == 2
