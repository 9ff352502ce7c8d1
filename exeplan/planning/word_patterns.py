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
from collections.abc import Callable, Mapping, Sequence
from functools import cache, cached_property, lru_cache
from pathlib import Path
from typing import Any

from exeplan.vocabulary import words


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


class WordPatterns:
    """The patterns of one file and a matcher over them.

    Parameters
    ----------
    path : Path
        A JSON file ``{"about": ..., "patterns": [{"name", "pattern", "examples", "counterexamples", ...}]}``.
    placeholders : callable, optional
        Gives the word lists that placeholders in the patterns stand for (``"$TOOL"``:
        :func:`exeplan.planning.step_patterns.placeholders`); None: the patterns have none.
    """

    def __init__(self, path: Path, placeholders: Callable[[], Mapping[str, list[str]]] | None = None) -> None:
        self.path = path
        self.placeholders = placeholders

    @cached_property
    def patterns(self) -> tuple[dict[str, Any], ...]:
        raw = json.loads(self.path.read_text(encoding="utf-8"))["patterns"]
        if self.placeholders is None:
            return tuple(raw)
        table = self.placeholders()
        return tuple({**p, "pattern": expand(p["pattern"], table)} for p in raw)

    @cached_property
    def _matcher(self) -> tuple[Any, Any]:
        from spacy.matcher import Matcher

        vocab = blank_english().vocab
        matcher = Matcher(vocab)
        for k, p in enumerate(self.patterns):
            matcher.add(str(k), [p["pattern"]])
        return vocab, matcher

    @cached_property
    def _required(self) -> tuple[dict[str, list[int]], tuple[tuple[frozenset[str], ...], ...]] | None:
        """Per pattern, the word sets of its tokens that must be there (no ``OP``, or ``"+"``) and name their
        ``LOWER`` words, smallest first: a text matched by the pattern has a word of each. With an index: word
        -> the patterns whose smallest set holds it. None when a pattern has no such token (then the matcher
        always runs)."""
        required = []
        for p in self.patterns:
            sets = []
            for spec in p["pattern"]:
                value = spec.get("LOWER") if spec.get("OP") in (None, "+") else None
                if isinstance(value, dict) and set(value) == {"IN"}:
                    value = value["IN"]
                if isinstance(value, str):
                    value = [value]
                if isinstance(value, list) and all(isinstance(v, str) for v in value):
                    sets.append(frozenset(value))
            if not sets:
                return None
            required.append(tuple(sorted(set(sets), key=lambda ws: (len(ws), sorted(ws)))))
        index: dict[str, list[int]] = {}
        for k, sets in enumerate(required):
            for w in sets[0]:
                index.setdefault(w, []).append(k)
        return index, tuple(required)

    def _may_match(self, toks: Sequence[str]) -> bool:
        """False when no pattern can match these words (one of its required words missing: :attr:`_required`),
        so the matcher, which would find nothing, is not run."""
        if self._required is None:
            return True
        index, required = self._required
        have = {t.lower() for t in toks}
        candidates = {k for w in have for k in index.get(w, ())}
        return any(all(not have.isdisjoint(ws) for ws in required[k][1:]) for k in candidates)

    def warm(self) -> None:
        """Build the matcher now (it is otherwise built by the first match)."""
        self._matcher  # noqa: B018 - the cached property, computed
        self._required  # noqa: B018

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

        toks = words(text) if isinstance(text, str) else list(text)
        if not toks or not self._may_match(toks):
            return []
        vocab, matcher = self._matcher
        return [(self.patterns[int(vocab.strings[key])], start, end)
                for key, start, end in matcher(Doc(vocab, words=toks))]

    def tail(self, text: str) -> str | None:
        """The text's words from the first match on ("so that should be sorted first"), else None."""
        from spacy.tokens import Doc

        toks = words(text)
        if not toks or not self._may_match(toks):
            return None
        vocab, matcher = self._matcher
        starts = [start for _, start, _ in matcher(Doc(vocab, words=toks))]
        return " ".join(toks[min(starts):]) if starts else None

    @lru_cache(maxsize=1 << 16)  # noqa: B019 - one instance per pattern file, for the process's life
    def _matched(self, text: str) -> tuple[int, ...]:
        from spacy.tokens import Doc

        toks = words(text)
        if not toks or not self._may_match(toks):
            return ()
        vocab, matcher = self._matcher
        return tuple(sorted({int(vocab.strings[key]) for key, _, _ in matcher(Doc(vocab, words=toks))}))


__all__ = ["WordPatterns", "blank_english", "expand"]
