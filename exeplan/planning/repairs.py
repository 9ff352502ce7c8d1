"""Self-repairs between mentions: "wipe the bottom right, sorry, I mean the center" names the center.

One small component the spot scope (:mod:`exeplan.planning.spot_scope`), disambiguation and interpretation
share: which lexicon mentions a repair or a move to the next mention takes back.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import Mention

#: Frames that refuse a spot or keep clear of it ("away from the | bottom right", "bottom right | isn't it").
REFUSALS = WordPatterns(Path(__file__).resolve().parent / "patterns" / "refused.json")

#: Words of a self-repair between two mentions: "the bottom-right... sorry, I mean the center".
REPAIR_WORDS = frozenset({"sorry", "mean", "wait", "actually", "rather", "correction", "oops", "no"})
#: Words that move the talk on to the next mention: "upper right is done, now the bottom right".
FOCUS_WORDS = frozenset({"now", "instead"})
#: Prepositions of place: "..., but at the upper right" moves the talk to that spot.
_PLACE_PREPOSITIONS = frozenset({"at", "on", "in", "for", "to"})


def corrected(mentions: Sequence[Mention], toks: Sequence[str], breaks: frozenset[int] = frozenset()) -> list[Mention]:
    """The mentions without those a self-repair or a move to the next takes back: a mention followed, before
    the next mention of the same category, by a repair word ("drill at the upper right... no wait,
    bottom-right") or "now" / "instead" ("upper right is done, now the bottom right").

    >>> from exeplan.vocabulary import LEXICON, words
    >>> toks = words("wipe the bottom right, sorry, I mean the center")
    >>> [m.value for m in corrected(LEXICON.find("spot", toks), toks)]
    ['center']
    >>> toks = words("wipe it with the cloth instead of the broom")
    >>> [m.value for m in corrected(LEXICON.find("tool", toks), toks)]
    ['cloth', 'broom']

    A bare "no" repairs inside its clause only: ``breaks`` are the word indices where another clause begins
    ("... with the brush. No cloth in the rack" takes nothing back; "... the bottom-right. Sorry, I mean the
    center" does).
    """
    out = []
    for k, m in enumerate(mentions):
        nxt = mentions[k + 1] if k + 1 < len(mentions) else None
        if nxt is None or m.value == nxt.value:
            out.append(m)
            continue
        between = set(toks[m.end:nxt.start])
        if any(m.end <= b <= nxt.start for b in breaks):
            between.discard("no")
        lead = [w for w in toks[m.end:nxt.start] if w not in ("the", "that", "this")]
        contrast = "but" in between and bool(lead) and lead[-1] in _PLACE_PREPOSITIONS
        # "with the brush (no air hose on the rack)": a "no" right before the next mention says it is absent, it
        # repairs nothing ("the brush, no, the broom" has its article between).
        absent_next = toks[nxt.start - 1:nxt.start] in (["no"], ["without"]) and not (
            (REPAIR_WORDS | FOCUS_WORDS) & (between - {"no"}))
        # "with the air hose instead of the broom", "with the cloth, not the broom": the next one is refused.
        refuses_next = lead[-2:] in (["instead", "of"], ["rather", "than"]) or lead[-1:] == ["not"]
        if ((REPAIR_WORDS | FOCUS_WORDS) & between or contrast) and not absent_next and not refuses_next:
            continue  # "same as at the center, but at the upper right"
        out.append(m)
    return out


def refused(mentions: Sequence[Mention], toks: Sequence[str]) -> list[Mention]:
    """The spot mentions a frame of ``patterns/refused.json`` refuses or keeps clear of: the text does not put
    its step there ("keep the tools away from the bottom right", "not the upper right, which has a hole").

    >>> from exeplan.vocabulary import LEXICON, words
    >>> toks = words("drill the center and keep the tools away from the bottom right")
    >>> [m.value for m in refused(LEXICON.find("spot", toks), toks)]
    ['bottom-right']
    """
    spans = REFUSALS.spans(list(toks)) if mentions else []
    return [m for m in mentions if any((p["side"] == "before" and end == m.start)
                                       or (p["side"] == "after" and start == m.end) for p, start, end in spans)]


__all__ = ["FOCUS_WORDS", "REFUSALS", "REPAIR_WORDS", "corrected", "refused"]
