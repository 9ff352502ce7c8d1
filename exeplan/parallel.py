"""Independent work on several cores, results in input order (issue 16, item 2), and a progress bar.

:func:`ordered_map` applies a picklable function to each item in worker processes (spawned, so that
MuJoCo, BLAS and spaCy threads of the parent are never forked) and yields the results in input order,
each as soon as it and every result before it are done: a caller writing line by line stays
incremental. Only a bounded window of items is in flight, so a long input is never read whole. With
one job the function runs in this process, with no pool at all; the results are the same either way,
because each item's work depends on the item alone (the tests compare the bytes for 1 and 2 jobs).

:func:`progress` is the bar (counts, rate and ETA, on stderr) of a long stage: shown only on a
terminal and when not asked to be quiet, so logs and pipes keep the one line per stage they had.

Examples
--------
>>> list(ordered_map(abs, [-3, 1, -2], jobs=1))
[3, 1, 2]
>>> with progress(3, "demo", enabled=False) as bar:
...     bar.update(1)
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import AbstractContextManager
from typing import IO, Any, TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: Items in flight per worker: enough to keep every worker busy while the head of the queue finishes.
WINDOW_PER_JOB: int = 2


def default_jobs() -> int:
    """All the cores this machine reports (``os.cpu_count()``; 1 when it cannot tell)."""
    return os.cpu_count() or 1


def resolve_jobs(jobs: int | None) -> int:
    """``jobs``, or :func:`default_jobs` when it is ``None``.

    >>> resolve_jobs(3)
    3
    """
    if jobs is None:
        return default_jobs()
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")
    return jobs


def ordered_map(func: Callable[[T], R], items: Iterable[T], jobs: int | None = None,
                initializer: Callable[[], None] | None = None) -> Iterator[R]:
    """``func(item)`` for each item, in input order, computed by ``jobs`` worker processes.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled to the workers), whose result depends on its item only.
    items : iterable
        Consumed lazily: at most ``WINDOW_PER_JOB * jobs`` items are submitted and not yet yielded.
    jobs : int, optional
        Worker processes (default: all cores). One runs everything in this process.
    initializer : callable, optional
        Run once in each worker before its first item (the per-process setup: imports, compiled models);
        in this process too when ``jobs`` is 1.

    Yields
    ------
    The results, in the order of ``items``.
    """
    n = resolve_jobs(jobs)
    if n == 1:
        if initializer is not None:
            initializer()
        yield from map(func, items)
        return
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=context, initializer=initializer) as pool:
        pending: deque[Future[R]] = deque()
        source = iter(items)
        try:
            for item in source:
                pending.append(pool.submit(func, item))
                if len(pending) >= WINDOW_PER_JOB * n:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:  # an error (or a caller that stops early) must not leave queued work running
            for f in pending:
                f.cancel()


class _NoBar:
    """What :func:`progress` gives when no bar is shown: the same calls, doing nothing."""

    def update(self, n: int = 1) -> None:
        """Count ``n`` more items done (ignored)."""

    def __enter__(self) -> _NoBar:
        return self

    def __exit__(self, *exc: object) -> None:
        return None


def bar_enabled(quiet: bool = False, stream: IO[str] | None = None) -> bool:
    """Whether a progress bar belongs on ``stream`` (stderr): not quiet, and a terminal."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return not quiet and callable(isatty) and bool(isatty())


def progress(total: int | None, desc: str, *, enabled: bool, unit: str = "plan") -> AbstractContextManager[Any]:
    """A tqdm bar on stderr with counts, rate and ETA when ``enabled``, else a do-nothing stand-in."""
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, leave=False)


def write_above(bar: Any, line: str) -> None:
    """Print ``line`` on stderr above the bar (or plainly when there is none)."""
    if isinstance(bar, _NoBar):
        print(line, file=sys.stderr)
    else:
        bar.write(line, file=sys.stderr)
