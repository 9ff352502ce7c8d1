"""Data shared by the benchmarks, built with the project's own stages and cached per process.

The runner imports every benchmark into one process, so the simulated crowd of a given size is
generated once, parsed once, and reused by ``parse``, ``selftrain``, ``ssvm`` and ``scale``.

- :func:`crowd` -- the simulated crowd in memory (:func:`exeplan.collection.crowd.generate_crowd`), spam
  instructions left out (as the store's quality control would), with its gold units.
- :func:`labelled` -- that crowd parsed into units (a fresh :class:`~exeplan.annotation.parsing.Parser`,
  no disk cache) with the gold labels matched by :func:`~exeplan.annotation.data.match_gold`.
- :func:`selftrain_inputs` -- the vectors of Algorithm 1, built as :func:`exeplan.annotation.stage.run_selftrain`
  builds them (stratified 50 seeds / 50 test units, a random pool).
- :func:`ssvm_examples` -- SSVM examples: the formula vector of each instruction's gold sub-goals and its task.
- :func:`trained_workspace` -- a workspace made by the real stages (simulated crowd, ingest, ``train``).

Sizes are given in workers: the default corpus is 800 workers (2400 instructions, ~4800 units).
"""

from __future__ import annotations

import sys
import tempfile
import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import scipy.sparse as sp

#: Workers of the default corpus (the paper's crowd: 800 workers, 2400 instructions).
DEFAULT_WORKERS = 800
#: Seed of every benchmark corpus (the ``exeplan reproduce`` default).
SEED = 7

_T0 = time.perf_counter()


def progress(message: str) -> None:
    """One progress line on stderr (stdout is the runner's table), with the time since import."""
    print(f"  [{time.perf_counter() - _T0:7.1f}s] {message}", file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Crowd:
    """The non-spam plan-level instructions of a simulated crowd, with their gold."""

    ids: list[str]
    texts: list[str]
    tasks: list[str]
    subgoals: list[tuple[str, ...]]
    worlds: list[str]  # world JSON text of each instruction
    gold_units: pd.DataFrame  # the gold_units.parquet columns the matcher reads


def crowd(workers: int = DEFAULT_WORKERS, seed: int = SEED) -> Crowd:
    """The simulated crowd of ``workers`` workers (3 instructions each), in memory (cached per size and seed)."""
    return _crowd(int(workers), int(seed))  # positional: ``cache`` keys crowd(800) and crowd(800, 7) apart


@cache
def _crowd(workers: int, seed: int) -> Crowd:
    from exeplan.collection.crowd import generate_crowd

    t0 = time.perf_counter()
    c = generate_crowd(np.random.default_rng(seed), workers=workers)
    keep = [i for i in c.instructions if not i["is_spam"]]
    ids = {str(i["assignment_id"]) for i in keep}
    units = pd.DataFrame([u for u in c.units if str(u["assignment_id"]) in ids],
                         columns=["assignment_id", "sentence_index", "unit_index", "text", "label"])
    progress(f"simulated crowd: {workers} workers, {len(keep)} instructions ({time.perf_counter() - t0:.1f} s)")
    return Crowd(ids=[str(i["assignment_id"]) for i in keep], texts=[str(i["text"]) for i in keep],
                 tasks=[str(i["task"]) for i in keep], subgoals=[tuple(i["subgoals"]) for i in keep],
                 worlds=[str(i["world_json"]) for i in keep], gold_units=units)


def labelled(workers: int = DEFAULT_WORKERS, seed: int = SEED) -> Any:
    """The crowd parsed into units with gold labels, as a :class:`~exeplan.annotation.stage.LabelledCorpus`."""
    return _labelled(int(workers), int(seed))


@cache
def _labelled(workers: int, seed: int) -> Any:
    from exeplan.annotation.data import match_gold
    from exeplan.annotation.parsing import Parser
    from exeplan.annotation.stage import LabelledCorpus

    c = crowd(workers, seed)
    t0 = time.perf_counter()
    instructions = Parser(progress=False).parse_instructions(c.texts, c.ids)
    units = [u for ins in instructions for u in ins.units]
    labels = match_gold(instructions, c.gold_units)
    progress(f"parsed {len(instructions)} instructions into {len(units)} units, {len(labels)} with gold "
             f"({time.perf_counter() - t0:.1f} s)")
    return LabelledCorpus(instructions, units, labels, "gold")


@dataclass(frozen=True)
class SelfTrainInputs:
    """Vectors for :func:`exeplan.annotation.selftrain.self_train` (TC features)."""

    X_seed: sp.csr_matrix
    y_seed: np.ndarray
    X_pool: sp.csr_matrix
    y_pool: np.ndarray  # gold of the pool ("" where no gold unit covers it); never shown to the learner
    X_test: sp.csr_matrix
    y_test: np.ndarray


def selftrain_inputs(corpus: Any, n_unlabelled: int, seed: int = 0) -> SelfTrainInputs:
    """Seeds, pool and test vectors exactly as :func:`~exeplan.annotation.stage.run_selftrain` makes them."""
    from exeplan.annotation.features import UnitVectorizer
    from exeplan.annotation.stage import split_for_selftrain

    split = split_for_selftrain(corpus, np.random.default_rng(seed), n_unlabelled=n_unlabelled)
    units = corpus.units
    vec = UnitVectorizer("tc").fit([units[i] for i in (*split.seed, *split.pool)])
    X = vec.transform(units)  # all at once: neighbours give preSubg/nextSubg
    y = np.array([corpus.labels.get(u.key, "") for u in units], dtype=object)
    return SelfTrainInputs(X[split.seed], y[split.seed], X[split.pool], y[split.pool], X[split.test], y[split.test])


def ssvm_examples(workers: int = DEFAULT_WORKERS, seed: int = SEED) -> tuple[list[np.ndarray], list[str]]:
    """``(X, Y)``: ``phi(formulas_of(gold sub-goals))`` and the HIT task of every instruction grounding a formula."""
    from exeplan.planning.mln import phi
    from exeplan.vocabulary import formulas_of

    c = crowd(workers, seed)
    X, Y = [], []
    for subgoals, task in zip(c.subgoals, c.tasks, strict=True):
        if subgoals:  # an instruction grounding no formula carries no information on W (as in train())
            X.append(phi(list(formulas_of(subgoals))))
            Y.append(task)
    return X, Y


def trained_workspace(workers: int = 60, seed: int = SEED, volunteers: int = 5) -> Path:
    """A temporary workspace made by the real stages: simulated crowd, ingest, ``train`` (no MLflow)."""
    return _trained_workspace(int(workers), int(seed), int(volunteers))


@cache
def _trained_workspace(workers: int, seed: int, volunteers: int) -> Path:
    from exeplan.collection.crowd import simulate_crowd
    from exeplan.collection.store import CorpusStore
    from exeplan.training.pipeline import TrainConfig, train
    from exeplan.workspace import Workspace

    t0 = time.perf_counter()
    root = Path(tempfile.mkdtemp(prefix="exeplan-bench-")) / "ws"
    ws = Workspace.resolve(root)
    simulate_crowd(ws, workers=workers, seed=seed, volunteers=volunteers)
    CorpusStore(ws).ingest(sorted((ws.root / "crowd").glob("*_batch_*.csv")))
    train(ws, TrainConfig(seed=seed), log=lambda _m: None, track=False)
    progress(f"trained workspace ({workers} workers) in {root} ({time.perf_counter() - t0:.1f} s)")
    return root


def fitted_exponent(sizes: list[float], costs: list[float]) -> float:
    """Slope of ``log(cost)`` on ``log(size)`` (least squares): 1.0 is linear growth."""
    if len(sizes) < 2:
        return float("nan")
    return float(np.polyfit(np.log(sizes), np.log(np.maximum(costs, 1e-9)), 1)[0])


def target(text: str, measured: float, met: bool) -> dict[str, Any]:
    """One entry of a result's ``targets``."""
    return {"target": text, "measured": float(measured), "met": bool(met)}
