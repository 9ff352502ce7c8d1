"""Spelling normalisation of task words before parsing (the paper's word normalisation, extended).

Workers misspell the words that matter ("screew", "holle", "cleaninng"); a misspelt keyword defeats the
keyword features of the detector and the lexicon. A word is corrected only when

- it is not an English word the parser's vocabulary knows (spaCy's string store), and
- it is close (``difflib`` ratio >= ``cutoff``, 0.85, or the same letters with two swapped; same
  first letter; at least 4 letters) to one
  single-word expression of the lexicon's sub-goal, tool, spot or requirement categories,

and it is replaced by that expression, keeping its capitalisation. Known words are never touched
("whole" stays "whole", though it is close to "hole").

Examples
--------
>>> norm = SpellingNormaliser(known=lambda w: w in {"a", "the", "put", "in", "whole"})
>>> norm("Put the screew in the holle")
'Put the screw in the hole'
>>> norm("the whole")
'the whole'
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

from exeplan.vocabulary import LEXICON, Lexicon, words

_WORD = re.compile(r"[A-Za-z]+")
_CATEGORIES = ("subgoal", "tool", "spot", "req")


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
        return sorted(out)

    def correct(self, word: str) -> str:
        """The correction of one word (itself when none applies)."""
        low = word.lower()
        if len(low) < 4 or low in self.targets or self.known(low):
            return word
        # Two letters swapped ("drlil") keep every letter: accept those even below the cutoff.
        swapped = [t for t in self.targets if len(t) == len(low) and sorted(t) == sorted(low) and t[0] == low[0]]
        cands = swapped or [t for t in difflib.get_close_matches(low, self.targets, n=3, cutoff=self.cutoff)
                            if t[0] == low[0]]
        if not cands:
            return word
        best = cands[0]
        return best.capitalize() if word[:1].isupper() else best

    def __call__(self, text: str) -> str:
        return _WORD.sub(lambda m: self.correct(m.group(0)), text)


def spacy_vocabulary() -> Callable[[str], bool]:
    """``known(word)`` from the English model's string store (the words the parser has seen)."""
    from exeplan.annotation.parsing import load_model

    strings = load_model().vocab.strings
    return lambda w: w in strings
