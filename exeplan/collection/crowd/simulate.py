"""The simulated crowd end to end: population, HITs, answers, gold, AMT batch files, lab set.

:func:`generate_crowd` builds everything in memory (fast, for tests); :func:`simulate_crowd` also
writes it into ``WORKSPACE/crowd/`` as docs/CONTRACTS.md "The simulated crowd's output" fixes.

Examples
--------
>>> import numpy as np
>>> corpus = generate_crowd(np.random.default_rng(0), workers=30)
>>> len(corpus.instructions), len(corpus.workers)
(90, 30)
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any, Final

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from exeplan.collection.amt_format import format_approval_rate
from exeplan.collection.crowd.compose import compose_answer
from exeplan.collection.crowd.ids import IdFactory
from exeplan.collection.crowd.lab import generate_lab, write_lab
from exeplan.collection.crowd.mes import mes_answer
from exeplan.collection.crowd.phrasing import (
    GENERIC_ANSWERS,
    GIBBERISH_WORDS,
    LAZY_ANSWERS,
    PROMPT,
    TASK_PHRASES,
)
from exeplan.collection.crowd.scenarios import sample_plan, sample_world
from exeplan.collection.crowd.streams import STREAM_CROWD, STREAM_LAB, STREAM_STYLES, stream_rng
from exeplan.collection.crowd.styles import Style, sample_style, styled_answer
from exeplan.collection.crowd.text import Sentence, SentenceBuilder, chance, pick
from exeplan.collection.crowd.workers import Worker, sample_population
from exeplan.collection.crowd.writer import AUTO_APPROVAL_DELAY_S, AssignmentRow, HitInfo, write_batch
from exeplan.collection.sentences import split_sentences
from exeplan.pipeline.artifacts import Artifacts, batch_name
from exeplan.vocabulary import MES_TYPES, OTHER, SPOTS, SUBGOALS, TASKS
from exeplan.workspace import Workspace, atomic_open, atomic_write_json, atomic_write_with

PLAN_INPUTS: Final = ("task", "spot", "task_phrase")
PLAN_ANSWERS: Final = ("instructions",)
MES_INPUTS: Final = ("subgoal",)
MES_ANSWERS: Final = MES_TYPES
#: Share of honest workers who have a writing style of :mod:`~exeplan.collection.crowd.styles` by default. 0:
#: measured at 0.25 (seed 7), the styles cost the volunteers' lab set one instruction of 330 (executable and
#: reaching the goal 0.958 -> 0.955) and the dev set two; ``--styles 0.25`` turns them on.
STYLE_SHARE: Final = 0.0
#: Assignments per plan-level HIT (AMT's MaxAssignments).
PLAN_MAX_ASSIGNMENTS: Final = 10
MES_MAX_ASSIGNMENTS: Final = 6
#: Share of HITs per plan batch file; the second batch uses the crowd-html-elements answer shape.
PLAN_BATCH_SHARES: Final = (0.3, 0.25, 0.25, 0.2)
TASK_ANSWERS_BATCH: Final = 1
SHORT_ROW_BATCHES: Final = (0, 2)

PLAN_TITLE: Final = "Give a robot step-by-step instructions for a simple workshop task"
PLAN_DESCRIPTION: Final = ("Tell a robot, in your own words, how to drill a hole, clean a spot or install a screw "
                           "at one of three spots on a board.")
MES_TITLE: Final = "Describe how a robot should do one workshop step"
MES_DESCRIPTION: Final = ("For one step (drill, clean or install), describe the location, the actions, the tool, "
                          "your requirements and the precondition in your own words.")
KEYWORDS: Final = "robot, instructions, natural language, writing, survey"
REJECT_FEEDBACK: Final = ("Your answer does not describe the task.", "Answer is not related to the question.",
                          "Copied text / no real instructions.", "")

SUBGOAL_PHRASES: Final = {"CleanSpot": "clean a spot", "DrillHole": "drill a hole", "InstallScrew": "install a screw"}


@dataclass(frozen=True, slots=True)
class CrowdCorpus:
    """Everything the simulated crowd produced, in memory."""

    workers: tuple[Worker, ...]
    plan_batches: tuple[tuple[str, tuple[AssignmentRow, ...], bool], ...]  # (file name, rows, task answers)
    mes_batches: tuple[tuple[str, tuple[AssignmentRow, ...]], ...]
    #: gold_instructions rows, plus (not written) the answer's "text" and its generated "sentences"
    instructions: tuple[dict[str, Any], ...]
    units: tuple[dict[str, Any], ...]  # gold_units rows (plus the sentence's normalised "pattern")
    mes_answers: tuple[dict[str, Any], ...]
    #: each worker's writing style, in the order of ``workers`` (None: none)
    styles: tuple[Style | None, ...] = ()


@dataclass(frozen=True, slots=True)
class CrowdReport:
    """What :func:`simulate_crowd` wrote and how big it is."""

    directory: Path
    seed: int | None
    workers: int
    spammers: int
    instructions: int
    spam_instructions: int
    sentences: int
    units: int
    mes_assignments: int
    lab_instructions: int
    files: tuple[str, ...]
    seconds: float = field(default=0.0, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The counts (no timing: the manifest must be byte-identical for one seed)."""
        return {"seed": self.seed, "workers": self.workers, "spammers": self.spammers,
                "instructions": self.instructions, "spam_instructions": self.spam_instructions,
                "sentences": self.sentences, "units": self.units, "mes_assignments": self.mes_assignments,
                "lab_instructions": self.lab_instructions, "files": list(self.files)}

    def summary(self) -> str:
        return (f"simulated crowd in {self.directory}: {self.workers} workers ({self.spammers} spammers), "
                f"{self.instructions} instructions ({self.spam_instructions} spam), {self.sentences} sentences, "
                f"{self.units} units, {self.mes_assignments} MES-level assignments, "
                f"{self.lab_instructions} lab instructions; {len(self.files)} files in {self.seconds:.1f} s")


# --- helpers -------------------------------------------------------------------------------------

def _streams(seed: int, rng: np.random.Generator | None) -> tuple[np.random.Generator, ...]:
    """The crowd's, the lab set's and the styles' generators (``spawn(3)``'s first two children are
    ``spawn(2)``'s: the crowd and the lab set are those of a run without styles)."""
    if rng is not None:
        return tuple(rng.spawn(3))
    return stream_rng(seed, STREAM_CROWD), stream_rng(seed, STREAM_LAB), stream_rng(seed, STREAM_STYLES)


def _counts(rng: np.random.Generator, workers: int, total: int) -> list[int]:
    """Assignments per worker: at least one, about ``total / workers`` on average, summing to ``total``."""
    lam = max(total / workers - 1.0, 0.0)
    counts = (1 + rng.poisson(lam, size=workers)).tolist()
    while sum(counts) > total:
        i = int(rng.integers(workers))
        if counts[i] > 1:
            counts[i] -= 1
    while sum(counts) < total:
        counts[int(rng.integers(workers))] += 1
    return counts


def _fill_hits(rng: np.random.Generator, counts: Sequence[int], sizes: Sequence[int]) -> list[list[int]]:
    """Workers per HIT: every worker's slots used once, no worker twice in one HIT (AMT's rule)."""
    slots = [w for w, c in enumerate(counts) for _ in range(c)]
    order = rng.permutation(len(slots)).tolist()
    pool = [slots[i] for i in order]
    hits: list[list[int]] = []
    pos = 0
    for size in sizes:
        chosen: list[int] = []
        for _ in range(size):
            j = pos
            while j < len(pool) and pool[j] in chosen:
                j += 1
            if j == len(pool):  # only repeats left: take one anyway (tiny crowds)
                j = pos
            pool[pos], pool[j] = pool[j], pool[pos]
            chosen.append(pool[pos])
            pos += 1
        hits.append(chosen)
    return hits


@dataclass(frozen=True, slots=True)
class _Rates:
    lifetime: str
    last30: str
    last7: str


def _rates(rng: np.random.Generator, w: Worker) -> _Rates:
    h = w.habits
    rate = h.approved / max(h.assignments_done, 1)
    n30 = int(min(h.assignments_done, rng.integers(0, 80)))
    n7 = int(min(n30, rng.integers(0, 25)))
    a30 = int(rng.binomial(n30, rate)) if n30 else 0
    a7 = min(a30, int(rng.binomial(n7, rate))) if n7 else 0
    return _Rates(format_approval_rate(h.approved, h.assignments_done), format_approval_rate(a30, n30),
                  format_approval_rate(a7, n7))


def _work_seconds(rng: np.random.Generator, w: Worker, text: str, factor: float = 1.0) -> int:
    length = max(len(text), 10)
    base = w.habits.median_seconds * factor * (length / 180.0) ** (0.35 if w.habits.spam is None else 0.1)
    return max(3, round(base * float(np.exp(rng.normal(0.0, 0.3)))))


def _status(rng: np.random.Generator, w: Worker, reviewed: bool) -> tuple[str, int, str]:
    """Assignment status, seconds from submission to the decision, and the requester's feedback."""
    if not reviewed:
        return "Submitted", 0, ""
    p_reject = 0.75 if w.is_spammer else 0.01
    if chance(rng, p_reject):
        return "Rejected", int(rng.integers(7200, 216000)), pick(rng, REJECT_FEEDBACK)
    if chance(rng, 0.25):
        return "Approved", AUTO_APPROVAL_DELAY_S, ""  # auto-approved
    return "Approved", int(rng.integers(3600, 216000)), ""


def spam_answer(rng: np.random.Generator, w: Worker, task: str, spot: str) -> str:
    """A spammer's answer: the copied prompt, gibberish, a lazy one-liner or their generic sentence."""
    kind = w.habits.spam
    if kind == "copy":
        prompt = PROMPT.format(task_phrase=TASK_PHRASES[task], spot=spot)
        # A copier is consistent: the same part of the page each time (by their favourite verb index).
        style = w.habits.favourite_prep % 3
        if style == 0:
            return prompt
        if style == 1:
            return f"{TASK_PHRASES[task]} at the {spot} spot"
        return prompt + "."
    if kind == "gibberish":
        n = int(rng.integers(1, 7))
        text = " ".join(pick(rng, GIBBERISH_WORDS) for _ in range(n))
        return text if chance(rng, 0.7) else text.replace(" ", "")
    if kind == "generic":
        return GENERIC_ANSWERS[w.habits.favourite_prep % len(GENERIC_ANSWERS)]
    return pick(rng, LAZY_ANSWERS)


def _spam_sentences(text: str, kind: str) -> tuple[Sentence, ...]:
    out = []
    for s in split_sentences(text):
        b = SentenceBuilder(f"spam/{kind}")
        b.unit(OTHER)
        b.lit(s)
        out.append(b.build(capitalise=s[:1].isupper()))
    return tuple(out)


def _world_json(world: Any) -> str:
    return json.dumps(world.to_json(), separators=(",", ":"))


# --- the corpus ------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Crowd:
    """What every HIT of one simulated crowd shares: its random stream, ids, workers and batch numbers."""

    rng: np.random.Generator
    ids: IdFactory
    pop: list[Worker]
    rates: list[_Rates]
    start: datetime
    batch_id: int
    template_id: int
    #: each worker's writing style (None: writes only as the crowd does) and the styles' own stream
    styles: tuple[Style | None, ...] = ()
    style_rng: np.random.Generator | None = None


def _sample_styles(rng: np.random.Generator | None, pop: Sequence[Worker], share: float) -> tuple[Style | None, ...]:
    """A style for about ``share`` of the honest workers (spammers have none), drawn from the style stream."""
    if rng is None or share <= 0:
        return tuple(None for _ in pop)
    return tuple(sample_style(rng) if not w.is_spammer and chance(rng, share) else None for w in pop)


def generate_crowd(rng: np.random.Generator, workers: int = 800, instructions: int | None = None,
                   mes_hits_per_subgoal: int | None = None, *, styles: float = STYLE_SHARE,
                   style_rng: np.random.Generator | None = None) -> CrowdCorpus:
    """The whole simulated crowd in memory (see :func:`simulate_crowd` for the parameters).

    ``style_rng`` is the styles' stream (default: a child spawned from ``rng``, which does not advance
    ``rng``); with ``styles=0`` it is not used and the corpus is the one of a crowd without styles.
    """
    if not 0.0 <= styles <= 1.0:
        raise ValueError(f"styles must be a share in [0, 1], not {styles!r}")
    if styles > 0 and style_rng is None:
        style_rng = rng.spawn(1)[0]
    n_instr = 3 * workers if instructions is None else instructions
    if workers < 1 or n_instr < workers:
        raise ValueError(f"need at least one worker and one instruction per worker "
                         f"(workers={workers}, instructions={n_instr})")
    ids = IdFactory(rng)
    pop = sample_population(rng, workers, ids)
    rates = [_rates(rng, w) for w in pop]
    start = datetime(2019, 6, 3, 15, 0, tzinfo=UTC) + timedelta(hours=int(rng.integers(0, 24 * 60)))
    batch_id = int(rng.integers(3_500_000, 4_500_000))
    template_id = int(rng.integers(800_000_000, 999_999_999))
    crowd = _Crowd(rng, ids, pop, rates, start, batch_id, template_id,
                   _sample_styles(style_rng if styles > 0 else None, pop, styles), style_rng)
    plan_batches, instr_rows, unit_rows = _plan_hits(crowd, workers, n_instr)
    per_sub = mes_hits_per_subgoal if mes_hits_per_subgoal is not None else max(1, round(workers / 16))
    mes_batches, mes_rows = _mes_hits(crowd, workers, per_sub)
    return CrowdCorpus(workers=tuple(pop), plan_batches=tuple(plan_batches), mes_batches=tuple(mes_batches),
                       instructions=tuple(instr_rows), units=tuple(unit_rows), mes_answers=tuple(mes_rows),
                       styles=crowd.styles)


def _plan_hits(crowd: _Crowd, workers: int, n_instr: int) -> tuple[list[Any], list[dict[str, Any]],
                                                                   list[dict[str, Any]]]:
    """Plan-level HITs: (task, spot) combinations in rounds, 10 assignments each, in their batch files;
    with the gold instruction and unit rows."""
    rng, ids = crowd.rng, crowd.ids
    n_hits = math.ceil(n_instr / PLAN_MAX_ASSIGNMENTS)
    sizes = [PLAN_MAX_ASSIGNMENTS] * (n_hits - 1) + [n_instr - PLAN_MAX_ASSIGNMENTS * (n_hits - 1)]
    combos = [(t, s) for t in TASKS for s in SPOTS]
    hit_combos: list[tuple[str, str]] = []
    while len(hit_combos) < n_hits:
        hit_combos.extend(combos[i] for i in rng.permutation(len(combos)).tolist())
    hit_workers = _fill_hits(rng, _counts(rng, workers, n_instr), sizes)
    plan_type = ids.hit_type_id()
    shares = np.cumsum(PLAN_BATCH_SHARES)
    n_batches = min(len(PLAN_BATCH_SHARES), n_hits)
    bounds = [0] + [max(k + 1, round(shares[k] * n_hits)) for k in range(n_batches - 1)] + [n_hits]

    instr_rows: list[dict[str, Any]] = []
    unit_rows: list[dict[str, Any]] = []
    plan_batches = []
    for b in range(n_batches):
        created = crowd.start + timedelta(days=4 * b, minutes=int(rng.integers(0, 600)))
        reviewed = b < n_batches - 1
        rows: list[AssignmentRow] = []
        for k in range(bounds[b], bounds[b + 1]):
            task, spot = hit_combos[k]
            hit = HitInfo(ids.hit_id(), plan_type, PLAN_TITLE, PLAN_DESCRIPTION, KEYWORDS, 0.15, created,
                          PLAN_MAX_ASSIGNMENTS,
                          f"BatchId:{crowd.batch_id + b};OriginalHitTemplateId:{crowd.template_id};", 7)
            for wi in hit_workers[k]:
                row, instr, units = _plan_assignment(crowd, hit, wi, task, spot, reviewed,
                                                     short_rows=b in SHORT_ROW_BATCHES)
                rows.append(row)
                instr_rows.append(instr)
                unit_rows.extend(units)
        plan_batches.append((batch_name("plan", b + 1), tuple(rows), b == TASK_ANSWERS_BATCH))
    return plan_batches, instr_rows, unit_rows


def _plan_assignment(crowd: _Crowd, hit: HitInfo, wi: int, task: str, spot: str, reviewed: bool, *,
                     short_rows: bool) -> tuple[AssignmentRow, dict[str, Any], list[dict[str, Any]]]:
    """One worker's answer to a plan-level HIT: its batch row, its gold instruction row and unit rows."""
    rng, w = crowd.rng, crowd.pop[wi]
    aid = crowd.ids.assignment_id()
    plan = sample_plan(rng, task)
    if w.is_spammer:
        text = spam_answer(rng, w, task, spot)
        sentences = _spam_sentences(text, str(w.habits.spam))
        world = sample_world(rng, plan, spot, {})
        gold_plan: tuple[str, ...] = ()
        mes: tuple[tuple[str, str, str], ...] = ()
    else:
        ans = compose_answer(rng, w.habits, plan, spot)
        world_tools = ans.tools
        style = crowd.styles[wi] if crowd.styles else None
        if style is not None and crowd.style_rng is not None and chance(crowd.style_rng, style.use):
            # The crowd's stream drew the answer as always (so the rest of the crowd does not change); the
            # styled one replaces it and names only tools the world is drawn for.
            ans = styled_answer(crowd.style_rng, style, plan, spot, ans.tools)
        text, sentences, mes, gold_plan = ans.text, ans.sentences, ans.mes, plan
        world = sample_world(rng, plan, spot, world_tools)
    status, after, feedback = _status(rng, w, reviewed)
    accept = hit.creation + timedelta(seconds=int(rng.exponential(8 * 3600)) % (6 * 86400))
    rates = crowd.rates[wi]
    row = AssignmentRow(
        hit, aid, w.worker_id, status, accept, _work_seconds(rng, w, text),
        rates.lifetime, rates.last30, rates.last7,
        {"task": task, "spot": spot, "task_phrase": TASK_PHRASES[task]}, {"instructions": text},
        reviewed_after_s=after, feedback=feedback, short=short_rows and chance(rng, 0.35))
    instr = {"assignment_id": aid, "worker_id": w.worker_id, "task": task, "spot": spot,
             "subgoals": list(gold_plan), "mes": [list(t) for t in mes], "world_json": _world_json(world),
             "is_spam": w.is_spammer, "text": text, "sentences": sentences}
    units = [{"assignment_id": aid, "sentence_index": si, "unit_index": ui, "text": u.text, "label": u.label,
              "step": u.step, "template": s.template, "pattern": s.pattern}
             for si, s in enumerate(sentences) for ui, u in enumerate(s.units)]
    return row, instr, units


def _mes_hits(crowd: _Crowd, workers: int, per_sub: int) -> tuple[list[Any], list[dict[str, Any]]]:
    """MES-level HITs: per sub-goal, a few HITs with 6 assignments each, from random workers."""
    rng, ids = crowd.rng, crowd.ids
    mes_type = ids.hit_type_id()
    mes_hits = [sg for _ in range(per_sub) for sg in SUBGOALS]
    m = min(MES_MAX_ASSIGNMENTS, workers)
    mes_rows: list[dict[str, Any]] = []
    mes_batches = []
    half = max(1, len(mes_hits) // 2) if len(mes_hits) > 1 else len(mes_hits)
    for b, chunk in enumerate((mes_hits[:half], mes_hits[half:])):
        if not chunk:
            continue
        created = crowd.start + timedelta(days=2 + 6 * b, minutes=int(rng.integers(0, 600)))
        reviewed = b == 0
        rows = []
        for sg in chunk:
            hit = HitInfo(ids.hit_id(), mes_type, MES_TITLE, MES_DESCRIPTION, KEYWORDS, 0.20, created,
                          MES_MAX_ASSIGNMENTS,
                          f"BatchId:{crowd.batch_id + 10 + b};OriginalHitTemplateId:{crowd.template_id + 1};", 7)
            for wi in rng.choice(workers, size=m, replace=False).tolist():
                w = crowd.pop[wi]
                aid = ids.assignment_id()
                answer = mes_answer(rng, w.habits, sg)
                joined = " ".join(t for t, _ in answer.values())
                status, after, feedback = _status(rng, w, reviewed)
                accept = created + timedelta(seconds=int(rng.exponential(8 * 3600)) % (6 * 86400))
                rates = crowd.rates[wi]
                rows.append(AssignmentRow(
                    hit, aid, w.worker_id, status, accept, _work_seconds(rng, w, joined, 1.2),
                    rates.lifetime, rates.last30, rates.last7, {"subgoal": sg},
                    {t: answer[t][0] for t in MES_TYPES}, reviewed_after_s=after, feedback=feedback))
                mes_rows.extend({"assignment_id": aid, "subgoal": sg, "mes_type": t, "text": answer[t][0],
                                 "values": answer[t][1]} for t in MES_TYPES)
        mes_batches.append((batch_name("mes", b + 1), tuple(rows)))
    return mes_batches, mes_rows


# --- writing ---------------------------------------------------------------------------------------

GOLD_INSTRUCTIONS_SCHEMA: Final = pa.schema([
    ("assignment_id", pa.string()), ("worker_id", pa.string()), ("task", pa.string()), ("spot", pa.string()),
    ("subgoals", pa.list_(pa.string())), ("mes", pa.list_(pa.list_(pa.string()))), ("world_json", pa.string()),
    ("is_spam", pa.bool_()),
])
GOLD_UNITS_SCHEMA: Final = pa.schema([
    ("assignment_id", pa.string()), ("sentence_index", pa.int32()), ("unit_index", pa.int32()),
    ("text", pa.string()), ("label", pa.string()), ("step", pa.int32()), ("template", pa.string()),
])
GOLD_MES_SCHEMA: Final = pa.schema([
    ("assignment_id", pa.string()), ("subgoal", pa.string()), ("mes_type", pa.string()), ("text", pa.string()),
    ("values", pa.list_(pa.string())),
])
GOLD_WORKERS_SCHEMA: Final = pa.schema([
    ("worker_id", pa.string()), ("is_spammer", pa.bool_()), ("habits_json", pa.string()),
])


def _write_parquet(path: Path, rows: Sequence[dict[str, Any]], schema: pa.Schema) -> None:
    cols = {f.name: [r[f.name] for r in rows] for f in schema}
    table = pa.table(cols, schema=schema)
    atomic_write_with(path, lambda tmp: pq.write_table(table, tmp, compression="zstd"))


def _habits_json(w: Worker, style: Style | None) -> str:
    """The worker's habits as JSON, with their writing style under ``"style"`` if they have one."""
    if style is None:
        return w.habits.to_json()
    return json.dumps({**json.loads(w.habits.to_json()), "style": style.to_json()}, sort_keys=True)


def write_crowd(corpus: CrowdCorpus, art: Artifacts) -> list[str]:
    """Write the batch CSVs and gold tables of ``corpus`` into ``art``'s ``crowd/``; returns the file names.

    Batch files of an earlier, larger run that this run does not write are removed, so that an
    ``ingest`` of ``crowd/*.csv`` never mixes two runs.
    """
    directory = art.ws.crowd
    directory.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    for name, rows, task_answers in corpus.plan_batches:
        with atomic_open(directory / name, newline="") as fh:
            write_batch(fh, rows, input_fields=PLAN_INPUTS, answer_fields=PLAN_ANSWERS, task_answers=task_answers)
        written.append(name)
    for name, rows in corpus.mes_batches:
        with atomic_open(directory / name, newline="") as fh:
            write_batch(fh, rows, input_fields=MES_INPUTS, answer_fields=MES_ANSWERS)
        written.append(name)
    for stale in art.crowd_batches():
        if stale.name not in written:
            stale.unlink()
    styles = corpus.styles or tuple(None for _ in corpus.workers)
    gold = {"instructions": (corpus.instructions, GOLD_INSTRUCTIONS_SCHEMA),
            "units": (corpus.units, GOLD_UNITS_SCHEMA),
            "mes_answers": (corpus.mes_answers, GOLD_MES_SCHEMA),
            "workers": ([{"worker_id": w.worker_id, "is_spammer": w.is_spammer, "habits_json": _habits_json(w, st)}
                         for w, st in zip(corpus.workers, styles, strict=True)], GOLD_WORKERS_SCHEMA)}
    for table, (rows, schema) in gold.items():
        _write_parquet(art.gold_table(table), rows, schema)
        written.append(art.gold_table(table).name)
    return written


def simulate_crowd(workspace: Workspace | str | Path | None = None, workers: int = 800,
                   instructions: int | None = None, seed: int = 7, rng: np.random.Generator | None = None,
                   *, volunteers: int = 20, mes_hits_per_subgoal: int | None = None,
                   styles: float = STYLE_SHARE) -> CrowdReport:
    """Simulate the crowd and write everything into ``WORKSPACE/crowd/`` (and the lab set).

    Parameters
    ----------
    workspace : Workspace or path, optional
        Where to write (default: :meth:`Workspace.resolve`).
    workers : int
        Crowd size (the paper's 800).
    instructions : int, optional
        Plan-level assignments (default ``3 * workers``: the paper's 2400 for 800 workers).
    seed : int
        Seed of the run; the same seed writes byte-identical files.
    rng : numpy.random.Generator, optional
        Use this generator instead of ``seed`` (the crowd and the lab set use children spawned from it).
    volunteers : int
        Lab volunteers (3 instructions each); 0 writes no lab set.
    mes_hits_per_subgoal : int, optional
        MES-level HITs per sub-goal, 6 assignments each (default ``workers / 16``).
    styles : float
        Share of honest workers with a writing style of :mod:`~exeplan.collection.crowd.styles` (fragments,
        speech, non-native, goal statements), drawn from a stream of their own; 0 (the default) writes the
        crowd without styles, byte for byte. The lab set does not depend on it.

    Returns
    -------
    CrowdReport

    Examples
    --------
    >>> import tempfile
    >>> r = simulate_crowd(tempfile.mkdtemp(), workers=20, seed=1, volunteers=2)
    >>> r.instructions, r.lab_instructions
    (60, 6)
    """

    t0 = time.perf_counter()
    ws = workspace if isinstance(workspace, Workspace) else Workspace.resolve(workspace)
    crowd_rng, lab_rng, style_rng = _streams(seed, rng)
    corpus = generate_crowd(crowd_rng, workers, instructions, mes_hits_per_subgoal, styles=styles,
                            style_rng=style_rng)
    art = Artifacts(ws)
    out = ws.crowd
    files = write_crowd(corpus, art)
    lab = generate_lab(lab_rng, volunteers) if volunteers else []
    if volunteers:
        write_lab(lab, art.generated_lab())
        files.append(art.generated_lab().name)
    n_sent = sum(len(split_sentences(r["text"])) for r in corpus.instructions)
    report = CrowdReport(
        directory=out, seed=None if rng is not None else seed, workers=len(corpus.workers),
        spammers=sum(w.is_spammer for w in corpus.workers), instructions=len(corpus.instructions),
        spam_instructions=sum(r["is_spam"] for r in corpus.instructions), sentences=n_sent,
        units=len(corpus.units), mes_assignments=sum(len(rows) for _, rows in corpus.mes_batches),
        lab_instructions=len(lab), files=(*files, art.crowd_manifest().name))
    atomic_write_json(art.crowd_manifest(), report.to_json())
    return CrowdReport(**{**{f: getattr(report, f) for f in CrowdReport.__dataclass_fields__},
                          "seconds": time.perf_counter() - t0})
