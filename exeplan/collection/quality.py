"""Worker quality control: small checks in the style of crowd-kit, a DataFrame in, a DataFrame out.

Each check takes the assignments (the store's ``assignments`` table, prepared by :func:`prepare`
with the answer ``text`` and the ``prompt`` the worker saw) and returns flags, one row per flagged
assignment: ``assignment_id, worker_id, flag, reason``. :class:`QualityControl` runs them all;
:class:`WorkerSummary` turns flags into a per-worker table and a spammer prediction.

Flags and what they mean:

=================  =========  ===================================================================
flag               severity   when
=================  =========  ===================================================================
``rushed``         reject     ``too_fast`` and ``low_approval`` together
``copied_prompt``  reject     the answer mostly repeats the question, title or description
``empty``          reject     no answer, or fewer than two words
``gibberish``      reject     few English-like or known words
``off_topic``      reject     names no sub-goal, spot or tool of the task lexicon (typos allowed)
``duplicate``      reject     the (nearly) same text as another worker's answer (TF-IDF cosine)
``oversized``      reject     longer than any instruction could be (a paste)
``too_fast``       warn       work time below ``ratio`` x the median of its batch
``low_approval``   warn       the worker's lifetime approval rate is below ``min_rate``
``html_markup``    warn       the answer contains HTML tags (stored as plain text)
=================  =========  ===================================================================

Only ``reject`` flags count as flagged work (review rejects them, the worker's flag rate counts
them). ``warn`` flags are for people to look at: each is weak evidence on its own (an honest, quick
worker; an honest worker with an old rejection), but work that is both far too fast and from a worker
with a poor record is ``rushed``.

Examples
--------
>>> import pandas as pd
>>> data = pd.DataFrame({
...     "assignment_id": ["A1", "A2", "A3", "A4"], "worker_id": ["W1", "W2", "W3", "W3"],
...     "batch_file": "b.csv", "work_time_s": [120, 100, 110, 9], "lifetime_approval_rate": 0.98,
...     "question_type": "plan", "prompt": "Please give your step-by-step instructions",
...     "text": ["First drill a hole at the center, then clean it with the brush.",
...              "Clean the upper right spot with a cloth, slowly.",
...              "Go to the bottom right corner and install the screw firmly.",
...              "sdkfj qwpoe zxmnv"]})
>>> flags = QualityControl().fit_predict(data)
>>> sorted(flags["flag"])
['gibberish', 'off_topic', 'too_fast']
>>> float(WorkerSummary().fit(data, flags).summary_.loc["W3", "flag_rate"])
0.5
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Final, Protocol

import numpy as np
import pandas as pd

from exeplan.collection.hits import question_text
from exeplan.collection.ingest import MAX_TEXT_CHARS, has_markup, plain_text
from exeplan.vocabulary import LEXICON, words

FLAG_COLUMNS: Final[tuple[str, ...]] = ("assignment_id", "worker_id", "flag", "reason")
REJECT_FLAGS: Final[frozenset[str]] = frozenset({"rushed", "copied_prompt", "empty", "gibberish",
                                                 "off_topic", "duplicate", "oversized"})
WARN_FLAGS: Final[frozenset[str]] = frozenset({"too_fast", "low_approval", "html_markup"})


def _no_flags() -> pd.DataFrame:
    return pd.DataFrame({c: pd.Series(dtype="string") for c in FLAG_COLUMNS})


def _flags(rows: pd.DataFrame, flag: str, reasons: Iterable[str]) -> pd.DataFrame:
    if rows.empty:
        return _no_flags()
    return pd.DataFrame({"assignment_id": rows["assignment_id"].to_numpy(),
                         "worker_id": rows["worker_id"].to_numpy(), "flag": flag,
                         "reason": list(reasons)}).astype("string")


class Check(Protocol):
    """A quality check: assignments in, flags out (``assignment_id, worker_id, flag, reason``)."""

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame: ...


# --- preparing the assignments ---------------------------------------------------------------------

def answer_text(answers: dict[str, str]) -> str:
    """All of one assignment's answer fields as one plain text (fields on their own lines)."""
    return "\n".join(plain_text(v) for v in answers.values() if isinstance(v, str) and v.strip())


def prepare(assignments: pd.DataFrame) -> pd.DataFrame:
    """The store's assignments with ``text`` (the plain answer), ``prompt`` and ``has_markup`` added.

    ``prompt`` is what the worker read: the HIT's title and description and the question with its
    inputs filled in.
    """
    data = assignments.copy()
    answers = [json.loads(a) for a in data["answers_json"]]
    inputs = [json.loads(i) for i in data["inputs_json"]]
    raws = [json.loads(r) for r in data["raw_json"]] if "raw_json" in data else [{}] * len(data)
    data["text"] = [answer_text(a) for a in answers]
    data["has_markup"] = [any(has_markup(v) for v in a.values() if isinstance(v, str)) for a in answers]
    data["prompt"] = [
        " ".join([str(t or ""), r.get("Description", ""), r.get("Keywords", ""), question_text(q, i)])
        for t, r, q, i in zip(data["title"], raws, data["question_type"], inputs, strict=True)]
    return data


# --- checks -----------------------------------------------------------------------------------------

@dataclass
class TooFast:
    """Flags work done in less than ``ratio`` x the median time of its group (by default its batch).

    Attributes
    ----------
    medians_ : pandas.Series
        The median work time of each group, after ``fit_predict``.
    """

    ratio: float = 0.25
    group_by: str = "batch_file"
    medians_: pd.Series = field(default_factory=lambda: pd.Series(dtype=float), repr=False)

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        if data.empty:
            return _no_flags()
        self.medians_ = data.groupby(self.group_by)["work_time_s"].median()
        median = data[self.group_by].map(self.medians_).astype(float)
        hit = data[data["work_time_s"].astype(float) < self.ratio * median]
        m = median[hit.index]
        return _flags(hit, "too_fast", (f"worked {t:.0f} s, under {self.ratio:g} x the batch median of "
                                        f"{mm:.0f} s" for t, mm in zip(hit["work_time_s"], m, strict=True)))


@dataclass(frozen=True)
class LowApproval:
    """Flags (as a warning) the work of workers whose lifetime approval rate is below ``min_rate``.

    A worker without reviewed work (``"0% (0/0)"``, stored as missing) is not flagged.
    """

    min_rate: float = 0.9

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        rate = data["lifetime_approval_rate"].astype(float)
        hit = data[rate < self.min_rate]
        return _flags(hit, "low_approval", (f"lifetime approval rate {r:.0%} is below {self.min_rate:.0%}"
                                            for r in hit["lifetime_approval_rate"]))


@dataclass
class Rushed:
    """Flags work that is both too fast (:class:`TooFast`) and from a worker with a low approval rate.

    Either signal alone is weak evidence; together they are the habit of spammers.
    """

    too_fast: TooFast = field(default_factory=TooFast)
    low_approval: LowApproval = field(default_factory=LowApproval)

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        fast = self.too_fast.fit_predict(data).set_index("assignment_id")
        low = self.low_approval.fit_predict(data).set_index("assignment_id")
        both = [a for a in fast.index if a in low.index]
        hit = data[data["assignment_id"].isin(both)]
        return _flags(hit, "rushed", (f"{fast.loc[a, 'reason']}; {low.loc[a, 'reason']}"
                                      for a in hit["assignment_id"]))


def _ngrams(toks: Sequence[str], n: int) -> set[tuple[str, ...]]:
    return {tuple(toks[i:i + n]) for i in range(len(toks) - n + 1)}


@dataclass(frozen=True)
class CopiedPrompt:
    """Flags answers that repeat what the worker was shown (question, title, description).

    Two ways to copy: the answer is a piece of the prompt, word for word, of at least
    ``min_span_words`` words (e.g. the task phrase "drill a hole at the center spot", which restates the
    task instead of instructing it); or at least ``min_coverage`` of the answer's word trigrams occur
    in the prompt and the answer takes over at least ``min_frame_words`` words of the prompt's frame
    (its words other than the task's own, e.g. "for instructing a robot to perform the task"), so that
    an instruction that merely uses the task's words ("Drill a hole at the center.") is no copy.
    """

    min_span_words: int = 7
    min_coverage: float = 0.8
    min_frame_words: int = 4

    def _copied(self, text: str, prompt: str) -> str | None:
        answer = words(text)
        if len(answer) < 3:
            return None
        shown = words(prompt)
        k = len(answer)
        if k >= self.min_span_words and any(shown[i:i + k] == answer for i in range(len(shown) - k + 1)):
            return f"the answer is {k} words of the question, word for word"
        grams = _ngrams(answer, 3)
        coverage = len(grams & _ngrams(shown, 3)) / len(grams)
        if coverage < self.min_coverage:
            return None
        task_words = {w for m in (*LEXICON.find("subgoal", answer), *LEXICON.find("spot", answer))
                      for w in answer[m.start:m.end]} | {"a", "the", "at", "spot"}
        frame = set(shown) - task_words
        if len(frame & set(answer)) < self.min_frame_words:
            return None
        return f"{coverage:.0%} of the answer's word trigrams repeat the question"

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        reasons = [self._copied(t[:MAX_TEXT_CHARS], p) for t, p in zip(data["text"], data["prompt"], strict=True)]
        mask = np.array([r is not None for r in reasons], dtype=bool)
        return _flags(data[mask], "copied_prompt", (r for r in reasons if r is not None))


# A small list of frequent English words (function words and everyday verbs and nouns); together with
# the task lexicon and the corpus's own shared vocabulary it is the "dictionary" of the gibberish check.
_COMMON_WORDS: Final = """
a about above after again against all almost along also always am an and another any are around as at
away back be because been before begin being below beside best better between both bottom but by can
carefully check come could corner correct do does done down during each edge either else end enough
even every everything exactly far few find finish finished first for from front get give go going good
got had has have he her here hers him his hold how i if in inside into is it its just keep know last
leave left less let like little long look lower make making many may me middle might more most move
much must my near need needed needs never new next no none nor not now of off on once one only onto
or other our out outside over own part place please point position possible pull push put quickly
ready really remember right robot same see set should side since small so some something spot start
step steps still stop straight such sure take taken than thank thanks that the their them then there
these they thing this those through time to too top towards turn two under until up upon upper us use
used using very wait want was way we well were what when where which while who why will with within
without would yes yet you your hole holes screw screws board area tool tools surface dust dirt arm
position corner clean dry wet hand hands make sure done again ok okay finally lastly second third
afterwards after once everything careful properly gently all way bit piece center centre right
task job work test best rest fine nice great hello idea dont know thing stuff whole hold home wide wire
tiny bold boat bags lunch glow flow core bone bare more must just count slow below blew grill dart
"""
_COMMON: Final = frozenset(_COMMON_WORDS.split())

_VOWELS: Final = frozenset("aeiouy")
_LONG_CONSONANT_RUN: Final = re.compile(r"[^aeiouy]{5,}")


def english_like(word: str) -> bool:
    """A cheap test for words that could be English: a plausible vowel share, no long consonant runs.

    >>> english_like("screwdriver"), english_like("sdkfj"), english_like("qwrtzp")
    (True, False, False)
    """
    if len(word) > 20 or not word.isalpha():
        return False
    if len(word) <= 2:
        return any(c in _VOWELS for c in word)
    share = sum(c in _VOWELS for c in word) / len(word)
    return 0.2 <= share <= 0.7 and not _LONG_CONSONANT_RUN.search(word)


@dataclass
class Gibberish:
    """Flags empty answers and answers with a low share of known or English-like words.

    A word counts 1 when it is known (the list of common English words, the task lexicon, or a word
    at least ``min_workers`` different workers used, learned in ``fit_predict``) and ``partial`` when
    it is only English-like (see :func:`english_like`); an answer scoring below ``min_score`` is
    gibberish. Otherwise, fewer than ``min_words`` words is ``empty``.

    Attributes
    ----------
    vocabulary_ : frozenset of str
        The known words after ``fit_predict``.
    """

    min_score: float = 0.5
    partial: float = 0.5
    min_workers: int = 5
    min_words: int = 2
    vocabulary_: frozenset[str] = field(default_factory=frozenset, repr=False)

    def _known(self, data: pd.DataFrame) -> frozenset[str]:
        lexicon = {w for cat in LEXICON.categories for v in LEXICON.values(cat)
                   for e in LEXICON.expressions(cat, v) for w in words(e)}
        seen: dict[str, set[str]] = {}
        for worker, text in zip(data["worker_id"], data["text"], strict=True):
            for w in set(words(text[:MAX_TEXT_CHARS])):
                seen.setdefault(w, set()).add(worker)
        shared = {w for w, ws in seen.items() if len(ws) >= self.min_workers and w.isalpha()}
        return frozenset(_COMMON | lexicon | shared)

    def score(self, text: str) -> tuple[float, int]:
        """(score, number of words) of one text."""
        toks = [w for w in words(text[:MAX_TEXT_CHARS]) if not w.isdigit()]
        if not toks:
            return 0.0, 0
        s = sum(1.0 if w in self.vocabulary_ else self.partial if english_like(w) else 0.0 for w in toks)
        return s / len(toks), len(toks)

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        self.vocabulary_ = self._known(data)
        scored = [self.score(t) for t in data["text"]]
        n_words = np.array([n for _, n in scored])
        score = np.array([s for s, _ in scored])
        # A lone made-up word ("sdfgqwer") is gibberish; a lone real one ("ok") is an empty answer.
        gib = (n_words > 0) & (score < self.min_score)
        empty = ~gib & (n_words < self.min_words)
        return pd.concat([
            _flags(data[empty], "empty", (f"the answer has {n} word(s)" for n in n_words[empty])),
            _flags(data[gib], "gibberish", (f"only {s:.0%} of its words are known or English-like"
                                            for s in score[gib])),
        ], ignore_index=True)


def _deletions(word: str) -> set[tuple[str, int]]:
    """The word with one letter deleted, with the position of the deleted letter."""
    return {(word[:i] + word[i + 1:], i) for i in range(len(word))}


@dataclass(frozen=True)
class _OneEdit:
    """Whether a word is at most one edit (insertion, deletion, substitution, swap of two neighbouring
    letters) away from a known word."""

    known: frozenset[str]
    shorter: frozenset[str]  # the known words with one letter deleted
    at: frozenset[tuple[str, int]]  # ... with the position (equal at equal positions: a substitution)

    @classmethod
    def of(cls, known: Iterable[str]) -> _OneEdit:
        known = frozenset(known)
        dels = {d for w in known for d in _deletions(w)}
        return cls(known, frozenset(d for d, _ in dels), frozenset(dels))

    def near(self, word: str) -> bool:
        if word in self.known or word in self.shorter:  # equal, or a letter missing
            return True
        if any(d in self.known or (d, i) in self.at for d, i in _deletions(word)):  # extra or wrong letter
            return True
        return any(word[:i] + word[i + 1] + word[i] + word[i + 2:] in self.known for i in range(len(word) - 1))


@dataclass
class OffTopic:
    """Flags answers that name nothing of the task: no sub-goal, spot or tool.

    Every instruction for drilling, cleaning or installing a screw names at least one of them
    (with the synonyms of :data:`~exeplan.vocabulary.LEXICON`); "do the task" or "very good hit" do not.
    A requirement alone ("please do it carefully") is not enough. Misspelt keywords ("cean", "holle",
    "hoel") count: an unknown word of ``min_fuzzy_len`` letters or more that is one edit (insertion,
    deletion, substitution or swap of neighbouring letters) away from a one-word keyword matches it.
    Empty answers are left to :class:`Gibberish`.
    """

    categories: tuple[str, ...] = ("subgoal", "spot", "tool")
    question_types: tuple[str, ...] = ("plan", "mes")
    min_fuzzy_len: int = 4
    _index: _OneEdit | None = field(default=None, repr=False)

    def on_topic(self, text: str) -> bool:
        """Whether ``text`` names a sub-goal, spot or tool (allowing one typo per keyword)."""
        toks = words(text[:MAX_TEXT_CHARS])
        if self._index is None:
            # Deletion sets instead of an edit distance per word pair: a set lookup per variant.
            # Only one-word keywords: a word of a phrase ("tool" of "drill tool") names nothing alone.
            single = (words(e) for c in self.categories for v in LEXICON.values(c)
                      for e in LEXICON.expressions(c, v))
            self._index = _OneEdit.of(ws[0] for ws in single
                                      if len(ws) == 1 and len(ws[0]) >= self.min_fuzzy_len and ws[0].isalpha())
        index = self._index
        if any(t in index.known for t in toks) or any(LEXICON.find(c, toks) for c in self.categories):
            return True
        # Only unknown words can be typos: "just" is one edit from "dust" but is a word of its own.
        return any(len(t) >= self.min_fuzzy_len and t not in _COMMON and index.near(t) for t in toks)

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        mask = np.array([q in self.question_types and bool(words(t)) and not self.on_topic(t)
                         for q, t in zip(data["question_type"], data["text"], strict=True)], dtype=bool)
        hit = data[mask]
        return _flags(hit, "off_topic", ("the answer names no step, spot or tool of the task"
                                         for _ in range(len(hit))))


@dataclass
class NearDuplicate:
    """Flags answers identical or nearly identical to another worker's answer to the same question type.

    Exact copies (the same words, ignoring case and punctuation) count from ``min_words_exact`` words
    on; near copies (TF-IDF cosine of word 1- and 2-grams at least ``threshold``, scikit-learn) from
    ``min_words_near`` words on, since short instructions differ in a word or two by nature: two
    honest workers may well write "Drill a hole in the middle with the driller." and "Make a hole in
    the middle with the driller." Both sides of a pair are flagged.
    """

    threshold: float = 0.9
    min_words_exact: int = 8
    min_words_near: int = 15
    chunk: int = 500

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        from sklearn.feature_extraction.text import TfidfVectorizer

        out = []
        for _, group in data.groupby("question_type", sort=True):
            toks = [words(t[:MAX_TEXT_CHARS]) for t in group["text"]]
            keep = np.array([len(w) >= self.min_words_exact for w in toks], dtype=bool)
            g = group[keep]
            if len(g) < 2:
                continue
            toks = [w for w, k in zip(toks, keep, strict=True) if k]
            long_enough = np.array([len(w) >= self.min_words_near for w in toks], dtype=bool)
            x = TfidfVectorizer(ngram_range=(1, 2), sublinear_tf=True).fit_transform([" ".join(w) for w in toks])
            workers = g["worker_id"].to_numpy()
            ids = g["assignment_id"].to_numpy()
            _, text_id = np.unique(np.array([" ".join(w) for w in toks], dtype=object), return_inverse=True)
            rows, cols, sims = [], [], []
            for start in range(0, x.shape[0], self.chunk):
                block = (x[start:start + self.chunk] @ x.T).tocoo()
                r, c, v = block.row + start, block.col, block.data
                exact = text_id[r] == text_id[c]
                near = (v >= self.threshold - 1e-9) & long_enough[r] & long_enough[c]
                keep_pair = (exact | near) & (workers[r] != workers[c])
                rows.append(r[keep_pair])
                cols.append(c[keep_pair])
                sims.append(np.where(exact[keep_pair], 1.0, v[keep_pair]))
            r, c, v = np.concatenate(rows), np.concatenate(cols), np.concatenate(sims)
            if len(r):
                # Per flagged answer, its closest partner (ties: the earliest one).
                order = np.lexsort((c, -v, r))
                r, c, v = r[order], c[order], v[order]
                first = np.r_[True, r[1:] != r[:-1]]
                r, c, v = r[first], c[first], v[first]
                same = text_id[r] == text_id[c]
                out.append(_flags(g.iloc[r], "duplicate", (
                    ("the same text as" if e else f"cosine {s:.2f} with")
                    + f" assignment {ids[j]} of worker {workers[j]}" for j, s, e in zip(c, v, same, strict=True))))
        return pd.concat(out, ignore_index=True) if out else _no_flags()


@dataclass(frozen=True)
class Oversized:
    """Flags answers with a field longer than ``max_chars`` (as plain text): the corpus leaves such a
    field out whole, never truncated (:func:`exeplan.collection.store.derive_tables`, same cap)."""

    max_chars: int = MAX_TEXT_CHARS

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        if "answers_json" in data:
            longest = [longest_field(a) for a in data["answers_json"]]
        else:
            longest = [("answer", len(t)) for t in data["text"]]
        over = [k > self.max_chars for _, k in longest]
        hit = data[over]
        return _flags(hit, "oversized", (f"the answer {f!r} has {k:,} characters; at most {self.max_chars:,} "
                                         "enter the corpus, so it is left out of the corpus tables"
                                         for (f, k), o in zip(longest, over, strict=True) if o))


def longest_field(answers_json: str) -> tuple[str, int]:
    """(name, length) of the longest answer field as plain text.

    >>> longest_field('{"loc": "the center", "tool": "a drill"}')
    ('loc', 10)
    """
    answers = json.loads(answers_json)
    sizes = [(k, len(plain_text(v))) for k, v in answers.items() if isinstance(v, str)]
    return max(sizes, key=lambda kv: kv[1], default=("", 0))


@dataclass(frozen=True)
class HtmlMarkup:
    """Flags (as a warning) answers with HTML tags; the corpus keeps their plain text."""

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        hit = data[data["has_markup"].astype(bool)] if "has_markup" in data else data.iloc[:0]
        return _flags(hit, "html_markup", ("the answer contains HTML tags; stored as plain text"
                                           for _ in range(len(hit))))


def default_checks(max_answer_chars: int = MAX_TEXT_CHARS) -> list[Check]:
    """The checks :class:`QualityControl` runs unless told otherwise (``max_answer_chars``: the cap of
    :class:`Oversized`, the same as the store's)."""
    return [TooFast(), LowApproval(), Rushed(), CopiedPrompt(), Gibberish(), OffTopic(), NearDuplicate(),
            Oversized(max_answer_chars), HtmlMarkup()]


@dataclass
class QualityControl:
    """Runs a list of checks and returns all their flags, in assignment order.

    Parameters
    ----------
    checks : list, optional
        Objects with ``fit_predict(data) -> flags``; :func:`default_checks` if not given.
    """

    checks: list[Check] = field(default_factory=default_checks)

    def fit_predict(self, data: pd.DataFrame) -> pd.DataFrame:
        if "text" not in data:
            data = prepare(data)
        data = data.reset_index(drop=True)
        if data.empty:
            return _no_flags()
        flags = pd.concat([c.fit_predict(data) for c in self.checks], ignore_index=True)
        if flags.empty:
            return _no_flags()
        order = {a: i for i, a in enumerate(data["assignment_id"])}
        flags = flags.assign(_o=flags["assignment_id"].map(order))
        return (flags.sort_values(["_o", "flag"], kind="stable").drop(columns="_o")
                .reset_index(drop=True).astype("string"))


@dataclass
class WorkerSummary:
    """Per-worker summary and spammer prediction from assignments and their flags.

    A worker's ``flag_rate`` is the share of their assignments with at least one rejecting flag;
    workers whose rate is at least ``spam_rate`` are predicted spammers.

    Attributes
    ----------
    summary_ : pandas.DataFrame
        Indexed by ``worker_id``: ``n_assignments, n_flagged, flag_rate, median_work_time_s,
        hourly_pay_usd`` (total reward over total work time) and ``is_spammer``.
    """

    spam_rate: float = 0.5
    summary_: pd.DataFrame = field(default_factory=pd.DataFrame, repr=False)

    def fit(self, data: pd.DataFrame, flags: pd.DataFrame) -> WorkerSummary:
        rejecting = set(flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"])
        d = data.assign(_flagged=data["assignment_id"].isin(rejecting),
                        _reward=data["reward_usd"].astype(float) if "reward_usd" in data else 0.0,
                        _time=data["work_time_s"].astype(float))
        g = d.groupby("worker_id", sort=True)
        s = pd.DataFrame({
            "n_assignments": g.size().astype("int64"),
            "n_flagged": g["_flagged"].sum().astype("int64"),
            "median_work_time_s": g["_time"].median().astype(float),
        })
        s["flag_rate"] = s["n_flagged"] / s["n_assignments"]
        total_time = g["_time"].sum()
        s["hourly_pay_usd"] = (g["_reward"].sum() / total_time.where(total_time > 0) * 3600).astype(float)
        s["is_spammer"] = s["flag_rate"] >= self.spam_rate
        self.summary_ = s[["n_assignments", "n_flagged", "flag_rate", "median_work_time_s", "hourly_pay_usd",
                           "is_spammer"]]
        return self

    def predict(self) -> pd.Series:
        """``is_spammer`` per worker."""
        return self.summary_["is_spammer"]


def spam_scores(predicted: pd.Series, gold: pd.Series) -> dict[str, float]:
    """Worker-level precision and recall of a spammer prediction against gold (both by worker_id).

    >>> spam_scores(pd.Series({"a": True, "b": True, "c": False}), pd.Series({"a": True, "b": False, "c": True}))
    {'precision': 0.5, 'recall': 0.5, 'n_workers': 3, 'n_spammers': 2}
    """
    both = pd.concat({"p": predicted.astype(bool), "g": gold.astype(bool)}, axis=1, join="inner")
    tp = int((both.p & both.g).sum())
    pp, gp = int(both.p.sum()), int(both.g.sum())
    return {"precision": tp / pp if pp else float("nan"), "recall": tp / gp if gp else float("nan"),
            "n_workers": len(both), "n_spammers": gp}
