"""Memoising the planner's pure checks of a clause (text, label, parsed units -> answer).

The report scores the same instructions with four detectors, with and without the keyword checks, and the
planner asks about a clause several times; the checks depend only on their arguments and the package's
pattern files, so each distinct question is answered once per process. Lists among the arguments (the
units) are keyed as tuples; the answers are immutable (a string, a bool, None).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])

#: Answers kept per function (least recently used dropped first): enough for the report's held-out set and lab
#: sets (about 6000 clauses), and a bound on the parsed units a long-lived planner keeps alive.
MAXSIZE: int = 1 << 14


def memoised(fn: F) -> F:
    """``fn`` with its answers kept (:func:`functools.lru_cache`), still a plain function (doctests find it).

    >>> calls = []
    >>> @memoised
    ... def first_word(text, units):
    ...     calls.append(text)
    ...     return text.split()[0]
    >>> first_word("clean it", [1]), first_word("clean it", [1]), len(calls)
    ('clean', 'clean', 1)
    """
    cached = functools.lru_cache(maxsize=MAXSIZE)(fn)

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        return cached(*(tuple(a) if isinstance(a, list) else a for a in args), **kwargs)

    wrapper.cache_clear = cached.cache_clear  # type: ignore[attr-defined]
    return wrapper  # type: ignore[return-value]
