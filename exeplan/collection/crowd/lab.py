"""The lab evaluation set: 20 volunteers instruct the robot aloud, three tasks each (the paper, 4.2).

The lab set is generated from phrase banks and sentence templates that the training crowd never
uses: spoken openings ("okay robot, ..."), other order words ("once you're done with that, ..."),
other cue templates (including a forward "make sure you clean the spot before you drill", which the
crowd never writes), other location, tool and requirement phrasings ("over at the top right one",
"grab the cordless drill and ...", "nice and slow"). The canonical meaning is the same, and every
location, tool and requirement expression is one that :data:`exeplan.vocabulary.LEXICON` knows. So
accuracy measured on the lab set is generalisation, not recall of the generator; a test checks that
lab and training share no template id, no normalised template and no sentence. One volunteer in
twenty is thorough and describes every step action by action, with its spot and tool
(:data:`THOROUGH_SHARE`): the only instructions the literal baseline can execute, as a few of the
paper's volunteers' were (3%).

Each line is an input of ``exeplan plan`` plus gold: ``{"id", "text", "world", "volunteer", "gold":
{"task", "subgoals", "mes", "goal", "templates"}}``.

Examples
--------
>>> import numpy as np
>>> lab = generate_lab(np.random.default_rng(0), volunteers=2)
>>> len(lab), lab[0]["gold"]["task"] in ("drill", "clean", "install")
(6, True)
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, Final

import numpy as np

from exeplan.collection.crowd.compose import Banks, Composer, _Step, plan_steps
from exeplan.collection.crowd.phrasing import Verb
from exeplan.collection.crowd.scenarios import goal_of, sample_plan, sample_world
from exeplan.collection.crowd.streams import STREAM_LAB, stream_rng
from exeplan.collection.crowd.text import Sentence, SentenceBuilder, chance, pick
from exeplan.collection.crowd.workers import Habits, honest_habits
from exeplan.collection.sentences import split_sentences
from exeplan.pipeline.artifacts import Artifacts
from exeplan.vocabulary import CLEAN, DRILL, INSTALL, OTHER, TASKS
from exeplan.workspace import Workspace, atomic_write_text

# --- verbs (spoken, partly ones the crowd never uses: bore, perforate, tighten, bolt, pop) ----------

LAB_VERBS: Final[dict[str, tuple[Verb, ...]]] = {
    DRILL: (
        Verb("bore", "boring", "bored", ("a hole", "a little hole", "out a hole", "a hole right through")),
        Verb("perforate", "perforating", "perforated", ("the board", "the panel")),
        Verb("drill", "drilling", "drilled", ("a quick hole", "a little hole", "a hole all through the board",
                                              "me a hole", "a hole for me")),
        Verb("make", "making", "made", ("a little hole", "a quick hole", "me a hole")),
        Verb("punch", "punching", "punched", ("a little hole", "me a hole")),
    ),
    CLEAN: (
        Verb("wipe off", "wiping off", "wiped off", ("the dust", "the mess", "the spot"),
             ("the chips", "the leftover chips")),
        Verb("sweep up", "sweeping up", "swept up", ("the dust", "the mess", "the dirt"),
             ("the chips", "the leftover shavings")),
        Verb("clear off", "clearing off", "cleared off", ("the dust", "the spot", "the dirt"),
             ("the chips", "the leftover debris")),
        Verb("clean", "cleaning", "cleaned", ("that spot up", "the whole spot", "things up a bit"),
             ("out the hole", "up the chips", "the leftover dust")),
        Verb("dust", "dusting", "dusted", ("the spot off", "that area off")),
        Verb("scrub", "scrubbing", "scrubbed", ("that spot", "the dirt off")),
        Verb("wash", "washing", "washed", ("the spot", "the dirt off")),
    ),
    INSTALL: (
        Verb("tighten", "tightening", "tightened", ("a screw in", "a screw down"),
             ("a screw into that hole", "a screw into the fresh hole")),
        Verb("bolt", "bolting", "bolted", ("a screw in", "in a screw"), ("a screw into that hole",)),
        Verb("pop", "popping", "popped", ("a screw in", "in a screw"), ("a screw into that hole",)),
        Verb("screw", "screwing", "screwed", ("a screw in", "in a screw", "a screw down"),
             ("a screw into that hole", "a screw into the fresh hole")),
        Verb("install", "installing", "installed", ("a screw for me", "a screw real quick"),
             ("a screw into that hole",)),
    ),
}

# --- locations, tools, requirements ------------------------------------------------------------------

_LAB_SPOT_WORDS: Final[dict[str, tuple[str, ...]]] = {
    "center": ("middle", "center", "centre", "dead center", "very middle"),
    "upper-right": ("top right", "upper right", "top-right", "top right corner", "upper right corner"),
    "bottom-right": ("bottom right", "lower right", "bottom-right", "lower right corner", "bottom right corner"),
}
_LAB_PREPS: Final[dict[str, tuple[str, ...]]] = {
    "center": ("over at the", "smack in the", "over in the", "somewhere around the"),
    "upper-right": ("over at the", "up at the", "up in the", "over in the"),
    "bottom-right": ("over at the", "down at the", "down in the", "over in the"),
}
_LAB_SUFFIXES: Final = ("", " one", " bit", " there", " section", " of the table board")


def lab_spot_phrases(spot: str) -> tuple[str, ...]:
    """The lab's location phrases of ``spot`` ("over at the top right one", ...).

    >>> "smack in the middle" in lab_spot_phrases("center")
    True
    """
    return tuple(f"{p} {w}{s}" for p in _LAB_PREPS[spot] for w in _LAB_SPOT_WORDS[spot] for s in _LAB_SUFFIXES)


LAB_BANKS: Final = Banks(
    name="lab",
    verbs=LAB_VERBS,
    spot_phrases={s: lab_spot_phrases(s) for s in _LAB_SPOT_WORDS},
    # No "right there": after "that spot up" or "a screw down" it would read as "up right" / "down right".
    coref_locations=(" in that same spot", " there too", " over there again"),
    tool_words={
        "brush": (("wire brush", True), ("scrubbing brush", True), ("brush", True)),
        "air hose": (("air hose", True), ("air gun", True), ("blower", True)),
        "cloth": (("microfiber", True), ("cloth", True)),
        "rag": (("rag", True),),
        "broom": (("little broom", True), ("hand broom", True)),
        "sweeper": (("vacuum cleaner", True), ("sweeper", True)),
        "driller": (("cordless drill", True), ("power drill", True), ("drill gun", True), ("drill", True)),
        "screwdriver": (("cordless screwdriver", True), ("screw gun", True), ("electric screwdriver", True)),
    },
    tool_after=(", use {t} for it", " with {t} this time", " with {t} if you can", ", and use {t}"),
    tool_before=("grab {t} and ", "pick up {t} and ", "get {t} and ", "go get {t} and "),
    req_words={
        "slowly": ("nice and slow", "really gently", "super slowly", "take your time", "at a low speed"),
        "precisely": ("really precisely", "as exact as you can", "nice and straight", "super accurately"),
        "firmly": ("nice and tight", "really firmly", "good and tight"),
    },
    req_after=(" {r} for me", ", {r} okay", " {r} if you can"),
    keep_tools_away=("and move the other tools out of the way", "and get the other tools out of the way"),
)

# --- framing -----------------------------------------------------------------------------------------

OPENINGS: Final = ("Okay robot, ", "Alright robot, ", "Hey Baxter, ", "So robot, ", "Right, robot, ", "Um, okay, ",
                   "Okay so, ", "Baxter, ", "Alright Baxter, ", "Hey there robot, ", "Okay Baxter, ")
FIRST_ORDER: Final = ("to start off, ", "to begin, ", "first thing, ", "the first thing is to ",
                      "first up, ", "before anything else, ")
THEN_ORDER: Final = ("Once you're done with that, ", "When that's finished, ", "Right after that, ",
                     "And when you're done, ", "Following that, ", "Then go ahead and ", "Now go ahead and ",
                     "Okay, now ", "After you've done that, ", "Okay, next up, ")
LAST_ORDER: Final = ("And to wrap up, ", "As a last step, ", "And to finish off, ", "Last thing, ",
                     "And at the very end, ")
LAB_CONNECTIVES: Final = (" and then go ahead and ", ", and once that's done, ", ", then right after ",
                          " and after that's done ", ", and next ")
#: (id, reversed, pieces): as in ``phrasing.PAIR_TEMPLATES``, but none of them is the crowd's.
LAB_PAIR_TEMPLATES: Final[tuple[tuple[str, bool, tuple[str, ...]], ...]] = (
    ("make-sure-before", False, ("make sure you ", "{A:imp}", "| ", "before you start ", "{B:ing}")),
    ("once-thats-done", False, ("{A:imp}", "| ", "and once that's done ", "{B:imp}")),
    ("after-youve", False, ("after you've ", "{A:pp}", "|, ", "go ahead and ", "{B:imp}")),
    ("rev-first-of-all", True, ("{B:imp}", "|, ", "but first of all ", "{A:imp}")),
    ("rev-before-go", True, ("before you go and ", "{B:base}", "|, ", "I need you to ", "{A:imp}")),
    ("rev-ahead-of", True, ("ahead of ", "{B:ing}", "|, ", "go ahead and ", "{A:imp}")),
    ("rev-only-after", True, ("{B:imp}", "|, ", "but only after you've ", "{A:pp}")),
)
LAB_CLOSINGS: Final = ("That's all for now.", "Okay, go ahead.", "That should do it.", "Cheers robot.",
                       "Alright, that's it.", "You can start now.", "Okay, thanks a bunch.")
LAB_DISTRACTORS: Final = ("Hmm, I can't see the drill anywhere.", "Oh, by the way, the screwdriver battery is low.",
                          "Wait, let me move the toolbox off the table first.",
                          "Sorry, I will mount a new drill head on your arm later.", "Uh, is the brush still wet?",
                          "Um, where did all the screws go?")
LAB_NEGATIONS: Final = {CLEAN: ("you can skip the cleaning this time.", "no cleaning needed afterwards."),
                        DRILL: ("no drilling needed this time.", "you can skip the drilling."),
                        INSTALL: ("no screw needed this time.", "you can skip the screwing part.")}


def _volunteer_habits(rng: np.random.Generator) -> Habits:
    """A volunteer speaks: no typos, no list markers, punctuation from the transcriber."""
    h = honest_habits(rng)
    return replace(h, newline=False, marker=None, typo=0.0, lowercase=False, no_end_punct=False,
                   distract=h.distract * 0.5, p_loc=max(h.p_loc, 0.5))


class LabRenderer(Composer):
    """Renders a volunteer's plan with the lab's banks and framing."""

    def _sentence(self, steps: Sequence[_Step], position: str, opening: str | None) -> Sentence:
        rng = self.rng
        b = SentenceBuilder(f"lab/{position}/{len(steps)}")
        for j, st in enumerate(steps):
            b.unit(st.subgoal, st.index)
            if j == 0:
                if opening:
                    b.lit(opening)
                    if position == "first" and chance(rng, 0.5):
                        b.lit(pick(rng, FIRST_ORDER))
                elif position == "last":
                    b.lit(pick(rng, LAST_ORDER))
                else:
                    b.lit(pick(rng, THEN_ORDER))
            else:
                b.lit(pick(rng, LAB_CONNECTIVES))
            self.render_step(b, st, "imp", allow_front=j == 0 and not opening)
        b.sep(pick(rng, (".", ".", "!")))
        return b.build()

    def _pair(self, a: _Step, bb: _Step, opening: str | None) -> Sentence:
        rng = self.rng
        tid, _, pieces = pick(rng, LAB_PAIR_TEMPLATES)
        b = self.render_pair(f"lab/pair/{tid}", pieces, a, bb, opening)
        b.sep(".")
        return b.build()


    def thorough(self, step: _Step, opening: str | None) -> Sentence:
        """One step described action by action, with its spot and tool: "Put the power drill over at
        the top right one, drill a hole, and then retract it." (what a thorough volunteer says)."""
        rng, sg = self.rng, step.subgoal
        tool = self._tool_choice(sg)
        b = SentenceBuilder(f"lab/thorough/{sg}")
        b.unit(sg, step.index)
        if opening:
            b.lit(opening)
        place = pick(rng, ("place ", "put ", "position "))
        if sg == INSTALL:  # take a screw, place it, install it with the tool, leave
            b.lit("take a screw, " + place + "it ")
            b.slot("LOC", self._loc_phrase(step.spot))
            b.lit(", install it with ")
            b.slot("TOOL", self._tool_phrase(tool))
        else:  # place the tool, drill / sweep, leave
            b.lit(place)
            b.slot("TOOL", self._tool_phrase(tool))
            b.lit(" ")
            b.slot("LOC", self._loc_phrase(step.spot))
            b.lit(", " + ("drill a hole" if sg == DRILL else pick(rng, ("sweep the dust off", "sweep it clean"))))
        b.lit(", and then retract it")
        b.sep(".")
        step.tool = tool
        step.mes.extend([(sg, "loc", step.spot), (sg, "tool", tool)])
        return b.build()


def _lab_other(text: str, template: str) -> Sentence:
    b = SentenceBuilder(template)
    b.unit(OTHER)
    b.lit(text[:-1])
    b.sep(text[-1])
    return b.build()


def lab_instruction(rng: np.random.Generator, habits: Habits, opening: str, plan: Sequence[str],
                    spot: str, thorough: bool = False,
                    ) -> tuple[str, tuple[Sentence, ...], tuple[tuple[str, str, str], ...], dict[int, str]]:
    """One volunteer's spoken instruction: text, sentences, stated MES triples, stated tools per step.

    A ``thorough`` volunteer describes every step action by action, in a sentence of its own, with its
    spot and tool (:meth:`LabRenderer.thorough`).
    """
    r = LabRenderer(rng, habits, LAB_BANKS)
    steps = plan_steps(plan, spot)
    sentences: list[Sentence] = []
    i = 0
    n = len(steps)
    while thorough and i < n:
        sentences.append(r.thorough(steps[i], opening if i == 0 else None))
        i += 1
    while i < n:
        opening = opening if i == 0 else None
        if i + 1 < n and chance(rng, 0.35):
            sentences.append(r._pair(steps[i], steps[i + 1], opening))
            i += 2
            continue
        group = [steps[i]]
        i += 1
        while i < n and chance(rng, 0.3):
            group.append(steps[i])
            i += 1
        position = "first" if group[0].index == 0 else ("last" if i == n else "middle")
        sentences.append(r._sentence(group, position, opening))
    if chance(rng, habits.distract):
        sentences.insert(int(rng.integers(1, len(sentences) + 1)), _lab_other(pick(rng, LAB_DISTRACTORS),
                                                                               "lab/distractor"))
    absent = [s for s in (CLEAN, DRILL, INSTALL) if s not in plan]
    if absent and chance(rng, 0.12):
        neg = pick(rng, LAB_NEGATIONS[pick(rng, absent)])
        sentences.append(_lab_other("Oh and " + neg, "lab/negation"))
    if chance(rng, 0.4):
        sentences.append(_lab_other(pick(rng, LAB_CLOSINGS), "lab/closing"))
    text = " ".join(s.text for s in sentences)
    assert split_sentences(text) == [s.text for s in sentences], text
    mes = tuple(t for st in steps for t in st.mes)
    return text, tuple(sentences), mes, {st.index: st.tool for st in steps if st.tool}


#: The share of volunteers who describe every step action by action, with its spot and tool (one of
#: the twenty). The paper found 3% of literal plans executable: so a few of its volunteers stated a
#: complete MES for every step, which only such a description does.
THOROUGH_SHARE: Final = 0.05


def generate_lab(rng: np.random.Generator, volunteers: int = 20) -> list[dict[str, Any]]:
    """The lab set: ``volunteers`` x 3 tasks, as ``exeplan plan`` input lines with gold; the thorough
    volunteers (:data:`THOROUGH_SHARE`) describe each step action by action."""
    lines: list[dict[str, Any]] = []
    thorough = set(rng.permutation(volunteers)[: round(volunteers * THOROUGH_SHARE)].tolist())
    for v in range(volunteers):
        habits = _volunteer_habits(rng)
        opening = pick(rng, OPENINGS)
        for task in TASKS:
            spot = pick(rng, ("center", "upper-right", "bottom-right"))
            plan = sample_plan(rng, task)
            text, sentences, mes, tools = lab_instruction(rng, habits, opening, plan, spot, v in thorough)
            names_spot = any(t[1] == "loc" for t in mes)
            world = sample_world(rng, plan, spot, tools, sensor_singles_out=not names_spot)
            lines.append({
                "id": f"lab-v{v + 1:02d}-{task}",
                "text": text,
                "world": world.to_json(),
                "volunteer": f"V{v + 1:02d}",
                "gold": {"task": task, "subgoals": list(plan), "mes": [list(t) for t in mes],
                         "goal": goal_of(plan, spot), "spot": spot,
                         "units": [{"sentence_index": si, "text": u.text, "label": u.label, "step": u.step}
                                   for si, s in enumerate(sentences) for u in s.units],
                         "templates": [s.template for s in sentences],
                         "patterns": [s.pattern for s in sentences]},
            })
    return lines


def write_lab(lines: Sequence[dict[str, Any]], path: Path) -> Path:
    """Write the lab set as JSON lines (atomically)."""
    return atomic_write_text(path, "".join(json.dumps(line, ensure_ascii=False) + "\n" for line in lines))


def simulate_lab(workspace: Any = None, volunteers: int = 20, seed: int = 7,
                 rng: np.random.Generator | None = None) -> Path:
    """Write ``WORKSPACE/crowd/lab.jsonl``; the same seed gives the lab set :func:`simulate_crowd` writes.

    >>> import tempfile, json
    >>> p = simulate_lab(tempfile.mkdtemp(), volunteers=1, seed=3)
    >>> len(p.read_text().splitlines())
    3
    """
    ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
    gen = rng if rng is not None else stream_rng(seed, STREAM_LAB)
    return write_lab(generate_lab(gen, volunteers), Artifacts(ws).generated_lab())
