"""Step patterns: clause shapes that name a step, as spaCy ``Matcher`` patterns in a file.

The detector learned the simulated crowd's clauses; people also write fragments ("bottom right drill",
"drill center please", whose "drill" the tagger calls a noun), goals ("Upper right needs drilling", "a hole
has to be drilled first", "I'd like a hole drilled") and passives. ``patterns/steps.json`` holds those shapes
as Matcher patterns, each with clauses it must and must not name a step in (the tests run them all). The
patterns run over the clause's own parse: a spaCy ``Doc`` is rebuilt from the parsed tokens (words, tags,
lemmas, dependencies), so nothing is parsed twice.

A matched clause names its step only when the label was Other and the planner's checks let it: no negation
of the keyword, no distractor reason (a question, chit-chat, a statement of state).

Examples
--------
>>> from exeplan.annotation.parsing import Parser
>>> units = Parser(progress=False).parse_instructions(["bottom right drill"])[0].units
>>> pattern_step(units[0].text, list(units))
'DrillHole'
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path
from typing import Any, NamedTuple

from exeplan.planning.word_patterns import blank_english, expand
from exeplan.vocabulary import LEXICON, SUBGOALS, TOOLS_FOR, words

PATTERNS = Path(__file__).resolve().parent / "patterns" / "steps.json"

#: Sub-goal keywords that are nouns, never the verb of a step ("hole at the center" is no drill).
_NOUN_KEYWORDS = frozenset({"hole", "dirt", "debris", "chips", "shavings"})
#: Tool names that are also verbs of a step, and the step.
TOOL_VERB_SUBGOAL: dict[str, str] = {"brush": "CleanSpot", "vacuum": "CleanSpot", "hoover": "CleanSpot",
                                     "blow": "CleanSpot", "sweep": "CleanSpot", "mop": "CleanSpot",
                                     "broom": "CleanSpot", "hose": "CleanSpot", "blast": "CleanSpot",
                                     "drill": "DrillHole", "screw": "InstallScrew"}
#: The nouns the patterns without a step keyword start from ("a hole drilled", "the chips cleared away").
_PATTERN_NOUNS = frozenset({"hole", "holes", "screw", "screws", "chips", "dust", "debris", "dirt", "shavings", "mess",
                            "bits"})
#: Past forms of step keywords that do not end in "-ed" ("swept"): no imperative opens with them.
_IRREGULAR_PAST = frozenset({"swept", "bored", "got", "gotten", "blown"})
#: Words that may open an imperative ("and then please brush ...").
LEAD_WORDS = frozenset({"and", "then", "but", "please", "kindly", "also", "after", "that", "this", "next", "now",
                        "finally", "lastly", "first", "firstly", "afterwards", "so", "just", "step", "last",
                        "second", "third", "to", "begin", "start", "with", "by", "followed", "okay", "ok"})


#: The past and -ing forms of the tool verbs ("the surface gets brushed", "hosing it down"; not "brushes", a plural).
_TOOL_VERB_FORMS: dict[str, str] = {
    "brushed": "brush", "brushing": "brush", "vacuumed": "vacuum", "vacuuming": "vacuum", "hoovered": "hoover",
    "hoovering": "hoover", "mopped": "mop", "mopping": "mop", "hosed": "hose", "hosing": "hose", "blown": "blow",
    "blowing": "blow"}


@cache
def tool_verb_forms() -> dict[str, str]:
    """The tool names that are verbs of a step and their forms ("brush", "brushing", "brushed") -> their sub-goal."""
    return dict(TOOL_VERB_SUBGOAL) | {form: TOOL_VERB_SUBGOAL[verb] for form, verb in _TOOL_VERB_FORMS.items()}


@cache
def step_keywords() -> dict[str, str]:
    """Single-word step keywords (the lexicon's, but its nouns, the tool verbs and their forms) -> their sub-goal."""
    out = dict(tool_verb_forms())
    for sg in SUBGOALS:
        for expr in LEXICON.expressions("subgoal", sg):
            ws = words(expr)
            if len(ws) == 1 and ws[0] not in _NOUN_KEYWORDS:
                out.setdefault(ws[0], sg)
    return out


@cache
def _spot_words() -> tuple[str, ...]:
    return tuple(sorted({words(e)[-1] for v in LEXICON.values("spot") for e in LEXICON.expressions("spot", v)}))


@dataclass(frozen=True)
class StepPattern:
    """One pattern of ``patterns/steps.json``."""

    name: str
    pattern: tuple[dict[str, Any], ...]
    anchor: str | None
    subgoal: str | None
    examples: tuple[tuple[str, str], ...]
    counterexamples: tuple[str, ...]


@cache
def nominals(path: Path = PATTERNS) -> dict[str, str]:
    """The step nouns of work-order style ("removal", "insertion") -> their sub-goal (``steps.json``)."""
    return dict(json.loads(path.read_text(encoding="utf-8")).get("nominals", {}))


@cache
def _step_words() -> dict[str, str]:
    """Every word a pattern's step may be: the step keywords and the step nouns, with their sub-goals."""
    return {**nominals(), **step_keywords()}


@cache
def _tool_words() -> tuple[str, ...]:
    return tuple(sorted({words(e)[-1] for v in LEXICON.values("tool") for e in LEXICON.expressions("tool", v)}))


@cache
def placeholders() -> dict[str, list[str]]:
    """The word lists the patterns' placeholders stand for: ``$STEP`` (the single-word sub-goal keywords and tool
    verbs), ``$STEP_BASE`` (those not past or -ing), ``$STEP_NOUN`` (-ing forms and step nouns), ``$LEAD`` (words
    that may open an imperative), ``$SPOT`` and ``$TOOL`` (the last word of each spot and tool name)."""
    base = sorted(w for w in step_keywords() if not w.endswith(("ed", "ing")) and w not in _IRREGULAR_PAST)
    nouns = sorted({w for w in step_keywords() if w.endswith("ing")} | set(nominals()))
    return {"$STEP": sorted(step_keywords()), "$STEP_BASE": base, "$STEP_NOUN": nouns, "$LEAD": sorted(LEAD_WORDS),
            "$SPOT": list(_spot_words()), "$TOOL": list(_tool_words())}


@cache
def load_patterns(path: Path = PATTERNS) -> tuple[StepPattern, ...]:
    data = json.loads(path.read_text(encoding="utf-8"))["patterns"]
    table = placeholders()
    return tuple(StepPattern(name=p["name"], pattern=tuple(expand(p["pattern"], table)), anchor=p.get("anchor"),
                             subgoal=p.get("subgoal"), examples=tuple(tuple(e) for e in p.get("examples", ())),
                             counterexamples=tuple(p.get("counterexamples", ()))) for p in data)


@cache
def _matcher() -> tuple[Any, Any]:
    from spacy.matcher import Matcher

    vocab = blank_english().vocab
    matcher = Matcher(vocab)
    for k, p in enumerate(load_patterns()):
        matcher.add(str(k), [list(p.pattern)])
    return vocab, matcher


def unit_doc(unit: Any, vocab: Any) -> Any:
    """A spaCy ``Doc`` of one parsed clause (its tokens' words, tags, lemmas and dependencies)."""
    from spacy.tokens import Doc

    toks = list(unit.tokens)
    doc = Doc(vocab, words=[t.text for t in toks], tags=[t.tag for t in toks], pos=[t.pos for t in toks],
              lemmas=[t.lemma for t in toks], deps=[t.dep for t in toks],
              heads=[t.head if 0 <= t.head < len(toks) else t.i for t in toks])
    _mark_mentions(doc)
    return doc


def _mark_mentions(doc: Any) -> None:
    """Set the ``NORM`` of the tokens of every tool and spot the lexicon finds to ``TOOL`` / ``SPOT``, so that a
    pattern can name "a tool" or "a spot" however it is worded ("the drilling machine", "bottom-right")."""
    kept = [t for t in doc if not t.is_punct]
    found = [t.text.lower() for t in kept]
    for category, norm in (("tool", "TOOL"), ("spot", "SPOT")):
        for m in LEXICON.find(category, found):
            for t in kept[m.start:m.end]:
                t.norm_ = norm
            for t in doc[kept[m.start].i:kept[m.end - 1].i + 1]:  # the hyphen of "bottom-right" too
                t.norm_ = norm


def _anchored(doc: Any, start: int, end: int, anchor: str | None) -> bool:
    first = next((t.i for t in doc if not t.is_punct), 0)
    last = next((t.i for t in reversed(doc) if not t.is_punct), len(doc) - 1)
    return (anchor not in ("start", "both") or start <= first) and (anchor not in ("end", "both") or end > last)


def matched_steps(units: Sequence[Any]) -> list[tuple[str, str]]:
    """``(sub-goal, pattern name)`` for every pattern match in the clause's units."""
    return [m for u in units for m in _unit_matches(u)]


def _unit_matches(unit: Any) -> tuple[tuple[str, str], ...]:
    """The matches in one parsed clause (memoised on its tokens, all they depend on: the planner's checks ask
    about a clause several times, and the same clause recurs in other instructions)."""
    return _token_matches(tuple(unit.tokens))


class _Clause(NamedTuple):
    """A clause as :func:`unit_doc` reads it: its tokens only."""

    tokens: tuple[Any, ...]


@lru_cache(maxsize=1 << 14)  # the report's held-out set and lab sets: about 6000 clauses
def _token_matches(tokens: tuple[Any, ...]) -> tuple[tuple[str, str], ...]:
    unit = _Clause(tokens)
    keywords = _step_words()
    if not any(t.text.lower() in keywords or t.text.lower() in _PATTERN_NOUNS for t in unit.tokens) and not \
            LEXICON.find("tool", [t.text.lower() for t in unit.tokens]):
        return ()  # every pattern needs a step keyword, one of these nouns or a tool
    vocab, matcher = _matcher()
    patterns = load_patterns()
    doc = unit_doc(unit, vocab)
    out: list[tuple[str, str]] = []
    for key, start, end in matcher(doc):
        p = patterns[int(vocab.strings[key])]
        if not _anchored(doc, start, end, p.anchor):
            continue
        if p.subgoal == "by tool":  # a tool standing for its step ("sweeper on the bottom right")
            sub = _tool_subgoal(doc[start:end])
        else:
            sub = p.subgoal or next((keywords[t.lower_] for t in doc[start:end] if t.lower_ in keywords), None)
        if sub is not None:
            out.append((sub, p.name))
    return tuple(out)



def _tool_subgoal(span: Any) -> str | None:
    """The sub-goal of the one tool a span names (the step that tool is for), else None."""
    tools = {m.value for m in LEXICON.find("tool", [t.text.lower() for t in span if t.norm_ == "TOOL"])}
    subs = {sg for sg in SUBGOALS for tool in tools if tool in TOOLS_FOR[sg]}
    return subs.pop() if len(subs) == 1 else None


def pattern_step(text: str, units: Sequence[Any], vetoed: Callable[[str, str, Sequence[Any]], bool] | None = None,
                 ) -> str | None:
    """The step a clause names by a pattern (one sub-goal only), unless ``vetoed(text, subgoal, units)``
    (the planner's negation and distractor checks); None when there is none."""
    found = {sub for sub, _ in matched_steps(units)}
    if len(found) != 1:
        return None
    sub = found.pop()
    return None if vetoed is not None and vetoed(text, sub, units) else sub


__all__ = ["LEAD_WORDS", "PATTERNS", "TOOL_VERB_SUBGOAL", "StepPattern", "load_patterns", "matched_steps", "nominals",
           "pattern_step", "step_keywords", "tool_verb_forms", "unit_doc"]
