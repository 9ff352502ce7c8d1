"""Benchmark of ``Planner.plan``: latency per instruction (p50, p99) and throughput after warm-up.

The planner is loaded from a workspace trained by the real stages on the small simulated crowd
(:func:`benchmarks._data.trained_workspace`: 60 workers, ``exeplan train``), but with a parser
without the workspace's disk cache -- a served instruction is new text. The instructions planned are
unseen ones (a crowd of another seed), each with its own world, each planned once: the parser keeps an
in-memory memo of sentences, so planning a text twice would time a cache hit.

Each instruction is planned by the literal baseline (:class:`~exeplan.planning.literal.LiteralPlanner`)
and by exePlan one after the other, so both see the same machine load. BLAS/OpenMP pools are limited
to one thread: the target is per core.

The cost of the language path's components of 2026-12-17 (the normaliser's rewrite table, the step
patterns, the step resolver) is measured in the same loop: the same planner with them switched off (the
spelling corrector alone, no pattern steps, no resolution) plans each instruction too, and
``language_ratio_p50`` is exePlan's p50 over that one's (target: at most 1.2). The planner's spaCy pipeline
alone (``nlp.pipe`` on the sentences of the normalised text, what the planner hands spaCy) is timed in the
same loop too: ``spacy_ratio_p50`` is exePlan's p50 over its (issue 16: at most 1.15). So is the planner that
cuts a clause's parts out of the one parse instead of parsing them again (``one_parse_spacy_ratio_p50``; not the
default: see ``Planner.parts_parsed``).
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any

import numpy as np

from benchmarks._data import crowd, progress, target, trained_workspace


def run(quick: bool = False) -> dict[str, Any]:
    """Plan ``n`` unseen instructions (quick: 30, else 400) with both planners and time each call.

    Returns
    -------
    dict
        ``instructions``, ``p50_ms``, ``p90_ms``, ``p99_ms``, ``max_ms``, ``mean_ms``,
        ``plans_per_second`` (exePlan, sequential), the same for the literal baseline
        (``literal_*``), ``ratio_p50`` (exePlan p50 / literal p50), ``cpu_p50_ms`` / ``cpu_p99_ms`` (CPU
        time per call), ``cpu_share`` (CPU over wall time of the timed loop) and ``targets``.
    """
    from threadpoolctl import threadpool_limits

    from exeplan.annotation.parsing import Parser
    from exeplan.collection.sentences import split_sentences
    from exeplan.planning.literal import LiteralPlanner
    from exeplan.planning.planner import Planner

    n = 30 if quick else 400
    ws = trained_workspace(60)
    loaded = Planner.load(ws)
    planner = Planner(detector=loaded.detector, weights=loaded.weights, knowledge=loaded.knowledge,
                      parser=Parser(progress=False))
    literal = LiteralPlanner()
    without = _without_new_components(loaded)
    # The same planner with the cut parts of a clause cut out of the one parse instead of parsed again
    # (``parts_parsed="span"``): the cost of the second parse, reported beside the default.
    one_parse = Planner(detector=loaded.detector, weights=loaded.weights, knowledge=loaded.knowledge,
                        parser=Parser(progress=False), parts_parsed="span")
    unseen = crowd(max(20, (n + 40) // 3 + 10), seed=1234)  # not the training crowd's seed
    items = [(i, t, json.loads(w)) for i, t, w in zip(unseen.ids, unseen.texts, unseen.worlds, strict=True)]
    warm, timed = items[:20], items[20:20 + n]

    ours, base, ours_cpu, lean, once = [], [], [], [], []  # ours_cpu: this process's CPU time per call (one core)
    spacy, spacy_cpu = [], []  # the planner's spaCy pipeline alone on the sentences it parses for that text
    nlp = planner.parser.nlp
    with threadpool_limits(1):
        for iid, text, world in warm:  # warm-up: spaCy, the spelling normaliser, first-call allocations
            planner.plan(text, world, id=iid)
            literal.plan(text, world, id=iid)
            one_parse.plan(text, world, id=iid)
        progress(f"plan: warmed up; timing {len(timed)} instructions")
        c0, t_all = time.process_time(), time.perf_counter()
        for iid, text, world in timed:
            t0 = time.perf_counter()
            literal.plan(text, world, id=iid)
            t1, c1 = time.perf_counter(), time.process_time()
            planner.plan(text, world, id=iid)
            t2, c2 = time.perf_counter(), time.process_time()
            with _no_pattern_steps():
                without.plan(text + " ", world, id=iid)  # another text: no memo hit from the call before
            t3 = time.perf_counter()
            one_parse.plan(text, world, id=iid)
            once.append(time.perf_counter() - t3)
            sentences = split_sentences(planner.normalise(text))  # what the planner hands spaCy (not timed)
            t4, c4 = time.perf_counter(), time.process_time()
            for _ in nlp.pipe(sentences, batch_size=planner.parser.batch_size):
                pass
            spacy.append(time.perf_counter() - t4)
            spacy_cpu.append(time.process_time() - c4)
            base.append(t1 - t0)
            ours.append(t2 - t1)
            ours_cpu.append(c2 - c1)
            lean.append(t3 - t2)
        wall_all, cpu_all = time.perf_counter() - t_all, time.process_time() - c0
    o, b = np.array(ours) * 1000, np.array(base) * 1000
    p50, p99 = float(np.percentile(o, 50)), float(np.percentile(o, 99))
    oc = np.array(ours_cpu) * 1000
    cpu50, cpu99 = float(np.percentile(oc, 50)), float(np.percentile(oc, 99))
    spacy50 = float(np.percentile(np.array(spacy) * 1000, 50))
    spacy_cpu50 = float(np.percentile(np.array(spacy_cpu) * 1000, 50))
    return {
        "benchmark": "plan",
        "quick": quick,
        "instructions": len(timed),
        "p50_ms": round(p50, 3),
        "p90_ms": round(float(np.percentile(o, 90)), 3),
        "p99_ms": round(p99, 3),
        "max_ms": round(float(o.max()), 3),
        "mean_ms": round(float(o.mean()), 3),
        "plans_per_second": round(len(o) / (o.sum() / 1000), 2),
        "cpu_p50_ms": round(cpu50, 3),
        "cpu_p99_ms": round(cpu99, 3),
        "literal_p50_ms": round(float(np.percentile(b, 50)), 3),
        "literal_p99_ms": round(float(np.percentile(b, 99)), 3),
        "literal_plans_per_second": round(len(b) / (b.sum() / 1000), 2),
        "ratio_p50": round(p50 / float(np.percentile(b, 50)), 2),
        "without_new_components_p50_ms": round(float(np.percentile(np.array(lean) * 1000, 50)), 3),
        "language_ratio_p50": round(p50 / float(np.percentile(np.array(lean) * 1000, 50)), 3),
        "spacy_p50_ms": round(spacy50, 3),
        "spacy_cpu_p50_ms": round(spacy_cpu50, 3),
        "spacy_ratio_p50": round(p50 / spacy50, 3),
        "spacy_ratio_cpu_p50": round(cpu50 / spacy_cpu50, 3),
        "one_parse_p50_ms": round(float(np.percentile(np.array(once) * 1000, 50)), 3),
        "one_parse_spacy_ratio_p50": round(float(np.percentile(np.array(once) * 1000, 50)) / spacy50, 3),
        # Both planners' CPU time over their wall time: below 1 means the machine was busy.
        "cpu_share": round(cpu_all / wall_all, 3),
        "training_workspace": str(ws),
        "targets": {
            "p50_latency": target("p50 <= 15 ms per instruction, one core", p50, p50 <= 15),
            "p99_latency": target("p99 <= 50 ms per instruction, one core", p99, p99 <= 50),
            # On a shared machine the wall clock includes waiting for a core; CPU time is one core's work.
            "p50_latency_cpu": target("p50 <= 15 ms CPU per instruction", cpu50, cpu50 <= 15),
            "p99_latency_cpu": target("p99 <= 50 ms CPU per instruction", cpu99, cpu99 <= 50),
            # Issue 16 item 4: the planner costs little beyond the spaCy pipeline it runs on the same text.
            "vs_spacy_pipeline": target("p50 <= 1.15x the p50 of its spaCy pipeline on the same instructions",
                                        p50 / spacy50, p50 <= 1.15 * spacy50),
            "vs_spacy_pipeline_cpu": target("CPU p50 <= 1.15x its spaCy pipeline's CPU p50", cpu50 / spacy_cpu50,
                                            cpu50 <= 1.15 * spacy_cpu50),
            "language_components": target("p50 <= 1.2x the planner without the 2026-12-17 language components",
                                          p50 / float(np.percentile(np.array(lean) * 1000, 50)),
                                          p50 <= 1.2 * float(np.percentile(np.array(lean) * 1000, 50))),
        },
    }


def _without_new_components(loaded: Any) -> Any:
    """The same planner with the spelling corrector as its only normaliser and no step resolution."""
    from exeplan.annotation.parsing import Parser
    from exeplan.planning.planner import Planner
    from exeplan.planning.spelling import SpellingNormaliser, english_words

    lean = Planner(detector=loaded.detector, weights=loaded.weights, knowledge=loaded.knowledge,
                   parser=Parser(progress=False))
    lean.__dict__["normalise"] = SpellingNormaliser(english_words())  # the cached property, set
    lean.resolve = lambda sk, text, world: (sk, lean.interpreter.extract(sk, text))  # type: ignore[method-assign]
    return lean


class _no_pattern_steps:
    """While active, the planner's checks find no pattern step (``patterns/steps.json`` switched off)."""

    def __enter__(self) -> None:
        from exeplan.planning import planner

        self._saved = planner.pattern_step
        planner.pattern_step = lambda *a, **k: None

    def __exit__(self, *exc: object) -> None:
        from exeplan.planning import planner

        planner.pattern_step = self._saved


if __name__ == "__main__":  # pragma: no cover
    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
