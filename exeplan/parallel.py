"""Independent work on several cores, results in input order (issue 16, item 2), and a progress bar.

:func:`ordered_map` applies a picklable function to each item on N processes - this one and N - 1
workers (spawned, so that MuJoCo, BLAS and spaCy threads of this process are never forked) - and
yields the results in input order, each as soon as it and every result before it are done: a caller
writing line by line stays incremental. Only a bounded number of items is taken ahead, so a long
input is never read whole. With one job there is no pool at all; the results are the same either
way, because each item's work depends on the item alone (the tests compare the bytes for 1 and 2 jobs).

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

import itertools
import multiprocessing
import multiprocessing.connection
import os
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextlib import AbstractContextManager
from dataclasses import dataclass
from functools import partial
from typing import IO, Any, Generic, TypeVar

T = TypeVar("T")
R = TypeVar("R")

#: Items queued per worker: enough to keep every worker busy while the head of the queue finishes.
WINDOW_PER_JOB: int = 4
#: Items taken and not yet yielded, at most (a bound on the results held while the oldest is pending:
#: this process goes on working meanwhile, e.g. while the workers start, which takes a second or two).
MAX_PENDING: int = 64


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
    """``func(item)`` for each item, in input order, computed by ``jobs`` processes (this one among them).

    ``jobs - 1`` workers are spawned once a second item comes (a one-item input never starts them); this
    process, already set up, works too whenever the oldest pending result is not back yet, so nothing
    waits for the workers to start.

    Parameters
    ----------
    func : callable
        A module-level function (it is pickled to the workers), whose result depends on its item only.
    items : iterable
        Consumed lazily: at most :data:`MAX_PENDING` items are taken and not yet yielded.
    jobs : int, optional
        Processes (default: all cores). One runs everything in this process, with no pool.
    initializer : callable, optional
        Run once in each process before its first item (the per-process setup: imports, compiled models).

    Yields
    ------
    The results, in the order of ``items``; each as soon as it and every one before it are done.
    """
    n = resolve_jobs(jobs)
    if initializer is not None:
        initializer()
    if n == 1:
        yield from map(func, items)
        return
    source = iter(items)
    first, more = _next(source)
    if not more:
        return
    yield func(first)  # type: ignore[arg-type]  # here, before any pool: a one-item input never starts one
    second, more = _next(source)
    if not more:
        return
    source = itertools.chain([second], source)  # type: ignore[list-item]
    context = multiprocessing.get_context("spawn")
    setup = partial(_worker_setup, initializer)
    with ProcessPoolExecutor(max_workers=n - 1, mp_context=context, initializer=setup) as pool:
        slots: deque[_Slot[T, R]] = deque()  # one per item taken, in input order
        # Work goes to the pool once a worker is up: an item queued behind a starting worker would hold
        # back every result after it, while this process could have done it already.
        up = pool.submit(_ready)
        try:
            while more or slots:
                while slots and slots[0].future.done():
                    yield slots.popleft().future.result()
                room = MAX_PENDING - len(slots)
                queued = sum(not slot.future.done() for slot in slots)
                while up.done() and more and room > 0 and queued < WINDOW_PER_JOB * (n - 1):  # feed the pool
                    item, more = _next(source)
                    if more:
                        slots.append(_Slot(item, pool.submit(func, item)))
                        room, queued = room - 1, queued + 1
                if more and room > 0:  # the oldest is not back: work here meanwhile
                    item, more = _next(source)
                    if more:
                        slots.append(_Slot(item, _done(func(item))))
                elif slots and not _steal(slots, func):  # nothing new to take: take back what no worker began
                    wait([slots[0].future], return_when=FIRST_COMPLETED)
        finally:  # an error (or a caller that stops early) must not leave queued work running
            for slot in slots:
                slot.future.cancel()


@dataclass(slots=True)
class _Slot(Generic[T, R]):
    """An item taken from the input and its (coming) result."""

    item: T
    future: Future[R]


def _next(source: Iterator[T]) -> tuple[T | None, bool]:
    """The next item of ``source`` and ``True``, or ``(None, False)`` at its end."""
    for item in source:
        return item, True
    return None, False


def _steal(slots: deque[_Slot[T, R]], func: Callable[[T], R]) -> bool:
    """Compute here the oldest item still queued for a worker (not begun); ``False`` if there is none.

    At the end of the input this keeps this process busy instead of waiting for a worker's queue.
    """
    for slot in slots:
        if slot.future.cancel():  # succeeds only while no worker has taken the item
            slot.future = _done(func(slot.item))
            return True
    return False


def _worker_setup(initializer: Callable[[], None] | None) -> None:
    """A worker's start: watch this (its parent) process, then the caller's own set-up.

    A parent killed outright (SIGKILL, the OOM killer) cannot shut its pool down, and a worker waiting
    for work would wait for ever: the watcher ends the worker when its parent is gone.
    """
    parent = multiprocessing.parent_process()
    if parent is not None:
        threading.Thread(target=_exit_with, args=(parent.sentinel,), daemon=True, name="parent-watch").start()
    if initializer is not None:
        initializer()


def _exit_with(sentinel: int) -> None:
    multiprocessing.connection.wait([sentinel])  # readable once the parent has exited
    os._exit(1)


def _ready() -> bool:
    """A worker's first job: none, so that its being done says the worker has started."""
    return True


def _done(result: R) -> Future[R]:
    """A result computed here, as a finished future (it keeps its place among the workers' ones)."""
    f: Future[R] = Future()
    f.set_result(result)
    return f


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


def progress(total: int | None, desc: str, *, enabled: bool, unit: str = "plan",
             position: int | None = None) -> AbstractContextManager[Any]:
    """A tqdm bar on stderr with counts, rate and ETA when ``enabled``, else a do-nothing stand-in.

    ``position`` is its line among bars shown at once (e.g. by worker processes sharing the terminal).
    """
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True, leave=False,
                position=position)


def write_above(bar: Any, line: str) -> None:
    """Print ``line`` on stderr above the bar (or plainly when there is none)."""
    if isinstance(bar, _NoBar):
        print(line, file=sys.stderr)
    else:
        bar.write(line, file=sys.stderr)
