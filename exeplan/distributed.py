"""The Ray engine (issue 17): ``--engine ray`` for ``exeplan plan``, ``simulate`` and ``annotate parse``.

The input is read with Ray Data - one JSON Lines or Parquet file, or a directory of them - by a datasource
that turns every line (or Parquet row) into the same ``(number, text, problem)`` the local engine's
:func:`exeplan.lines.read_lines` gives, so a bad line still becomes an error line. Batches go through an
actor pool: each actor loads the planner (or the workcell's arm model, or spaCy) once and keeps it for
every batch it gets. The actors return the finished output lines and Ray Data keeps the input order
(``preserve_order``), so the driver writes exactly the bytes the local engine writes (the tests compare).

Where Ray runs: ``--address ADDR`` (default ``RAY_ADDRESS``) joins a running cluster; without either a
local instance is started for the command, without its dashboard, and stopped at the end. A process that
has already called ``ray.init`` (a test session, a notebook) keeps its instance. Ray is an optional extra
(``pip install 'exeplan[ray]'``): it is imported only here and only for ``--engine ray``.

In a directory the files are taken in name order and each line is numbered within its file; its error
line names the file (``part-2.jsonl line 3: ...``). A Parquet row is turned into the JSON object of its
columns (null columns left out; a ``world`` column may hold the world as a JSON string) and numbered as a
line.

Examples
--------
>>> parquet_row_text({"id": 7, "text": "Sweep the center.", "world": None})
'{"id": 7, "text": "Sweep the center."}'
"""

from __future__ import annotations

import argparse
import io
import json
import logging
import os
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from exeplan.lines import InputLine, _numbered

ENGINES: tuple[str, ...] = ("local", "ray")
#: Suffixes of the input files taken from a directory (anything else there is left alone).
JSONL_SUFFIXES: tuple[str, ...] = (".jsonl", ".json", ".ndjson")
PARQUET_SUFFIXES: tuple[str, ...] = (".parquet", ".pq")
#: Rows per block of a Parquet file read (the blocks the datasource yields have the actors' batch size).
_BLOCK_ROWS = 1024
#: Whether the Ray instance in use is one this process started for a command (see :func:`connected`).
_LOCAL_INSTANCE = False
#: Ray Data's target block size here: below any row, so that blocks are rows (see :func:`connected`).
_SMALL_BLOCK_BYTES = 1


class EngineError(RuntimeError):
    """Ray is missing, cannot be reached, or the input cannot be read by the Ray engine."""


def add_engine_arguments(parser: argparse.ArgumentParser, what: str) -> None:
    """``--engine local|ray`` and ``--address ADDR``, shared by the commands that can run on Ray."""
    parser.add_argument("--engine", choices=ENGINES, default="local",
                        help=f"local (default: this machine's processes) or ray ({what} on a Ray cluster, the "
                             "input read with Ray Data, the output the same bytes; needs 'exeplan[ray]')")
    parser.add_argument("--address", metavar="ADDR", default=None,
                        help="with --engine ray: the cluster to join (default: $RAY_ADDRESS, else a local "
                             "Ray instance started for this command)")


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise EngineError("--engine ray needs Ray: pip install 'exeplan[ray]'") from None
    return ray


@contextmanager
def connected(address: str | None = None) -> Iterator[Any]:
    """The ``ray`` module, connected: to ``address``, to ``$RAY_ADDRESS``, or to a local instance.

    An instance this process already has is used as it is and left running; one started here is shut
    down on leaving. Ray Data is told to keep the input order.
    """
    global _LOCAL_INSTANCE
    ray = _ray()
    started = False
    if not ray.is_initialized():
        address = address or os.environ.get("RAY_ADDRESS") or None
        try:
            if address:
                ray.init(address=address, log_to_driver=False, configure_logging=False)
            else:  # a local instance for this command: no dashboard, no usage report, only this host
                local_instance_settings()
                ray.init(include_dashboard=False, log_to_driver=False, configure_logging=False,
                         _node_ip_address="127.0.0.1")
                _LOCAL_INSTANCE = True
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise EngineError(f"cannot start or reach Ray{f' at {address}' if address else ''}: {e}") from None
        started = True
    import ray.data

    # Ray Data's per-dataset INFO lines and tuning hints are not the user's business; its errors still raise.
    logging.getLogger("ray.data").setLevel(logging.ERROR)
    warnings.filterwarnings("ignore", module=r"ray\.data")
    ctx = ray.data.DataContext.get_current()
    ctx.execution_options.preserve_order = True  # outputs in input order: the bytes of the local engine
    ctx.enable_progress_bars = False  # the commands print their own summary; Ray's bars would garble logs
    # Ray Data merges a read task's output into blocks of up to 128 MiB, and an actor is given whole
    # blocks: a file of plans was one block, so one actor simulated it all while the others idled
    # (measured: Ray at 0.9-1.1x one local job on 2 CPUs). With blocks this small every block is cut to
    # a row, and the actor pool bundles rows into batches of the batch size again, spread over the pool.
    ctx.target_max_block_size = _SMALL_BLOCK_BYTES
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()
            _LOCAL_INSTANCE = False


def local_instance_settings() -> None:
    """The environment and logging of a Ray instance this process starts for itself (not a cluster's).

    Every setting is a default: one the user set in the environment wins.
    """
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    # Ray runs its workers at niceness 15; on a shared machine they would then lose every core to the
    # other users' work (measured: 5x slower than the local engine at a load of 14).
    os.environ.setdefault("RAY_worker_niceness", "0")
    # Ray's notice on every start that token authentication is on by default (it stays on).
    logging.getLogger("ray._private.authentication").setLevel(logging.ERROR)


def cluster_cpus(ray: Any) -> int:
    """The CPUs the cluster offers (at least 1): the default size of an actor pool."""
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def input_files(path: str | os.PathLike[str]) -> list[Path]:
    """The files an input option names: the file itself, or a directory's JSON Lines / Parquet files in name order.

    Raises
    ------
    EngineError
        When the path does not exist or the directory holds no such file.
    """
    p = Path(path)
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in (*JSONL_SUFFIXES,
                                                                                      *PARQUET_SUFFIXES))
        if not files:
            raise EngineError(f"{p} holds no {', '.join((*JSONL_SUFFIXES, *PARQUET_SUFFIXES))} file")
        return files
    if not p.exists():
        raise EngineError(f"cannot read {p}: no such file or directory")
    return [p]


def _is_parquet(path: str) -> bool:
    return Path(path).suffix.lower() in PARQUET_SUFFIXES


def parquet_row_text(row: dict[str, Any]) -> str:
    """The JSON line a Parquet row stands for: its non-null columns; a string ``world`` is read as JSON.

    >>> parquet_row_text({"id": "a", "text": "Drill.", "world": '{"tools": ["drill"]}', "note": None})
    '{"id": "a", "text": "Drill.", "world": {"tools": ["drill"]}}'
    """
    obj = {k: v for k, v in row.items() if v is not None}
    if isinstance(obj.get("world"), str):
        with suppress(json.JSONDecodeError):  # else left a string: the schema check says it is not an object
            obj["world"] = json.loads(obj["world"])
    return json.dumps(obj, ensure_ascii=False)


def _line_blocks(lines: Iterator[InputLine], source: str | None, rows_per_block: int) -> Iterator[Any]:
    """Blocks (Arrow tables) of numbered lines: ``source``, ``number``, ``text``, ``problem``.

    A block is what one actor call gets: blocks of the batch size spread one file over the whole pool.
    """
    import pyarrow as pa

    def block(rows: list[InputLine]) -> Any:
        return pa.table({"source": pa.array([source] * len(rows), pa.string()),
                         "number": pa.array([r.number for r in rows], pa.int64()),
                         "text": pa.array([r.text for r in rows], pa.string()),
                         "problem": pa.array([r.problem for r in rows], pa.string())})

    rows: list[InputLine] = []
    for line in lines:
        rows.append(line)
        if len(rows) == rows_per_block:
            yield block(rows)
            rows = []
    if rows:
        yield block(rows)


def _parquet_lines(f: Any) -> Iterator[InputLine]:
    import pyarrow.parquet as pq

    number = 0
    # Parquet's footer is at the end: a read stream is not seekable, so the file is taken into memory.
    for batch in pq.ParquetFile(io.BytesIO(f.read())).iter_batches(batch_size=_BLOCK_ROWS):
        for row in batch.to_pylist():
            number += 1
            yield InputLine(number, parquet_row_text(row))


def lines_datasource(files: list[Path], max_bytes: int, named: bool, rows_per_block: int) -> Any:
    """A Ray Data datasource of the files' numbered lines (see the module doc); ``named`` puts the file name in."""
    from ray.data.datasource import FileBasedDatasource

    class NumberedLines(FileBasedDatasource):  # type: ignore[misc]
        """Each file read whole by one read task, line by line, as :func:`exeplan.lines.read_lines` reads it."""

        _FILE_EXTENSIONS = None

        def _read_stream(self, f: Any, path: str) -> Iterator[Any]:
            source = Path(path).name if named else None
            if _is_parquet(path):
                yield from _line_blocks(_parquet_lines(f), source, rows_per_block)
            else:  # a pyarrow stream has no readline(size): the lines are cut from a buffered reader
                lines = _numbered(io.BufferedReader(_RawStream(f)), max_bytes)
                yield from _line_blocks(lines, source, rows_per_block)

    return NumberedLines([str(p.resolve()) for p in files])


class _RawStream(io.RawIOBase):
    """A pyarrow input stream as a raw binary file (what ``io.BufferedReader`` wraps)."""

    def __init__(self, f: Any) -> None:
        self._f = f

    def readable(self) -> bool:
        return True

    def readinto(self, b: Any) -> int:
        data = self._f.read(len(b))
        n = len(data)
        b[:n] = data
        return n


def read_lines_dataset(ray: Any, path: str | os.PathLike[str], max_bytes: int, rows_per_block: int) -> Any:
    """The Ray Dataset of the numbered lines of ``path`` (a file or a directory), in input order."""
    files = input_files(path)
    named = Path(path).is_dir()
    # One read task per file keeps every file's lines in one ordered stream. Reading takes no CPU slot:
    # the actor pool holds one per CPU, and a read task waiting for a slot would wait for ever.
    dataset = ray.data.read_datasource(lines_datasource(files, max_bytes, named, rows_per_block),
                                       override_num_blocks=len(files),
                                       num_cpus=0)
    return dataset


def line_of(row: dict[str, Any]) -> InputLine:
    """The :class:`InputLine` of a dataset row; in a directory the file's name goes before the number."""
    return InputLine(int(row["number"]), row["text"], row["problem"], row.get("source"))


@dataclass(frozen=True, slots=True)
class PoolSize:
    """How many actors, and how many rows each gets per call."""

    actors: int
    batch_size: int


def map_ordered(ray: Any, dataset: Any, actor: type, constructor_kwargs: dict[str, Any], pool: PoolSize,
                ) -> Iterator[dict[str, Any]]:
    """The rows ``actor`` (a callable class: Arrow table in, dict of columns out) makes of ``dataset``, in order."""
    # On an instance of our own (one machine, one command) a crashed actor is not restarted: the command
    # fails and says so. Ray's restarts would need the actors' constructor arguments kept in its object
    # store, and its core worker prints an error line per actor about that (on stderr, every run).
    restarts = {"max_restarts": 0} if _LOCAL_INSTANCE else {}
    with warnings.catch_warnings():  # Ray 2.60 has no named parameter for max_restarts yet
        warnings.filterwarnings("ignore", message=".*ray_remote_args.*deprecated")
        out = dataset.map_batches(actor, fn_constructor_kwargs=constructor_kwargs, batch_size=pool.batch_size,
                                  batch_format="pyarrow", compute=ray.data.ActorPoolStrategy(size=pool.actors),
                                  num_cpus=1, **restarts)
    for batch in out.iter_batches(batch_size=None, batch_format="pyarrow"):
        yield from batch.to_pylist()


def unwrap(e: BaseException) -> BaseException:
    """The error an actor or task raised, out of Ray's wrapping (for a clear message on the driver)."""
    cause = getattr(e, "cause", None)
    if isinstance(cause, BaseException):
        return unwrap(cause)
    inner = getattr(e, "error", None)  # ActorDiedError -> its creation error, where Ray kept it
    return inner if isinstance(inner, BaseException) else e


def run_lines(path: str, max_bytes: int, address: str | None, actor: type, constructor_kwargs: dict[str, Any],
              batch_size: int, actors: int | None = None, on_error: Callable[[BaseException], None] | None = None,
              ) -> Iterator[dict[str, Any]]:
    """Connect, read ``path`` with Ray Data, run the actor pool, yield its rows in input order."""
    with connected(address) as ray:
        pool = PoolSize(actors or cluster_cpus(ray), batch_size)
        try:
            dataset = read_lines_dataset(ray, path, max_bytes, batch_size)
            yield from map_ordered(ray, dataset, actor, constructor_kwargs, pool)
        except Exception as e:
            if on_error is not None:
                on_error(unwrap(e))
            raise


#: Sentences per batch a parsing actor gets.
PARSE_BATCH = 64


class ParseActor:
    """An actor of the Ray engine for ``annotate parse``: spaCy loaded once, batches of sentences parsed."""

    def __init__(self, model: str | None, batch_size: int) -> None:
        from exeplan.annotation.parsing import load_model

        self.nlp = load_model(model)
        self.batch_size = batch_size

    def __call__(self, batch: Any) -> dict[str, list[str]]:
        from exeplan.annotation.parsing import _doc_rows

        docs = self.nlp.pipe(batch.column("text").to_pylist(), batch_size=self.batch_size)
        # As JSON: a token row mixes strings and numbers, which an Arrow column cannot hold.
        return {"rows": [json.dumps(_doc_rows(doc), separators=(",", ":")) for doc in docs]}


def parse_pipe(address: str | None = None, model: str | None = None, actors: int | None = None,
               batch_size: int = 128) -> Callable[[list[str]], Iterator[list[list[Any]]]]:
    """A :class:`exeplan.annotation.parsing.Parser` ``pipe`` that parses the sentences on Ray, in order."""

    def pipe(sentences: list[str]) -> Iterator[list[list[Any]]]:
        with connected(address) as ray:
            pool = PoolSize(actors or cluster_cpus(ray), PARSE_BATCH)
            blocks = max(1, -(-len(sentences) // PARSE_BATCH))
            dataset = ray.data.from_items([{"text": s} for s in sentences], override_num_blocks=blocks)
            for row in map_ordered(ray, dataset, ParseActor, {"model": model, "batch_size": batch_size}, pool):
                yield json.loads(row["rows"])

    return pipe
