"""Where a clause break goes in a text typed or dictated without punctuation, learned from the simulated crowd.

A speech recognizer (or a hurried texter) writes "upper right clean it drill it screw it in": the parser and
the clause cutter need the breaks a reader hears. :class:`ClauseBreakModel` learns them from the crowd's gold
clause units: each generated instruction is lower-cased and stripped of its punctuation, and the first token
of every unit after the first is a break (a comma; optionally a period if the unit opens a new sentence). A
linear SVM over the token, its neighbours, the bigrams around the gap and word classes (step verbs in
base form, spot and tool words) then decides, token by token, whether a new clause starts there.

The planner's model is trained lazily (about a second) from a crowd generated with a fixed seed
(:func:`crowd_model`): the same model in every process, and no model file to keep.

Examples
--------
>>> model = ClauseBreakModel().fit([[["clean the center", "then drill it"]], [["drill it"], ["thanks"]]] * 3)
>>> model.breaks("clean the center then drill it")
'clean the center, then drill it'
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import numpy as np

#: What the model predicts for a token: no break, a new clause (comma), a new sentence (period).
NONE, COMMA, PERIOD = "", ",", "."
#: The crowd the planner's model is learned from (styled writers included: speech, terse, non-native).
CROWD_SEED, CROWD_WORKERS, CROWD_STYLES = 20261218, 300, 0.4

#: An instruction for :meth:`ClauseBreakModel.fit`: its sentences, each a sequence of clause-unit texts.
Instruction = Sequence[Sequence[str]]


@cache
def _word_classes() -> dict[str, frozenset[str]]:
    from exeplan.planning.step_patterns import placeholders

    table = placeholders()
    return {"step": frozenset(table["$STEP_BASE"]), "spot": frozenset(table["$SPOT"]),
            "tool": frozenset(table["$TOOL"])}


@cache
def _tokenizer() -> Any:
    from exeplan.planning.word_patterns import blank_english

    return blank_english().tokenizer  # the normaliser's tokens (it imports this module: no import of it here)


def _words(text: str) -> list[Any]:
    """The spaCy tokens of ``text`` that are words (marks and white space are the writer's breaks, no words)."""
    return [t for t in _tokenizer()(text) if not (t.is_punct or t.is_space)]


def _int32(x: Any) -> Any:
    """A CSR matrix with 32-bit indices (DictVectorizer writes 64-bit ones; liblinear takes only 32-bit)."""
    x = x.tocsr()
    x.indices, x.indptr = x.indices.astype(np.int32), x.indptr.astype(np.int32)
    return x


def instruction_examples(instruction: Instruction) -> tuple[list[str], list[str]]:
    """The lower-cased words of an instruction's units and each word's label (:data:`NONE`, :data:`COMMA`
    for the first word of a unit, :data:`PERIOD` for the first word of a sentence; the first word: none)."""
    words: list[str] = []
    labels: list[str] = []
    for si, sentence in enumerate(instruction):
        for ui, unit in enumerate(sentence):
            toks = [t.text.lower() for t in _words(unit)]
            if not toks:
                continue
            labels.append(NONE if not words else PERIOD if ui == 0 and si > 0 else COMMA)
            labels.extend([NONE] * (len(toks) - 1))
            words.extend(toks)
    return words, labels


class ClauseBreakModel:
    """Predicts, for each word of an unpunctuated text, whether a new clause (or sentence) starts there.

    Parameters
    ----------
    window : int
        Words either side of a gap the features read.
    C : float
        Inverse regularisation strength of the linear SVM.
    sentences : bool
        Learn periods (new sentences) apart from commas; if False (the default) every break is a comma. On
        the scratch sets the planner read periods worse: a period before "after you ..." or "first then ..."
        cuts a temporal cue off the step it orders.

    Attributes
    ----------
    vectoriser_ : sklearn.feature_extraction.DictVectorizer
        The feature names seen in training.
    classifier_ : sklearn.svm.LinearSVC
        The linear model over them (one-vs-rest over no break, comma, period).
    """

    def __init__(self, window: int = 2, C: float = 1.0, sentences: bool = False) -> None:
        self.window = window
        self.C = C
        self.sentences = sentences

    def _features(self, words: Sequence[str]) -> list[dict[str, float]]:
        classes = _word_classes()
        pad = ["<s>"] * self.window + list(words) + ["</s>"] * self.window
        out: list[dict[str, float]] = []
        for i in range(len(words)):
            j = i + self.window  # the word after the gap, in ``pad``
            f: dict[str, float] = {"bias": 1.0}
            for k in range(-self.window, self.window + 1):
                w = pad[j + k]
                f[f"w[{k}]={w}"] = 1.0
                for name, words_of in classes.items():
                    if w in words_of:
                        f[f"{name}[{k}]"] = 1.0
            f[f"gap={pad[j - 1]}|{pad[j]}"] = 1.0
            f[f"before={pad[j - 2]}|{pad[j - 1]}"] = 1.0
            f[f"after={pad[j]}|{pad[j + 1]}"] = 1.0
            out.append(f)
        return out

    def fit(self, texts_units: Sequence[Instruction], y: None = None) -> ClauseBreakModel:
        """Learn from instructions given as their sentences' clause units (see :func:`instruction_examples`).

        Parameters
        ----------
        texts_units : sequence of Instruction
            Each instruction's sentences, each a sequence of its clause units' texts.
        y : None
            Unused (the labels are the units' boundaries).

        Returns
        -------
        ClauseBreakModel
            The fitted model.
        """
        from sklearn.feature_extraction import DictVectorizer
        from sklearn.svm import LinearSVC

        feats: list[dict[str, float]] = []
        labels: list[str] = []
        for instruction in texts_units:
            words, labs = instruction_examples(instruction)
            feats.extend(self._features(words))
            labels.extend(lab if self.sentences or lab == NONE else COMMA for lab in labs)
        if len(set(labels)) < 2:
            raise ValueError("need instructions with at least two clause units to learn breaks from")
        self.vectoriser_ = DictVectorizer(sort=True)
        x = _int32(self.vectoriser_.fit_transform(feats))
        # A fixed feature order and a fixed seed for liblinear's shuffling: the same weights in every run.
        self.classifier_ = LinearSVC(C=self.C, random_state=0).fit(x, np.asarray(labels))
        return self

    def predict(self, words: Sequence[Sequence[str]]) -> list[list[str]]:
        """The label of each word (:data:`NONE`, :data:`COMMA`, :data:`PERIOD`) of each lower-cased word list."""
        flat = [f for ws in words for f in self._features(ws)]
        if not flat:
            return [[] for _ in words]
        got = iter(self.classifier_.predict(_int32(self.vectoriser_.transform(flat))).tolist())
        return [[next(got) for _ in ws] for ws in words]

    def breaks(self, text: str) -> str:
        """``text`` with a mark put before every word the model says opens a clause, where the writer put none
        (no mark, no line break) already."""
        doc = _tokenizer()(text)
        word_idx = [t.i for t in _words(text)]
        if not word_idx:
            return text
        labels = dict(zip(word_idx, self.predict([[doc[i].text.lower() for i in word_idx]])[0], strict=True))
        out: list[str] = []
        for tok in doc:
            mark = labels.get(tok.i, NONE)
            if mark and tok.i > 0 and tok.i - 1 in labels and out:  # the token before is a word: no break yet
                out[-1] = out[-1].rstrip() + mark + " "
            out.append(tok.text_with_ws)
        return "".join(out).strip()

    __call__ = breaks


def crowd_instructions(seed: int = CROWD_SEED, workers: int = CROWD_WORKERS,
                       styles: float = CROWD_STYLES) -> list[list[list[str]]]:
    """The honest instructions of a generated crowd as their sentences' clause units (spam has no units)."""
    from exeplan.collection.crowd.simulate import generate_crowd

    corpus = generate_crowd(np.random.default_rng(seed), workers=workers, styles=styles)
    return [[[u.text for u in s.units] for s in row["sentences"]] for row in corpus.instructions
            if not row["is_spam"]]


@cache
def crowd_model(seed: int = CROWD_SEED, workers: int = CROWD_WORKERS, styles: float = CROWD_STYLES) -> ClauseBreakModel:
    """The planner's model: learned from :func:`crowd_instructions` (deterministic; one per process)."""
    return ClauseBreakModel().fit(crowd_instructions(seed, workers, styles))


__all__ = ["COMMA", "NONE", "PERIOD", "ClauseBreakModel", "crowd_instructions", "crowd_model",
           "instruction_examples"]
