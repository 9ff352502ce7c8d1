"""Benchmark of the collection stage: ingest speed and spam detection on the simulated crowd.

Simulates a crowd (exeplan.collection.crowd) into a temporary workspace, ingests its batch-results
CSVs (validation, corpus tables, quality control), and scores the predicted spammers (workers whose
flag rate is at least 0.5) and the rejected instructions against the crowd's gold.

Run ``python benchmarks/bench_collection.py [--quick] [--seed N]``; or ``run(quick=True)``.

Examples
--------
>>> figures = run(quick=True)  # doctest: +SKIP
>>> figures["worker_precision"] >= 0.9  # doctest: +SKIP
True
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from typing import Any

import pandas as pd

from exeplan.collection.crowd import simulate_crowd
from exeplan.collection.quality import REJECT_FLAGS, spam_scores
from exeplan.collection.store import CorpusStore
from exeplan.workspace import Workspace


def run(quick: bool = False, seed: int = 0) -> dict[str, Any]:
    """Figures of one run: sizes, ingest time and rate, worker- and instruction-level spam scores."""
    workers = 200 if quick else 800
    with tempfile.TemporaryDirectory() as tmp:
        ws = Workspace.resolve(tmp)
        simulate_crowd(ws, workers=workers, seed=seed, volunteers=0)
        files = sorted(ws.crowd.glob("*_batch_*.csv"))
        store = CorpusStore(ws)
        start = time.perf_counter()
        report = store.ingest(files)
        ingest_s = time.perf_counter() - start
        start = time.perf_counter()
        again = store.ingest(files)
        reingest_s = time.perf_counter() - start
        gold = pd.read_parquet(ws.crowd / "gold_workers.parquet").set_index("worker_id")["is_spammer"]
        table = store.table("workers").set_index("worker_id")
        by_worker = spam_scores(table["flag_rate"] >= 0.5, gold)
        spam = pd.read_parquet(ws.crowd / "gold_instructions.parquet").set_index("assignment_id")["is_spam"]
        flags = store.table("qc_flags")
        rejected = spam.index.isin(flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"])
        by_instruction = spam_scores(pd.Series(rejected, index=spam.index), spam)
    return {
        "workers": workers, "seed": seed, "files": len(files), "assignments": report.n_assignments,
        "instructions": report.n_instructions, "sentences": report.n_sentences,
        "ingest_s": round(ingest_s, 2), "assignments_per_s": round(report.n_assignments / ingest_s, 1),
        "reingest_unchanged_s": round(reingest_s, 2), "reingest_written": again.written,
        "worker_precision": by_worker["precision"], "worker_recall": by_worker["recall"],
        "spammers": by_worker["n_spammers"],
        "instruction_precision": round(by_instruction["precision"], 4),
        "instruction_recall": round(by_instruction["recall"], 4),
    }


if __name__ == "__main__":
    seed = int(sys.argv[sys.argv.index("--seed") + 1]) if "--seed" in sys.argv else 0
    print(json.dumps(run(quick="--quick" in sys.argv, seed=seed), indent=2))
