"""Spelling normalisation of task words before parsing (the paper's word normalisation, extended).

Workers misspell the words that matter ("screew", "holle", "cleaninng", "a small hle"); a misspelt
keyword defeats the keyword features of the detector and the lexicon. A word is corrected only when

- it is not an English word (:func:`english_words`: the word-frequency list of ``pyspellchecker``, words
  used at least once in a million; rarer ones, "hoe" or "sot" beside a task word, are more likely
  typos), and
- it is close to one single-word expression of the lexicon's sub-goal, tool, spot or requirement
  categories, or to a thing of the workcell (:data:`~exeplan.vocabulary.WORKCELL_NOUNS`: "suurface"):
  ``difflib`` ratio >= ``cutoff`` (0.85), or the same letters with two swapped, or, for a word of five
  letters or more, one letter replaced when only one expression fits ("sweap", "scraw"), or, for a
  word of three letters, a four-letter expression with one letter dropped ("hle", "sot", "wie"); with
  the same first letter,

and it is replaced by that expression, keeping its capitalisation. Known words are never touched
("whole" stays "whole", though it is close to "hole").

Examples
--------
>>> norm = SpellingNormaliser(known=lambda w: w in {"a", "the", "put", "in", "whole", "small"})
>>> norm("Put the screew in the holle")
'Put the screw in the hole'
>>> norm("a small hle")
'a small hole'
>>> norm("sweap it")
'sweep it'
>>> norm("the whole")
'the whole'
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

from exeplan.vocabulary import LEXICON, WORKCELL_NOUNS, Lexicon, words

_WORD = re.compile(r"[A-Za-z]+")
_CATEGORIES = ("subgoal", "tool", "spot", "req")
#: Corrected words a corrector keeps (:meth:`SpellingNormaliser.__call__`).
MEMO_SIZE = 1 << 14


@dataclass
class SpellingNormaliser:
    """Corrects misspelt task words (module docstring).

    Parameters
    ----------
    known : callable
        ``known(word) -> bool`` for lower-cased English words that must stay as they are.
    lexicon : Lexicon
        Where the task words come from.
    cutoff : float
        The least ``difflib`` similarity of a correction.
    """

    known: Callable[[str], bool]
    lexicon: Lexicon = field(default=LEXICON)
    cutoff: float = 0.85

    @cached_property
    def targets(self) -> list[str]:
        out: set[str] = set()
        for cat in _CATEGORIES:
            if cat not in self.lexicon.categories:
                continue
            for v in self.lexicon.values(cat):
                for e in self.lexicon.expressions(cat, v):
                    out.update(w for w in words(e) if len(w) >= 4 and w.isalpha())
        out.update(w for w in WORKCELL_NOUNS if len(w) >= 4)
        return sorted(out)

    @cached_property
    def _dropped_letter(self) -> dict[str, list[str]]:
        """Three-letter spellings of the four-letter targets with one letter (not the first) dropped."""
        out: dict[str, list[str]] = {}
        for t in self.targets:
            if len(t) == 4:
                for k in range(1, 4):
                    out.setdefault(t[:k] + t[k + 1:], []).append(t)
        return out

    def _one_replaced(self, low: str) -> list[str]:
        """The one target of five letters or more that ``low`` spells with one letter (not the first) replaced
        ("sweap": sweep), if exactly one fits; a ratio of 0.8 is below the cutoff for five letters."""
        if len(low) < 5:
            return []
        fits = [t for t in self.targets if len(t) == len(low) and t[0] == low[0]
                and sum(a != b for a, b in zip(t, low, strict=True)) == 1]
        return fits if len(fits) == 1 else []

    def correct(self, word: str) -> str:
        """The correction of one word (itself when none applies)."""
        low = word.lower()
        if len(low) < 3 or low in self.targets or self.known(low):
            return word
        if len(low) == 3:
            # Too short for a similarity ratio: only a dropped letter, and only when one word fits.
            cands = sorted(set(self._dropped_letter.get(low, ())))
            cands = cands if len(cands) == 1 else []
        else:
            # Two letters swapped ("drlil") keep every letter: accept those even below the cutoff.
            swapped = [t for t in self.targets if len(t) == len(low) and sorted(t) == sorted(low) and t[0] == low[0]]
            cands = swapped or [t for t in difflib.get_close_matches(low, self.targets, n=3, cutoff=self.cutoff)
                                if t[0] == low[0]] or self._one_replaced(low)
        if not cands:
            return word
        best = cands[0]
        return best.capitalize() if word[:1].isupper() else best

    @cached_property
    def _corrections(self) -> dict[str, str]:
        """Words already corrected (:meth:`correct` is a pure function of the word): a text's words mostly
        repeat the texts' before it. Bounded: emptied when full."""
        return {}

    def __call__(self, text: str) -> str:
        memo = self._corrections
        if len(memo) >= MEMO_SIZE:
            memo.clear()

        def fix(m: re.Match[str]) -> str:
            word = m.group(0)
            hit = memo.get(word)
            if hit is None:
                hit = memo[word] = self.correct(word)
            return hit

        return _WORD.sub(fix, text)


#: The least frequency (share of running words) of a word that is never corrected.
MIN_FREQUENCY = 1e-6


def english_words(min_frequency: float = MIN_FREQUENCY) -> Callable[[str], bool]:
    """``known(word)``: whether a lower-cased word is English, used at least ``min_frequency`` of the
    time in ``pyspellchecker``'s English word-frequency list (shipped with the package: nothing is
    fetched). Not spaCy's string store: it holds the training corpus's tokens, typos ("hle") included.
    """
    from spellchecker import SpellChecker

    checker = SpellChecker(language="en", distance=1)
    return lambda w: checker.word_usage_frequency(w) >= min_frequency
