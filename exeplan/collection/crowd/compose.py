"""Composing a worker's answer to a plan-level HIT from the phrase banks of ``phrasing.py``.

The plan (sub-goals in execution order) is rendered step by step: each step becomes one unit (a
clause) with a verb phrase, maybe a location, a tool and requirements, worded in one of five forms
(imperative, gerund, "you" + base, past participle, bare verb). Consecutive steps are joined by
connectives, separated into sentences with order words, or put into one sentence with a temporal cue
that may reverse the mention order ("Before you drill, wipe the spot"). Openings, lead-ins,
distractors, negations and closings are added around the steps as ``Other`` units. Every choice is a
draw from the worker's habits.

The result is an :class:`Answer`: the text, its sentences (which ``split_sentences`` reproduces) and
the MES triples the text states.

Examples
--------
>>> import numpy as np
>>> from exeplan.collection.crowd.workers import honest_habits
>>> from exeplan.collection.sentences import split_sentences
>>> rng = np.random.default_rng(4)
>>> a = compose_answer(rng, honest_habits(rng), ("DrillHole", "CleanSpot"), "center")
>>> split_sentences(a.text) == [s.text for s in a.sentences]
True
>>> sorted(u.label for s in a.sentences for u in s.units if u.label != "Other")
['CleanSpot', 'DrillHole']
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final, TypeVar

import numpy as np

from exeplan.collection.crowd import phrasing as P
from exeplan.collection.crowd.text import (
    Piece,
    Sentence,
    SentenceBuilder,
    Unit,
    chance,
    misspell_phrase,
    pick,
    pick_weighted,
)
from exeplan.collection.crowd.workers import Habits
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import CLEAN, DRILL, INSTALL, OTHER, TOOLS_FOR

Triple = tuple[str, str, str]
T = TypeVar("T")

@dataclass(frozen=True, slots=True)
class Banks:
    """The phrase banks a composer draws from (the training crowd's by default)."""

    name: str
    verbs: dict[str, tuple[P.Verb, ...]]
    spot_phrases: dict[str, tuple[str, ...]]
    coref_locations: tuple[str, ...]
    tool_words: dict[str, tuple[tuple[str, bool], ...]]
    tool_after: tuple[str, ...]
    tool_before: tuple[str, ...]
    req_words: dict[str, tuple[str, ...]]
    req_after: tuple[str, ...]
    keep_tools_away: tuple[str, ...]


TRAINING_BANKS: Final = Banks(
    name="crowd", verbs=P.VERBS, spot_phrases=P.SPOT_PHRASES, coref_locations=P.COREF_LOCATIONS,
    tool_words=P.TOOL_WORDS, tool_after=P.TOOL_AFTER, tool_before=P.TOOL_BEFORE, req_words=P.REQ_WORDS,
    req_after=P.REQ_AFTER, keep_tools_away=P.KEEP_TOOLS_AWAY)


@dataclass(frozen=True, slots=True)
class Answer:
    """One generated answer: text, sentences (with units), the MES triples it states, template ids."""

    text: str
    sentences: tuple[Sentence, ...]
    mes: tuple[Triple, ...]
    tools: dict[int, str]  # step index -> the tool the text states for it (the world must have it)


@dataclass
class _Step:
    """A step being rendered: what it is and what the text ends up stating for it."""

    index: int
    subgoal: str
    prev: str | None
    spot: str
    mes: list[Triple]
    tool: str | None = None
    after_drill: bool = False  # a DrillHole comes earlier in the plan ("the chips", "into the hole")


def plan_steps(plan: Sequence[str], spot: str) -> list[_Step]:
    """The steps of ``plan`` at ``spot``, ready to be rendered."""
    return [_Step(i, sg, plan[i - 1] if i else None, spot, [], after_drill=DRILL in plan[:i])
            for i, sg in enumerate(plan)]


class Composer:
    """Renders plans into sentences with one worker's habits and a set of phrase banks."""

    def __init__(self, rng: np.random.Generator, habits: Habits, banks: Banks = TRAINING_BANKS) -> None:
        self.rng = rng
        self.h = habits
        self.banks = banks
        self._loc_stated = False

    # --- small choices -------------------------------------------------------------------------

    def _favourite(self, items: Sequence[T], index: int | None) -> T:
        """The worker's favourite of ``items`` (by index) with their loyalty, else any."""
        if index is not None and index < len(items) and chance(self.rng, self.h.loyalty):
            return items[index]
        return pick(self.rng, items)

    def _verb(self, subgoal: str, tool: str | None, form: str = "imp") -> P.Verb:
        verbs = self.banks.verbs[subgoal]
        for _ in range(10):
            v = self._favourite(verbs, self.h.favourite_verb.get(subgoal))
            # A verb that names its tool ("brush off") must not contradict a stated tool, and names it
            # only in its base form: "brushing" is not a tool word of the lexicon.
            if v.tool is None or (tool in (None, v.tool) and form in ("imp", "base", "short")):
                return v
        return next(v for v in verbs if v.tool is None)

    def _object(self, verb: P.Verb, step: _Step) -> str:
        if verb.after_objects and step.after_drill and chance(self.rng, 0.55):
            return pick(self.rng, verb.after_objects)
        return pick(self.rng, verb.objects)

    def _tool_choice(self, subgoal: str) -> str:
        if subgoal == CLEAN:
            if chance(self.rng, self.h.loyalty):
                return self.h.favourite_clean_tool
            return pick(self.rng, TOOLS_FOR[CLEAN])
        return TOOLS_FOR[subgoal][0]

    def _tool_phrase(self, tool: str) -> str:
        words = self.banks.tool_words[tool]
        word, article = self._favourite(words, self.h.favourite_tool_word.get(tool))
        if not article:
            return word
        art = pick(self.rng, P.TOOL_ARTICLES)
        return f"{'an' if art == 'a' and word[0] in 'aeiou' else art} {word}"

    def _loc_phrase(self, spot: str) -> str:
        phrases = self.banks.spot_phrases[spot]
        if chance(self.rng, self.h.loyalty * 0.7):
            # Workers keep their preposition ("in the ..." people, "at the ..." people).
            prep = P.LOC_PREPOSITIONS[self.h.favourite_prep % len(P.LOC_PREPOSITIONS)] + " "
            mine = [p for p in phrases if p.startswith(prep)]
            if mine:
                return pick(self.rng, mine)
        return pick(self.rng, phrases)

    # --- one step ------------------------------------------------------------------------------

    def render_step(self, b: SentenceBuilder, step: _Step, form: str, *, allow_front: bool = True) -> None:
        """Append the pieces of one step's unit (already started by the caller) in ``form``."""
        rng, h = self.rng, self.h
        sg = step.subgoal
        if form == "short":
            self._render_short(b, step)
            return
        tool = self._tool_choice(sg) if chance(rng, h.p_tool) else None
        verb = self._verb(sg, tool, form)
        if verb.tool and tool is None:
            tool = verb.tool
            tool_text = None  # the verb states it
        else:
            tool_text = self._tool_phrase(tool) if tool else None
        obj = self._object(verb, step)
        loc_text, coref = self._location(step, "hole" in obj and step.after_drill and obj in verb.after_objects)
        reqs: list[str] = []
        if chance(rng, h.p_req):
            weights = P.REQS_FOR[sg]
            reqs.append(pick_weighted(rng, list(weights), list(weights.values())))
        # Typos touch the verb and the object, never the MES expressions.
        verb_text = {"imp": verb.base, "base": verb.base, "ing": verb.ing, "pp": verb.pp}[form]
        if h.typo and chance(rng, h.typo * 2):
            if chance(rng, 0.5) and verb.tool is None:  # "bruhs" would no longer name the brush
                verb_text = misspell_phrase(verb_text, rng)
            else:
                obj = misspell_phrase(obj, rng)
        req_word = None
        if reqs and reqs[0] != "keep tools away":
            req_word = pick(rng, self.banks.req_words[reqs[0]])
        loc_stated = loc_text is not None
        if allow_front and form == "imp":
            loc_text, tool_text, req_front = self._render_front(b, loc_text, tool_text, req_word)
        else:
            req_front = False
        b.slot("VERB", verb_text)
        b.lit(" ")
        b.slot("OBJ", obj)
        self._render_after(b, form, loc_text, coref, tool_text, None if req_front else req_word, reqs)
        if loc_stated:
            self._loc_stated = True
            step.mes.append((sg, "loc", step.spot))
        if tool:
            step.tool = tool
            step.mes.append((sg, "tool", tool))
        for r in reqs:
            step.mes.append((sg, "req", r))

    def _render_short(self, b: SentenceBuilder, step: _Step) -> None:
        """The short form: the verb alone (a tool verb such as "brush" states the tool)."""
        verb = self._verb(step.subgoal, None)
        b.slot("VERB", verb.base)
        if verb.tool:
            step.mes.append((step.subgoal, "tool", verb.tool))
            step.tool = verb.tool

    def _location(self, step: _Step, refers_to_hole: bool) -> tuple[str | None, str | None]:
        """``(location phrase, co-reference)``: the first mention names the spot; later steps often say
        "there" or nothing."""
        rng, h = self.rng, self.h
        if step.index == 0 or not self._loc_stated:
            return (self._loc_phrase(step.spot) if chance(rng, h.p_loc) else None), None
        if refers_to_hole:
            return None, None
        if chance(rng, h.p_loc * 0.3):
            return self._loc_phrase(step.spot), None
        if chance(rng, h.p_coref):
            return None, pick(rng, self.banks.coref_locations)
        return None, None

    def _render_front(self, b: SentenceBuilder, loc_text: str | None, tool_text: str | None,
                      req_word: str | None) -> tuple[str | None, str | None, bool]:
        """What an imperative may put before its verb (the location, the tool, a requirement word); returns
        the location and tool still to say and whether the requirement was said."""
        rng, h = self.rng, self.h
        if loc_text and chance(rng, h.loc_before):
            b.slot("LOC", loc_text)
            b.lit(", ")
            loc_text = None
        if tool_text and chance(rng, h.tool_before):
            head, tail = pick(rng, self.banks.tool_before).split("{t}")
            b.lit(head)
            b.slot("TOOL", tool_text)
            b.lit(tail)
            tool_text = None
        if req_word in P.REQ_PRE_VERB and chance(rng, 0.4):
            b.slot("REQ", req_word)
            b.lit(" ")
            return loc_text, tool_text, True
        return loc_text, tool_text, False

    def _render_after(self, b: SentenceBuilder, form: str, loc_text: str | None, coref: str | None,
                      tool_text: str | None, req_word: str | None, reqs: list[str]) -> None:
        """What follows the verb and its object: location, co-reference, tool, requirement (``reqs`` loses a
        "keep tools away" that only an imperative can say)."""
        rng = self.rng
        if loc_text:
            b.lit(" ")
            b.slot("LOC", loc_text)
        if coref:
            b.slot("COREF", coref)
        if tool_text:
            tmpl = pick(rng, self.banks.tool_after if form == "imp" else self.banks.tool_after[:3])
            head, tail = tmpl.split("{t}")
            b.lit(head)
            b.slot("TOOL", tool_text)
            b.lit(tail)
        if req_word:
            tmpl = pick(rng, self.banks.req_after) if form == "imp" else " {r}"
            head, tail = tmpl.split("{r}")
            b.lit(head)
            b.slot("REQ", req_word)
            b.lit(tail)
        if reqs and reqs[0] == "keep tools away" and form != "imp":
            reqs.clear()  # "after drilling a hole and keep the tools away" is not English
        if reqs and reqs[0] == "keep tools away":
            b.lit(" ")
            b.slot("REQ", pick(rng, self.banks.keep_tools_away))

    def render_pair(self, template_id: str, pieces: Sequence[str], a: _Step, bb: _Step,
                    opening: str | None = None) -> SentenceBuilder:
        """One sentence of two steps from a pair template (the crowd's and the lab's share this).

        ``pieces`` are ``"{A:form}"`` / ``"{B:form}"`` placeholders, ``"|sep"`` unit boundaries and
        literals; a literal before a unit's placeholder opens that unit ("before you {A:ger}, ...").
        An ``opening`` ("Okay robot,") goes in front of the first unit.
        """
        b = SentenceBuilder(template_id)
        steps = {"A": a, "B": bb}
        started = False
        for k, piece in enumerate(pieces):
            if piece.startswith("|"):
                b.sep(piece[1:])
                started = False
                continue
            if piece.startswith("{"):
                who, form = piece[1:-1].split(":")
                st = steps[who]
                if not started:
                    b.unit(st.subgoal, st.index)
                    started = True
                self.render_step(b, st, form, allow_front=False)
                continue
            if not started:
                nxt = next(p for p in pieces[k:] if p.startswith("{"))
                st = steps[nxt[1]]
                b.unit(st.subgoal, st.index)
                started = True
                if opening and k == 0:
                    b.lit(opening)
            b.lit(piece)
        if opening and pieces[0].startswith("{"):
            b.pieces.insert(0, Piece(opening, 0))
        return b


# --- whole answers -------------------------------------------------------------------------------


def _polite_prefix(rng: np.random.Generator, h: Habits) -> str:
    return pick(rng, ("please ", "please ", "kindly ")) if chance(rng, h.polite * 0.6) else ""



class PlanRenderer(Composer):
    """The training crowd's renderer of a whole plan into sentences."""

    def _single_sentence(self, steps: list[_Step], first: bool, last: bool, n: int,
                         lead_in: str | None) -> Sentence:
        """A sentence holding one or more consecutive steps joined by connectives."""
        rng, h = self.rng, self.h
        kind = "one" if len(steps) == 1 else f"join{len(steps)}"
        order = ""
        if n > 1 and chance(rng, h.order_words):
            if first:
                order = pick(rng, P.FIRST_WORDS)
            elif last and len(steps) == 1:
                order = pick(rng, P.LAST_WORDS)
            else:
                order = pick(rng, P.THEN_WORDS)
        gerund_start = first and order and chance(rng, 0.12)
        b = SentenceBuilder(f"crowd/{kind}/{'order' if order else 'plain'}")
        if lead_in:
            b.unit(OTHER)
            b.lit(lead_in.rstrip())
            b.sep(" ")
        for j, st in enumerate(steps):
            b.unit(st.subgoal, st.index)
            if j == 0:
                if gerund_start:
                    b.lit(pick(rng, P.FIRST_GERUND))
                    self.render_step(b, st, "ing", allow_front=False)
                    continue
                b.lit(order)
                b.lit(_polite_prefix(rng, h))
            else:
                final = st.index == n - 1 and n >= 3
                b.lit(pick(rng, P.FINAL_CONNECTIVES if final and chance(rng, 0.6) else P.CONNECTIVES))
            self.render_step(b, st, "imp", allow_front=j == 0)
        if chance(rng, h.polite * 0.15):
            b.lit(pick(rng, P.PLEASE_SUFFIX))
        b.sep(".")
        return b.build(capitalise=not h.lowercase)

    def _question_sentence(self, step: _Step) -> Sentence:
        b = SentenceBuilder("crowd/one/question")
        b.unit(step.subgoal, step.index)
        b.lit(pick(self.rng, ("Could you please ", "Can you ", "Could you ", "Would you please ")))
        self.render_step(b, step, "imp", allow_front=False)
        b.sep("?")
        return b.build(capitalise=True)

    def _pair_sentences(self, a: _Step, bb: _Step) -> list[Sentence]:
        rng, h = self.rng, self.h
        reversed_ = chance(rng, h.reverse)
        if reversed_ and chance(rng, 0.2):
            # Two sentences, the later step first: "Install a screw. Before that, drill a hole."
            s1 = SentenceBuilder("crowd/pair2/later-first")
            s1.unit(bb.subgoal, bb.index)
            s1.lit(_polite_prefix(rng, h))
            self.render_step(s1, bb, "imp")
            s1.sep(".")
            s2 = SentenceBuilder("crowd/pair2/before-that")
            s2.unit(a.subgoal, a.index)
            s2.lit(pick(rng, P.BEFORE_THAT_WORDS))
            self.render_step(s2, a, "imp", allow_front=False)
            s2.sep(".")
            return [s1.build(capitalise=not h.lowercase), s2.build(capitalise=not h.lowercase)]
        options = [t for t in P.PAIR_TEMPLATES if t[1] == reversed_]
        tid, _, pieces = pick(rng, options)
        b = self.render_pair(f"crowd/pair/{tid}", pieces, a, bb)
        b.sep(".")
        return [b.build(capitalise=not h.lowercase)]


def _fill(template: str, rng: np.random.Generator) -> str:
    """Fill ``{a|b|c}`` alternatives of a distractor template."""
    out, i = [], 0
    while i < len(template):
        j = template.find("{", i)
        if j < 0:
            out.append(template[i:])
            break
        k = template.index("}", j)
        out.append(template[i:j])
        out.append(pick(rng, template[j + 1:k].split("|")))
        i = k + 1
    return "".join(out)


def _other_sentence(text: str, template: str, capitalise: bool = True) -> Sentence:
    b = SentenceBuilder(template)
    b.unit(OTHER)
    end = text[-1] if text[-1] in ".!?" else ""
    body = text[:-1] if end else text
    b.lit(body)
    b.sep(end)
    return b.build(capitalise=capitalise)


def negation_text(rng: np.random.Generator, plan: Sequence[str], verbs: dict[str, tuple[P.Verb, ...]]) -> str | None:
    """A negated mention of a sub-goal: one the plan lacks, or "don't X twice" for one it has once."""
    absent = [s for s in (CLEAN, DRILL, INSTALL) if s not in plan]
    once = [s for s in (CLEAN, DRILL, INSTALL) if list(plan).count(s) == 1]
    if absent and (not once or chance(rng, 0.7)):
        sg = pick(rng, absent)
        tmpl = pick(rng, P.NEGATIONS_ABSENT)
    elif once:
        sg = pick(rng, once)
        tmpl = pick(rng, P.NEGATIONS_PRESENT)
    else:
        return None
    verb = pick(rng, [v for v in verbs[sg] if v.tool is None])
    if "{o}" not in tmpl and verb.base not in P.INTRANSITIVE_OK:
        tmpl = tmpl.replace("{v}", "{v} {o}")  # "don't create twice" is not English; "don't drill twice" is
    obj = pick(rng, verb.objects)
    return tmpl.replace("{v}", verb.base).replace("{o}", obj)


def append_unit(sentence: Sentence, connective: str, text: str) -> Sentence:
    """``sentence`` with one more ``Other`` unit before its final punctuation.

    >>> b = SentenceBuilder("demo"); b.unit("DrillHole", 0); b.slot("VERB", "drill"); b.sep(".")
    >>> s = append_unit(b.build(), ", but ", "do not clean afterwards")
    >>> s.text, [u.text for u in s.units]
    ('Drill, but do not clean afterwards.', ['Drill', 'but do not clean afterwards'])
    """
    end = sentence.text[-1] if sentence.text[-1:] in (".", "!", "?") else ""
    body = sentence.text[:-1] if end else sentence.text
    sep = connective[: len(connective) - len(connective.lstrip(", "))]
    unit_text = connective[len(sep):] + text
    pat_body = sentence.pattern[:-1] if end else sentence.pattern
    return Sentence(text=body + sep + unit_text + end, units=(*sentence.units, Unit(unit_text.strip(), OTHER)),
                    template=sentence.template + "+neg", pattern=pat_body + sep + unit_text.lower() + end,
                    pieces=(*sentence.pieces, Piece(sep, None), Piece(unit_text, None), Piece(end, None)))


def compose_answer(rng: np.random.Generator, habits: Habits, plan: Sequence[str], spot: str) -> Answer:
    """An honest worker's answer for ``plan`` (execution order) at ``spot``.

    Raises
    ------
    AssertionError
        If the generated text would not split into the generated sentences (a bug in the banks).
    """
    h = habits
    r = PlanRenderer(rng, h)
    steps = plan_steps(plan, spot)
    sentences = _step_sentences(rng, h, r, steps)
    if h.newline and h.marker:
        sentences = [s.with_prefix(h.marker.replace("{n}", str(k + 1))) for k, s in enumerate(sentences)]
    cap = not h.lowercase
    # A verbose worker sometimes names a tool in a sentence of its own ("You will need the brush.").
    if chance(rng, h.verbosity * 0.12):
        _add_tool_sentence(rng, r, pick(rng, steps), sentences, cap)
    _add_other_sentences(rng, h, plan, sentences, cap)
    if h.no_end_punct:
        sentences[-1] = sentences[-1].without_end()
    text = ("\n" if h.newline else " ").join(s.text for s in sentences)
    assert split_sentences(text) == [s.text for s in sentences], (text, [s.text for s in sentences])
    mes = tuple(t for st in steps for t in st.mes)
    return Answer(text=text, sentences=tuple(sentences), mes=mes,
                  tools={st.index: st.tool for st in steps if st.tool})


def _step_sentences(rng: np.random.Generator, h: Habits, r: PlanRenderer, steps: Sequence[_Step]) -> list[Sentence]:
    """The sentences of the steps: chunks of single steps, or two consecutive steps joined by a temporal cue."""
    n = len(steps)
    step_sentences: list[Sentence] = []
    lead_in = pick(rng, P.LEAD_INS) if chance(rng, h.greet * 0.5) and n > 1 else None
    i = 0
    current: list[_Step] = []

    def flush(last: bool) -> None:
        nonlocal lead_in
        if current:
            first = current[0].index == 0
            if n == 1 and not lead_in and chance(rng, h.polite * 0.15):
                step_sentences.append(r._question_sentence(current[0]))
            else:
                step_sentences.append(r._single_sentence(list(current), first, last, n, lead_in))
            lead_in = None
            current.clear()

    while i < n:
        if i + 1 < n and chance(rng, h.pair_cue):
            flush(False)
            if lead_in:
                # A lead-in wants a plain first sentence; keep it for a single step.
                current.append(steps[i])
                flush(False)
                i += 1
                continue
            step_sentences.extend(r._pair_sentences(steps[i], steps[i + 1]))
            i += 2
            continue
        if current and chance(rng, h.split):
            flush(False)
        current.append(steps[i])
        i += 1
    flush(True)
    return step_sentences


def _add_tool_sentence(rng: np.random.Generator, r: PlanRenderer, st: _Step, sentences: list[Sentence],
                       cap: bool) -> None:
    """Name a tool for ``st`` in a sentence of its own after the step's (when the step names none)."""
    if st.tool is not None:
        return
    tool = r._tool_choice(st.subgoal)
    b = SentenceBuilder("crowd/tool-sentence")
    b.unit(OTHER)
    b.lit(pick(rng, ("You will need ", "Use ", "You need ", "For this use ")))
    b.slot("TOOL", r._tool_phrase(tool))
    b.sep(".")
    st.tool = tool
    st.mes.append((st.subgoal, "tool", tool))
    sentences.insert(min(st.index + 1, len(sentences)), b.build(capitalise=cap))


def _add_other_sentences(rng: np.random.Generator, h: Habits, plan: Sequence[str], sentences: list[Sentence],
                         cap: bool) -> None:
    """A negated step, a distractor, a greeting and a closing, each by the worker's habits."""
    if chance(rng, h.negate):
        neg = negation_text(rng, plan, P.VERBS)
        if neg and chance(rng, 0.4) and sentences[-1].template.startswith("crowd/one"):
            # In the same sentence: "Drill a hole at the center, but do not clean afterwards."
            sentences[-1] = append_unit(sentences[-1], pick(rng, P.NEGATION_CONNECTIVES), neg)
        elif neg:
            sentences.append(_other_sentence(neg + pick(rng, (".", ".", "!")), "crowd/negation", cap))
    if chance(rng, h.distract):
        pos = int(rng.integers(len(sentences) + 1))
        sentences.insert(pos, _other_sentence(_fill(pick(rng, P.DISTRACTOR_TEMPLATES), rng),
                                              "crowd/distractor", True))
    if chance(rng, h.greet):
        sentences.insert(0, _other_sentence(pick(rng, P.GREETINGS), "crowd/greeting", True))
    if chance(rng, h.close):
        sentences.append(_other_sentence(pick(rng, P.CLOSINGS), "crowd/closing", True))
