"""Spelling normalisation of task words before parsing (the paper's word normalisation, extended).

Workers misspell the words that matter ("screew", "holle", "cleaninng", "a small hle"); a misspelt
keyword defeats the keyword features of the detector and the lexicon. A word is corrected only when

- it is not an English word (:func:`english_words`: the word-frequency list of ``pyspellchecker``, words
  used at least once in a million; rarer ones, "hoe" or "sot" beside a task word, are more likely
  typos), and
- it is close to one single-word expression of the lexicon's sub-goal, tool, spot or requirement
  categories, to a thing of the workcell (:data:`~exeplan.vocabulary.WORKCELL_NOUNS`: "suurface") or to a
  word of execution order (:data:`~exeplan.vocabulary.ORDER_WORDS`: "befor", "frist"):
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
from functools import cache, cached_property, lru_cache

from exeplan.vocabulary import LEXICON, ORDER_WORDS, WORKCELL_NOUNS, Lexicon, words

_WORD = re.compile(r"[A-Za-z]+")
_CATEGORIES = ("subgoal", "tool", "spot", "req")
#: Corrected words a corrector keeps (:meth:`SpellingNormaliser.__call__`).
MEMO_SIZE = 1 << 14
#: The least ``difflib`` similarity of a misspelling to the word it stands for.
CUTOFF = 0.85


@lru_cache(maxsize=1 << 15)
def closest(word: str, targets: tuple[str, ...], cutoff: float = CUTOFF) -> str | None:
    """The one fuzzy matcher of the language path: the target ``word`` misspells, or None.

    With the same first letter: for a word of four letters or more, the same letters with two swapped
    ("drlil"), else the closest by ``difflib`` ratio >= ``cutoff``, else, for five letters or more, the one
    target with one letter replaced when only one fits ("sweap"); for a word of three letters, the one
    four-letter target with a letter dropped ("hle"). The normaliser corrects words with it
    (:class:`SpellingNormaliser`), and the MES extractor and the knowledge base read stated values with it.

    >>> closest("screew", ("screw", "sweep")), closest("sweap", ("screw", "sweep")), closest("hle", ("hole",))
    ('screw', 'sweep', 'hole')
    >>> closest("brush", ("broom",)) is None
    True
    """
    low = word.lower()
    if len(low) < 3:
        return None
    if len(low) == 3:
        # Too short for a similarity ratio: only a dropped letter (not the first), and only when one word fits.
        fits = {t for t in targets if len(t) == 4 and t[0] == low[0]
                and any(t[:k] + t[k + 1:] == low for k in range(1, 4))}
        return fits.pop() if len(fits) == 1 else None
    # Two letters swapped keep every letter: accept those even below the cutoff.
    swapped = [t for t in targets if len(t) == len(low) and t[0] == low[0] and sorted(t) == sorted(low)]
    if swapped:
        return swapped[0]
    near = [t for t in difflib.get_close_matches(low, list(targets), n=3, cutoff=cutoff) if t[0] == low[0]]
    if near:
        return near[0]
    if len(low) >= 5:  # a ratio of 0.8 is below the cutoff for five letters
        fits = [t for t in targets if len(t) == len(low) and t[0] == low[0]
                and sum(a != b for a, b in zip(t, low, strict=True)) == 1]
        if len(fits) == 1:
            return fits[0]
    return None


#: Common words close to a task word that are no misspelling of it ("drilled", "corner", "their").
_NOT_MISSPELLINGS = frozenset({
    "drilled", "drills", "driller", "screws", "screwed", "centered", "centred", "centring", "centering", "cleaner",
    "brushed", "cloths", "brushes",
    "clothes", "clean", "close", "closer", "below", "rights", "slower", "slowest", "bright", "lights", "corner",
    "center", "entire", "enter", "after", "later", "rather", "other", "others", "tools", "brushing", "there",
    "where", "their", "these"})


@cache
def known_words(lexicon: Lexicon = LEXICON) -> frozenset[str]:
    """The words no fuzzy match replaces: every word of every expression of ``lexicon``, and common words close
    to task words (:data:`_NOT_MISSPELLINGS`)."""
    out = {w for cat in lexicon.categories for v in lexicon.values(cat) for e in lexicon.expressions(cat, v)
           for w in words(e)}
    return frozenset(out | _NOT_MISSPELLINGS)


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
    cutoff: float = CUTOFF

    @cached_property
    def targets(self) -> list[str]:
        out: set[str] = set()
        for cat in _CATEGORIES:
            if cat not in self.lexicon.categories:
                continue
            for v in self.lexicon.values(cat):
                for e in self.lexicon.expressions(cat, v):
                    out.update(w for w in words(e) if len(w) >= 4 and w.isalpha())
        out.update(w for w in WORKCELL_NOUNS | ORDER_WORDS if len(w) >= 4)
        return sorted(out)

    @cached_property
    def _targets(self) -> tuple[str, ...]:
        return tuple(self.targets)

    def correct(self, word: str) -> str:
        """The correction of one word (itself when none applies): :func:`closest` among :attr:`targets`."""
        low = word.lower()
        if len(low) < 3 or low in self.targets or low in _NOT_MISSPELLINGS or self.known(low):
            return word  # (a common word close to a task word: "centered on the spot" names no centre)
        best = closest(low, self._targets, self.cutoff)
        if best is None:
            return word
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
