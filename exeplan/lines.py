"""JSON Lines in and out, one line at a time, where no single line can stop a run (issue 18, point 3).

:func:`read_lines` yields each non-blank line of a file with its number, or what is wrong with it (not
UTF-8, longer than the line bound); :func:`parse_object` turns one line into a JSON object checked
against a shipped schema (:mod:`exeplan.schemas`), or says what is wrong; :func:`dump_line` writes one
output row, replacing a row that cannot be written as UTF-8 by an error row. The commands put the
problems into their error lines and go on.

Examples
--------
>>> parse_object('{"id": "a1", "text": "Drill a hole."}', "instruction")
({'id': 'a1', 'text': 'Drill a hole.'}, None)
>>> parse_object('{"id": "a1", "text": "Drill.", "world": {"spots": {"middle": {}}}}', "instruction")[1]
"world.spots has an unknown key 'middle' (keys: center, upper-right, bottom-right)"
>>> parse_object("[" * 100_000, "plan")[1]
'the line is not JSON (nested too deeply)'
>>> parse_object('{"id": "\\\\ud800", "text": "Drill."}', "instruction")[1]
'id holds a lone surrogate (U+D800), which is not text'
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from exeplan.limits import MAX_LINE_BYTES
from exeplan.schemas import SchemaName, field_path, problem, schema

#: Bytes read at a time while skipping the rest of an over-long line.
_SKIP_CHUNK = 1 << 16


@dataclass(frozen=True, slots=True)
class InputLine:
    """One non-blank input line: its 1-based number and its text, or what is wrong with it.

    ``source`` names the file when the input is several files (a directory read by the Ray engine).
    """

    number: int
    text: str | None
    problem: str | None = None
    source: str | None = None

    @property
    def where(self) -> str:
        """How an error line names this line: ``line 3``, or ``part-2.jsonl line 3`` in a directory."""
        return f"{self.source} line {self.number}" if self.source else f"line {self.number}"


class LineReadError(OSError):
    """The input file could not be read on (a read failed after it was opened)."""


def read_lines(path: str | Path, max_bytes: int = MAX_LINE_BYTES) -> Iterator[InputLine]:
    """The non-blank lines of ``path`` one by one (``\\n`` or ``\\r\\n`` ends a line; a leading BOM is dropped).

    The file is opened before this returns, so a missing or unreadable file raises ``OSError`` here,
    before any work. A line that is not UTF-8, or longer than ``max_bytes``, comes with a problem
    instead of its text (the long one is skipped unread), so the caller can report it and go on.
    ``path`` ``-`` (:data:`STDIO`) is the standard input, read as bytes and left open.
    """
    if str(path) == STDIO:
        return _lines(sys.stdin.buffer, max_bytes, "the standard input", close=False)
    fh = open(path, "rb")  # noqa: SIM115 - the generator below owns it and closes it
    return _lines(fh, max_bytes, str(path))


#: The path that means the standard input (for an input option) or output (for an output option).
STDIO = "-"


def _lines(fh: IO[bytes], max_bytes: int, name: str, close: bool = True) -> Iterator[InputLine]:
    try:
        yield from _numbered(fh, max_bytes)
    except OSError as e:
        raise LineReadError(f"cannot read {name}: {e}") from None
    finally:
        if close:
            fh.close()


def _numbered(fh: IO[bytes], max_bytes: int) -> Iterator[InputLine]:
    number = 0
    while raw := fh.readline(max_bytes + 1):
        number += 1
        if len(raw) > max_bytes and not raw.endswith(b"\n"):
            _skip_rest_of_line(fh)
            yield InputLine(number, None, f"the line is longer than {max_bytes:,} bytes; not read")
            continue
        line = _decode(raw, first=number == 1)
        if isinstance(line, InputLine):
            yield InputLine(number, None, line.problem)
        elif line.strip():
            yield InputLine(number, line)


def _skip_rest_of_line(fh: IO[bytes]) -> None:
    while chunk := fh.readline(_SKIP_CHUNK):
        if chunk.endswith(b"\n"):
            return


def _decode(raw: bytes, first: bool) -> str | InputLine:
    raw = raw[:-1] if raw.endswith(b"\n") else raw
    raw = raw[:-1] if raw.endswith(b"\r") else raw
    if first and raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        return InputLine(0, None, f"the line is not UTF-8 (byte 0x{raw[e.start]:02x} at byte {e.start + 1})")


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def loads(text: str) -> tuple[Any, str | None]:
    """``(value, None)`` for a JSON text, or ``(None, why)`` - never raises for any text.

    NaN and Infinity (which Python would accept) are refused: they are not JSON, and a plan with a NaN
    would be written back as invalid JSON.
    """
    try:
        return json.loads(text, parse_constant=_no_constants), None
    except json.JSONDecodeError as e:
        return None, f"the line is not JSON ({e.msg})"
    except RecursionError:
        return None, "the line is not JSON (nested too deeply)"
    except ValueError as e:  # NaN, or an integer longer than Python converts
        return None, f"the line is not JSON ({e})"


def lone_surrogate(value: Any, path: tuple[str | int, ...] = ()) -> str | None:
    """Where ``value`` holds a string with a lone surrogate (which UTF-8 cannot encode), or ``None``.

    Walks with an explicit stack: a deeply nested value must not raise ``RecursionError`` here.

    >>> lone_surrogate({"steps": [{"mes": {"loc": "\\ud83d"}}]})
    'steps[0].mes.loc holds a lone surrogate (U+D83D), which is not text'
    """
    stack: list[tuple[tuple[str | int, ...], Any]] = [(path, value)]
    while stack:
        where, item = stack.pop()
        texts: list[tuple[tuple[str | int, ...], str]] = []
        if isinstance(item, str):
            texts.append((where, item))
        elif isinstance(item, dict):
            for k, v in item.items():
                texts.append(((*where, k), k))
                stack.append(((*where, k), v))
        elif isinstance(item, list):
            stack.extend(((*where, i), v) for i, v in enumerate(item))
        for at, text in texts:
            bad = next((c for c in text if "\ud800" <= c <= "\udfff"), None)
            if bad is not None:
                return f"{field_path(at) or 'the line'} holds a lone surrogate (U+{ord(bad):04X}), which is not text"
    return None


def parse_object(text: str, schema_name: SchemaName) -> tuple[dict[str, Any] | None, str | None]:
    """``(object, None)`` for a line valid against the schema, else ``(object or None, why)``.

    Only the keys the schema describes are checked for lone surrogates: other keys are ignored by the
    formats, and what is ignored cannot break the output.
    """
    obj, why = loads(text)
    if why is not None:
        return None, why
    if not isinstance(obj, dict):
        return None, check_object(obj, schema_name)
    return obj, check_object(obj, schema_name)


def check_object(obj: Any, schema_name: SchemaName) -> str | None:
    """What is wrong with a parsed line as a line of the schema (lone surrogates included), or ``None``."""
    if isinstance(obj, Mapping):
        known = _described_keys(schema_name)
        why = lone_surrogate({k: v for k, v in obj.items() if k in known})
        if why is not None:
            return why
    return problem(schema_name, obj)


def _described_keys(schema_name: SchemaName) -> frozenset[str]:
    s = schema(schema_name)
    keys = set(s.get("properties", {}))
    for sub in s.get("$defs", {}).values():
        if sub.get("type") == "object":  # the alternatives of a line (a plan, an error line)
            keys |= set(sub.get("properties", {}))
    return frozenset(keys)


def line_id(obj: dict[str, Any] | None, default: str | None = None) -> str | None:
    """The id an output line carries: the input's id as a string if it is a string or a number, else ``default``."""
    if obj is None:
        return default
    value = obj.get("id")
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        return default
    text = str(value)
    return default if lone_surrogate(text) else text


def dump_line(row: dict[str, Any], fallback: dict[str, Any]) -> str:
    """``row`` as one JSON line (UTF-8 text), or ``fallback``'s line if ``row`` cannot be written as UTF-8."""
    text = json.dumps(row, ensure_ascii=False)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        text = json.dumps(fallback, ensure_ascii=False)
    return text + "\n"
