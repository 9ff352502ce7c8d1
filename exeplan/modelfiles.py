"""Reading model files safely: one error type whose message names the file and what is wrong with it.

The trained models (``models/detector.json``, ``models/mln_weights.json``, ``models/knowledge.json``, the
self-trained detectors) are plain JSON. A truncated file, a file of another format or version, a table of
the wrong shape or a NaN weight must stop the command with :class:`ModelError`, not with a traceback
that names no file, nor (for NaN) by planning silently with nonsense weights.

Examples
--------
>>> import tempfile, pathlib
>>> p = pathlib.Path(tempfile.mkdtemp()) / "m.json"
>>> _ = p.write_text('{"w": [1.0, ', encoding="utf-8")
>>> read_model_json(p)  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
exeplan.modelfiles.ModelError: .../m.json: not valid JSON (truncated?): Expecting value at line 1 column 13
>>> check_finite([1.0, float("nan")], p, "w")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
exeplan.modelfiles.ModelError: .../m.json: w holds a non-finite number (nan)
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


class ModelError(ValueError):
    """A model file that cannot be used; the message starts with the file's path."""


def read_model_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The JSON object in the model file ``path``; :class:`ModelError` if it is unreadable or not one."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ModelError(f"{path}: not UTF-8 text (byte {e.start}); not a model file") from None
    except OSError as e:
        raise ModelError(f"{path}: cannot read it: {e.strerror or e}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ModelError(f"{path}: not valid JSON (truncated?): {e.msg} at line {e.lineno} column {e.colno}"
                         ) from None
    except RecursionError:
        raise ModelError(f"{path}: nested too deeply to be a model file") from None
    if not isinstance(data, dict):
        raise ModelError(f"{path}: not a model file (a JSON {type(data).__name__}, not an object)")
    return data


def check_finite(values: Iterable[float], path: str | os.PathLike[str], field: str) -> None:
    """Raise :class:`ModelError` if a value of ``field`` is NaN or infinite (JSON allows both)."""
    for v in values:
        if not math.isfinite(v):
            raise ModelError(f"{path}: {field} holds a non-finite number ({v})")


@contextmanager
def model_file(path: str | os.PathLike[str]) -> Iterator[None]:
    """Turn the errors of building a model from a file's JSON into a :class:`ModelError` naming the file.

    A missing key, a value of the wrong type or a table of the wrong shape surface as ``KeyError``,
    ``TypeError``, ``IndexError`` or ``ValueError`` from the model's ``from_json``; the user needs the
    file's name and what is wrong, not the line of code.
    """
    try:
        yield
    except ModelError:
        raise
    except KeyError as e:
        raise ModelError(f"{path}: a field is missing: {e}") from None
    except (TypeError, ValueError, IndexError, AttributeError) as e:
        raise ModelError(f"{path}: {e}") from None
