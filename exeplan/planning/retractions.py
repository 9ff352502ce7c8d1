"""Take-backs: a step the writer names and then takes back.

People who think aloud name a step and cancel it in the same breath: "then drill it, actually no, don't drill
anything, just clean it", "clean it first, actually no, it looks fine, just the screw", "oh and clean it after.
actually never mind the cleaning, just drill". The negation component drops the negated repeat ("don't drill
anything") but not the first mention, which the writer has taken back (GUIDE: leave out what a correction
cancels). Not every repair takes a step back: "install a screw, no wait, there's no hole yet" gives a reason
the step needs another first, and "no wait, the brush is better" repairs a tool (the MES extractor reads
those). This component reads the repair and what follows it, by the patterns of ``patterns/retractions.json``:

- a *take-back* ("actually no", "no wait", "on second thought") takes back the nearest step named before it
  when the rest of its sentence, and the clause after it, either
- *cancels* it ("never mind that last part", "just the hole is fine"),
- *waives* the same step ("skip the cleaning", "leave the cleaning", or any negation of it), or
- *restricts* the instruction to another step ("just clean it", "only the screw").

Examples
--------
>>> texts = ["Could you wipe the upper right spot?", "then drill it, actually no", "don't drill anything",
...          "just clean it please."]
>>> labels = ["CleanSpot", "DrillHole", "Other", "CleanSpot"]
>>> taken_back(texts, labels, [0, 0, 0, 0])
[False, True, False, False]
>>> taken_back(["Install a screw at the center, no wait", "there's no hole in the center."],
...            ["InstallScrew", "Other"], [0, 0])
[False, False]
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import LEXICON, SUBGOALS, words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "retractions.json"
#: The repair phrases and what may follow them.
RETRACTIONS = WordPatterns(PATTERNS)


def _kinds(text: str) -> list[tuple[str, int, int]]:
    """``(kind, start, end)`` of every pattern match in ``text``, over its words."""
    return [(p["kind"], start, end) for p, start, end in RETRACTIONS.spans(text)]


def _subgoals_at(toks: Sequence[str]) -> list[tuple[int, str]]:
    """``(start, sub-goal)`` of every step keyword in the words ``toks``."""
    return [(m.start, m.value) for m in LEXICON.find("subgoal", list(toks))]


def _cancels(step: str, rest: Sequence[str]) -> bool:
    """Whether the words after a take-back cancel, waive or displace ``step`` (module docstring)."""
    from exeplan.planning.disambiguation import is_negated

    text = " ".join(rest)
    keywords = _subgoals_at(rest)
    tools = [m.start for m in LEXICON.find("tool", list(rest))]
    for pattern, start, end in RETRACTIONS.spans(text):
        kind = pattern["kind"]
        if kind == "cancel" and not (pattern.get("not_after_tool") and any(at < start for at in tools)):
            return True
        after = [sub for at, sub in keywords if end <= at <= end + 2]
        if kind == "waiver" and step in after:
            return True
        near = [sub for at, sub in keywords if end <= at <= end + 3]
        if kind == "restriction" and near and step not in near:
            return True
    return any(sub == step for _, sub in keywords) and is_negated(text, step)


def taken_back(texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int]) -> list[bool]:
    """For each clause of one instruction, whether its step is taken back by a repair after it.

    Parameters
    ----------
    texts, labels, sentences : sequence
        The clauses in text order, their sub-goal labels (a sub-goal or ``Other``) and sentence indices.

    Returns
    -------
    list of bool
        True for a step clause a later take-back cancels (module docstring).
    """
    out = [False] * len(texts)
    for j, text in enumerate(texts):
        toks = words(text)
        for kind, start, end in _kinds(text):
            if kind != "take-back":
                continue
            # The step taken back: named in this clause before the repair, else the nearest step clause before.
            if labels[j] in SUBGOALS and any(at < start for at, sub in _subgoals_at(toks) if sub == labels[j]):
                i = j
            else:
                i = next((k for k in range(j - 1, -1, -1) if labels[k] in SUBGOALS and not out[k]), -1)
                if i < 0 or sentences[j] - sentences[i] > 1:
                    continue
            # What follows the repair: the rest of its sentence, or the next clause when the sentence ends there.
            rest = list(toks[end:])
            for k in range(j + 1, len(texts)):
                if sentences[k] != sentences[j] and len(rest) > 0:
                    break
                rest += words(texts[k])
            if _cancels(labels[i], rest):
                out[i] = True
    return out


__all__ = ["PATTERNS", "RETRACTIONS", "taken_back"]
