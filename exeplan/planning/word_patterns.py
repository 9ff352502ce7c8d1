"""Word patterns: the phrase matcher the language path's small pattern files share.

A pattern file (``patterns/conditions.json``, ``patterns/states.json``) holds spaCy ``Matcher`` patterns over a
clause's lower-cased words (:func:`exeplan.vocabulary.words`: the same tokens the lexicon matches), each with
sentences it must match (``examples``) and must not (``counterexamples``); the tests run them all. Matching needs
no parse: a ``Doc`` is made from the words alone.

Examples
--------
>>> from exeplan.planning.conditions import PATTERNS
>>> [p["name"] for p in WordPatterns(PATTERNS).matches("if it is dirty, make sure to wipe it")]
['a condition', 'a check']
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Collection, Mapping, Sequence
from functools import cache, cached_property, lru_cache
from pathlib import Path
from typing import Any

from exeplan.vocabulary import words

#: Words and the other characters but spaces, one token each (a file's ``"tokens": "words and marks"``).
_WORDS_AND_MARKS = re.compile(r"\w+|[^\w\s]")


@cache
def blank_english() -> Any:
    """The one blank English pipeline (tokenizer and vocabulary, no model) the language path's matchers and the
    normaliser share: made once, since making one costs about a tenth of a second."""
    import spacy

    return spacy.blank("en")


def expand(node: Any, table: Mapping[str, list[str]]) -> Any:
    """A pattern with its placeholders (strings such as ``"$STEP"`` that are keys of ``table``) replaced by the
    word lists they stand for; a placeholder inside a list of words joins its words to the list.

    >>> expand([{"LOWER": {"IN": "$X"}}, {"LOWER": "for"}], {"$X": ["a", "b"]})
    [{'LOWER': {'IN': ['a', 'b']}}, {'LOWER': 'for'}]
    >>> expand({"IN": ["c", "$X"]}, {"$X": ["a", "b"]})
    {'IN': ['c', 'a', 'b']}
    """
    if isinstance(node, str) and node in table:
        return table[node]
    if isinstance(node, dict):
        return {k: expand(v, table) for k, v in node.items()}
    if isinstance(node, list):
        out: list[Any] = []
        for v in node:
            if isinstance(v, str) and v in table:
                out.extend(table[v])
            else:
                out.append(expand(v, table))
        return out
    return node


def required_words(pattern: Sequence[Mapping[str, Any]]) -> tuple[frozenset[str], ...]:
    """The word sets of ``pattern`` (expanded) a text must meet, each, for it to match: those of its tokens that
    are neither optional nor repeated and are given by ``LOWER`` words.

    >>> [sorted(w) for w in required_words([{"LOWER": "no", "OP": "?"}, {"LOWER": {"IN": ["need", "reason"]}},
    ...                                     {"LOWER": {"REGEX": "^to"}}, {"LOWER": "do"}])]
    [['need', 'reason'], ['do']]
    """
    out = []
    for token in pattern:
        lower = token.get("LOWER")
        if token.get("OP") not in (None, "+"):  # optional, repeated, negated or counted: not required
            continue
        if isinstance(lower, str):
            out.append(frozenset({lower}))
        elif isinstance(lower, Mapping) and set(lower) == {"IN"}:
            out.append(frozenset(lower["IN"]))
    return tuple(out)


class WordPatterns:
    """The patterns of one file and a matcher over them.

    Parameters
    ----------
    path : Path
        A JSON file ``{"about": ..., "patterns": [{"name", "pattern", "examples", "counterexamples", ...}]}``,
        optionally with ``"tables"``: word lists its patterns' placeholders stand for (:attr:`tables`).
    placeholders : callable, optional
        Gives the word lists that placeholders in the patterns stand for (``"$TOOL"``:
        :func:`exeplan.planning.step_patterns.placeholders`); None: the patterns have none.
    """

    def __init__(self, path: Path, placeholders: Callable[[], Mapping[str, list[str]]] | None = None) -> None:
        self.path = path
        self.placeholders = placeholders

    @cached_property
    def _data(self) -> dict[str, Any]:
        return json.loads(self.path.read_text(encoding="utf-8"))

    @cached_property
    def tables(self) -> dict[str, frozenset[str]]:
        """The file's own word lists (``"tables": {"$GAP": [...]}``): placeholders of its patterns, and word sets
        its module reads as they are (lemmas, say)."""
        return {k: frozenset(v) for k, v in self._data.get("tables", {}).items()}

    def tokens(self, text: str) -> list[str]:
        """The tokens the file's patterns match: the text's words (:func:`exeplan.vocabulary.words`), or, in a file
        with ``"tokens": "words and marks"``, its runs of word characters (letters, digits, "_") and each other
        character but a space (a cue phrase does not run across a comma: "clean before, it's clean" says no
        "before it").

        >>> from exeplan.planning.disambiguation import CUES, NEGATION
        >>> NEGATION.tokens("Before, it's done"), CUES.tokens("Before, it's done")
        (['before', 'it', 's', 'done'], ['before', ',', 'it', "'", 's', 'done'])
        """
        if self._data.get("tokens") == "words and marks":
            return _WORDS_AND_MARKS.findall(text.lower().replace("’", "'"))
        return words(text)

    @cached_property
    def patterns(self) -> tuple[dict[str, Any], ...]:
        raw = self._data["patterns"]
        # The file's own tables, then the callable's (which win on a clash).
        table = {**self._data.get("tables", {}), **(self.placeholders() if self.placeholders is not None else {})}
        if not table:
            return tuple(raw)
        return tuple({**p, "pattern": expand(p["pattern"], table)} for p in raw)

    @cached_property
    def _matcher(self) -> tuple[Any, Any]:
        from spacy.matcher import Matcher

        vocab = blank_english().vocab
        matcher = Matcher(vocab)
        for k, p in enumerate(self.patterns):
            matcher.add(str(k), [p["pattern"]])
        return vocab, matcher

    def _may_match(self, toks: Sequence[str]) -> bool:
        """False when no pattern can match these words (one of its required words missing: :meth:`candidates`),
        so the matcher, which would find nothing, is not run."""
        return bool(self.candidates(toks))

    def warm(self) -> None:
        """Build the matcher now (it is otherwise built by the first match)."""
        self._matcher  # noqa: B018 - the cached property, computed
        self._index  # noqa: B018

    def matches(self, text: str) -> list[dict[str, Any]]:
        """The patterns that match ``text`` (each once, in file order)."""
        return [self.patterns[k] for k in self._matched(text)]

    def match_one(self, pattern: dict[str, Any], text: str) -> bool:
        """Whether the single ``pattern`` matches ``text`` (the tests' check of each pattern's examples)."""
        return any(self.patterns[k] is pattern for k in self._matched(text))

    def spans(self, text: str | Sequence[str]) -> list[tuple[dict[str, Any], int, int]]:
        """``(pattern, start, end)`` of every match, over the text's words (:func:`exeplan.vocabulary.words`), or
        over the given words (their indices, as the lexicon's)."""
        from spacy.tokens import Doc

        toks = self.tokens(text) if isinstance(text, str) else list(text)
        if not toks or not self._may_match(toks):
            return []
        vocab, matcher = self._matcher
        return [(self.patterns[int(vocab.strings[key])], start, end)
                for key, start, end in matcher(Doc(vocab, words=toks))]

    @cached_property
    def _required(self) -> tuple[tuple[frozenset[str], ...], ...]:
        return tuple(required_words(p["pattern"]) for p in self.patterns)

    @cached_property
    def _index(self) -> tuple[dict[str, tuple[int, ...]], tuple[int, ...]]:
        """Word -> the patterns whose first required word set holds it; and the patterns with none."""
        index: dict[str, list[int]] = {}
        free = []
        for k, required in enumerate(self._required):
            if not required:
                free.append(k)
            for w in (required[0] if required else ()):
                index.setdefault(w, []).append(k)
        return {w: tuple(ks) for w, ks in index.items()}, tuple(free)

    def candidates(self, toks: Sequence[str], which: Collection[int] | None = None) -> list[int]:
        """The indices of the patterns (of ``which``, default all) that may match the tokens ``toks``: those whose
        required words (:func:`required_words`) they hold."""
        here = set(toks)
        index, free = self._index
        found = set(free).union(*(index.get(w, ()) for w in here))
        required = self._required
        return sorted(k for k in found if (which is None or k in which)
                      and all(not ws.isdisjoint(here) for ws in required[k][1:]))

    @lru_cache(maxsize=1 << 10)  # noqa: B019 - one instance per pattern file, for the process's life
    def _matcher_of(self, which: frozenset[int]) -> Any:
        from spacy.matcher import Matcher

        matcher = Matcher(self._matcher[0])
        for k in which:
            matcher.add(str(k), [self.patterns[k]["pattern"]])
        return matcher

    def spans_of(self, toks: Sequence[str], which: Collection[int]) -> list[tuple[dict[str, Any], int, int]]:
        """``(pattern, start, end)`` of every match of the patterns numbered ``which`` (their indices in
        :attr:`patterns`) over the tokens ``toks``, by a matcher of those patterns alone (one per set of
        patterns, kept): for a caller that knows most patterns cannot match (:meth:`candidates`), since a
        matcher's cost grows with its patterns."""
        from spacy.tokens import Doc

        if not toks or not which:
            return []
        vocab = self._matcher[0]
        matcher = self._matcher_of(frozenset(which))
        return [(self.patterns[int(vocab.strings[key])], start, end)
                for key, start, end in matcher(Doc(vocab, words=list(toks)))]

    def tail(self, text: str) -> str | None:
        """The text's words from the first match on ("so that should be sorted first"), else None."""
        from spacy.tokens import Doc

        toks = self.tokens(text)
        if not toks or not self._may_match(toks):
            return None
        vocab, matcher = self._matcher
        starts = [start for _, start, _ in matcher(Doc(vocab, words=toks))]
        return " ".join(toks[min(starts):]) if starts else None

    @lru_cache(maxsize=1 << 16)  # noqa: B019 - one instance per pattern file, for the process's life
    def _matched(self, text: str) -> tuple[int, ...]:
        from spacy.tokens import Doc

        toks = self.tokens(text)
        if not toks or not self._may_match(toks):
            return ()
        vocab, matcher = self._matcher
        return tuple(sorted({int(vocab.strings[key]) for key, _, _ in matcher(Doc(vocab, words=toks))}))


__all__ = ["WordPatterns", "blank_english", "expand", "required_words"]
