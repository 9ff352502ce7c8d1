"""The normaliser: the first component of the language path, before the one parse.

People type shorthand ("drill BR n screw in w/ driver pls"), arrows and plus signs for order ("wipe -> drill"),
and a speech recognizer writes fillers and homophones ("um drill a whole in the bottom write"). The parser and
the lexicon know none of these, so they are rewritten first, token by token, by the rules of
``patterns/normalise.json``: a table of token sequences and what they stand for, with the contexts a rewrite
needs (a previous or next token), and for every rule texts it must change and texts it must leave alone. The
tokens are spaCy's (a blank English tokenizer: no model, no parse). Misspelt task words are then corrected by
:class:`~exeplan.planning.spelling.SpellingNormaliser` with the one fuzzy matcher of the language path
(:func:`~exeplan.planning.spelling.closest`, which the MES extractor and the knowledge base read misspelt values
with too).

Examples
--------
>>> norm = Normaliser(spelling=None)
>>> norm("drill BR n screw in w/ driver pls")
'drill bottom right and screw in with driver please'
>>> norm("um wipe ctr -> drill a whole")
'wipe center, then drill a hole'
>>> norm("clean the whole spot")
'clean the whole spot'
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

PATTERNS = Path(__file__).resolve().parent / "patterns" / "normalise.json"

#: Context words with a meaning of their own: a text's or sentence's edge, and any alphabetic word.
END, WORD = "END", "WORD"
_SENTENCE_END = frozenset({".", "!", "?", "\n", ";"})
#: Normalised texts a normaliser keeps: enough for a batch of
#: ``Planner.plan_many``, a bound on a long-lived planner's memory.
MEMO_SIZE = 4096


@dataclass(frozen=True, slots=True)
class Rewrite:
    """One rule of the table: ``tokens`` stand for ``to`` (see ``patterns/normalise.json``)."""

    name: str
    tokens: tuple[str, ...]
    to: str
    case: bool = False
    after: frozenset[str] = frozenset()
    before: frozenset[str] = frozenset()
    not_before: frozenset[str] = frozenset()
    not_after: frozenset[str] = frozenset()  # "sweep w/ br": "br" is the brush there, not the bottom right
    spaced: bool = False  # only with a space on both sides ("dusty - clean it", not "upper-right")
    examples: tuple[str, ...] = ()
    counterexamples: tuple[str, ...] = ()

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Rewrite:
        return cls(name=d["name"], tokens=tuple(d["tokens"]), to=d["to"], case=bool(d.get("case")),
                   after=frozenset(d.get("after", ())), before=frozenset(d.get("before", ())),
                   not_before=frozenset(d.get("not_before", ())), not_after=frozenset(d.get("not_after", ())),
                   spaced=bool(d.get("spaced")),
                   examples=tuple(d.get("examples", ())),
                   counterexamples=tuple(d.get("counterexamples", ())))

    def matches(self, words: Sequence[str], i: int, spaces: Sequence[bool] | None = None) -> bool:
        """Whether the rule matches the tokens ``words`` at ``i`` (its tokens and its context); ``spaces``
        says which tokens a space follows (a ``spaced`` rule needs one before and after its tokens)."""
        n = len(self.tokens)
        got = words[i:i + n]
        if len(got) < n or any((w if self.case else w.lower()) != t for w, t in zip(got, self.tokens, strict=True)):
            return False
        if self.spaced and not (spaces is not None and i > 0 and spaces[i - 1] and spaces[i + n - 1]):
            return False
        prev = words[i - 1] if i > 0 else None
        nxt = words[i + n] if i + n < len(words) else None
        if self.after and not _fits(prev, self.after):
            return False
        if self.not_after and prev is not None and prev.lower() in self.not_after:
            return False
        if self.before and not _fits(nxt, self.before):
            return False
        return not (self.not_before and nxt is not None and nxt.lower() in self.not_before)


def _fits(word: str | None, allowed: frozenset[str]) -> bool:
    if word is None or word.strip() == "" or word in _SENTENCE_END:
        return END in allowed
    return word.lower() in allowed or (WORD in allowed and word.isalpha())


@cache
def load_rules(path: Path = PATTERNS) -> tuple[Rewrite, ...]:
    """The rewrites of a pattern file, longest token sequences first (so "->" wins over "-")."""
    rules = [Rewrite.from_json(r) for r in json.loads(path.read_text(encoding="utf-8"))["rules"]]
    return tuple(sorted(rules, key=lambda r: -len(r.tokens)))


@cache
def _tokenizer() -> Any:
    from exeplan.planning.word_patterns import blank_english

    return blank_english().tokenizer


@dataclass
class Normaliser:
    """Rewrites shorthand, order signs, fillers and homophones, then corrects misspelt task words.

    Parameters
    ----------
    rules : sequence of Rewrite
        The rewrites (default: ``patterns/normalise.json``).
    spelling : callable or None
        The misspelling corrector run after the rewrites (``None``: none).
    """

    rules: Sequence[Rewrite] = field(default_factory=load_rules)
    spelling: Callable[[str], str] | None = None
    breaks: Callable[[str], str] | None = None

    def __post_init__(self) -> None:
        # The rules by their first token (lower-cased), longest first: a token is checked against its own.
        self._by_first: dict[str, list[Rewrite]] = {}
        for r in self.rules:
            self._by_first.setdefault(r.tokens[0].lower(), []).append(r)
        # Texts already normalised (a pure function of the text): the planner reads each text twice, for the
        # parse and for the interpretation. Bounded: emptied when full.
        self._memo: dict[str, str] = {}

    def rewrite(self, text: str) -> str:
        """The text with the table's rewrites applied (no spelling correction)."""
        doc = _tokenizer()(text)
        words = [t.text for t in doc]
        spaces = [bool(t.whitespace_) for t in doc]
        out: list[str] = []
        i = 0
        while i < len(doc):
            candidates = self._by_first.get(words[i].lower(), ())
            rule = next((r for r in candidates if r.matches(words, i, spaces)), None)
            if rule is None:
                out.append(doc[i].text_with_ws)
                i += 1
                continue
            end = i + len(rule.tokens)
            if not rule.to and end < len(doc) and doc[end].text == ",":  # "um, drill": the filler's comma too
                end += 1
            last = doc[end - 1]
            if rule.to[:1] in {",", ".", ";"} and out:  # "wipe -> drill": no space before the comma
                out[-1] = out[-1].rstrip()
            if rule.to:
                to = rule.to
                opening = i == 0 or words[i - 1] in _SENTENCE_END
                if opening and doc[i].text[:1].isupper() and to[:1].isalpha():  # "Dont drill" -> "Don't drill"
                    to = to[0].upper() + to[1:]
                out.append(to + last.whitespace_)
            elif out and not last.whitespace_:
                out[-1] = out[-1].rstrip()
            i = end
        return "".join(out).strip()

    def __call__(self, text: str) -> str:
        hit = self._memo.get(text)
        if hit is not None:
            return hit
        fixed = self.rewrite(text)
        if self.breaks is not None:
            fixed = self.breaks(fixed)
        fixed = self.spelling(fixed) if self.spelling is not None else fixed
        if len(self._memo) >= MEMO_SIZE:
            self._memo.clear()
        self._memo[text] = fixed
        return fixed


BREAKS = Path(__file__).resolve().parent / "patterns" / "breaks.json"
_MARKS = frozenset({".", ",", ";", ":", "!", "?", "-", "(", ")"})
#: Who puts back the clause breaks (:class:`ClauseBreaks`); the planner's default is the first.
BREAK_MODES = ("rules", "model", "both")


@dataclass(frozen=True)
class ClauseBreaks:
    """Puts back the clause breaks a speech recognizer leaves out (``patterns/breaks.json``): in a text with
    almost no punctuation, a period before a negated order and a comma before the next step after an object
    ("clean it drill it screw it in" -> "clean it, drill it, screw it in"), so that the parser and the clause
    cutter see the clauses a reader hears.

    ``mode`` chooses who decides: the table's rules (``"rules"``), the model learned from the simulated
    crowd's clause units (``"model"``, :func:`~exeplan.planning.clause_breaks.crowd_model`), or the rules and
    then the model where the rules put no break (``"both"``).

    >>> ClauseBreaks.load()("upper right clean it drill it don't drill the center")
    "upper right, clean it, drill it. don't drill the center"
    """

    rules: tuple[dict[str, Any], ...]
    words_per_mark: int
    mode: str = "rules"

    def __post_init__(self) -> None:
        if self.mode not in BREAK_MODES:
            raise ValueError(f"clause break mode must be one of {', '.join(BREAK_MODES)}, not {self.mode!r}")

    @classmethod
    @cache
    def load(cls, path: Path = BREAKS, mode: str = "rules") -> ClauseBreaks:
        from exeplan.planning.step_patterns import placeholders

        data = json.loads(path.read_text(encoding="utf-8"))
        table = placeholders()

        def sequences(seqs: list[list[str]]) -> frozenset[tuple[str, ...]]:  # "$STEP_BASE": each of its words
            return frozenset((w,) for seq in seqs if seq[0] in table for w in table[seq[0]]) | frozenset(
                tuple(seq) for seq in seqs if seq[0] not in table)

        def context(ws: list[str]) -> list[str]:  # "$STEP_BASE" in 'after': each of its words
            return [x for w in ws for x in table.get(w, [w])]

        rules = tuple({**r, "tokens": sequences(r["tokens"]),
                       **{k: context(r[k]) for k in ("after", "not_after") if k in r}} for r in data["rules"])
        return cls(rules=rules, words_per_mark=int(data["words_per_mark"]), mode=mode)

    def _fires(self, rule: dict[str, Any], words: Sequence[str], i: int) -> bool:
        """Whether ``rule`` puts a break before token ``i``."""
        prev = words[i - 1].lower() if i > 0 else "END"
        prev = "END" if prev in _MARKS else prev
        if prev in rule.get("not_after", ()) or ("after" in rule and prev not in rule["after"]):
            return False
        if i > 1 and words[i - 2].lower() in rule.get("not_two_after", ()):
            return False
        return any(tuple(w.lower() for w in words[i:i + len(seq)]) == seq for seq in rule["tokens"])

    def __call__(self, text: str) -> str:
        doc = _tokenizer()(text)
        words = [t.text for t in doc]
        alpha = sum(w.isalpha() for w in words)
        if sum(w in _MARKS for w in words) * self.words_per_mark >= max(alpha, 1):
            return text  # punctuated enough: the writer's own breaks stand
        if self.mode == "model":
            return self._model()(text)
        text = self._by_rules(doc, words)
        return self._model()(text) if self.mode == "both" else text

    @staticmethod
    def _model() -> Callable[[str], str]:
        from exeplan.planning.clause_breaks import crowd_model

        return crowd_model().breaks

    def _by_rules(self, doc: Any, words: Sequence[str]) -> str:
        out: list[str] = []
        for i, tok in enumerate(doc):
            mark = next((r["insert"] for r in self.rules if self._fires(r, words, i)), None)
            if mark is not None and out:
                out[-1] = out[-1].rstrip() + mark + " "
            out.append(tok.text_with_ws)
        return "".join(out).strip()


def planner_normaliser(breaks: str = BREAK_MODES[0]) -> Normaliser:
    """The normaliser the planner reads every instruction with: the table's rewrites, the clause breaks of an
    unpunctuated text (``breaks``: one of :data:`BREAK_MODES`), then the misspelling corrector over the English
    word list."""
    from exeplan.planning.spelling import SpellingNormaliser, english_words

    return Normaliser(spelling=SpellingNormaliser(english_words()), breaks=ClauseBreaks.load(mode=breaks))


__all__ = ["BREAKS", "BREAK_MODES", "PATTERNS", "ClauseBreaks", "Normaliser", "Rewrite", "load_rules",
           "planner_normaliser"]
