"""The knowledge base from the MES-level crowd answers, checked against the crowd's gold values."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from exeplan.collection.crowd import simulate_crowd
from exeplan.planning.knowledge import KnowledgeBase, extract, read_mes_answers
from exeplan.vocabulary import ACTIONS_FOR, TOOLS_FOR
from exeplan.workspace import Workspace


@pytest.fixture(scope="module")
def crowd_ws(tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    ws = Workspace(tmp_path_factory.mktemp("kb"))
    simulate_crowd(ws, workers=48, seed=5, volunteers=0)
    return ws


def test_answers_map_onto_the_gold_values(crowd_ws: Workspace) -> None:
    gold = pd.read_parquet(crowd_ws.crowd / "gold_mes_answers.parquet")
    kb = KnowledgeBase.from_answers(read_mes_answers(crowd_ws))
    lex = kb.lexicon()
    tp = fp = fn = 0
    for row in gold.itertuples():
        if row.mes_type not in ("loc", "tool", "req"):
            continue
        got = {m.value for m in extract(row.subgoal, row.mes_type, row.text, lex)}
        want = set(row.values)
        tp += len(got & want)
        fp += len(got - want)
        fn += len(want - got)
    assert tp / (tp + fp) >= 0.95 and tp / (tp + fn) >= 0.9


def test_knowledge_base_counts_and_round_trip(crowd_ws: Workspace, tmp_path: Path) -> None:
    kb = KnowledgeBase.from_answers(read_mes_answers(crowd_ws))
    assert kb.most_frequent("DrillHole", "tool") == "driller"
    assert kb.most_frequent("CleanSpot", "tool", allowed=["rag"]) == "rag"
    assert kb.actions("InstallScrew")[-2:] == ACTIONS_FOR["InstallScrew"][-2:]
    assert set(kb.values["CleanSpot"]["tool"]) <= set(TOOLS_FOR["CleanSpot"])
    p = kb.save(tmp_path / "knowledge.json")
    assert KnowledgeBase.load(p) == kb
