"""Benchmark of parsing + TC feature extraction against spaCy's ``nlp.pipe`` alone.

Ours: a fresh :class:`~exeplan.annotation.parsing.Parser` (no disk cache, so every sentence is parsed)
turns the crowd's instructions into clause units, and :class:`~exeplan.annotation.features.UnitVectorizer`
(``"tc"``) vectorises them. Baseline: ``nlp.pipe`` with the same model object (same excluded
components) and the same batch size, on the corpus's *distinct* sentences. The Parser parses each
distinct sentence once too (it de-duplicates), so both sides do the same spaCy work and the ratio is
the cost of our clause cutting, token rows and features; both rates count distinct sentences.

Both run with one BLAS thread. Rounds alternate baseline and ours in one process; the best round of
each is kept (the machine is shared: the best round is the least disturbed one), and the ratio uses
those.
"""

from __future__ import annotations

import sys
import time
from typing import Any

from benchmarks._data import DEFAULT_WORKERS, crowd, progress, target


def run(quick: bool = False) -> dict[str, Any]:
    """Time ours and spaCy alone on the default corpus (quick: 60 workers), alternating rounds.

    Returns
    -------
    dict
        ``sentences`` (distinct), ``instructions``, ``units``, ``ours_sentences_per_second``,
        ``spacy_sentences_per_second`` (best rounds, wall clock), the CPU-time rates beside them,
        ``ratio`` (ours / spaCy, wall) and ``targets``.
    """
    from threadpoolctl import threadpool_limits

    from exeplan.annotation.features import UnitVectorizer
    from exeplan.annotation.parsing import Parser, load_model
    from exeplan.collection.sentences import split_sentences

    workers = 60 if quick else DEFAULT_WORKERS
    rounds = 2 if quick else 3
    c = crowd(workers)
    sentences = list(dict.fromkeys(s for t in c.texts for s in split_sentences(t)))
    nlp = load_model()
    batch = Parser().batch_size
    # Warm-up of both sides: model load, first-call allocations, our lexicon and feature tables.
    list(nlp.pipe(sentences[:50], batch_size=batch))
    UnitVectorizer("tc").fit_transform([u for p in Parser(progress=False).parse_instructions(c.texts[:20])
                                        for u in p.units])

    best_ours = best_spacy = (float("inf"), float("inf"))
    n_units = 0
    limit = threadpool_limits(1)  # one BLAS thread for both: the CPU rates then compare like with like
    for r in range(rounds):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in nlp.pipe(sentences, batch_size=batch):
            pass
        best_spacy = min(best_spacy, (time.perf_counter() - t0, time.process_time() - c0))

        t0, c0 = time.perf_counter(), time.process_time()
        parsed = Parser(progress=False, batch_size=batch).parse_instructions(c.texts, c.ids)
        units = [u for p in parsed for u in p.units]
        X = UnitVectorizer("tc").fit_transform(units)
        best_ours = min(best_ours, (time.perf_counter() - t0, time.process_time() - c0))
        n_units = X.shape[0]
        progress(f"parse round {r + 1}/{rounds}: spaCy {len(sentences) / best_spacy[0]:.0f} sent/s, "
                 f"ours {len(sentences) / best_ours[0]:.0f} sent/s (best so far)")

    limit.unregister()
    n = len(sentences)
    ours, spacy_rate = n / best_ours[0], n / best_spacy[0]
    ratio = ours / spacy_rate
    return {
        "benchmark": "parse",
        "quick": quick,
        "instructions": len(c.texts),
        "sentences": n,
        "units": n_units,
        "batch_size": batch,
        "ours_sentences_per_second": round(ours, 1),
        "spacy_sentences_per_second": round(spacy_rate, 1),
        "ratio": round(ratio, 3),
        "ours_cpu_sentences_per_second": round(n / best_ours[1], 1),
        "spacy_cpu_sentences_per_second": round(n / best_spacy[1], 1),
        "ratio_cpu": round(best_spacy[1] / best_ours[1], 3),
        "rounds": rounds,
        "targets": {
            "rate_vs_spacy": target(">= 0.9 x spaCy nlp.pipe rate (wall)", ratio, ratio >= 0.9),
            # CPU time is what a busy shared machine does not distort (both sides single-threaded).
            "rate_vs_spacy_cpu": target(">= 0.9 x spaCy nlp.pipe rate (CPU time)", best_spacy[1] / best_ours[1],
                                        best_spacy[1] / best_ours[1] >= 0.9),
        },
    }


if __name__ == "__main__":  # pragma: no cover
    import json

    print(json.dumps(run(quick="--quick" in sys.argv[1:]), indent=2))
