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
   step.
3. "first", "to begin", "start by" put a step before every step without such a cue; "finally",
   "lastly", "in the end", "at last" after every step without one (a stable sort, so mention order
   decides the rest).

A unit is negated ("do not clean afterwards", "no need to drill") when it has a negation before its
sub-goal keyword and is not a reminder ("don't forget to clean").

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
from collections.abc import Sequence
from dataclasses import dataclass

from exeplan.vocabulary import LEXICON, SUBGOALS, formulas_of, words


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

# A clause's lead: list markers ("1-", "Step 2:"), connectives, then the cue word.
_LEAD = (r"^\W*(?:(?:step\s*)?\d+\s*[-.):]*\s*)?\W*(?:and\s+|but\s+|then\s+|so\s+)?"
         r"(?:just\s+|only\s+|right\s+|exactly\s+|immediately\s+|directly\s+|\w+ly\s+)?")
_BEFORE_START = re.compile(_LEAD + r"(?:before|prior to|until)\b"
                           r"(?!\s+(?:that|this|it|doing so|you do that|doing that)\b)")
_AFTER_START = re.compile(_LEAD + r"(?:after|once|when|whenever|as soon as|having|following)\b"
                          r"(?!\s+(?:that|this|it)\b)")
_BEFORE_THAT = re.compile(r"\b(?:before (?:that|this|it|doing so|you do that|doing that|you do so)"
                          r"|prior to (?:that|this|doing so|it)|but first|first of all,? though|beforehand"
                          r"|in advance|ahead of (?:that|this|time)|earlier)\b")
_FIRST = re.compile(r"\b(?:first|firstly|first of all|to begin|to start|begin by|start by|start with"
                    r"|begin with)\b")
_FINALLY = re.compile(r"\b(?:finally|lastly|last of all|in the end|at the end|at last|to finish"
                      r"|as a last step|last step)\b")
# Bare "no" is not a negation of the step ("make sure no dust remains"); "no need to" is.
_NEGATION = re.compile(r"\b(?:do not|don'?t|doesn'?t|does not|never|no need to|needn'?t|not necessary to|"
                       r"should not|shouldn'?t|must not|mustn'?t|not)\b")
_REMINDER = re.compile(r"\b(?:do not|don'?t|never) (?:forget|fail|neglect)\b|\bnot forget\b|\bno matter\b")


def _norm(text: str) -> str:
    return " ".join(text.lower().replace("’", "'").split())


def is_negated(text: str) -> bool:
    """Whether the clause negates its sub-goal: a negation word before the first sub-goal keyword.

    >>> is_negated("do not clean afterwards"), is_negated("don't forget to clean"), is_negated("clean it")
    (True, False, False)
    >>> is_negated("make sure no dust remains after you clean")
    False
    """
    t = _norm(text)
    if _REMINDER.search(t):
        return False
    kw = LEXICON.find("subgoal", t)
    toks = words(t)
    if not kw:
        return False
    # Only the few words before the keyword: "do not ... afterwards" negates, a far "not" does not.
    head = " ".join(toks[max(0, kw[0].start - 4): kw[0].start])
    head = head.replace("don t", "don't").replace("doesn t", "doesn't").replace("shouldn t", "shouldn't")
    return bool(_NEGATION.search(head))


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
    return _cue(text)


_BUT_FIRST = re.compile(r"^\W*but\b.*\bfirst\b")


def _cue(text: str) -> str | None:
    t = _norm(text)
    # "..., but create a hole first": before the step just mentioned, not before every step.
    if _BEFORE_THAT.search(t) or _BUT_FIRST.search(t):
        return "before-that"
    if _BEFORE_START.search(t):
        return "before"
    if _AFTER_START.search(t):
        return "after"
    return None


def _rank(text: str) -> int:
    t = _norm(text)
    if _BUT_FIRST.search(t):
        return 1
    if _FINALLY.search(t):
        return 2
    if _FIRST.search(t):
        return 0
    return 1


# "Fix a screw after drilling a hole": a gerund after a temporal preposition inside one clause.
_EMBEDDED = re.compile(r"\b(after|before|once|prior to)\s+(?:you\s+|we\s+)?(?:have\s+|are\s+)?(\w+ing|\w+ed)\b"
                       r"[^,.;]*")


def _embedded(text: str, label: str) -> tuple[str, str, str] | None:
    """``(cue, fragment, sub-goal)`` of a step named inside a clause by "after/before + gerund", if any.

    >>> _embedded("Fix a screw after drilling a hole.", "InstallScrew")
    ('after', 'after drilling a hole', 'DrillHole')
    """
    t = _norm(text)
    m = _EMBEDDED.search(t)
    if m is None:
        return None
    kws = LEXICON.find("subgoal", words(m.group(2)))
    if not kws or kws[0].value == label:
        return None
    cue = "before" if m.group(1) in ("before", "prior to") else "after"
    return cue, m.group(0).strip(), kws[0].value


# Connectives that open a second step inside one parsed clause (the parser left them together).
_SPLIT = re.compile(r"(?<!\bbut)(?<!\band),?\s+(?=(?:but\s+|and\s+)?(?:before that|before this|before doing so"
                    r"|first\b|once you|once the|after you|before you|when you|as soon as|prior to|after that"
                    r"|afterwards|then|next|followed by|(?:after|before|once|when)\s+(?:\w+ing|the|a)"
                    r"|as soon as)\b)", re.IGNORECASE)
_AND = re.compile(r",?\s+and\s+(?!then\b)", re.IGNORECASE)
_COLON = re.compile(r":\s*")
_SEMICOLON = re.compile(r";\s*")
_COMMA = re.compile(r",\s+")
_LEADING_SUB = re.compile(_LEAD + r"(?:before|after|prior to|once|when|whenever|as soon as|following|until)\b"
                          r"[^,]*,", re.IGNORECASE)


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
    cuts.update(m.start() for m in _COMMA.finditer(text) if m.start() > 0)
    # "Here is what you need to do: drill a hole" (not the list marker of "Step 1: ...").
    cuts.update(m.end() for m in _COLON.finditer(text) if len(words(text[:m.start()])) >= 3 and m.end() < len(text))
    cuts.update(m.end() for m in _SEMICOLON.finditer(text) if m.start() > 0 and m.end() < len(text))
    if not cuts:
        return [text]
    parts, last = [], 0
    for c in sorted(cuts):
        parts.append(text[last:c])
        last = c
    parts.append(text[last:])
    return [q for q in (p.strip(" ,") for p in parts) if words(q)]


# --- the skeleton ------------------------------------------------------------------------------------------

def skeleton_from_labels(texts: Sequence[str], labels: Sequence[str],
                         sentences: Sequence[int] | None = None) -> Skeleton:
    """The plan skeleton from the units' texts and labels, in text order (module docstring).

    Parameters
    ----------
    texts : sequence of str
        The clause units of one instruction, in text order.
    labels : sequence of str
        The detector's label of each unit (a sub-goal or ``Other``).
    sentences : sequence of int, optional
        The sentence index of each unit (the "same sentence" of rule 1); default: one sentence each.
    """
    if len(texts) != len(labels):
        raise ValueError("one label per unit")
    sent = list(sentences) if sentences is not None else list(range(len(texts)))
    events: list[Event] = []
    dropped: list[Event] = []
    extras: list[tuple[int, str]] = []
    for pos, (text, label) in enumerate(zip(texts, labels, strict=True)):
        if label not in SUBGOALS:
            if _states_mes(text):
                extras.append((pos, text))
            continue
        ev = Event(label, (text,), sent[pos], pos)
        if is_negated(text):
            dropped.append(ev)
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
        events.extend([sub, ev] if cue == "after" else [ev, sub])

    # A clause without a keyword of its own right after a step of its label continues it ("do it firmly").
    # ("take a drilling machine and make a hole": the first names only the tool).
    merged: list[Event] = []
    for idx, ev in enumerate(events):
        prev = merged[-1] if merged else None
        nxt = events[idx + 1] if idx + 1 < len(events) else None
        lone = not own_keywords(ev.texts[0]) and _cue(ev.texts[0]) is None
        if lone and prev is not None and prev.subgoal == ev.subgoal and prev.sentence == ev.sentence:
            merged[-1] = Event(prev.subgoal, (*prev.texts, *ev.texts), prev.sentence, prev.position)
        elif lone and nxt is not None and nxt.subgoal == ev.subgoal and nxt.sentence == ev.sentence:
            events[idx + 1] = Event(nxt.subgoal, (*nxt.texts, *ev.texts), nxt.sentence, ev.position)
        else:
            merged.append(ev)
    events = merged

    # Rule 1: subordinate clauses within a sentence.
    order = list(events)
    i = 0
    while i < len(order):
        ev = order[i]
        cue = _cue(ev.texts[0])
        moved = False
        if cue in ("before", "after"):
            j = i + 1 if i + 1 < len(order) and order[i + 1].sentence == ev.sentence else None
            k = i - 1 if i > 0 and order[i - 1].sentence == ev.sentence else None
            # A subordinate clause after a main clause belongs to it ("Wipe the spot before drilling,
            # and wipe it again"); one that opens the sentence belongs to the clause after it.
            main = k if k is not None else j
            if main is not None:
                if cue == "before" and main == j:
                    order[i], order[j] = order[j], order[i]
                    moved = True
                elif cue == "after" and main == k:
                    order[i], order[k] = order[k], order[i]
                    moved = True
        i += 2 if moved else 1

    # A subordinate clause next to a step of its own sub-goal (in execution order) refers to that step:
    # "Drill a hole. Once the hole is drilled, install ..." or "Before you drill, wipe. Then drill ...".
    i = 0
    while i < len(order):
        ev = order[i]
        if _cue(ev.texts[0]) in ("before", "after"):
            for k in (i - 1, i + 1):
                # Only across sentences: "After you clean the dust, clean the mess" is two steps.
                if 0 <= k < len(order) and order[k].subgoal == ev.subgoal and order[k].sentence != ev.sentence:
                    other = order[k]
                    order[k] = Event(other.subgoal, (*other.texts, *ev.texts), other.sentence, other.position)
                    del order[i]
                    break
            else:
                i += 1
            continue
        i += 1

    # Rule 2: "before that" moves a step before the step mentioned just before it.
    i = 1
    while i < len(order):
        if _cue(order[i].texts[0]) == "before-that" and order[i - 1].position < order[i].position:
            order[i - 1], order[i] = order[i], order[i - 1]
        i += 1

    # Rule 3: "first" / "finally" (stable).
    order = [e for _, e in sorted(enumerate(order), key=lambda t: (_rank(t[1].texts[0]), t[0]))]
    order = _attach(order, extras)
    return Skeleton(events=tuple(order), dropped=tuple(dropped))


# "For this use the soft brush", "You will need the drilling arm", "Do it slowly": MES for a step.
_MES_CLAUSE = re.compile(r"^\W*(?:(?:step\s*)?\d+\W*)?(?:and\s+|then\s+|also\s+)?(?:for (?:this|that|it),?\s+)?"
                         r"(?:please\s+|kindly\s+)?(?:use|using|take|grab|with|do (?:it|this|that|so)|go)\b"
                         r"|\byou(?:'ll| will)? need\b|\byou should use\b")


def _states_mes(text: str) -> bool:
    """Whether a clause without a sub-goal gives a step's tool or requirement (not a remark or question)."""
    t = _norm(text)
    if "?" in t or is_negated(t) or not _MES_CLAUSE.search(t):
        return False
    return bool(LEXICON.find("tool", t) or LEXICON.find("req", t))


def _attach(order: list[Event], extras: list[tuple[int, str]]) -> list[Event]:
    """Add each MES clause to the step it serves: the nearest step mentioned before it that its tool
    fits (the nearest after it when none), or for a requirement alone the step just before it."""
    if not extras or not order:
        return order
    from exeplan.vocabulary import TOOLS_FOR

    out = list(order)
    for pos, text in extras:
        tools = {m.value for m in LEXICON.find("tool", text)}
        fits = [i for i, e in enumerate(out) if not tools or tools & set(TOOLS_FOR[e.subgoal])]
        before = [i for i in fits if out[i].position < pos]
        after = [i for i in fits if out[i].position > pos]
        target = (max(before, key=lambda i: out[i].position) if before else
                  min(after, key=lambda i: out[i].position) if after else None)
        if target is not None:
            e = out[target]
            out[target] = Event(e.subgoal, (*e.texts, text), e.sentence, e.position)
    return out


def skeleton_from_units(units: Sequence[object], labels: Sequence[str]) -> Skeleton:
    """:func:`skeleton_from_labels` for parsed units (anything with ``text`` and ``sentence_index``)."""
    return skeleton_from_labels([u.text for u in units], labels,  # type: ignore[attr-defined]
                                [u.sentence_index for u in units])  # type: ignore[attr-defined]
