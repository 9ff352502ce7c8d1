"""Disambiguation into a plan skeleton (paper section 3.1; DESIGN 4.1).

From the sub-goal detector's label for each clause unit, the instructed sub-goals in execution
order: mention order, corrected by temporal cues; repeated sub-goals are kept, negated ones dropped;
the formulas are the sub-goals and the consecutive transitions (:func:`exeplan.vocabulary.formulas_of`).

Order rules, applied in this order:

1. A subordinate clause that *starts* with "before" ("Before you drill, wipe the spot") happens after
   its main clause, the neighbouring unit of the same sentence; one that starts with "after", "once",
   "when", "as soon as" happens before it ("Fix a screw after drilling a hole" -> drill, install).
   When that neighbour has the same sub-goal, the subordinate clause only refers to the step ("Drill a
   hole. Once the hole is drilled, ...") and is merged into it.
2. "before that", "before doing so", "prior to that", "but first": the step goes before the previous
   step; so does a clause that opens with "first" after another step of its sentence ("Install a
   screw, first of all wipe off the chips"). The imperatives conjoined to a "before that" step go with it
   ("..., but before that drill a hole and blow the chips off"). An "in between" step goes between the
   last two steps said before it, in the order they are done.
3. "first", "to begin", "start by" put a step before every step without such a cue, and "before anything
   else" before those too; "finally", "lastly", "in the end", "at last" after every step without one (a stable sort, so
   mention order decides the rest). A clause that opens with such a cue frames the rest of its
   sentence ("To wrap up, tighten a screw, then dust the spot": both last, in that order).

"after" before an imperative, and "right/just/immediately after" before a word that opens no clause,
mean "right afterwards" ("..., then right after pop a screw in"): mention order. Interjections and the
robot's name before a cue are skipped ("Okay Baxter, before you drill, ...").

The cue phrases and their meanings are one table, :data:`CUE_TABLE` ("ahead of", "only after you've",
"to wrap up", "the first thing is to", ...). Inside one clause, a temporal preposition or marker with
the verb it governs (spaCy's ``prep`` + gerund ``pcomp``/``pobj``, or ``mark`` of an ``advcl``: "fix a
screw after drilling a hole", "..., but only after you've drilled a hole") names a second step
before or after the clause's own.

A unit is negated when it negates or waives its sub-goal (:func:`is_negated` on the text,
:func:`negated_by_parse` on the dependency parse): a negation before the keyword ("do not clean
afterwards"), an omission verb ("skip the wiping", "leave out", "forget about", "don't bother with",
"no need for", "without drilling"), a waiver ("the hole is not needed", "no drilling required"),
"there is no cleaning this time"; not a reminder ("don't forget to clean"). A negated unit is no step
and grounds no formula. A clause that only takes the screw ("take a screw") is part of the install
next to it (the first action of its sequence), not a second install.

Examples
--------
>>> sk = skeleton_from_labels(["Before you drill, ", "wipe the spot.", "Then install a screw."],
...                           ["DrillHole", "CleanSpot", "InstallScrew"], sentences=[0, 0, 1])
>>> sk.subgoals
('CleanSpot', 'DrillHole', 'InstallScrew')
>>> sk.formulas
('CleanSpot', 'DrillHole', 'InstallScrew', 'tranCD', 'tranDI')
>>> skeleton_from_labels(["Drill a hole.", "Do not clean afterwards."], ["DrillHole", "CleanSpot"]).subgoals
('DrillHole',)
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise
from pathlib import Path
from typing import Any

from exeplan.planning.memo import memoised
from exeplan.planning.repairs import FOCUS_WORDS, REPAIR_WORDS, corrected
from exeplan.planning.repeats import asks_to_repeat
from exeplan.planning.requirements import requirement_mentions
from exeplan.planning.spot_scope import heading
from exeplan.planning.step_patterns import TOOL_VERB_SUBGOAL, tool_verb_forms
from exeplan.planning.word_patterns import WordPatterns
from exeplan.vocabulary import (
    DEBRIS_NOUNS,
    LEXICON,
    ORDER_WORDS,
    SUBGOALS,
    TOOLS_FOR,
    Mention,
    formulas_of,
    word_spans,
    words,
)


@dataclass(frozen=True, slots=True)
class Event:
    """One instructed sub-goal: its label, the unit texts that state it (the first is its own clause),
    and where it was mentioned."""

    subgoal: str
    texts: tuple[str, ...]
    sentence: int
    position: int  # index of its unit among the instruction's units (mention order)

    @property
    def text(self) -> str:
        return " ".join(self.texts)


@dataclass(frozen=True, slots=True)
class Skeleton:
    """What disambiguation found: the instructed sub-goals in execution order and their formulas."""

    events: tuple[Event, ...]
    dropped: tuple[Event, ...] = ()  # negated sub-goal units

    @property
    def subgoals(self) -> tuple[str, ...]:
        return tuple(e.subgoal for e in self.events)

    @property
    def formulas(self) -> tuple[str, ...]:
        return tuple(formulas_of(self.subgoals))


# --- cues ------------------------------------------------------------------------------------------------

# A clause's lead: an interjection or the robot's name ("Hey Baxter, ", "Okay robot, "), list markers ("1-",
# "Step 2:"), connectives, a "please", then the cue word.
_VOCATIVE = r"(?:(?:hey|hi|hello|okay|ok|so|alright|all right|right|um|uh|well|oh|there|baxter|robot)\b\W+)*"
LEAD_HEAD = (r"^\W*" + _VOCATIVE + r"(?:(?:step\s*)?\d+\s*[-.):]*\s*)?\W*(?:and\s+|but\s+|then\s+|so\s+)?"
             r"(?:please\s+|kindly\s+)?")
# "just after", "Finally, after": an adverb (and its comma) before the cue word
_LEAD = LEAD_HEAD + r"(?:just\s+|only\s+|right\s+|exactly\s+|immediately\s+|directly\s+|\w+ly,?\s+)?"

#: The temporal cue phrases and what they mean for execution order. One table, so that a new phrasing
#: is a row, not a new rule:
#:
#: ``sub-before``  a clause that *opens* with it happens after its main clause ("Before you drill, wipe",
#:                 "Ahead of drilling, wipe": wipe, then drill).
#: ``sub-after``   a clause that opens with it happens before its main clause ("Once you have drilled,
#:                 fix a screw", "Only after you've drilled, fix a screw").
#: ``before-that`` anywhere in the clause: the step goes before the step mentioned just before it
#:                 ("..., but before that drill a hole").
#: ``before-all``  the step goes before every other, those said "first" too ("first drill a hole there ...
#:                 brush it off before anything else": brush, then drill).
#: ``first``       the step goes before every step without such a cue ("to start off", "the first thing
#:                 is to").
#: ``last``        the step goes after every step without such a cue ("to wrap up", "last thing").
#:
#: The phrases of the first two are regular expressions over the normalised clause (lower case, single
#: spaces); those of the other four are the names of the patterns of ``patterns/cues.json`` (:data:`CUES`).
#: "it" that stands for the step just said ("before it", "after it"), not the subject of a passive clause
#: that names a step ("before it's drilled", "once it is cleaned": a subordinate clause of that step).
#: The order cues but the subordinate clauses' (the file's "about" says how each is read): :func:`order_cues`.
CUES = WordPatterns(Path(__file__).resolve().parent / "patterns" / "cues.json")
_IT_NOT_PASSIVE = r"it(?!\s*(?:'s|s|is|was|gets|got|has been|had been)\s+\w+(?:ed|en)\b)"
CUE_TABLE: dict[str, tuple[str, ...]] = {
    "sub-before": ("before", "prior to", "until", "ahead of", "in preparation for", "in readiness for"),
    "sub-after": ("after", "once", "when", "whenever", "as soon as", "having", "following", "after you've",
                  "now that", "upon", "on completing", "on finishing"),
    **{meaning: tuple(p["name"] for p in CUES.patterns if p.get("meaning") == meaning)
       for meaning in ("before-that", "before-all", "first", "last")},
}


#: Sub-goal keywords that are only nouns ("hole", "dirt"): "after dust is gone" still opens a clause.
_STEP_NOUNS = frozenset({"hole", "dirt", "debris", "chips", "shavings"})


def _alternation(meaning: str, patterns: dict[str, str] | None = None) -> str:
    # Longest first, so that "first of all" wins over "first"; ``patterns`` refines a phrase's regex.
    return "|".join((patterns or {}).get(p, p) for p in sorted(CUE_TABLE[meaning], key=len, reverse=True))


# "before anything else" is a "first" cue, not a subordinate clause.
_BEFORE_START = re.compile(_LEAD + r"(?:" + _alternation("sub-before") + r")\b"
                           r"(?!\s+(?:that|this|" + _IT_NOT_PASSIVE + r"|doing so|you do that|doing that|time|anything"
                           r"|everything|all else)\b)")
#: Base forms of the sub-goal verbs ("wipe", "dust", "bore"; not "drilled", "wiping" or the nouns).
STEP_VERBS: frozenset[str] = frozenset(
    w for exprs in LEXICON.entries["subgoal"].values() for e in exprs for w in words(e)[:1]
    if not w.endswith(("ed", "ing", "s")) and w not in _STEP_NOUNS and w not in ("swept", "got", "gotten"))
# "then right after wipe the chips": "after" as an adverb (afterwards) before an imperative opens no
# subordinate clause ("after wiping", "after you wipe", "after the dust is gone" do).
_ADVERB_AFTER = (r"after(?!\s*(?:,|so\b|because\b|cause\b|since\b|too\b|though\b|$))"  # ("after so it's tidy")
                 r"(?!\s*,?\s*(?:please\s+)?(?:"
                 + "|".join(sorted(STEP_VERBS | {"put", "take", "make", "use", "go", "get", "give", "do", "fix"},
                                   key=len, reverse=True))
                 + r")\b)")
# "then right after pop a screw in": "right/just/immediately after" before a word that cannot open a
# clause or a noun phrase (a pronoun, a determiner, a gerund) is "right afterwards", whatever the verb.
_CLAUSE_OPENERS = ("you", "we", "i", "it", "they", "he", "she", "the", "a", "an", "this", "that", "these",
                   "those", "my", "your", "our", "its", "their", "each", "every", "all", "both", "having",
                   "being", "one", "two", "some", "any", "no", "finishing", "completing")
_AFTERWARDS = re.compile(LEAD_HEAD + r"(?:right|just|immediately|straight|directly)\s+after\s*,?\s+"
                         r"(?!(?:" + "|".join(_CLAUSE_OPENERS) + r")\b)(?!\w+ing\b)[a-z]")
_AFTER_START = re.compile(_LEAD + r"(?:" + _alternation("sub-after", {"after": _ADVERB_AFTER})
                          + r")\b(?!\s+(?:that|this|" + _IT_NOT_PASSIVE + r")\b)")


@lru_cache(maxsize=1)
def _cue_kinds() -> dict[str, tuple[int, ...]]:
    """The indices of the patterns of :data:`CUES` by kind ("cue", "lead", "exception")."""
    kinds: dict[str, list[int]] = {}
    for k, p in enumerate(CUES.patterns):
        kinds.setdefault(p["kind"], []).append(k)
    return {kind: tuple(ks) for kind, ks in kinds.items()}


def _lead_ends(spans: Sequence[tuple[dict[str, Any], int, int]]) -> dict[int, frozenset[str] | None]:
    """Where a clause's lead may end (the word a cue that opens the clause starts at), each with the meanings a
    cue there may have (None: any): chains of lead patterns from the first word (``patterns/cues.json``)."""
    leads = [(p, s, e) for p, s, e in spans if p["kind"] == "lead"]
    states = {(0, 0, None)}  # (next word, last slot, meanings allowed next)
    todo = list(states)
    while todo:
        pos, last, _ = todo.pop()
        for p, s, e in leads:
            if s == pos and (p["slot"] > last or (p["slot"] == last and p.get("repeat"))):
                only = frozenset(p["only"]) if "only" in p else None
                state = (e, p["slot"], only)
                if state not in states:
                    states.add(state)
                    todo.append(state)
    ends: dict[int, frozenset[str] | None] = {}
    for pos, _, only in sorted(states, key=lambda state: state[2] is None):  # an unrestricted end last: it wins
        before = ends.get(pos, frozenset())
        ends[pos] = None if only is None else only | before if before is not None else None
    return ends


@memoised
def order_cues(text: str) -> frozenset[str]:
    """The meanings of the order cues of a clause (``patterns/cues.json``): ``before-that``, ``before-all``,
    ``first``, ``last``, ``but-first``, ``do-that-first``, and ``opens-first`` / ``opens-last`` when a
    ``first`` or ``before-all`` / a ``last`` cue opens the clause (after its lead: "Okay Baxter, first ...").

    >>> sorted(order_cues("Okay, before anything else, drill a hole")), sorted(order_cues("like before"))
    (['before-all', 'opens-first'], [])
    >>> sorted(order_cues("but create a hole first")), sorted(order_cues("the first thing is to bore a hole"))
    (['but-first', 'first'], ['first', 'opens-first'])
    """
    toks = CUES.tokens(text)  # words and marks: "before, it's clean" says no "before it"
    # Most clauses hold no cue's words: only the cues whose words the clause holds are run, then what they need
    # (the leads and exceptions matter only next to a cue).
    kinds = _cue_kinds()
    which = CUES.candidates(toks, kinds["cue"])
    if not which:
        return frozenset()
    found = CUES.spans_of(toks, which)
    unless = {u for p, _, _ in found for u in p.get("unless", ())}
    if unless:
        found += CUES.spans_of(toks, [k for k in kinds["exception"] if CUES.patterns[k]["name"] in unless])
    exceptions = [(p["name"], s, e) for p, s, e in found if p["kind"] == "exception"]
    at_words = [k for k, tok in enumerate(toks) if tok[0].isalnum() or tok[0] == "_"]  # not the marks
    first, last = (at_words[0], at_words[-1] + 1) if at_words else (0, 0)
    cues = [(p, s, e) for p, s, e in found if p["kind"] == "cue"
            and (p.get("at") != "start" or s == first) and (p.get("at") != "end" or e == last)
            and not any(name in p.get("unless", ()) and es <= s and e <= ee for name, es, ee in exceptions)]
    meanings = {p["meaning"] for p, _, _ in cues}
    opening = [(p, s) for p, s, _ in cues if p["meaning"] in ("first", "before-all", "last")]
    if opening:
        later = any(s > 0 for _, s in opening)
        ends = _lead_ends(CUES.spans_of(toks, CUES.candidates(toks, kinds["lead"])) if later else [])
        for p, s in opening:
            allowed = ends.get(s, frozenset())
            if allowed is None or p["meaning"] in allowed:
                meanings.add("opens-last" if p["meaning"] == "last" else "opens-first")
    return frozenset(meanings)
#: Negations, omissions, waivers and reminders: what says a clause's step is not to be done (:func:`is_negated`,
#: :func:`negated_by_parse`; the file's "about" says how each kind is read).
NEGATION = WordPatterns(Path(__file__).resolve().parent / "patterns" / "negation.json")
#: Reminders, which keep their step ("don't forget to clean"), read over the clause's words and marks (its
#: apostrophes: the words of a clause joined again, "don t forget", hold none).
REMINDERS = WordPatterns(Path(__file__).resolve().parent / "patterns" / "reminders.json")


def _norm(text: str) -> str:
    return " ".join(text.lower().replace("’", "'").split())


@lru_cache(maxsize=1 << 14)
def _negation_spans(toks: tuple[str, ...]) -> tuple[tuple[str, int, int, bool, int], ...]:
    """``(kind, start, end, negative, slot)`` of every match of :data:`NEGATION` in the words ``toks`` that may
    count: the parts of a waiver only when the clause holds a word its chain can end with."""
    # Most clauses hold none of the patterns' words: the few that may match are run by a matcher of their own.
    which = NEGATION.candidates(toks)
    patterns = NEGATION.patterns
    if not any(patterns[k]["kind"] == "waiver" and patterns[k]["slot"] == 6 for k in which):
        which = [k for k in which if patterns[k]["kind"] != "waiver"]
    return tuple((p["kind"], start, end, bool(p.get("negative")), p.get("slot", 0))
                 for p, start, end in NEGATION.spans_of(toks, which))


def _waiver_after(spans: Sequence[tuple[str, int, int, bool, int]], at: int, limit: int) -> bool | None:
    """Whether a waiver starts at word ``at`` and ends by word ``limit`` (None: none does), and if so whether it
    negates by itself ("is not needed", "unnecessary"; "needed" does not): a chain of waiver patterns, one of
    each slot at most, in increasing slot order, ending with one of slot 6."""
    parts = [(s, e, neg, slot) for kind, s, e, neg, slot in spans if kind == "waiver" and at <= s and e <= limit]
    reached = {(at, 0, False)}  # (next word, last slot, negative so far)
    while reached:
        step = set()
        for pos, last, negative in reached:
            for s, e, neg, slot in parts:
                if s == pos and slot > last:
                    if slot == 6:
                        return negative or neg
                    step.add((e, slot, negative or neg))
        reached = step
    return None


def _negated_at(toks: list[str], start: int, end: int, floor: int) -> bool:
    """Whether the keyword at ``toks[start:end]`` is negated, looking back no further than ``floor``."""
    spans = _negation_spans(tuple(toks))
    # Only the few words before the keyword: "do not ... afterwards" negates, a far "not" does not.
    near = max(floor, start - 4)
    if any(kind == "negation" and near <= e <= start and s >= floor for kind, s, e, _, _ in spans):
        return True
    # The negation of a waived infinitive ("there is no reason to add a screw") stands further back.
    if any(kind == "waived infinitive" and max(floor, start - 9) <= s and e == start for kind, s, e, _, _ in spans):
        return True
    # An omission runs up to the keyword through gap words only: "skip the whole cleaning", not "without
    # delay, drill a hole".
    # (it may start a little further back, since it must end at the keyword: "don't worry about the dirt")
    if any(kind == "omission" and max(floor, start - 6) <= s and e == start for kind, s, e, _, _ in spans):
        return True
    # "leave the chips for now": debris left where it is is no clean
    if any(kind == "left debris" and s <= start < e for kind, s, e, _, _ in spans):
        return True
    # "no drilling or screws": a "no" right before a step's -ing form (not before a thing: "no dust remains"), and
    # the keyword joined to it
    if any(kind == "negated gerund" and ((e == end and s == start - 1 and s >= floor)
                                         or (e == start - 1 and e >= floor and toks[start - 1] in ("or", "nor")))
           for kind, s, e, _, _ in spans):
        return True
    waiver = _waiver_after(spans, end, end + 7)
    if waiver is None:
        return False
    # "no cleaning needed" / "the hole is not needed": the waiver needs a negation, or a word that is one.
    return waiver or "no" in toks[max(floor, start - 2): start]


def _reminds(text: str) -> bool:
    """Whether the clause holds a reminder (:data:`REMINDERS`: "don't forget to clean")."""
    toks = REMINDERS.tokens(text)
    return bool(REMINDERS.spans_of(toks, REMINDERS.candidates(toks)))


def _negated_alternative(toks: Sequence[str], kws: Sequence[Mention], m: Mention) -> bool:
    """Whether keyword ``m`` is the alternative of a negated keyword just before it, joined by "or" / "nor": "No
    need to drill or clean", "don't drill or wipe it", "no drilling or cleaning needed" (the negation of the first
    covers the second)."""
    # (the negated one may be the step's tool: "don't bother with the brush or cleaning", "no need for the air hose
    # or a wipe")
    prev = sorted([k for k in [*kws, *LEXICON.find("tool", list(toks))] if k.end <= m.start], key=lambda k: k.end)
    between = toks[prev[-1].end:m.start] if prev else []
    if not between or between[0] not in ("or", "nor") or any(w not in _ALTERNATIVE_GAP for w in between[1:]):
        return False
    k = prev[-1]
    return _negated_at(list(toks), k.start, k.end, max([0] + [j.end for j in kws if j.end <= k.start]))


def _waived_later(toks: Sequence[str], kws: Sequence[Mention], m: Mention) -> bool:
    """Whether keyword ``m`` is waived by name later in its clause: a later keyword of its step is negated by a
    negation or omission that begins after ``m``, and no other spot is named after it ("and clean up aft- forget
    cleaning, later"; not "clean the center, no need to clean the upper right")."""
    floor = m.end
    if toks[m.start] in _MADE_THINGS:  # ("Hole at center already exists - do not drill": the hole states the board)
        return False
    for k in kws:
        # (the step named again, not a thing of it: "drilling since there is no hole" states the board)
        if k.start < floor or k.value != m.value or toks[k.start] in _MADE_THINGS:
            continue
        spans = [s for kind, s, e, _, _ in _negation_spans(tuple(toks)) if kind in ("negation", "omission")
                 and floor <= s < k.start]
        if spans and _negated_at(list(toks), k.start, k.end, floor) and not LEXICON.find(
                "spot", list(toks[min(spans):])):
            return True
    return False


#: Words between "or" and the alternative it joins to a negated step: "no need to drill or to clean", "or a wipe",
#: "don't bother with the hole or putting a screw in".
_ALTERNATIVE_GAP = frozenset({"to", "a", "an", "the", "any", "putting", "doing", "making", "adding", "getting"})


@memoised
def is_negated(text: str, label: str | None = None) -> bool:
    """Whether the clause negates or waives its sub-goal: every keyword of ``label`` in it (of any
    sub-goal when it has none of ``label``'s) is negated, or is the object of a negated one
    ("do not drill a hole": "hole" goes with the negated "drill").

    Forms: a negation word a few words before the keyword ("do not clean afterwards", "there is no
    drilling"); a verb or phrase of omission right before it ("skip the wiping", "no need for cleaning",
    "without drilling"); a waiver after it ("the hole is not needed", "no cleaning required",
    "drilling can be skipped"). The look-back stops at the previous keyword, so that "never mind the
    dust, clean the spot" keeps the clean. Reminders are not negations ("don't forget to clean").

    >>> is_negated("do not clean afterwards"), is_negated("don't forget to clean"), is_negated("clean it")
    (True, False, False)
    >>> is_negated("make sure no dust remains after you clean")
    False
    >>> is_negated("skip the wiping"), is_negated("the hole is not needed"), is_negated("no drilling required")
    (True, True, True)
    >>> is_negated("without delay drill a hole", "DrillHole"), is_negated("no need to drill out a hole", "DrillHole")
    (False, True)
    """
    t = _norm(text)
    toks = words(t)
    if _reminds(t) or missing_so_far(toks):
        return False
    spans = _negation_spans(tuple(toks))
    kws = LEXICON.find("subgoal", toks)
    if not kws:
        # A clause the detector gave a sub-goal without a lexicon keyword ("don't bother with brushing"):
        # a negation or omission that opens it negates it.
        return bool(label) and any(kind in ("negation", "omission") and e <= 4 for kind, _, e, _, _ in spans)
    own = [m for m in kws if m.value == label] if label else []
    if label and not own:  # "Brush it off carefully and dont knock that screw": the step's word is its tool's verb
        # (in any of its forms: "never mind the brushing, just the screw")
        forms = tool_verb_forms()
        own = [Mention("subgoal", label, w, k, k + 1) for k, w in enumerate(toks) if forms.get(w) == label]
    mine = own or [m for m in kws if m.value == kws[0].value]
    # "its clean i think so no need to clean": a keyword that states the board ("is clean") names no step
    stated = [m for m in mine if not states_the_board(toks, m.start)]
    if not stated and label and not _does_it(toks):
        # "it's clean already, and don't bother with the brush": the step the clause could ask for is its tool's
        # (not with a pro-verb asking for it: "It looks clean already but do it anyway, no need for the air hose")
        stated = [Mention("subgoal", label, t.expression, t.start, t.end) for t in LEXICON.find("tool", toks)
                  if t.value in TOOLS_FOR[label]]
    mine = stated or mine
    previous_end = 0
    last_negated: int | None = None  # end of the last negated keyword
    for m in mine:
        floor = max([previous_end] + [k.end for k in kws if k.end <= m.start])
        neg = _negated_at(toks, m.start, m.end, floor)
        if (not neg and last_negated is not None and m.start - last_negated <= 4
                and not CONSEQUENCE_WORDS & set(toks[last_negated:m.start])):
            # the object of the negated verb ("no need to drill out a small hole"); not past what follows from
            # it ("there's no hole there yet so the drill comes first")
            neg = True
        if not neg:
            neg = _negated_alternative(toks, kws, m)
        if not neg:
            neg = _waived_later(toks, kws, m)
        if not neg:
            return False
        last_negated = m.end
        previous_end = m.end
    return True


def _does_it(toks: Sequence[str]) -> bool:
    """Whether the clause asks for its step with a pro-verb ("do it anyway", "do that"), not negated ("don't do it")."""
    return any(w == "do" and toks[k + 1:k + 2] in (["it"], ["that"], ["this"], ["so"])
               and toks[k - 1:k] not in (["t"], ["not"], ["never"]) for k, w in enumerate(toks))


#: Words before an adjective that make it a statement of the board ("it's clean", "looks clean already").
_STATE_LINKS = frozenset({"is", "s", "its", "are", "was", "were", "looks", "look", "seems", "seem", "already",
                          "still", "stays", "been", "quite", "pretty", "very", "fairly", "totally"})


#: Words that make the debris after them a statement of the board ("full of dust", "covered in chips").
_COVERED = frozenset({"full", "covered", "coated", "caked", "thick", "plastered"})


def states_the_board(toks: Sequence[str], k: int) -> bool:
    """Whether the keyword at ``toks[k]`` is an adjective that states the board ("its clean", "is clean") or the
    debris a spot is covered in ("is full of dust", "covered in chips") rather than a step ("clean it").

    >>> states_the_board(["its", "clean", "so", "drill"], 1), states_the_board(["clean", "it"], 0)
    (True, False)
    >>> states_the_board(["is", "full", "of", "dust"], 3), states_the_board(["wipe", "the", "dust"], 2)
    (True, False)
    """
    if k > 1 and toks[k - 1] in ("of", "in", "with") and toks[k - 2] in _COVERED:
        return True
    return k > 0 and toks[k] == "clean" and toks[k - 1] in _STATE_LINKS


#: The things a step makes, and words that say the board lacks one so far: "no hole yet", "still no screw".
_MADE_THINGS = frozenset({"hole", "holes", "screw", "screws"})
#: Words that open what follows from the clause before ("no hole yet so the drill comes first"): a negation
#: before them does not reach past them.
CONSEQUENCE_WORDS = frozenset({"so", "therefore", "hence", "thus"})
_SO_FAR = frozenset({"yet", "still", "currently", "presently"})
#: Two-word phrases of the present state ("it has no hole so far", "no hole there at the moment", "right now").
_SO_FAR_PAIRS = frozenset({("so", "far"), ("the", "moment"), ("right", "now")})


def missing_so_far(toks: Sequence[str]) -> bool:
    """Whether a clause says the board lacks a hole or screw so far ("No hole yet", "there is still no screw in
    it"): a statement of the board (which asks for the step, if anything), never a waiver of the step.

    >>> missing_so_far(["no", "hole", "there", "yet"]), missing_so_far(["no", "hole", "needed"])
    (True, False)
    >>> missing_so_far(["it", "has", "no", "hole", "so", "far"]), missing_so_far("no hole there at the moment".split())
    (True, True)
    """
    pairs = set(pairwise(toks))
    so_far = bool(_SO_FAR & set(toks)) or bool(_SO_FAR_PAIRS & pairs)
    return so_far and bool(_MADE_THINGS & set(toks)) and not any(
        LEXICON.find("subgoal", [w]) for w in toks if w not in _MADE_THINGS and w not in ("no", "not"))


#: Verbs whose object is left out ("skip", "omit", "forget", "avoid", "leave the cleaning"), words that waive
#: their subject ("needed"), verbs of a reminder ("don't forget to clean"), and words that mark a step optional:
#: it is left to the robot, like a waived one (GUIDE: leave out what the text waives): "clean up dust after
#: (optional)", "optional: brush off after", "optionally wipe it".
_OMISSION_LEMMAS = NEGATION.tables["$OMISSION_LEMMA"]
_WAIVER_LEMMAS = NEGATION.tables["$WAIVER_LEMMA"]
_REMINDER_LEMMAS = REMINDERS.tables["$REMINDER"]
_OPTIONAL_LEMMAS = NEGATION.tables["$OPTIONAL"]


#: Words after debris that put "no debris" after the work ("no chips left", "no dust after").
_LEFT_AFTER = frozenset({"after", "afterwards", "afterward", "left", "behind", "remaining", "lying"})


#: Relations of a keyword to the verb or word whose negation or waiver it takes ("do not put a hole there").
_ARGUMENT_DEPS = frozenset({"dobj", "pobj", "nsubjpass", "nsubj", "attr", "compound"})


def _a_second_subject(kw: Any, kids_head: Sequence[Any]) -> bool:
    """Whether keyword ``kw`` is a subject the parser hung from a verb that has a subject of its own ("one hole,
    slowly, i don't want the edge chipping"): no argument of that verb, so none of its negation is the keyword's."""
    return kw.dep in ("nsubj", "nsubjpass") and any(c.dep in ("nsubj", "nsubjpass") and c.i != kw.i for c in kids_head)


def _no_debris_left(toks: Sequence[Any], k: int) -> bool:
    """Whether token ``k`` is a debris word followed by a word that puts it after the work ("no chips left", "no
    leftover debris after"): no debris left when the work is done is a wish for the clean, not a negation of it."""
    return toks[k].lemma.lower() in DEBRIS_NOUNS and any(t.text.lower() in _LEFT_AFTER for t in toks[k + 1:k + 3])


def negated_by_parse(tokens: Sequence[Any], label: str | None = None) -> bool:
    """Whether the parse negates the sub-goal ``label`` in one clause (tokens with ``i``, ``text``,
    ``lemma``, ``tag``, ``dep``, ``head``; see :class:`exeplan.annotation.parsing.Token`).

    Every keyword of ``label`` (of any sub-goal when the clause has none of ``label``'s) must be negated,
    or depend on a negated keyword ("do not drill a hole": "hole" is the object of the negated "drill"):

    - a ``neg`` dependent before the keyword's verb, or before the verb that governs the keyword noun
      ("Please do not put a hole there");
    - ``det`` "no" on the keyword noun, when its head is a waiver ("No drilling is needed") or the noun
      stands alone ("No cleaning this time"), not a verb of another kind ("no dust remains", "leave no
      dust");
    - the keyword as object of an omission verb ("Skip the cleaning"), or as subject of a negated or
      waived "needed/required/necessary".
    Reminders ("don't forget to clean": the negation is on "forget") are not negations.
    """
    toks = list(tokens)
    if not toks or missing_so_far([t.text.lower() for t in toks]):
        return False
    kws = LEXICON.find("subgoal", [t.text.lower() for t in toks])
    own = [m for m in kws if m.value == label] if label else []
    if label and not own:  # (the step's word may be its tool's verb: "Brush it off and dont knock that screw")
        own = [Mention("subgoal", label, t.text, t.i, t.i + 1) for t in toks
               if t.tag.startswith("VB") and TOOL_VERB_SUBGOAL.get(t.text.lower()) == label]
    mine = own or [m for m in kws if kws and m.value == kws[0].value]
    positions = [m.start for m in mine if m.start < len(toks)]
    if not positions:
        return False

    def children(i: int) -> list[Any]:
        return [t for t in toks if t.head == i and t.i != i]

    if any(_marks_optional(t, toks) for t in toks):
        return True
    # "Don't forget to clean", "never fail to wipe": a negated reminder verb anywhere keeps the step.
    if any(t.lemma.lower() in _REMINDER_LEMMAS and any(c.dep == "neg" for c in children(t.i))
           for t in toks):
        return False

    def negated(k: int) -> bool:
        kw = toks[k]
        head = toks[kw.head] if 0 <= kw.head < len(toks) else kw
        lemma = head.lemma.lower()
        kids_head = children(head.i) if head is not kw else []
        # English puts the negation before its verb: "Drill a hole, not too fast" does not negate the drill.
        if any(c.dep == "neg" and c.i < k for c in children(k)) and kw.tag.startswith("VB"):
            return True
        if kw.dep in _ARGUMENT_DEPS and head is not kw and not _a_second_subject(kw, kids_head):
            head_neg = any(c.dep == "neg" and c.i < max(k, head.i) for c in kids_head)
            if lemma in _OMISSION_LEMMAS and not head_neg:
                return True
            # "leave the cleaning (for later)": the step named as an activity is left; "leave a hole there"
            # asks for one.
            if lemma == "leave" and not head_neg and kw.dep == "dobj" and kw.text.lower().endswith("ing"):
                return True
            waived = lemma in _WAIVER_LEMMAS or (head.tag in ("VBN", "JJ") and lemma.endswith(("ed", "ary")))
            if waived and head_neg:
                return True
            # "Don't put a hole there", "do not make a hole": the keyword is the object of a negated verb.
            if kw.dep == "dobj" and head_neg and head.tag.startswith("VB"):
                return True
        if any(c.dep == "det" and c.text.lower() == "no" for c in children(k)):
            if _no_debris_left(toks, k):  # ("and no leftover debris after": a wish for the clean)
                return False
            return head is kw or lemma in _WAIVER_LEMMAS or kw.dep in ("ROOT", "npadvmod")
        return False

    flags = {k: negated(k) for k in positions}
    # A conjunct shares the negation of the keyword it is coordinated with, of any sub-goal: "no drilling or
    # cleaning needed" waives both.
    conjoined = {m.start: negated(m.start) for m in kws if m.start < len(toks) and m.start not in flags}
    # (a verb does not take the negation of the noun it hangs from: "no hole yet on upper right so first, drill",
    # where the parser made "drill" an apposition of "hole"; nor a noun past a comma or "so" from it: "No hole there
    # yet, so a drill first")
    def past_a_break(k: int) -> bool:
        lo, hi = sorted((k, toks[k].head))
        return any(t.text.lower() in (",", ";", "so", "then", "but") for t in toks[lo + 1:hi])

    return all(flags[k] or (flags.get(toks[k].head, False) and not toks[k].tag.startswith("VB") and not past_a_break(k))
               or (toks[k].dep == "conj" and conjoined.get(toks[k].head, False)) for k in positions)

def _marks_optional(token: Any, toks: Sequence[Any]) -> bool:
    """Whether ``token`` says the clause's step is optional: "optional" anywhere in the clause but as
    the predicate of a tool or a thing ("the brush is optional": the step stays, only its tool is free)."""
    if token.lemma.lower() not in _OPTIONAL_LEMMAS and token.text.lower() not in _OPTIONAL_LEMMAS:
        return False
    subjects = [t for t in toks if t.head == token.head and t.dep in ("nsubj", "nsubjpass") and t.i != token.i]
    return not any(LEXICON.find("tool", [s.text.lower()]) for s in subjects)


def own_keywords(text: str) -> list[str]:
    """The sub-goal keywords of ``text`` outside tool names ("drilling machine" names a tool).

    >>> own_keywords("take a drilling machine"), own_keywords("make a hole with the drill")
    ([], ['DrillHole'])
    """
    toks = words(text)
    in_tool = {i for m in LEXICON.find("tool", toks) for i in range(m.start, m.end)}
    return [m.value for m in LEXICON.find("subgoal", toks) if not set(range(m.start, m.end)) & in_tool]


def cue_of(text: str) -> str | None:
    """The temporal cue a clause starts with: ``before``, ``after``, ``before-that`` or None."""
    t = _norm(text)
    # "..., but create a hole first": before the step just mentioned, not before every step.
    if {"before-that", "but-first"} & order_cues(t):
        return "before-that"
    if _BEFORE_START.search(t):
        return "before"
    if _AFTER_START.search(t) and not _AFTERWARDS.search(t):
        return "after"
    return None


def rank_of(text: str) -> int:
    """-1 for a clause with a "before anything else" cue, 0 for a "first" cue, 2 for a "last" cue, else 1 (see
    :data:`CUE_TABLE`)."""
    cues = order_cues(_norm(text))
    if "but-first" in cues:
        return 1
    if "last" in cues:
        return 2
    if "before-all" in cues:
        return -1
    if "first" in cues:
        return 0
    return 1


# "Fix a screw after drilling a hole": a gerund after a temporal preposition inside one clause.
# The preposition or marker (spaCy: ``prep``/``mark`` heading an ``advcl`` or a gerund ``pcomp``/``pobj``)
# and the verb it governs; "you've" and "you have" alike.
_EMBEDDED = re.compile(r"\b(after|before|once|prior to|ahead of|following|until)\s+"
                       r"(?:you'?ve\s+|we'?ve\s+|you\s+|we\s+|it'?s\s+|it\s+is\s+|it\s+has\s+)?"
                       r"(?:have\s+|are\s+|'ve\s+)?(?:been\s+)?"
                       r"(?:any\s+|the\s+)?(\w+ing|\w+ed)\b[^,.;]*")
# "so the cleaning before the driller": a tool standing for its step after a temporal preposition.
_EMBEDDED_TOOL = re.compile(r"\b(after|before|prior to|ahead of|following)\s+(?:the\s+|a\s+|your\s+)?"
                            r"(driller|drill|screwdriver|screw)\b(?!\s+(?:it|in|the|a)\b)")  # "before the screw drill"


def only_an_anchor(text: str, label: str) -> bool:
    """Whether a clause names its step only inside a temporal fragment ("With the air hose, after drilling."): every
    sub-goal keyword of the clause is in an "after/before + gerund" fragment of its own sub-goal.

    >>> only_an_anchor("With the air hose, after drilling.", "DrillHole")
    True
    >>> only_an_anchor("drill after wiping", "DrillHole")
    False
    """
    t = _norm(text)
    m = _EMBEDDED.search(t)
    if m is None:
        return False
    inside = LEXICON.find("subgoal", words(m.group(0)))
    outside = LEXICON.find("subgoal", words(t[:m.start()] + " " + t[m.end():]))
    return bool(inside) and not outside and all(k.value == label for k in inside)


#: Words after which a step word is a noun ("the screw", "for a screw"), not an imperative.
_BEFORE_A_NOUN = frozenset({"the", "a", "an", "this", "that", "your", "my", "our", "its", "each", "for", "of", "in",
                            "on", "at", "to", "with", "into"})


def step_after_an_anchor(text: str, label: str) -> str:
    """The step of a clause that opens with a temporal fragment of ``label``'s step ("after cleaning") and goes on,
    without a comma, with an imperative of another step: that other step, the fragment its anchor (the detector
    often takes the gerund's).

    >>> step_after_an_anchor("and after cleaning drill the hole.", "CleanSpot")
    'DrillHole'
    >>> step_after_an_anchor("after drilling a hole put the screw in", "DrillHole")
    'InstallScrew'
    >>> step_after_an_anchor("before drilling the hole for the upper right screw", "DrillHole")
    'DrillHole'
    """
    t = _norm(text)
    m = _EMBEDDED.search(t)
    if m is None or words(t[:m.start()]) not in ([], ["and"], ["then"], ["but"], ["so"]):
        return label
    ws = words(m.group(0))
    kws = LEXICON.find("subgoal", ws)
    gerund = next((k for k in kws if k.expression == m.group(2)), None)
    if gerund is None or gerund.value != label:
        return label
    spots_end = {m.end for m in LEXICON.find("spot", ws)}
    # (a noun after a determiner, a preposition or a spot is no imperative: "before drilling the hole for the upper
    # right screw")
    verb = next((k for k in range(gerund.end, len(ws)) if ws[k] in _IMPERATIVES
                 and ws[k - 1] not in _BEFORE_A_NOUN and k not in spots_end), None)
    other = next((k for k in kws if verb is not None and k.start >= verb and k.value != label), None)
    return other.value if other is not None else label


def _embedded(text: str, label: str) -> tuple[str, str, str] | None:
    """``(cue, fragment, sub-goal)`` of a step named inside a clause by "after/before + gerund", if any.

    >>> _embedded("Fix a screw after drilling a hole.", "InstallScrew")
    ('after', 'after drilling a hole', 'DrillHole')
    >>> _embedded("so the cleaning before the driller.", "CleanSpot")
    ('before', 'before the driller', 'DrillHole')
    """
    t = _norm(text)
    m = _EMBEDDED.search(t) or _EMBEDDED_TOOL.search(t)
    if m is None:
        return None
    tool = LEXICON.find("tool", words(m.group(2)))
    kws = LEXICON.find("subgoal", words(m.group(2))) or [
        Mention("subgoal", s, t.value, t.start, t.end) for t in tool for s in SUBGOALS if t.value in TOOLS_FOR[s]]
    if not kws or kws[0].value == label:
        return None
    cue = "before" if m.group(1) in ("before", "prior to", "ahead of", "until") else "after"
    return cue, _fragment_end(m.group(0), label).strip(), kws[0].value


def _fragment_end(fragment: str, label: str) -> str:
    """An "after/before + gerund" fragment up to the clause's own step, where the clause goes on without a comma:
    "after drilling | wipe it", "after drilling | clean the chips off" (a keyword of the clause's own sub-goal after
    the gerund opens the main clause).

    >>> _fragment_end("after drilling clean the chips off", "CleanSpot")
    'after drilling'
    >>> _fragment_end("after drilling a hole", "InstallScrew")
    'after drilling a hole'
    >>> _fragment_end("before drilling the upper right check that the spot is clean", "CleanSpot")
    'before drilling the upper right'
    """
    spans = word_spans(fragment)
    ws = [fragment[a:b] for a, b in spans]
    own = [k.start for k in LEXICON.find("subgoal", ws) if k.value == label and k.start >= 2]
    # ("before drilling the upper right | check that the spot is clean": a check opens the main clause before it)
    checks = [k for k in range(2, own[0]) if ws[k] in _CHECK_VERBS or ws[k:k + 2] == ["make", "sure"]] if own else []
    return fragment[:spans[(checks or own)[0]][0]].rstrip() if own else fragment


#: Verbs that open a check of the board ("check that it's clean", "verify the spot is clean").
_CHECK_VERBS = frozenset({"check", "verify", "ensure", "confirm"})


# Words after which "so" is a degree, not "therefore" ("it looks so clean", "make it so clean"): no cut there.
_SO_IS_A_DEGREE_AFTER = ("is", "are", "was", "were", "be", "been", "'s", "look", "looks", "looked", "seem", "seems",
                         "get", "gets", "got", "keep", "make", "it", "not", "very", "really", "and", "but", "or", "so")
# Connectives that open a second step inside one parsed clause (the parser left them together).
_SPLIT = re.compile(r"(?<!\bbut)(?<!\band)(?<!\bso),?\s+(?=(?:but\s+|and\s+|so\s+)?(?:only\s+|just\s+|right\s+)?"
                    r"(?:before that|before this|before doing so"
                    # "broom it first, then drill", "air hose it first then drill": "first" ends the clause before
                    # (and so does "first" before a reason, a purpose or a tool: "use the rag first since it's dirty";
                    # or before a judgement of it: "a brush over it first would be ideal")
                    r"|first\b(?!\s*(?:[,.;!?]|$|then\b|and\b|there'?s\b|since\b|because\b|cause\b|with\b|as\b|so\b|to\b"
                    r"|would\b|might\b))"
                    r"|once you|once the|after you|before you|when you|as soon as|prior to|after that"
                    r"|afterwards|then|next|followed by|(?:after|before|once|when)\s+(?:\w+ing|the|a)"
                    r"|as soon as|ahead of|at the (?:very )?end|to wrap up|last thing"
                    # "Bottom right is dirty, so clean it": the step after a statement of the board's state
                    # (without the comma, "no hole so drill first", the cut is _SO_OR_BUT's)
                    r"|(?<=,\s)so\s+(?:please\s+)?(?:" + "|".join(sorted(STEP_VERBS, key=len, reverse=True)) + r"))\b)",
                    re.IGNORECASE)
# "scrub the surface but no need to drill": a negated or waived step after "but" is a unit of its own, so
# that its negation drops only it.
_BUT_NOT = re.compile(r",?\s+(?=but\s+(?:please\s+)?(?:do not|don'?t|never|no need|there'?s no|there is no|skip"
                      r"|you (?:do not|don'?t|need not|needn'?t)|it'?s not|it is not|without)\b)", re.IGNORECASE)
# "bottom right screw but you gotta drill it first": a step of its own after "but" (with or without a modal).
_BUT_STEP = re.compile(r",?\s+(?=but\s+(?:(?:you|we)\s+(?:gotta|have to|need to|must|should|will have to)\s+)?"
                       r"(?:please\s+)?(?:" + "|".join(sorted(STEP_VERBS, key=len, reverse=True)) + r")\b)",
                       re.IGNORECASE)
# "no hole yet so driller first", "it looks ok to me but a quick pass with the broom": "so" (not a degree, not "so
# that") or "but" before what may be a step of its own, however it is said (a cut survives only between two steps).
_SO_OR_BUT = re.compile(r"(?<!\band)(?<!\bor)" + "".join(rf"(?<!\b{w})" for w in _SO_IS_A_DEGREE_AFTER)
                        # (not before a subject of its own: "so it holds", "but it's a bit dusty" give a purpose or
                        # state the board, and cut off they would veto the step they are glued back to)
                        + r",?\s+(?=(?:but|so)\s+(?!that\b|far\b|much\b|long\b|on\b|many\b|to\b|i\b|we\b|it\b"
                        r"|its\b|it's\b|you\b|they\b|he\b|she\b|nothing\b|this\b|there\b|the\b))",
                        re.IGNORECASE)
# "once the hole is in clean around it": a subordinate clause of a state, then the main clause's verb without a comma
_AFTER_A_STATE = re.compile(r"\b(?:once|when|after|as soon as)\s+(?:the\s+\w+|it|that|this)\s+(?:is|are|'s|s)\s+"
                            r"(?:in|done|made|drilled|finished|there|ready|cleaned|clean|gone)\b(?=\s+(?:"
                            + "|".join(sorted(STEP_VERBS, key=len, reverse=True)) + r")\b)", re.IGNORECASE)
# "dirty around it so a clean first": "so" before a determiner is "therefore", whatever stands before it (a degree
# "so" comes before an adjective)
_SO_A = re.compile(r"\s+(?=so\s+(?:a|an|one)\s)", re.IGNORECASE)
_SO_THE = re.compile(r"\s+so\s+the\s+", re.IGNORECASE)
_AND = re.compile(r",?\s+and\s+(?!then\b)", re.IGNORECASE)
_COLON = re.compile(r":\s*")
_SEMICOLON = re.compile(r";\s*")
_COMMA = re.compile(r",\s+")
_LEADING_SUB = re.compile(_LEAD + r"(?:before|after|prior to|once|when|whenever|as soon as|following|until"
                          r"|ahead of|now that)\b"
                          r"[^,]*,", re.IGNORECASE)


#: The words a spot's name puts before "right" ("upper right first": no cut before "right first").
_SPOT_SIDES = (["upper"], ["lower"], ["bottom"], ["top"])


def split_clause(text: str) -> list[str]:
    """Candidate cuts of a clause that may hold two steps: after a leading subordinate clause
    ("Prior to fixing a screw, cut a round hole") and before a connective that opens another step
    ("tidy up the spot, but before that drill out a hole", "..., and then brush the spot").

    The planner labels each part with the detector and glues the parts that carry no sub-goal back
    onto their neighbour, so a cut only survives between two steps.

    >>> split_clause("Step 1: tidy up the spot in the centre point, but before that drill out a hole.")
    ['Step 1: tidy up the spot in the centre point', 'but before that drill out a hole.']
    >>> split_clause("Prior to fixing a screw, cut a round hole.")
    ['Prior to fixing a screw', 'cut a round hole.']
    >>> split_clause("Wipe the spot with a cloth")
    ['Wipe the spot with a cloth']
    """
    cuts: set[int] = set()
    lead = _LEADING_SUB.match(text)
    if lead and lead.end() < len(text.rstrip(" .!?")):
        cuts.add(lead.end())
    cuts.update(m.start() for m in _SPLIT.finditer(text) if m.start() > 0)
    cuts.update(m.start() for m in _AND.finditer(text) if m.start() > 0)
    cuts.update(m.end() for m in _AFTER_A_STATE.finditer(text) if m.end() < len(text))
    cuts.update(m.start() for m in _SO_OR_BUT.finditer(text) if m.start() > 0)
    cuts.update(m.start() for m in _SO_A.finditer(text) if m.start() > 0)
    # "there is no hole yet so the drill first": "so" before the tool that stands for the step
    cuts.update(m.start() for m in _SO_THE.finditer(text)
                if m.start() > 0 and LEXICON.find("tool", words(text[m.end():])[:2]))
    cuts.update(m.start() for m in _BUT_NOT.finditer(text) if m.start() > 0)
    cuts.update(m.start() for m in _BUT_STEP.finditer(text) if m.start() > 0)
    cuts.update(m.start() for m in _COMMA.finditer(text) if m.start() > 0)
    # "Here is what you need to do: drill a hole" (not the list marker of "Step 1: ...").
    cuts.update(m.end() for m in _COLON.finditer(text) if len(words(text[:m.start()])) >= 3 and m.end() < len(text))
    cuts.update(m.end() for m in _SEMICOLON.finditer(text) if m.start() > 0 and m.end() < len(text))
    # (not inside a spot's name: "the upper | right first" is "the upper right, first")
    cuts = {c for c in cuts if not (words(text[c:])[:1] == ["right"] and words(text[:c])[-1:] in _SPOT_SIDES)}
    if not cuts:
        return [text]
    parts, last = [], 0
    for c in sorted(cuts):
        parts.append(text[last:c])
        last = c
    parts.append(text[last:])
    return [q for q in (p.strip(" ,") for p in parts) if words(q)]


# A clause that states only the first action of an install ("take a screw", "pick up one screw") is
# part of the install step next to it, not a second install (the action sequence's "take screw").
_PREPARATORY = re.compile(r"^\W*" + _VOCATIVE + r"(?:and\s+|then\s+|first\s+|now\s+|please\s+)*"
                          r"(?:take|pick up|pick|grab|get|fetch)"
                          r"\s+(?:a|the|one|another|some)?\s*(?:new\s+|single\s+|fresh\s+)?screws?"
                          r"(?:\s+(?:from|off|out of)\s+(?:the\s+)?\w+)?\W*$")


# A statement of need ("the board needs a hole at the upper right") or a back-reference ("and tighten
# it", "so drill one") next to a step of the same sub-goal in the same sentence is that step mentioned
# twice; "again", "another", "twice" or a spot of its own make it a second step.
_NEED = re.compile(r"^\W*(?:the \w+|this \w+|that \w+|it|we|i|our \w+)\s+(?:really\s+|still\s+|also\s+)?"
                   r"(?:needs?|requires?|wants?|should get|must get)\b")
_BACKREF = re.compile(r"\b(?:it|them|one|that one|this one)\W*(?:please\W*)?$")
_REPEAT = re.compile(r"\b(?:again|another|twice|once more|second|more than once|as well|too|also)\b")


def _same_step(text: str) -> bool:
    t = _norm(text)
    if _REPEAT.search(t) or LEXICON.find("spot", t):
        return False
    return bool(_NEED.search(t) or _BACKREF.search(t.rstrip(" .!")))


# --- the skeleton ------------------------------------------------------------------------------------------

_TRAILING_ADVERB = re.compile(r"(?:\bthen|\band|,)\s+(right|just|immediately|straight|directly)\W*$", re.IGNORECASE)
_OPENS_AFTER = re.compile(r"^\W*after\b", re.IGNORECASE)


def _rejoin_adverbs(texts: Sequence[str]) -> list[str]:
    """Give a clause that opens with "after" the adverb the parser left at the end of the clause before
    ("..., then right" | "after pop a screw in"), so that "right after" reads as "right afterwards".

    >>> _rejoin_adverbs(["Wipe the chips away, then right", "after pop a screw in."])
    ['Wipe the chips away, then right', 'right after pop a screw in.']
    """
    out = list(texts)
    for i in range(1, len(out)):
        m = _TRAILING_ADVERB.search(texts[i - 1])
        if m and _OPENS_AFTER.search(texts[i]):
            out[i] = f"{m.group(1)} {texts[i].lstrip()}"
    return out


def skeleton_from_labels(texts: Sequence[str], labels: Sequence[str],
                         sentences: Sequence[int] | None = None,
                         negated: Sequence[bool] | None = None) -> Skeleton:
    """The plan skeleton from the units' texts and labels, in text order (module docstring).

    Parameters
    ----------
    texts : sequence of str
        The clause units of one instruction, in text order.
    labels : sequence of str
        The detector's label of each unit (a sub-goal or ``Other``).
    sentences : sequence of int, optional
        The sentence index of each unit (the "same sentence" of rule 1); default: one sentence each.
    negated : sequence of bool, optional
        Units the parse found negated (:func:`negated_by_parse`), dropped like those :func:`is_negated`
        finds: a negated unit is no step and grounds no formula.
    """
    if len(texts) != len(labels):
        raise ValueError("one label per unit")
    texts = _rejoin_adverbs(texts)
    sent = list(sentences) if sentences is not None else list(range(len(texts)))
    events, dropped, extras, done_first, follows = _events_of(texts, labels, sent, negated)
    events = _with_continuations_merged(events)
    order, precedes = _rule1_subordinate_clauses(list(events))
    order = _with_subordinate_repeats_merged(order)
    order, after_a_step = _rule2_before_that(order, precedes)
    order = _rule2_in_between(order)
    order = _rule3_first_and_finally(order, done_first, after_a_step, follows, precedes)
    order = _attach(order, extras)
    return Skeleton(events=tuple(order), dropped=tuple(dropped))


def _events_of(texts: Sequence[str], labels: Sequence[str], sent: Sequence[int],
               negated: Sequence[bool] | None
               ) -> tuple[list[Event], list[Event], list[tuple[int, str, int]], set[int], dict[int, int]]:
    """The units' steps in text order, the negated ones dropped, the clauses that only state MES or a spot
    (``extras``), the clauses that put the step before them first, and the steps done right after a step
    named before them (``follows``: position -> the named step's position) (:func:`skeleton_from_labels`)."""
    events: list[Event] = []
    dropped: list[Event] = []
    extras: list[tuple[int, str, int]] = []
    done_first: set[int] = set()  # clauses that put the step before them first ("..., do that first")
    follows: dict[int, int] = {}  # "..., after drilling sweep it": the sweep is done right after the drill
    for pos, (text, label) in enumerate(zip(texts, labels, strict=True)):
        if label not in SUBGOALS:
            if "do-that-first" in order_cues(_norm(text)):
                done_first.add(pos)
            if states_mes(text) or spot_context(text) is not None:
                extras.append((pos, text, sent[pos]))
            continue
        ev = Event(label, (text,), sent[pos], pos)
        if is_negated(text, label) or (negated is not None and negated[pos]):
            dropped.append(ev)
            continue
        alone = not any(lab in SUBGOALS and sent[k] == sent[pos] for k, lab in enumerate(labels) if k != pos)
        if alone and only_an_anchor(text, label) and any(e.subgoal == label for e in events):
            # "Drill a hole, and then clean up the chips with the air hose. With the air hose, after drilling": in a
            # sentence of its own, the step named before as the anchor of another; what it states goes to the step
            # it fits
            extras.append((pos, text, sent[pos]))
            continue
        embedded = _embedded(text, label)
        if embedded is None:
            events.append(ev)
            continue
        cue, fragment, other = embedded
        sub = Event(other, (fragment,), sent[pos], pos)
        # The clause without the fragment: its own cue and MES are what is left.
        k = _norm(text).find(fragment)
        rest = (text[:k] + text[k + len(fragment):]).strip(" ,;") if k >= 0 else text
        ev = Event(label, (rest or text,), sent[pos], pos)
        # "drill it first then put the screw, dont forget clean after the drilling": a step after one named before
        # comes right after it (the fragment is that step's), not after the steps said between
        named = [k for k, e in enumerate(events) if e.subgoal == other] if cue == "after" else []
        # (unless a step of its own sub-goal was said between: "drill the center | after cleaning it. then finally clean
        # again after the drilling" keeps the first clean where its own cue puts it; one that its cue puts before the
        # named step is not between: "Finally drill. Before that clean it. after drilling sweep")
        if named and label != other and not any(e.subgoal == label and cue_of(e.texts[0]) != "before-that"
                                                for e in events[named[-1] + 1:]):
            k = named[-1]
            events[k] = Event(other, (*events[k].texts, fragment), events[k].sentence, events[k].position)
            events.insert(k + 1, ev)
            follows[ev.position] = events[k].position
            continue
        events.extend([sub, ev] if cue == "after" else [ev, sub])
    return events, dropped, extras, done_first, follows


def _with_continuations_merged(events: list[Event]) -> list[Event]:
    """The steps with each clause that only continues its neighbour's step merged into it."""
    # A clause without a keyword of its own right after a step of its label continues it ("do it firmly").
    # ("take a drilling machine and make a hole": the first names only the tool).
    merged: list[Event] = []
    for idx, ev in enumerate(events):
        prev = merged[-1] if merged else None
        nxt = events[idx + 1] if idx + 1 < len(events) else None
        lone = (not own_keywords(ev.texts[0]) or _PREPARATORY.search(_norm(ev.texts[0])) is not None
                or _same_step(ev.texts[0])) and cue_of(ev.texts[0]) is None and not asks_to_repeat(ev.texts[0])
        if lone and prev is not None and prev.subgoal == ev.subgoal and prev.sentence == ev.sentence:
            merged[-1] = Event(prev.subgoal, (*prev.texts, *ev.texts), prev.sentence, prev.position)
        elif (lone and nxt is not None and nxt.subgoal == ev.subgoal and nxt.sentence == ev.sentence
              and not asks_to_repeat(nxt.texts[0])):  # ("use the rag on it, then the upper one same way": two spots)
            events[idx + 1] = Event(nxt.subgoal, (*nxt.texts, *ev.texts), nxt.sentence, ev.position)
        else:
            merged.append(ev)
    return merged


def _rule1_subordinate_clauses(order: list[Event]) -> tuple[list[Event], dict[int, int]]:
    """Rule 1: a subordinate clause ("before ...", "after ...") moves to its side of its main clause; also the
    "after" clauses moved before their main clause (position -> the main clause's position), whose steps go
    wherever a later cue puts the main clause's ("drill one first, after you have blown the dirt off": both
    first)."""
    # Rule 1: subordinate clauses within a sentence.
    precedes: dict[int, int] = {}
    i = 0
    while i < len(order):
        ev = order[i]
        cue = cue_of(ev.texts[0])
        moved = False
        if cue in ("before", "after"):
            j = i + 1 if i + 1 < len(order) and order[i + 1].sentence == ev.sentence else None
            k = i - 1 if i > 0 and order[i - 1].sentence == ev.sentence else None
            # A subordinate clause after a main clause belongs to it ("Wipe the spot before drilling,
            # and wipe it again"); one that opens the sentence belongs to the clause after it, and so does one
            # after a clause of its own step ("it needs a hole, and before you drill, clean it").
            main = k if k is not None and not (order[k].subgoal == ev.subgoal and j is not None) else j
            if main is not None:
                if cue == "before" and main == j:
                    # one that opens the sentence goes after all of the sentence's main clauses, up to one with a cue
                    # or its own step ("Before you put the screw in, drill a hole there, and brush off the chips")
                    last = _end_of_main_clauses(order, j, ev) if k is None else j
                    order[i:last + 1] = [*order[i + 1:last + 1], ev]
                    # (the main clauses' own cues are read next: "brush off the chips | after drilling")
                    i = i if last > j else last + 1
                    continue
                elif cue == "after" and main == k and not _follows_the_step_before(ev.texts[0]):
                    if words(_norm(ev.texts[0]))[:1] == ["after"]:  # (not "when it's clean drill it": a main clause)
                        precedes[ev.position] = order[k].position
                    order[i], order[k] = order[k], order[i]
                    moved = True
        i += 2 if moved else 1
    return order, precedes


def _end_of_main_clauses(order: Sequence[Event], j: int, sub: Event) -> int:
    """The last of the events from ``j`` on that a subordinate "before" clause opening their sentence governs: of
    its sentence, of other steps than its own, without a cue of their own (:func:`_rule1_subordinate_clauses`)."""
    last = j
    while last + 1 < len(order) and order[last + 1].sentence == sub.sentence and order[last + 1].subgoal != sub.subgoal:
        text = order[last + 1].texts[0]
        anchor = only_an_anchor(text, order[last + 1].subgoal)  # ("brush off the chips | after drilling": the brush's)
        if not anchor and (cue_of(text) is not None or SEQUENCE_WORDS & set(words(_norm(text))[:2])):
            break
        last += 1
    return last


def _follows_the_step_before(text: str) -> bool:
    """Whether a clause opens with "then", or with the completion of the step before it ("and when you're done"): its
    step comes after the one said before it, whatever "after" or "once" clause it holds ("brush it off, then once it's
    clean screw a screw in", "Drill a hole and when your done clean the chips off": main clauses, not subordinate
    ones)."""
    ws = words(_norm(text))
    if ws[:1] == ["then"] or ws[:2] == ["and", "then"]:
        return True
    ws = ws[1:] if ws[:1] == ["and"] else ws
    if ws[:1] not in (["when"], ["once"], ["after"]):
        return False
    rest = [w for w in ws[1:4] if w not in _COMPLETION_FILLERS]
    return rest[:1] in (["done"], ["finished"], ["through"], ["complete"])


#: Words between "when" and "done" in "when you're done", "once it is finished".
_COMPLETION_FILLERS = frozenset({"you", "your", "re", "are", "it", "s", "is", "have", "ve", "we", "all"})


def _with_subordinate_repeats_merged(order: list[Event]) -> list[Event]:
    """The steps with each subordinate clause that refers to a neighbouring step of its sub-goal merged into it."""
    # A subordinate clause next to a step of its own sub-goal (in execution order) refers to that step:
    # "Drill a hole. Once the hole is drilled, install ..." or "Before you drill, wipe. Then drill ...".
    # A subordinate clause after its main clause ("..., so clean it before you drill.") speaks within its
    # sentence: it is not the step of the next sentence (the step resolver merges repeats at one spot).
    postposed = {e.position for e in order if cue_of(e.texts[0]) in ("before", "after") and any(
        o.sentence == e.sentence and o.position < e.position and cue_of(o.texts[0]) is None for o in order)}
    i = 0
    while i < len(order):
        ev = order[i]
        if cue_of(ev.texts[0]) in ("before", "after") and not asks_to_repeat(ev.texts[0]):  # (a repeat: another spot)
            for k in (i - 1, i + 1):
                # Only across sentences: "After you clean the dust, clean the mess" is two steps.
                if (0 <= k < len(order) and order[k].subgoal == ev.subgoal and order[k].sentence != ev.sentence
                        and not (ev.position in postposed and order[k].position > ev.position)):
                    other = order[k]
                    order[k] = Event(other.subgoal, (*other.texts, *ev.texts), other.sentence, other.position)
                    del order[i]
                    break
            else:
                i += 1
            continue
        i += 1
    return order


def _rule2_before_that(order: list[Event], precedes: dict[int, int]) -> tuple[list[Event], set[int]]:
    """Rule 2 ("before that", an opening "first" after a step); also the positions of those "first" clauses. A
    "before that" step is noted in ``precedes`` (position -> the step it goes right before), so that it goes
    wherever a later cue puts that step ("drilling comes first, and it's dirty too, so a clean up before that")."""
    # Rule 2: "before that" moves a step before the step mentioned just before it. So does a clause that
    # opens with "first" after another step of its sentence: "Install a screw, (but) first of all wipe off
    # the chips" (the parser often leaves the "but" with the clause before).
    after_a_step = {e.position for e in order
                    if "opens-first" in order_cues(_norm(e.texts[0])) and cue_of(e.texts[0]) is None
                    and any(o.sentence == e.sentence and o.position < e.position for o in order)}
    # A "before that" that opens its sentence goes before all the steps of the sentence before it ("After
    # drilling, put a screw in. But first clean it": clean, drill, install).
    opens = {min(e.position for e in order if e.sentence == s) for s in {e.sentence for e in order}}
    i = 1
    while i < len(order):
        before_that = cue_of(order[i].texts[0]) == "before-that" or order[i].position in after_a_step
        # (a step said before it is done before it: not necessarily the one right before, which an "after drilling"
        # may have put there: "Drill. But first sweep. After drilling clean it again": sweep, drill, clean)
        if before_that and any(e.position < order[i].position for e in order[:i]):
            # Before the step *mentioned* just before it, wherever an earlier cue has put that one ("Install the
            # screw. Before that you have to drill, but first clean": clean, drill, install).
            cur = order.pop(i)
            # ("Spot should be cleaned | and drilled before hand": the cue of a bare conjunct is its pair's too)
            pair = [order.pop(i - 1)] if _shares_the_cue(order[i - 1], cur) else []
            i -= len(pair)
            first = pair[0] if pair else cur
            just_before = max((e.position for e in order if e.position < first.position), default=None)
            if just_before is None:  # nothing said before the pair: it stays
                order[i:i] = [*pair, cur]
                i += len(pair) + 1
                continue
            k = min(i - 1, min(j for j, e in enumerate(order) if e.position == just_before))
            order[k:k] = [*pair, cur]
            said = order[k + len(pair) + 1].sentence
            while (not pair and order[k].position in opens and k > 0 and order[k - 1].sentence == said
                   and order[k - 1].position < order[k].position and order[k].sentence == said + 1):
                order[k - 1], order[k] = order[k], order[k - 1]
                k -= 1
            if cue_of(cur.texts[0]) == "before-that":
                if k + len(pair) + 1 < len(order):
                    precedes[cur.position] = order[k + len(pair) + 1].position
                i += _with_conjuncts(order, k + len(pair))
            i += len(pair)
        i += 1
    return order, after_a_step


def _shares_the_cue(prev: Event, cur: Event) -> bool:
    """Whether the step said right before a "before that" clause that opens with "and" or a bare participle (the
    parser may cut the "and" off) is its conjunct, with no cue of its own ("Spot should be cleaned | and drilled
    before hand": both beforehand)."""
    first = words(_norm(cur.texts[0]))[:1]
    bare = first == ["and"] or (bool(first) and first[0].endswith("ed") and bool(LEXICON.find("subgoal", first)))
    return (bare and prev.sentence == cur.sentence and prev.position == cur.position - 1
            and cue_of(prev.texts[0]) is None and not order_cues(_norm(prev.texts[0])))


#: Words that put a clause's step in a sequence ("then screwdriver", "so driller first", "clean it later").
SEQUENCE_WORDS = ORDER_WORDS
#: The verbs a conjoined imperative may open with besides the step verbs ("and put", "give it a wipe").
_IMPERATIVES = STEP_VERBS | frozenset({"put", "make", "give", "get", "take", "use"})


def _with_conjuncts(order: list[Event], k: int) -> int:
    """Move the conjuncts of the "before that" step moved to ``k`` (the imperatives said right after it in its
    sentence, with no cue or sequence word of their own) right after it: "Finally install a screw, but before that
    drill a hole there and blow the chips off" does both before the screw; "..., but before that drill a hole,
    then clean the spot" does not. Returns how many moved."""
    cur, moved = order[k], 0
    while True:
        j = next((j for j, e in enumerate(order) if e.position == cur.position + moved + 1), None)
        if j is None or order[j].sentence != cur.sentence:
            return moved
        text = _norm(order[j].texts[0])
        ws = words(text)
        while ws and ws[0] in ("and", "also", "please"):
            ws = ws[1:]
        # ("but first drill, and after drilling clean the chips off": a conjunct done right after the moved step)
        embedded = _embedded(text, order[j].subgoal) if _EMBEDDED.match(" ".join(ws)) else None
        anchored = embedded is not None and embedded[2] == cur.subgoal
        if not anchored and (not ws or ws[0] not in _IMPERATIVES or (SEQUENCE_WORDS | {"again"}) & set(ws)
                             or cue_of(text) is not None or order_cues(text)):
            return moved
        conjunct = order.pop(j)
        order.insert(order.index(cur) + moved + 1, conjunct)
        moved += 1


def _rule2_in_between(order: list[Event]) -> list[Event]:
    """Rule 2 (in between): an "in between" step goes between the last two steps said before it, in the order they
    are done ("Install a screw after you drill the hole. In between wipe the chips away": drill, wipe, install)."""
    for ev in [e for e in order if "in-between" in order_cues(_norm(e.texts[0]))]:
        said_before = [j for j, e in enumerate(order) if e.position < ev.position]
        if len(said_before) < 2:
            continue
        last = order[max(said_before)]  # done last of them: the step goes just before it
        order.remove(ev)
        order.insert(order.index(last), ev)
    return order


def _rule3_first_and_finally(order: list[Event], done_first: set[int], after_a_step: set[int],
                              follows: Mapping[int, int], precedes: Mapping[int, int]) -> list[Event]:
    """Rule 3: "first" / "finally" (a stable sort by rank); a step done right after a named one takes its rank
    ("Finally drill the center. Before that clean it. after drilling sweep": clean, drill, sweep), and so does one
    done right before its main clause's (rule 1)."""
    # Rule 3: "first" / "finally" (stable). A clause that *opens* with the cue frames the rest of its
    # sentence: "To wrap up, tighten a screw, then dust the spot" ends with both steps, in that order.
    # "sweep it with the sweeper, yeah, do that first": the step just before such a clause comes first.
    firsts = {max((e.position for e in order if e.position < pos), default=-1) for pos in done_first}
    ranks = [0 if e.position in firsts else 1 if e.position in after_a_step else rank_of(e.texts[0]) for e in order]
    for i in range(1, len(order)):
        prev = order[i - 1]
        if (ranks[i] == 1 and ranks[i - 1] != 1 and prev.sentence == order[i].sentence
                and {"opens-first", "opens-last"} & order_cues(_norm(prev.texts[0]))):
            ranks[i] = ranks[i - 1]
    # ("so cleaning | and drilling have to happen first": the cue of a bare conjunct is its pair's too)
    by_position = {e.position: k for k, e in enumerate(order)}
    for i, e in enumerate(order):
        k = by_position.get(e.position - 1)
        if ranks[i] in (-1, 0) and k is not None and ranks[k] == 1 and _shares_the_cue(order[k], e):
            ranks[k] = ranks[i]
    at = {e.position: i for i, e in reversed(list(enumerate(order)))}
    anchor = {i: at[follows[e.position]] for i, e in enumerate(order)
              if ranks[i] == 1 and follows.get(e.position) in at and at[follows[e.position]] != i}
    main = {i: at[precedes[e.position]] for i, e in enumerate(order) if ranks[i] == 1 and i not in anchor
            and precedes.get(e.position) in at and at[precedes[e.position]] not in (i, *anchor)
            and ranks[at[precedes[e.position]]] < 1}  # (where a cue moves it first: "finally" moves it last anyway)
    keys = {i: (ranks[anchor[i]], anchor[i], 1 + i) if i in anchor else (ranks[main[i]], main[i], i - len(order))
            if i in main else (ranks[i], i, 0) for i in range(len(order))}
    return [order[i] for i in sorted(range(len(order)), key=keys.__getitem__)]


# "For this use the soft brush", "You will need the drilling arm", "Do it slowly", "and keep the tools
# away": MES for a step.
_MES_CLAUSE = re.compile(r"^\W*(?:(?:step\s*)?\d+\W*)?(?:and\s+|then\s+|also\s+)?(?:for (?:this|that|it),?\s+)?"
                         r"(?:please\s+|kindly\s+)?(?:use|using|take|grab|with|do (?:it|this|that|so)|go|keep)\b"
                         r"|\byou(?:'ll| will)? need\b|\byou should use\b")


def states_mes(text: str) -> bool:
    """Whether a clause without a sub-goal gives a step's tool or requirement (not a remark or question):
    "Perhaps use the cloth", "A brush should do the trick", "Nice and slowly", "be careful"; not "the brush
    is missing" or "No cloth on the rack"."""
    t = _norm(text)
    if "?" in t or is_negated(t):
        return False
    toks = words(t)
    if requirement_mentions(toks):
        return True
    tools = LEXICON.find("tool", toks)
    return bool(tools) and (_MES_CLAUSE.search(t) is not None or not all(unusable(m, toks) for m in tools))


#: Words that say, right after a tool, that it is not there to use ("the brush is missing", "the rag isn't
#: there"), and the verbs "not" must follow for that ("with the brush, not the rag" is no absence).
ABSENT_WORDS = frozenset({"missing", "gone", "absent", "broken", "unavailable"})
_BE = frozenset({"is", "are", "was", "were", "isn", "aren", "wasn", "s"})  # "s": "the broom's not there"
ABSENT_BEFORE = frozenset({"no", "without"})
_NOT_THERE = frozenset({"there", "here", "rack", "available", "around"})
_LINKING_TO_ABSENT = _BE | frozenset({"seems", "seem", "appears", "appear", "looks", "to", "be", "have", "has",
                                      "been", "gone", "went", "got", "s"})


def said_absent(m: Mention, toks: Sequence[str], repaired: bool = False) -> bool:
    """Whether the text says the tool of mention ``m`` is not there ("the rag isn't there", "no brush"); a
    "no" before it that repairs a tool just named ("the brush, no, the broom": ``repaired``) does not.

    >>> from exeplan.vocabulary import LEXICON
    >>> toks = words("the rag isn't there so use the cloth")
    >>> [said_absent(m, toks) for m in LEXICON.find("tool", toks)]
    [True, False]
    >>> toks = words("I was going to say air hose but it's not on the rack, so use the rag")
    >>> [said_absent(m, toks) for m in LEXICON.find("tool", toks)]
    [True, False]
    >>> toks = words("use the brush, it's not very dirty")
    >>> [said_absent(m, toks) for m in LEXICON.find("tool", toks)]
    [False]
    >>> toks = words("sweep it with the brush no the broom")
    >>> [m.value for m in corrected(LEXICON.find("tool", toks), toks)]
    ['broom']
    """
    after = toks[m.end:m.end + 3]  # words() splits "isn't" into "isn", "t"
    before = set(toks[max(0, m.start - 2):m.start])
    negated_be = bool(after) and after[0] in _BE and bool({"not", "t"} & set(after))
    # "I was going to say air hose but it's not on the rack": the tool's absence said of a pronoun after it
    k = m.end + (toks[m.end:m.end + 1] in (["but"], ["and"], ["though"]))
    said_of_it = toks[k:k + 1] in (["it"], ["that"], ["they"]) and toks[k + 1:k + 2] in (["s"], ["is"], ["isn"])
    negated_be = negated_be or (said_of_it and bool({"not", "t"} & set(toks[k + 1:k + 4]))
                                and bool(_NOT_THERE & set(toks[k + 2:k + 6])))  # not "it's not dirty"
    # "the brush seems to be absent", "the rag appears to have gone missing": a linking verb before the word.
    linked = toks[m.end:m.end + 6]
    k = next((i for i, w in enumerate(linked) if w in ABSENT_WORDS), None)
    seems = k is not None and all(w in _LINKING_TO_ABSENT for w in linked[:k])
    return bool(ABSENT_WORDS & set(after)) or seems or negated_be or bool(ABSENT_BEFORE & before and not repaired)


#: Words before a tool that refuse it ("don't bother with the brush", "instead of the broom", "not the rag").
REFUSED_BEFORE = frozenset({"bother", "skip", "instead", "rather", "avoid", "not"})
_DETERMINERS = frozenset({"the", "a", "an", "your", "that", "this", "with", "of", "than",
                          "looking", "searching", "for"})  # "dont bother looking for the rag"


def unusable(m: Mention, toks: Sequence[str], repaired: bool = False) -> bool:
    """Whether the text says the tool of mention ``m`` is not there (:func:`said_absent`) or is not to be used
    ("Dont bother with the brush, just use the rag", "use the air hose instead of the broom", "not the rag").

    >>> from exeplan.vocabulary import LEXICON
    >>> toks = words("don't bother with the broom, use the air hose")
    >>> [unusable(m, toks) for m in LEXICON.find("tool", toks)]
    [True, False]
    """
    k = m.start - 1
    while k >= 0 and toks[k] in _DETERMINERS:
        k -= 1
    return said_absent(m, toks, repaired) or (k >= 0 and toks[k] in REFUSED_BEFORE)




def spot_context(text: str) -> str | None:
    """``"heading"`` for a clause without a step that names one spot as a heading ("Sequence for bottom-right:",
    "ctr:"), ``"repair"`` for one that corrects the spot just said ("sorry, I mean the center"), ``"spot"`` for
    one that describes it ("Center is dirty.", "UR no hole yet"), else None. A heading's spot is that of the
    steps under it, a repair's that of the step before it, a description's that of the step after it."""
    t = _norm(text)
    ws = words(t)
    spots = corrected(LEXICON.find("spot", ws), ws)  # "like the upper right, but on the bottom right"
    if "?" in t or not spots or _LEFT_ALONE & set(ws) or all(_waived_spot(ws, m) for m in spots):
        # a question, or a spot left alone ("the middle one is messy too but leave it alone", "No need to bother with
        # the center spot")
        return None
    if len({m.value for m in spots}) > 1 and not FOCUS_WORDS & set(ws[spots[0].end:spots[-1].start]):
        return None  # two spots and no "now" between them: not one step's ("the center and the upper right")
    if heading(text) is not None or not set(ws) - _SPOT_WORDS - {w for m in spots for w in ws[m.start:m.end]}:
        return "heading"  # "Sequence for bottom-right:", "bottom right again.": the steps under it are there
    return "repair" if ws and ws[0] in REPAIR_WORDS else "spot"  # "sorry, I mean ...", not "I'm sorry to say"


def _waived_spot(ws: Sequence[str], spot: Mention) -> bool:
    """Whether a negation or omission ends at most four words before ``spot`` with no step word between ("no need
    to bother with the center spot", "don't touch the center"): the spot is waived, not described."""
    between = LEXICON.find("subgoal", ws[:spot.start]) + LEXICON.find("tool", ws[:spot.start])
    return any(kind in ("negation", "omission") and 0 <= spot.start - end <= 4
               and not any(end <= k.start < spot.start for k in between)
               for kind, _, end, _, _ in _negation_spans(tuple(ws)))


#: Words of a spot left alone or for later ("... too but leave it", "can stay as it is"): its clause gives no step
#: its spot.
_LEFT_ALONE = frozenset({"alone", "later", "ignore", "untouched", "tomorrow", "leave", "stay", "stays"})


#: Words that may stand beside a spot's name in a clause that is only the name ("bottom right again.").
_SPOT_WORDS = frozenset({"the", "spot", "again", "now", "then", "ok", "okay", "so", "this", "time", "one", "first",
                         "next", "and", "at", "on", "for", "in"})


def _attach(order: list[Event], extras: list[tuple[int, str, int]]) -> list[Event]:
    """Add each MES clause to the step it serves: of the steps its tool fits, one of its own sentence (the
    nearest before it, else the nearest after: "Gently, put one in"), else the nearest step mentioned before
    it, else the nearest after; a spot described, to the next step; a heading, to every step after it."""
    if not extras or not order:
        return order
    from exeplan.vocabulary import TOOLS_FOR

    out = list(order)
    for pos, text, sentence in extras:
        context = None if states_mes(text) else spot_context(text)
        if context is not None:  # a spot described, a heading or a repair: the step(s) it speaks of
            later = sorted((i for i, e in enumerate(out) if e.position > pos), key=lambda i: out[i].position)
            earlier = sorted((i for i, e in enumerate(out) if e.position < pos), key=lambda i: -out[i].position)
            targets = {"heading": later, "spot": later[:1], "repair": earlier[:1]}[context]
            for i in targets:
                e = out[i]
                out[i] = Event(e.subgoal, (*e.texts, text), e.sentence, e.position)
            continue
        tools = {m.value for m in LEXICON.find("tool", text)}
        fits = [i for i, e in enumerate(out) if not tools or tools & set(TOOLS_FOR[e.subgoal])]
        own = [i for i in fits if out[i].sentence == sentence]
        before = [i for i in own or fits if out[i].position < pos]
        after = [i for i in own or fits if out[i].position > pos]
        target = (max(before, key=lambda i: out[i].position) if before else
                  min(after, key=lambda i: out[i].position) if after else None)
        if target is not None:
            e = out[target]
            out[target] = Event(e.subgoal, (*e.texts, text), e.sentence, e.position)
    return out
