"""Housekeeping (issue 19, item 8): the parse cache's shards are merged, the atomic writer leaves the umask."""

from __future__ import annotations

import os
import threading
from pathlib import Path

import pytest

from exeplan.annotation import parse_cache
from exeplan.annotation.parse_cache import compact, read_shards, shard_paths, write_shard
from exeplan.annotation.parsing import Parser
from exeplan.workspace import Workspace, atomic_open, atomic_write_text, incremental_open, partial_path


def test_a_parser_per_call_leaves_a_bounded_number_of_shards(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(parse_cache, "MAX_SHARDS", 3)
    ws = Workspace(tmp_path)
    texts = ["Drill a hole.", "Clean the spot.", "Install a screw.", "Sweep the dust.", "Wipe the corner.",
             "Bore a hole at the center.", "Fix a screw."]
    counts, first = [], []
    for t in texts:  # as `exeplan plan` once per instruction: a new parser, a new shard each time
        p = Parser(ws, progress=False)
        first.append(p.parse_instructions([t])[0])
        assert p.n_parsed_ == 1
        counts.append(len(shard_paths(ws.cache / "parse")))
    assert counts == [1, 2, 3, 1, 2, 3, 1]  # the 4th and 7th writes merged
    again = Parser(ws, progress=False)
    assert again.parse_instructions(texts, ids=["0"] * len(texts)) == first  # the same parses, from the files
    assert again.n_parsed_ == 0  # nothing lost in the merges


def test_compaction_keeps_each_key_once_and_in_order(tmp_path: Path) -> None:
    for k in (0, 1, 0, 2):  # key 0 twice (two processes parsed the same sentence)
        write_shard(tmp_path, [(f"k{k}", f"sentence {k}", [[str(k)]])], max_shards=10)
    merged = compact(tmp_path, max_shards=2)
    assert merged is not None and shard_paths(tmp_path) == [merged]
    import pyarrow.parquet as pq

    assert pq.read_table(merged).column("key").to_pylist() == ["k0", "k1", "k2"]
    assert compact(tmp_path, max_shards=2) is None  # one shard: nothing to do


def test_concurrent_writers_lose_no_entry(tmp_path: Path) -> None:
    def writer(w: int) -> None:
        for k in range(10):
            write_shard(tmp_path, [(f"w{w}-{k}", "s", [[w, k]])], max_shards=3)

    threads = [threading.Thread(target=writer, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    got = read_shards(tmp_path)
    assert sorted(got) == sorted(f"w{w}-{k}" for w in range(4) for k in range(10))
    assert got["w2-7"] == [[2, 7]]
    assert len(shard_paths(tmp_path)) <= 4  # each writer's last compaction saw at most 3 others


def test_a_shard_merged_away_while_listed_is_skipped(tmp_path: Path, monkeypatch) -> None:
    write_shard(tmp_path, [("a", "s", [["x"]])])
    listed = [*shard_paths(tmp_path), tmp_path / "shard-00000000T000000-gone.parquet"]
    monkeypatch.setattr(parse_cache, "shard_paths", lambda _folder: listed)
    assert read_shards(tmp_path) == {"a": [["x"]]}


def test_a_damaged_shard_is_named(tmp_path: Path) -> None:
    bad = tmp_path / "shard-20260101T000000-deadbeef.parquet"
    bad.write_bytes(b"PAR1 truncated")
    with pytest.raises(ValueError, match=r"shard-20260101T000000-deadbeef\.parquet: not a readable parse cache"):
        read_shards(tmp_path)


def test_the_atomic_writers_give_a_plain_files_mode_without_touching_the_umask(tmp_path: Path,
                                                                                monkeypatch) -> None:
    old = os.umask(0o027)  # the test's own umask, restored below
    try:
        def no_umask(_mask: int) -> int:
            raise AssertionError("os.umask called: it changes the umask of every thread")

        monkeypatch.setattr(os, "umask", no_umask)
        atomic_write_text(tmp_path / "a.txt", "x")
        with atomic_open(tmp_path / "b.txt") as fh:
            fh.write("y")
        with incremental_open(tmp_path / "c.jsonl") as fh:
            fh.write("{}\n")
        with pytest.raises(RuntimeError), incremental_open(tmp_path / "d.jsonl") as fh:
            fh.write("{}\n")
            raise RuntimeError("stop")
        plain = tmp_path / "plain.txt"
        plain.write_text("z")
        modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "a.txt", tmp_path / "b.txt",
                                                            tmp_path / "c.jsonl", partial_path(tmp_path / "d.jsonl"),
                                                            plain)}
    finally:
        monkeypatch.undo()
        os.umask(old)
    assert modes == dict.fromkeys(modes, 0o640)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt", "c.jsonl", "d.jsonl.partial",
                                                          "plain.txt"]  # no temporary left behind


def test_the_parse_cache_example_runs() -> None:
    import doctest

    result = doctest.testmod(parse_cache)
    assert result.attempted > 0 and result.failed == 0
