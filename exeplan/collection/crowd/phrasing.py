"""The phrase banks of the simulated crowd (training corpus). The lab set has its own (``lab.py``).

Everything here is data: module-level tuples and dicts, grouped by slot. A sentence is composed from
slots (opening, order word, verb phrase, object, location phrase, tool phrase, requirement phrase,
closing); ``compose.py`` does the composing, with each worker's preferences. Canonical values are
always spelled through :mod:`exeplan.vocabulary`, and every location, tool and requirement expression
used here is one that :data:`exeplan.vocabulary.LEXICON` maps onto the canonical value it stands for
(a test checks this), so the gold MES of a text is what the text states.

Examples
--------
>>> VERBS["DrillHole"][0].base, VERBS["DrillHole"][0].objects[0]
('drill', 'a hole')
>>> "bottom right corner" in SPOT_WORDS["bottom-right"]
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from exeplan.vocabulary import CLEAN, DRILL, INSTALL


@dataclass(frozen=True, slots=True)
class Verb:
    """A verb of a sub-goal with its forms and the objects it takes.

    ``after_objects`` refer back to an earlier step ("the chips", "into the hole") and are used only
    when that step precedes; ``tool`` is the tool a verb names by itself ("brush off" -> brush), which
    the text then states.
    """

    base: str
    ing: str
    pp: str
    objects: tuple[str, ...]
    after_objects: tuple[str, ...] = ()
    tool: str | None = None


# --- verb phrases ----------------------------------------------------------------------------------

_HOLE_OBJECTS: Final = ("a hole", "one hole", "a small hole", "a new hole", "a single hole", "a round hole",
                        "a screw hole", "a pilot hole", "a hole into the board", "a hole through the board",
                        "a hole in the board", "a 5 mm hole", "a tiny hole", "a deep hole", "a hole")

VERBS: Final[dict[str, tuple[Verb, ...]]] = {
    DRILL: (
        Verb("drill", "drilling", "drilled", (*_HOLE_OBJECTS, "into the board", "the board", "a neat hole")),
        Verb("make", "making", "made", ("a hole", "a small hole", "one hole", "a drilled hole",
                                        "a hole for the screw", "a new hole", "a hole in the board")),
        Verb("create", "creating", "created", ("a hole", "a small hole", "a drilled hole", "one hole")),
        Verb("punch", "punching", "punched", ("a hole", "a small hole", "a hole into the board")),
        Verb("cut", "cutting", "cut", ("a hole", "a small hole", "a round hole")),
        Verb("put", "putting", "put", ("a hole", "a hole in the board", "a small hole")),
        Verb("drill out", "drilling out", "drilled out", ("a hole", "a small hole")),
        Verb("open", "opening", "opened", ("a hole", "a small hole")),
    ),
    CLEAN: (
        Verb("clean", "cleaning", "cleaned",
             ("the spot", "the area", "the surface", "it", "the board", "the dust", "the place", "the dirt",
              "the working spot", "the point", "the spot thoroughly", "that spot"),
             ("the chips", "the dust", "the hole", "the debris", "the shavings", "the mess", "the hole area")),
        Verb("clean up", "cleaning up", "cleaned up", ("the spot", "the area", "the dust", "the mess", "the dirt"),
             ("the chips", "the mess", "the shavings", "the dust")),
        Verb("clean off", "cleaning off", "cleaned off", ("the dust", "the dirt", "the surface"),
             ("the chips", "the shavings")),
        Verb("sweep", "sweeping", "swept", ("the spot", "the dust", "the surface", "the area", "away the dust",
                                            "off the dirt"),
             ("away the chips", "the chips away", "the debris", "up the shavings")),
        Verb("wipe", "wiping", "wiped", ("the spot", "down the surface", "off the dust", "the area", "the board",
                                         "the dirt away", "the spot clean"),
             ("away the chips", "off the debris", "the hole clean")),
        Verb("remove", "removing", "removed", ("the dust", "the dirt", "all the dust", "any dirt", "the debris"),
             ("the chips", "the shavings", "the debris", "the drilling dust", "the dust from the hole")),
        Verb("clear", "clearing", "cleared", ("the spot", "the dust", "away the dirt", "the area"),
             ("away the chips", "the debris")),
        Verb("dust off", "dusting off", "dusted off", ("the spot", "the surface", "the board", "the area")),
        Verb("get rid of", "getting rid of", "gotten rid of", ("the dust", "the dirt", "any dust"),
             ("the chips", "the shavings", "the debris")),
        Verb("tidy up", "tidying up", "tidied up", ("the spot", "the area", "the surface")),
        Verb("scrub", "scrubbing", "scrubbed", ("the spot", "the surface", "the area")),
        Verb("rub", "rubbing", "rubbed", ("the spot clean", "the surface clean", "off the dirt")),
        Verb("blow", "blowing", "blown", ("the dust away", "away the dust", "off the dust"),
             ("away the chips", "the chips away", "off the shavings")),
        Verb("brush", "brushing", "brushed", ("off the dust", "the spot", "away the dust", "the dirt off"),
             ("away the chips", "off the debris"), tool="brush"),
        Verb("vacuum", "vacuuming", "vacuumed", ("the dust", "the spot", "up the dust"),
             ("up the chips", "the debris"), tool="sweeper"),
    ),
    INSTALL: (
        Verb("install", "installing", "installed", ("a screw", "the screw", "one screw", "a new screw",
                                                    "a small screw", "a screw"),
             ("a screw in the hole", "a screw into the hole", "the screw in the new hole",
              "a screw in the created hole", "a screw into the hole you drilled", "a screw into it")),
        Verb("screw in", "screwing in", "screwed in", ("a screw", "the screw", "one screw"),
             ("a screw into the hole", "the screw into the hole")),
        Verb("put", "putting", "put", ("a screw in", "a screw", "the screw in"),
             ("a screw in the hole", "a screw into the hole", "the screw into the hole", "a screw into it")),
        Verb("insert", "inserting", "inserted", ("a screw", "the screw", "one screw"),
             ("a screw into the hole", "the screw in the hole")),
        Verb("fasten", "fastening", "fastened", ("a screw", "the screw", "one screw"),
             ("a screw in the hole", "a screw into the hole")),
        Verb("drive", "driving", "driven", ("a screw in", "in a screw", "a screw"),
             ("a screw into the hole", "a screw into it")),
        Verb("fix", "fixing", "fixed", ("a screw", "the screw", "a screw in"),
             ("a screw in the hole", "a screw into the hole")),
        Verb("mount", "mounting", "mounted", ("a screw", "the screw"), ("a screw in the hole",)),
        Verb("place", "placing", "placed", ("a screw", "a screw in"), ("a screw in the hole", "a screw into the hole")),
        Verb("set", "setting", "set", ("a screw", "a screw in"), ("a screw into the hole",)),
        Verb("add", "adding", "added", ("a screw", "one screw"), ("a screw to the hole", "a screw into the hole")),
    ),
}

# --- locations -------------------------------------------------------------------------------------
# Expressions of each spot, by how they combine with a following noun: "noun" expressions take a
# suffix like " spot" or " of the board"; "adj" ones need a noun ("central spot"); "full" ones take
# only " of the board"-like suffixes ("the top right corner of the board").

SPOT_WORDS: Final[dict[str, tuple[str, ...]]] = {
    "center": ("center", "centre", "middle", "central", "midpoint", "center point", "middle point",
               "centre point"),
    "upper-right": ("upper right", "upper-right", "top right", "top-right", "upper right corner",
                    "top right corner", "upper right hand corner", "northeast", "right upper"),
    "bottom-right": ("bottom right", "bottom-right", "lower right", "lower-right", "lower right corner",
                     "bottom right corner", "bottom right hand corner", "southeast", "right bottom"),
}
_ADJ_SPOT_WORDS: Final = frozenset({"central"})
_FULL_SPOT_WORDS: Final = frozenset({"midpoint", "center point", "middle point", "centre point",
                                     "upper right corner", "top right corner", "upper right hand corner",
                                     "lower right corner", "bottom right corner", "bottom right hand corner"})
LOC_PREPOSITIONS: Final = ("at the", "in the", "on the", "at the very", "right in the")
NOUN_SUFFIXES: Final = (" spot", " point", " position", " area", " location", " part", " mark", " place")
BOARD_SUFFIXES: Final = (" of the board", " of the surface", " of the panel", " of the work surface",
                         " of the plate", " of the workpiece")


def spot_phrases(spot: str) -> tuple[str, ...]:
    """Every location phrase of ``spot`` the training crowd uses ("at the top right corner", ...).

    >>> "in the middle of the board" in spot_phrases("center")
    True
    >>> len(spot_phrases("upper-right")) > 100
    True
    """
    out: list[str] = []
    for expr in SPOT_WORDS[spot]:
        if expr in _ADJ_SPOT_WORDS:
            suffixes: tuple[str, ...] = NOUN_SUFFIXES
        elif expr in _FULL_SPOT_WORDS:
            suffixes = ("", *BOARD_SUFFIXES)
        else:
            suffixes = ("", *NOUN_SUFFIXES, *BOARD_SUFFIXES)
        for prep in LOC_PREPOSITIONS:
            if prep == "at the very" and expr not in ("center", "centre", "middle"):
                continue
            for suf in suffixes:
                out.append(f"{prep} {expr}{suf}")
    return tuple(out)


SPOT_PHRASES: Final[dict[str, tuple[str, ...]]] = {s: spot_phrases(s) for s in SPOT_WORDS}

#: Phrases for "the same spot as the previous step": they state no location value (co-reference).
COREF_LOCATIONS: Final = (" there", " at the same spot", " at that spot", " in the same place", " at the same place",
                          " there as well", " on that spot", " at the same point")

# --- tools -----------------------------------------------------------------------------------------
# (expression, takes an article). "compressed air" is a mass noun: "with compressed air".

_LEXICON_TOOL_WORDS: Final[dict[str, tuple[tuple[str, bool], ...]]] = {
    "brush": (("brush", True), ("soft brush", True), ("small brush", True), ("hand brush", True),
              ("bristle brush", True), ("paint brush", True), ("brsh", True)),
    "air hose": (("air hose", True), ("compressed air", False), ("air gun", True), ("air blower", True),
                 ("blower", True)),
    "cloth": (("cloth", True), ("cleaning cloth", True), ("towel", True), ("microfiber cloth", True),
              ("dry cloth", True), ("wipe cloth", True)),
    "rag": (("rag", True), ("old rag", True), ("shop rag", True)),
    "broom": (("broom", True), ("small broom", True), ("hand broom", True)),
    "sweeper": (("sweeper", True), ("vacuum cleaner", True), ("dust sweeper", True), ("dustpan", True)),
    "driller": (("driller", True), ("drill", True), ("drilling machine", True), ("power drill", True),
                ("electric drill", True), ("drilling arm", True), ("drill machine", True),
                ("drilling tool", True), ("drill press", True)),
    "screwdriver": (("screwdriver", True), ("screw driver", True), ("electric screwdriver", True),
                    ("power screwdriver", True), ("screw gun", True), ("screwdiver", True)),
}
#: Tool words that the core lexicon does not know: the planner can only learn them from the MES-level
#: answers (which use them too), as the paper's knowledge base learns "the variants workers used".
KB_ONLY_TOOL_WORDS: Final[dict[str, tuple[str, ...]]] = {
    "sweeper": ("shop vac", "dust pan"),
    "driller": ("hand drill",),
    "screwdriver": ("bit driver",),
}
TOOL_WORDS: Final[dict[str, tuple[tuple[str, bool], ...]]] = {
    t: (*ws, *((w, True) for w in KB_ONLY_TOOL_WORDS.get(t, ()))) for t, ws in _LEXICON_TOOL_WORDS.items()}
#: How a tool phrase follows the verb phrase ("{t}" is "the brush", "a brush" or "compressed air").
TOOL_AFTER: Final = (" with {t}", " using {t}", " by using {t}", " with the help of {t}", " with {t} please")
#: How a tool phrase opens the unit, before the verb phrase.
TOOL_BEFORE: Final = ("use {t} to ", "take {t} and ", "using {t}, ", "with {t}, ")
TOOL_ARTICLES: Final = ("the", "a", "your", "the")

# --- requirements ---------------------------------------------------------------------------------

REQ_WORDS: Final[dict[str, tuple[str, ...]]] = {
    # (not "carefully" or "with care": those are precise work, the annotation guide's precisely)
    "slowly": ("slowly", "gently", "unhurriedly", "at low speed", "not too fast", "without rushing", "steadily",
               "gradually"),
    "precisely": ("precisely", "accurately", "exactly", "with precision"),
    "firmly": ("firmly", "tightly", "securely", "all the way"),
}
#: Single-word requirement adverbs that may stand before the verb ("carefully drill a hole").
REQ_PRE_VERB: Final = frozenset({"slowly", "gently", "unhurriedly", "precisely", "accurately", "firmly",
                                 "securely", "steadily"})
REQ_AFTER: Final = (" {r}", " and do it {r}", ", {r}", " {r} please", " and please do it {r}")
KEEP_TOOLS_AWAY: Final = ("and keep the other tools away", "and keep unneeded tools away",
                          "and keep unnecessary tools away", "and keep the tools away",
                          "and put other tools away", "with no tools in the way", "and keep other tools away")
#: Which requirements a worker plausibly states for which sub-goal (with weights).
REQS_FOR: Final[dict[str, dict[str, float]]] = {
    CLEAN: {"slowly": 0.5, "keep tools away": 0.3, "precisely": 0.2},
    DRILL: {"slowly": 0.4, "precisely": 0.4, "keep tools away": 0.2},
    INSTALL: {"firmly": 0.6, "slowly": 0.2, "precisely": 0.2},
}

# --- order words and connectives ------------------------------------------------------------------

FIRST_WORDS: Final = ("First, ", "First ", "First of all, ", "To start, ", "Firstly, ", "At first, ",
                      "To begin with, ", "Step one: ", "For starters, ", "As a first step, ", "Initially, ")
#: Order words that take a gerund ("Start by drilling a hole").
FIRST_GERUND: Final = ("Start by ", "Begin by ", "Start with ")
THEN_WORDS: Final = ("Then ", "Then, ", "After that, ", "After that ", "Next, ", "Next ", "Afterwards, ",
                     "Second, ", "Secondly, ", "And then ", "Now ", "Subsequently, ", "After this, ")
LAST_WORDS: Final = ("Finally, ", "Finally ", "Lastly, ", "At the end, ", "In the end, ", "Last, ",
                     "To finish, ", "Last of all, ", "To conclude, ", "As the final step, ")
#: Connectives that join a following step into the same sentence (they open the next unit).
CONNECTIVES: Final = (", then ", " and then ", ", and then ", ", after that ", " and after that ", ", and ",
                      " then ", ", next ", " and afterwards ", ", afterwards ")
FINAL_CONNECTIVES: Final = (" and finally ", ", finally ", ", and lastly ")

#: Two steps A (first) and B (second) in one sentence with a temporal cue; ``reversed`` templates
#: mention B first. Fields: template id, how A is worded, how B is worded, the text pattern.
#: Forms: "imp" imperative, "ing" gerund, "you" second person, "pp" past participle, "short" bare verb.
PAIR_TEMPLATES: Final[tuple[tuple[str, bool, tuple[str, ...]], ...]] = (
    # (id, reversed, pieces) where pieces are "{A:form}", "{B:form}" or literal framing / separators
    ("after-ing", False, ("After ", "{A:ing}", "|, ", "{B:imp}")),
    ("after-you", False, ("After you ", "{A:base}", "|, ", "{B:imp}")),
    ("once-pp", False, ("Once you have ", "{A:pp}", "|, ", "{B:imp}")),
    ("when-pp", False, ("When you have ", "{A:pp}", "|, ", "{B:imp}")),
    ("done-ing", False, ("When you are done ", "{A:ing}", "|, ", "{B:imp}")),
    ("finished-ing", False, ("After you are finished ", "{A:ing}", "|, ", "{B:imp}")),
    ("as-soon-pp", False, ("As soon as you have ", "{A:pp}", "|, ", "{B:imp}")),
    ("followed-by", False, ("{A:imp}", "|, ", "followed by ", "{B:ing}")),
    ("before-you", True, ("Before you ", "{B:short}", "|, ", "{A:imp}")),
    ("before-you-obj", True, ("Before you ", "{B:base}", "|, ", "{A:imp}")),
    ("before-ing", True, ("Before ", "{B:ing}", "|, ", "{A:imp}")),
    ("before-make-sure", True, ("Before ", "{B:ing}", "|, ", "make sure to ", "{A:imp}")),
    ("prior-to", True, ("Prior to ", "{B:ing}", "|, ", "{A:imp}")),
    ("imp-after-ing", True, ("{B:imp}", "| ", "after ", "{A:ing}")),
    ("imp-after-you", True, ("{B:imp}", "| ", "after you ", "{A:base}")),
    ("imp-once-pp", True, ("{B:imp}", "| ", "once you have ", "{A:pp}")),
    ("but-first", True, ("{B:imp}", "|, ", "but first ", "{A:imp}")),
    ("but-x-first", True, ("{B:imp}", "|, ", "but ", "{A:imp}", " first")),
    ("but-before-that", True, ("{B:imp}", "|, ", "but before that ", "{A:imp}")),
    ("only-once-pp", False, ("Only once you have ", "{A:pp}", "|, ", "{B:imp}")),
    ("in-preparation-ing", True, ("In preparation for ", "{B:ing}", "|, ", "{A:imp}")),
    ("but-only-once-pp", True, ("{B:imp}", "|, ", "but only once you have ", "{A:pp}")),
)
#: Reversed order over two sentences: "Install a screw. Before that, drill a hole."
BEFORE_THAT_WORDS: Final = ("Before that, ", "But first, ", "Before doing so, ", "Before that ", "But before that, ")

# --- framing: openings, politeness, closings ------------------------------------------------------

GREETINGS: Final = ("Hi robot.", "Hello robot.", "Hello!", "Hi there.", "Good morning robot.", "Hello.", "Hi!",
                    "Hey robot.", "Greetings, robot.")
#: Openings that share the first sentence with the first step ("Here are the steps: drill ...").
LEAD_INS: Final = ("Here are the steps: ", "Instructions: ", "Steps: ", "Here is what you need to do: ",
                   "Please follow these steps: ", "Do the following: ", "My instructions: ", "Robot, ",
                   "Dear robot, ")
PLEASE_PREFIX: Final = ("please ", "Please ", "kindly ", "Could you please ", "Can you ", "Could you ")
PLEASE_SUFFIX: Final = (", please", " please", " for me")
CLOSINGS: Final = ("Thank you.", "Thanks!", "Thanks.", "Thank you very much.", "That's all.", "That is it.",
                   "Done.", "Good job!", "Thanks in advance.", "Have a nice day!", "Thank you!", "That's it!",
                   "Many thanks.", "Cheers.")

# --- keywords in other roles (the paper's "NOT sub-goals" of Table 4) and negations ----------------

DISTRACTOR_TEMPLATES: Final = (
    "{Eh|Hmm|Oh|Wait}, the {drill|screwdriver|brush|driller|broom|drill bit} is missing.",
    "Wait, I need to remove the {tools|cups|papers|boxes|cables} on the surface.",
    "First I will install a {drill|drill bit|new gripper|camera} on your arm.",
    "Make sure the {screwdriver|drill|driller|air hose|drilling machine} is {charged|plugged in|working|ready}.",
    "The {screws|brushes|drill bits|spare screws} are in the {box|drawer|bin|tray} on the left.",
    "I hope the drill bit is {sharp|new|sharp enough}.",
    "My old drill was much {louder|slower|heavier}.",
    "Nobody likes a dirty {workbench|table|workshop}.",
    "I cleaned the {table|floor|rack} yesterday.",
    "We already drilled the other {spots|holes|boards} last week.",
    "Last time you installed the screw {crooked|too loose|upside down}.",
    "Do you have a {screwdriver|drill|brush|spare screw}?",
    "{Eh|Hmm|Oh}, where did I put the {screwdriver|brush|drill|screws}?",
    "The dust on the floor is not your job.",
    "The {screwdriver|drill|brush} is {on the rack|next to you|on the left side|in the toolbox}.",
    "I will install new software on you {later|tomorrow|after lunch}.",
)
#: Negated mentions of a sub-goal the plan does not have ("{v}" base form, "{o}" object).
NEGATIONS_ABSENT: Final = ("do not {v} {o}", "don't {v} {o}", "there is no need to {v} {o}",
                           "you don't have to {v} {o}", "no need to {v} {o} afterwards",
                           "do not {v} {o} afterwards", "please don't {v} {o}", "you do not need to {v} {o}",
                           "there's no reason to {v} {o}", "it is unnecessary to {v} {o}", "you need not {v} {o}",
                           "it's not necessary to {v} {o} this time", "never {v} {o} here")
#: How a negation joins the step sentence before it ("..., but do not clean afterwards").
NEGATION_CONNECTIVES: Final = (", but ", " but ", ", and ", "; ")
#: Verbs that read well without an object in "don't drill twice".
INTRANSITIVE_OK: Final = frozenset({"drill", "clean", "sweep", "wipe", "install", "scrub", "clean up"})
#: Negated mentions of a sub-goal the plan has once ("don't drill twice").
NEGATIONS_PRESENT: Final = ("don't {v} twice", "do not {v} more than once", "don't {v} {o} again",
                            "do not {v} {o} twice")

# --- spammers ---------------------------------------------------------------------------------------

PROMPT: Final = ("For instructing a robot to perform the task '{task_phrase} at the {spot} spot', please give "
                 "your step-by-step instructions")
GIBBERISH_WORDS: Final = ("asdf", "qwer", "jkl", "zxcv", "hjkl", "sdfg", "lorem", "ipsum", "dolor", "aaa", "bbb",
                          "xyz", "ok", "good", "nice", "yes", "fine", "test", "hello", "abc", "hmm", "lol")
LAZY_ANSWERS: Final = ("do it", "do the task", "just do it", "robot do task", "ok", "good", "nice", "yes",
                       "I dont know", "idk", "no idea", "do the job", "work", "task", "go", "done", "N/A",
                       "nothing", "very good task", "great hit")

#: A "generic" spammer pastes one plausible but empty instruction into every HIT, whatever the task.
GENERIC_ANSWERS: Final = ("Please do the task carefully.", "Do the job at the spot.",
                          "Use the tool and finish the task.", "Move the arm and do the work.",
                          "Go to the spot and do it. Then stop.", "Pick up the tool, do the task, put it back.",
                          "Follow the instructions and complete the task.")

TASK_PHRASES: Final[dict[str, str]] = {"drill": "drill a hole", "clean": "clean the spot",
                                       "install": "install a screw"}
