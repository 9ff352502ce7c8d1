"""Interpretation: MES extraction per sub-goal, filling what is missing, inferred steps (paper 3.2 (1); DESIGN 4.2).

Extraction (what the text states)
    For each instructed sub-goal, its unit's text is searched with the lexicon (core + the variants the
    knowledge base learned; misspellings by close matching): ``loc`` (a spot), ``tool`` (a tool that fits
    the sub-goal), ``req`` (requirements); ``act`` when the unit names at least two of the sub-goal's
    actions (as the complete canonical sequence, the stated actions merged in); ``precon`` when a
    conditional ("if", "make sure", "only when") states one. The stated loc/tool/req give
    ``mentioned_mes``.
Filling (what is missing)
    ``loc``: co-reference ("there", "it", "the created hole", or no place at all: the previous step's
    spot), else the instruction's single spot, else the spot whose state needs the sub-goal in the world
    (the dirty one for a clean, the one with a hole and no screw for an install, ...), when unique.
    A spot the board does not have ("upper left") is never replaced: the step stays without a location
    and the notice says so. ``tool``: the knowledge base's most frequent fitting tool among the world's
    tools. ``act``: the complete canonical action sequence of the sub-goal, with any stated actions merged
    in (:func:`exeplan.planning.knowledge.merge_actions`; a fragment such as only "install" cannot run).
    ``precon``: the fitting preconditions the knowledge base knows ("after drilling" for a clean right
    after a drill, else "spot dirty").
    ``req``: the requirements at least half the MES answers give for the sub-goal (none by default).
Inferred steps
    Walking the plan through the world (:func:`exeplan.world.violations` / :func:`exeplan.world.apply`):
    an install at a spot with no hole gets a DrillHole first, a drill at a dirty spot a CleanSpot
    first; both marked ``origin: "inferred"``.

Examples
--------
>>> from exeplan.planning.disambiguation import skeleton_from_labels
>>> from exeplan.world import World
>>> sk = skeleton_from_labels(["Install a screw at the center."], ["InstallScrew"])
>>> interp = Interpreter()
>>> stated = interp.extract(sk)
>>> stated.mentioned_mes
(('InstallScrew', 'loc', 'center'),)
>>> steps = interp.fill(stated, World())
>>> [(s.subgoal, s.origin, s.mes.loc, s.mes.tool) for s in steps]
[('DrillHole', 'inferred', 'center', 'driller'), ('InstallScrew', 'instructed', 'center', 'screwdriver')]
"""

from __future__ import annotations

import re
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

from exeplan.planning.conditions import conditional
from exeplan.planning.disambiguation import ABSENT_BEFORE, Skeleton, corrected, said_absent, unusable
from exeplan.planning.knowledge import PLANNING_LEXICON, KnowledgeBase, extract, merge_actions
from exeplan.planning.repairs import refused
from exeplan.planning.spelling import closest, known_words
from exeplan.plans import MES, Step, Triple
from exeplan.vocabulary import (
    CLEAN,
    DRILL,
    INSTALL,
    PRECONDITIONS_FOR,
    SPOTS,
    TOOLS_FOR,
    Lexicon,
    Mention,
    words,
)
from exeplan.world import World, apply, violations

# Spot-like phrases the board does not have (checked only where no known spot matched).
_UNKNOWN_SPOT = re.compile(
    r"\b(?:(?:upper|top|lower|bottom|up|down)[\s-]+left|left[\s-]+(?:upper|top|lower|bottom)"
    r"|(?:north|south)[\s-]?west|left(?:[\s-]+hand)?\s+(?:corner|spot|side|edge|point)"
    r"|(?:upper|top|lower|bottom)[\s-]+(?:middle|centre|center)|far\s+left|leftmost)\b")
# Words that point back at an earlier place.
_COREF = re.compile(r"\b(?:there|it|same (?:spot|place|point|location)|that (?:spot|place|point|hole|location)"
                    r"|this (?:spot|place|point|hole)|the (?:created|new|drilled|fresh|same|resulting) hole"
                    r"|the hole|the spot|the area|the surface|the place|where)\b")
_CONDITIONAL = re.compile(r"\b(?:if|only when|only if|make sure|ensure|check that|check whether|as long as"
                          r"|provided|unless)\b")



def _said_absent_anywhere(tools: Sequence[Mention], toks: Sequence[str]) -> frozenset[str]:
    """The tools an instruction says are not there, anywhere in it ("wipe it with the cloth-- no the cloth's gone,
    uh, use the rag", "no brush on the rack", "No broom or brush on the rack"), or names only in a hypothetical
    ("I was going to say brush but. air hose it"): no step's tool. A "no" counts right before the tool and not just
    after another tool ("grab the brush and... actually no, the cloth", "with the brush, no, the broom": repairs
    that mean the tool; "with the cloth, oh no cloth there" says the same tool is missing), and nothing under a
    condition counts ("unless the broom is not there")."""
    def no_right_before(m: Mention) -> bool:
        return m.start > 0 and toks[m.start - 1] in ABSENT_BEFORE and not any(
            0 <= m.start - o.end <= 3 for o in tools if o is not m and o.value != m.value)

    absent = [m for m in tools if (said_absent(m, toks, repaired=True) or no_right_before(m))
              and not conditional(" ".join(toks[max(0, m.start - 3):m.start]))]
    # "no broom or brush": the conjunct of a tool said absent by its "no"
    absent += [m for m in tools if m.start > 1 and toks[m.start - 1] in ("or", "nor", "and") and any(
        o.end == m.start - 1 and no_right_before(o) for o in tools)]
    return frozenset(m.value for m in absent) | _only_supposed(tools, toks)


def _only_supposed(tools: Sequence[Mention], toks: Sequence[str]) -> frozenset[str]:
    """The tools named only in a hypothetical right before a "but" ("I was going to say brush but", "id say brush
    but no brush there", "wanted to say air hose but there's none"): the writer did not ask for them."""
    from exeplan.planning.retractions import RETRACTIONS

    frames = [end for p, _, end in RETRACTIONS.spans(" ".join(toks)) if p["kind"] == "hypothetical"]
    return frozenset(m.value for m in tools for end in frames
                     if m.start - end <= 1 and "but" in toks[m.end:m.end + 3] and all(
                         o.value == m.value for o in tools if o.start < m.start and o.end > end))

@dataclass(frozen=True, slots=True)
class StatedStep:
    """One instructed sub-goal with the MES its text states."""

    subgoal: str
    text: str
    mes: MES
    stated: tuple[str, ...]
    unknown_spot: str | None = None
    coref: bool = False


@dataclass(frozen=True, slots=True)
class Stated:
    """The extraction result for one instruction."""

    steps: tuple[StatedStep, ...]
    mentioned_mes: tuple[Triple, ...]
    spots_in_text: tuple[str, ...]
    unknown_spots: tuple[str, ...] = ()

    def literal_steps(self) -> tuple[Step, ...]:
        """The steps with only what the text states (no filling): the plan before interpretation."""
        return tuple(Step(s.subgoal, "instructed", s.mes, stated=s.stated) for s in self.steps)


def _fuzzy_mentions(category: str, values: Sequence[str], toks: list[str], lexicon: Lexicon,
                    taken: set[int]) -> list[tuple[int, str]]:
    """(word index, value) for misspelled single-word expressions of ``values`` among ``toks`` (the one fuzzy
    matcher, :func:`~exeplan.planning.spelling.closest`)."""
    table = _fuzzy_table(category, tuple(values), lexicon)
    names = tuple(table)
    known = known_words(PLANNING_LEXICON)
    out = []
    for i, w in enumerate(toks):
        if i in taken or w in known:
            continue
        close = closest(w, names)
        if close is not None:
            out.append((i, table[close]))
    return out


#: Per lexicon (held weakly: a planner's lexicon goes with it), ``(category, values)`` -> :func:`_fuzzy_table`.
_FUZZY_TABLES: weakref.WeakKeyDictionary[Lexicon, dict[tuple[str, tuple[str, ...]], dict[str, str]]] = \
    weakref.WeakKeyDictionary()


def _fuzzy_table(category: str, values: tuple[str, ...], lexicon: Lexicon) -> dict[str, str]:
    """The single words among the expressions of ``values`` -> their value (read only: made once per lexicon and
    values, and shared by the calls that ask for them)."""
    tables = _FUZZY_TABLES.setdefault(lexicon, {})
    table = tables.get((category, values))
    if table is None:
        table = tables[(category, values)] = {}
        for v in values:
            for e in lexicon.expressions(category, v):
                ws = words(e)
                if len(ws) == 1 and ws[0].isalpha():
                    table.setdefault(ws[0], v)
    return table


#: Words before a spot that make it a comparison, not the step's place ("so it doesn't look like the center").
_COMPARING = frozenset({"like", "than", "unlike"})


def _compared(m: Mention, toks: Sequence[str]) -> bool:
    """Whether a spot mention is the term of a comparison ("so it doesn't look like the center"; not "I'd like
    the center clean").

    >>> from exeplan.vocabulary import LEXICON, words
    >>> [_compared(m, t) for t in (words("make it look like the center"), words("I'd like the center clean"))
    ...  for m in LEXICON.find("spot", t)]
    [True, False]
    >>> [_compared(m, t) for t in (words("it has to line up with the one in the center"), words("clean up the center"))
    ...  for m in LEXICON.find("spot", t)]
    [True, False]
    """
    k = m.start - 1
    skipped: set[str] = set()
    while k >= 0 and toks[k] in _BETWEEN_COMPARED:
        skipped.add(toks[k])
        k -= 1  # "like at the center", "like you did on the bottom right"
    # "as" compares only a step done elsewhere ("same as you did on center") or a manner ("the same way as the
    # upper right one"); "Same as the bottom right this morning: clean it" names the place.
    if k >= 1 and toks[k] == "like" and toks[k - 1] in _WISHERS:
        return False  # "I'd like the bottom right clean": the verb of a wish, no comparison
    manner = k >= 1 and toks[k - 1] in ("way", "manner")
    # "Same as the center one, put a screw into the hole at bottom right": another spot's thing, the term (and
    # "put a screw in it, same as bottom right has": what another spot has)
    other_ones = k >= 1 and toks[k - 1] == "same" and toks[m.end:m.end + 1] in (
        ["one"], ["has"], ["have"], ["had"], ["got"], ["does"], ["did"])
    # ("it has to line up with the one in the center", "matching the one at the upper right": an alignment)
    aligned = k >= 0 and (toks[k] in _ALIGNING or (toks[k] == "up" and k >= 1 and toks[k - 1] in _LINE))
    return k >= 0 and (toks[k] in _COMPARING or aligned
                       or (toks[k] == "as" and (bool(skipped & _DONE) or manner or other_ones)))


#: Verbs that align one spot's work with another's: the other spot is the term, not the place.
_ALIGNING = frozenset({"match", "matches", "matching", "align", "aligned", "aligns", "aligning"})
_LINE = frozenset({"line", "lines", "lined", "lining"})


#: Words before a "like" that is the verb of a wish ("I'd like", "we would like", "I really like").
_WISHERS = frozenset({"d", "would", "i", "we", "you", "they", "should", "really", "also"})


#: The verbs of a step done elsewhere after "as": "as you did for the centre one", "the same as you cleaned the
#: middle".
_DONE = frozenset({"did", "do", "done", "cleaned", "drilled", "wiped", "swept", "brushed", "screwed", "put",
                   "installed", "fitted", "bored", "made"})
_BETWEEN_COMPARED = frozenset({"the", "at", "in", "on", "you", "we", "i", "it", "with", "to", "for", "one",
                               "that"}) | _DONE


def _clause_breaks(texts: Sequence[str]) -> frozenset[int]:
    """The word indices (in ``words(" ".join(texts))``) where each clause after the first begins."""
    starts, n = [], 0
    for t in texts:
        starts.append(n)
        n += len(words(t))
    return frozenset(starts[1:])


@dataclass
class Interpreter:
    """Extracts and fills MES for a plan skeleton.

    Parameters
    ----------
    knowledge : KnowledgeBase, optional
        The learned knowledge base (empty: the hand-written Table 2 values are used).
    req_share : float
        Filled requirements: those at least this share of the MES answers give (1.01: never fill).
    substitute_missing_tools : bool
        When the stated tool is not on the rack, use the most frequent fitting tool that is (True),
        or keep the stated one so that the notice tells the instructor (False).
    ambiguous_spot : {"ask", "first"}
        An instruction that names no spot, in a world where several spots fit equally: leave the
        location open so that the notice asks where ("ask", the default: a guess would run the task at
        a spot the instructor may not mean), or take the first fitting spot in board order ("first").
    """

    knowledge: KnowledgeBase = field(default_factory=KnowledgeBase)
    req_share: float = 0.5
    substitute_missing_tools: bool = False
    ambiguous_spot: str = "ask"

    @cached_property
    def lexicon(self) -> Lexicon:
        return self.knowledge.lexicon()

    # -- extraction ---------------------------------------------------------------------------------------
    def stated_mes(self, subgoal: str, text: str, breaks: frozenset[int] = frozenset(),
                   absent: frozenset[str] = frozenset()) -> tuple[MES, tuple[str, ...], str | None]:
        """The MES ``text`` states for ``subgoal``, the stated types, and an unknown spot phrase if any
        (``breaks``: the word indices where another of the step's clauses begins; no repair crosses one;
        ``absent``: the tools the instruction says are not there, none of which is the step's tool)."""
        toks = words(text)
        lex = self.lexicon
        found = lex.find("spot", toks)
        taken = {i for m in found for i in range(m.start, m.end)}
        spots = [m for m in found if not _compared(m, toks)]
        spots = corrected(spots, toks, breaks)
        # (a spot refused or kept clear of is not the step's: "drill, and keep the tools away from the bottom right")
        no = refused(spots, toks)
        spots = [m for m in spots if m not in no]
        loc = spots[0].value if spots else None
        unknown = None
        if loc is None:
            fz = _fuzzy_mentions("spot", SPOTS, toks, lex, taken)
            if fz:
                loc = fz[0][1]
            else:
                hit = _UNKNOWN_SPOT.search(" ".join(toks))
                unknown = hit.group(0) if hit else None
        mentioned = extract(subgoal, "tool", toks, lex)

        def repairs(m: Mention) -> bool:  # a tool named just before in its clause ("the brush, no, the broom")
            return any(0 <= m.start - o.end <= 3 and not any(o.end <= b <= m.start for b in breaks)
                       for o in mentioned if o is not m)

        tools = [m for m in corrected(mentioned, toks, breaks)
                 if not unusable(m, toks, repairs(m)) and m.value not in absent]
        tool = tools[0].value if tools else None
        if tool is None:
            taken_t = {i for m in lex.find("tool", toks) for i in range(m.start, m.end)}
            fz = _fuzzy_mentions("tool", TOOLS_FOR[subgoal], toks, lex, taken_t | taken)
            tool = fz[0][1] if fz else None
        reqs = [m.value for m in extract(subgoal, "req", toks, lex)]
        if not reqs:
            taken_r = {i for m in lex.find("req", toks) for i in range(m.start, m.end)}
            reqs = list(dict.fromkeys(v for _, v in _fuzzy_mentions(
                "req", lex.values("req"), toks, lex, taken_r | taken)))
        acts = [m.value for m in extract(subgoal, "act", toks, lex)]
        # Any stated action of the sub-goal states the step's action sequence: the complete canonical
        # one with the stated actions merged in ("install it" -> take screw, place, install, leave), never
        # the fragment, which cannot execute. Two stated actions are needed, as before, so that the step's
        # own verb alone ("drill a hole") does not count as stating the sequence.
        act = merge_actions(subgoal, acts) if len(acts) >= 2 else ()
        precon: tuple[str, ...] = ()
        if _CONDITIONAL.search(" ".join(toks)):
            pv = {m.value for m in extract(subgoal, "precon", toks, lex)}
            precon = tuple(p for p in PRECONDITIONS_FOR[subgoal] if p in pv)
        mes = MES(precon=precon, loc=loc, act=act, tool=tool, req=tuple(reqs))
        stated = tuple(t for t, ok in (("precon", precon), ("loc", loc), ("act", act), ("tool", tool),
                                       ("req", reqs)) if ok)
        return mes, stated, unknown

    def extract(self, skeleton: Skeleton, full_text: str | None = None) -> Stated:
        """What the text states for each instructed sub-goal, and the ``mentioned_mes`` triples."""
        steps = []
        triples: list[Triple] = []
        text = full_text if full_text is not None else " ".join(e.text for e in skeleton.events)
        toks = words(text)
        absent = _said_absent_anywhere(self.lexicon.find("tool", toks), toks)
        for ev in skeleton.events:
            mes, stated, unknown = self.stated_mes(ev.subgoal, ev.text, _clause_breaks(ev.texts), absent)
            coref = bool(_COREF.search(" ".join(words(ev.text))))
            steps.append(StatedStep(ev.subgoal, ev.text, mes, stated, unknown, coref))
            if mes.loc:
                triples.append((ev.subgoal, "loc", mes.loc))
            if mes.tool:
                triples.append((ev.subgoal, "tool", mes.tool))
            triples.extend((ev.subgoal, "req", r) for r in mes.req)
        spots_in_text = tuple(dict.fromkeys(m.value for m in self.lexicon.find("spot", toks)))
        hit = _UNKNOWN_SPOT.search(" ".join(toks))
        return Stated(steps=tuple(steps), mentioned_mes=tuple(dict.fromkeys(triples)),
                      spots_in_text=spots_in_text, unknown_spots=(hit.group(0),) if hit else ())

    # -- filling --------------------------------------------------------------------------------------------
    def _needing_spots(self, subgoal: str, world: World) -> list[str]:
        """Spots whose state needs ``subgoal`` (DESIGN section 3)."""
        st = world.spots
        if subgoal == CLEAN:
            return [s for s in SPOTS if st[s].dirty]
        if subgoal == DRILL:
            return [s for s in SPOTS if not st[s].hole]
        return [s for s in SPOTS if st[s].hole and not st[s].screw]

    def _tool(self, subgoal: str, stated: str | None, world: World) -> str | None:
        if stated is not None and (world.has_tool(stated) or not self.substitute_missing_tools):
            return stated
        allowed = [t for t in TOOLS_FOR[subgoal] if world.has_tool(t)]
        if not allowed:
            return stated if stated is not None else TOOLS_FOR[subgoal][0]  # the notice names it
        return self.knowledge.most_frequent(subgoal, "tool", allowed=allowed)

    def _precon(self, subgoal: str, previous: Step | None, loc: str | None) -> tuple[str, ...]:
        known = [p for p in PRECONDITIONS_FOR[subgoal] if self.knowledge.count(subgoal, "precon", p) > 0]
        known = known or list(PRECONDITIONS_FOR[subgoal])
        if subgoal == CLEAN:
            after_drill = previous is not None and previous.subgoal == DRILL and previous.mes.loc == loc
            return ("after drilling",) if after_drill else ("spot dirty",)
        return tuple(known)

    def complete(self, subgoal: str, mes: MES, world: World, previous: Step | None,
                 loc: str | None) -> MES:
        """``mes`` with tool, act, precon and req filled from the knowledge base, at ``loc``."""
        req = mes.req or self.knowledge.frequent(subgoal, "req", self.req_share)
        return MES(precon=mes.precon or self._precon(subgoal, previous, loc), loc=loc,
                   act=merge_actions(subgoal, mes.act) if mes.act else self.knowledge.actions(subgoal),
                   tool=self._tool(subgoal, mes.tool, world), req=tuple(req))

    def _location(self, i: int, stated: Stated, previous: Step | None, world: World) -> str | None:
        s = stated.steps[i]
        if s.mes.loc is not None:
            return s.mes.loc
        if s.unknown_spot is not None:
            return None  # never move a step to a spot the instructor did not name
        if previous is not None and previous.mes.loc is not None:
            return previous.mes.loc  # "there", "it", "the created hole", or simply the same spot
        if len(stated.spots_in_text) == 1:
            return stated.spots_in_text[0]
        later = [t.mes.loc for t in stated.steps[i + 1:] if t.mes.loc is not None]
        if later:
            return later[0]
        if stated.unknown_spots:
            return None
        return self.world_spot([t.subgoal for t in stated.steps], world)

    def world_spot(self, subgoals: Sequence[str], world: World) -> str | None:
        """The spot whose state needs the instructed steps, for an instruction that names no spot.

        Each spot is scored by whether the steps run there in turn without any inferred step, then by
        how many of them change something (a clean at a dirty spot, a drill where there is no hole,
        an install in an empty hole). The best spot wins only when it is the only best one: with two
        equally fitting spots the robot would guess, so it asks instead (None, and the notice says so).
        """
        fits = self.fitting_spots(subgoals, world)
        if len(fits) == 1 or (fits and self.ambiguous_spot == "first"):
            return fits[0]
        return None

    def fitting_spots(self, subgoals: Sequence[str], world: World) -> list[str]:
        """The spots that fit the instructed steps best (see :meth:`world_spot`), in board order."""
        keys: dict[str, tuple[bool, int]] = {}
        for spot in SPOTS:
            state, runs, useful = world, True, 0
            for sg in subgoals:
                st = state.spots[spot]
                useful += int((sg == CLEAN and st.dirty) or (sg == DRILL and not st.hole)
                              or (sg == INSTALL and st.hole and not st.screw))
                tool = next((t for t in TOOLS_FOR[sg] if state.has_tool(t)), None)
                if violations(sg, spot, tool, state):
                    runs = False
                    break
                state = apply(sg, spot, state)
            keys[spot] = (runs, useful)
        top = max(keys.values())
        if top[1] == 0:
            return []
        return [sp for sp in SPOTS if keys[sp] == top]

    def fill(self, stated: Stated, world: World) -> tuple[Step, ...]:
        """The interpreted plan: filled MES and inferred steps, in execution order."""
        out: list[Step] = []
        state = world
        for i, s in enumerate(stated.steps):
            previous = out[-1] if out else None
            loc = self._location(i, stated, previous, world)
            mes = self.complete(s.subgoal, s.mes, world, previous, loc)
            step = Step(s.subgoal, "instructed", mes, stated=s.stated)
            if loc is not None:
                for pre in self._prerequisites(step, state, world, previous):
                    out.append(pre)
                    if not violations(pre.subgoal, loc, pre.mes.tool, state):
                        state = apply(pre.subgoal, loc, state)
                    previous = pre
                # The clean's precondition text follows its real predecessor (inferred or not).
                step = replace(step, mes=replace(mes, precon=mes.precon if s.mes.precon else
                                                 self._precon(s.subgoal, previous, loc)))
                if not violations(step.subgoal, loc, step.mes.tool, state):
                    state = apply(step.subgoal, loc, state)
            out.append(step)
        return tuple(out)

    def _prerequisites(self, step: Step, state: World, world: World, previous: Step | None) -> list[Step]:
        """Inferred steps that the hard preconditions of ``step`` need in ``state`` (recursively)."""
        loc = step.mes.loc
        assert loc is not None
        spot = state.spots[loc]
        needed: list[str] = []
        if step.subgoal == INSTALL and not spot.hole:
            if spot.dirty:
                needed.append(CLEAN)
            needed.append(DRILL)
        elif step.subgoal == DRILL and spot.dirty:
            needed.append(CLEAN)
        steps: list[Step] = []
        prev = previous
        for sg in needed:
            mes = self.complete(sg, MES(), world, prev, loc)
            pre = Step(sg, "inferred", mes)
            steps.append(pre)
            prev = pre
        return steps
