"""The task knowledge base learned from the MES-level crowd answers (paper section 4.1, Table 2).

For each sub-goal and MES type the knowledge base holds the canonical values workers gave and the
ways they expressed them, with counts. The planner fills missing MES from it (the most frequent
fitting value), and the lexicon's learned variants come from it (:meth:`KnowledgeBase.lexicon`:
the hand-written core of :data:`exeplan.vocabulary.LEXICON`, extended with the expressions workers
used that the core does not know, e.g. misspellings, found by close matching).

It is saved as ``WORKSPACE/models/knowledge.json``::

    {"format": "exeplan.knowledge/1", "n_answers": {"CleanSpot": {"tool": 812, ...}, ...},
     "values": {"CleanSpot": {"tool": {"brush": {"count": 301, "expressions": {"brush": 250, ...}}}}}}

Examples
--------
>>> kb = KnowledgeBase.from_answers([("CleanSpot", "tool", "use a brsuh"), ("CleanSpot", "tool", "brush"),
...                                  ("CleanSpot", "tool", "a rag"), ("DrillHole", "act", "put it, drill, go back")])
>>> kb.most_frequent("CleanSpot", "tool")
'brush'
>>> kb.most_frequent("CleanSpot", "tool", allowed=["rag", "cloth"])
'rag'
>>> kb.lexicon(min_count=1).find("tool", "take the brsuh")[0].value
'brush'
>>> kb.actions("DrillHole")
('place', 'drill', 'leave')
"""

from __future__ import annotations

import os
import re
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from exeplan.modelfiles import model_file, read_model_json
from exeplan.pipeline.artifacts import Artifacts
from exeplan.planning.requirements import requirement_mentions
from exeplan.vocabulary import (
    ACT_PRECON_EXPRESSIONS,
    ACTIONS_FOR,
    LEXICON,
    MES_TYPES,
    PRECONDITIONS_FOR,
    SUBGOALS,
    TOOLS_FOR,
    Lexicon,
    Mention,
    words,
)
from exeplan.workspace import Workspace, atomic_write_json

FORMAT = "exeplan.knowledge/1"

#: The lexicon category of each MES type whose values the core lexicon spells.
CATEGORY_OF_TYPE: Mapping[str, str] = {"loc": "spot", "tool": "tool", "req": "req", "act": "act",
                                       "precon": "precon"}


#: Lexicon of the act and precon categories (see :data:`exeplan.vocabulary.LEXICON` for the rest).
PLANNING_LEXICON: Lexicon = LEXICON.extended(ACT_PRECON_EXPRESSIONS)

#: Word sequence order of canonical values per sub-goal: act and precon lists are reported in this order.
_CANONICAL_ORDER: Mapping[str, Mapping[str, tuple[str, ...]]] = {
    sg: {"act": ACTIONS_FOR[sg], "precon": PRECONDITIONS_FOR[sg], "tool": TOOLS_FOR[sg]} for sg in SUBGOALS
}


def fitting_values(subgoal: str, mes_type: str) -> tuple[str, ...]:
    """The canonical values of ``mes_type`` that make sense for ``subgoal`` (DESIGN section 2)."""
    if mes_type == "loc":
        return PLANNING_LEXICON.values("spot")
    if mes_type == "req":
        return PLANNING_LEXICON.values("req")
    return _CANONICAL_ORDER[subgoal][mes_type]


_ANY_SPOT = re.compile(r"\b(?:any|all|each|every|one) (?:of )?(?:the )?(?:three |3 )?"
                       r"(?:spots|points|locations|places)\b")


def extract(subgoal: str, mes_type: str, text: str | Sequence[str],
            lexicon: Lexicon = PLANNING_LEXICON) -> list[Mention]:
    """Mentions in ``text`` of ``mes_type`` values that fit ``subgoal``, in text order, one per value.

    A location answer that names the board's spots as a set ("any of the three spots") gives all three.
    """
    cat = CATEGORY_OF_TYPE[mes_type]
    toks = words(text) if isinstance(text, str) else list(text)
    if mes_type == "loc" and _ANY_SPOT.search(" ".join(toks)) and not lexicon.find(cat, toks):
        return [Mention(cat, v, "any spot", 0, 0) for v in lexicon.values(cat)]
    allowed = set(fitting_values(subgoal, mes_type))
    seen: set[str] = set()
    out = []
    for m in requirement_mentions(toks, lexicon) if mes_type == "req" else lexicon.find(cat, toks):
        if m.value in allowed and m.value not in seen:
            seen.add(m.value)
            out.append(m)
    return out


def _fuzzy(subgoal: str, mes_type: str, toks: list[str], lexicon: Lexicon) -> list[Mention]:
    """Close matches (misspellings) of single-word expressions, for words no expression matched (the one fuzzy
    matcher, :func:`~exeplan.planning.spelling.closest`)."""
    from exeplan.planning.spelling import closest, known_words

    cat = CATEGORY_OF_TYPE[mes_type]
    table: dict[str, str] = {}
    for v in fitting_values(subgoal, mes_type):
        for e in lexicon.expressions(cat, v):
            ws = words(e)
            if len(ws) == 1 and ws[0].isalpha():
                table.setdefault(ws[0], v)
    names = tuple(table)
    known = known_words(PLANNING_LEXICON)
    out = []
    for i, w in enumerate(toks):
        # A word the lexicon knows is no misspelling ("drill" is a verb, not a typo of "driller").
        if w in table or w in known:
            continue
        close = closest(w, names)
        if close is not None:
            out.append(Mention(cat, table[close], w, i, i + 1))
    return out


_FILLER = frozenset({"use", "using", "a", "an", "the", "your", "my", "with", "take", "grab", "need", "you", "i",
                     "will", "would", "by", "of", "please", "it", "get", "pick", "up", "some", "any", "tool",
                     "to", "for", "this", "that", "and", "or", "just", "one", "is", "be", "should"})


def _new_tool_words(subgoal: str, toks: list[str], lexicon: Lexicon) -> list[Mention]:
    """A tool answer the lexicon does not know: learn its words when they can only mean one tool.

    - The sub-goal has a single tool (a drill's is the driller): the answer's noun phrase names it
      ("a hand drill", "the bit driver").
    - Else its words, joined, spell an expression ("dust pan" -> "dustpan"), or one is the short form
      of an expression's word ("shop vac" -> "vacuum").
    Phrases of one to three words without filler only; the knowledge base keeps counts, and only
    variants seen at least twice enter the lexicon (:meth:`KnowledgeBase.lexicon`).
    """
    core = [i for i, w in enumerate(toks) if w not in _FILLER]
    if not core or len(core) > 3 or core[-1] - core[0] + 1 != len(core):
        return []
    start, end = core[0], core[-1] + 1
    tools = TOOLS_FOR[subgoal]
    if len(tools) == 1:
        return [Mention("tool", tools[0], " ".join(toks[start:end]), start, end)]
    joined = "".join(toks[start:end])
    for v in tools:
        for e in lexicon.expressions("tool", v):
            ew = words(e)
            if "".join(ew) == joined or any(len(w) >= 3 and x.startswith(w) and x != w
                                            for w in toks[start:end] for x in ew if len(x) >= 5):
                return [Mention("tool", v, " ".join(toks[start:end]), start, end)]
    return []


def _subgoal_words() -> frozenset[str]:
    return frozenset(w for v in PLANNING_LEXICON.values("subgoal")
                     for e in PLANNING_LEXICON.expressions("subgoal", v) for w in [e] if " " not in e)


@dataclass(frozen=True, slots=True)
class KnowledgeBase:
    """Counts of canonical values and of their expressions, per sub-goal and MES type.

    ``values[subgoal][mes_type][value]`` is ``(count, {expression: count})``; ``n_answers`` counts the
    answers per sub-goal and type (the denominator of a value's share).
    """

    values: Mapping[str, Mapping[str, Mapping[str, tuple[int, Mapping[str, int]]]]] = field(default_factory=dict)
    n_answers: Mapping[str, Mapping[str, int]] = field(default_factory=dict)

    @classmethod
    def from_answers(cls, answers: Iterable[tuple[str, str, str]],
                     lexicon: Lexicon = PLANNING_LEXICON) -> KnowledgeBase:
        """Learn from ``(subgoal, mes_type, free text)`` answers of the MES-level HIT."""
        counts: dict[str, dict[str, Counter[str]]] = {}
        exprs: dict[str, dict[str, dict[str, Counter[str]]]] = {}
        n: dict[str, Counter[str]] = {}
        for subgoal, mes_type, text in answers:
            if subgoal not in SUBGOALS or mes_type not in MES_TYPES or not isinstance(text, str):
                continue
            toks = words(text)
            if not toks:
                continue
            n.setdefault(subgoal, Counter())[mes_type] += 1
            found = extract(subgoal, mes_type, toks, lexicon)
            if mes_type in ("tool", "loc", "req"):
                taken = {i for m in found for i in range(m.start, m.end)}
                found += [m for m in _fuzzy(subgoal, mes_type, toks, lexicon) if m.start not in taken]
            if mes_type == "tool" and not found:
                found = _new_tool_words(subgoal, toks, lexicon)
            for m in {m.value: m for m in found}.values():
                counts.setdefault(subgoal, {}).setdefault(mes_type, Counter())[m.value] += 1
                phrase = " ".join(toks[m.start:m.end])
                exprs.setdefault(subgoal, {}).setdefault(mes_type, {}).setdefault(m.value, Counter())[phrase] += 1
        values = {
            sg: {t: {v: (c, dict(exprs[sg][t][v].most_common())) for v, c in ctr.most_common()}
                 for t, ctr in by_type.items()}
            for sg, by_type in counts.items()
        }
        return cls(values=values, n_answers={sg: dict(c) for sg, c in n.items()})

    # -- queries ---------------------------------------------------------------------------------------
    def count(self, subgoal: str, mes_type: str, value: str) -> int:
        return self.values.get(subgoal, {}).get(mes_type, {}).get(value, (0, {}))[0]

    def share(self, subgoal: str, mes_type: str, value: str) -> float:
        """Share of the (sub-goal, type) answers that gave ``value``."""
        total = self.n_answers.get(subgoal, {}).get(mes_type, 0)
        return self.count(subgoal, mes_type, value) / total if total else 0.0

    def most_frequent(self, subgoal: str, mes_type: str, allowed: Iterable[str] | None = None) -> str | None:
        """The most frequent value (ties: canonical order), among ``allowed`` when given; else the first
        fitting value of DESIGN section 2 that is allowed (the hand-written prior)."""
        fit = fitting_values(subgoal, mes_type)
        ok = [v for v in fit if allowed is None or v in set(allowed)]
        if not ok:
            return None
        return max(ok, key=lambda v: (self.count(subgoal, mes_type, v), -ok.index(v)))

    def frequent(self, subgoal: str, mes_type: str, min_share: float = 0.5) -> tuple[str, ...]:
        """Values given by at least ``min_share`` of the answers, in canonical order."""
        return tuple(v for v in fitting_values(subgoal, mes_type) if self.share(subgoal, mes_type, v) >= min_share)

    def actions(self, subgoal: str) -> tuple[str, ...]:
        """The action sequence to fill: always the sub-goal's complete Table 2 sequence.

        Workers' answers often name only part of it ("drill and go back"), but a fragment cannot run
        (an install without "take screw" has no screw on the screwdriver), so the sequence the robot
        executes is the complete one, in canonical order; the answers' counts only rank values
        within it (see :func:`merge_actions`).
        """
        return merge_actions(subgoal, ())

    def lexicon(self, base: Lexicon = PLANNING_LEXICON, min_count: int = 2) -> Lexicon:
        """``base`` extended with the expressions workers used at least ``min_count`` times
        (:meth:`Lexicon.extended`)."""
        variants: dict[str, dict[str, list[str]]] = {}
        for by_type in self.values.values():
            for mes_type, by_value in by_type.items():
                cat = CATEGORY_OF_TYPE[mes_type]
                for value, (_, exprs) in by_value.items():
                    # A lone sub-goal keyword ("drill", "screw") names the step, not a tool or place;
                    # a variant seen once may be a slip.
                    keep = [e for e, c in exprs.items() if e not in _subgoal_words() and c >= min_count]
                    variants.setdefault(cat, {}).setdefault(value, []).extend(keep)
        return base.extended(variants)

    # -- persistence -------------------------------------------------------------------------------------
    def to_json(self) -> dict[str, Any]:
        return {"format": FORMAT,
                "n_answers": {sg: dict(v) for sg, v in self.n_answers.items()},
                "values": {sg: {t: {v: {"count": c, "expressions": dict(e)} for v, (c, e) in bv.items()}
                                for t, bv in bt.items()} for sg, bt in self.values.items()}}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> KnowledgeBase:
        if data.get("format") != FORMAT:
            raise ValueError(f"not a knowledge base file (format {data.get('format')!r})")
        values = {sg: {t: {v: (int(d["count"]), dict(d["expressions"])) for v, d in bv.items()}
                       for t, bv in bt.items()} for sg, bt in data["values"].items()}
        return cls(values=values, n_answers={sg: dict(v) for sg, v in data["n_answers"].items()})

    def save(self, path: str | os.PathLike[str]) -> Path:
        return atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> KnowledgeBase:
        """The knowledge base stored at ``path``; :class:`~exeplan.modelfiles.ModelError`, naming the file,
        if it is unreadable, truncated, of another format or holds a count that is not a whole number >= 0."""
        data = read_model_json(path)
        with model_file(path):
            kb = cls.from_json(data)
            check_counts(kb)
        return kb


def check_counts(kb: KnowledgeBase) -> None:
    """Raise ``ValueError`` unless every count of ``kb`` is a whole number >= 0 (the shares divide by them)."""
    for sg, by_type in kb.n_answers.items():
        for mes_type, n in by_type.items():
            if not isinstance(n, int) or isinstance(n, bool) or n < 0:
                raise ValueError(f"n_answers[{sg!r}][{mes_type!r}] is {n!r}, not a whole number >= 0")
    for sg, by_type in kb.values.items():
        for mes_type, by_value in by_type.items():
            for value, (count, expressions) in by_value.items():
                if count < 0 or any(not isinstance(c, int) or c < 0 for c in expressions.values()):
                    raise ValueError(f"values[{sg!r}][{mes_type!r}][{value!r}] has a count below 0 or not whole")


def merge_actions(subgoal: str, stated: Sequence[str]) -> tuple[str, ...]:
    """The complete canonical action sequence of ``subgoal`` with what the text ``stated`` merged in.

    The canonical sequence (:data:`exeplan.vocabulary.ACTIONS_FOR`) is the only one that executes;
    stated actions that fit the sub-goal are already in it, so merging keeps its order, and a stated
    action that is not canonical for the sub-goal is ignored (the MES never carries a fragment or a
    foreign action).

    >>> merge_actions("InstallScrew", ("install",))
    ('take screw', 'place', 'install', 'leave')
    >>> merge_actions("DrillHole", ("leave", "drill"))
    ('place', 'drill', 'leave')
    """
    # Every fitting stated action is a member of the canonical sequence, so the merge is that sequence;
    # ``stated`` is taken so that callers say what they merge, and the result never depends on a fragment.
    return tuple(ACTIONS_FOR[subgoal])


def knowledge_path(workspace: Workspace) -> Path:
    """``WORKSPACE/models/knowledge.json`` (:meth:`Artifacts.knowledge`)."""
    return Artifacts(workspace).knowledge()


def read_mes_answers(workspace: Workspace) -> list[tuple[str, str, str]]:
    """The MES-level answers as ``(subgoal, mes_type, text)``: the store's table if there is one (without
    the assignments quality control flagged), else the simulated crowd's ``mes_batch_*.csv`` files."""
    import pandas as pd

    from exeplan.collection.store import CorpusStore

    table = CorpusStore(workspace).path("mes_answers")  # through the store's version pointer
    if table.exists():
        from exeplan.annotation.data import flagged_assignments

        df = pd.read_parquet(table, columns=["assignment_id", "subgoal", "mes_type", "text"])
        # Answers quality control rejected (spam, copied prompts) teach nothing.
        df = df[~df["assignment_id"].astype(str).isin(flagged_assignments(workspace))]
        return [(str(a), str(b), str(c)) for a, b, c in df[["subgoal", "mes_type", "text"]].itertuples(index=False)
                if isinstance(c, str)]
    rows: list[tuple[str, str, str]] = []
    for csv in sorted((workspace.root / "crowd").glob("mes_batch_*.csv")):
        df = pd.read_csv(csv, dtype=str, keep_default_na=False)
        for _, r in df.iterrows():
            sg = r.get("Input.subgoal", "")
            for t in MES_TYPES:
                text = r.get(f"Answer.{t}", "")
                if text:
                    rows.append((sg, t, text))
    return rows
