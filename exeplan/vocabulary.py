"""The canonical vocabulary of the task (DESIGN section 2) and the synonym lexicon.

This is the one place that spells sub-goals, formulas, tasks, spots, MES types, tools, requirements,
action sequences and preconditions. Every other module imports these names instead of writing the
strings again, and every stage maps free text onto them through :data:`LEXICON`.

Examples
--------
>>> transition("DrillHole", "InstallScrew")
'tranDI'
>>> LEXICON.find("spot", "drill at the lower right corner")[0].value
'bottom-right'
>>> [m.value for m in LEXICON.find("tool", "use a drilling machine, then a screw driver")]
['driller', 'screwdriver']
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Final, Literal

# --- sub-goals, formulas, tasks -------------------------------------------------------------------

CLEAN: Final = "CleanSpot"
DRILL: Final = "DrillHole"
INSTALL: Final = "InstallScrew"
OTHER: Final = "Other"

#: The basic formulas of Table 1, in the paper's order.
SUBGOALS: Final[tuple[str, ...]] = (CLEAN, DRILL, INSTALL)
#: The labels of the sentence classifier (Algorithm 1): the sub-goals and ``Other``.
LABELS: Final[tuple[str, ...]] = (*SUBGOALS, OTHER)

_LETTER: Final = {CLEAN: "C", DRILL: "D", INSTALL: "I"}
_SUBGOAL_OF_LETTER: Final = {v: k for k, v in _LETTER.items()}

#: The transition formulas of Table 1, in the paper's order.
TRANSITIONS: Final[tuple[str, ...]] = ("tranCD", "tranDC", "tranCI", "tranIC", "tranDI", "tranID")
#: All 9 formulas of Table 1 (the columns of the MLN weight table, the paper's Fig. 9).
FORMULAS: Final[tuple[str, ...]] = (*SUBGOALS, *TRANSITIONS)

TASKS: Final[tuple[str, ...]] = ("drill", "clean", "install")
TASK_OF_SUBGOAL: Final[Mapping[str, str]] = {DRILL: "drill", CLEAN: "clean", INSTALL: "install"}
SUBGOAL_OF_TASK: Final[Mapping[str, str]] = {v: k for k, v in TASK_OF_SUBGOAL.items()}

SubgoalName = Literal["CleanSpot", "DrillHole", "InstallScrew"]
LabelName = Literal["CleanSpot", "DrillHole", "InstallScrew", "Other"]
TaskName = Literal["drill", "clean", "install"]


def transition(first: str, second: str) -> str:
    """Name of the transition formula for sub-goal ``first`` directly followed by ``second``.

    >>> transition("CleanSpot", "DrillHole")
    'tranCD'
    """
    if first == second:
        raise ValueError(f"no transition formula from {first} to itself")
    return f"tran{_LETTER[first]}{_LETTER[second]}"


def transition_ends(name: str) -> tuple[str, str]:
    """The (first, second) sub-goals of a transition formula name.

    >>> transition_ends("tranIC")
    ('InstallScrew', 'CleanSpot')
    """
    if name not in TRANSITIONS:
        raise ValueError(f"unknown transition formula {name!r}")
    return _SUBGOAL_OF_LETTER[name[4]], _SUBGOAL_OF_LETTER[name[5]]


def formulas_of(subgoals: Iterable[str]) -> list[str]:
    """The formulas an ordered sequence of sub-goals grounds, each once, in Table 1 order.

    Sub-goals count once however often they repeat; transitions are consecutive distinct pairs.

    >>> formulas_of(["DrillHole", "InstallScrew", "CleanSpot"])
    ['CleanSpot', 'DrillHole', 'InstallScrew', 'tranIC', 'tranDI']
    """
    seq = list(subgoals)
    grounded = set(seq)
    grounded.update(transition(a, b) for a, b in pairwise(seq) if a != b)
    return [f for f in FORMULAS if f in grounded]


# --- the board and the MES ---------------------------------------------------------------------------

SPOTS: Final[tuple[str, ...]] = ("center", "upper-right", "bottom-right")
MES_TYPES: Final[tuple[str, ...]] = ("precon", "loc", "act", "tool", "req")
#: The MES types whose values a text states and the Table 5 metric scores.
MENTIONED_MES_TYPES: Final[tuple[str, ...]] = ("loc", "tool", "req")

TOOLS_FOR: Final[Mapping[str, tuple[str, ...]]] = {
    CLEAN: ("brush", "air hose", "cloth", "rag", "broom", "sweeper"),
    DRILL: ("driller",),
    INSTALL: ("screwdriver",),
}
TOOLS: Final[tuple[str, ...]] = tuple(t for s in SUBGOALS for t in TOOLS_FOR[s])
REQUIREMENTS: Final[tuple[str, ...]] = ("slowly", "precisely", "firmly", "keep tools away")
ACTIONS_FOR: Final[Mapping[str, tuple[str, ...]]] = {
    CLEAN: ("place", "sweep", "leave"),
    DRILL: ("place", "drill", "leave"),
    INSTALL: ("take screw", "place", "install", "leave"),
}
PRECONDITIONS_FOR: Final[Mapping[str, tuple[str, ...]]] = {
    CLEAN: ("spot dirty", "after drilling"),
    DRILL: ("point is clean", "no hole exists"),
    INSTALL: ("hole exists", "no screw in hole", "no unnecessary tool"),
}


# Action and precondition expressions: what a crowd answer or an instruction says for each canonical
# action sequence element and precondition above. They are not part of LEXICON (only planning reads
# act/precon, and the knowledge base extends LEXICON with them); the simulator reads the actions' to
# accept a plan's spelling of an action.
ACT_PRECON_EXPRESSIONS: Final[Mapping[str, Mapping[str, tuple[str, ...]]]] = {
    "act": {
        "take screw": ("take a screw", "take the screw", "pick up a screw", "pick a screw", "grab a screw",
                       "get a screw", "fetch a screw", "take screw", "pick up the screw", "grab the screw"),
        "place": ("place", "put", "position", "move to", "go to", "move the", "bring", "set", "locate",
                  "align", "approach", "placed", "positioned", "put it", "place it", "move", "lower",
                  "lowers", "bring down", "set down", "go over"),
        "sweep": ("sweep", "clean", "rub", "wipe", "brush", "scrub", "dust", "blow", "swept", "wiped",
                  "cleaned", "remove the dust", "sweeping", "wiping", "rubbing"),
        "drill": ("drill", "bore", "drilling", "make the hole", "make a hole", "perforate", "punch"),
        "install": ("install", "screw in", "screw it in", "drive", "tighten", "fasten", "insert",
                    "installing", "screw", "turn the screwdriver", "turn", "rotate", "twist"),
        "leave": ("leave", "left", "retract", "withdraw", "move away", "go back", "return", "back off",
                  "lift", "go away", "step back", "pull back", "leaves"),
    },
    "precon": {
        "spot dirty": ("spot dirty", "dirty", "dust", "dusty", "debris", "chips", "not clean", "messy",
                       "there is dirt", "dirt"),
        "after drilling": ("after drilling", "after drill", "drilled", "after the hole", "once drilled",
                           "after a hole is drilled", "hole is drilled", "chips from drilling",
                           "drilling is done", "drilling is finished", "after the drilling"),
        "point is clean": ("point is clean", "clean", "is clean", "spot clean", "no dust", "clear",
                           "cleaned"),
        "no hole exists": ("no hole exists", "no hole", "without a hole", "not drilled", "no existing hole",
                           "hole does not exist", "nothing was drilled", "not been drilled", "never drilled"),
        "hole exists": ("hole exists", "a hole", "there is a hole", "hole is there", "drilled hole",
                        "existing hole", "hole ready", "hole present"),
        "no screw in hole": ("no screw in hole", "no screw", "empty hole", "without a screw",
                             "hole is empty", "not screwed"),
        "no unnecessary tool": ("no unnecessary tool", "no unnecessary tools", "no other tools",
                                "no unneeded tools", "no tools in the way", "tools removed",
                                "nothing in the way", "clear of tools", "nothing else is in the way",
                                "nothing else in the way", "no other tool"),
    },
}

#: A plan's spelling of an action -> the canonical action (the paper's "left" is "leave").
ACTION_ALIASES: Final[Mapping[str, str]] = {
    expr: act for act, exprs in ACT_PRECON_EXPRESSIONS["act"].items() for expr in exprs if expr != act}


# --- the synonym lexicon ----------------------------------------------------------------------------
#
# Each category maps a canonical value onto the expressions that name it. Matching is on lower-cased
# words with punctuation removed, so "lower-right" and "lower right" are one expression, and the
# longest expression wins where two overlap ("drilling machine" is a tool, not the verb "drill").
# The hand-written core lives here; the knowledge base learned from the MES-level crowd answers adds
# the variants workers used (see ``Lexicon.extended``).

_CORE_LEXICON: Final[dict[str, dict[str, tuple[str, ...]]]] = {
    # Sub-goal keywords: the words that trigger task-centered analysis (the paper's "local database").
    "subgoal": {
        DRILL: ("drill", "drills", "drilled", "drilling", "bore", "bores", "bored", "boring", "perforate",
                "perforated", "perforating", "make a hole", "punch a hole", "punch", "hole", "pierce", "pierced",
                "piercing", "punched", "punching"),
        CLEAN: ("clean", "cleans", "cleaned", "cleaning", "sweep", "sweeps", "swept", "sweeping", "wipe",
                "wipes", "wiped", "wiping", "remove", "removes", "removed", "removing", "dust", "dusting",
                "brush off", "blow", "blow off", "tidy", "clear", "clear away", "rub", "rubbing", "scrub",
                "wash", "vacuum", "dirt", "debris", "chips", "shavings", "get rid of", "getting rid of",
                "got rid of", "gotten rid of",
                # the other forms of the verbs above ("the hole cleared out", "the area tidied afterwards")
                "cleared", "clearing", "clears", "tidied", "tidying", "tidies", "blown", "blowing", "blows",
                "scrubbed", "scrubbing", "vacuumed", "vacuuming", "rubbed", "dusted"),
        INSTALL: ("install", "installs", "installed", "installing", "screw", "screws", "screwed", "screwing",
                  "fasten", "fastens", "fastened", "fastening", "fix", "mount", "insert", "tighten",
                  "drive in", "put in", "bolt",
                  # the other forms of the verbs above ("the screw tightened firmly")
                  "mounted", "mounting", "inserted", "inserting", "tightened", "tightening", "bolted"),
    },
    "spot": {
        "center": ("center", "centre", "middle", "central", "the center spot", "centre point", "midpoint",
                   "center point", "middle point", "middle of the board", "centre of the board"),
        "upper-right": ("upper right", "upper-right", "top right", "top-right", "upper right corner",
                        "top right corner", "upper right hand corner", "northeast", "north east",
                        "up right", "right top", "right upper"),
        "bottom-right": ("bottom right", "bottom-right", "lower right", "lower-right", "lower right corner",
                         "bottom right corner", "bottom right hand corner", "southeast", "south east",
                         "down right", "right bottom", "right lower"),
    },
    "tool": {
        "brush": ("brush", "brushes", "paint brush", "bristle brush", "hand brush", "brsh"),
        "air hose": ("air hose", "airhose", "air gun", "compressed air", "air blower", "blower", "air hoze"),
        "cloth": ("cloth", "cloths", "towel", "microfiber", "cleaning cloth", "wipe cloth"),
        "rag": ("rag", "rags", "shop rag", "old rag"),
        "broom": ("broom", "brooms", "small broom", "hand broom"),
        "sweeper": ("sweeper", "sweepers", "dust sweeper", "vacuum", "vacuum cleaner", "dustpan"),
        "driller": ("driller", "drillers", "drilling arm", "drilling machine", "drill machine", "power drill",
                    "drill press", "electric drill", "drill gun", "drilling tool", "drill bit", "the drill",
                    "a drill", "your drill", "drill tool", "cordless drill"),
        "screwdriver": ("screwdriver", "screwdrivers", "screw driver", "screw drive", "screw gun",
                        "install machine", "electric screwdriver", "power screwdriver", "drill driver",
                        "screwdiver", "skrewdriver"),
    },
    "req": {
        # "carefully" is precise work, as the volunteers' annotation guide has it (GUIDE.md: precisely = carefully,
        # accurately, exactly), not slow work.
        "slowly": ("slowly", "slow", "gently", "unhurriedly", "gradually", "take your time", "not too fast",
                   "at low speed", "low speed", "steadily", "without rushing"),
        "precisely": ("precisely", "precise", "accurately", "accurate", "exactly", "exact", "precision",
                      "carefully aligned", "perfectly", "straight", "carefully", "careful", "with care"),
        "firmly": ("firmly", "firm", "tightly", "tight", "securely", "secure", "snugly", "all the way"),
        "keep tools away": ("keep tools away", "keep the tools away", "keep the unneeded tools away",
                            "keep other tools away", "remove unneeded tools", "keep away from unneeded tools",
                            "clear the tools", "no tools in the way", "put other tools away",
                            "keep unnecessary tools away", "tools out of the way", "keep unneeded tools away",
                            "keep the other tools away",
                            # however the tools are kept or put away: "keep all other tools away from the board",
                            # "put tools away after", "keep the other tools off the board", "no tools left lying"
                            "tools away", "tools off the board", "take away the tools", "no tools left",
                            "no tools are left"),
    },
}


@dataclass(frozen=True, slots=True)
class Mention:
    """One lexicon match in a text: the canonical value, the words that matched, and where."""

    category: str
    value: str
    expression: str
    start: int  # first word index (in :func:`words` of the text)
    end: int  # one past the last word index


_WORD = re.compile(r"[a-z0-9]+")


def words(text: str) -> list[str]:
    """Lower-cased words of ``text`` without punctuation; the unit the lexicon matches on.

    >>> words("Drill a hole at the lower-right corner!")
    ['drill', 'a', 'hole', 'at', 'the', 'lower', 'right', 'corner']
    """
    return _WORD.findall(text.lower())


def word_spans(text: str) -> list[tuple[int, int]]:
    """The character spans of :func:`words` in ``text`` (lower-case ``text``: the spans are its own).

    >>> word_spans("after drilling, wipe")
    [(0, 5), (6, 14), (16, 20)]
    """
    return [m.span() for m in _WORD.finditer(text.lower())]


#: The things of the workcell a step may act on besides its spots ("wipe the surface", "drill the plate"): a
#: step verb whose object is none of these (nor a spot, tool or dirt) is about something else ("wash the
#: dishes"); the spelling corrector knows them too ("suurface").
WORKCELL_NOUNS: Final = frozenset({"spot", "spots", "surface", "area", "board", "plate", "panel", "piece", "workpiece",
                                   "part", "position", "point", "place", "location", "corner", "side", "hole", "holes",
                                   "screw", "screws", "center", "centre", "middle", "top", "bottom", "right"})

#: What a CleanSpot removes, by lemma ("remove the dust"; "remove the tools" moves tools): the planner's checks of
#: debris read them ("the dirt would throw the bit off", "no chips left").
DEBRIS_NOUNS: Final = frozenset({"dust", "dirt", "debris", "chip", "chips", "shaving", "shavings", "mess", "residue",
                                 "particle", "powder", "grime", "crumb", "swarf", "crud", "gunk", "grit", "filing",
                                 "sawdust", "flake", "scrap", "fragment", "piece", "leftover"})

#: Words that put a step in a sequence ("then screwdriver", "so driller first", "clean it later"): the order
#: rules read them, and the spelling corrector knows them too ("befor", "aftr", "frist").
ORDER_WORDS: Final = frozenset({"then", "first", "next", "after", "afterwards", "afterward", "finally", "last",
                                "lastly", "before", "later"})

#: The spot grammar (:func:`composed_spots`): each spot of the board by its one vertical coordinate (the board
#: has one spot per height, so "the upper one", "nearest the bottom edge on the right", "right-hand side at the
#: top" each name one spot), the words that make a coordinate a spot's name, and the side the spots are on.
SPOT_COORDINATES: Final[Mapping[str, frozenset[str]]] = {
    "upper-right": frozenset({"top", "upper", "uppermost", "topmost", "higher", "highest", "north"}),
    "bottom-right": frozenset({"bottom", "lower", "lowest", "bottommost", "south"}),
}
SPOT_HEADS: Final = frozenset({"one", "spot", "corner", "edge", "side", "position", "point", "location", "place"})
SPOT_SIDE: Final = frozenset({"right", "righthand", "rightmost", "east"})
#: Words that put a description off the board ("the lower left"): no spot is composed near them.
_OFF_BOARD: Final = frozenset({"left", "lefthand", "leftmost", "west"})
_SPOT_WINDOW: Final = 5
#: Prepositions that make "the top" / "the bottom" after them a place.
_AT_A_PLACE: Final = frozenset({"at", "on", "in", "into"})


def composed_spots(toks: Sequence[str], taken: Sequence[bool] = ()) -> list[Mention]:
    """Spots described by their coordinate rather than named (the spot grammar, :data:`SPOT_COORDINATES`): a
    vertical word followed by a spot's head word ("the upper one", "the bottom edge") or with the right side
    within a few words ("right-hand side at the top", "over at the top, right-hand side"), none of the words
    taken by a named spot and no left side near.

    >>> [(m.value, m.expression) for m in composed_spots(words("the spot nearest the bottom edge on the right"))]
    [('bottom-right', 'bottom edge')]
    >>> [m.value for m in composed_spots(words("do the upper one first"))]
    ['upper-right']
    >>> composed_spots(words("wipe from the top down")), composed_spots(words("the lower left"))
    ([], [])
    >>> [m.value for m in composed_spots(words("drill at the bottom... I mean"))]
    ['bottom-right']
    """
    free = [not t for t in taken] if taken else [True] * len(toks)
    out: list[Mention] = []
    for i, w in enumerate(toks):
        spot = next((s for s, ws in SPOT_COORDINATES.items() if w in ws), None)
        if spot is None or not free[i]:
            continue
        near = range(max(0, i - _SPOT_WINDOW), min(len(toks), i + _SPOT_WINDOW + 1))
        if any(toks[j] in _OFF_BOARD for j in near):
            continue
        if i + 1 < len(toks) and toks[i + 1] in SPOT_HEADS and free[i + 1]:
            j = i + 1
        elif i >= 2 and toks[i - 1] == "the" and toks[i - 2] in _AT_A_PLACE:
            j = i  # "drill at the bottom": a coordinate as the place itself names the one spot there
        else:
            j = next((j for j in near if toks[j] in SPOT_SIDE and free[j]), -1)
            if j < 0:
                continue
        start, end = min(i, j), max(i, j) + 1
        if not all(free[start:end]):
            continue
        free[start:end] = [False] * (end - start)
        out.append(Mention("spot", spot, " ".join(toks[start:end]), start, end))
    return out


#: Entries :meth:`Lexicon.find` keeps (all are dropped when it is full).
FIND_CACHE_SIZE: int = 1 << 16


class Lexicon:
    """Maps expressions onto canonical values, by category, with longest-match-first phrase matching.

    Parameters
    ----------
    entries : mapping
        ``{category: {canonical value: (expression, ...)}}``.
    """

    def __init__(self, entries: Mapping[str, Mapping[str, Iterable[str]]]) -> None:
        self.entries: dict[str, dict[str, tuple[str, ...]]] = {
            cat: {value: tuple(dict.fromkeys(exprs)) for value, exprs in values.items()}
            for cat, values in entries.items()
        }
        # Per category, phrase (as a word tuple) -> canonical value; longest phrases first.
        self._phrases: dict[str, list[tuple[tuple[str, ...], str, str]]] = {}
        for cat, values in self.entries.items():
            table = {}
            for value, exprs in values.items():
                for expr in (value, *exprs):
                    key = tuple(words(expr))
                    if key:
                        table.setdefault(key, (value, expr))
            self._phrases[cat] = sorted(((k, v, e) for k, (v, e) in table.items()), key=lambda t: -len(t[0]))
        # Per category, first word -> ranks in ``_phrases``: find() tries only phrases that can start at a
        # word of the text (scanning every phrase at every position cost ~1 ms a call in the planner).
        self._by_first: dict[str, dict[str, list[int]]] = {}
        for cat, phrases in self._phrases.items():
            index: dict[str, list[int]] = {}
            for rank, (phrase, _, _) in enumerate(phrases):
                index.setdefault(phrase[0], []).append(rank)
            self._by_first[cat] = index
        self._found: dict[tuple[str, str | tuple[str, ...]], tuple[Mention, ...]] = {}

    @property
    def categories(self) -> tuple[str, ...]:
        return tuple(self.entries)

    def values(self, category: str) -> tuple[str, ...]:
        """The canonical values of ``category``."""
        return tuple(self.entries[category])

    def expressions(self, category: str, value: str) -> tuple[str, ...]:
        """All expressions of one canonical value (the value itself first)."""
        return (value, *self.entries[category].get(value, ()))

    def find(self, category: str, text: str | list[str]) -> list[Mention]:
        """All non-overlapping mentions of ``category`` in ``text``, in text order, longest match first."""
        # Memoised (a new list each call, the mentions are frozen): the planner's checks and the report's
        # four detectors ask about the same words hundreds of thousands of times.
        key = (category, text if isinstance(text, str) else tuple(text))
        cache = self._found
        hit = cache.get(key)
        if hit is None:
            if len(cache) >= FIND_CACHE_SIZE:
                cache.clear()
            hit = cache[key] = tuple(self._find(category, words(text) if isinstance(text, str) else list(text)))
        return list(hit)

    def _find(self, category: str, toks: list[str]) -> list[Mention]:
        taken = [False] * len(toks)
        found: list[Mention] = []
        phrases, index = self._phrases[category], self._by_first[category]
        # The same phrases in the same (longest-first) order as scanning them all, minus those that cannot match.
        at: dict[str, list[int]] = {}  # word -> where it stands: a phrase is tried where its first word is
        for i, w in enumerate(toks):
            at.setdefault(w, []).append(i)
        ranks = sorted({r for w in at for r in index.get(w, ())})
        for phrase, value, expr in (phrases[r] for r in ranks):
            n = len(phrase)
            for i in at[phrase[0]]:
                if tuple(toks[i : i + n]) == phrase and not any(taken[i : i + n]):
                    taken[i : i + n] = [True] * n
                    found.append(Mention(category, value, expr, i, i + n))
        if category == "spot":
            found = [m for m in found if not _within_a_spot(toks, m)]
            found.extend(composed_spots(toks, taken))
        return sorted(found, key=lambda m: m.start)

    def canonical(self, category: str, expression: str) -> str | None:
        """The canonical value an expression names exactly, or None.

        >>> LEXICON.canonical("tool", "Drilling Machine")
        'driller'
        """
        key = tuple(words(expression))
        for phrase, value, _ in self._phrases[category]:
            if phrase == key:
                return value
        return None

    def extended(self, variants: Mapping[str, Mapping[str, Iterable[str]]]) -> Lexicon:
        """A new lexicon with extra expressions (e.g. learned from the MES-level crowd answers)."""
        merged: dict[str, dict[str, list[str]]] = {
            cat: {v: list(e) for v, e in vals.items()} for cat, vals in self.entries.items()
        }
        for cat, vals in variants.items():
            for value, exprs in vals.items():
                merged.setdefault(cat, {}).setdefault(value, []).extend(exprs)
        return Lexicon(merged)


#: The hand-written core lexicon; the single source of synonyms for every stage.
#: What "the middle of ..." may be a place within ("drill it in the middle of the spot"): then no spot is named.
_WITHIN_WHAT = frozenset({"spot", "it", "hole", "one"})


def _within_a_spot(toks: Sequence[str], m: Mention) -> bool:
    """Whether a one-word center mention is a place within a spot ("in the middle of the spot", "centre of it"), not
    the center spot.

    >>> _within_a_spot(words("drill it in the middle of the spot"), Mention("spot", "center", "middle", 4, 5))
    True
    """
    if m.value != "center" or m.end - m.start != 1 or toks[m.end:m.end + 1] != ["of"]:
        return False
    rest = list(toks[m.end + 1:m.end + 3])
    if rest[:1] in (["the"], ["this"], ["that"], ["its"]):
        rest = rest[1:]
    return bool(rest) and rest[0] in _WITHIN_WHAT


LEXICON: Final[Lexicon] = Lexicon(_CORE_LEXICON)
