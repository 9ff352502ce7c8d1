"""Issue 16's exact shortcuts: each gives what the work it saves would have given.

- the report's bootstrap counts a resample's cells with weighted sums of per-instruction columns
  (:class:`exeplan.evaluation.tables._Evidence`): the same nested dicts as the metrics' loops over the
  drawn instructions (here against those loops written out as they were);
- memoised clause checks (:mod:`exeplan.planning.memo`), ``Lexicon.find`` and ``solve_ik`` return what a
  fresh call returns, and a caller changing an answer does not change the memo;
- the simulate stage runs a plan that equals another but for its id once (``tests/test_reproduce_simulate_stage.py``
  checks the bytes for one and two processes).
"""

from __future__ import annotations

import numpy as np
import pytest
from sim_plans import plan, step

from exeplan.evaluation.evaluate import Gold
from exeplan.evaluation.tables import _Evidence
from exeplan.pipeline.config import PLANNED
from exeplan.vocabulary import FORMULAS, LEXICON, SUBGOALS, TASKS, formulas_of
from exeplan.world import World


def _loop_detection(gold: list[list[str]], pred: list[tuple[str, ...]]) -> dict:
    """Table 3 as ``metrics.formula_detection`` computed it before the counts (the reference)."""
    gs, ps = [set(g) for g in gold], [set(p) for p in pred]
    table: dict = {}
    for f in FORMULAS:
        ng, npred = sum(f in g for g in gs), sum(f in p for p in ps)
        if ng == 0 and npred == 0:
            continue
        hit = sum(f in g and f in p for g, p in zip(gs, ps, strict=True))
        table[f] = {"precision": hit / npred if npred else None, "recall": hit / ng if ng else None}
    table["Average"] = {k: float(np.mean(v)) if (v := [x[k] for x in table.values() if x[k] is not None]) else 0.0
                        for k in ("precision", "recall")}
    return table


def _loop_identification(gold: list[str], pred: list[str | None]) -> dict:
    table: dict = {}
    for t in TASKS:
        c = sum(g == t and p == t for g, p in zip(gold, pred, strict=True))
        npred, ng = sum(p == t for p in pred), sum(g == t for g in gold)
        table[t] = {"precision": c / npred if npred else 0.0, "recall": c / ng if ng else 0.0}
    table["Average"] = {k: float(np.mean([table[t][k] for t in TASKS])) for k in ("precision", "recall")}
    return table


def _loop_mes(golds: list[Gold], plans: list) -> dict:
    table: dict = {}
    for t in TASKS:
        pairs = [(g, p) for g, p in zip(golds, plans, strict=True) if g.task == t]
        hit = sum(len(g.mes & {tuple(x) for x in p.mentioned_mes}) for g, p in pairs)
        npred = sum(len({tuple(x) for x in p.mentioned_mes}) for _, p in pairs)
        ng = sum(len(g.mes) for g, _ in pairs)
        ex = sum(bool(p.executable) for _, p in pairs)
        table[t] = {"mes_precision": hit / npred if npred else 0.0, "mes_recall": hit / ng if ng else 0.0,
                    "executable_proportion": ex / len(pairs) if pairs else 0.0}
    keys = ("mes_precision", "mes_recall", "executable_proportion")
    table["Average"] = {k: float(np.mean([table[t][k] for t in TASKS])) for k in keys}
    return table


def _random_evidence(rng: np.random.Generator, n: int) -> _Evidence:
    from dataclasses import replace

    def subgoals() -> tuple[str, ...]:
        return tuple(rng.choice(SUBGOALS, size=int(rng.integers(0, 4))))

    def mes() -> frozenset[tuple[str, str, str]]:
        return frozenset((str(rng.choice(SUBGOALS)), "loc", str(rng.choice(["center", "upper-right"])))
                         for _ in range(int(rng.integers(0, 3))))

    golds = [Gold(f"g{i}", "text", World(), str(rng.choice(TASKS)), subgoals(), mes(), {}) for i in range(n)]
    detected = {(clf, space): [tuple(formulas_of(subgoals())) for _ in range(n)]
                for clf in ("SVM", "NB") for space in ("TC", "nonTC")}
    plans = {}
    for m in PLANNED:
        rows = []
        for i in range(n):
            p = plan(str(rng.choice(TASKS)), [step("CleanSpot", "center")], pid=f"{m}{i}")
            rows.append(replace(p, task=None if rng.random() < 0.1 else p.task, executable=bool(rng.random() < 0.7),
                                mentioned_mes=tuple(sorted(mes()))))
        plans[m] = rows
    tasks = [None if rng.random() < 0.2 else str(rng.choice(TASKS)) for _ in range(n)]
    return _Evidence(golds, detected, detected, plans, {}, tasks, [None] * n)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_bootstrap_counts_give_the_tables_of_the_loops_over_the_drawn_instructions(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 25
    ev = _random_evidence(rng, n)
    draws = [np.arange(n), *(rng.integers(0, n, size=n) for _ in range(40)), np.delete(np.arange(n), 3)]
    for idx in draws:
        golds = [ev.golds[i] for i in idx]
        got = ev.tables(idx)
        for (clf, space), det in ev.detected.items():
            want = _loop_detection([g.formulas for g in golds], [det[i] for i in idx])
            assert repr(got["table3"][clf][space]) == repr(want)  # the same keys, order, None and floats
        for m in PLANNED:
            plans = [ev.plans[m][i] for i in idx]
            assert repr(got["table4"][m]) == repr(_loop_identification([g.task for g in golds],
                                                                       [p.task for p in plans]))
            assert repr(got["table5"][m]) == repr(_loop_mes(golds, plans))
            assert got["executability"][m] == float(np.mean([p.executable for p in plans]))
        beyond = ev.beyond(idx)
        assert repr(beyond["gold_formulas"]) == repr(_loop_identification(
            [g.task for g in golds], [ev.gold_formula_tasks[i] for i in idx])["Average"])
        for (clf, space), det in ev.unchecked.items():
            want = _loop_detection([g.formulas for g in golds], [det[i] for i in idx])["Average"]
            assert repr(beyond["table3_without_checks"][f"{clf} {space}"]) == repr(want)


def test_memoised_checks_answer_as_a_fresh_call_and_key_lists_as_tuples() -> None:
    from exeplan.planning.memo import memoised

    calls: list[tuple] = []

    @memoised
    def check(text: str, units: list[int]) -> str:
        calls.append((text, units))
        return f"{text}:{len(units)}"

    assert check("a", [1, 2]) == check("a", [1, 2]) == "a:2"
    assert check("a", [1]) == "a:1"
    assert calls == [("a", (1, 2)), ("a", (1,))]  # one call per distinct question; the list came as a tuple


def test_lexicon_find_memo_returns_a_new_list_each_time() -> None:
    first = LEXICON.find("tool", "wipe it with the cloth then use the driller")
    first.clear()  # a caller's change to its list
    again = LEXICON.find("tool", "wipe it with the cloth then use the driller")
    assert [m.value for m in again] == ["cloth", "driller"]
    assert LEXICON.find("tool", ["the", "cloth"]) == LEXICON._find("tool", ["the", "cloth"])


def test_ik_memo_gives_the_fresh_solution_and_keeps_it_from_callers() -> None:
    from exeplan.simulation import control
    from exeplan.simulation.workcell import REST_Q, down_quat

    pos, quat = np.array([0.55, 0.05, 1.0]), down_quat(0.3)
    fresh = control._solve_ik(pos, quat, None, 80, 0.03, REST_Q)
    a = control.solve_ik(pos, quat)
    a.q[:] = 0.0  # a caller's change to its array
    b = control.solve_ik(pos, quat)
    assert np.array_equal(b.q, fresh.q) and (b.pos_err, b.rot_err) == (fresh.pos_err, fresh.rot_err)
    other = control.solve_ik(pos, quat, fresh.q)  # another starting point is another question
    assert np.array_equal(other.q, control._solve_ik(pos, quat, fresh.q, 80, 0.03, REST_Q).q)


def _scanning_find(category: str, toks: list[str]) -> list:
    """``Lexicon._find`` as it scanned every position for each phrase (the reference)."""
    from exeplan.vocabulary import Mention, composed_spots

    taken = [False] * len(toks)
    found = []
    phrases, index = LEXICON._phrases[category], LEXICON._by_first[category]
    for phrase, value, expr in (phrases[r] for r in sorted({r for w in set(toks) for r in index.get(w, ())})):
        n = len(phrase)
        for i in range(len(toks) - n + 1):
            if toks[i] == phrase[0] and tuple(toks[i:i + n]) == phrase and not any(taken[i:i + n]):
                taken[i:i + n] = [True] * n
                found.append(Mention(category, value, expr, i, i + n))
    if category == "spot":
        found.extend(composed_spots(toks, taken))
    return sorted(found, key=lambda m: m.start)


def test_lexicon_find_tries_phrases_where_their_first_word_is_and_finds_what_scanning_found() -> None:
    from exeplan.collection.volunteers import read_split
    from exeplan.vocabulary import words

    texts = [r["text"] for r in read_split("dev")]
    texts += ["the upper right upper right spot", "driller drilling machine drill", "bottom-right bottom right right"]
    for text in texts:
        toks = words(text)
        for category in LEXICON.categories:
            assert LEXICON._find(category, toks) == _scanning_find(category, toks), (category, text)


def test_fuzzy_mentions_are_the_one_fuzzy_matchers() -> None:
    from exeplan.planning.interpretation import _fuzzy_mentions
    from exeplan.planning.knowledge import PLANNING_LEXICON
    from exeplan.planning.spelling import closest, known_words
    from exeplan.vocabulary import SPOTS, TOOLS, words

    def reference(category: str, values: tuple, toks: list[str], taken: set[int]) -> list:  # the matcher, word by word
        table: dict[str, str] = {}
        for v in values:
            for e in LEXICON.expressions(category, v):
                ws = words(e)
                if len(ws) == 1 and ws[0].isalpha():
                    table.setdefault(ws[0], v)
        return [(i, table[c]) for i, w in enumerate(toks) if i not in taken and w not in known_words(PLANNING_LEXICON)
                and (c := closest(w, tuple(table))) is not None]

    toks = ["drill", "the", "bottem", "rigth", "centr", "midle", "screwdriverr", "clooth", "brushh", "clot"]
    for category, values in (("spot", SPOTS), ("tool", TOOLS)):
        for taken in (set(), {4}, {5, 7}):
            got = _fuzzy_mentions(category, values, toks, LEXICON, taken)
            assert got == reference(category, tuple(values), toks, taken) == _fuzzy_mentions(
                category, list(values), toks, LEXICON, taken)
    assert _fuzzy_mentions("spot", SPOTS, toks, LEXICON, set()) == [(4, "center"), (5, "center")]
    assert (9, "cloth") in _fuzzy_mentions("tool", TOOLS, toks, LEXICON, set())  # "clot": the dropped-letter rule


def test_one_fuzzy_matcher_serves_the_language_path() -> None:
    """Misspellings are read by one matcher (exeplan.planning.spelling.closest) everywhere: no other module of the
    language path compares strings by similarity of its own."""
    from pathlib import Path

    import exeplan.planning

    here = Path(exeplan.planning.__file__).parent
    users = sorted(p.name for p in here.glob("*.py") if "difflib" in p.read_text(encoding="utf-8"))
    assert users == ["spelling.py"]


def test_the_fuzzy_tables_go_with_their_lexicon() -> None:
    import gc

    from exeplan.planning.interpretation import _FUZZY_TABLES, _fuzzy_mentions
    from exeplan.vocabulary import SPOTS

    lexicon = LEXICON.extended({"spot": {"center": ["centrepoint"]}})
    assert _fuzzy_mentions("spot", SPOTS, ["centrpoint"], lexicon, set()) == [(0, "center")]
    assert _fuzzy_mentions("spot", SPOTS, ["centrpoint"], LEXICON, set()) == []  # the other lexicon's table
    n = len(_FUZZY_TABLES)
    del lexicon
    gc.collect()
    assert len(_FUZZY_TABLES) == n - 1  # not kept alive by the memo
