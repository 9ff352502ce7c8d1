"""The simulated crowd: sizes, gold consistency, variety, determinism (docs/CONTRACTS.md)."""

from __future__ import annotations

import collections
import json

import numpy as np
import pytest

from exeplan.collection.crowd import generate_crowd, generate_lab
from exeplan.collection.crowd.phrasing import KB_ONLY_TOOL_WORDS, TASK_PHRASES
from exeplan.collection.sentences import split_sentences
from exeplan.vocabulary import (
    ACTIONS_FOR,
    LABELS,
    LEXICON,
    MENTIONED_MES_TYPES,
    OTHER,
    PRECONDITIONS_FOR,
    REQUIREMENTS,
    SPOTS,
    TASKS,
    TOOLS_FOR,
)
from exeplan.world import World, apply, goal_holds, violations

LEX_CATEGORY = {"loc": "spot", "tool": "tool", "req": "req"}
#: The lexicon with the tool words the knowledge base learns from the MES-level answers.
KB_LEXICON = LEXICON.extended({"tool": KB_ONLY_TOOL_WORDS})


@pytest.fixture(scope="module")
def corpus():
    """The default-size crowd (800 workers, 2400 instructions), in memory; about a second."""
    return generate_crowd(np.random.default_rng(np.random.SeedSequence([7, 0])))


@pytest.fixture(scope="module")
def units_by(corpus):
    out = collections.defaultdict(list)
    for u in corpus.units:
        out[u["assignment_id"]].append(u)
    return out


def test_default_sizes(corpus):
    assert len(corpus.workers) == 800
    assert len(corpus.instructions) == 2400
    spammers = sum(w.is_spammer for w in corpus.workers)
    assert spammers == 40  # 5%
    spam = sum(r["is_spam"] for r in corpus.instructions)
    assert 0.03 * 2400 <= spam <= 0.08 * 2400
    n_sent = sum(len(split_sentences(r["text"])) for r in corpus.instructions)
    assert 3700 <= n_sent <= 4500
    per_worker = collections.Counter(r["worker_id"] for r in corpus.instructions)
    assert len(per_worker) == 800 and min(per_worker.values()) >= 1
    assert 2.5 <= np.mean(list(per_worker.values())) <= 3.5
    assert max(per_worker.values()) > 3  # "about three", not exactly three
    # 3 tasks x 3 spots, roughly balanced
    combos = collections.Counter((r["task"], r["spot"]) for r in corpus.instructions)
    assert len(combos) == 9 and min(combos.values()) >= 200


def test_generated_sentences_are_what_the_splitter_finds(corpus):
    for r in corpus.instructions:
        assert split_sentences(r["text"]) == [s.text for s in r["sentences"]]


def test_units_are_substrings_of_their_sentence(corpus, units_by):
    for r in corpus.instructions:
        sents = split_sentences(r["text"])
        units = units_by[r["assignment_id"]]
        assert {u["sentence_index"] for u in units} == set(range(len(sents)))
        for u in units:
            assert u["text"] and u["text"] in sents[u["sentence_index"]]
            assert u["label"] in LABELS


def test_gold_subgoals_are_the_unit_labels_in_execution_order(corpus, units_by):
    reversed_mentions = 0
    for r in corpus.instructions:
        steps = [u for u in units_by[r["assignment_id"]] if u["label"] != OTHER]
        if r["is_spam"]:
            assert r["subgoals"] == [] and r["mes"] == [] and not steps
            continue
        # A step said twice (a writing style's repeat) has two units with its index and label; otherwise
        # one unit per step.
        by_step = {u["step"]: u["label"] for u in steps}
        assert all(by_step[u["step"]] == u["label"] for u in steps)
        assert sorted(by_step) == list(range(len(r["subgoals"])))
        assert [by_step[i] for i in sorted(by_step)] == r["subgoals"]
        if not any(u["template"].startswith("style/") for u in units_by[r["assignment_id"]]):
            assert collections.Counter(u["label"] for u in steps) == collections.Counter(r["subgoals"])
        mention = list(dict.fromkeys(u["step"] for u in steps))
        reversed_mentions += mention != sorted(mention)
        assert all(u["step"] == -1 for u in units_by[r["assignment_id"]] if u["label"] == OTHER)
    # Reversed order ("before you drill, wipe ...") is a habit of some, not an accident of one.
    assert reversed_mentions >= 50


def test_gold_worlds_make_the_gold_plan_feasible(corpus):
    for r in corpus.instructions:
        world = World.from_json(json.loads(r["world_json"]))
        assert world.to_json() == json.loads(r["world_json"])
        if r["is_spam"]:
            continue
        stated = collections.defaultdict(list)
        for sg, typ, value in r["mes"]:
            if typ == "tool":
                stated[sg].append(value)
                assert world.has_tool(value), r
        for sg in r["subgoals"]:
            tool = next((t for t in stated[sg] if world.has_tool(t)),
                        next((t for t in TOOLS_FOR[sg] if world.has_tool(t)), None))
            assert violations(sg, r["spot"], tool, world) == [], (r["text"], r["subgoals"], r["world_json"])
            world = apply(sg, r["spot"], world)
        # The HIT's task is achieved even when the plan ends with another sub-goal.
        assert goal_holds(r["task"], r["spot"], world)


def test_task_is_the_hits_task_even_when_the_last_subgoal_differs(corpus):
    last_differs = collections.Counter()
    for r in corpus.instructions:
        assert r["task"] in TASKS
        if r["subgoals"] and TASK_PHRASES[r["task"]] and r["subgoals"][-1] != {
                "drill": "DrillHole", "clean": "CleanSpot", "install": "InstallScrew"}[r["task"]]:
            last_differs[r["task"]] += 1
    # drill -> clean and install -> clean are common (the literal baseline's failure of Table 4)
    assert last_differs["drill"] > 200 and last_differs["install"] > 100


def test_plan_variants_follow_the_paper(corpus):
    by_task = collections.defaultdict(collections.Counter)
    for r in corpus.instructions:
        if not r["is_spam"]:
            by_task[r["task"]][tuple(r["subgoals"])] += 1
    assert by_task["clean"].most_common(1)[0][0] == ("CleanSpot",)
    assert {("DrillHole",), ("CleanSpot", "DrillHole"), ("DrillHole", "CleanSpot")} <= set(by_task["drill"])
    assert {("DrillHole", "InstallScrew"), ("DrillHole", "CleanSpot", "InstallScrew"),
            ("InstallScrew", "CleanSpot"), ("DrillHole", "InstallScrew", "CleanSpot")} <= set(by_task["install"])


def test_gold_mes_are_canonical_and_what_the_text_states(corpus, units_by):
    agree = total = 0
    for r in corpus.instructions:
        for sg, typ, value in r["mes"]:
            assert sg in r["subgoals"] and typ in MENTIONED_MES_TYPES
            if typ == "loc":
                assert value == r["spot"]
            elif typ == "tool":
                assert value in TOOLS_FOR[sg]
            else:
                assert value in REQUIREMENTS
        if r["is_spam"] or _styled(r):
            continue  # styled answers say spots in shorthand and correct them: tests/test_crowd_styles.py
        found = set()
        for u in units_by[r["assignment_id"]]:
            if u["label"] != OTHER or u["template"] == "crowd/tool-sentence":
                for typ, cat in LEX_CATEGORY.items():
                    found |= {(typ, m.value) for m in KB_LEXICON.find(cat, u["text"])}
        total += 1
        agree += found == {(t, v) for _, t, v in r["mes"]}
    assert agree / total >= 0.99


def test_mes_are_often_omitted(corpus):
    """The paper's finding: crucial MES are missing, so literal plans are rarely executable."""
    honest = [r for r in corpus.instructions if not r["is_spam"]]
    complete = 0
    for r in honest:
        stated = {(sg, t) for sg, t, _ in r["mes"]}
        complete += all((sg, "loc") in stated and (sg, "tool") in stated for sg in r["subgoals"])
    assert complete / len(honest) < 0.15
    assert sum(bool(r["mes"]) for r in honest) / len(honest) > 0.6


def _styled(r) -> bool:
    """An answer written in a worker's style (``styles.py``) rather than as the crowd writes."""
    return any(s.template.startswith("style/") for s in r["sentences"])


def test_habits_show_up(corpus, units_by):
    # The crowd's habits, in the answers written as the crowd writes (a styled answer replaces one).
    texts = [r["text"] for r in corpus.instructions if not r["is_spam"] and not _styled(r)]
    low = [t.lower() for t in texts]
    assert sum("\n" in t for t in texts) > 50  # one step per line (quoted newlines in the CSV)
    assert sum("please" in t for t in low) > 100
    assert sum(("thank" in t) or ("thanks" in t) for t in low) > 100
    assert sum(t.startswith(("before ", "prior to ")) or ", but first" in t or "before that" in t for t in low) > 30
    assert sum(("don't" in t) or ("do not" in t) or ("no need" in t) for t in low) > 50
    assert sum("missing" in t or "on your arm" in t or "charged" in t for t in low) > 20
    # Distractors use task keywords in other roles and are labelled Other.
    distractors = [u for us in units_by.values() for u in us if u["template"] == "crowd/distractor"]
    assert len(distractors) > 100 and all(u["label"] == OTHER for u in distractors)
    assert any(LEXICON.find("subgoal", u["text"]) for u in distractors)


def test_variety(corpus):
    vol, verb_obj, locs, tools = set(), set(), set(), set()
    for r in corpus.instructions:
        for s in r["sentences"]:
            by_unit = collections.defaultdict(dict)
            for p in s.pieces:
                if p.slot and p.unit is not None:
                    by_unit[p.unit].setdefault(p.slot, p.text.lower())
            for slots in by_unit.values():
                if "VERB" in slots:
                    verb_obj.add((slots["VERB"], slots.get("OBJ")))
                    vol.add((slots["VERB"], slots.get("OBJ"), slots.get("LOC")))
                if "LOC" in slots:
                    locs.add(slots["LOC"])
                if "TOOL" in slots:
                    tools.add(slots["TOOL"])
    assert len(vol) >= 300
    assert len(verb_obj) >= 150
    assert len(locs) >= 200
    assert len(tools) >= 40
    templates = {s.pattern for r in corpus.instructions for s in r["sentences"]}
    assert len(templates) >= 300


def test_mes_level_answers(corpus):
    rows = corpus.mes_answers
    per_assignment = collections.Counter(r["assignment_id"] for r in rows)
    assert len(per_assignment) == 900 and set(per_assignment.values()) == {5}
    canon = {"precon": PRECONDITIONS_FOR, "act": ACTIONS_FOR, "tool": TOOLS_FOR}
    seen = collections.defaultdict(collections.Counter)
    for r in rows:
        for v in r["values"]:
            if r["mes_type"] in canon:
                assert v in canon[r["mes_type"]][r["subgoal"]]
            elif r["mes_type"] == "loc":
                assert v in SPOTS
            else:
                assert v in REQUIREMENTS
            seen[(r["subgoal"], r["mes_type"])][v] += 1
    # The knowledge base learns the paper's Table 2 from the most frequent values.
    assert seen[("DrillHole", "tool")].most_common(1)[0][0] == "driller"
    assert seen[("InstallScrew", "tool")].most_common(1)[0][0] == "screwdriver"
    assert seen[("CleanSpot", "tool")].most_common(1)[0][0] == "brush"
    assert seen[("InstallScrew", "req")].most_common(1)[0][0] == "firmly"
    assert set(seen[("CleanSpot", "act")]) == set(ACTIONS_FOR["CleanSpot"])


def test_spammers_are_consistently_bad_and_honest_workers_mostly_clean(corpus):
    spam = [w for w in corpus.workers if w.is_spammer]
    honest = [w for w in corpus.workers if not w.is_spammer]
    assert all(w.habits.median_seconds < 30 for w in spam)
    assert sum(w.habits.median_seconds < 40 for w in honest) == 0
    assert all(w.habits.approved / w.habits.assignments_done < 0.9 for w in spam)
    assert sum(w.habits.approved / w.habits.assignments_done < 0.9 for w in honest) < 0.05 * len(honest)
    assert {w.habits.spam for w in spam} == {"copy", "gibberish", "lazy", "generic"}
    by_worker = collections.defaultdict(set)
    for r in corpus.instructions:
        by_worker[r["worker_id"]].add(r["is_spam"])
    assert all(len(v) == 1 for v in by_worker.values())


def test_a_different_seed_gives_a_different_corpus():
    a = generate_crowd(np.random.default_rng(1), workers=40)
    b = generate_crowd(np.random.default_rng(2), workers=40)
    assert [r["text"] for r in a.instructions] != [r["text"] for r in b.instructions]
    c = generate_crowd(np.random.default_rng(1), workers=40)
    assert [r["text"] for r in a.instructions] == [r["text"] for r in c.instructions]


@pytest.mark.parametrize("seed", range(8))
def test_lab_set_shape_and_gold(seed):
    lab = generate_lab(np.random.default_rng(seed), volunteers=20)
    assert len(lab) == 60 and len({x["id"] for x in lab}) == 60
    assert collections.Counter(x["gold"]["task"] for x in lab) == {"drill": 20, "clean": 20, "install": 20}
    for x in lab:
        assert set(x) >= {"id", "text", "world", "volunteer", "gold"}
        g = x["gold"]
        spot = g["spot"]
        world = World.from_json(x["world"])
        for sg in g["subgoals"]:
            tool = next(t for t in TOOLS_FOR[sg] if world.has_tool(t))
            assert violations(sg, spot, tool, world) == []
            world = apply(sg, spot, world)
        assert goal_holds(g["task"], spot, world)
        for s, attrs in g["goal"]["spots"].items():
            for attr, value in attrs.items():
                assert getattr(world.spots[s], attr) == value
        sents = split_sentences(x["text"])
        assert len(sents) == len(g["templates"])
        for u in g["units"]:
            assert u["text"] in sents[u["sentence_index"]]
        # Every MES the lab states is one the lexicon knows (it is the planner's only source).
        found = set()
        for u in g["units"]:
            if u["label"] != OTHER:
                for typ, cat in LEX_CATEGORY.items():
                    found |= {(typ, m.value) for m in LEXICON.find(cat, u["text"])}
        assert found == {(t, v) for _, t, v in g["mes"]}, x["text"]


@pytest.mark.parametrize("bank", ["crowd", "lab"])
def test_every_mes_expression_of_the_banks_is_in_the_lexicon(bank):
    from exeplan.collection.crowd.compose import TRAINING_BANKS
    from exeplan.collection.crowd.lab import LAB_BANKS

    b = TRAINING_BANKS if bank == "crowd" else LAB_BANKS
    # The lab may only use what the core lexicon knows; the crowd also uses words the KB learns.
    lexicon = KB_LEXICON if bank == "crowd" else LEXICON
    for spot, phrases in b.spot_phrases.items():
        for p in phrases:
            assert [m.value for m in lexicon.find("spot", p)] == [spot], p
            assert not lexicon.find("tool", p) and not lexicon.find("req", p), p
    for tool, entries in b.tool_words.items():
        for word, _ in entries:
            for tmpl in (*b.tool_after, *b.tool_before):
                text = tmpl.replace("{t}", f"the {word}")
                assert {m.value for m in lexicon.find("tool", text)} == {tool}, text
                assert not lexicon.find("req", text) and not lexicon.find("spot", text), text
    for req, ws in b.req_words.items():
        for w in ws:
            for tmpl in b.req_after:
                text = tmpl.replace("{r}", w)
                assert [m.value for m in lexicon.find("req", text)] == [req], text
    for phrase in b.keep_tools_away:
        assert [m.value for m in lexicon.find("req", phrase)] == ["keep tools away"], phrase
    for loc in b.coref_locations:  # co-references state no location
        assert not lexicon.find("spot", loc)
    for verbs in b.verbs.values():
        for v in verbs:  # verbs and objects state no MES unless the verb names its tool
            for obj in (*v.objects, *v.after_objects):
                text = f"{v.base} {obj}"
                assert not lexicon.find("spot", text) and not lexicon.find("req", text), text
                assert {m.value for m in lexicon.find("tool", text)} == ({v.tool} if v.tool else set()), text


def test_mes_answers_teach_the_tool_words_the_lexicon_lacks(corpus):
    taught = collections.defaultdict(set)
    for r in corpus.mes_answers:
        if r["mes_type"] == "tool":
            for tool, ws in KB_ONLY_TOOL_WORDS.items():
                for w in ws:
                    if w in r["text"].lower():
                        assert tool in r["values"], r
                        taught[tool].add(w)
    assert {t: set(ws) for t, ws in KB_ONLY_TOOL_WORDS.items()} == dict(taught)
    for ws in KB_ONLY_TOOL_WORDS.values():
        for w in ws:
            assert not LEXICON.find("tool", w)
