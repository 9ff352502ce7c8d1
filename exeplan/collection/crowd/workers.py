"""The simulated crowd's population: workers with their own habits, about 5% of them spammers.

A worker's habits are drawn once and shape every answer the worker gives: how much they write, how
they split and order steps, which MES they state, which words they prefer, how polite and how
careless they are. Spammers answer every HIT the same bad way (a copied prompt, gibberish, a lazy
one-liner, or one generic sentence pasted everywhere), fast, and have low approval rates, so that
ordinary quality control can find them.

Examples
--------
>>> import numpy as np
>>> pop = sample_population(np.random.default_rng(1), 100)
>>> len(pop), sum(w.is_spammer for w in pop)
(100, 5)
>>> len({w.worker_id for w in pop})
100
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Final

import numpy as np

from exeplan.collection.crowd.ids import IdFactory
from exeplan.collection.crowd.phrasing import LOC_PREPOSITIONS, TOOL_WORDS, VERBS
from exeplan.collection.crowd.text import chance, pick
from exeplan.vocabulary import SUBGOALS, TOOLS_FOR

SPAM_KINDS: Final = ("copy", "gibberish", "lazy", "generic")
#: Share of spammers in the population.
SPAM_SHARE: Final = 0.05
#: List markers of workers who write one step per line ("1) Drill a hole."); no "1." (a period
#: followed by a space ends a sentence for the store's splitter, which would make "1." a sentence).
MARKERS: Final = ("{n}) ", "- ", "Step {n}: ", "* ", "{n}- ", "({n}) ")


@dataclass(frozen=True, slots=True)
class Habits:
    """How one worker writes. Probabilities are per opportunity (per step, per instruction)."""

    verbosity: float
    split: float  # a following step starts a new sentence
    pair_cue: float  # two consecutive steps in one sentence with a temporal cue ("after drilling, ...")
    reverse: float  # a pair cue mentions the later step first ("before you drill, wipe ...")
    order_words: float  # "First, ...", "Then ...", "Finally, ..."
    p_loc: float
    p_tool: float
    p_req: float
    p_coref: float  # a later step says "there" instead of naming the spot again
    typo: float
    polite: float
    greet: float
    close: float
    distract: float
    negate: float
    newline: bool  # one sentence per line
    marker: str | None  # list marker of newline writers
    lowercase: bool
    no_end_punct: bool
    tool_before: float  # "use the brush to sweep ..." rather than "sweep ... with the brush"
    loc_before: float  # "At the center, drill a hole"
    favourite_verb: dict[str, int] = field(default_factory=dict)
    favourite_clean_tool: str = "brush"
    favourite_prep: int = 0
    favourite_tool_word: dict[str, int] = field(default_factory=dict)
    loyalty: float = 0.6  # how often a favourite is used instead of a random choice
    spam: str | None = None
    median_seconds: float = 150.0
    approved: int = 50
    assignments_done: int = 52

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)


@dataclass(frozen=True, slots=True)
class Worker:
    """A crowd worker: an AMT WorkerId and habits."""

    worker_id: str
    habits: Habits

    @property
    def is_spammer(self) -> bool:
        return self.habits.spam is not None


def _beta(rng: np.random.Generator, a: float, b: float) -> float:
    return float(rng.beta(a, b))


def honest_habits(rng: np.random.Generator) -> Habits:
    """The habits of one honest worker."""
    verbosity = _beta(rng, 2.0, 3.0)
    newline = chance(rng, 0.08)
    total = int(rng.integers(20, 3000))
    # Most honest workers have high approval rates; a few have a history of rejections.
    rate = 1.0 - _beta(rng, 1.0, 40.0) if chance(rng, 0.93) else 0.88 + 0.08 * float(rng.random())
    approved = min(total, round(rate * total))
    # Honest workers take their time; a few are fast but still above spammers' times.
    median = max(45.0, float(np.exp(rng.normal(np.log(140.0), 0.45))))
    if chance(rng, 0.04):
        median = float(rng.uniform(45.0, 70.0))
    return Habits(
        verbosity=verbosity,
        split=_beta(rng, 2.0, 2.0),
        pair_cue=_beta(rng, 1.5, 4.0),
        reverse=_beta(rng, 1.5, 3.0),
        order_words=_beta(rng, 3.0, 2.0),
        p_loc=_beta(rng, 2.5, 2.0),
        p_tool=_beta(rng, 1.3, 2.8),
        p_req=_beta(rng, 1.0, 6.0),
        p_coref=_beta(rng, 2.0, 3.0),
        typo=_beta(rng, 1.0, 14.0) if chance(rng, 0.5) else 0.0,
        polite=_beta(rng, 1.2, 3.0),
        greet=_beta(rng, 1.0, 6.0) * (0.5 + verbosity),
        close=_beta(rng, 1.0, 5.0) * (0.5 + verbosity),
        distract=_beta(rng, 1.0, 8.0) * (0.5 + verbosity),
        negate=_beta(rng, 1.0, 12.0),
        newline=newline,
        marker=pick(rng, (*MARKERS, None, None)) if newline else None,
        lowercase=chance(rng, 0.07),
        no_end_punct=chance(rng, 0.12),
        tool_before=_beta(rng, 1.0, 4.0),
        loc_before=_beta(rng, 1.0, 4.0),
        favourite_verb={s: int(rng.integers(len(VERBS[s]))) for s in SUBGOALS},
        favourite_clean_tool=pick(rng, ("brush", "brush", "brush", "cloth", "rag", "air hose", "broom",
                                        "sweeper", "cloth")),
        favourite_prep=int(rng.integers(len(LOC_PREPOSITIONS))),
        favourite_tool_word={t: int(rng.integers(len(TOOL_WORDS[t]))) for s in SUBGOALS for t in TOOLS_FOR[s]},
        loyalty=_beta(rng, 4.0, 2.0),
        spam=None,
        median_seconds=median,
        approved=approved,
        assignments_done=total,
    )


def spammer_habits(rng: np.random.Generator) -> Habits:
    """The habits of one spammer: one bad kind of answer, fast, with a poor approval history."""
    base = honest_habits(rng)
    total = int(rng.integers(30, 900))
    rate = float(rng.uniform(0.45, 0.86))
    return Habits(**{
        **{f: getattr(base, f) for f in Habits.__dataclass_fields__},
        "spam": pick(rng, SPAM_KINDS),
        "median_seconds": float(rng.uniform(6.0, 28.0)),
        "approved": round(rate * total),
        "assignments_done": total,
        "typo": 0.0,
    })


def sample_population(rng: np.random.Generator, n: int, ids: IdFactory | None = None) -> list[Worker]:
    """``n`` workers, ``round(0.05 n)`` of them spammers, in a random order.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of workers.
    ids : IdFactory, optional
        Source of unique AMT-shaped WorkerIds (a new one from ``rng`` if not given).
    """
    ids = ids or IdFactory(rng)
    n_spam = round(SPAM_SHARE * n)
    spam_positions = set(rng.permutation(n)[:n_spam].tolist())
    out = []
    for i in range(n):
        habits = spammer_habits(rng) if i in spam_positions else honest_habits(rng)
        out.append(Worker(ids.worker_id(), habits))
    return out
