"""What an export's tables hold: one Arrow schema per config, the class names of its labels, and the field
dictionary (a sentence per column), shared by the files, the data card and the Croissant description.

Only pyarrow here: the Hugging Face features and the Croissant fields are derived from these in
:mod:`exeplan.collection.hub` (the ``export`` extra).

Examples
--------
>>> CONFIGS["gold_instructions"].field("world").type.field("spots").type.names
['center', 'upper-right', 'bottom-right']
>>> CLASS_LABELS[("gold_units", "label")]
('CleanSpot', 'DrillHole', 'InstallScrew', 'Other')
>>> sorted(set(CONFIGS) - set(FIELDS))
[]
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Final

import pyarrow as pa

from exeplan.vocabulary import LABELS, MES_TYPES, SPOTS, SUBGOALS, TASKS

#: The splits an export may have, in the order the card and the Croissant file list them.
SPLITS: Final[tuple[str, ...]] = ("train", "validation", "test")
#: The simulated crowd's gold tables (the store keeps them beside the corpus; the export hands them on).
GOLD_TABLES: Final[tuple[str, ...]] = ("gold_instructions", "gold_units", "gold_mes_answers", "gold_workers")

_SPOT_STATE: Final = pa.struct([("dirty", pa.bool_()), ("hole", pa.bool_()), ("screw", pa.bool_())])
#: ``World.to_json()`` as a struct: every spot of the board, each with its three states, and the rack's tools.
WORLD_TYPE: Final = pa.struct([("spots", pa.struct([(s, _SPOT_STATE) for s in SPOTS])),
                               ("tools", pa.list_(pa.string()))])
#: A gold ``goal``: per spot, the states a correct plan's final world must have (null: not asked for).
GOAL_TYPE: Final = pa.struct([(s, _SPOT_STATE) for s in SPOTS])
MES_TRIPLE: Final = pa.struct([("subgoal", pa.string()), ("type", pa.string()), ("value", pa.string())])
_TS: Final = pa.timestamp("us", tz="UTC")

#: One schema per config (the column order of its files).
CONFIGS: Final[Mapping[str, pa.Schema]] = {
    "instructions": pa.schema([
        ("instruction_id", pa.string()), ("worker_hash", pa.string()), ("task", pa.string()), ("spot", pa.string()),
        ("text", pa.string()), ("status", pa.string()), ("qc_flags", pa.list_(pa.string())),
        ("rejecting_flag", pa.bool_()),
    ]),
    "sentences": pa.schema([
        ("sentence_id", pa.string()), ("instruction_id", pa.string()), ("sentence_index", pa.int64()),
        ("text", pa.string()),
    ]),
    "mes_answers": pa.schema([
        ("assignment_id", pa.string()), ("worker_hash", pa.string()), ("subgoal", pa.string()),
        ("mes_type", pa.string()), ("text", pa.string()),
    ]),
    "workers": pa.schema([
        ("worker_hash", pa.string()), ("n_assignments", pa.int64()), ("n_flagged", pa.int64()),
        ("flag_rate", pa.float64()), ("median_work_time_s", pa.float64()), ("hourly_pay_usd", pa.float64()),
    ]),
    "gold_instructions": pa.schema([
        ("instruction_id", pa.string()), ("source", pa.string()), ("writer", pa.string()),
        ("writer_kind", pa.string()), ("task", pa.string()), ("spot", pa.string()), ("text", pa.string()),
        ("world", WORLD_TYPE), ("subgoals", pa.list_(pa.string())), ("mes", pa.list_(MES_TRIPLE)),
        ("goal", GOAL_TYPE), ("is_spam", pa.bool_()),
    ]),
    "gold_units": pa.schema([
        ("assignment_id", pa.string()), ("sentence_index", pa.int64()), ("unit_index", pa.int32()),
        ("text", pa.string()), ("label", pa.string()), ("step", pa.int32()), ("template", pa.string()),
    ]),
    "gold_mes_answers": pa.schema([
        ("assignment_id", pa.string()), ("subgoal", pa.string()), ("mes_type", pa.string()), ("text", pa.string()),
        ("values", pa.list_(pa.string())),
    ]),
    "gold_workers": pa.schema([
        ("worker_hash", pa.string()), ("is_spammer", pa.bool_()), ("habits_json", pa.string()),
    ]),
    "labels": pa.schema([
        ("unit_key", pa.string()), ("text", pa.string()), ("label", pa.string()), ("annotator", pa.string()),
        ("time", _TS),
    ]),
}

#: The label columns and their class names (Hugging Face ``ClassLabel``; the files hold the names).
#: A column of lists (``subgoals``) or of structs (``mes``' ``subgoal``) names its elements' classes.
CLASS_LABELS: Final[Mapping[tuple[str, ...], tuple[str, ...]]] = {
    ("gold_instructions", "task"): TASKS,
    ("gold_instructions", "subgoals"): SUBGOALS,
    ("gold_instructions", "mes", "subgoal"): SUBGOALS,
    ("gold_instructions", "mes", "type"): MES_TYPES,
    ("gold_units", "label"): LABELS,
    ("labels", "label"): LABELS,
}

#: What each config is, one sentence (the card's field dictionary and the Croissant record sets).
CONFIG_DESCRIPTIONS: Final[Mapping[str, str]] = {
    "instructions": "Plan-level answers of the AMT HIT: one instruction per assignment, with its HIT's task and "
                    "spot, its AMT status and its quality-control flags.",
    "sentences": "The instructions split into sentences.",
    "mes_answers": "MES-level answers: one row per MES type of each MES-level assignment.",
    "workers": "Per (hashed) worker: assignments, flags and pay.",
    "gold_instructions": "Instruction-level gold (task, sub-goals in execution order, stated MES, goal) with "
                         "the text and its world: the crowd's in train, the volunteers' dev set in validation and "
                         "their lab set in test.",
    "gold_units": "Gold clause labels of the crowd's instructions (a unit is a clause with at most one sub-goal).",
    "gold_mes_answers": "Gold canonical values of the MES-level answers.",
    "gold_workers": "Which simulated workers are spammers, and their habits.",
    "labels": "Clause labels made by people in exeplan's annotation tool.",
}

_WORLD = ("the world the instruction was written for: per spot (center, upper-right, bottom-right) whether it "
          "is dirty, has a hole, has a screw; and the tools on the rack")

#: The field dictionary: per config, per column, what it holds.
FIELDS: Final[Mapping[str, Mapping[str, str]]] = {
    "instructions": {
        "instruction_id": "the AMT AssignmentId of the plan-level answer (key; = sentences.instruction_id)",
        "worker_hash": "salted HMAC-SHA256 of the AMT WorkerId (stable within one workspace, not reversible)",
        "task": "the HIT's task: drill, clean or install",
        "spot": "the HIT's spot: center, upper-right or bottom-right",
        "text": "the instruction as plain text (HTML tags dropped; e-mail addresses and phone numbers scrubbed)",
        "status": "the AMT assignment status (Submitted, Approved, Rejected)",
        "qc_flags": "the quality-control flags of the assignment (rejecting and warning flags, sorted)",
        "rejecting_flag": "whether one of the flags is a rejecting one (filter on it to leave spam out)",
    },
    "sentences": {
        "sentence_id": "instruction_id:sentence_index (key)",
        "instruction_id": "the instruction the sentence is from",
        "sentence_index": "the sentence's position in its instruction, from 0",
        "text": "the sentence (split at ., ! or ? followed by white space, and at line breaks)",
    },
    "mes_answers": {
        "assignment_id": "the AMT AssignmentId of the MES-level answer",
        "worker_hash": "salted hash of the AMT WorkerId",
        "subgoal": "the sub-goal the HIT asked about: CleanSpot, DrillHole or InstallScrew",
        "mes_type": "the MES type answered: precon, loc, act, tool or req",
        "text": "the answer as plain text (may be empty)",
    },
    "workers": {
        "worker_hash": "salted hash of the AMT WorkerId (key)",
        "n_assignments": "assignments the worker submitted",
        "n_flagged": "assignments with a rejecting flag",
        "flag_rate": "n_flagged / n_assignments",
        "median_work_time_s": "median seconds per assignment",
        "hourly_pay_usd": "total reward / total work time, per hour (USD)",
    },
    "gold_instructions": {
        "instruction_id": "the crowd's AssignmentId (= instructions.instruction_id), or the volunteers' id (w02-01)",
        "source": "crowd (the simulated AMT crowd) or volunteers (written blind, see Bias, risks and limitations)",
        "writer": "the worker_hash of a crowd worker, or the volunteer writer's id (w01 to w22)",
        "writer_kind": "the kind of writer a volunteer wrote as (first-time user, terse operator, ...); "
                       "'crowd worker' for the crowd",
        "task": "the gold task (ClassLabel: drill, clean, install); for the crowd, the HIT's task",
        "spot": "the spot of the prompt the text was written for",
        "text": "the instruction (scrubbed as instructions.text); null for a crowd answer left out of the store "
                "(over 20,000 characters)",
        "world": _WORLD,
        "subgoals": "the instructed sub-goals in execution order (ClassLabel: CleanSpot, DrillHole, InstallScrew); "
                    "empty for spam",
        "mes": "the MES the text states: (subgoal, type, value) with type loc, tool or req and canonical values",
        "goal": "per spot, the states a correct plan's final world must have (null: not asked for); null for spam",
        "is_spam": "whether the answer is spam by construction (the simulated crowd's spammers)",
    },
    "gold_units": {
        "assignment_id": "the instruction (= instructions.instruction_id)",
        "sentence_index": "the sentence of the unit (= sentences.sentence_index)",
        "unit_index": "the unit's position in its sentence, from 0",
        "text": "the clause (a substring of the sentence)",
        "label": "the clause's sub-goal (ClassLabel: CleanSpot, DrillHole, InstallScrew, Other)",
        "step": "the index of the unit's sub-goal in gold_instructions.subgoals; -1 for Other",
        "template": "the id of the simulator's template for the sentence",
    },
    "gold_mes_answers": {
        "assignment_id": "the MES-level assignment (= mes_answers.assignment_id)",
        "subgoal": "the sub-goal asked about",
        "mes_type": "the MES type answered",
        "text": "the answer as the simulated worker wrote it",
        "values": "the canonical values the answer names (empty for none, and for spam)",
    },
    "gold_workers": {
        "worker_hash": "salted hash of the simulated WorkerId (= workers.worker_hash)",
        "is_spammer": "whether the simulated worker is a spammer",
        "habits_json": "the simulated worker's habits (JSON object)",
    },
    "labels": {
        "unit_key": "the unit labelled (assignment_id:sentence_index:unit_index)",
        "text": "the clause as the annotator saw it",
        "label": "the annotator's label (ClassLabel: CleanSpot, DrillHole, InstallScrew, Other)",
        "annotator": "who labelled it (the name given to the annotation tool)",
        "time": "when (UTC)",
    },
}


def type_name(t: pa.DataType) -> str:
    """A short readable name of an Arrow type, for the field dictionary.

    >>> type_name(pa.list_(MES_TRIPLE))
    'list<struct<subgoal, type, value>>'
    """
    if pa.types.is_list(t):
        return f"list<{type_name(t.value_type)}>"
    if pa.types.is_struct(t):
        return "struct<" + ", ".join(f.name for f in t) + ">"
    if pa.types.is_timestamp(t):
        return "timestamp (UTC)"
    return {"large_string": "string", "bool": "bool"}.get(str(t), str(t))
