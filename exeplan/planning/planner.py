"""The exePlan planner: text (+ world) -> :class:`exeplan.plans.Plan` (DESIGN 4, 5.1).

The language path, in the order data flows (each component in its own module, its rules as data in
``planning/patterns/``; :meth:`Planner.plan_many` runs them)::

    normaliser       normaliser.py, spelling.py       shorthand, arrows, fillers, homophones, misspellings
    parser           annotation/parsing.py             one spaCy parse, cut into clause units
    sub-goal detector annotation/detector.py           the paper's SVM over the TC features (a label per unit)
    checks           this module                       the detector sees words, not speech acts: questions,
                                                       chit-chat, statements of state, tools moved, things
                                                       outside the workcell (distractor_reason); step shapes
                                                       it never saw (step_patterns.py, patterns/steps.json)
    goals            goals.py                          wishes, hopes and obligations over a state of the
                                                       board ask for its step (patterns/goals.json)
    orderer          disambiguation.py                 temporal cues, negations and waivers -> the skeleton
    step resolver    resolver.py, conditions.py        one step per intended action: tool notes merged
                                                       (patterns/instruments.json), repeats merged, what the
                                                       board already is or a condition it decides
                                                       (patterns/conditions.json), drills before installs
    spot scope       spot_scope.py                     where the text states each step's spot: headings,
                                                       descriptions (patterns/states.json), passive subjects
    MES extractor    interpretation.py                 spot, tool and requirement per step
    MLN              mln.py                            the task: argmax_y W_y . phi(x) (eq. 7)
    executability    executability.py                  hard constraints and the score; when the literal plan
                                                       is not executable, interpretation fills the MES and
                                                       infers steps, and the notice says why if it still fails

:func:`disambiguate` runs the checks, the orderer and (given worlds) the resolver over any detector's labels
(Table 3). A plan whose every step the board already meets is executable with nothing to do.

The learned state is read from the workspace (DESIGN 9: planning never imports training)::

    models/detector.json      the sub-goal detector (exeplan.annotation.detector format)
    models/mln_weights.json   the MLN weight table W (FormulaWeights.to_json)
    models/knowledge.json     the knowledge base (KnowledgeBase.to_json)
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache
from itertools import islice, pairwise
from pathlib import Path
from typing import TYPE_CHECKING, Any

from exeplan.annotation.parsing import ParsedInstruction, Parser, Unit, base_keyword, sub_unit, subtree_of
from exeplan.collection.sentences import split_sentences
from exeplan.pipeline.artifacts import Artifacts
from exeplan.planning.conditions import CONDITIONS, concedes, conditional, deciding_board
from exeplan.planning.disambiguation import (
    CONSEQUENCE_WORDS,
    LEAD_HEAD,
    REPAIR_WORDS,
    SEQUENCE_WORDS,
    STEP_VERBS,
    Event,
    Skeleton,
    cue_of,
    is_negated,
    missing_so_far,
    negated_by_parse,
    only_an_anchor,
    order_cues,
    own_keywords,
    rank_of,
    skeleton_from_labels,
    split_clause,
    states_mes,
    states_the_board,
    step_after_an_anchor,
)
from exeplan.planning.executability import assess
from exeplan.planning.goals import sums_up_the_goal, wished_step
from exeplan.planning.interpretation import Interpreter, Stated
from exeplan.planning.knowledge import KnowledgeBase
from exeplan.planning.memo import memoised
from exeplan.planning.mln import FormulaWeights, load_weights, phi
from exeplan.planning.normaliser import BREAK_MODES, Normaliser, planner_normaliser
from exeplan.planning.repeats import asks_to_repeat, with_repeats
from exeplan.planning.requirements import requirement_mentions
from exeplan.planning.resolver import (
    AGAIN_WORDS,
    INSTRUMENTS,
    drill_before_install,
    instrumental,
    keep,
    mention_spots,
    merge_instrumental,
)
from exeplan.planning.retractions import repairs_a_tool, taken_back
from exeplan.planning.spot_scope import STATES, ScopedStep, described_steps, scoped_spots
from exeplan.planning.step_patterns import (
    LEAD_WORDS,
    TOOL_VERB_SUBGOAL,
    matched_steps,
    pattern_step,
    step_keywords,
)
from exeplan.planning.word_patterns import WordPatterns
from exeplan.plans import Plan
from exeplan.vocabulary import (
    CLEAN,
    DEBRIS_NOUNS,
    DRILL,
    INSTALL,
    LEXICON,
    ORDER_WORDS,
    OTHER,
    SUBGOALS,
    TOOLS_FOR,
    WORKCELL_NOUNS,
    words,
)
from exeplan.workspace import Workspace
from exeplan.world import World

if TYPE_CHECKING:  # the detector's module imports scikit-learn: loaded by from_files, not by this import
    from exeplan.annotation.detector import SubgoalDetector

WorldLike = World | Mapping[str, Any] | None


class ModelsMissing(FileNotFoundError):
    """The workspace has no trained model (run ``exeplan train``)."""


def detector_path(workspace: Workspace) -> Path:
    """The planner's sub-goal detector (:meth:`Artifacts.planner_detector`)."""
    return Artifacts(workspace).planner_detector()


def weights_path(workspace: Workspace) -> Path:
    """The MLN weights (:meth:`Artifacts.mln_weights`)."""
    return Artifacts(workspace).mln_weights()


def models_present(workspace: Workspace) -> bool:
    """Whether the three model files the planner needs exist."""
    return all(p.exists() for p in Artifacts(workspace).planner_models())


def _glue(parts: list[tuple[str, str]], units: list[list[Any]] | None = None
          ) -> list[tuple[str, str]] | tuple[list[tuple[str, str]], list[list[Any]]]:
    """Glue the parts of one cut unit that carry no sub-goal onto the part before them (after them
    when first): "..., and do it slowly" only adds MES. With ``units`` (each part's parsed units), the
    glued pieces' units are returned too."""
    out: list[tuple[str, str]] = []
    out_units: list[list[Any]] = []
    carry = ""
    carry_units: list[Any] = []
    us = units if units is not None else [[] for _ in parts]
    for idx, ((text, label), pu) in enumerate(zip(parts, us, strict=True)):
        if label not in SUBGOALS and out and asks_to_repeat(text):
            # "sweep the upper right, then do the same on the bottom right one": a repeat stands for the steps
            # before it (planning.repeats), so it stays a piece of its own
            out.append((text, OTHER))
            out_units.append(list(pu))
        elif label not in SUBGOALS:
            # A bare cue ("ahead of that", "to wrap up") opens the step after it: glue it forward, or the
            # cue would order the step before it.
            step_follows = any(lab in SUBGOALS for _, lab in parts[idx + 1:])
            if not out and step_follows and states_mes(text):
                # "use your sweeper for it, but only after you've installed a screw": the tool clause is
                # its own piece (attached to the step it serves), so that the cue opens the step after it.
                out.append((text, OTHER))
                out_units.append(list(pu))
            elif out and not (step_follows and _bare_cue(text)):
                out[-1] = (f"{out[-1][0]}, {text}", out[-1][1])
                out_units[-1] = [*out_units[-1], *pu]
            else:
                carry = f"{carry}{text}, "
                carry_units = [*carry_units, *pu]
        else:
            out.append((carry + text, label))
            out_units.append([*carry_units, *pu])
            carry = ""
            carry_units = []
    if carry and out:
        out[-1] = (out[-1][0] + ", " + carry.rstrip(", "), out[-1][1])
        out_units[-1] = [*out_units[-1], *carry_units]
    if not out:
        out = [(", ".join(t for t, _ in parts), OTHER)]
        out_units = [[u for pu in us for u in pu]]
    return out if units is None else (out, out_units)


def _bare_cue(text: str) -> bool:
    """Whether a piece is only a temporal cue ("but before that", "to wrap up", "last thing")."""
    ws = re.findall(r"[a-z']+", text.lower())
    return 0 < len(ws) <= 5 and (cue_of(text) is not None or rank_of(text) != 1) and not LEXICON.find("subgoal", ws)


# --- consistency checks: units whose sub-goal label is implausible (DESIGN 4.1) -------------------------

_FILLERS = frozenset({"um", "uh", "hmm", "hm", "oh", "eh", "er", "erm", "so", "and", "but", "well", "ok",
                      "okay", "ah", "wait", "also", "now", "by", "the", "way", "anyway", "hey", "oops"})
_WH = frozenset({"where", "what", "why", "how", "who", "which", "whose", "whom", "is", "are", "was", "were",
                 "do", "does", "did", "have", "has", "had", "isn't", "aren't", "didn't", "doesn't"})
#: "Can you ...?" is a polite request, a step; "where did the screws go?" is not.
_REQUEST = re.compile(r"^(?:can|could|would|will|won't|are|were)\s+you\b|^(?:would|do)\s+you\s+mind\b"
                      r"|^(?:please|kindly)\b|^(?:why|how) (?:don't|not) you\b|^is it possible\b"
                      r"|^(?:how|what) about\b|^is there any chance\b|^do you think you\b")
#: Words that place a first-person plural plan at another time ("we will mount a new bit next week"); a
#: bare "we will drill a hole" is the instructor's inclusive "we", a step.
_OTHER_TIME = frozenset({"later", "tomorrow", "tonight", "someday", "sometime", "next", "soon", "afterwards",
                         "eventually", "lunch", "week", "month", "year", "monday", "friday"})
_FUTURE = frozenset({"will", "'ll", "shall", "gonna"})
#: Names of the robot addressed: "Hey robot, bore a hole" parses the vocative "robot" as the subject.
_ADDRESSEE = frozenset({"robot", "baxter"})


def _addressed(x: Any, toks: Sequence[Any]) -> bool:
    """Whether a subject token is the robot addressed: "you", or a bare name before a comma ("Hey robot,
    bore ..."; not "the old robot drilled too deep")."""
    if x.text.lower() == "you":
        return True
    if x.text.lower() not in _ADDRESSEE or any(c.head == x.i and c.dep in ("det", "amod", "poss") for c in toks):
        return False
    return x.i + 1 < len(toks) and toks[x.i + 1].text == ","


#: Plurals that are debris although their singular is a part of a tool ("sweep away the bits", not "the drill bit").
_DEBRIS_PLURALS = frozenset({"bits"})
#: What the steps act on: a subject of a step's participle that is one of these is its patient, not its agent
#: ("the chips cleared", "everything cleaned up after drilling": the board's things taken together).
_PATIENTS = DEBRIS_NOUNS | {"hole", "screw", "spot", "surface", "area", "board", "center", "centre", "middle",
                            "everything", "all"}
#: What a step verb may take as its object besides the workcell's things ("wipe the chips", "do the rest").
_STEP_OBJECTS = WORKCELL_NOUNS | _PATIENTS | {"one", "thing", "bit", "bits", "job", "step", "task", "work",
                                              "everything", "rest"}
#: Verbs that take a tool to do a step with it ("use the brush on the center").
_TOOL_USE = frozenset({"use", "take", "grab", "get", "apply", "run", "pick", "employ"})
#: Verbs that link a subject to its state ("the hole is clean", "it looks clean", "the spot seems dusty"), and
#: "have" beside them ("it looks clean but has no hole"): a clause of these alone describes the board.
_LINKING = frozenset({"be", "look", "seem", "appear"})
_STATE_VERBS = _LINKING | {"have"}
#: Objects an install verb takes that are robot or tool parts, not screws ("mount a drill head").
_PARTS = frozenset({"head", "bit", "arm", "gripper", "attachment", "tool", "tools", "drill", "driller",
                    "brush", "nozzle", "hose", "cloth", "rag", "broom", "sweeper", "camera", "sensor",
                    "battery", "hand", "end", "effector", "screwdriver", "vacuum", "cable"})


#: Verbs of remembering: what follows them is earlier work, not a step ("remember the hole you drilled?").
_RECALL = frozenset({"remember", "recall"})


@memoised
def distractor_reason(text: str, label: str, units: Sequence[Any]) -> str | None:
    """Why a unit the detector labelled ``label`` is no step, or None when it may be one.

    General consistency rules over the parse (the detector sees words, not speech acts):

    - a question that is not a polite request ("Is the brush still wet?", "Where did the screws go?";
      but "Could you drill a hole?" stays);
    - chit-chat about another time: "I" with a future auxiliary ("I will mount a drill head later"),
      or "we" with one and a word of another time ("we'll mount a new bit next week"), or any
      non-"you" subject of a past-tense main verb ("The last robot drilled too deep"), outside
      temporal subordinate clauses ("After the hole was drilled, ...");
    - a statement of state: a finite linking verb ("be", "look", "seem") as the only verb, with a subject ("The
      hole is already there", "the drill is missing", "it looks clean but has no hole"), or a participle or
      adjective after a finite "be" with a noun subject and no modal ("the screws are gone", "the hole is
      drilled already"; not "the hole should be drilled");
    - a cleaning verb whose objects are all tools ("I need to remove the tools on the surface");
    - an install verb whose object is a tool or robot part, not a screw ("install a drill on your arm");
    - a recollection ("Remember the screw you put in on the bottom right?"; not "remember to clean it").

    The robot addressed by name ("Hey robot, bore a hole") is not a subject of chit-chat, and "bore" is
    the imperative, not the past of "bear".
    """
    if label not in SUBGOALS:
        return None
    t = " ".join(text.lower().replace("’", "'").split())
    ws = [w for w in re.findall(r"[a-z']+", t)]
    lead = list(ws)
    while lead and lead[0] in _FILLERS - {"is", "do"}:
        lead.pop(0)
    opening = " ".join(lead)
    if "?" in t and lead and lead[0] in _WH and not _REQUEST.search(opening):
        return "question"
    if _only_states_clean(text, label):
        return "a statement that the spot is clean or of the debris to come"
    if label == CLEAN and _tidy_of_the_tools(text, units):
        return "the tools' tidiness"
    if cue_of(text) is not None or _a_step_then_its_reason(text, label) or _a_condition_then_its_step(text, label):
        return None
    # "No hole there yet", "it doesn't have a hole yet": the board lacks it (the writer may leave the step to the
    # robot); not "no hole yet, so make one first", which asks with a verb of its own.
    if (missing_so_far(words(text)) and not any(x.lemma.lower() in _ASKING for u in units for x in u.tokens)
            and not _a_step_follows(units, label)):
        return "a statement of what the board lacks so far"
    for u in units:
        reason = _unit_distractor_reason(u, text, label)
        if reason is not None:
            return reason
    return None



def _a_step_follows(units: Sequence[Any], label: str) -> bool:
    """Whether what follows from the clause ("so ...") names the step by a pattern (patterns/steps.json): "no
    hole yet so the driller comes first" states the lack and asks for the drill."""
    for u in units:
        marks = [t for t in u.tokens if t.text.lower() in CONSEQUENCE_WORDS and t.i > 0]
        rest = sub_unit(u, marks[0].idx, len(u.text)) if marks else None
        if rest is not None and any(sub == label for sub, _ in matched_steps([rest])):
            return True
    return False


def _a_condition_then_its_step(text: str, label: str) -> bool:
    """Whether the clause opens with "once" or "when" and a state, then asks for the step ("once it's clean drill a
    hole in it"): the state is when the step is done, not a statement of the clause."""
    ws = words(text)
    if ws[:1] not in (["once"], ["when"]) and ws[:3] != ["as", "soon", "as"]:
        return False
    own = [m for m in LEXICON.find("subgoal", ws) if m.value == label]
    return bool(own) and not states_the_board(ws, own[-1].start)




def _steps_before_a_reason(text: str) -> set[str]:
    """The steps a clause names (by keyword or tool) with a word of order before a reason or purpose ("driller first
    since no hole there yet", "So: brush first so the surface is clear", "the cloth first so the screw seats flat")."""
    ws = words(text)
    k = next((i for i, w in enumerate(ws) if i > 0 and w in _REASON_WORDS), None)
    head = ws[:k]
    # (not "last time": earlier work, "bottom right already got its screw last time, so now do upper right")
    if k is None or not any(w in ORDER_WORDS and head[i + 1:i + 2] != ["time"] for i, w in enumerate(head)):
        return set()
    return ({m.value for m in LEXICON.find("subgoal", head)}
            | {s for m in LEXICON.find("tool", head) for s in SUBGOALS if m.value in TOOLS_FOR[s]})


def _a_step_then_its_reason(text: str, label: str) -> bool:
    """Whether the clause says the step with a word of order, then a reason or purpose (:func:`_steps_before_a_reason`):
    what the reason states about the board is no statement of the clause, which asks for the step."""
    return label in _steps_before_a_reason(text)


def _step_before_its_reason(text: str, label: str) -> str:
    """The step of a clause that names one step with a word of order before a reason or purpose naming another ("the
    cloth first so the screw seats flat": the clean; the screw is the purpose's)."""
    steps = _steps_before_a_reason(text) if label in SUBGOALS else set()
    return steps.pop() if len(steps) == 1 else label


#: The distractor reasons of a statement of the board (:func:`distractor_reason`).
_STATEMENTS = frozenset({"a statement of state", "a statement of what a spot has", "a statement of what the board "
                         "lacks so far", "a statement that the spot is clean or of the debris to come"})


def _pieces_state_the_board(parts: Sequence[tuple[str, str]], pieces: Sequence[tuple[str, Any]], label: str) -> bool:
    """Whether the pieces of a unit that name its step each state the board, and its other pieces name no step or
    tool ("There's a hole in the upper right already, | the new one belongs at the bottom right"; "The dirt on the
    upper right isn't part of this, | that can stay"): the unit states the board, though its whole parse does not
    show it."""
    named = {t for t, _ in pieces}
    # (nor asks for anything: "bottom right has dust on it, | ideally that's all gone by the end")
    return bool(pieces) and all(distractor_reason(t, label, pu) in _STATEMENTS for t, pu in pieces) and not any(
        LEXICON.find("subgoal", t) or LEXICON.find("tool", t) or _ASKING_WORDS & set(words(t))
        for t, _ in parts if t not in named)


def _unit_distractor_reason(u: Any, text: str, label: str) -> str | None:
    """Why one parsed unit of ``text`` is no step ``label`` (:func:`distractor_reason`), or None."""
    toks = list(u.tokens)
    root = next((x for x in toks if x.head == x.i), None)
    if root is None:
        return None
    kids = [x for x in toks if x.head == root.i and x.i != root.i]
    subj = [x for x in kids if x.dep in ("nsubj", "nsubjpass")]
    subj_words = {x.text.lower() for x in subj}
    aux = {x.text.lower() for x in kids if x.dep in ("aux", "auxpass")}
    # "Remember the screw you put in on the bottom right?": a recollection of earlier work names its place,
    # not a step ("remember to clean it" is a reminder: the step is the infinitive's).
    if root.lemma.lower() in _RECALL and not any(x.dep == "xcomp" and x.head == root.i for x in toks):
        return "a recollection of earlier work"
    # "I will need you to drill" asks for a step: "you" as a subject or object keeps it.
    asked = any(x.text.lower() == "you" and x.dep in ("nsubj", "dobj", "nsubjpass") for x in toks)
    if not asked and _states_what_a_spot_has(root, kids, label, toks):
        return "a statement of what a spot has"
    other_time = any(x.text.lower() in _OTHER_TIME for x in toks)
    if aux & _FUTURE and not asked and ("i" in subj_words or ("we" in subj_words and other_time)):
        return "chit-chat (first person, future)"
    # Past tense only where the form shows it ("drilled", not "put"/"cut", which are also imperatives),
    # with a subject before the verb that is not the robot addressed ("you").
    # "bore" is also the past of "bear": a step verb's base form is read as the imperative it is.
    past = (root.tag == "VBD" and root.text.lower() != root.lemma.lower()
            and root.text.lower() not in STEP_VERBS)
    # "hole drilled first", "the chips cleared away": a thing the step acts on cannot be the agent, so the
    # form is a reduced passive (a goal: "... and the chips cleared away before the screw goes in").
    # (not after an imperative of the step that the subject follows: "after that clean up the mess it made", which
    # the parser rooted at "made")
    ordered = any(_names_step(x, label) and x.tag.startswith("VB") and all(x.i < y.i for y in subj) for x in toks)
    if (past and any(x.i < root.i and x.dep == "nsubj" for x in subj) and not any(_addressed(x, toks) for x in subj)
            and not asked and not any(x.lemma.lower() in _PATIENTS for x in subj) and not ordered):
        return "chit-chat (past tense)"
    if not asked and _remarks_on_debris(root, kids, label):
        return "a remark about the debris"
    # "so a part can be fixed there later", "the dirt would get into any screw that goes in later": the board's use
    # at another time, said of something else than the robot, is no step now
    if not asked and _a_later_use(toks, label):
        return "a later use of the board"
    # "because the screw that goes in later has to line up", "so that nothing gets into the hole": a reason or a
    # purpose with a subject of its own (not "so clean it", "so it can be drilled") asks for no step.
    if not asked and _gives_a_reason(root, toks, label):
        return "a reason or a purpose"
    # "Go to the one with the hole in it", "the spot that has the screw": the step's words only describe a spot.
    named = [x for x in toks if _names_step(x, label)]
    if named and not asked and all(_describes_a_spot(x, toks) for x in named):
        return "a spot described by its hole or screw"
    # "Keep clear of the upper-right spot", "leave the driller clear of the board": "clear" of keeping away.
    if named and all(_keeps_clear(x, toks) for x in named):
        return "keeping clear of a spot"
    # "Hold this shelf while I screw it in": the speaker's own step ("I" with a finite step verb, no modal)
    # is no step for the robot.
    if not asked and any(x.text.lower() == "i" and x.dep == "nsubj" and 0 <= x.head < len(toks)
                         and toks[x.head].tag in ("VBP", "VBD", "VBZ") and _names_step(toks[x.head], label)
                         and not any(y.head == x.head and y.tag == "MD" for y in toks) for x in toks):
        return "the speaker's own step"
    return _state_reason(u, root, kids, subj, toks, asked) or _tool_reason(text, label, root, kids, toks)


def _state_reason(u: Any, root: Any, kids: Sequence[Any], subj: Sequence[Any], toks: Sequence[Any],
                  asked: bool) -> str | None:
    """A statement of state (:func:`distractor_reason`), or None."""
    # "The hole is already there", "the brush is wet", "it looks clean": a finite "be" (or "look", "seem")
    # as the main verb, with the keyword in its subject, describes a state; no step is asked for (an
    # imperative "be careful" is a VB).
    # A clause of a step's shape (patterns/steps.json) is no statement of state, though the tagger took
    # its verb for an adjective ("it's dirty so clean/JJ it"). (Matched last: the other tests are cheaper.)
    if (root.lemma.lower() in _LINKING and root.tag in ("VBZ", "VBP", "VBD")
            and any(x.dep in ("nsubj", "expl") for x in kids) and not asked and not matched_steps([u])
            and not any(x.tag.startswith(("VB", "MD")) and x.i != root.i and x.dep != "acomp"
                        and not (x.dep == "conj" and x.lemma.lower() in _STATE_VERBS) for x in toks)):
        return "a statement of state"  # ("is missing", "are gone": a participle as the complement)
    # "The drill is missing", "the screws are gone", "the hole is drilled already": a participle or
    # adjective after a finite "be", with a noun as its subject and no modal, describes a state.
    be_aux = [x for x in kids if x.dep in ("aux", "auxpass") and x.lemma.lower() == "be"
              and x.tag in ("VBZ", "VBP", "VBD")]
    if (root.tag in ("VBN", "VBG", "JJ") and be_aux and not asked
            and root.lemma.lower() not in ("need", "want", "require")  # "a hole is needed" asks for one
            and any(x.tag in ("NN", "NNS", "NNP") for x in subj)
            # "Final step is putting the screw in", "the next job is drilling it": a step, not a state.
            and not any(x.lemma.lower() in _STEP_FRAMES for x in subj)
            and not any(x.tag == "MD" for x in toks)):
        return "a statement of state"
    return None


def _tool_reason(text: str, label: str, root: Any, kids: Sequence[Any], toks: Sequence[Any]) -> str | None:
    """A cleaning or install verb whose objects are tools, or tools moved (:func:`distractor_reason`), or None."""
    # A clean whose clause names neither dirt nor a spot may be about the tools, not the spot:
    tools_only = label == CLEAN and not any(x.lemma.lower() in DEBRIS_NOUNS or x.text.lower() in _DEBRIS_PLURALS
                                            for x in toks) \
        and not LEXICON.find("spot", text)
    # "I need to remove the tools on the surface", "clean the brush": cleaning a tool is no CleanSpot
    # (but "sweep the bottom right with the brush, no, the broom" cleans the spot it names).
    if tools_only:
        verbs = [x for x in toks if (x.tag.startswith("VB") or x.dep == "ROOT")  # "clear" tagged RB
                 and LEXICON.find("subgoal", [x.text.lower()])]
        # ("sweep up with the broom, I mean the sweeper": a tool after a repair is the tool meant, no object)
        repaired = {o.i for o in toks if REPAIR_WORDS & {x.text.lower() for x in toks[max(0, o.i - 3):o.i]}}
        if verbs and all(any(o.head == v.i and o.dep == "dobj" and o.lemma.lower() in _PARTS | {"tool"}
                             and o.i not in repaired for o in toks) for v in verbs):
            return "a cleaning verb with a tool as its object"
    # "Keep the other tools clear of the spot", "put the brush back": the tools are moved, the spot not cleaned.
    # ("give it a brush" gives the brush to the spot: the step, not the tool moved.)
    to_the_spot = any(x.dep == "dative" and x.text.lower() not in ("me", "us", "him", "her") for x in kids)
    if (tools_only and not to_the_spot and root.lemma.lower() not in _TOOL_USE
            and not LEXICON.find("subgoal", [root.text.lower()])
            and any(o.dep == "dobj" and (o.lemma.lower() == "tool" or LEXICON.find("tool", [o.text.lower()]))
                    for o in kids)):
        return "the tools moved, not the spot cleaned"
    if label == INSTALL and _mounts_a_part(toks):
        return "a part mounted on the board later, no screw"
    if label == INSTALL and root.lemma.lower() in ("install", "mount", "fit", "attach", "put", "fix"):
        objs = [x for x in kids if x.dep == "dobj"]
        if objs and all(x.text.lower() in _PARTS for x in objs) and not any(
                "screw" in x.text.lower() or x.text.lower() in ("it", "one", "them", "bolt") for x in toks
                if x.dep in ("dobj", "pobj", "compound")):
            return "an install verb with a tool or part as object"
    return None


#: Install verbs that take the part fixed to the board, not the screw ("for mounting the bracket").
_MOUNT_VERBS = frozenset({"mount", "attach", "fit", "fix", "hang"})
#: What such a verb may take that is still the screw: "mount it", "fit one in", "fix the bolt".
_SCREWS = frozenset({"screw", "screws", "it", "one", "them", "bolt", "bolts", "fastener"})


def _mounts_a_part(toks: Sequence[Any]) -> bool:
    """Whether a clause's install words all mount a part on the board, not a screw: a mount verb whose object is
    another thing ("for mounting the bracket"), or a mount word that only qualifies a noun ("since it's a mounting
    point for the cover"): the board's later use."""
    named = [x for x in toks if _names_step(x, INSTALL)]
    if not named or any("screw" in x.text.lower() for x in named):
        return False

    def mounts(x: Any) -> bool:
        if x.lemma.lower() not in _MOUNT_VERBS:
            return False
        if x.dep == "amod" and x.tag == "VBG":  # "a mounting point"
            return True
        objects = [o for o in toks if o.head == x.i and o.dep == "dobj"]
        return bool(objects) and all(o.text.lower() not in _SCREWS and o.tag.startswith("NN") for o in objects)

    return all(mounts(x) for x in named)


#: Verbs that ask for a thing: "no hole yet, so make one first", "it will need one".
_ASKING = frozenset({"make", "need", "want", "require", "get", "put", "create", "give", "add"})
#: Conjunctions that open a reason: "because the screw that goes in later has to line up".
_REASON_MARKS = frozenset({"because", "since", "cause", "cuz", "coz", "otherwise"})  # (or else: a consequence)
#: Words that open a reason or a purpose after the step it is for ("driller first since no hole there yet", "brush
#: first so the surface is clear").
_REASON_WORDS = (_REASON_MARKS - {"otherwise"}) | {"as", "so"}
#: Subjects that are the robot addressed: "so you can drill it" asks for the step.
_ROBOT_SUBJECTS = frozenset({"you", "u", "ya", "we"}) | _ADDRESSEE


#: What a spot has that is a step's effect, by sub-goal ("the center's got the hole", "it has a screw").
_EFFECT_NOUNS = {DRILL: frozenset({"hole", "holes"}), INSTALL: frozenset({"screw", "screws"}),
                 CLEAN: frozenset({"dirt", "dust", "debris", "chips", "shavings", "grime", "mess", "crap", "gunk"})}


def _states_what_a_spot_has(root: Any, kids: Sequence[Any], label: str, toks: Sequence[Any]) -> bool:
    """Whether the clause says a spot has the step's effect already ("the center's got the hole", "the center has
    a hole already", "botom right have dirt on it": what the clean is for): have / got in the present or past, no
    modal ("should have a hole" is a wish), the effect (or the debris) as its object, a spot or a pronoun as its
    subject, and no verb of the step beside it ("the center has dust, wipe it")."""
    # (a spot that "gets a screw" is to get one: only "has" and "got" say it has one)
    if label not in _EFFECT_NOUNS or root.tag not in ("VBZ", "VBD", "VBN", "VBP") or not (
            root.lemma.lower() == "have" or root.text.lower() == "got"):
        return False
    if any(t.i != root.i and t.tag.startswith("VB") and _names_step(t, label) for t in toks) or any(
            x.dep in ("conj", "parataxis", "xcomp", "ccomp", "advcl") for x in kids):
        return False  # (a clause with more than the statement: "upper right has dirt, take off with brush")
    if any(x.tag == "MD" or x.dep == "neg" for x in kids):
        return False
    subject = [x for x in kids if x.dep == "nsubj"]
    # (not "it has no hole": what a spot lacks may ask for the step)
    # ("center already has its hole": no install either, the hole is what it has)
    effect = _EFFECT_NOUNS[label] | (_EFFECT_NOUNS[DRILL] if any(x.text.lower() == "already" for x in kids) else set())
    has = any(x.dep == "dobj" and x.text.lower() in effect and not any(
        c.head == x.i and c.text.lower() in ("no", "any") for c in toks) for x in kids)
    spot_before = bool(LEXICON.find("spot", [t.text.lower() for t in toks if t.i < root.i]))  # "bottom right have"
    # (or the spot's surface: "The surface has dirt on it which will throw the bit off")
    return has and bool(subject) and all(x.text.lower() in ("it", "that", "this", "one") or spot_before
                                         or x.text.lower() in WORKCELL_NOUNS for x in subject)


#: Verbs that say what state the debris is to be in ("the dust should be gone", "no chips left").
_STATE_VERBS = frozenset({"be", "need", "want", "go", "remain", "stay", "get", "leave"})
#: Auxiliaries that ask for what they say of the debris ("the dust should be gone", "the chips will be cleared").
_ASKING_AUX = frozenset({"should", "must", "need", "needs", "has", "have", "ought", "will", "'ll", "shall", "got",
                         "to"})
#: Words with which a clause asks for something ("that needs to go", "ideally that's all gone").
_ASKING_WORDS = _ASKING | _ASKING_AUX | {"ideally", "gone", "please"}


def _remarks_on_debris(root: Any, kids: Sequence[Any], label: str) -> bool:
    """Whether a clause remarks on what debris does or would do ("debris would throw the bit off", "chips left
    behind look sloppy"): debris as its subject, a verb that is no step nor asks for one; not "the dust should be
    gone" or "no chips left" (a wish)."""
    if label != CLEAN or _names_step(root, CLEAN) or root.lemma.lower() in _STATE_VERBS:
        return False
    subject = [x for x in kids if x.dep in ("nsubj", "nsubjpass") and x.lemma.lower() in DEBRIS_NOUNS]
    # ("the dirt there has to go first": an obligation, the parser's root "has")
    obliged = root.lemma.lower() in ("have", "need", "get", "got") and any(x.dep == "xcomp" for x in kids)
    return bool(subject) and not obliged and not any(x.text.lower() in _ASKING_AUX for x in kids
                                                     if x.dep in ("aux", "auxpass"))


#: What a purpose may say the board is for, besides the task's spots, holes and screws ("so the board can be
#: mounted", "so the bracket can be screwed on"): the board as a whole, or a part to come.
_LATER_PARTS = frozenset({"board", "plate", "panel", "piece", "workpiece", "part", "bracket", "cover", "lid", "layer",
                          "assembly", "frame", "unit", "shelf", "sign"})
_MODALS = frozenset({"can", "could", "will", "would", "may", "might"})


def _a_purpose_of_the_board(toks: Sequence[Any], label: str) -> bool:
    """Whether the clause is a purpose ("so ...", "so that ...") whose step verb is a modal passive of the board or a
    part to come ("so the board can be mounted"; not "so the spot can be drilled")."""
    for x in toks:
        verb = toks[x.head]
        kids = [c for c in toks if c.head == verb.i and c.i != verb.i]
        if (x.dep == "nsubjpass" and x.lemma.lower() in _LATER_PARTS and _names_step(verb, label)
                and any(c.dep == "aux" and c.text.lower() in _MODALS for c in kids)
                and any(c.text.lower() == "so" and c.i < x.i for c in [*kids, *toks[:1]])):
            return True
    return False


def _a_later_use(toks: Sequence[Any], label: str) -> bool:
    """Whether the clause says its step happens later with a subject of its own ("so a part can be fixed there
    later", "any screw that goes in later"; not the imperative "clean it later"), or is a purpose of the board
    (:func:`_a_purpose_of_the_board`)."""
    if _a_purpose_of_the_board(toks, label):
        return True
    for x in toks:
        if x.text.lower() not in ("later", "eventually") or x.dep != "advmod":
            continue
        verb = toks[x.head]
        if verb.text.lower() == "on" and verb.head != verb.i:  # "so it's ready for a screw later on"
            verb = toks[verb.head]
        subjects = [c for c in toks if c.head == verb.i and c.i != verb.i and c.dep in ("nsubj", "nsubjpass")]
        if not subjects and verb.dep == "xcomp":  # ("it's meant to be clean for the screw later": the controller's)
            subjects = [c for c in toks if c.head == verb.head and c.dep in ("nsubj", "nsubjpass")]
        # (the step's thing as the subject: "the screw goes in later"; in the way of it: "it'll get in the way of a
        # screw later")
        noun = any(t.tag.startswith("NN") and _names_step(t, label) and t.dep == "pobj" for t in toks)
        if subjects and (_names_step(verb, label) or any(_names_step(c, label) for c in subjects)
                         or (verb.dep == "relcl" and _names_step(toks[verb.head], label))
                         or (noun and not any(c.text.lower() in _ROBOT_SUBJECTS for c in subjects))):
            return True
    return False


def _gives_a_reason(root: Any, toks: Sequence[Any], label: str) -> bool:
    """Whether a clause is a reason ("because the screw that goes in later has to line up") or a purpose ("so
    that nothing gets into the hole later") that names the step only by a thing (no verb of the step), with a subject
    that is neither the robot addressed nor a tool ("so you can drill", "so the brush goes over it first" and "so
    it has to be cleaned" ask for the step). A clause the parser rooted at its conjunction ("since drilling leaves
    chips": "since" the root, "leaves" its complement) is read from its verb."""
    conjunction = set()
    if root.tag == "IN" and root.text.lower() in _REASON_MARKS:
        verb = next((x for x in toks if x.head == root.i and x.dep in ("pcomp", "pobj") and x.tag.startswith("VB")),
                    None)
        if verb is not None:
            conjunction, root = {root.text.lower()}, verb
    kids = [x for x in toks if x.head == root.i and x.i != root.i]
    marks = {x.text.lower() for x in kids if x.dep in ("mark", "advmod") and x.i < root.i} | conjunction
    # ("so" alone mostly means "therefore": "it's dirty so clean it", "so the drill has to go first"; but with a
    # plain finite verb, no modal or "have to", it says what follows: "so the bit goes into a clean surface", "so
    # no chips are left behind")
    plain = root.tag in ("VBZ", "VBP", "VBD") or (root.tag == "VBN" and any(
        x.dep == "auxpass" and x.tag in ("VBZ", "VBP", "VBD") for x in kids))
    modal = any(x.tag == "MD" or x.lemma.lower() in ("have", "need") for x in kids if x.dep in ("aux", "auxpass"))
    # ("so that comes first with the drill", "so drilling comes first": a step said as what comes, its subject
    # the step)
    # (a hole or screw too when it comes in the sequence: "so a hole comes first", not "so the hole comes out clean")
    in_sequence = root.lemma.lower() in ("come", "go") and any(
        x.dep == "advmod" and x.text.lower() in SEQUENCE_WORDS
        for x in kids)
    # (or, in the sequence, a thing its step word describes: "so a clean surface comes first")
    step_subject = any(x.dep == "nsubj" and (x.text.lower() in ("that", "this", "which") or bool(
        LEXICON.find("subgoal", [x.text.lower()])) or (in_sequence and any(
            c.head == x.i and c.dep == "amod" and LEXICON.find("subgoal", [c.text.lower()]) for c in toks))) and (
        in_sequence or x.lemma.lower() not in ("hole", "screw", "dirt")) for x in kids)
    # ("so the finished spot has a screw and no dust": "have" with an object states the end, not "so it has to be")
    has_object = root.lemma.lower() == "have" and any(x.dep == "dobj" for x in kids) and not any(
        x.dep == "xcomp" for x in kids)
    purpose = "so" in marks and (any(x.text.lower() == "that" and x.dep == "mark" for x in kids) or (
        plain and not modal and not step_subject and (root.lemma.lower() not in ("have", "need", "be") or has_object)))
    # "that way the hole comes out clean": a consequence, said like a purpose
    that_way = any(x.lemma.lower() == "way" and x.dep == "npadvmod" and any(
        c.head == x.i and c.text.lower() in ("that", "this") for c in toks) for x in kids)
    # "that order keeps the joint clean", "which keeps the spot clean": a consequence of what was said before, its
    # subject a demonstrative (or "that order", "this way")
    consequence = plain and not modal and root.tag == "VBZ" and not _names_step(root, label) and root.lemma.lower(
        ) not in ("need", "want", "require", "mean", "involve", "take", "have", "be", "come", "go", "get") and any(
        x.dep == "nsubj" and (x.text.lower() in ("that", "this", "which") or (
            x.lemma.lower() in ("order", "way", "sequence") and any(
                c.head == x.i and c.text.lower() in ("that", "this") for c in toks))) for x in kids)
    if consequence:
        return True
    if not (marks & _REASON_MARKS or purpose or (that_way and plain and not modal)):
        return False
    subject = [x for x in kids if x.dep in ("nsubj", "nsubjpass", "expl")]
    if not subject or any(x.text.lower() in _ROBOT_SUBJECTS or LEXICON.find("tool", [x.text.lower()])
                          for x in subject):
        return False
    # (a step verb of a thing that is not ours keeps no reason a step: "since that's where the next part gets mounted")
    if any(x.tag.startswith("VB") and _names_step(x, label) and not any(
            c.head == x.i and c.dep in ("nsubjpass", "dobj") and _foreign(c, toks) for c in toks) for x in toks):
        return False
    return root.lemma.lower() not in _OBLIGATION and not any(x.lemma.lower() in _OBLIGATION for x in kids)


#: Verbs that ask for what they govern: "so a hole is needed", "since a screw is wanted there".
_OBLIGATION = frozenset({"need", "want", "require"})


#: Words that may come before an imperative verb ("and then please brush ...").
_LEAD_WORDS = LEAD_WORDS

#: Tool names that are also verbs of a step ("brush the spot", "vacuum the area"), and their steps.
_TOOL_VERB_SUBGOAL = TOOL_VERB_SUBGOAL
_TOOL_VERBS = frozenset(TOOL_VERB_SUBGOAL)


def outside_the_workcell(units: Sequence[Any]) -> bool:
    """Whether a clause's step verbs all take an object that is no thing of the workcell ("wash the dishes",
    "clean the kitchen table", "mop the bathroom floor"), or take the dirt off a surface that is not ("wipe
    the crumbs off the sofa"): not a spot, tool, requirement, dirt or :data:`~exeplan.vocabulary.WORKCELL_NOUNS`
    (nor one whose compound says where it is: "the stove top"). The planner asks it of instructions that name
    no spot at all, where such a clause is about something else; dirt has too many names ("the grease", "the
    gunk") to ask it of the workcell's own instructions. The tagger's slips count: "Clean/JJ the kitchen",
    "Vacuum/NNP the bedroom" (the object then hangs as an apposition). So does a clause whose step words only
    name a thing ("put the clothes in the washing machine", "put the clean dishes away")."""
    for u in units:
        toks = list(u.tokens)
        if _names_a_thing(u):
            continue
        verbs = [x for x in toks if (x.tag.startswith("VB") or x.head == x.i)
                 and (LEXICON.find("subgoal", [x.text.lower()]) or x.text.lower() in _TOOL_VERB_SUBGOAL)]
        # (An apposition or adverbial noun is the object only under a verb the tagger took for a noun, in a clause
        # naming no thing of ours: else it is a time or a name, "drill this time", "Baxter, clear off the dirt".)
        ours = any(x.lemma.lower() in _STEP_OBJECTS for x in toks)
        objects = [o for v in verbs for o in toks if o.head == v.i and (
            o.dep == "dobj" or (o.dep in ("appos", "npadvmod") and not v.tag.startswith("VB") and not ours
                                and o.tag != "NNP"))]
        surfaces = [o for v in verbs for prep in toks if prep.head == v.i and prep.dep == "prep"
                    and prep.text.lower() in ("off", "from") for o in toks if o.head == prep.i and o.dep == "pobj"]
        if not (surfaces and any(_foreign(o, toks) for o in surfaces)) and (
                not objects or not all(_foreign(o, toks) for o in objects)):
            return False
    return bool(units)


def _names_a_thing(unit: Any) -> bool:
    """Whether the clause's step words all modify a noun that is no thing of ours ("the washing machine", "the
    clean dishes"; not "clean center", where the tagger read the imperative as an adjective of a spot)."""
    toks = list(unit.tokens)
    named = [x for x in toks if any(_names_step(x, sg) for sg in SUBGOALS)]
    return bool(named) and not matched_steps([unit]) and all(
        x.dep in ("compound", "amod", "nmod") and 0 <= x.head < len(toks) and x.head != x.i
        and x.tag in ("NN", "JJ", "VBG") and _foreign(toks[x.head], toks) for x in named)


#: Nouns that stand for a spot in a description ("the one with the hole", "the spot that has a screw").
_SPOT_NOUNS = frozenset({"one", "spot", "corner", "side", "position", "place", "location", "right", "center",
                         "centre", "middle"})


#: Prepositions of place around a thing already there: "dirty around the screw", "careful near the hole".
_AROUND = frozenset({"around", "round", "near", "beside", "by", "about", "next", "alongside"})
#: Words that mark a hole or screw as one already there: "its open hole", "the existing screw".
_THERE_ALREADY = frozenset({"open", "existing", "old", "empty", "already"})


def _describes_a_spot(token: Any, toks: Sequence[Any]) -> bool:
    """Whether a word of a step only describes a spot: the object of "with" on a noun ("the one with the hole",
    "the top right with the screw"), or of a relative clause of having ("the one that has the hole", "which
    doesn't have a hole yet"); a hole or screw the spot already has ("its screw already in place", "its open
    hole") or one the place of the step is around ("dirty around the screw"). A possessive alone does not
    describe ("awaits its screw", "then given its hole" ask for them)."""
    head = toks[token.head] if 0 <= token.head < len(toks) else token
    # "which already has a screw installed": the participle of a hole or screw that describes the spot.
    if token.tag == "VBN" and token.dep in ("acl", "amod") and head is not token and _describes_a_spot(head, toks):
        return True
    if token.lemma.lower() not in ("hole", "screw"):
        return False
    # (the tagger takes "round" for a noun or verb with the screw its object: "careful round the screw")
    if token.dep in ("pobj", "dobj") and head.text.lower() in _AROUND:
        return True
    # "keep tools away from the bottom right screw", "stay clear of the hole": a place to keep off
    if token.dep == "pobj" and head.text.lower() in ("from", "of") and head.i > 0 and toks[head.i - 1].text.lower() in (
            "away", "clear", "off"):
        return True
    if any(x.head == token.i and x.i != token.i and x.text.lower() in _THERE_ALREADY
           and x.dep in ("amod", "advmod") for x in toks):
        return True
    # "place it in the new hole": the hole just made, where a screw goes (not "make a new hole"); "place it
    # into the bottom-right hole": the hole a verb that drills nothing puts something into.
    if token.dep == "pobj" and head.text.lower() in ("in", "into") and (any(
            x.head == token.i and x.dep == "amod" and x.text.lower() in ("new", "fresh") for x in toks)
            or (token.lemma.lower() == "hole" and _into_by_a_verb_of_no_drilling(head, toks))):
        return True
    if token.dep == "pobj" and head.text.lower() == "with" and 0 <= head.head < len(toks) and head.head != head.i:
        # the spot the hole or screw is "with": "the one", "the top right", "the spot"; the word just before
        # "with" too, where the parser hung the phrase on the verb ("leave the one with the screw alone")
        nouns = [toks[head.head], *([toks[head.i - 1]] if head.i > 0 else [])]
        return any(noun.lemma.lower() in _SPOT_NOUNS or bool(LEXICON.find("spot", [noun.text.lower()]))
                   for noun in nouns)
    # "middle one has a hole already": a having that the board already shows.
    if token.dep == "dobj" and head.lemma.lower() == "have" and any(
            x.head == head.i and x.text.lower() == "already" for x in toks):
        return True
    # ("the one that needs cleaning" asks for the step: only a relative clause of having describes.)
    return (token.dep == "dobj" and head.lemma.lower() in ("have", "get") and head.dep == "relcl")


def _into_by_a_verb_of_no_drilling(prep: Any, toks: Sequence[Any]) -> bool:
    """Whether the preposition ``prep`` ("in", "into") hangs on a verb that names no drilling ("place it into
    the hole", "drive the screw into the hole"; not "drill into the hole")."""
    verb = toks[prep.head] if 0 <= prep.head < len(toks) and prep.head != prep.i else None
    return (verb is not None and verb.tag.startswith("VB")
            and not any(m.value == DRILL for m in LEXICON.find("subgoal", [verb.lemma.lower()])))


#: Subjects that frame a step as what comes: "the first step is drilling", "final thing is putting the screw in".
_STEP_FRAMES = frozenset({"step", "thing", "job", "task", "stage", "part"})


#: Verbs of keeping away before "clear": "keep clear", "stay clear of", "leave the driller clear of the board".
_KEEP = frozenset({"keep", "stay", "leave", "steer", "stand", "remain", "hold", "move"})


def _keeps_clear(token: Any, toks: Sequence[Any]) -> bool:
    """Whether "clear" says to keep away ("clear of the board", "keep clear"), not to clean; or the step's word is
    what to keep away from ("Keep tools away from the upper right screw", "clear of the hole")."""
    prep = toks[token.head] if 0 <= token.head < len(toks) else token
    if prep.text.lower() in ("from", "of") and 0 <= prep.head < len(toks) and toks[prep.head].text.lower() in (
            "away", "clear"):
        return True
    if token.text.lower() != "clear":
        return False
    after = toks[token.i + 1].text.lower() if token.i + 1 < len(toks) else ""
    head = toks[token.head] if 0 <= token.head < len(toks) else token
    return after in ("of", "from") or head.lemma.lower() in _KEEP


def _only_describes(subgoal: str, units: Sequence[Any]) -> bool:
    """Whether the clause names ``subgoal`` only by a hole or screw that describes a spot."""
    named = [(x, list(u.tokens)) for u in units for x in u.tokens if _names_step(x, subgoal)]
    return bool(named) and all(_describes_a_spot(x, toks) for x, toks in named)


def _names_step(token: Any, subgoal: str) -> bool:
    """Whether a token is a word of ``subgoal`` (a keyword of the lexicon, inflected or not, or a tool verb)."""
    return _word_names_step(token.text.lower(), subgoal)


@lru_cache(maxsize=1 << 14)  # a pure function of the word: the checks ask it of every token of a clause
def _word_names_step(word: str, subgoal: str) -> bool:
    base = base_keyword(word) or word
    return (any(m.value == subgoal for m in LEXICON.find("subgoal", [base]))
            or step_keywords().get(word) == subgoal)  # a tool verb, inflected or not ("brushed")


def _foreign(noun: Any, toks: Sequence[Any]) -> bool:
    """Whether a noun is no thing of the workcell (see :func:`outside_the_workcell`)."""
    if not noun.tag.startswith("NN") or any(LEXICON.find(c, [noun.text.lower()]) for c in ("tool", "req", "spot")):
        return False
    if noun.lemma.lower() not in _STEP_OBJECTS:
        return True
    # "the stove top", "the kitchen corner": a compound that is no thing of ours says where the spot is.
    return any(x.head == noun.i and x.dep == "compound" and x.tag.startswith("NN")
               and x.lemma.lower() not in _STEP_OBJECTS and not LEXICON.find("spot", [x.text.lower()]) for x in toks)


def consistent_label(text: str, label: str, units: Sequence[Any] = ()) -> str:
    """The detector's label, checked against the keywords (the paper: keywords trigger the analysis).

    A sub-goal label stays when the unit has a keyword of that sub-goal (outside tool names, or a
    verb that is also a tool: "brush the spot"), or no sub-goal keyword at all (the detector may know
    words the lexicon does not). When the unit's own keywords all name one *other* sub-goal, that one
    is taken ("Bore through the board" is a drill whatever the detector says); so is the sub-goal of
    the main verb when it is among the keywords ("clean the hole" is a clean, though "hole" is a drill's).
    """
    if label not in SUBGOALS:
        return label
    own = step_words(text, units)
    # A hole or screw that only describes the spot ("dirty around the screw, clean it") names no step.
    described = {sub for sub in own if _only_describes(sub, units)}
    if label in described:
        rest = own - described
        if not rest:  # no step at all: a wish or a step pattern may still find one ("... should be rendered spotless")
            return OTHER
        if len(rest) == 1:
            return rest.pop()
    root = _main_verb_subgoal(units)
    if root is not None and root != label and root in own:
        return root  # "clean the hole": the verb names the action, its object is where it is done
    if not own or label in own:
        return label
    return own.pop() if len(own) == 1 else label


def _main_verb_subgoal(units: Sequence[Any]) -> str | None:
    """The sub-goal the clause's main verb names, when it is a keyword ("clean", "bore") or a tool verb
    ("brush"), and the clause's units agree on one. A keyword-only detector weighs "clean" and "hole"
    in "clean the hole" alike; the verb says what is done."""
    found: set[str] = set()
    for u in units:
        toks = list(u.tokens)
        for t in toks:
            # The tagger's slips on an opening imperative: a noun, or an adjective with an object ("Clean/JJ
            # the hole").
            slip = _verb_tagged_as_noun(t, toks) or (t.tag == "JJ" and any(x.head == t.i and x.dep == "dobj"
                                                                             for x in toks))
            if t.head == t.i and (t.tag.startswith("VB") or slip):
                found |= _verb_subgoals(t)
    return found.pop() if len(found) == 1 else None


def _verb_subgoals(t: Any) -> set[str]:
    """The sub-goals a verb token names: as a keyword in any inflection ("drilling", "cleaned"), or as
    a tool verb ("brushing")."""
    base = base_keyword(t.text)
    subs = {m.value for m in LEXICON.find("subgoal", [base])} if base else set()
    if not subs and t.lemma.lower() in _TOOL_VERB_SUBGOAL:
        subs = {_TOOL_VERB_SUBGOAL[t.lemma.lower()]}
    return subs


def step_words(text: str, units: Sequence[Any] = ()) -> set[str]:
    """The sub-goals a clause's own words name: its keywords outside tool names, and a verb that is also
    a tool ("brush the spot", "after you vacuum the area")."""
    return (set(own_keywords(text)) | {_TOOL_VERB_SUBGOAL[t.lemma.lower()] for u in units for t in u.tokens
                                       if t.tag.startswith("VB") and t.lemma.lower() in _TOOL_VERB_SUBGOAL}
            | _particle_verb_steps(units))


def _particle_verb_steps(units: Sequence[Any]) -> set[str]:
    """The sub-goals of particle verbs said around their object ("drive it in", "blow the dust off"): the verb
    and its particle (``prt``) together are a keyword of the lexicon ("drive in", "blow off")."""
    out: set[str] = set()
    for u in units:
        toks = list(u.tokens)
        for x in toks:
            if x.dep == "prt" and 0 <= x.head < len(toks) and toks[x.head].tag.startswith("VB"):
                phrase = [toks[x.head].lemma.lower(), x.text.lower()]
                out.update(m.value for m in LEXICON.find("subgoal", phrase) if m.end - m.start == 2)
    return out


def _subordinate_step(text: str, label: str, units: Sequence[Any]) -> str:
    """A temporal subordinate clause with the keyword of one sub-goal and a verb names that step, even
    when the detector calls it Other ("After the hole has been drilled", "When the drilling is done",
    "after you brush the spot")."""
    if label != OTHER or cue_of(text) not in ("before", "after"):
        return label
    own = step_words(text, units)
    if len(own) == 1 and _has_verb(text, units):
        return own.pop()
    return label


#: An elliptical temporal clause cut off its main clause: "Before you insert", "after you've cleared".
_ELLIPTICAL = re.compile(LEAD_HEAD + r"(?:before|after|once|when|until|as soon as)\s+(?:you|we)\s+"
                         r"(?:'ve\s+|have\s+)?([a-z]+)\W*$")


def _elliptical_verb(text: str) -> str | None:
    """The verb of an elliptical temporal clause: after "before you" comes the verb, although the
    tagger, seeing no object, often calls it an adjective ("Before you insert, drill a hole": insert/JJ).

    >>> _elliptical_verb("Before you insert"), _elliptical_verb("Before you insert the screw")
    ('insert', None)
    """
    m = _ELLIPTICAL.search(text.lower())
    return m.group(1) if m else None


def _has_verb(text: str, units: Sequence[Any]) -> bool:
    """Whether a clause has a verb: one the tagger found, or an elliptical clause's (:func:`_elliptical_verb`)."""
    return any(t.tag.startswith("VB") for u in units for t in u.tokens) or _elliptical_verb(text) is not None


#: Verbs that make a hole when a hole is their object ("make a little hole", "poke a hole").
_MAKING_VERBS = frozenset({"make", "create", "cut", "poke", "open", "put", "form", "produce"})
#: Subjects of "the first thing is to drill", "your job is to wipe": the copula introduces the step.
_STEP_NOUNS_OF_BE = frozenset({"thing", "step", "task", "job", "part", "order", "plan", "idea"})


def _verb_tagged_as_noun(t: Any, toks: Sequence[Any]) -> bool:
    """The tagger's slip on an opening imperative: "Brush the spot." and "Drill into the board." come
    out as a noun at the root, with the object or the preposition the verb governs as its dependent."""
    first = next((x for x in toks if x.text[:1].isalpha() and x.text.lower() not in _LEAD_WORDS), None)
    return (first is t and t.head == t.i and t.tag.startswith("NN")
            and any(x.head == t.i and x.dep in ("dobj", "prep", "appos", "prt") for x in toks))


def _imperative_step(text: str, label: str, units: Sequence[Any]) -> str:
    """A sub-goal verb in the imperative names its step even when the detector, which never saw the verb
    in training, calls the clause Other ("Baxter, perforate the board"; "the first thing is to pierce
    the board"; a tool verb: "kindly brush the spot"; an opening imperative the tagger took for a noun:
    "Drill into the board."). Not a verb with a subject ("I will drill"), a negated one, or one whose
    object is a tool or part ("remove the tools"); the distractor checks apply as to any step."""
    if label != OTHER:
        return label
    for toks, t in ((list(u.tokens), t) for u in units for t in u.tokens):
        kids = [x for x in toks if x.head == t.i and x.i != t.i]
        # "make a little hole", "cut a small hole": a verb of making with a hole as its object drills.
        makes_hole = t.lemma.lower() in _MAKING_VERBS and any(x.dep == "dobj" and x.lemma.lower() == "hole"
                                                              for x in kids)
        if not ((t.tag == "VB" or _verb_tagged_as_noun(t, toks)) and (t.text.lower() in STEP_VERBS or makes_hole)):
            continue
        if t.head == t.i:  # the clause's main verb, with no subject but the robot addressed
            if any(x.dep in ("nsubj", "nsubjpass") and not _addressed(x, toks) for x in kids):
                continue
        elif t.dep == "xcomp" and 0 <= t.head < len(toks):  # "the first thing is to perforate ..."
            be = toks[t.head]
            if not (be.lemma.lower() == "be" and be.head == be.i and any(
                    x.head == be.i and x.dep == "nsubj" and x.lemma.lower() in _STEP_NOUNS_OF_BE for x in toks)):
                continue
        else:
            continue
        if any(x.dep == "dobj" and (x.text.lower() in _PARTS or x.lemma.lower() == "tool") for x in kids):
            continue
        word = t.text.lower()
        found = {DRILL} if makes_hole else ({m.value for m in LEXICON.find("subgoal", [word])}
                                            or ({_TOOL_VERB_SUBGOAL[word]} if word in _TOOL_VERB_SUBGOAL else set()))
        if len(found) != 1:
            continue
        sub = found.pop()
        if negated_by_parse(toks, sub) or is_negated(text, sub) or distractor_reason(text, sub, units):
            continue
        return sub
    return label


#: Verbs that a step's gerund follows with "by" ("Start by drilling the board", "finish by wiping it").
_OPENING_VERBS = frozenset({"start", "begin", "finish", "end", "proceed", "continue"})


def _step_by_gerund(text: str, label: str, units: Sequence[Any]) -> str:
    """"Start by drilling the board at the center": the gerund after "by" under a verb of starting or
    finishing is the step, even when the detector calls the clause Other (its root verb is "start")."""
    if label != OTHER:
        return label
    for toks in (list(u.tokens) for u in units):
        for t in toks:
            if t.tag != "VBG" or t.dep != "pcomp" or not 0 <= t.head < len(toks):
                continue
            by = toks[t.head]
            if (by.text.lower() != "by" or not 0 <= by.head < len(toks)
                    or toks[by.head].lemma.lower() not in _OPENING_VERBS):
                continue
            found = _verb_subgoals(t)  # "start by drilling", "start by brushing the spot"
            if len(found) == 1:
                sub = found.pop()
                if not (negated_by_parse(toks, sub) or is_negated(text, sub) or distractor_reason(text, sub, units)):
                    return sub
    return label


def checked_label(text: str, label: str, units: Sequence[Any]) -> str:
    """The detector's label after the planner's keyword checks: :func:`consistent_label`, then a
    temporal subordinate clause, an imperative step verb or a step's gerund after "start by" the
    detector took for Other; a clause without content (:func:`_has_content`) or only a requirement
    (:func:`_only_a_requirement`) is Other."""
    label = _imperative_step(text, _subordinate_step(text, consistent_label(text, label, units), units), units)
    label = _step_before_its_reason(text, step_after_an_anchor(text, _step_by_gerund(text, label, units)))
    if label == OTHER:  # a fragment, a goal or a passive the detector never saw (patterns/steps.json)
        label = pattern_step(text, units, vetoed=_vetoed) or OTHER
    if label in SUBGOALS and (not _has_content(text, units) or _only_a_requirement(text, units)):
        return OTHER
    return label


#: Words that make "it's clean" a wish, a check or a condition rather than a statement of the board.
_ASKS_FOR_CLEAN = frozenset({"sure", "ensure", "should", "must", "need", "needs", "want", "wants", "has", "have",
                             "keep", "get", "make", "leave", "again", "until", "be", "stay", "stays", "if", "whether",
                             "check", "like", "once", "when", "after", "before", "verify", "confirm", "d", "would",
                             "ideally", "till", "untill", "til"})


#: "has"/"have", which ask for a clean only as "has to be clean" / "have it clean".
_HAVE = frozenset({"has", "have"})


def _only_states_clean(text: str, label: str) -> bool:
    """Whether a clean's every keyword states that the spot is clean ("It's clean so you can go right ahead",
    "its already clean so go ahead") or names the debris to come ("after, there'll be chips"): a statement of
    the board, no step; not a wish or a check ("make sure it is clean", "check that it's clean").

    >>> _only_states_clean("its already clean so go ahead", "CleanSpot")
    True
    >>> _only_states_clean("make sure it is clean", "CleanSpot"), _only_states_clean("clean it", "CleanSpot")
    (False, False)
    >>> _only_states_clean("after, there'll be chips.", "CleanSpot")
    True
    """
    if label != CLEAN:
        return False
    head, _, rest = text.partition(",")
    # ("no need to clean | before, it's clean": the adverb the parser cut off the clause before asks for nothing)
    ws = words(rest) if rest and words(head) in (["before"], ["after"], ["beforehand"], ["afterwards"]) else words(text)
    kws = [m for m in LEXICON.find("subgoal", ws) if m.value == CLEAN]  # (a hole it has is no clean of it)
    to_come = {k for p, s, e in STATES.spans(ws) if p["name"] == "debris to come" for k in range(s, e)}
    stated = [m for m in kws if m.start not in to_come]
    # ("has"/"have" ask only as "has to be clean", "have it clean": not "already has its hole and it's clean")
    asks = bool((_ASKS_FOR_CLEAN - _HAVE) & set(ws)) or any(w in _HAVE and nxt in ("to", "it")
                                                           for w, nxt in pairwise(ws))
    return bool(kws) and not (stated and asks) and all(states_the_board(ws, m.start) for m in stated)


def _vetoed(text: str, sub: str, units: Sequence[Any]) -> bool:
    """Whether a step the clause names is negated or a distractor (a question, chit-chat, a state)."""
    return (is_negated(text, sub) or any(negated_by_parse(list(u.tokens), sub) for u in units)
            or distractor_reason(text, sub, units) is not None)


def _only_a_requirement(text: str, units: Sequence[Any]) -> bool:
    """Whether a clause without a sub-goal keyword of its own is a requirement whose verb is the
    clause's ("keep the tools away"): it asks how a step is done, it is not one (the detector may read
    "tools ... away" as a cleaning). "Gently, put one in" is a step: its verb is outside the requirement."""
    if own_keywords(text):
        return False
    for u in units:
        toks = [t.text.lower() for t in u.tokens]
        roots = {t.i for t in u.tokens if t.head == t.i}
        for m in requirement_mentions(toks):
            span = set(range(m.start, m.end))
            if roots & span:
                return True
            # "Keep all other tools away from the board", "put tools away after": the requirement is the verb's
            # object and complement, and the verb has no other argument ("put one in" has "one").
            for r in roots:
                args = [t for t in u.tokens if t.head == r and t.i != r and t.dep not in _NOT_ARGUMENTS]
                if args and all(t.i in span for t in args if t.dep not in ("advmod", "npadvmod")) and any(
                        t.i in span for t in args if t.dep in ("dobj", "obj")):
                    return True
    return False


#: Dependents of a verb that are not its arguments (for :func:`_only_a_requirement`).
_NOT_ARGUMENTS = frozenset({"punct", "prep", "cc", "aux", "intj", "mark", "discourse"})


#: "put the power drill at the center, drill a hole ...": readying the next step's tool.
_READIES = re.compile(LEAD_HEAD + r"(?:place|put|position|set|take|grab|pick up|get|fetch|use)\b")


def _with_postposed_cues(texts: list[str], labels: list[str], sentences: list[int], negated: list[bool]
                         ) -> tuple[list[str], list[str], list[int], list[bool]]:
    """The clauses with a short subordinate cue the parser cut off its step ("oh and clean the spot | before
    drilling | it's dirty") joined back to the step before it in its sentence, so that the cue orders that step
    ("clean the spot before drilling": the clean first) instead of standing alone as no step."""
    out: tuple[list[str], list[str], list[int], list[bool]] = ([], [], [], [])
    for text, label, sentence, neg in zip(texts, labels, sentences, negated, strict=True):
        ws = words(text)
        # (a tool or spot it states is the step's; but a tool of another step stands for that step: "so clean |
        # before the drill")
        tool_steps = {sg for m in LEXICON.find("tool", ws) for sg in SUBGOALS if m.value in TOOLS_FOR[sg]}
        postposed = (label == OTHER and out[0] and out[1][-1] in SUBGOALS and not out[3][-1]
                     and out[2][-1] == sentence and 1 < len(ws) <= 5 and cue_of(text) in ("before", "after")
                     and bool(LEXICON.find("subgoal", ws))
                     and (not states_mes(text) or (bool(tool_steps) and out[1][-1] not in tool_steps)))
        if postposed:
            out[0][-1] = f"{out[0][-1]} {text}"
            continue
        for column, value in zip(out, (text, label, sentence, neg), strict=True):
            column.append(value)  # type: ignore[attr-defined]
    return out


def _with_tool_preparations(texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int]) -> list[str]:
    """Labels in which a clause that readies the next step's tool in the same sentence ("put the drill
    gun at the bottom right, drill a hole") carries that step's label, so that disambiguation joins it
    to the step (its spot and tool are the step's). Not a tool of another step ("put the brush away,
    drill a hole"), nor a clause with a sub-goal keyword of its own."""
    out = list(labels)
    for k in range(len(out) - 1):
        nxt = out[k + 1]
        if out[k] != OTHER or nxt not in SUBGOALS or sentences[k] != sentences[k + 1]:
            continue
        text = texts[k]
        tools = {m.value for m in LEXICON.find("tool", text)}
        if tools & set(TOOLS_FOR[nxt]) and not own_keywords(text) and _READIES.search(text.lower()):
            out[k] = nxt
    return out


def _with_lone_tool_steps(texts: Sequence[str], labels: Sequence[str], negated: Sequence[bool]) -> list[str]:
    """Labels in which a clause that only says which tool to use ("Use the rag since there is no cloth") names that
    tool's step when no other clause asks for the step ("Upper right is dirty. Use the rag ... do not clean the
    others"): the tool is all the writer says of it. A tool of two steps ("the drill") names neither."""
    asked = {lab for lab, neg in zip(labels, negated, strict=True) if lab in SUBGOALS and not neg}
    out = list(labels)
    for k, (text, lab) in enumerate(zip(texts, labels, strict=True)):
        steps = {s for m in LEXICON.find("tool", text) for s in SUBGOALS if m.value in TOOLS_FOR[s]}
        opening = [w for w in words(text) if w not in _LEAD_WORDS][:1]
        if lab == OTHER and len(steps) == 1 and not steps & asked and opening == ["use"] \
                and not own_keywords(text) and states_mes(text):
            out[k] = steps.pop()
    return out


#: Words that make a tool clause a step of its own again ("then use the vacuum again").
_REPEATS = re.compile(r"\b(?:again|once more|one more time|a second time)\b")


def _tool_mentions_of_named_steps(texts: Sequence[str], labels: Sequence[str], negated: Sequence[bool]) -> list[str]:
    """Labels in which a clause that only names a tool ("For this use a power drill.", "You need the
    electric drill.") is no second step when another clause names that step by its own keyword: it gives
    the tool of that step (disambiguation attaches it there). A detector that weighs the tool's task
    (Naive Bayes in the task-centered space) calls such a clause the tool's sub-goal, and the step then
    seems to come twice ("drill, install, use a drill" is not drill, install, drill). Kept as a step:
    a clause with a sub-goal keyword of its own, one that says it repeats ("use the vacuum again"), and
    the only clause of its sub-goal ("Use the brush on the upper right spot."), and one that puts its step in a
    sequence ("the goal is a screw ... so driller first, then screwdriver"): the resolver then merges it with
    the other mention, at its place in the sequence."""
    # (a negated mention names no step: "Before drilling, brush it off. don't clean after" brushes)
    named = {lab for text, lab, neg in zip(texts, labels, negated, strict=True)
             if lab in own_keywords(text) and not neg}
    # (the first item of a list goes before the next's sequence word: "brush -> drill -> clean chips after")
    listed = [k + 1 < len(texts) and labels[k + 1] not in (lab, OTHER)
              and words(texts[k + 1])[:1] in (["then"], ["next"]) for k, lab in enumerate(labels)]
    return [OTHER if (lab in named and not own_keywords(text) and states_mes(text) and not _tool_as_verb(text)
                      and not _REPEATS.search(text.lower()) and not SEQUENCE_WORDS & set(words(text))
                      and cue_of(text) is None and not first_of_list) else lab  # ("a rag over it beforehand")
            for text, lab, first_of_list in zip(texts, labels, listed, strict=True)]


#: Words after a tool's verb that make it the verb ("brush it", "Brush off the center spot", "sweep away the dust").
_AFTER_A_TOOL_VERB = frozenset({"it", "them", "that", "there", "off", "out", "away", "down", "the", "this"})


def _tool_as_verb(text: str) -> bool:
    """Whether a tool's name is the verb of the clause: "no air hose tonite so brush it", "1. Brush off the center
    spot"; not "use the brush" or "the brush is there".

    >>> _tool_as_verb("1. Brush off the center spot."), _tool_as_verb("so brush it"), _tool_as_verb("use the brush")
    (True, True, False)
    >>> _tool_as_verb("?!")
    False
    """
    ws = words(text)
    return any(w in _TOOL_VERBS and nxt in _AFTER_A_TOOL_VERB and (k == 0 or ws[k - 1] in _LEAD_WORDS or ws[k - 1]
                                                                   .isdigit())
               for k, (w, nxt) in enumerate(zip(ws, [*ws[1:], ""], strict=False)))  # (the last word has no next)


def _says_no_order(text: str) -> bool:
    """Whether a mention names its step by a keyword and says nothing of when it is done or that it is another one:
    no "again", no sequence word or order cue, no debris (a clean of the chips is the one after the drilling). Such a
    mention in a later sentence may restate a step said in a sequence before (:func:`exeplan.planning.resolver.keep`).
    """
    ws = set(words(text))
    # (a tool's verb names its step too: "no air hose tonite so brush it")
    return (bool(own_keywords(text) or _tool_as_verb(text))
            and not (AGAIN_WORDS | SEQUENCE_WORDS | DEBRIS_NOUNS | _DEBRIS_PLURALS) & ws
            and cue_of(text) is None and not order_cues(" ".join(text.lower().split())))


#: Verbs too light to name a step on their own ("That's all.", "Okay, go ahead.", "do it now").
_LIGHT_VERBS = frozenset({"be", "do", "go", "have"})


def _has_content(text: str, units: Sequence[Any]) -> bool:
    """Whether a clause has a noun, or a verb beyond the light ones: one with neither ("That's it!",
    "Okay, go ahead.") names no step, whatever its neighbours suggest to a detector that weighs
    context features (Naive Bayes reads "That's all." after a screw as InstallScrew)."""
    toks = [t for u in units for t in u.tokens]
    elliptical = _elliptical_verb(text)
    return not toks or (elliptical is not None and elliptical not in _LIGHT_VERBS) or any(
        t.tag.startswith("NN") or (t.tag.startswith("VB") and t.lemma.lower() not in _LIGHT_VERBS)
        or t.text.lower() in step_keywords() for t in toks) or bool(  # "Clean." (the tagger: an adjective)
        LEXICON.find("tool", words(text)))  # "so sweeper first" (the tagger: "sweeper" an adjective)


#: Words a bare conjunct may have beside its step word: "and drilled first", "and a hole too".
_CONJUNCT_FILLERS = frozenset({"a", "an", "the", "it", "one", "new", "fresh", "proper", "good", "first", "too",
                               "also", "afterwards", "after", "beforehand", "before", "as", "well", "please",
                               "then", "again", "there", "properly", "carefully"})


def _continues_a_statement(text: str, before: str, before_label: str, before_units: Sequence[Any]) -> bool:
    """Whether a piece cut at "and" is only a word of state after a piece that states the board ("the hole is
    already there | and clean") or ends in a relative clause of state ("..., which is already drilled | and clean"):
    the statement goes on, no step is asked."""
    ws = words(text)
    if len(ws) < 2 or ws[0] not in ("and", "or") or not set(ws[1:]) <= _STATE_WORDS | _CONJUNCT_FILLERS:
        return False
    # (or a relative clause of state that ends the piece: "A screw in the center hole, which is already drilled |
    # and clean")
    said = words(before)
    which = max((k for k, w in enumerate(said) if w in ("which", "that")), default=None)
    if (which is not None and said[which + 1:which + 2] in (["is"], ["s"], ["are"], ["was"], ["were"])
            and not {"it", "then", "please"} & set(ws)):  # (not an imperative: "and clean it")
        return True
    return distractor_reason(before, before_label if before_label in SUBGOALS else CLEAN, before_units) is not None


#: Step words that are also adjectives of the board's state ("there and clean", "and clear").
_STATE_WORDS = frozenset({"clean", "clear", "tidy", "spotless"})
#: Words that say where the tools go or must not be: "put the screwdriver back", "no tools lying on the board".
_TOOLS_PUT_AWAY = frozenset({"back", "away", "lying", "around", "about", "left"})


#: Words a piece that only says a step again may have beside "again": "and again after", "then again afterwards".
_AGAIN_FILLERS = ORDER_WORDS | {"and", "that", "too", "please", "once", "more", "it", "do", "the", "same"}


def _only_again(text: str) -> bool:
    """Whether a piece only says that a step is done again ("and again after", "then once more afterwards")."""
    ws = words(text)
    return bool(AGAIN_WORDS & set(ws) or {"once", "more"} <= set(ws)) and set(ws) <= _AGAIN_FILLERS | AGAIN_WORDS


def _tidy_of_the_tools(text: str, units: Sequence[Any], before: str = "") -> bool:
    """Whether a piece's only step word is the adjective "tidy", said with (or after) words that put the tools away
    or say none may be lying around ("no tools lying on the board, it should look tidy", "put the screwdriver back
    afterwards, | I like a tidy bench"): the tidiness is the tools', no clean of the spot (no debris is named)."""
    ws = words(before) + words(text)
    kws = LEXICON.find("subgoal", ws)
    adjective = all(t.tag == "JJ" for u in units for t in u.tokens if t.text.lower() == "tidy")
    if not kws or any(m.expression != "tidy" for m in kws) or not adjective or DEBRIS_NOUNS & set(ws):
        return False
    tools = bool({"tool", "tools"} & set(ws) or LEXICON.find("tool", ws))
    return tools and bool(_TOOLS_PUT_AWAY & set(ws))


def _bare_conjunct_step(text: str) -> str | None:
    """The step a conjunct cut off a step names by its step word alone ("and drilled first" after "it has to be
    cleaned", "and a hole first" after "it'll need a good clean"): the frame is the step's before it."""
    ws = words(text)
    if len(ws) < 2 or ws[0] not in ("and", "or", "plus"):
        return None
    # "and drilling since there is no hole": the reason after the step word is no part of the conjunct
    ws = ws[:next((k for k, w in enumerate(ws) if k > 1 and w in _REASON_MARKS), len(ws))]
    content = [w for w in ws[1:] if w not in _CONJUNCT_FILLERS and not LEXICON.find("spot", [w])]
    if any(w in _STATE_WORDS for w in content):
        return None  # "the hole is already there | and clean": a state, not a step
    subs = {m.value for w in content for m in LEXICON.find("subgoal", [base_keyword(w) or w])}
    named = all(base_keyword(w) is not None for w in content)
    return subs.pop() if content and named and len(subs) == 1 else None


def _gap(before: Any, unit: Any, sentences: Sequence[str]) -> list[str] | None:
    """The words between two units of one sentence (None when they are not of one sentence)."""
    if before is None or before.sentence_index != unit.sentence_index or unit.sentence_index >= len(sentences):
        return None
    return words(sentences[unit.sentence_index][before.start + len(before.text):unit.start])


def _pieces_step(unit_label: str, parts: Sequence[tuple[str, str]]) -> str:
    """The step of a unit whose cut pieces were labelled on their own and glued back (:meth:`Planner.skeletons`):
    the unit's label, or the one step its pieces name when its other pieces only state that the board has what the
    unit's label would make ("center has a hole already | so just screw it in slowly" is a screw, not the drill the
    detector read in "hole")."""
    named = {lab for _, lab in parts if lab in SUBGOALS}
    # (or waive the unit's step: "put a screw in the hole | it's already drilled | so no need to drill it again")
    if len(parts) > 1 and len(named) == 1 and unit_label in SUBGOALS and unit_label not in named and all(
            ((calls := {m.get("state") for m in STATES.matches(t)}) and unit_label not in calls)
            or is_negated(t, unit_label) for t, lab in parts if lab not in SUBGOALS):
        return next(iter(named))
    return unit_label


def _negated_piece(text: str, label: str, units: Sequence[Any], alternative_of: str | None = None) -> bool:
    """Whether a step's piece is negated: by the text (:func:`is_negated`), by the parse of its own keyword's units
    ("No drilling is needed"), or as the alternative the parser cut off a negation (``alternative_of``, the piece
    before it across an "or": "don't bother with the hole | or putting a screw in")."""
    return (is_negated(text, label) or any(negated_by_parse(x.tokens, label) for x in units
                                           if any(m.value == label for m in LEXICON.find("subgoal", x.text)))
            or (alternative_of is not None and is_negated(f"{alternative_of} or {text}", label)))


def _joined_by_and(before: Any, unit: Any, sentences: Sequence[str]) -> bool:
    """Whether two units of one sentence stand side by side with only "and" between them."""
    return _gap(before, unit, sentences) in (["and"], ["or"])


def _states_a_tool(toks: Sequence[Any]) -> bool:
    """Whether a clause states what a tool is or where it is: a tool as the subject of a linking verb ("Brush
    and rag are on the table"; not "the drill has to go first")."""
    return any(t.dep in ("nsubj", "nsubjpass") and LEXICON.find("tool", [t.text.lower()]) and 0 <= t.head < len(toks)
               and toks[t.head].lemma.lower() in _LINKING for t in toks)


def _only_a_tool(units: Sequence[Any]) -> bool:
    """Whether a clause is a tool alone ("the brush.", "then driller"): patterns/steps.json's "a tool alone"."""
    return {name for _, name in matched_steps(units)} == {"a tool alone"}


def _names_a_step(text: str, units: Sequence[Any]) -> bool:
    """Whether a cut piece names a step: it has a verb, and a sub-goal keyword outside tool names or a
    verb that is one ("dirt and chips" is a list of things, not a step)."""
    toks = [t for u in units for t in u.tokens]
    if matched_steps(units):  # a step's shape (patterns/steps.json): "center drill", "then drill"
        return True
    # The tagger often takes an imperative first word for a noun ("Brush the spot"): count it as a verb (the first
    # after a heading: "Ideally: clean").
    colon = max((k for k, t in enumerate(toks) if t.text == ":"), default=-1)
    lead = [t.text.lower() for t in toks[colon + 1:] if t.text[:1].isalpha() and t.text.lower() not in _LEAD_WORDS]
    first = lead[0] if lead else ""
    # ... or, after a cue ("but first of all bore a hole"), a step verb the tagger took for a noun that
    # still governs an object.
    governs = any(t.text.lower() in STEP_VERBS and any(c.head == t.i and c.dep == "dobj" for c in u.tokens)
                  for u in units for t in u.tokens)
    imperative = first in _TOOL_VERBS or base_keyword(first) is not None or governs
    # An opening imperative the tagger took for a noun is a verb ("but first place a screw in": place/NN),
    # though not a step without a keyword ("steps: in the northeast").
    slipped = any(_verb_tagged_as_noun(t, list(u.tokens)) for u in units for t in u.tokens)
    if not (imperative or slipped or any(t.tag == "MD" for t in toks) or _has_verb(text, units)):
        return False
    if own_keywords(text):
        return True
    return imperative or any(t.tag.startswith("VB") and (base_keyword(t.text) or t.lemma.lower() in _TOOL_VERBS)
                             for t in toks)


def _with_tool_notes_merged(skeleton: Skeleton) -> Skeleton:
    """The skeleton with each mention that only names a tool for a step ("use cloth for cleaning") merged into
    the mention of that step (:func:`~exeplan.planning.resolver.merge_instrumental`)."""
    notes = merge_instrumental(skeleton.subgoals, [instrumental(e.texts[0]) for e in skeleton.events])
    if not notes:
        return skeleton
    events = list(skeleton.events)
    for i, j in notes.items():
        events[j] = replace(events[j], texts=(*events[j].texts, *events[i].texts))
    return replace(skeleton, events=tuple(e for k, e in enumerate(events) if k not in notes))


#: Clauses that ask for what a description of the board just said needs ("so that should be sorted first").
ANAPHORA = WordPatterns(Path(__file__).resolve().parent / "patterns" / "anaphora.json")


def _with_goal_statements_said(texts: Sequence[str], labels: Sequence[str], sentences: Sequence[int],
                              negated: Sequence[bool]) -> tuple[list[str], list[tuple[str, str]]]:
    """Labels in which a sentence that states the goal names no new step where another sentence spells the step
    out, and which goal statement restates which step's clause (goal text, step text).

    A summary after the steps (:func:`~exeplan.planning.goals.sums_up_the_goal`: "a wipe with the rag first, and
    then the screw. Final state: screw seated, spot clean" is one wipe and one screw), and a goal stated before
    them (:func:`~exeplan.planning.goals.wished_step`: "A screw at upper right is the goal. There's no hole yet, so
    drilling comes first, then the chips blown off, then the screwdriver" is one screw, the last step): the steps
    spelled out keep their order, the goal statement only repeats one of them (and :func:`_with_goals_restated`
    gives it to that step, for the spot it names)."""
    out = list(labels)
    restated: list[tuple[str, str]] = []
    summing = {sentences[k] for k, text in enumerate(texts)
               if (k == 0 or sentences[k - 1] != sentences[k]) and sums_up_the_goal(text)}
    # (a goal alone in its sentence: "Center spot should be cleaned and then have a hole drilled" is two steps)
    stating = {k for k, (text, lab) in enumerate(zip(texts, labels, strict=True)) if lab in SUBGOALS and wished_step(
        texts[k - 1] if k and sentences[k - 1] == sentences[k] else "", text) == lab and not any(
        other in SUBGOALS and sentences[j] == sentences[k] for j, other in enumerate(labels) if j != k)}
    for k, (lab, sentence) in enumerate(zip(labels, sentences, strict=True)):
        if lab not in SUBGOALS:
            continue
        if sentence in summing and any(
                labels[j] == lab and not negated[j] and sentences[j] < sentence for j in range(k)):
            out[k] = OTHER
        elif k in stating and not negated[k]:
            # (the step spelled out, not named as another's anchor: "After the drilling the dust should be cleared")
            spelled = next((j for j in range(k + 1, len(labels)) if labels[j] == lab and not negated[j]
                            and sentences[j] > sentence and j not in stating and sentences[j] not in summing
                            and not only_an_anchor(texts[j], lab)), None)
            if spelled is not None:
                out[k] = OTHER
                restated.append((texts[k], texts[spelled]))
    return out, restated


def _with_goals_restated(skeleton: Skeleton, restated: Sequence[tuple[str, str]]) -> Skeleton:
    """The skeleton with each goal statement that a later step spells out (:func:`_with_goal_statements_said`)
    among that step's texts, after its own clause: "The bottom right should end up with a screw in it, same as the
    center one. ... then screwdriver" is one screw, at the bottom right."""
    events = list(skeleton.events)
    for goal, own in restated:
        target = next((i for i, e in enumerate(events) if e.texts[0] == own), None)
        if target is None:
            continue
        for i, e in enumerate(events):
            texts = tuple(t for t in e.texts if t != goal)
            events[i] = Event(e.subgoal, (*texts, goal) if i == target else texts, e.sentence, e.position)
    return Skeleton(events=tuple(events), dropped=skeleton.dropped)


def _with_anaphora_resolved(texts: list[str], labels: list[str], sentences: list[int], negated: list[bool]
                            ) -> tuple[list[str], list[str], list[int], list[bool]]:
    """Each clause without a step that asks for what a description needs (:data:`ANAPHORA`: "The spot is dirty
    and hasn't been drilled yet, so that should be sorted first") is followed by the steps whose state the
    description names (:func:`~exeplan.planning.spot_scope.described_steps`, in the clause itself or the one
    before it), in the order the board needs them (clean, drill, install), each stated by the asking words
    alone ("so that should be sorted first": its cue orders them; the description, kept as it was, gives
    them its spot)."""
    out: tuple[list[str], list[str], list[int], list[bool]] = ([], [], [], [])
    for i, (text, label, sentence, neg) in enumerate(zip(texts, labels, sentences, negated, strict=True)):
        rows = [(text, label, neg)]
        # (a clause the detector gave a step only for a word of the description is a description: "hasn't been
        # drilled yet" is negated, so its label would go)
        asking = ANAPHORA.tail(text) if label not in SUBGOALS or neg or is_negated(text, label) else None
        if asking is not None:
            states = described_steps(text) or (described_steps(texts[i - 1]) if i else frozenset())
            rows += [(asking, sub, False) for sub in SUBGOALS if sub in states]
        for row_text, row_label, row_neg in rows:
            for column, value in zip(out, (row_text, row_label, sentence, row_neg), strict=True):
                column.append(value)  # type: ignore[attr-defined]
    return out


def _conditional(event: Event) -> str | None:
    """Which board decides an event (:func:`~exeplan.planning.conditions.deciding_board`), if any: its own clause
    makes it conditional and no other clause of it asks for the step outright ("Verify the spot is clean"
    with "remove the chips using the brush" is a step)."""
    if any(own_keywords(t) and not conditional(t) for t in event.texts[1:]) or any(concedes(t) for t in event.texts):
        return None  # (or one says it is asked for anyway: "... but it should be gone over with the rag anyway")
    return deciding_board(event.texts[0])


def _wishes(parsed: Sequence[ParsedInstruction]) -> dict[str, str]:
    """Per unit (by key), the step a wish, hope or evaluation of a state of the board asks for
    (:func:`~exeplan.planning.goals.wished_step`: "I'd love the center spotless", "would be great | if the top
    right had a hole"), read over the unit and the one before it in its sentence."""
    out: dict[str, str] = {}
    for p in parsed:
        before = None
        for u in p.units:
            same = before is not None and before.sentence_index == u.sentence_index
            sub = wished_step(before.text if same and before is not None else "", u.text)
            if sub is not None and not (sub == CLEAN and _tidy_of_the_tools(u.text, [u])):
                out[u.key] = sub
            before = u
    return out


def _world(world: WorldLike) -> World:
    return world if isinstance(world, World) else World.from_json(world)


def _unmarked_main_clause(unit: Unit) -> int | None:
    """Where the main clause starts in a unit the parser rooted at a leading "before/after you ..." clause, the
    writer having given no comma ("Before you drill the center | clean it off with the rag", "Before you can drill
    the hole | you need to clean it"): the first verb of another step below the root, from its subtree's first word
    (a character offset into the unit's text), or None."""
    toks = unit.tokens
    root = toks[unit.root]
    if not any(t.head == root.i and t.dep == "mark" and t.text.lower() in ("before", "after", "once") for t in toks):
        return None
    own = {m.value for m in LEXICON.find("subgoal", [root.text.lower()])}
    for t in toks[root.i + 1:]:
        other = {m.value for m in LEXICON.find("subgoal", [t.text.lower()])} - own
        if own and other and t.tag.startswith("VB") and t.dep in ("ccomp", "xcomp", "conj", "dep"):
            top = t  # the highest verb between it and the root's object ("the hole | you need to clean it")
            while toks[top.head].tag.startswith("VB") and top.head != root.i:
                top = toks[top.head]
            first = min(subtree_of(unit, top.i))
            return toks[first].idx if first > root.i else None
    return None


def _part_units(unit: Unit, parts: Sequence[str]) -> list[list[Unit]]:
    """Each part of ``unit`` (:func:`split_clause`'s pieces of its text, in order) cut out of the unit's parse."""
    out: list[list[Unit]] = []
    at = 0
    for part in parts:
        start = unit.text.find(part, at)
        if start < 0:  # (not a piece of the text: the unit itself stands for it)
            out.append([unit])
            continue
        at = start + len(part)
        piece = sub_unit(unit, start, at)
        out.append([piece] if piece is not None else [])
    return out


@dataclass
class Planner:
    """The exePlan planner.

    Parameters
    ----------
    detector : SubgoalDetector
        The trained unit classifier.
    weights : FormulaWeights
        The learned MLN weight table.
    knowledge : KnowledgeBase
        The MES knowledge base.
    parser : Parser, optional
        The parser (default: one without a parse cache).
    method : str
        The ``method`` written into the plans.
    keyword_check : bool
        Check the detector's labels against the sub-goal keywords (:func:`consistent_label`).
    ambiguous_spot : {"ask", "first"}
        See :class:`~exeplan.planning.interpretation.Interpreter`.
    clause_breaks : {"rules", "model", "both"}
        Who puts back the clause breaks of an unpunctuated text (:class:`~exeplan.planning.normaliser.ClauseBreaks`).
    parts_parsed : {"again", "span"}
        How a clause cut into parts (:func:`split_clause`) is read: each part parsed again on its own (the
        default), or cut out of the one parse of its sentence (:func:`~exeplan.annotation.parsing.sub_unit`; no
        second spaCy run, about two thirds of the plan time). Measured on the volunteers' blind sets (2026-12-18),
        "span" plans 9 of about 3,700 instructions differently, 7 of them worse (fragments of goal describers that
        the sentence's parse attaches oddly), so "again" stays the default.

    Examples
    --------
    >>> planner = Planner.load(workspace)                                    # doctest: +SKIP
    >>> planner.plan("Drill a hole at the center, then clean it.", id="a1").task  # doctest: +SKIP
    'drill'
    """

    detector: SubgoalDetector
    weights: FormulaWeights
    knowledge: KnowledgeBase
    parser: Parser | None = None
    method: str = "exeplan"
    keyword_check: bool = True
    ambiguous_spot: str = "ask"
    clause_breaks: str = BREAK_MODES[0]
    parts_parsed: str = "again"

    def __post_init__(self) -> None:
        if self.parser is None:
            self.parser = Parser(progress=False)
        self.interpreter = Interpreter(knowledge=self.knowledge, ambiguous_spot=self.ambiguous_spot)
        for patterns in (CONDITIONS, STATES, INSTRUMENTS, ANAPHORA):  # built now, not inside a first plan
            patterns.warm()

    @classmethod
    def load(cls, workspace: Workspace | str | Path) -> Planner:
        """The planner with the models stored in ``workspace`` (raises :class:`ModelsMissing`)."""
        ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
        models = Artifacts(ws).planner_models()  # detector, weights, knowledge: from_files' order
        missing = [p.name for p in models if not p.exists()]
        if missing:
            raise ModelsMissing(f"no trained models in {ws.models} ({', '.join(missing)} missing): make them "
                                "with `exeplan train` (or `exeplan reproduce`)")
        return cls.from_files(*models, parser=Parser(ws, progress=False))

    @classmethod
    def from_files(cls, detector: str | Path, weights: str | Path, knowledge: str | Path,
                   parser: Parser | None = None) -> Planner:
        """The planner with the three model files given by path (as the MLflow model holds them).

        Raises :class:`exeplan.modelfiles.ModelError` naming a damaged file.
        """
        from exeplan.annotation.detector import SubgoalDetector

        return cls(detector=SubgoalDetector.load(Path(detector)),
                   weights=load_weights(Path(weights)),  # raises ModelError naming the file, as the other loaders
                   knowledge=KnowledgeBase.load(Path(knowledge)), parser=parser)

    # -- the stages --------------------------------------------------------------------------------------
    def skeletons(self, parsed: Sequence[ParsedInstruction]) -> list[Skeleton]:
        """Disambiguation for parsed instructions (one detector call for all units).

        A sub-goal unit that may still hold two steps joined by a connective (:func:`split_clause`) is
        cut; each part is labelled by the detector on its own, and parts without a sub-goal are glued
        back onto their neighbour, so that a cut survives only between two steps.
        """
        units = [u for p in parsed for u in p.units]
        labels = self.detector.predict(units) if units else []
        wished: dict[str, str] = {}  # unit key -> the step a wish for a state of the board asks for
        if self.keyword_check:
            labels = [checked_label(u.text, lab, [u]) for u, lab in zip(units, labels, strict=True)]
            wished = _wishes(parsed)
            labels = [wished.get(u.key, lab) if lab == OTHER else lab for u, lab in zip(units, labels, strict=True)]
        per_unit, part_units, pending, spans = self._cut_units(parsed, labels)
        if pending:
            self._label_parts(pending, per_unit, part_units, spans)
        return [self._skeleton_of(p, rows, prow, wished)
                for p, rows, prow in zip(parsed, per_unit, part_units, strict=True)]

    def _cut_units(self, parsed: Sequence[ParsedInstruction], labels: Sequence[str]
                   ) -> tuple[list[list[tuple[str, list[tuple[str, str]]]]], list[list[list[list[Any]]]],
                              list[tuple[int, int, int, str]], list[list[Unit]]]:
        """Each unit cut where it may hold two steps (:meth:`skeletons`): its parts with the unit's label,
        their parsed units, the parts still to be labelled on their own, and each such part cut out of its unit's
        parse (:func:`~exeplan.annotation.parsing.sub_unit`)."""
        per_unit: list[list[tuple[str, list[tuple[str, str]]]]] = []  # instruction -> units -> parts
        part_units: list[list[list[list[Any]]]] = []  # the parsed units of each part (the unit itself if uncut)
        pending: list[tuple[int, int, int, str]] = []
        spans: list[list[Unit]] = []
        k = 0
        for pi, p in enumerate(parsed):
            rows: list[tuple[str, list[tuple[str, str]]]] = []
            prow: list[list[list[Any]]] = []
            for u in p.units:
                label = labels[k]
                k += 1
                # tools may stand for their steps ("air hose, then driller"): a unit of tools may hold two steps
                # too, unless it states where a tool is ("Brush and rag are on the table")
                # (or goes on, after stating one, with "so" or "then": "the cloth seems to be missing, so the brush
                # first and then the driller")
                maybe_steps = label in SUBGOALS or bool(LEXICON.find("subgoal", u.text)) or bool(
                    LEXICON.find("tool", u.text) and (not _states_a_tool(u.tokens)
                                                      or any(t.text.lower() in ("so", "then") for t in u.tokens)))
                parts = split_clause(u.text) if maybe_steps else [u.text]
                main = _unmarked_main_clause(u) if maybe_steps else None
                if main is not None and u.text.startswith(parts[0]) and main < len(parts[0]):
                    parts = [u.text[:main].rstrip(" ,"), parts[0][main:], *parts[1:]]
                if len(parts) > 1:
                    pending.extend((pi, len(rows), j, part) for j, part in enumerate(parts))
                    spans.extend(_part_units(u, parts))
                rows.append((label, [(t, label) for t in parts]))
                prow.append([[u] for _ in parts])
            per_unit.append(rows)
            part_units.append(prow)
        return per_unit, part_units, pending, spans

    def _label_parts(self, pending: Sequence[tuple[int, int, int, str]],
                     per_unit: list[list[tuple[str, list[tuple[str, str]]]]],
                     part_units: list[list[list[list[Any]]]], spans: Sequence[list[Unit]]) -> None:
        """Label the cut parts on their own (one detector call), in place (:meth:`skeletons`): each part cut out of
        its unit's parse (``parts_parsed="span"``) or parsed anew (``"again"``)."""
        assert self.parser is not None
        if self.parts_parsed == "span":
            sub_units = [list(us) for us in spans]
        else:
            sub_units = [list(s.units) for s in self.parser.parse_instructions([t for *_, t in pending])]
        flat = [u for us in sub_units for u in us]
        sub_labels = self.detector.predict(flat) if flat else []
        j = 0
        for (pi, ui, pj, text), us in zip(pending, sub_units, strict=True):
            got = sub_labels[j:j + len(us)]
            j += len(us)
            label = next((g for g in got if g in SUBGOALS), OTHER)
            if self.keyword_check:
                label = checked_label(text, label, us)
            # A piece without a keyword of its own is no step ("and keep the tools away"); a bare
            # conjunct of a step is one ("it has to be cleaned | and drilled first").
            bare = _bare_conjunct_step(text) if pj > 0 and per_unit[pi][ui][1][pj - 1][1] in SUBGOALS else None
            if bare is not None and rank_of(text) != 1:  # "cleaned and drilled first": the cue is both's
                before, before_label = per_unit[pi][ui][1][pj - 1]
                per_unit[pi][ui][1][pj - 1] = (f"{before} {text}", before_label)
            if pj > 0 and _continues_a_statement(text, *per_unit[pi][ui][1][pj - 1], part_units[pi][ui][pj - 1]):
                label = OTHER  # "the hole is already there | and clean": the state goes on
            if pj > 0 and label not in SUBGOALS and _only_again(text):
                # "Clean it | before drilling | and again after": the step said again is the unit's main step
                said = [piece for _, ps in per_unit[pi][:ui] for piece in ps] + per_unit[pi][ui][1][:pj]
                bare = next((lab for t, lab in reversed(said) if lab in SUBGOALS and cue_of(t) is None), bare)
            if pj > 0 and _tidy_of_the_tools(text, us, " ".join(t for t, _ in per_unit[pi][ui][1][:pj])):
                label = OTHER  # "no tools lying on the board, | it should look tidy": the tools' tidiness
            if pj > 0 and _only_a_tool(us) and repairs_a_tool(f"{per_unit[pi][ui][1][pj - 1][0]} {text}"):
                label = OTHER  # "sweep it with the sweeper, no | the brush": a repair of the tool
            if pj > 0 and label in SUBGOALS and only_an_anchor(text, label) and per_unit[pi][ui][1][pj - 1][1] not in (
                    label, OTHER):
                label = OTHER  # "then clean again | after drilling": the anchor of the step before it, no step
            per_unit[pi][ui][1][pj] = (text, bare or (label if _names_a_step(text, us) else OTHER))
            part_units[pi][ui][pj] = us

    def _skeleton_of(self, p: ParsedInstruction, rows: list[tuple[str, list[tuple[str, str]]]],
                     prow: list[list[list[Any]]], wished: Mapping[str, str]) -> Skeleton:
        """One instruction's skeleton from its labelled parts (:meth:`skeletons`)."""
        texts: list[str] = []
        labs: list[str] = []
        sents: list[int] = []
        negs: list[bool] = []
        off_board = not LEXICON.find("spot", p.text)
        sentence_texts = split_sentences(p.text)
        previous: Any = None
        for u, (unit_label, parts), pus in zip(p.units, rows, prow, strict=True):
            # "so clean and | drill first": a bare conjunct the parser cut off shares its cue with the step
            # before it (the pieces of one unit do so in the cutting above).
            if (self.keyword_check and len(parts) == 1 and labs and labs[-1] in SUBGOALS and rank_of(u.text) != 1
                    and rank_of(texts[-1]) == 1 and _joined_by_and(previous, u, sentence_texts)
                    and _bare_conjunct_step(f"and {u.text}") is not None):
                texts[-1] = f"{texts[-1]} and {u.text}"
            # "Spot should be cleaned | and drilled beforehand": a bare conjunct the parser cut off a step names its
            # own step by its step word
            bare = _bare_conjunct_step(f"and {u.text}") if (
                self.keyword_check and unit_label == OTHER and len(parts) == 1 and labs and labs[-1] in SUBGOALS
                and _joined_by_and(previous, u, sentence_texts)) else None
            if bare is not None and bare != labs[-1]:
                unit_label, parts = bare, [(parts[0][0], bare)]
            # "don't bother with the hole | or putting a screw in": the alternative the parser cut off a negation
            alternative_of = texts[-1] if texts and _gap(previous, u, sentence_texts) in (["or"], ["nor"]) else None
            previous = u
            if len(parts) > 1:
                glued, gunits = _glue(parts, pus)  # type: ignore[misc]
            else:
                glued, gunits = parts, pus
            # The pieces that name the step, parsed on their own: a statement of state glued to them
            # ("Bottom right is dirty, so first clean with brush") does not veto the step.
            pieces = [(t, pu) for (t, lab), pu in zip(parts, pus, strict=True) if lab in SUBGOALS] \
                if len(parts) > 1 else []
            if len(glued) == 1:  # no cut survived: the unit as the parser made it, with its label
                # (or the step a piece named in a unit the detector saw as a whole as Other:
                # "here are the steps: punch a small hole"; or the one step its pieces name: _pieces_step).
                unit_label = _pieces_step(unit_label, parts)
                glued = [(u.text, unit_label if unit_label in SUBGOALS else glued[0][1])]
                gunits = [[u]]
            else:
                pieces = []
            for (text, lab), us in zip(glued, gunits, strict=True):
                # A glued piece is vetoed only by its own step's unit: "the spot is dirty now" glued to "so a
                # brush over it first" states the board, the brush is still the step.
                # (a bare step word is its step's unit too, and so is a unit with the step's keyword: "and drilling |
                # since there is no hole", "I'd love a hole in the bottom right | but it's a bit dusty there")
                own = [(x.text, [x]) for x in us if len(us) > 1 and (
                    any(sub == lab for sub, _ in matched_steps([x])) or _bare_conjunct_step(f"and {x.text}") == lab
                    or (any(m.value == lab for m in LEXICON.find("subgoal", x.text)) and not STATES.matches(x.text)))
                ] if len(glued) > 1 else []  # (not "and has no hole": a state of the board)
                if self.keyword_check and wished.get(u.key) != lab and (distractor_reason(
                        text, lab, us) is not None or _pieces_state_the_board(parts, pieces, lab)) and not any(
                        distractor_reason(t, lab, pu) is None for t, pu in [*pieces, *own]):
                    lab = OTHER  # the planner's consistency check vetoes the detector's step
                if self.keyword_check and lab in SUBGOALS and off_board and outside_the_workcell(us):
                    lab = OTHER  # "wash the dishes": no spot anywhere, and the object is no thing of ours
                texts.append(text)
                labs.append(lab)
                sents.append(u.sentence_index)
                negs.append(lab in SUBGOALS and _negated_piece(text, lab, us, alternative_of))
                alternative_of = None
        if self.keyword_check:
            texts, labs, sents, negs = _with_postposed_cues(texts, labs, sents, negs)
            labs = _with_tool_preparations(texts, _tool_mentions_of_named_steps(
                texts, _with_lone_tool_steps(texts, labs, negs), negs), sents)
            labs, restated = _with_goal_statements_said(texts, labs, sents, negs)
            texts, labs, sents, negs = _with_anaphora_resolved(texts, labs, sents, negs)
            texts, labs, sents, negs = with_repeats(texts, labs, sents, negs)
            negs = [neg or back for neg, back in zip(negs, taken_back(texts, labs, sents), strict=True)]
            return _with_goals_restated(skeleton_from_labels(texts, labs, sents, negated=negs), restated)
        return skeleton_from_labels(texts, labs, sents, negated=negs)

    def task_of(self, skeleton: Skeleton) -> str | None:
        """``argmax_y W_y . phi(x)``; None when the instruction grounds no formula."""
        if not skeleton.subgoals:
            return None
        return self.weights.task_of(phi(skeleton.formulas))

    def resolve(self, skeleton: Skeleton, text: str, world: World) -> tuple[Skeleton, Stated]:
        """The step resolver (:mod:`exeplan.planning.resolver`): one step per intended action, by the spots
        the mentions are at and the world; then the spot scope (:mod:`exeplan.planning.spot_scope`): where
        the text states each kept step's spot. With what the text states for each kept step."""
        skeleton = _with_tool_notes_merged(skeleton)
        stated = self.interpreter.extract(skeleton, text)
        spots = mention_spots([s.mes.loc for s in stated.steps], [e.position for e in skeleton.events])
        again = [bool(AGAIN_WORDS & set(words(e.text))) for e in skeleton.events]
        kept = keep(skeleton.subgoals, spots, world, again, [_conditional(e) for e in skeleton.events],
                    [e.sentence for e in skeleton.events], [_says_no_order(e.text) for e in skeleton.events])
        order = drill_before_install([skeleton.subgoals[i] for i in kept], [spots[i] for i in kept])
        events = skeleton.events
        absorbed = {j for js in kept.values() for j in js}
        steps = [replace(events[i], texts=tuple(t for j in js for t in events[j].texts)) for i, js in kept.items()]
        step_spots = [spots[i] for i in kept]
        steps, step_spots = [steps[k] for k in order], [step_spots[k] for k in order]
        scoped = scoped_spots([ScopedStep(e.subgoal, e.texts, e.position, e.sentence, spot)
                               for e, spot in zip(steps, step_spots, strict=True)],
                              [(e.sentence, t) for e in events for t in e.texts])
        steps = [replace(e, texts=(*e.texts, phrase)) if phrase else e for e, phrase in zip(steps, scoped, strict=True)]
        if tuple(steps) == events:
            return skeleton, stated
        skeleton = replace(skeleton, events=tuple(steps),
                           dropped=skeleton.dropped + tuple(e for i, e in enumerate(events) if i not in absorbed))
        return skeleton, self.interpreter.extract(skeleton, text)

    def plan_skeleton(self, skeleton: Skeleton, text: str, world: WorldLike = None, id: str = "",
                      resolve: bool = True) -> Plan:
        """Step resolution (unless ``resolve`` is False), interpretation and executability for one
        disambiguated instruction."""
        w = _world(world)
        if resolve:
            asked = skeleton
            skeleton, stated = self.resolve(skeleton, text, w)
            if asked.events and not skeleton.events:  # every step asked for, the board already is so
                return Plan(id=id, method=self.method, task=self.task_of(asked), subgoals=(), formulas=(),
                            mentioned_mes=(), steps=(), executability=1.0, executable=True, world=w,
                            notice=f"nothing to do: the board already is as asked ({', '.join(asked.subgoals)})",
                            provenance=self.provenance)
        else:
            stated = self.interpreter.extract(skeleton, text)
        task = self.task_of(skeleton)
        steps = stated.literal_steps()
        a = assess(task, steps, w, self.weights)
        if not a.executable:  # interpretation is triggered (paper 3.3)
            steps = self.interpreter.fill(stated, w)
            a = assess(task, steps, w, self.weights)
        notice = a.notice
        if notice is not None and stated.unknown_spots:
            notice = (f"unknown spot: the board has no '{stated.unknown_spots[0]}' spot "
                      f"(spots: center, upper-right, bottom-right); {notice}")
        elif notice is not None and any(s.mes.loc is None for s in steps):
            fits = self.interpreter.fitting_spots([s.subgoal for s in stated.steps], w)
            which = f" (spots that fit: {', '.join(fits)})" if len(fits) > 1 else ""
            notice = f"no spot named: please say where{which}; {notice}"
        return Plan(id=id, method=self.method, task=task, subgoals=skeleton.subgoals,
                    formulas=skeleton.formulas, mentioned_mes=stated.mentioned_mes, steps=tuple(steps),
                    executability=a.score, executable=a.executable, notice=notice, world=w,
                    provenance=self.provenance)

    @cached_property
    def provenance(self) -> tuple[tuple[str, str], ...]:
        """Written into every plan: the exeplan version and the English model that parsed."""
        from exeplan import __version__

        assert self.parser is not None
        return (("exeplan", __version__), *self.parser.provenance)

    @cached_property
    def normalise(self) -> Normaliser:
        """The first component: shorthand, order signs, fillers, homophones, then misspellings."""
        return planner_normaliser(self.clause_breaks)

    def disambiguate(self, texts: Sequence[str], ids: Sequence[str] | None = None) -> list[Skeleton]:
        """Normalisation, parsing, detection and ordering for instruction texts."""
        assert self.parser is not None
        fixed = [self.normalise(t) for t in texts]
        ids = list(ids) if ids is not None else [str(i) for i in range(len(texts))]
        return self.skeletons(self.parser.parse_instructions(fixed, ids=ids))

    def plan_many(self, items: Iterable[tuple[str, str, WorldLike]], batch_size: int = 256) -> Iterator[Plan]:
        """Plans for ``(id, text, world)`` items, in their order, yielded as they are made (a stream).

        The items are read ``batch_size`` at a time, each batch parsed and detected at once: a generator
        or an endless source is planned in bounded memory, and the first plans come before the last item
        is read. ``list(planner.plan_many(items))`` for all of them at once.
        """
        if batch_size < 1:
            raise ValueError(f"batch_size must be at least 1, not {batch_size}")
        it = iter(items)
        while batch := list(islice(it, batch_size)):
            skeletons = self.disambiguate([t for _, t, _ in batch], [i for i, _, _ in batch])
            for sk, (id, text, world) in zip(skeletons, batch, strict=True):
                yield self.plan_skeleton(sk, self.normalise(text), world, id)

    def plan(self, text: str, world: WorldLike = None, id: str = "") -> Plan:
        """The plan for one instruction (DESIGN 5.1)."""
        return next(self.plan_many([(id, text, world)]))

    def plan_clauses(self, clauses: Sequence[tuple[str, str]], text: str, world: WorldLike = None, id: str = "",
                     method: str | None = None) -> Plan:
        """A plan from another detector's labelled clauses, its sub-goals in mention order, through this
        planner's interpretation, MLN and executability (no step resolution): how a baseline's detection
        fares downstream."""
        events = tuple(Event(sub, (clause,), 0, k) for k, (clause, sub) in enumerate(clauses) if sub in SUBGOALS)
        plan = self.plan_skeleton(Skeleton(events=events), text, world, id, resolve=False)
        return replace(plan, method=method) if method else plan


def disambiguate(detector: Any, parsed: Sequence[ParsedInstruction], parser: Parser | None = None,
                 keyword_check: bool = True, worlds: Sequence[WorldLike] | None = None) -> list[Skeleton]:
    """The planner's disambiguation with any detector's unit labels: Table 3's predictions.

    Skeletons need neither MLN weights nor a knowledge base, so any detector (the four self-trained
    ones of Table 3, a person's) is scored by the same order, negation and consistency rules;
    ``keyword_check=False`` leaves the detector's labels as they are (the ablation of the checks). With
    ``worlds`` (one per instruction), the step resolver runs too, as in :meth:`Planner.plan_skeleton`.
    """
    planner = Planner(detector=detector, weights=FormulaWeights.uniform(), knowledge=KnowledgeBase(), parser=parser,
                      keyword_check=keyword_check)
    skeletons = planner.skeletons(parsed)
    if worlds is None:
        return skeletons
    return [planner.resolve(sk, p.text, _world(w))[0] for sk, p, w in zip(skeletons, parsed, worlds, strict=True)]
