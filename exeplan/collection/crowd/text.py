"""Sentences built from slots, with their clause units, template id and normalised template.

A generated sentence is a sequence of *pieces*. A piece is either inside a unit (a clause that carries
at most one sub-goal) or a separator between units (", ", " and then " belongs to the next unit, the
final "." to none). A piece is either a *slot* filler (verb phrase, object, location, tool,
requirement) or literal *framing* (openings, order words, connectives). The normalised template of a
sentence is its text with every slot filler replaced by the slot's name: two sentences share a
template exactly when they differ only in their slot fillers. The lab set's test of disjointness from
the training corpus compares these strings.

Examples
--------
>>> b = SentenceBuilder("demo/before")
>>> b.unit("DrillHole", 1); b.lit("Before you "); b.slot("VERB", "drill")
>>> b.sep(", ")
>>> b.unit("CleanSpot", 0); b.slot("VERB", "wipe"); b.lit(" "); b.slot("OBJ", "the spot")
>>> b.sep(".")
>>> s = b.build()
>>> s.text
'Before you drill, wipe the spot.'
>>> [(u.text, u.label, u.step) for u in s.units]
[('Before you drill', 'DrillHole', 1), ('wipe the spot', 'CleanSpot', 0)]
>>> s.pattern
'before you <VERB>, <VERB> <OBJ>.'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TypeVar

import numpy as np

from exeplan.vocabulary import OTHER

T = TypeVar("T")


def pick(rng: np.random.Generator, items: Sequence[T]) -> T:
    """One item of ``items``, uniformly (``rng.choice`` would turn tuples of strings into arrays)."""
    return items[int(rng.integers(len(items)))]


def pick_weighted(rng: np.random.Generator, items: Sequence[T], weights: Sequence[float]) -> T:
    """One item of ``items`` with probability proportional to ``weights``."""
    w = np.asarray(weights, dtype=float)
    return items[int(rng.choice(len(items), p=w / w.sum()))]


def chance(rng: np.random.Generator, p: float) -> bool:
    """True with probability ``p``."""
    return bool(rng.random() < p)


@dataclass(frozen=True, slots=True)
class Piece:
    """One piece of a sentence: its text, its unit (None between units) and its slot (None: framing)."""

    text: str
    unit: int | None
    slot: str | None = None


@dataclass(frozen=True, slots=True)
class Unit:
    """A clause of a sentence with its gold label and its position in the plan's execution order.

    ``step`` is the index of the sub-goal in the gold ``subgoals`` (execution order), -1 for Other.
    """

    text: str
    label: str
    step: int = -1


@dataclass(frozen=True, slots=True)
class Sentence:
    """A generated sentence: text, units (in text order), template id and normalised template."""

    text: str
    units: tuple[Unit, ...]
    template: str
    pattern: str
    pieces: tuple[Piece, ...] = field(default=(), compare=False, repr=False)

    def with_prefix(self, prefix: str, *, framing: bool = True) -> Sentence:
        """The sentence with ``prefix`` (a list marker, "- ") before it, outside every unit."""
        pat = prefix.lower() if framing else "<MARK>"
        return replace(self, text=prefix + self.text, pattern=pat + self.pattern,
                       pieces=(Piece(prefix, None), *self.pieces))

    def without_end(self) -> Sentence:
        """The sentence without its final punctuation (a worker who does not end with a period)."""
        text = self.text.rstrip(".!?")
        if not text or text == self.text:
            return self
        return replace(self, text=text, pattern=self.pattern.rstrip(".!?"))


class SentenceBuilder:
    """Assembles a :class:`Sentence` piece by piece (see the module docstring).

    Parameters
    ----------
    template : str
        The template id recorded with the sentence (e.g. ``"crowd/pair/before-you"``).
    """

    def __init__(self, template: str) -> None:
        self.template = template
        self.pieces: list[Piece] = []
        self.labels: list[tuple[str, int]] = []
        self._current: int | None = None

    def unit(self, label: str = OTHER, step: int = -1) -> None:
        """Start a new unit; the pieces that follow belong to it until :meth:`sep` or the next unit."""
        self.labels.append((label, step))
        self._current = len(self.labels) - 1

    def lit(self, text: str) -> None:
        """Literal framing in the current unit (kept verbatim in the normalised template)."""
        if text:
            self.pieces.append(Piece(text, self._current))

    def slot(self, name: str, text: str) -> None:
        """A slot filler in the current unit (replaced by ``<name>`` in the normalised template)."""
        if text:
            self.pieces.append(Piece(text, self._current, name))

    def sep(self, text: str) -> None:
        """Text between units (punctuation, list markers): it belongs to no unit."""
        self._current = None
        if text:
            self.pieces.append(Piece(text, None))

    @property
    def empty(self) -> bool:
        return not any(p.text.strip() for p in self.pieces)

    def build(self, *, capitalise: bool = True) -> Sentence:
        """The sentence; its first letter is upper case, or lower case if ``capitalise`` is False."""
        pieces = [p for p in self.pieces if p.text]
        for i, p in enumerate(pieces):
            stripped = p.text.lstrip()
            if stripped:
                lead = p.text[: len(p.text) - len(stripped)]
                first = stripped[0].upper() if capitalise or stripped.startswith("I ") else stripped[0].lower()
                pieces[i] = replace(p, text=lead + first + stripped[1:])
                break
        text = "".join(p.text for p in pieces).strip()
        units: list[Unit] = []
        for idx, (label, step) in enumerate(self.labels):
            chunk = "".join(p.text for p in pieces if p.unit == idx).strip()
            if chunk:
                units.append(Unit(chunk, label, step))
        pattern = "".join(f"<{p.slot}>" if p.slot else p.text.lower() for p in pieces)
        pattern = " ".join(pattern.split())
        return Sentence(text=text, units=tuple(units), template=self.template, pattern=pattern,
                        pieces=tuple(pieces))


# --- light misspellings -------------------------------------------------------------------------------

def misspell(word: str, rng: np.random.Generator) -> str:
    """A light typo of ``word``: two letters swapped, one dropped or one doubled.

    Words of three letters or fewer are left alone (a typo there changes the word).

    >>> import numpy as np
    >>> misspell("install", np.random.default_rng(3)) != "install"
    True
    """
    if len(word) <= 3 or not word.isalpha():
        return word
    i = int(rng.integers(1, len(word) - 1))
    kind = int(rng.integers(3))
    if kind == 0:
        return word[:i] + word[i + 1] + word[i] + word[i + 2:] if word[i] != word[i + 1] else word[:i] + word[i + 1:]
    if kind == 1:
        return word[:i] + word[i + 1:]
    return word[:i] + word[i] + word[i:]


def misspell_phrase(phrase: str, rng: np.random.Generator) -> str:
    """``phrase`` with one of its longer words misspelled."""
    ws = phrase.split(" ")
    long = [i for i, w in enumerate(ws) if len(w) > 3 and w.isalpha()]
    if not long:
        return phrase
    i = pick(rng, long)
    ws[i] = misspell(ws[i], rng)
    return " ".join(ws)
