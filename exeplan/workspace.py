"""The workspace: one folder that holds everything a run makes, atomic writes, and stage caching.

Layout (documented in the README too)::

    WORKSPACE/
      crowd/        what the simulated crowd wrote: AMT batch-results CSVs, its gold, the lab set
      hits/         HIT designs (HTML templates, batch input CSVs, HTMLQuestion XML)
      store/        the corpus store: Parquet tables (assignments, workers, instructions, sentences, ...)
      cache/        parse cache and stage cache markers
      models/       trained classifiers and MLN weights (plain JSON, never pickles)
      reports/      tables.json, tables.md, figures
      export/       default target of ``exeplan export``
      mlflow.db     the MLflow tracking store (SQLite), artifacts in mlartifacts/

Examples
--------
>>> import tempfile, pathlib
>>> ws = Workspace(pathlib.Path(tempfile.mkdtemp()))
>>> p = atomic_write_text(ws.reports / "hello.txt", "hi")
>>> p.read_text()
'hi'
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import stat
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

try:  # POSIX; elsewhere the locks below guard nothing
    import fcntl
except ImportError:  # pragma: no cover
    fcntl = None  # type: ignore[assignment]

ENV_VAR = "EXEPLAN_WORKSPACE"
DEFAULT_DIR = "workspace"


@dataclass(frozen=True, slots=True)
class Workspace:
    """Paths of one workspace. Folders are created on first use of their property."""

    root: Path

    @classmethod
    def resolve(cls, path: str | os.PathLike[str] | None = None) -> Workspace:
        """The workspace at ``path``, else ``$EXEPLAN_WORKSPACE``, else ``./workspace``."""
        chosen = path if path is not None else os.environ.get(ENV_VAR) or DEFAULT_DIR
        return cls(Path(chosen).expanduser().resolve())

    def _dir(self, name: str) -> Path:
        p = self.root / name
        p.mkdir(parents=True, exist_ok=True)
        return p

    @property
    def crowd(self) -> Path:
        return self._dir("crowd")

    @property
    def hits(self) -> Path:
        return self._dir("hits")

    @property
    def store(self) -> Path:
        return self._dir("store")

    @property
    def cache(self) -> Path:
        return self._dir("cache")

    @property
    def models(self) -> Path:
        return self._dir("models")

    @property
    def reports(self) -> Path:
        return self._dir("reports")

    @property
    def export(self) -> Path:
        return self._dir("export")

    @property
    def mlflow_uri(self) -> str:
        """The tracking URI: ``$MLFLOW_TRACKING_URI`` if set, else the SQLite file in the workspace."""
        env = os.environ.get("MLFLOW_TRACKING_URI")
        if env:
            return env
        return f"sqlite:///{self.mlflow_db}"

    @property
    def mlflow_db(self) -> Path:
        """The workspace's own MLflow tracking store (a SQLite file; used unless ``$MLFLOW_TRACKING_URI``)."""
        self.root.mkdir(parents=True, exist_ok=True)
        return self.root / MLFLOW_DB

    @property
    def mlflow_artifacts(self) -> Path:
        return self._dir("mlartifacts")

    def inside(self, path: str | os.PathLike[str]) -> Path:
        """``path`` resolved under the workspace; raises ValueError if it would leave it."""
        p = (self.root / path).resolve()
        if p != self.root and self.root not in p.parents:
            raise ValueError(f"{path} is outside the workspace {self.root}")
        return p


# --- atomic writes ----------------------------------------------------------------------------------

def _open_beside(target: Path, prefix: str, suffix: str) -> tuple[int, Path]:
    """A new empty file ``prefix + random + suffix`` in ``target``'s folder: its open descriptor and path.

    Opened with ``O_CREAT | O_EXCL`` and mode 0666, so the kernel applies the umask (and a default
    ACL) exactly as a plain ``open()`` would. ``mkstemp`` makes the file 0600, and fixing that needs the
    umask, which ``os.umask`` reads only by setting it: process-wide, a race with every other thread
    that creates a file (Streamlit serves each session from its own thread).
    """
    for _ in range(100):
        path = target.parent / f"{prefix}{secrets.token_hex(4)}{suffix}"
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
        except FileExistsError:  # another writer drew the same name: draw again
            continue
        return fd, path
    raise FileExistsError(f"no free temporary name beside {target} after 100 tries")


@contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; on success it replaces ``target`` in one rename.

    A failure leaves ``target`` as it was, so nothing already stored is lost.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_path = _open_beside(target, f".{target.name}.", ".tmp")
    os.close(fd)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def atomic_write_bytes(target: str | os.PathLike[str], data: bytes) -> Path:
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return Path(target)


def atomic_write_text(target: str | os.PathLike[str], text: str) -> Path:
    return atomic_write_bytes(target, text.encode("utf-8"))


def atomic_write_json(target: str | os.PathLike[str], obj: Any) -> Path:
    """Write JSON deterministically (sorted keys are not forced; key order is the caller's)."""
    return atomic_write_text(target, json.dumps(obj, indent=2, ensure_ascii=False) + "\n")


def atomic_write_with(target: str | os.PathLike[str], write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` and move the result onto ``target`` atomically (e.g. for Parquet)."""
    with atomic_path(target) as tmp:
        write(tmp)
    return Path(target)


@contextmanager
def atomic_open(target: str | os.PathLike[str], mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """``open`` for writing, made atomic."""
    if "b" not in mode:
        kwargs.setdefault("encoding", "utf-8")
    with atomic_path(target) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh


@contextmanager
def file_lock(path: str | os.PathLike[str]) -> Iterator[None]:
    """Hold an exclusive advisory lock (``fcntl.flock``) on ``path``, created if missing, for the block.

    Processes that take the same lock run their blocks one after the other; the lock goes with the
    file descriptor, so a process that dies releases it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a+") as fh:
        if fcntl is not None:
            fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            if fcntl is not None:
                fcntl.flock(fh, fcntl.LOCK_UN)

# --- output files of the commands (--out) --------------------------------------------------------------

class OutputPathError(ValueError):
    """An output path that cannot be written (found before any work is done)."""


def check_output_file(path: str | os.PathLike[str], option: str = "--out") -> Path:
    """The file an output option names, checked before the work starts; write to the path it returns.

    A symlink is written through: the path returned is the link's final target, so the link stays a
    link and its target gets the new content (as a shell's ``>`` would). Refused, with a message that
    names ``option`` and the path: a folder; anything that is not a regular file (a device such as
    ``/dev/full`` or ``/dev/null``, a pipe, a socket: the atomic rename would replace it, and a device
    would swallow the output); a read-only file; a folder that does not exist or is not writable (tried
    by creating and removing a temporary file in it, so a read-only mount is found too).

    Raises
    ------
    OutputPathError
        Saying what is wrong.
    """
    given = Path(path).expanduser()
    target = Path(os.path.realpath(given))
    via = f" (the symlink {given} points to {target})" if target != given.absolute() and given.is_symlink() else ""
    where = f"cannot write {option} {given}{via}"
    if target.is_dir():
        raise OutputPathError(f"{where}: it is a folder, not a file")
    if target.exists():
        if not stat.S_ISREG(target.stat().st_mode):
            raise OutputPathError(f"{where}: it is not a regular file (a device, pipe or socket); give a file path")
        if not os.access(target, os.W_OK):
            raise OutputPathError(f"{where}: the file is read-only")
    folder = target.parent
    if not folder.is_dir():
        raise OutputPathError(f"{where}: the folder {folder} does not exist" if not folder.exists()
                              else f"{where}: {folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".probe", dir=folder)
    except OSError as e:
        raise OutputPathError(f"{where}: cannot create a file in {folder} ({e.strerror})") from None
    os.close(fd)
    os.unlink(probe)
    return target


def partial_path(target: str | os.PathLike[str]) -> Path:
    """Where :func:`incremental_open` keeps what was written when the writing fails: ``TARGET.partial``."""
    target = Path(target)
    return target.with_name(target.name + ".partial")


@contextmanager
def incremental_open(target: str | os.PathLike[str]) -> Iterator[IO[str]]:
    """A text file written line by line beside ``target`` and renamed onto it at a clean exit.

    Every line is flushed to the operating system as it is written (line buffering), so what was done
    survives a crash. ``target`` itself only ever holds a complete output. If the block raises (an error,
    Ctrl-C), the lines written so far are kept in :func:`partial_path` (``TARGET.partial``, replacing an
    older one; empty if nothing was written) and ``target`` is left as it was; a clean exit removes an
    older ``TARGET.partial``. A process
    killed outright leaves them in the temporary file ``TARGET.XXXXXXXX.partial`` beside it.
    """
    target = Path(target)
    fd, tmp_path = _open_beside(target, f"{target.name}.", ".partial")
    fh = os.fdopen(fd, "w", encoding="utf-8", newline="\n", buffering=1)
    try:
        yield fh
        fh.close()
        os.replace(tmp_path, target)
    except BaseException:
        with suppress(OSError):  # a failed final flush (a full disk) must not hide the first error
            fh.close()
        os.replace(tmp_path, partial_path(target))
        raise
    with suppress(FileNotFoundError):  # a complete output makes an earlier run's partial one obsolete
        partial_path(target).unlink()


# --- content hashing and stage caching ------------------------------------------------------------------

#: The workspace's own MLflow tracking store's file name.
MLFLOW_DB = "mlflow.db"


def content_hash(*parts: Any) -> str:
    """A stable SHA-256 of JSON-serialisable parts and of files (``Path`` parts are hashed by content)."""
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, Path):
            h.update(b"file:")
            if part.is_dir():
                for f in sorted(p for p in part.rglob("*") if p.is_file()):
                    h.update(str(f.relative_to(part)).encode())
                    h.update(f.read_bytes())
            elif part.exists():
                h.update(part.read_bytes())
        else:
            h.update(json.dumps(part, sort_keys=True, default=str).encode())
        h.update(b"\x00")
    return h.hexdigest()


@dataclass(frozen=True, slots=True)
class StageCache:
    """Remembers which stages ran with which input hash, so that an unchanged stage is reused.

    >>> import tempfile, pathlib
    >>> cache = StageCache(Workspace(pathlib.Path(tempfile.mkdtemp())))
    >>> cache.is_fresh("parse", "abc")
    False
    >>> cache.mark("parse", "abc"); cache.is_fresh("parse", "abc")
    True
    """

    workspace: Workspace

    def _marker(self, stage: str) -> Path:
        return self.workspace.cache / "stages" / f"{stage}.json"

    def is_fresh(self, stage: str, key: str) -> bool:
        p = self._marker(stage)
        if not p.exists():
            return False
        try:
            return json.loads(p.read_text())["key"] == key
        except (ValueError, KeyError):
            return False

    def mark(self, stage: str, key: str, **info: Any) -> None:
        atomic_write_json(self._marker(stage), {"key": key, **info})

    def info(self, stage: str) -> dict[str, Any]:
        p = self._marker(stage)
        return json.loads(p.read_text()) if p.exists() else {}
