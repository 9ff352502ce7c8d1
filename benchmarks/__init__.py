"""The benchmark suite: ``python -m benchmarks [NAME ...] [--quick] --out results.json``.

Each benchmark is a module ``benchmarks/bench_<name>.py`` (``-`` in a name is ``_`` there) with
``run(quick: bool) -> dict``. The dict holds the figures, and for every comparison the ratio measured in
the same process (the baseline and ours run alternately, so that a slow or busy machine moves both sides
alike), and
``"targets": {name: {"target": "<text>", "measured": <number>, "met": <bool>}}``. Benchmarks are not
tests: they assert nothing about time; CI runs them once with ``--quick`` so that they cannot rot.
Progress lines go to stderr, the table to stdout (with ``--out -`` stdout holds the JSON results only and
the table goes to stderr too).

The data (the simulated crowd at any size, parsed and gold-labelled corpora, self-training vectors,
SSVM examples, a trained workspace) is built by :mod:`benchmarks._data` with the project's own stages
and cached per process, so the benchmarks of one run share it.
"""
