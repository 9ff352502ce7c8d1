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

A waiver without an object of its own ("could clean after but dont bother", "oh and clean after, well, skip
that") waives the step just named; one whose object names a step by its place ("then clean again after... never
mind the second clean") waives the nearest step of its sub-goal named before it.

A *deferral* ("maybe later", "the screw is for tomorrow", "the cleaning can wait") puts a step off to
another time: it is no step now either. A *hypothetical* ("i was gonna say clean it after but never mind", "I
thought about sweeping it first") introduces a step the writer did not ask for. A take-back that says no by
itself ("nah", "no wait") and ends the instruction takes its step back ("... and clean it again after but nah"):
nothing follows it to restore the step.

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
from typing import Any

from exeplan.planning.step_patterns import placeholders, tool_verb_forms
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import DEBRIS_NOUNS, LEXICON, SUBGOALS, words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "retractions.json"
#: The repair phrases and what may follow them.
RETRACTIONS = WordPatterns(PATTERNS, placeholders)


def _subgoals_at(toks: Sequence[str]) -> list[tuple[int, str]]:
    """``(start, sub-goal)`` of every step keyword in the words ``toks``, a tool's verb and its forms too ("you could
    brush it after, actually nah skip that", "eh never mind the brushing")."""
    found = [(m.start, m.value) for m in LEXICON.find("subgoal", list(toks))]
    at = {k for k, _ in found}
    verbs = tool_verb_forms()
    # (a verb, not the tool's name: "brush it", "the brushing"; not "no air hose", "use the broom")
    return sorted(found + [(k, verbs[w]) for k, w in enumerate(toks) if w in verbs and k not in at and (
        w.endswith(("ing", "ed")) or toks[k + 1:k + 2] in (["it"], ["off"], ["them"], ["out"], ["away"], ["down"]))])


def _waived(rest: Sequence[str]) -> str | None:
    """The step the words after a take-back waive by name right away ("forget the cleaning", "skip the
    drilling"), if any."""
    keywords = _subgoals_at(rest)
    for pattern, _, end in RETRACTIONS.spans(" ".join(rest)):
        after = [sub for at, sub in keywords if at == end]  # "forget the cleaning"; not "no, just the hole"
        if pattern["kind"] == "waiver" and after:
            return after[0]
    return None


def _cancels(step: str, rest: Sequence[str]) -> bool:
    """Whether the words after a take-back cancel, waive or displace ``step`` (module docstring)."""
    from exeplan.planning.disambiguation import is_negated

    text = " ".join(rest)
    keywords = _subgoals_at(rest)
    tools = [m.start for m in LEXICON.find("tool", list(rest))]
    for pattern, start, end in RETRACTIONS.spans(text):
        kind = pattern["kind"]
        if kind == "cancel" and not (pattern.get("not_after_tool") and any(at < start for at in tools)) and not (
                pattern.get("first_word") and start > 0):
            return True
        after = [sub for at, sub in keywords if at == end]
        if kind == "waiver" and step in after:
            return True
        if kind == "restriction" and _restricts_away(step, end, keywords):
            return True
    return any(sub == step for _, sub in keywords) and is_negated(text, step)


def _restricts_away(step: str, end: int, keywords: Sequence[tuple[int, str]]) -> bool:
    """Whether a restriction ending at word ``end`` ("just", "only") names another step than ``step`` right after it."""
    near = [sub for at, sub in keywords if end <= at <= end + 3]
    return bool(near) and step not in near


def _restricted_later(step: str, rest: Sequence[str]) -> bool:
    """Whether the words after a take-back restrict the instruction to another step and name ``step`` only after
    that ("no just the hole for now, screw later": the screw of the take-back's own clause goes too)."""
    keywords = _subgoals_at(rest)
    return any(p["kind"] == "restriction" and _restricts_away(step, end, keywords)
               and any(at > end + 3 and sub == step for at, sub in keywords)
               for p, _, end in RETRACTIONS.spans(" ".join(rest)))


def _put_off_at_once(rest: Sequence[str], step: str | None = None) -> bool:
    """Whether the words after a take-back begin by putting the step off ("actually later, do the cleaning later"), or
    name ``step`` and then "later" ("actually do the cleaning later, just drill for now")."""
    if step is not None and any(sub == step and "later" in rest[at + 1:at + 4] for at, sub in _subgoals_at(rest)):
        return True
    return any(p.get("first_word") and start == 0 for p, start, _ in RETRACTIONS.spans(" ".join(rest)))


#: Words for spots other than the step's: "the others can wait", "the rest can wait".
_OTHER_SPOTS = frozenset({"others", "other", "rest", "remaining", "ones", "both", "two"})


def _step_before(j: int, labels: Sequence[str], sentences: Sequence[int], out: Sequence[bool],
                 step: str | None = None, anchor: int | None = None) -> int | None:
    """The nearest clause at or before ``j`` with a step (``step`` when given) not already taken back, in the
    sentence of clause ``anchor`` (default ``j``) or the one before it; None when there is none."""
    k = next((k for k in range(j, -1, -1) if labels[k] in SUBGOALS and (step is None or labels[k] == step)
              and not out[k]), None)
    return k if k is not None and sentences[j if anchor is None else anchor] - sentences[k] <= 1 else None


def _deferred(j: int, start: int, toks: Sequence[str], labels: Sequence[str], sentences: Sequence[int],
              out: Sequence[bool], own: bool = False, step_after: bool = False) -> int | None:
    """The clause whose step a deferral at word ``start`` of clause ``j`` puts off: its own, when the nearest
    step word before the deferral is its step's ("cleaning ... maybe later"); else, for a short clause of its own
    that names no spot ("maybe later"), the nearest step clause before it in its sentence or the last (not for a
    pattern with "own_step_only": "the others can wait" speaks of other spots)."""
    steps = [(at, sub) for at, sub in _subgoals_at(toks) if at < start]
    before = [sub for _, sub in steps]
    if labels[j] in SUBGOALS:
        # "the others can wait", "the upper right maybe later": the deferral speaks of another spot.
        between = toks[steps[-1][0] + 1:start] if steps else []
        other = bool(_OTHER_SPOTS & set(between)) or bool(LEXICON.find("spot", list(between)))
        if not before and step_after:  # "hold off on the cleaning": a deferral by a verb, its step after it
            return j if any(at > start and sub == labels[j] for at, sub in _subgoals_at(toks)) else None
        return j if before and before[-1] == labels[j] and not other else None
    if own or before or LEXICON.find("spot", list(toks)) or len(toks) > 6:
        return None  # "the center can wait": another spot, not a step
    return _step_before(j - 1, labels, sentences, out, anchor=j) if j > 0 else None


#: Words that may follow a waiver that has no object of its own ("skip that, not needed", "don't bother really").
_AFTER_A_WAIVER = frozenset({"not", "needed", "necessary", "required", "really", "then", "now", "either", "too",
                             "anyway", "ok", "okay", "thanks", "please", "for", "i", "think", "guess", "later"})


def _waived_back(j: int, start: int, end: int, texts: Sequence[str], toks: Sequence[str], labels: Sequence[str],
                 sentences: Sequence[int], out: Sequence[bool]) -> list[int]:
    """The clauses whose step a waiver without an object of its own, at words ``start:end`` of clause ``j``, waives
    ("could clean after but dont bother", "oh and clean after, well, skip that"): the nearest step named before it
    in its clause, else the nearest step clause before; in a subordinate clause, its main clause's step too ("maybe
    clean again | after drilling but skip that"). None when it has an object ("never mind the dust", "don't
    bother with the bottom right"): more than a few words of the waiver follow it in its clause."""
    rest = list(toks[end:])
    if rest[:2] in (["with", "that"], ["with", "it"], ["with", "this"], ["about", "that"], ["about", "it"]):
        rest = rest[2:]  # "actually don't bother with that": an object that points back is none of its own
    if not set(rest) <= _AFTER_A_WAIVER:
        # "dont bother with the bottom right", "never mind the dust": it waives what it names; when that is the step
        # just named by its word ("then brush off- eh never mind the brushing"), that step
        named = [sub for at, sub in _subgoals_at(rest) if rest[at] not in DEBRIS_NOUNS  # ("never mind the dust")
                 and (rest[:at] in ([], ["the"], ["that"], ["this"], ["any"], ["all"], ["with"], ["about"])
                      or rest[:at] == ["with", "the"])]
        before = _step_before(j - 1, labels, sentences, [False] * len(out), anchor=j) if j > 0 and named else None
        if before is not None and labels[before] == named[0] and sentences[before] == sentences[j] and not out[before]:
            return _with_main_clause(before, texts, labels, sentences)
        return []
    if labels[j] in SUBGOALS and any(at < start and sub == labels[j] for at, sub in _subgoals_at(toks)):
        return _with_main_clause(j, texts, labels, sentences)
    # (the nearest step named before in its sentence, even one already taken back: "i was gonna say clean it first
    # but it looks clean so skip that" waives the clean the hypothetical took back, not the drill before it; not a
    # step of the sentence before, "screw it in. before, put away tools that not needed", unless it was asked as a
    # question: "then clean up? eh, skip that")
    before = _step_before(j - 1, labels, sentences, [False] * len(out), anchor=j) if j > 0 else None
    asked = texts[before].rstrip().endswith("?") if before is not None else False
    if before is None or out[before] or (sentences[before] != sentences[j] and not asked):
        return []
    return _with_main_clause(before, texts, labels, sentences)  # ("then clean again | after drilling, actually don't
    # bother with that": the clean too)


def _with_main_clause(k: int, texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int]) -> list[int]:
    """Clause ``k`` and, when it is a subordinate clause ("after drilling?"), the step clause right before it in its
    sentence, its main clause ("clean up | after drilling? no leave that for later": the clean is taken back)."""
    from exeplan.planning.disambiguation import cue_of

    main = k - 1 if k > 0 and sentences[k - 1] == sentences[k] and labels[k - 1] in SUBGOALS else None
    return [k] + ([main] if main is not None and cue_of(texts[k]) in ("before", "after") else [])


def _introduced(j: int, end: int, toks: Sequence[str], labels: Sequence[str], sentences: Sequence[int]) -> int | None:
    """The clause whose step a hypothetical ending at word ``end`` of clause ``j`` introduces: its own when its step
    is named after the frame ("i was gonna say clean it"), else the next clause of its sentence."""
    if labels[j] in SUBGOALS and any(at >= end and sub == labels[j] for at, sub in _subgoals_at(toks)):
        return j
    k = j + 1
    return k if k < len(labels) and sentences[k] == sentences[j] and labels[k] in SUBGOALS else None


def _spans(j: int, texts: Sequence[str], sentences: Sequence[int]) -> list[tuple[dict[str, Any], int, int]]:
    """The repair phrases of clause ``j``, and a take-back by its first word that the parser cut off the waiver
    after it ("then maybe put a screw, no | forget the screw"): matched over the clause and the next of its
    sentence, kept when it starts in the clause."""
    found = list(RETRACTIONS.spans(texts[j]))
    if j + 1 < len(texts) and sentences[j + 1] == sentences[j]:
        n = len(words(texts[j]))
        found += [(p, start, end) for p, start, end in RETRACTIONS.spans(f"{texts[j]} {texts[j + 1]}")
                  if p.get("span") and start < n < end]
    return found


def _counting_fragments_out(texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int]) -> list[int]:
    """The sentence indices with a fragment of a sentence ("or...", "hmm.": two words at most, no step) counted as
    part of the sentence after it, so that a take-back after it still reaches the step before it ("then clean it up
    after. or... no, drill only").

    >>> _counting_fragments_out(["drill", "then clean.", "or...", "no, drill only"], ["DrillHole", "CleanSpot", "Other",
    ...                         "DrillHole"], [0, 1, 2, 3])
    [0, 1, 2, 2]
    """
    members = {s: [k for k in range(len(texts)) if sentences[k] == s] for s in set(sentences)}
    fragment = {s for s, ks in members.items()
                if all(labels[k] not in SUBGOALS for k in ks) and sum(len(words(texts[k])) for k in ks) <= 2}
    out, n, last = [], -1, None
    for s in sentences:
        if s != last:
            n += 0 if last in fragment else 1
            last = s
        out.append(n)
    return out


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
    sentences = _counting_fragments_out(texts, labels, sentences)
    for j, text in enumerate(texts):
        toks = words(text)
        for pattern, start, end in _spans(j, texts, sentences):
            kind = pattern["kind"]
            if kind == "deferral":
                k = _deferred(j, start, toks, labels, sentences, out, own=bool(pattern.get("own_step_only")),
                              step_after=bool(pattern.get("step_after")))
                if k is not None:
                    out[k] = True
                if k == j and pattern.get("step_after") and j > 0:  # "then clean. actually hold off on the cleaning"
                    named = _step_before(j - 1, labels, sentences, out, step=labels[j], anchor=j)
                    if named is not None:
                        out[named] = True
                continue
            if kind == "waived back":
                for k in _waived_back(j, start, end, texts, toks, labels, sentences, out):
                    out[k] = True
                continue
            if kind == "waived by its place":  # "then clean again after... never mind the second clean"
                for _, sub in _subgoals_at(toks[start:end])[:1]:
                    # (the nearest one, even when already taken back: "and clean again after? no, skip the second
                    # clean" keeps the first)
                    said = [False] * len(out)
                    named = _step_before(j - 1, labels, sentences, said, step=sub, anchor=j) if j else None
                    if named is not None:
                        out[named] = True
                continue
            if kind == "hypothetical":  # (its "span": the frame alone, "I'd say" of "I'd say sweep after but")
                k = _introduced(j, start + int(pattern.get("span", end - start)), toks, labels, sentences)
                if k is not None:
                    out[k] = True
                continue
            if kind != "take-back":
                continue
            end = start + int(pattern.get("span", end - start))
            # The step taken back: named in this clause before the repair, else the nearest step clause before.
            if labels[j] in SUBGOALS and any(at < start for at, sub in _subgoals_at(toks) if sub == labels[j]):
                i = j
            else:
                before = _step_before(j - 1, labels, sentences, out, anchor=j) if j > 0 else None
                if before is None:
                    continue
                i = before
            # What follows the repair: the rest of its sentence, or the next clause when the sentence ends there.
            rest = list(toks[end:])
            for k in range(j + 1, len(texts)):
                if sentences[k] != sentences[j] and len(rest) > 0:
                    break
                rest += words(texts[k])
            waived = _waived(rest)
            if waived is not None and waived != labels[i]:
                # "..., then clean the dust out, then put the screw in. actually forget the cleaning": the step
                # the repair waives by name, said earlier.
                named = _step_before(i, labels, sentences, out, step=waived, anchor=j)
                if named is not None:
                    out[named] = True
            elif (not rest and pattern.get("alone")) or _cancels(labels[i], rest):
                for k in _with_main_clause(i, texts, labels, sentences):
                    out[k] = True
                if j != i and labels[j] == labels[i] and (_put_off_at_once(rest, labels[i])
                                                          or _restricted_later(labels[i], rest)):
                    out[j] = True  # "then clean it, actually later, do the cleaning later": the repeat is put off too
    return out


def repairs_a_tool(text: str) -> bool:
    """Whether a text ends in a repair of its tool ("sweep it with the sweeper, no, the brush"): the tool after
    the repair replaces the one before, it is no step of its own."""
    n = len(words(text))
    return any(p["kind"] == "tool repair" and end == n for p, _, end in RETRACTIONS.spans(text))


__all__ = ["PATTERNS", "RETRACTIONS", "repairs_a_tool", "taken_back"]
