"""The benchmark suite: ``python -m benchmarks [NAME ...] [--quick] --out results.json``.

Each benchmark is a module ``benchmarks/bench_<name>.py`` with ``run(quick: bool) -> dict``. The dict
holds the figures, and for every comparison the ratio measured in the same process (so that a slow or
busy machine moves both sides alike), and the target with whether it was met. Benchmarks are not tests:
they assert nothing about time; CI runs them once with ``--quick`` so that they cannot rot.
"""
