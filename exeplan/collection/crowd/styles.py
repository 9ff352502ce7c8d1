"""A second population of writing habits: how people write when they do not write like AMT workers.

The crowd of :mod:`~exeplan.collection.crowd.compose` writes as the paper's AMT workers did: full sentences,
one clause per step. People also write fragments and shorthand ("drill ctr", "UR: sweep, drill", "1) sweep ctr
2) drill ctr"), arrowed lists ("wipe -> drill -> screw"), speech transcripts (lowercase, no punctuation,
fillers, self-repairs, homophones: "drill a whole in the uh the middle"), non-native text ("please to make
hole in middle") and goal statements ("a hole is wanted at the lower right"); they say a step twice ("we need
a hole at the top right - please drill it"), waive or defer a step the plan lacks ("the screw is for
tomorrow"), correct a spot ("clean the top - sorry, the bottom right") and start wrongly ("drill - no wait,
clean it"). A :class:`Style` is one such habit; :func:`styled_answer` writes a whole answer in it.

Labels follow the volunteers' guide (``exeplan/collection/volunteers/GUIDE.md``): both mentions of a step said
twice carry the step's index; a waiver, a deferral, a false start and the "sorry, ..." of a correction are
``Other``; a step's ``loc`` is stated only when the text names its spot for it (a corrected spot: the one
said last; "there", "it", "the hole" are no ``loc``), a ``tool`` only when named. The styles use the training
crowd's verbs and tool words, never the generated lab set's own (bore, tighten, "over at the ..."), so that
the generated lab stays a test of phrasings the training side never saw.

Examples
--------
>>> import numpy as np
>>> from exeplan.collection.sentences import split_sentences
>>> rng = np.random.default_rng(3)
>>> a = styled_answer(rng, Style("terse", use=1.0), ("CleanSpot", "DrillHole"), "upper-right")
>>> split_sentences(a.text) == [s.text for s in a.sentences]
True
>>> [u.label for s in a.sentences for u in s.units if u.label != "Other"]
['CleanSpot', 'DrillHole']
>>> sorted({k for k in STYLE_KINDS})
['goals', 'non-native', 'speech', 'terse']
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any, Final

import numpy as np

from exeplan.collection.crowd import phrasing as P
from exeplan.collection.crowd.compose import Answer, _Step, plan_steps
from exeplan.collection.crowd.text import Sentence, SentenceBuilder, chance, misspell, pick
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import CLEAN, DRILL, INSTALL, OTHER, SPOTS, SUBGOALS

STYLE_KINDS: Final = ("terse", "speech", "non-native", "goals")


@dataclass(frozen=True, slots=True)
class Style:
    """One writer's second habit: a kind of writing and how often its devices occur.

    Parameters
    ----------
    kind : str
        One of :data:`STYLE_KINDS`.
    use : float
        Share of the worker's answers written in the style (the rest as the crowd writes).
    repeat : float
        Per step: the step is said a second time ("... - please drill it").
    waiver : float
        Per answer: a step the plan lacks is waived or deferred ("no cleanup needed").
    correction : float
        Per step that names its spot: a wrong spot is said first and corrected ("- sorry, the middle").
    false_start : float
        Per answer: one step starts with another sub-goal's verb, taken back ("drill - no wait, ...").
    p_tool : float
        Per step: the tool the worker had in mind is named.

    Examples
    --------
    >>> Style("speech", use=0.5).kind
    'speech'
    >>> Style("poetry", use=0.5)
    Traceback (most recent call last):
    ...
    ValueError: style kind must be one of terse, speech, non-native, goals, not 'poetry'
    """

    kind: str
    use: float
    repeat: float = 0.15
    waiver: float = 0.2
    correction: float = 0.1
    false_start: float = 0.08
    p_tool: float = 0.3

    def __post_init__(self) -> None:
        if self.kind not in STYLE_KINDS:
            raise ValueError(f"style kind must be one of {', '.join(STYLE_KINDS)}, not {self.kind!r}")
        for name in ("use", "repeat", "waiver", "correction", "false_start", "p_tool"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"style {name} must be in [0, 1], not {v!r}")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def sample_style(rng: np.random.Generator) -> Style:
    """One worker's style: a kind, how often they write in it and how often its devices occur.

    >>> s = sample_style(np.random.default_rng(0))
    >>> s.kind in STYLE_KINDS and 0.4 <= s.use <= 1.0
    True
    """
    # Waivers and false starts are Other clauses that hold a step's own words ("the screw is for
    # tomorrow", "put a screw - no wait, ..."): rare, as in people's writing, so that the self-trained
    # detectors do not learn that a bare step is Other.
    return Style(kind=pick(rng, STYLE_KINDS), use=0.4 + 0.6 * float(rng.beta(3.0, 2.0)),
                 repeat=float(rng.beta(1.5, 7.0)), waiver=float(rng.beta(1.2, 10.0)),
                 correction=float(rng.beta(1.2, 9.0)), false_start=float(rng.beta(1.0, 30.0)),
                 p_tool=float(rng.beta(1.5, 3.0)))


# --- words -----------------------------------------------------------------------------------------
# Verbs are the training crowd's (phrasing.VERBS) in the shapes each style gives them; none names a tool by
# itself, so that a styled answer states only the tools the original answer's world was drawn for.

_TERSE_VERBS: Final = {DRILL: ("drill", "drill hole", "drill 1 hole", "make hole", "drill a hole"),
                       CLEAN: ("clean", "wipe", "sweep", "clean up", "wipe down", "clear"),
                       INSTALL: ("screw", "screw in", "install screw", "insert screw", "put screw in", "screw in 1")}
_TERSE_SPOTS: Final = {"center": ("ctr", "mid", "centre", "middle", "center", "cntr"),
                       "upper-right": ("UR", "TR", "top rt", "upr rt", "top right", "upper rt"),
                       "bottom-right": ("BR", "LR", "lwr rt", "btm rt", "bottom rt", "lower right")}
#: Spots described rather than named (every style may use them).
_DESCRIBED_SPOTS: Final = {
    "center": ("the very middle of the board", "the spot in the middle", "the centre of the board",
               "the middle one", "the spot in the centre"),
    "upper-right": ("the right-hand side at the top", "the top spot on the right", "the corner up on the right",
                    "the top of the right-hand side", "the upper spot on the right"),
    "bottom-right": ("the right-hand side at the bottom", "the bottom spot on the right",
                     "the spot nearest the bottom edge on the right", "the lower spot on the right",
                     "the bottom of the right-hand side"),
}
_SPEECH_SPOTS: Final = {"center": ("the middle", "the center", "the uh the middle", "the centre", "the middle spot"),
                        "upper-right": ("the top right", "the upper write", "the top write one", "the uh top right",
                                        "the upper right"),
                        "bottom-right": ("the bottom right", "the lower write", "the bottom write corner",
                                         "the um bottom right", "the lower right")}
_PLAIN_SPOTS: Final = {"center": ("middle", "center", "centre", "middle spot", "center point"),
                       "upper-right": ("upper right", "right top", "top right corner", "upper right spot", "top right"),
                       "bottom-right": ("right bottom", "lower right", "bottom right corner", "bottom right",
                                        "lower right spot")}
_SPEECH_PREPS: Final = ("in ", "at ", "on ")
_NN_PREPS: Final = ("in ", "on ", "at ", "")
#: Homophones a speech recogniser writes and a reader reads through.
_HOMOPHONES: Final = {"hole": "whole", "there": "their", "right": "write"}
_FILLERS: Final = ("um ", "uh ", "like ", "so ", "um so ", "uh ")

_NN_CLAUSES: Final = {
    DRILL: ("please to make hole", "make hole", "drill hole", "you drill one hole",
            "robot drills hole", "please drill hole", "make one hole"),
    CLEAN: ("please to clean", "clean spot", "make clean", "you clean surface",
            "robot cleans dust", "remove dust", "clean the dirt"),
    INSTALL: ("please to put screw", "put screw", "install screw", "robot installs screw",
              "you put one screw", "insert screw", "please to install screw"),
}
_NN_AFTER_DRILL: Final = {CLEAN: ("remove chips from hole", "clean dust of hole", "make clean hole"),
                          INSTALL: ("put screw in hole", "screw goes in hole", "insert screw to hole")}

#: Goal statements: ``{LOC}`` is the spot as a noun phrase ("the top right"), ``{loc}`` a location phrase.
_GOALS_LOC: Final = {
    DRILL: ("I'd like {LOC} to end up with a hole in it", "{LOC} needs a hole", "{LOC} should get a hole"),
    CLEAN: ("make {LOC} spotless", "{LOC} should end up clean", "I want {LOC} free of dust",
            "{LOC} needs to be clean"),
    INSTALL: ("I'd like {LOC} to end up with a screw in it", "{LOC} needs a screw", "{LOC} should get a screw"),
}
_GOALS: Final = {
    DRILL: ("a hole is wanted{loc}", "there should be a hole{loc}", "we need a hole{loc}", "I need a hole{loc}"),
    CLEAN: ("the dust{loc} has to go", "I want it clean{loc}", "the surface{loc} should be clean",
            "it has to be spotless{loc}"),
    INSTALL: ("a screw is wanted{loc}", "there should be a screw{loc}", "we need a screw{loc}",
              "I need a screw{loc}"),
}
_GOALS_AFTER_DRILL: Final = {CLEAN: ("the chips have to go", "I want the shavings gone", "the hole should be clean"),
                             INSTALL: ("the hole should end up with a screw in it", "a screw is wanted in the hole",
                                       "the new hole needs a screw")}
_IMP_VERBS: Final = {DRILL: ("drill a hole", "make a hole", "drill", "put a hole"),
                     CLEAN: ("clean the spot", "wipe the spot", "sweep the dust", "clean up", "wipe it down"),
                     INSTALL: ("install a screw", "put in a screw", "insert a screw", "screw in a screw")}
#: The second mention of a step said twice.
_REPEATS: Final = {DRILL: ("please drill it", "just drill it", "drill it through", "drill it please"),
                   CLEAN: ("give it a good wipe", "make sure it's really clean", "wipe it properly",
                           "clean it well"),
                   INSTALL: ("screw it in properly", "make sure it's in properly", "turn it until it stops",
                             "fix it well")}
#: Waivers and deferrals of a sub-goal the plan lacks.
_WAIVERS: Final = {
    CLEAN: ("leave the shavings, someone will vacuum", "no cleanup needed", "don't bother with the dust",
            "the cleaning is for later", "leave the mess, it's fine"),
    DRILL: ("no drilling today", "the drilling can wait till tomorrow",
            "don't bother drilling", "leave the drilling for another day"),
    INSTALL: ("the screw is for tomorrow", "no screw yet", "the screw comes later, not now",
              "leave the screw for the next shift"),
}
#: (terse waivers say "no": a bare "screw later" would read as the step itself)
_TERSE_WAIVERS: Final = {CLEAN: ("no cleanup", "no cleaning", "no cleanup needed"), DRILL: ("no drilling", "no hole"),
                         INSTALL: ("no screw", "no screw yet", "no screw today")}
_NN_WAIVERS: Final = {CLEAN: ("no need clean", "cleaning is for after, not now"),
                      DRILL: ("no need drill", "drill is for other day"),
                      INSTALL: ("no need screw", "screw is for tomorrow")}
#: (separator, opening of the Other unit) of a corrected spot: "the top - sorry, the bottom right".
_CORRECTIONS: Final = ((" - ", "sorry, "), (", ", "no, "), (" - ", "I mean "), (", ", "sorry, I meant "),
                       (" - ", "no, "))
_SPEECH_CORRECTIONS: Final = ((" ", "no sorry "), (" ", "i mean "), (" ", "no wait "), (" ", "sorry i meant "))
#: (separator, opening of the step's unit) after a false start: "drill - no wait, just clean it".
_FALSE_STARTS: Final = ((" - ", "no wait, just "), (" - ", "no, actually "), (", ", "no, "),
                        (" - ", "scratch that, "))
_SPEECH_FALSE_STARTS: Final = ((" ", "no wait "), (" ", "no actually "), (" ", "uh no just "))
_FALSE_START_VERBS: Final = {DRILL: ("drill", "drill the", "make a hole"), CLEAN: ("clean", "wipe the", "sweep"),
                             INSTALL: ("screw", "put a screw", "install the")}
_NN_ORDER: Final = {"first": ("first ", "at first ", "firstly "), "then": ("after ", "then ", "after this "),
                    "last": ("at last ", "finally ", "in the end ")}
_SPEECH_JOIN: Final = (" and then ", " then ", " and uh ", " and after that ", " and then like ", " okay and then ")
_SPEECH_OPEN: Final = ("um ", "okay um ", "so ", "uh so ", "okay so uh ", "alright um ", "")


def _tool_word(rng: np.random.Generator, tool: str) -> str:
    word, _article = pick(rng, P.TOOL_WORDS[tool])
    return word


class _Writer:
    """Writes one styled answer; every choice is a draw from ``rng`` (the style stream)."""

    def __init__(self, rng: np.random.Generator, style: Style, plan: Sequence[str], spot: str,
                 tools: Mapping[int, str]) -> None:
        self.rng, self.style, self.spot = rng, style, spot
        self.plan = tuple(plan)
        self.tools = dict(tools)
        self.steps = plan_steps(plan, spot)
        self.named = False  # the spot has been named for some step
        # the step (if any) that starts with another sub-goal's verb, taken back
        self.false_start_at = int(rng.integers(len(self.steps))) if chance(rng, style.false_start) else -1

    # --- MES bookkeeping ------------------------------------------------------------------------

    def _loc(self, st: _Step) -> None:
        self.named = True
        if (st.subgoal, "loc", st.spot) not in st.mes:
            st.mes.append((st.subgoal, "loc", st.spot))

    def _tool(self, b: SentenceBuilder, st: _Step, head: str) -> None:
        """Name the step's tool (only one the original answer stated) with ``head`` ("w/ ", " with ")."""
        tool = self.tools.get(st.index)
        if tool is None or st.tool is not None or not chance(self.rng, self.style.p_tool):
            return
        b.lit(head)
        b.slot("TOOL", _tool_word(self.rng, tool))
        st.tool = tool
        st.mes.append((st.subgoal, "tool", tool))

    def _spot_text(self, spot: str, table: Mapping[str, Sequence[str]], described: float = 0.2) -> str:
        if chance(self.rng, described):
            return pick(self.rng, _DESCRIBED_SPOTS[spot])
        return pick(self.rng, table[spot])

    def _wrong_spot(self) -> str:
        return pick(self.rng, [s for s in SPOTS if s != self.spot])

    def _names_spot(self, st: _Step) -> bool:
        """Whether this step names its spot: the first one mostly, later ones sometimes."""
        return chance(self.rng, 0.85 if not self.named else 0.25)

    # --- the shared devices ---------------------------------------------------------------------

    def _open(self, b: SentenceBuilder, st: _Step, speech: bool = False, opening: str = "") -> None:
        """Start ``st``'s unit (after ``opening``), maybe after a false start: another sub-goal's verb, taken
        back, in an Other unit of its own ("drill - no wait, just clean it")."""
        if st.index != self.false_start_at:
            b.unit(st.subgoal, st.index)
            b.lit(opening)
            return
        other = pick(self.rng, [s for s in SUBGOALS if s != st.subgoal])
        b.unit(OTHER)
        b.lit(opening)
        b.lit(pick(self.rng, _FALSE_START_VERBS[other]))
        sep, lead = pick(self.rng, _SPEECH_FALSE_STARTS if speech else _FALSE_STARTS)
        b.sep(sep)
        b.unit(st.subgoal, st.index)
        b.lit(lead)

    def _correction(self, b: SentenceBuilder, st: _Step, table: Mapping[str, Sequence[str]],
                    speech: bool = False) -> None:
        """The spot named, wrongly first and then right: "the top - sorry, the bottom right" (an Other unit
        holds the correction; the step's loc is the spot said last)."""
        b.slot("LOC", pick(self.rng, table[self._wrong_spot()]))
        sep, lead = pick(self.rng, _SPEECH_CORRECTIONS if speech else _CORRECTIONS)
        b.sep(sep)
        b.unit(OTHER)
        b.lit(lead)
        b.slot("LOC", pick(self.rng, table[self.spot]))
        self._loc(st)

    def _spot(self, b: SentenceBuilder, st: _Step, table: Mapping[str, Sequence[str]], prep: str = "",
              speech: bool = False, described: float = 0.2, correct: bool = True) -> bool:
        """The step's spot after ``prep``, maybe corrected (only where nothing of the step follows the spot:
        ``correct``); True if a correction closed the step's unit."""
        b.lit(prep)
        if correct and chance(self.rng, self.style.correction):
            self._correction(b, st, table, speech)
            return True
        b.slot("LOC", self._spot_text(st.spot, table, described))
        self._loc(st)
        return False

    def _repeat(self, b: SentenceBuilder, st: _Step, joiner: str, lower: bool = False) -> None:
        """Say ``st`` a second time, in a unit of its own with the same step index."""
        if not chance(self.rng, self.style.repeat):
            return
        b.sep(joiner)
        b.unit(st.subgoal, st.index)
        text = pick(self.rng, _REPEATS[st.subgoal])
        b.lit(text.lower().replace("'", "") if lower else text)

    def _waiver(self, kind: str) -> str | None:
        absent = [s for s in (CLEAN, DRILL, INSTALL) if s not in self.plan]
        if not absent or not chance(self.rng, self.style.waiver):
            return None
        sg = pick(self.rng, absent)
        bank = {"terse": _TERSE_WAIVERS, "non-native": _NN_WAIVERS}.get(kind, _WAIVERS)
        return pick(self.rng, bank[sg])

    # --- the kinds --------------------------------------------------------------------------------

    def _tail(self, b: SentenceBuilder, st: _Step, closed: bool, tool_head: str, joiner: str,
              lower: bool = False) -> None:
        """What may follow a step's spot: its tool and a second mention (not after a correction, whose Other
        unit is then open)."""
        if closed:
            return
        self._tool(b, st, tool_head)
        self._repeat(b, st, joiner, lower)

    def terse(self) -> tuple[list[Sentence], str]:
        """Fragments and shorthand: "drill ctr", "UR: sweep, drill", "1) sweep ctr 2) drill ctr", arrows."""
        rng, steps = self.rng, self.steps
        form = pick(rng, ("arrows", "colon", "numbered", "lines", "lines"))
        if len(steps) == 1:
            form = pick(rng, ("single", "single", "lines"))
        b = SentenceBuilder(f"style/terse/{form}")
        sentences: list[Sentence] = []
        pls = " pls" if chance(rng, 0.2) else ""
        if form in ("arrows", "colon") and chance(rng, 0.6):
            # One spot phrase explicitly governs every step ("UR: sweep, drill"): a loc for each.
            head = chance(rng, 0.5)
            loc = pick(rng, _TERSE_SPOTS[self.spot])
            for k, st in enumerate(steps):
                if k:
                    b.sep(" -> " if form == "arrows" else ", ")
                b.unit(st.subgoal, st.index)
                if k == 0 and head:
                    b.slot("LOC", loc)
                    b.lit(": ")
                b.slot("VERB", pick(rng, _TERSE_VERBS[st.subgoal]))
                self._tool(b, st, " w/ ")
                self._loc(st)
            if not head:
                b.lit(pick(rng, (", all ", " @ ", ", all at ")))
                b.slot("LOC", loc)
            b.lit(pls)
            sentences.append(b.build(capitalise=False))
        else:
            for k, st in enumerate(steps):
                if form == "lines" and k:
                    sentences.append(b.build(capitalise=False))
                    b = SentenceBuilder(f"style/terse/{form}")
                elif form == "numbered":
                    b.sep(f" {k + 1}) " if k else "1) ")
                elif k:
                    b.sep(" -> " if form == "arrows" else ", ")
                self._open(b, st)
                if form == "lines" and k and chance(rng, 0.3):
                    b.lit("then ")
                b.slot("VERB", pick(rng, _TERSE_VERBS[st.subgoal]))
                closed = False
                if form == "single" and chance(rng, 0.4):  # "screw -> BR pls"
                    b.lit(" -> ")
                    b.slot("LOC", pick(rng, _TERSE_SPOTS[self.spot]))
                    self._loc(st)
                elif self._names_spot(st):
                    closed = self._spot(b, st, _TERSE_SPOTS, " ", described=0.05)
                self._tail(b, st, closed, " w/ ", " - ")
            b.lit(pls)
            if chance(rng, 0.15):
                b.sep(".")
            sentences.append(b.build(capitalise=False))
        waived = self._waiver_sentence("terse", "", capitalise=False)
        if waived:
            sentences.append(waived)
        return sentences, "\n"

    def speech(self) -> tuple[list[Sentence], str]:
        """One run-on, lowercase line: fillers, self-repairs, homophones, no punctuation."""
        rng = self.rng
        b = SentenceBuilder("style/speech")
        opening = pick(rng, _SPEECH_OPEN)
        for k, st in enumerate(self.steps):
            if k:
                b.sep(pick(rng, _SPEECH_JOIN))
            self._open(b, st, speech=True, opening=opening if k == 0 else "")
            if k == 0:
                if len(self.steps) > 1 and chance(rng, 0.4):
                    b.lit("first ")
            elif chance(rng, 0.3):
                b.lit(pick(rng, _FILLERS))
            verb = pick(rng, [v for v in P.VERBS[st.subgoal] if v.tool is None])
            back = bool(verb.after_objects) and st.after_drill and chance(rng, 0.5)
            obj = pick(rng, verb.after_objects if back else verb.objects)
            words = obj.split(" ")
            if len(words) > 1 and chance(rng, 0.25):  # a self-repair: "drill a uh a hole"
                words = [words[0], "uh", *words]
            obj = " ".join(_HOMOPHONES["hole"] if w == "hole" and chance(rng, 0.5) else w for w in words)
            b.slot("VERB", verb.base)
            b.lit(" ")
            b.slot("OBJ", obj)
            closed = False
            # "the chips", "into the hole" refer to the drilled spot: no spot phrase after them
            if not back and self._names_spot(st):
                closed = self._spot(b, st, _SPEECH_SPOTS, " " + pick(rng, _SPEECH_PREPS), speech=True,
                                    described=0.1)
            elif k and not back and chance(rng, 0.5):
                b.lit(" " + pick(rng, ("there", "their", "over their", "in the same spot")))
            self._tail(b, st, closed, " with the ", pick(rng, (" and ", " uh ", " i mean ")), lower=True)
        waiver = self._waiver("speech")
        if waiver:
            b.sep(pick(rng, (" and ", " oh and ", " um ")))
            b.unit(OTHER)
            b.lit(waiver.replace(",", "").replace("'", "").lower())
        return [b.build(capitalise=False)], " "

    def non_native(self) -> tuple[list[Sentence], str]:
        """Short sentences without articles, present tense, light typos."""
        rng = self.rng
        out: list[Sentence] = []
        n = len(self.steps)
        for k, st, b in self._sentence_per_step("style/non-native"):
            if n > 1 and chance(rng, 0.6):
                b.lit(pick(rng, _NN_ORDER["first" if k == 0 else "last" if k == n - 1 else "then"]))
            closed = False
            if st.after_drill and st.subgoal in _NN_AFTER_DRILL and chance(rng, 0.5):
                b.slot("VERB", self._typo(pick(rng, _NN_AFTER_DRILL[st.subgoal])))
            else:
                b.slot("VERB", self._typo(pick(rng, _NN_CLAUSES[st.subgoal])))
                if self._names_spot(st):
                    closed = self._spot(b, st, _PLAIN_SPOTS, " " + pick(rng, _NN_PREPS), described=0.1)
                elif k:
                    b.lit(pick(rng, (" there", " same place", " in same spot", "")))
            self._tail(b, st, closed, " with ", ", ")
            b.sep(pick(rng, (".", ".", "", "!")))
            out.append(b.build(capitalise=chance(rng, 0.7)))
        waived = self._waiver_sentence("non-native", ".")
        if waived:
            out.append(waived)
        return out, "\n" if any(not s.text.endswith((".", "!")) for s in out[:-1]) else " "

    def _waiver_sentence(self, kind: str, end: str, *, capitalise: bool = True) -> Sentence | None:
        """A waiver of a step the plan lacks as a sentence of its own (an ``Other`` unit), by the style's rate."""
        waiver = self._waiver(kind)
        if not waiver:
            return None
        b = SentenceBuilder(f"style/{kind}/waiver")
        b.unit(OTHER)
        b.lit(waiver)
        b.sep(end)
        return b.build(capitalise=capitalise)

    def _sentence_per_step(self, template: str) -> Iterator[tuple[int, _Step, SentenceBuilder]]:
        """Each step with its index and a new sentence of ``template``, its unit opened."""
        for k, st in enumerate(self.steps):
            b = SentenceBuilder(template)
            self._open(b, st)
            yield k, st, b

    def _typo(self, text: str) -> str:
        """A light typo in one longer word of the step's verb phrase (never in its spot or tool)."""
        if not chance(self.rng, 0.3):
            return text
        ws = text.split(" ")
        long = [i for i, w in enumerate(ws) if len(w) > 3 and w.isalpha()]
        if long:
            i = pick(self.rng, long)
            ws[i] = misspell(ws[i], self.rng)
        return " ".join(ws)

    def goals(self) -> tuple[list[Sentence], str]:
        """Goal statements and wishes in execution order, some steps as plain imperatives."""
        rng = self.rng
        out: list[Sentence] = []
        n = len(self.steps)
        for k, st, b in self._sentence_per_step("style/goals"):
            if n > 1 and k and chance(rng, 0.7):
                b.lit(pick(rng, ("then ", "after that ", "and then ", "finally " if k == n - 1 else "next ")))
            elif n > 1 and k == 0 and chance(rng, 0.4):
                b.lit("first ")
            name = self._names_spot(st)
            goal = chance(rng, 0.7)
            closed = False
            if goal and st.after_drill and st.subgoal in _GOALS_AFTER_DRILL and chance(rng, 0.4):
                b.slot("VERB", pick(rng, _GOALS_AFTER_DRILL[st.subgoal]))
            elif goal and name and chance(rng, 0.5):
                head, _, tail = pick(rng, _GOALS_LOC[st.subgoal]).partition("{LOC}")
                b.lit(head)
                b.slot("LOC", self._spot_text(st.spot, _NOUN_SPOTS, described=0.35))
                self._loc(st)
                b.lit(tail)
            elif goal:
                head, _, tail = pick(rng, _GOALS[st.subgoal]).partition("{loc}")
                b.slot("VERB", head)
                if name:  # a correction only where the spot ends the clause
                    closed = self._spot(b, st, _AT_SPOTS, " ", described=0.0, correct=not tail)
                b.lit(tail)
            else:
                b.slot("VERB", pick(rng, _IMP_VERBS[st.subgoal]))
                if name:
                    closed = self._spot(b, st, _AT_SPOTS, " ", described=0.0)
            self._tail(b, st, closed, " using the ", pick(rng, (" - ", ", ", " so ")))
            b.sep(".")
            out.append(b.build(capitalise=True))
        waived = self._waiver_sentence("goals", ".")
        if waived:
            out.insert(int(rng.integers(len(out) + 1)), waived)
        return out, " "


#: Spots as noun phrases without a preposition ("the top right", "the right-hand side at the top").
_NOUN_SPOTS: Final = {s: tuple(p for p in v if " uh " not in p and " um " not in p and "write" not in p)
                      for s, v in _SPEECH_SPOTS.items()}
#: Spots as location phrases ("at the lower right", "on the right-hand side at the top").
_AT_SPOTS: Final = {s: (*(f"{p} {w}" for p in ("at", "in", "on") for w in _NOUN_SPOTS[s]),
                        *(f"at {w}" for w in _DESCRIBED_SPOTS[s]), *(f"on {w}" for w in _DESCRIBED_SPOTS[s][:2]))
                    for s in SPOTS}


def styled_answer(rng: np.random.Generator, style: Style, plan: Sequence[str], spot: str,
                  tools: Mapping[int, str] | None = None) -> Answer:
    """A whole answer for ``plan`` (execution order) at ``spot`` written in ``style``.

    Parameters
    ----------
    rng : numpy.random.Generator
        The style stream (the crowd's own stream is not touched).
    style : Style
    plan : sequence of str
        Sub-goals in execution order.
    spot : str
    tools : mapping of int to str, optional
        Step index -> tool the worker had in mind (the world has it); the answer may name these only.

    Raises
    ------
    AssertionError
        If the text would not split into the generated sentences (a bug in the banks).

    Examples
    --------
    >>> a = styled_answer(np.random.default_rng(1), Style("speech", use=1.0, repeat=1.0), ("DrillHole",),
    ...                   "center")
    >>> [(u.label, u.step) for s in a.sentences for u in s.units]
    [('DrillHole', 0), ('DrillHole', 0)]
    >>> a.text == a.text.lower() and "." not in a.text
    True
    """
    w = _Writer(rng, style, plan, spot, tools or {})
    sentences, joiner = {"terse": w.terse, "speech": w.speech, "non-native": w.non_native,
                         "goals": w.goals}[style.kind]()
    text = joiner.join(s.text for s in sentences)
    assert split_sentences(text) == [s.text for s in sentences], (text, [s.text for s in sentences])
    mes = tuple(t for st in w.steps for t in st.mes)
    return Answer(text=text, sentences=tuple(sentences), mes=mes,
                  tools={st.index: st.tool for st in w.steps if st.tool})
