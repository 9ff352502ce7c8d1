"""The parse cache's files: ``WORKSPACE/cache/parse/shard-*.parquet``, read, written and compacted.

Each :class:`exeplan.annotation.parsing.Parser` call that parses new sentences writes them as one new
shard (columns ``key``, ``text``, ``tokens``: the cache key, the sentence, its token rows as JSON), so
that writers never rewrite a file another process may be reading. One ``exeplan plan`` call is one
shard, so a workspace planned line by line for a day would hold thousands of small files, each opened
by every later parser. A write that leaves more than :data:`MAX_SHARDS` shards therefore merges them
all into one (under a lock, so two processes do not both merge): the merged shard is written
atomically first and the merged ones removed after, so a reader sees every entry at least once or, if
it listed a shard that is removed before it is read, misses only that shard's entries (parsed again:
it is a cache).

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> for k in range(5):
...     _ = write_shard(d, [(f"k{k}", f"sentence {k}", [["tok"]])], max_shards=3)
>>> len(shard_paths(d)), sorted(read_shards(d))
(2, ['k0', 'k1', 'k2', 'k3', 'k4'])
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from exeplan.workspace import atomic_write_with, content_hash, file_lock

#: A write that leaves more shards than this merges them into one.
MAX_SHARDS = 16

Rows = list[list[Any]]


def shard_paths(folder: Path) -> list[Path]:
    """The shards in ``folder``, oldest first (their names begin with the time of writing)."""
    return sorted(folder.glob("shard-*.parquet")) if folder.is_dir() else []


def _read(shard: Path) -> tuple[list[str], list[str], list[str]] | None:
    """``(keys, texts, tokens JSON)`` of a shard; None if it was removed (merged) since it was listed."""
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(shard)
    except FileNotFoundError:
        return None
    except Exception as e:  # a truncated or foreign file: say which, and how to recover
        raise ValueError(f"{shard}: not a readable parse cache shard ({type(e).__name__}: {e}); "
                         "delete it and the sentences are parsed again") from e
    return (table.column("key").to_pylist(), table.column("text").to_pylist(),
            table.column("tokens").to_pylist())


def read_shards(folder: Path) -> dict[str, Rows]:
    """Every cached sentence's token rows in ``folder``, by cache key."""
    memo: dict[str, Rows] = {}
    for shard in shard_paths(folder):
        got = _read(shard)
        if got is not None:
            for key, tokens in zip(got[0], got[2], strict=True):
                memo[key] = json.loads(tokens)
    return memo


def _write(folder: Path, keys: Sequence[str], texts: Sequence[str], tokens: Sequence[str]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema([("key", pa.string()), ("text", pa.string()), ("tokens", pa.string())])
    table = pa.table({"key": list(keys), "text": list(texts), "tokens": list(tokens)}, schema=schema)
    now = time.time_ns()  # to the nanosecond, so that the names sort in the order of writing
    stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime(now // 10**9)) + f".{now % 10**9:09d}"
    name = f"shard-{stamp}-{content_hash(list(keys))[:8]}.parquet"
    return atomic_write_with(folder / name, lambda p: pq.write_table(table, p, compression="zstd"))


def write_shard(folder: Path, rows: Sequence[tuple[str, str, Rows]], max_shards: int | None = None) -> Path | None:
    """Write ``(key, sentence, token rows)`` as a new shard, then :func:`compact` past ``max_shards``
    (default :data:`MAX_SHARDS`).

    Returns the new shard's path (None for no rows); after a compaction it no longer exists on its own.
    """
    if not rows:
        return None
    path = _write(folder, [r[0] for r in rows], [r[1] for r in rows],
                  [json.dumps(r[2], separators=(",", ":")) for r in rows])
    compact(folder, MAX_SHARDS if max_shards is None else max_shards)
    return path


def compact(folder: Path, max_shards: int | None = None) -> Path | None:
    """Merge every shard of ``folder`` into one when there are more than ``max_shards``.

    Rows keep their order (oldest shard first), a key only its first row. Returns the merged shard's
    path, or None when there was nothing to do (another process may just have merged).
    """
    max_shards = MAX_SHARDS if max_shards is None else max_shards
    if len(shard_paths(folder)) <= max_shards:
        return None
    with file_lock(folder / ".compact.lock"):
        shards = shard_paths(folder)  # again under the lock: a process that held it may have merged
        if len(shards) <= max_shards:
            return None
        seen: set[str] = set()
        keys: list[str] = []
        texts: list[str] = []
        tokens: list[str] = []
        for shard in shards:
            got = _read(shard)
            for key, text, tok in zip(*got, strict=True) if got is not None else ():
                if key not in seen:
                    seen.add(key)
                    keys.append(key)
                    texts.append(text)
                    tokens.append(tok)
        merged = _write(folder, keys, texts, tokens)
        for shard in shards:
            if shard != merged:  # same second, same keys: the merge replaced that shard in place
                shard.unlink(missing_ok=True)
        return merged
