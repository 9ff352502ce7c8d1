"""The task-centered (TC) and keyword-only (nonTC) feature spaces of the paper (section 3.1).

A unit (a clause, :class:`exeplan.annotation.parsing.Unit`) is projected onto named binary features
``"<feature>=<value>"``; :class:`UnitVectorizer` turns them into sparse vectors with scikit-learn's
``DictVectorizer``. Keywords are the lexicon's sub-goal expressions (``LEXICON`` category
``"subgoal"``); the *candidate* sub-goal of a keyword is the sub-goal its lexicon entry names.

Basic linguistic features (every token of the unit)
--------------------------------------------------
``w``
    word: the normalised word (lemma; keywords reduced to their base form), e.g. ``w=drill``.
``pos``
    Penn PoS tag, e.g. ``pos=VB``.
``wd``
    word dependency: ``<head word>+<dependent word>`` for each dependency inside the unit,
    e.g. ``wd=clean+dust``.
``posd``
    general PoS dependency: ``<label>(<head tag>+<dependent tag>)``, e.g. ``posd=dobj(VB+NN)``.

Task-related semantic features (around the unit's task keywords)
---------------------------------------------------------------
``KW``
    task-related keyword (normalised), e.g. ``KW=clean``; ``KWpos`` its tag (``KWpos=clean/VB``).
``preSubg`` / ``nextSubg``
    the keyword-candidate sub-goal (task name ``drill|clean|install``, or ``none``) of the previous /
    next unit of the same instruction. Candidates come from the lexicon, not from the classifier's
    predictions, so that a unit's features never depend on the classifier itself (no circularity).
``preN`` / ``nextN``
    the nearest noun before / after the main keyword in the unit (``none`` if there is none).
``preW`` / ``nextW``
    the word just before / after the main keyword (``BOS`` / ``EOS`` at the unit's edges).
``KWD``
    keyword dependency: ``<head>+<dependent>`` for each dependency that touches a keyword (function
    words excluded), e.g. ``KWD=clean+dust``, ``KWD=make+hole``; a copula hands the keyword on to its
    predicate: "the drill is missing" gives ``KWD=be+drill`` and ``KWD=miss+drill``.
``posD``
    the same dependencies as PoS patterns, e.g. ``posD=dobj(VB+NN)``, ``posD=nsubj(VBG+NN)``.
``NND``
    noun dependency: for each noun, its governor with prepositions collapsed,
    ``<governor>+<prep>+<noun>`` or ``<governor>+<noun>``, e.g. ``NND=tool+on+surface``,
    ``NND=install+drill``.
``context``
    task context: the nouns of the unit (``context=dust``, ``context=brush``) and the canonical tools
    it names (``context=tool:air hose``).
``KWtask``
    the task category of a keyword in the local database (the lexicon): ``KWtask=drill``,
    ``KWtask=drill/VB``; it carries what is learned from "drill" over to "perforate" or "bore".
``KWDtask``
    ``KWD`` with keywords replaced by their task, e.g. ``KWDtask=make+DRILL`` for "make a hole".
``KWmain``
    the task and role of the main keyword (the one closest to the clause root), e.g.
    ``KWmain=drill/verb``, ``KWmain=drill/nsubj`` ("the drill is missing").
``mood`` / ``polarity`` / ``KWverb``
    for units with a keyword: ``mood=question`` (ends with "?" or starts with a wh-word),
    ``polarity=negative`` (a negation anywhere: "no screw needed", "skip the drilling"),
    ``KWverb=none`` (no keyword is a verb: the task words are only mentioned).
``KWrole``
    what the keyword does in the clause: ``verb`` (a verb, the clause's predicate), ``object`` (the
    direct object of the predicate), ``subject`` (a grammatical subject: "the drill is missing"),
    ``oblique`` (inside a prepositional phrase), ``modifier``.
``KWneg``
    the keyword's verb is negated ("don't clean"): ``KWneg=clean``.
``KWmodal``
    a modal or first-person future on the keyword's verb ("I will install", "you should drill"):
    ``KWmodal=will``, ``KWmodal=i+will``.
``KWpast``
    the keyword's verb is in past tense / perfect ("I drilled", "have drilled"): ``KWpast=drill``.
``KWafter``
    the keyword is inside a temporal ``after/once/when/before/until`` phrase or clause, e.g.
    ``KWafter=after+drill`` for "after drilling" (a precondition, not a new step).
``KWsubj`` / ``KWctrl``
    the subject of the keyword's verb, e.g. ``KWsubj=i`` ("I will install a drill") or ``KWsubj=you``;
    through a control verb too: "I need to remove the tools" gives ``KWsubj=i`` and ``KWctrl=i+need``.

The keyword-only (nonTC) space of the paper's baseline has ``KW`` and ``KWpos`` only.

Examples
--------
>>> from exeplan.annotation.parsing import Parser
>>> units = list(Parser(progress=False).parse_instructions(
...     ["Drill a hole at the board center. Then clean the dust with the brush."])[0].units)
>>> f = tc_features(units[1], units, 1)
>>> [k for k in ("KW=clean", "KWD=clean+dust", "posD=dobj(VB+NN)", "preSubg=drill",
...              "context=dust", "context=brush") if k in f]
['KW=clean', 'KWD=clean+dust', 'posD=dobj(VB+NN)', 'preSubg=drill', 'context=dust', 'context=brush']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cache

import numpy as np
import scipy.sparse as sp
from sklearn import get_config
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.feature_extraction import DictVectorizer

from exeplan.annotation.parsing import Token, Unit, gc_paused
from exeplan.vocabulary import LEXICON, TASK_OF_SUBGOAL

#: Readable names of the feature types (the paper's Fig. 7 shows these).
FEATURE_NAMES: dict[str, str] = {
    "w": "keyword / word",
    "pos": "PoS",
    "wd": "word dependency",
    "posd": "general PoS dependency",
    "KW": "task-related keyword",
    "KWpos": "keyword PoS",
    "preSubg": "previous sub-goal",
    "nextSubg": "next sub-goal",
    "preN": "previous noun of the task entity",
    "nextN": "next noun of the task entity",
    "preW": "previous word",
    "nextW": "next word",
    "KWD": "keyword dependency",
    "posD": "keyword PoS dependency",
    "NND": "noun dependency",
    "context": "task context",
    "KWrole": "keyword role",
    "KWtask": "keyword's task (local database)",
    "KWDtask": "keyword dependency, task-abstracted",
    "KWmain": "main keyword's task and role",
    "mood": "sentence mood",
    "polarity": "negation in the unit",
    "KWverb": "keyword verb present",
    "KWneg": "negated keyword",
    "KWmodal": "keyword under a modal",
    "KWpast": "keyword in past tense",
    "KWafter": "keyword in a temporal phrase",
    "KWsubj": "subject of the keyword",
    "KWctrl": "subject and control verb of the keyword",
}

_FUNCTION_DEPS = frozenset({"det", "punct", "cc", "case", "aux", "auxpass", "mark", "prt", "intj"})
_TEMPORAL = frozenset({"after", "once", "when", "before", "until", "while", "as"})
_MODALS = frozenset({"will", "would", "shall", "should", "can", "could", "may", "might", "must", "'ll", "wo",
                     "ca", "gonna", "going"})
_NOUN_TAGS = ("NN", "NNS", "NNP", "NNPS")
_NEGATORS = frozenset({"not", "n't", "no", "never", "without", "skip", "nothing", "none"})


@cache
def _keyword_table() -> dict[tuple[str, ...], str]:
    """Keyword phrase (normalised words) -> candidate sub-goal."""
    from exeplan.annotation.parsing import normalise_word

    table: dict[tuple[str, ...], str] = {}
    for value in LEXICON.values("subgoal"):
        for expr in LEXICON.expressions("subgoal", value):
            key = tuple(normalise_word(w, w) for w in expr.lower().split())
            table.setdefault(key, value)
    return table


@cache
def _keyword_index() -> tuple[list[tuple[str, ...]], dict[str, list[int]]]:
    """The keyword phrases longest first, and first word -> their ranks (sorting and scanning every
    phrase on each call was a quarter of the parse stage's time)."""
    phrases = sorted(_keyword_table(), key=len, reverse=True)
    index: dict[str, list[int]] = {}
    for rank, phrase in enumerate(phrases):
        index.setdefault(phrase[0], []).append(rank)
    return phrases, index


def keyword_spans(unit: Unit) -> list[tuple[int, int, str]]:
    """Keyword matches in a unit: ``(first token, one past last, candidate sub-goal)``, longest first.

    Matching is on normalised words, so "drilling", "drilled" and "drill" are one keyword.
    """
    norms = [t.norm.lower() for t in unit.tokens]
    table = _keyword_table()
    phrases, index = _keyword_index()
    taken = [False] * len(norms)
    found = []
    # Only the phrases that start with a word of the unit, in the same longest-first order.
    for phrase in (phrases[r] for r in sorted({r for w in set(norms) for r in index.get(w, ())})):
        n = len(phrase)
        for i in range(len(norms) - n + 1):
            if norms[i] == phrase[0] and tuple(norms[i:i + n]) == phrase and not any(taken[i:i + n]):
                taken[i:i + n] = [True] * n
                found.append((i, i + n, table[phrase]))
    return sorted(found)


def _main_keyword(unit: Unit, spans: list[tuple[int, int, str]]) -> tuple[int, str] | None:
    """The keyword token closest to the unit's root in the tree (ties: the verb, then the first)."""
    if not spans:
        return None

    def depth(i: int) -> int:
        d = 0
        while unit.tokens[i].head != i and d < 50:
            i, d = unit.tokens[i].head, d + 1
        return d

    best = []
    for s, e, value in spans:
        for i in range(s, e):
            tok = unit.tokens[i]
            best.append((depth(i), 0 if tok.tag.startswith("VB") else 1, i, value))
    _, _, i, value = min(best)
    return i, value


def candidate_subgoal(unit: Unit) -> str | None:
    """The keyword-candidate sub-goal of a unit (its main keyword's lexicon sub-goal), or None.

    >>> from exeplan.annotation.parsing import Parser
    >>> u = Parser(progress=False).parse_instructions(["Then clean the dust."])[0].units[0]
    >>> candidate_subgoal(u)
    'CleanSpot'
    """
    m = _main_keyword(unit, keyword_spans(unit))
    return None if m is None else m[1]


def _task(subgoal: str | None) -> str:
    return "none" if subgoal is None else TASK_OF_SUBGOAL[subgoal]


def _children(unit: Unit) -> list[list[int]]:
    ch: list[list[int]] = [[] for _ in unit.tokens]
    for t in unit.tokens:
        if t.head != t.i:
            ch[t.head].append(t.i)
    return ch


def basic_features(unit: Unit) -> dict[str, float]:
    """``w``, ``pos``, ``wd``, ``posd`` of a unit (see the module docstring)."""
    f: dict[str, float] = {}
    toks = unit.tokens
    for t in toks:
        if t.dep == "punct":
            continue
        f[f"w={t.norm}"] = 1.0
        f[f"pos={t.tag}"] = 1.0
        if t.head != t.i:
            h = toks[t.head]
            f[f"wd={h.norm}+{t.norm}"] = 1.0
            f[f"posd={t.dep}({h.tag}+{t.tag})"] = 1.0
    return f


def _verb_of(unit: Unit, i: int) -> int:
    """The verb a keyword token belongs to: itself if a verb, else its nearest verbal ancestor."""
    toks = unit.tokens
    j, n = i, 0
    while not toks[j].tag.startswith("VB") and toks[j].head != j and n < 50:
        j, n = toks[j].head, n + 1
    return j


def keyword_features(unit: Unit, spans: list[tuple[int, int, str]]) -> dict[str, float]:
    """``KW``, ``KWpos``, ``KWD``, ``posD`` and the keyword modifiers (negation, modality, tense, ...)."""
    f: dict[str, float] = {}
    toks = unit.tokens
    ch = _children(unit)
    kw_tokens = [i for s, e, _ in spans for i in range(s, e)]
    task_of = {i: _task(sg) for s, e, sg in spans for i in range(s, e)}
    for s, e, sg in spans:
        phrase = " ".join(toks[i].norm for i in range(s, e))
        f[f"KW={phrase}"] = 1.0
        f[f"KWpos={phrase}/{toks[s].tag[:2]}"] = 1.0
        # The local database's category of the keyword: generalises over synonyms the seeds never used.
        f[f"KWtask={_task(sg)}"] = 1.0
        f[f"KWtask={_task(sg)}/{toks[s].tag[:2]}"] = 1.0
    for i in kw_tokens:
        _keyword_dependencies(f, toks, ch, i, task_of)
        role = _keyword_role(toks[i])
        f[f"KWrole={role}"] = 1.0
        f[f"KWrole={task_of[i]}/{role}"] = 1.0
        _verb_modifiers(f, unit, ch, i)
        _temporal_mark(f, toks, ch, i)
    if not kw_tokens:
        f["KW=none"] = 1.0
    return f


def _keyword_dependencies(f: dict[str, float], toks: Sequence[Token], ch: list[list[int]], i: int,
                          task_of: Mapping[int, str]) -> None:
    """``KWD``, ``KWDtask`` and ``posD``: the dependencies touching keyword ``i``, function words left out."""
    t = toks[i]

    def abstract(j: int) -> str:
        return task_of[j].upper() if j in task_of else toks[j].norm

    edges = [(t.head, i)] if t.head != i else []
    edges += [(i, c) for c in ch[i]]
    for h, d in edges:
        if toks[d].dep in _FUNCTION_DEPS or toks[h].dep == "punct":
            continue
        f[f"KWD={toks[h].norm}+{toks[d].norm}"] = 1.0
        f[f"KWDtask={abstract(h)}+{abstract(d)}"] = 1.0
        f[f"posD={toks[d].dep}({toks[h].tag}+{toks[d].tag})"] = 1.0
        if toks[h].norm == "be" and d == i:
            # A copula passes the keyword on to its predicate: "the drill is missing" -> miss+drill.
            for c in ch[h]:
                if toks[c].dep in ("acomp", "attr", "oprd"):
                    f[f"KWD={toks[c].norm}+{t.norm}"] = 1.0
                    f[f"posD={t.dep}({toks[c].tag}+{t.tag})"] = 1.0


def _keyword_role(t: Token) -> str:
    """The keyword's role in the clause: verb, object, subject, oblique or modifier."""
    if t.tag.startswith("VB"):
        return "verb"
    if t.dep in ("dobj", "obj"):
        return "object"
    if t.dep in ("nsubj", "nsubjpass"):
        return "subject"
    if t.dep == "pobj":
        return "oblique"
    return "modifier"


def _verb_modifiers(f: dict[str, float], unit: Unit, ch: list[list[int]], i: int) -> None:
    """Negation, modality, tense, subject of keyword ``i``: read off the verb the keyword belongs to."""
    toks = unit.tokens
    t = toks[i]
    v = _verb_of(unit, i)
    vt = toks[v]
    for c in ch[v]:
        ct = toks[c]
        if ct.dep == "neg" or ct.norm in ("not", "never", "n't"):
            f[f"KWneg={t.norm}"] = 1.0
        if ct.dep in ("aux", "auxpass") and (ct.tag == "MD" or ct.norm in _MODALS):
            f[f"KWmodal={ct.norm}"] = 1.0
            subj = [toks[s].norm for s in ch[v] if toks[s].dep in ("nsubj", "nsubjpass")]
            if subj:
                f[f"KWmodal={subj[0]}+{ct.norm}"] = 1.0
        if ct.dep in ("nsubj", "nsubjpass"):
            f[f"KWsubj={ct.norm}"] = 1.0
        if ct.dep == "aux" and ct.norm in ("have", "has", "had"):
            f[f"KWpast={t.norm}"] = 1.0
    if vt.dep == "xcomp" and vt.head != v:
        # "I need to remove the tools": the controlling verb's subject is the keyword's subject.
        ctrl = vt.head
        for c in ch[ctrl]:
            if toks[c].dep in ("nsubj", "nsubjpass"):
                f[f"KWsubj={toks[c].norm}"] = 1.0
                f[f"KWctrl={toks[c].norm}+{toks[ctrl].norm}"] = 1.0
    if vt.tag in ("VBD", "VBN") and v == i:
        f[f"KWpast={t.norm}"] = 1.0


def _temporal_mark(f: dict[str, float], toks: Sequence[Token], ch: list[list[int]], i: int) -> None:
    """``KWafter``: keyword ``i`` inside "after drilling" / "once you drill" (a temporal phrase or clause)."""
    t = toks[i]
    j, n = i, 0
    while n < 50:
        marks = [toks[c].norm for c in ch[j] if toks[c].dep in ("mark", "prep", "case")
                 and toks[c].norm in _TEMPORAL]
        if toks[j].norm in _TEMPORAL and toks[j].dep in ("prep", "mark"):
            marks.append(toks[j].norm)
        if marks:
            f[f"KWafter={marks[0]}+{t.norm}"] = 1.0
            break
        if toks[j].head == j or (toks[j].tag.startswith("VB") and j != i):
            break
        j, n = toks[j].head, n + 1


def _collapsed_governor(unit: Unit, i: int) -> str:
    """A noun's governor with a preposition folded in: ``tool+on`` for "surface" in "tools on the surface"."""
    toks = unit.tokens
    t = toks[i]
    if t.head == i:
        return "ROOT"
    h = toks[t.head]
    if h.dep == "prep" and h.head != h.i:
        return f"{toks[h.head].norm}+{h.norm}"
    return h.norm


def tc_features(unit: Unit, units: Sequence[Unit] | None = None, index: int | None = None) -> dict[str, float]:
    """All task-centered features of ``unit``; ``units``/``index`` place it in its instruction.

    Parameters
    ----------
    unit : Unit
    units : sequence of Unit, optional
        The instruction's units in order (for ``preSubg``/``nextSubg``); default: the unit alone.
    index : int, optional
        Position of ``unit`` in ``units``.
    """
    if units is None:
        units, index = [unit], 0
    elif index is None:
        index = list(units).index(unit)
    spans = keyword_spans(unit)
    prev_sg = candidate_subgoal(units[index - 1]) if index > 0 else None
    next_sg = candidate_subgoal(units[index + 1]) if index + 1 < len(units) else None
    return _tc_features(unit, spans, _main_keyword(unit, spans), prev_sg, next_sg)


def _tc_features(unit: Unit, spans: list[tuple[int, int, str]], main: tuple[int, str] | None,
                 prev_sg: str | None, next_sg: str | None) -> dict[str, float]:
    """:func:`tc_features` given the unit's keyword spans and main keyword and its neighbours' candidate
    sub-goals (:class:`UnitVectorizer` computes those once per unit, not once more per neighbour)."""
    toks = unit.tokens
    f = basic_features(unit)
    f.update(keyword_features(unit, spans))
    f[f"preSubg={_task(prev_sg)}"] = 1.0
    f[f"nextSubg={_task(next_sg)}"] = 1.0
    content = [t for t in toks if t.dep != "punct"]
    if main is not None:
        i = main[0]
        mt = toks[i]
        role = "verb" if mt.tag.startswith("VB") else ("root" if mt.head == mt.i else mt.dep)
        f[f"KWmain={_task(main[1])}/{role}"] = 1.0
        nouns_before = [t for t in toks[:i] if t.tag in _NOUN_TAGS]
        nouns_after = [t for t in toks[i + 1:] if t.tag in _NOUN_TAGS]
        f[f"preN={nouns_before[-1].norm if nouns_before else 'none'}"] = 1.0
        f[f"nextN={nouns_after[0].norm if nouns_after else 'none'}"] = 1.0
        pos_in_content = [k for k, t in enumerate(content) if t.i == i]
        if pos_in_content:
            k = pos_in_content[0]
            f[f"preW={content[k - 1].norm if k > 0 else 'BOS'}"] = 1.0
            f[f"nextW={content[k + 1].norm if k + 1 < len(content) else 'EOS'}"] = 1.0
    for t in toks:
        if t.tag in _NOUN_TAGS:
            f[f"context={t.norm}"] = 1.0
            if t.dep not in ("compound",):
                f[f"NND={_collapsed_governor(unit, t.i)}+{t.norm}"] = 1.0
    # Sentence mood and polarity around the keywords: questions and negated or absent entities
    # ("where did the screws go?", "no screw needed", "you can skip the drilling").
    if spans:
        if unit.text.rstrip().endswith("?") or (toks and toks[0].tag in ("WRB", "WP", "WDT")):
            f["mood=question"] = 1.0
        if any(t.norm in _NEGATORS or t.dep == "neg" for t in toks):
            f["polarity=negative"] = 1.0
        if not any(toks[i].tag.startswith("VB") for s, e, _ in spans for i in range(s, e)):
            f["KWverb=none"] = 1.0
    for m in LEXICON.find("tool", [t.text.lower() for t in toks]):
        f[f"context=tool:{m.value}"] = 1.0
    return f


def nontc_features(unit: Unit, units: Sequence[Unit] | None = None, index: int | None = None) -> dict[str, float]:
    """The keyword-only (nonTC) baseline: the unit's keywords and their PoS (``KW``, ``KWpos``)."""
    f: dict[str, float] = {}
    toks = unit.tokens
    spans = keyword_spans(unit)
    for s, e, _ in spans:
        phrase = " ".join(toks[i].norm for i in range(s, e))
        f[f"KW={phrase}"] = 1.0
        f[f"KWpos={phrase}/{toks[s].tag[:2]}"] = 1.0
    if not spans:
        f["KW=none"] = 1.0
    return f


FEATURE_SPACES = {"tc": tc_features, "nontc": nontc_features}


def with_context(units: Sequence[Unit]) -> list[tuple[Unit, list[Unit], int]]:
    """Each unit with its instruction's units (those of ``units`` sharing its ``instruction_id``,
    ordered by sentence and unit index) and its position among them."""
    groups: dict[str, list[Unit]] = {}
    for u in units:
        groups.setdefault(u.instruction_id, []).append(u)
    order = {iid: sorted(g, key=lambda u: (u.sentence_index, u.unit_index)) for iid, g in groups.items()}
    pos = {iid: {id(u): k for k, u in enumerate(g)} for iid, g in order.items()}
    return [(u, order[u.instruction_id], pos[u.instruction_id][id(u)]) for u in units]


class UnitVectorizer(BaseEstimator, TransformerMixin):
    """Sparse vectors of units in the TC or nonTC space (scikit-learn transformer).

    Input is a sequence of :class:`Unit`; the previous/next unit of a unit are the units of the same
    ``instruction_id`` in the input (ordered by sentence and unit index), so pass whole instructions.

    Parameters
    ----------
    features : {"tc", "nontc"}

    Attributes
    ----------
    vectorizer_ : DictVectorizer

    Examples
    --------
    >>> from exeplan.annotation.parsing import Parser
    >>> units = Parser(progress=False).parse_instructions(["Drill a hole."])[0].units
    >>> v = UnitVectorizer("nontc").fit(units)
    >>> list(v.get_feature_names_out())
    ['KW=drill', 'KW=hole', 'KWpos=drill/VB', 'KWpos=hole/NN']
    """

    def __init__(self, features: str = "tc") -> None:
        self.features = features

    def _dicts(self, items: Sequence[Unit]) -> list[dict[str, float]]:
        if self.features not in FEATURE_SPACES:
            raise ValueError(f"features must be one of {sorted(FEATURE_SPACES)}, not {self.features!r}")
        context = with_context(items)
        if self.features != "tc":
            fn = FEATURE_SPACES[self.features]
            return [fn(u, us, k) for u, us, k in context]
        # tc_features(u, us, k), with each unit's keyword spans and main keyword found once (tc_features
        # alone finds its neighbours' again for their candidate sub-goals).
        main: dict[int, tuple[list[tuple[int, int, str]], tuple[int, str] | None]] = {}
        for u, _, _ in context:
            if id(u) not in main:
                spans = keyword_spans(u)
                main[id(u)] = (spans, _main_keyword(u, spans))

        def candidate(u: Unit) -> str | None:
            m = main[id(u)][1]
            return None if m is None else m[1]

        out = []
        with gc_paused():
            for u, us, k in context:
                spans, m = main[id(u)]
                out.append(_tc_features(u, spans, m, candidate(us[k - 1]) if k > 0 else None,
                                        candidate(us[k + 1]) if k + 1 < len(us) else None))
        return out

    def fit(self, items: Sequence[Unit], y: object = None) -> UnitVectorizer:
        self.vectorizer_ = _fit_vectorizer(self._dicts(items))
        return self

    def fit_transform(self, items: Sequence[Unit], y: object = None, **fit_params: object) -> sp.csr_matrix:
        """``fit(items).transform(items)`` with the feature dicts computed once (they are most of the cost)."""
        dicts = self._dicts(items)
        self.vectorizer_ = _fit_vectorizer(dicts)
        return self._matrix(dicts)

    def transform(self, items: Sequence[Unit]) -> sp.csr_matrix:
        return self._matrix(self._dicts(items))

    def _matrix(self, dicts: list[dict[str, float]]) -> sp.csr_matrix:
        # ``DictVectorizer.transform`` of these dicts, without its per-value type dispatch: every value
        # of a feature dict is a float, so each key is its own feature name. Columns sorted per row, as
        # ``DictVectorizer`` leaves them; 32-bit indices, the only ones liblinear accepts.
        if not dicts:
            raise ValueError("Sample sequence X is empty.")
        vocab = self.vectorizer_.vocabulary_
        indptr = [0]
        indices: list[int] = []
        data: list[float] = []
        for d in dicts:
            row = {vocab[k]: v for k, v in d.items() if k in vocab}
            cols = sorted(row)
            indices.extend(cols)
            data.extend(map(row.__getitem__, cols))
            indptr.append(len(indices))
        X = sp.csr_matrix((np.array(data, dtype=np.float64), np.array(indices, dtype=np.int32),
                           np.array(indptr, dtype=np.int32)), shape=(len(dicts), len(vocab)))
        X.has_sorted_indices = True
        return sp.csr_array(X) if get_config().get("sparse_interface") == "sparray" else X

    def get_feature_names_out(self, input_features: object = None) -> np.ndarray:
        return self.vectorizer_.get_feature_names_out()


def _fit_vectorizer(dicts: list[dict[str, float]]) -> DictVectorizer:
    """``DictVectorizer(dtype=np.float64, sort=True).fit(dicts)`` for dicts whose values are all floats:
    the feature names are the sorted keys (what ``fit`` finds, without its per-value type dispatch)."""
    vectorizer = DictVectorizer(dtype=np.float64, sort=True)
    names = sorted(set().union(*dicts))
    vectorizer.feature_names_ = names
    vectorizer.vocabulary_ = {f: i for i, f in enumerate(names)}
    return vectorizer
