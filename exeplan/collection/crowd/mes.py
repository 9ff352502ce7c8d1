"""Answers to the MES-level HIT: for one sub-goal, the five MES types in a worker's own words.

"please describe the five types of MES parameters {location, actions sequence, tool usage, human
requirement, working precondition} according to your expression habits" (the paper, section 4.1).
Each answer comes with its gold canonical values (``gold_mes_answers.parquet``), from which the
planner's knowledge base is learned: the most frequent fitting value per sub-goal and type, and the
variants workers used. Some variants ("be careful", "no rush") are deliberately not in the core
lexicon: the knowledge base has to learn them from these answers.

Examples
--------
>>> import numpy as np
>>> from exeplan.collection.crowd.workers import honest_habits
>>> rng = np.random.default_rng(2)
>>> ans = mes_answer(rng, honest_habits(rng), "DrillHole")
>>> sorted(ans)
['act', 'loc', 'precon', 'req', 'tool']
>>> text, values = ans["act"]
>>> set(values) <= {"place", "drill", "leave"}
True
"""

from __future__ import annotations

from typing import Final

import numpy as np

from exeplan.collection.crowd.phrasing import GIBBERISH_WORDS, LAZY_ANSWERS, SPOT_WORDS, TOOL_WORDS
from exeplan.collection.crowd.text import chance, pick
from exeplan.collection.crowd.workers import Habits
from exeplan.vocabulary import ACTIONS_FOR, CLEAN, DRILL, INSTALL, MES_TYPES, SPOTS, TOOLS_FOR

MesAnswer = dict[str, tuple[str, list[str]]]

# --- preconditions: (text, canonical values) ------------------------------------------------------

PRECON_ANSWERS: Final[dict[str, tuple[tuple[str, tuple[str, ...]], ...]]] = {
    CLEAN: (("the spot is dirty", ("spot dirty",)), ("there is dust on the spot", ("spot dirty",)),
            ("the surface is dirty", ("spot dirty",)), ("there is dirt", ("spot dirty",)),
            ("after drilling", ("after drilling",)), ("the drilling is done", ("after drilling",)),
            ("the hole has been drilled", ("after drilling",)), ("there are chips from drilling", ("after drilling",)),
            ("the spot is dirty or a hole was just drilled", ("spot dirty", "after drilling")),
            ("dust or chips are on the spot", ("spot dirty",)), ("I tell you to", ())),
    DRILL: (("the spot must be clean", ("point is clean",)), ("the point is clean", ("point is clean",)),
            ("the surface has to be clean", ("point is clean",)), ("there is no dust on the spot", ("point is clean",)),
            ("there is no hole yet", ("no hole exists",)), ("no hole exists there", ("no hole exists",)),
            ("the spot is clean and has no hole", ("point is clean", "no hole exists")),
            ("nothing was drilled there before", ("no hole exists",)),
            ("I give the order", ()), ("the board is fixed in place", ())),
    INSTALL: (("a hole exists", ("hole exists",)), ("there is a hole", ("hole exists",)),
              ("the hole has been drilled", ("hole exists",)), ("no screw in the hole yet", ("no screw in hole",)),
              ("the hole is empty", ("no screw in hole",)),
              ("no unnecessary tools are around", ("no unnecessary tool",)),
              ("nothing else is in the way", ("no unnecessary tool",)),
              ("there is a hole and no screw in it", ("hole exists", "no screw in hole")),
              ("the hole size is right", ())),
}
PRECON_PREFIXES: Final = ("", "only when ", "make sure ", "check that ", "when ", "precondition: ", "it needs: ")

# --- locations -----------------------------------------------------------------------------------

LOC_FORMS: Final = ("{w}", "the {w}", "at the {w}", "{w} spot", "the {w} of the board", "on the {w}")
LOC_ALL: Final = ("any of the three spots", "center, upper right or bottom right", "middle, top right, lower right",
                  "one of the spots on the board")
LOC_NONE: Final = ("the spot given in the task", "wherever I say", "the marked spot")

# --- action sequences ----------------------------------------------------------------------------

ACT_WORDS: Final[dict[str, tuple[str, ...]]] = {
    "place": ("place the {tool}", "put the {tool} on the spot", "move to the spot", "position the {tool}",
              "go to the spot", "bring the {tool} to the spot", "lower the {tool}", "place"),
    "sweep": ("sweep", "brush back and forth", "rub", "wipe", "clean", "sweep the dust away", "wipe it"),
    "drill": ("drill", "drill the hole", "start drilling", "push down and drill", "turn on the drill and drill"),
    "install": ("install", "screw it in", "turn the screwdriver", "tighten the screw", "install the screw"),
    "take screw": ("take a screw", "pick up a screw", "grab a screw", "get a screw from the box", "take screw"),
    "leave": ("leave", "lift it away", "move away", "go back", "retract the arm", "put the tool back",
              "leave the spot", "lift"),
}
ACT_JOINERS: Final = (", ", " then ", ", then ", " -> ", " and ", "; ", " > ")
ACT_TOOL_WORD: Final = {CLEAN: "brush", DRILL: "drill", INSTALL: "screwdriver"}

# --- tools and requirements ----------------------------------------------------------------------

TOOL_FORMS: Final = ("{t}", "a {t}", "use a {t}", "the {t}", "you need a {t}", "with a {t}")
#: Requirement answers: (text, values). The last ones name no requirement.
REQ_ANSWERS: Final[dict[str, tuple[tuple[str, tuple[str, ...]], ...]]] = {
    CLEAN: (("slowly please", ("slowly",)), ("sweep slowly", ("slowly",)), ("gently", ("slowly",)),
            ("keep the unneeded tools away", ("keep tools away",)), ("sweep precisely", ("precisely",)),
            ("be careful", ("precisely",)), ("no rush", ("slowly",)), ("clear the workspace", ("keep tools away",)),
            ("slowly and precisely", ("slowly", "precisely")), ("nothing special", ()), ("none", ())),
    DRILL: (("slowly", ("slowly",)), ("drill slowly", ("slowly",)), ("precisely", ("precisely",)),
            ("be precise", ("precisely",)), ("keep away from unneeded tools", ("keep tools away",)),
            ("dead on the mark", ("precisely",)), ("be careful", ("precisely",)), ("no rush", ("slowly",)),
            ("slowly and accurately", ("slowly", "precisely")), ("nothing", ()), ("none", ())),
    INSTALL: (("firmly", ("firmly",)), ("tighten it firmly", ("firmly",)), ("slowly", ("slowly",)),
              ("make it tight", ("firmly",)), ("good and snug", ("firmly",)), ("securely please", ("firmly",)),
              ("precisely", ("precisely",)), ("be careful", ("precisely",)),
              ("firmly but slowly", ("firmly", "slowly")),
              ("no requirements", ()), ("none", ())),
}


def _precon(rng: np.random.Generator, subgoal: str) -> tuple[str, list[str]]:
    text, values = pick(rng, PRECON_ANSWERS[subgoal])
    return pick(rng, PRECON_PREFIXES) + text, list(values)


def _loc(rng: np.random.Generator) -> tuple[str, list[str]]:
    r = rng.random()
    if r < 0.15:
        return pick(rng, LOC_ALL), list(SPOTS)
    if r < 0.2:
        return pick(rng, LOC_NONE), []
    spot = pick(rng, SPOTS)
    word = pick(rng, SPOT_WORDS[spot])
    form = pick(rng, LOC_FORMS if "corner" not in word else LOC_FORMS[:3])
    return form.replace("{w}", word), [spot]


def _act(rng: np.random.Generator, subgoal: str) -> tuple[str, list[str]]:
    seq = list(ACTIONS_FOR[subgoal])
    if chance(rng, 0.2):
        seq = seq[:-1]  # many stop before "leave"
    if "take screw" in seq and chance(rng, 0.15):
        seq.remove("take screw")
    joiner = pick(rng, ACT_JOINERS)
    parts = []
    for a in seq:
        key = "sweep" if a == "sweep" else a
        parts.append(pick(rng, ACT_WORDS[key]).replace("{tool}", ACT_TOOL_WORD[subgoal]))
    return joiner.join(parts), seq


def _tool(rng: np.random.Generator, subgoal: str) -> tuple[str, list[str]]:
    tools = list(TOOLS_FOR[subgoal])
    tool = pick(rng, tools) if subgoal != CLEAN or not chance(rng, 0.45) else "brush"
    word = pick(rng, TOOL_WORDS[tool])[0]
    text = pick(rng, TOOL_FORMS).replace("{t}", word)
    if text.startswith(("a ", "use a ", "you need a ", "with a ")) and word[0] in "aeiou":
        text = text.replace("a " + word, "an " + word)
    values = [tool]
    if subgoal == CLEAN and chance(rng, 0.2):
        other = pick(rng, [t for t in tools if t != tool])
        text += " or a " + pick(rng, TOOL_WORDS[other])[0]
        values.append(other)
    if subgoal == INSTALL and chance(rng, 0.15):
        text = "a screw and " + text
    return text, values


def _req(rng: np.random.Generator, subgoal: str) -> tuple[str, list[str]]:
    text, values = pick(rng, REQ_ANSWERS[subgoal])
    return text, list(values)


def mes_answer(rng: np.random.Generator, habits: Habits, subgoal: str) -> MesAnswer:
    """One worker's answer to the MES-level HIT for ``subgoal``: ``{mes_type: (text, values)}``."""
    if habits.spam is not None:
        out: MesAnswer = {}
        for t in MES_TYPES:
            if habits.spam == "gibberish":
                text = " ".join(pick(rng, GIBBERISH_WORDS) for _ in range(int(rng.integers(1, 4))))
            elif habits.spam == "copy":
                text = {"precon": "working precondition", "loc": "location", "act": "actions sequence",
                        "tool": "tool usage", "req": "human requirement"}[t]
            elif habits.spam == "generic":
                text = {"precon": "none", "loc": "the spot", "act": "do the task", "tool": "the tool",
                        "req": "be good"}[t]
            else:
                text = pick(rng, LAZY_ANSWERS)
            out[t] = (text, [])
        return out
    out = {"precon": _precon(rng, subgoal), "loc": _loc(rng), "act": _act(rng, subgoal),
           "tool": _tool(rng, subgoal), "req": _req(rng, subgoal)}
    if habits.lowercase:
        return out
    return {t: ((text[0].upper() + text[1:]) if chance(rng, 0.5) else text, v) for t, (text, v) in out.items()}
