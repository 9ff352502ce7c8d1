"""Quality control: each check on its own, and spam detection on crowds with known spammers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from amt_batches import synthetic_crowd, write_batch

from exeplan.collection.quality import (
    CopiedPrompt,
    Gibberish,
    LowApproval,
    NearDuplicate,
    OffTopic,
    QualityControl,
    Rushed,
    TooFast,
    WorkerSummary,
    english_like,
    spam_scores,
)
from exeplan.collection.store import CorpusStore

PROMPT = ("Give a robot step-by-step instructions for a simple task For instructing a robot to perform the "
          "task 'drill a hole at the center spot', please give your step-by-step instructions.")


def frame(texts: list[str], **cols: object) -> pd.DataFrame:
    n = len(texts)
    base = {"assignment_id": [f"A{i}" for i in range(n)], "worker_id": [f"W{i}" for i in range(n)],
            "batch_file": "b.csv", "work_time_s": 120, "lifetime_approval_rate": 0.99,
            "reward_usd": 0.1, "question_type": "plan", "prompt": PROMPT, "text": texts, "has_markup": False}
    base.update(cols)
    return pd.DataFrame(base)


def flagged(check: object, data: pd.DataFrame) -> list[str]:
    return sorted(check.fit_predict(data)["assignment_id"])  # type: ignore[attr-defined]


def test_too_fast_is_relative_to_the_batch_median() -> None:
    data = frame(["x"] * 7, work_time_s=[100, 110, 120, 130, 140, 27, 28], batch_file=["a"] * 7)
    check = TooFast(ratio=0.25)
    assert flagged(check, data) == ["A5"]  # 27 < 0.25 x 110 = 27.5; 28 is not
    assert check.medians_["a"] == 110
    # The same times in a batch whose median is low are not too fast.
    slow = frame(["x"] * 3, work_time_s=[30, 31, 29])
    assert flagged(TooFast(), slow) == []


def test_rushed_needs_both_signals() -> None:
    data = frame(["x"] * 6, work_time_s=[120, 130, 140, 10, 10, 150], lifetime_approval_rate=[0.99, 0.5, 0.99,
                                                                                            0.99, 0.5, None])
    flags = Rushed().fit_predict(data)
    assert list(flags["assignment_id"]) == ["A4"]
    assert "worked 10 s" in flags["reason"][0] and "approval rate 50%" in flags["reason"][0]


def test_low_approval_ignores_workers_without_history() -> None:
    data = frame(["x"] * 3, lifetime_approval_rate=[0.85, None, 0.95])
    assert flagged(LowApproval(0.9), data) == ["A0"]
    assert flagged(LowApproval(0.8), data) == []


def test_copied_prompt_but_not_an_instruction_using_the_task_words() -> None:
    data = frame(["For instructing a robot to perform the task 'drill a hole at the center spot', please give "
                  "your step-by-step instructions",
                  "please give your step-by-step instructions",
                  "drill a hole at the center spot",  # the task phrase, word for word
                  "Drill a hole at the center.",
                  "Go to the center spot, then drill a hole there with the driller, slowly."])
    flags = CopiedPrompt().fit_predict(data).set_index("assignment_id")
    assert sorted(flags.index) == ["A0", "A1", "A2"]
    assert flags.loc["A2", "reason"] == "the answer is 7 words of the question, word for word"


def test_gibberish_and_empty() -> None:
    data = frame(["asdf qwer zxcv hjkl", "", "ok", "lorem ipsum dolor sdfg xyz",
                  "Frist drll a hoel at the centre, then wipe it with a rag.",  # typos are not gibberish
                  "Bring the screwdriver and tighten the screw firmly."])
    flags = Gibberish(min_workers=2).fit_predict(data)
    got = dict(zip(flags["assignment_id"], flags["flag"], strict=True))
    assert got == {"A0": "gibberish", "A1": "empty", "A2": "empty", "A3": "gibberish"}
    assert english_like("centre") and not english_like("zxcv")


def test_off_topic() -> None:
    data = frame(["do the task", "very good hit", "", "Install the screw.", "Use the brush.",
                  "Please do the task carefully.",  # a requirement alone says nothing of the task
                  "Pleese cean off the surfase.", "Kindly sweeep the area.", "Make one hloe",  # typos
                  "good test fine"])
    assert flagged(OffTopic(), data) == ["A0", "A1", "A5", "A9"]


def test_near_duplicates_of_other_workers_only() -> None:
    long = ("First move to the upper right corner of the board, then drill a hole there and afterwards clean "
            "the chips away with a brush.")
    mid = "Make a hole in the middle with the driller. That is all."
    data = frame([long, long + " Thanks.", long, "Drill a hole.", "Drill a hole.",
                  mid, mid.replace("Make", "Drill"), mid.upper(),
                  "Clean the center with the cloth, then drill a hole in the middle slowly and carefully."],
                 worker_id=["W0", "W1", "W0", "W3", "W4", "W5", "W6", "W7", "W8"])
    flags = NearDuplicate(threshold=0.9).fit_predict(data).set_index("assignment_id")
    # A0/A1 near copies (long); A5/A7 exact copies; A6 is only near A5, and too short for that.
    assert sorted(flags.index) == ["A0", "A1", "A2", "A5", "A7"]
    assert "of worker W1" in flags.loc["A0", "reason"]
    assert flags.loc["A5", "reason"].startswith("the same text as assignment A7")


def test_worker_summary_and_pay() -> None:
    data = frame(["a", "b", "c"], worker_id=["W1", "W1", "W2"], work_time_s=[100, 200, 60],
                 reward_usd=[0.1, 0.2, 0.05])
    flags = pd.DataFrame({"assignment_id": ["A0", "A2"], "worker_id": ["W1", "W2"],
                          "flag": ["rushed", "low_approval"], "reason": ["", ""]})
    s = WorkerSummary(spam_rate=0.5).fit(data, flags).summary_
    assert s.loc["W1", "n_flagged"] == 1 and s.loc["W1", "flag_rate"] == 0.5
    assert s.loc["W2", "n_flagged"] == 0  # a warning is not flagged work
    assert s.loc["W1", "hourly_pay_usd"] == pytest.approx(0.3 / 300 * 3600)
    assert s.loc["W1", "median_work_time_s"] == 150
    assert list(s["is_spammer"]) == [True, False]


def _spam_quality(store: CorpusStore, gold: pd.Series) -> dict[str, float]:
    workers = store.table("workers").set_index("worker_id")
    return spam_scores(workers["flag_rate"] >= 0.5, gold)


@pytest.mark.parametrize("seed", [0, 1])
def test_spam_detection_on_the_synthetic_crowd(tmp_path: Path, seed: int) -> None:
    rows, gold = synthetic_crowd(np.random.default_rng(seed), n_workers=150)
    path = write_batch(tmp_path / "batch.csv", rows)
    store = CorpusStore(tmp_path / "ws")
    store.ingest([path])
    scores = _spam_quality(store, pd.Series(gold))
    assert scores["n_spammers"] == 15
    assert scores["precision"] >= 0.9 and scores["recall"] >= 0.9, scores


@pytest.mark.parametrize("seed", [3, 11])
def test_spam_detection_on_the_simulated_crowd(tmp_path: Path, seed: int) -> None:
    from exeplan.collection.crowd import simulate_crowd
    from exeplan.workspace import Workspace

    ws = Workspace(tmp_path / "ws")
    simulate_crowd(ws, workers=200, seed=seed, volunteers=0)
    store = CorpusStore(ws)
    report = store.ingest(sorted(ws.crowd.glob("*_batch_*.csv")))
    assert report.n_instructions == 600 and not report.errors
    gold = pd.read_parquet(ws.crowd / "gold_workers.parquet").set_index("worker_id")["is_spammer"]
    scores = _spam_quality(store, gold)
    assert scores["n_spammers"] == 10 and scores["n_workers"] == 200
    assert scores["precision"] >= 0.9 and scores["recall"] >= 0.9, scores


def test_quality_control_orders_flags_by_assignment() -> None:
    data = frame(["asdf qwer zxcv", "Drill a hole at the center.", "do the task"], work_time_s=[5, 120, 130],
                 lifetime_approval_rate=[0.5, 0.99, 0.99])
    flags = QualityControl().fit_predict(data)
    assert list(flags.columns) == ["assignment_id", "worker_id", "flag", "reason"]
    assert list(flags["assignment_id"]) == sorted(flags["assignment_id"])
    assert set(flags.loc[flags["assignment_id"] == "A0", "flag"]) == {"too_fast", "low_approval", "rushed",
                                                                     "gibberish", "off_topic"}
    assert "A1" not in set(flags["assignment_id"])
