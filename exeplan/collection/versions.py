"""Versioned table folders: a group of files written as one commit, behind one pointer.

Layout of a versioned folder (the corpus store's ``WORKSPACE/store/``)::

    CURRENT               the committed version's name, one line; replaced by one atomic rename
    versions/v000007/     the current version: one file per table and manifest.json
    versions/v000006/     the previous version, kept for repair (``exeplan collection verify --repair``)

A commit writes every file of the new version into a temporary folder (``versions/.v000008.*.tmp``),
writes its manifest (file names, row counts, sizes, SHA-256), renames the folder to its final name and
only then replaces ``CURRENT``: that last rename is the commit. A crash at any point before it leaves
``CURRENT`` naming the old version, complete; a crash after it leaves the new one. Readers resolve
``CURRENT`` once and read every table of that version, so they see the old or the new version, never
a mix. Versions other than the current and the previous one, and temporaries a crash left behind,
are removed after the next commit.

A folder without ``CURRENT`` is in the flat layout of earlier releases (``store/<table>.parquet``): it
is read as it is, and the first commit migrates it (the flat files are removed once the new version
is committed).

Examples
--------
>>> import tempfile, pathlib
>>> folder = VersionedFolder(pathlib.Path(tempfile.mkdtemp()), ("a", "b"))
>>> folder.current().name is None  # nothing committed yet: the flat layout, empty
True
>>> def write(table, path):
...     _ = path.write_text(table * 3)
>>> v = folder.commit(write, rows={"a": 1, "b": 1})
>>> v.name, (folder.root / "CURRENT").read_text()
('v000001', 'v000001\\n')
>>> v.path("b").read_text(), v.problems()
('bbb', [])
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

POINTER: Final = "CURRENT"
VERSIONS: Final = "versions"
MANIFEST: Final = "manifest.json"
#: The manifest's format number (bumped when its fields change meaning).
FORMAT: Final = 1
_NAME: Final = re.compile(r"^v(\d{6,})$")

#: Called after each step of a commit with the step's name (e.g. ``"write:assignments"``,
#: ``"rename"``, ``"commit"``): the seam where tests inject a crash at every step.
Hook = Callable[[str], None]


class StoreError(RuntimeError):
    """A versioned folder that cannot be read as it is (dangling pointer, unreadable manifest)."""


def sha256_of(path: Path) -> str:
    """SHA-256 of a file, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _fsync_file(path: Path) -> None:
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())


def _fsync_dir(path: Path) -> None:
    # Makes the renames inside ``path`` durable; not every platform lets a folder be opened.
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - e.g. Windows
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


def version_number(name: str) -> int | None:
    """The number of a version folder's name, None if it is not one.

    >>> version_number("v000012"), version_number(".v000013.x.tmp"), version_number("../etc")
    (12, None, None)
    """
    m = _NAME.match(name)
    return int(m.group(1)) if m else None


@dataclass(frozen=True)
class Version:
    """One readable version: its folder and manifest (``name`` None: the flat layout, no manifest)."""

    folder: Path
    tables: tuple[str, ...]
    name: str | None = None
    manifest: Mapping[str, Any] | None = None

    def path(self, table: str) -> Path:
        """The file of ``table`` in this version (it may be missing: an empty table)."""
        if self.manifest is not None and table in self.manifest.get("tables", {}):
            return self.folder / str(self.manifest["tables"][table]["file"])
        return self.folder / f"{table}.parquet"

    @property
    def previous(self) -> str | None:
        return None if self.manifest is None else self.manifest.get("previous")

    def problems(self) -> list[str]:
        """What is wrong with this version's files against its manifest (empty: nothing)."""
        if self.manifest is None:
            return []
        out = []
        entries = self.manifest.get("tables", {})
        for table in self.tables:
            entry = entries.get(table)
            if entry is None:
                out.append(f"{self.folder / MANIFEST}: no entry for table {table!r}")
                continue
            p = self.path(table)
            if not p.is_file():
                out.append(f"{p}: missing (the manifest lists it)")
            elif p.stat().st_size != entry.get("bytes"):
                out.append(f"{p}: {p.stat().st_size} bytes, the manifest says {entry.get('bytes')}")
            elif sha256_of(p) != entry.get("sha256"):
                out.append(f"{p}: checksum differs from the manifest's (the file was changed or damaged)")
        return out


@dataclass
class VersionedFolder:
    """A folder of tables committed together (see the module's description).

    Parameters
    ----------
    root : Path
        The folder (``CURRENT`` and ``versions/`` live in it).
    tables : sequence of str
        The tables of every version; a table's file is ``<table>.parquet``.
    hook : callable, optional
        Called after each step of a commit (crash injection in tests).
    """

    root: Path
    tables: Sequence[str]
    hook: Hook | None = field(default=None, repr=False)

    @property
    def versions(self) -> Path:
        return self.root / VERSIONS

    def _step(self, name: str) -> None:
        if self.hook is not None:
            self.hook(name)

    # --- reading ----------------------------------------------------------------------------------

    def pointer(self) -> str | None:
        """The version ``CURRENT`` names (None: no ``CURRENT``, the flat layout)."""
        p = self.root / POINTER
        try:
            text = p.read_text(encoding="utf-8").strip()
        except FileNotFoundError:
            return None
        except (OSError, UnicodeDecodeError) as e:
            raise StoreError(f"{p}: cannot be read ({e}); run `exeplan collection verify --repair`") from None
        if version_number(text) is None:
            raise StoreError(f"{p}: {text[:40]!r} is not a version name; run `exeplan collection verify "
                             "--repair`")
        return text

    def open(self, name: str) -> Version:
        """Version ``name`` with its manifest; raises :class:`StoreError` if it is missing or unreadable."""
        folder = self.versions / name
        p = folder / MANIFEST
        try:
            manifest = json.loads(p.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise StoreError(f"{p}: missing (version {name} is incomplete or was removed); run "
                             "`exeplan collection verify --repair`") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
            raise StoreError(f"{p}: unreadable manifest ({e}); run `exeplan collection verify "
                             "--repair`") from None
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT \
                or not isinstance(manifest.get("tables"), dict):
            raise StoreError(f"{p}: not a manifest of format {FORMAT}; run `exeplan collection verify "
                             "--repair`")
        return Version(folder, tuple(self.tables), name, manifest)

    def current(self) -> Version:
        """The committed version (the flat layout's folder itself when there is no ``CURRENT``)."""
        name = self.pointer()
        if name is None:
            return Version(self.root, tuple(self.tables))
        return self.open(name)

    def committed(self) -> list[str]:
        """Names of the complete-looking version folders, newest first."""
        if not self.versions.is_dir():
            return []
        found = [(n, p.name) for p in self.versions.iterdir()
                 if p.is_dir() and (n := version_number(p.name)) is not None]
        return [name for _, name in sorted(found, reverse=True)]

    # --- writing ----------------------------------------------------------------------------------

    def commit(self, write: Callable[[str, Path], None], *, rows: Mapping[str, int],
               info: Mapping[str, Any] | None = None) -> Version:
        """Write a new version (``write(table, path)`` for each table) and make it current.

        Parameters
        ----------
        write : callable
            Writes one table's file at the path given.
        rows : mapping
            Each table's row count (recorded in the manifest, checked by ``verify``).
        info : mapping, optional
            More manifest fields (e.g. the caps the tables were derived with).

        Returns
        -------
        Version
            The new current version. Versions older than the previous one and stale temporaries
            are removed afterwards.
        """
        previous = self.pointer()
        number = max([version_number(n) or 0 for n in self.committed()] + [0]) + 1
        name = f"v{number:06d}"
        self.versions.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", suffix=".tmp", dir=self.versions))
        try:
            self._step("mkdir")
            manifest = self._write_files(tmp, write, rows, previous, info or {})
            same = self._unchanged(previous, manifest)
            if same is not None:
                # The same bytes as the current version: nothing to commit (rewrites stay idempotent).
                shutil.rmtree(tmp, ignore_errors=True)
                return same
            (tmp / MANIFEST).write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n", encoding="utf-8")
            _fsync_file(tmp / MANIFEST)
            _fsync_dir(tmp)
            self._step("manifest")
            os.rename(tmp, self.versions / name)
            _fsync_dir(self.versions)
            self._step("rename")
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        self._point(name)
        self._step("commit")
        self.clean()
        return self.open(name)

    def _unchanged(self, current: str | None, manifest: Mapping[str, Any]) -> Version | None:
        """The current version if ``manifest`` describes the very same files (and fields), else None."""
        if current is None:
            return None
        try:
            version = self.open(current)
        except StoreError:
            return None
        old = {k: v for k, v in version.manifest.items() if k != "previous"} if version.manifest else {}
        new = {k: v for k, v in manifest.items() if k != "previous"}
        return version if old == new and not version.problems() else None

    def _write_files(self, tmp: Path, write: Callable[[str, Path], None], rows: Mapping[str, int],
                     previous: str | None, info: Mapping[str, Any]) -> dict[str, Any]:
        entries = {}
        for table in self.tables:
            p = tmp / f"{table}.parquet"
            write(table, p)
            _fsync_file(p)
            entries[table] = {"file": p.name, "rows": int(rows[table]), "bytes": p.stat().st_size,
                              "sha256": sha256_of(p)}
            self._step(f"write:{table}")
        return {"format": FORMAT, "previous": previous, "tables": entries, **info}

    def _point(self, name: str) -> None:
        """Make ``name`` current: write ``CURRENT`` beside itself and rename it over (the commit)."""
        fd, tmp = tempfile.mkstemp(prefix=f".{POINTER}.", suffix=".tmp", dir=self.root)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(name + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            self._step("pointer")
            os.replace(tmp, self.root / POINTER)
            _fsync_dir(self.root)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)

    def point(self, name: str) -> None:
        """Make an existing version current (repair's roll-back), then clean up."""
        self.open(name)
        self._point(name)
        self.clean()

    def clean(self) -> list[Path]:
        """Remove what no reader needs: versions but the current and its previous, stale temporaries,
        and (once a version is committed) the flat layout's table files. Returns what was removed."""
        current = self.pointer()
        if current is None:
            return []
        keep = {current}
        try:
            previous = self.open(current).previous
        except StoreError:
            previous = None
        if previous:
            keep.add(previous)
        stale = [p for p in (self.versions.iterdir() if self.versions.is_dir() else ()) if p.name not in keep]
        stale += [p for p in self.root.glob(f".{POINTER}.*.tmp")]
        for table in self.tables:
            stale += [p for p in (self.root / f"{table}.parquet",) if p.exists()]
            stale += list(self.root.glob(f".{table}.parquet.*.tmp"))
        for p in stale:
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
            self._step(f"clean:{p.name}")
        return stale
