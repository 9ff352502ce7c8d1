"""The data card (``README.md``) and the Croissant description of an export.

The card has the Hugging Face YAML header (:func:`exeplan.collection.hub.card_yaml`: the Hub's metadata,
the configs and their splits, the features) and the sections of Datasheets for Datasets (Gebru et al.)
with numbers computed from the data, the structure with a field dictionary, "Bias, risks and
limitations", the version, a citation and a contact. :func:`dataset_croissant` describes the same files
for Croissant (``mlcroissant``).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from datetime import datetime
from pathlib import Path
from typing import Any, Final

import numpy as np
import pandas as pd

from exeplan import __version__
from exeplan.collection.export_schema import CLASS_LABELS, CONFIG_DESCRIPTIONS, CONFIGS, FIELDS, GOLD_TABLES, type_name
from exeplan.collection.hub import SplitFile, card_yaml, croissant
from exeplan.collection.quality import REJECT_FLAGS
from exeplan.collection.store import CorpusStore
from exeplan.workspace import Workspace

#: Who answers for the data when the export is not told (``exeplan export --contact``).
DEFAULT_CONTACT: Final = "the exeplan project's maintainers (an issue in the exeplan repository)"
CREATOR: Final = "The exeplan project"
#: The method's paper (the project's source of the tasks, HITs and metrics).
PAPER_BIBTEX: Final = """@article{liu_zhang_exeplan,
  author = {Liu, Rui and Zhang, Xiaoli},
  title = {Generating machine-executable plans from end-user's natural-language instructions},
  journal = {Knowledge-Based Systems},
  year = {2018}
}"""
#: Where each split of gold_instructions comes from (the card's structure table).
_SPLIT_SOURCES: Final[Mapping[tuple[str, str], str]] = {
    ("gold_instructions", "train"): "the crowd's gold",
    ("gold_instructions", "validation"): "the volunteers' dev set",
    ("gold_instructions", "test"): "the volunteers' lab set",
}


def _size_category(n: int) -> str:
    for limit, name in ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"),
                        (1_000_000, "100K<n<1M")):
        if n < limit:
            return name
    return "n>1M"


def _md_table(rows: list[tuple[object, ...]], header: tuple[str, ...]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _counts(series: pd.Series) -> list[tuple[object, ...]]:
    vc = series.value_counts(dropna=False)
    total = int(vc.sum())
    return [(k, int(v), f"{v / total:.1%}") for k, v in vc.items()]


def _money(x: float) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"${x:.2f}"


def _simulated(raw: Mapping[str, pd.DataFrame]) -> bool:
    return any(name in raw for name in GOLD_TABLES)


def _title(raw: Mapping[str, pd.DataFrame]) -> str:
    return f"exePlan robot instructions{' (simulated crowd)' if _simulated(raw) else ''}"


def published(workspace: Workspace) -> datetime | None:
    """The export's date: the last submission in the store (a property of the data, so a re-export of the
    same store writes the same files)."""
    when = CorpusStore(workspace).table("assignments")["submit_time"].dropna()
    return None if when.empty else pd.Timestamp(when.max()).to_pydatetime()


def store_version(workspace: Workspace) -> str:
    """The committed version of the corpus store the export was made from (``v000007``; ``flat``: the
    layout of earlier releases)."""
    return CorpusStore(workspace).snapshot().name or "flat"


def data_digest(out: Path, files: Sequence[SplitFile]) -> str:
    """SHA-256 over the data files (each file's path and SHA-256, in order): one number for the content."""
    h = hashlib.sha256()
    for f in files:
        h.update(f"{f.path} {hashlib.sha256((out / f.path).read_bytes()).hexdigest()}\n".encode())
    return h.hexdigest()


def citation(raw: Mapping[str, pd.DataFrame], when: datetime | None, version: str) -> str:
    """BibTeX for the dataset and for the method's paper."""
    year = when.year if when else "n.d."
    return (f"@misc{{exeplan_dataset,\n  author = {{{{{CREATOR}}}}},\n  title = {{{{{_title(raw)}}}}},\n"
            f"  year = {{{year}}},\n  note = {{Exported by exeplan {__version__}, dataset version {version}}}\n}}\n"
            + PAPER_BIBTEX)


def _features_cell(config: str, column: str) -> str:
    names = CLASS_LABELS.get((config, column))
    subs = {k[2]: v for k, v in CLASS_LABELS.items() if k[:2] == (config, column) and len(k) == 3}
    out = type_name(CONFIGS[config].field(column).type)
    if names:
        out += " (ClassLabel)"
    if subs:
        out += " (" + ", ".join(f"{k}: ClassLabel" for k in subs) + ")"
    return out


def _structure(files: Sequence[SplitFile], fmt: str) -> list[str]:
    """The card's "Dataset structure": configs, splits and files, how to load them, the field dictionary."""
    configs = list(dict.fromkeys(f.config for f in files))
    rows = [(f"`{f.config}`", f.split, f.rows, f"`{f.path}`", _SPLIT_SOURCES.get((f.config, f.split), ""))
            for f in files]
    reader = {"parquet": "parquet", "jsonl": "json", "csv": "csv"}[fmt]
    parts = ["## Dataset structure", "",
             "One folder per config, one file per split; `croissant.json` describes the same files (Croissant).",
             "", _md_table(rows, ("config", "split", "rows", "file", "from")), "",
             "```python",
             "import datasets",
             f'ds = datasets.load_dataset("path/to/this/folder", "{configs[0] if configs else "instructions"}")'
             "  # a DatasetDict of its splits",
             "import pyarrow.dataset",
             'table = pyarrow.dataset.dataset("path/to/this/folder/gold_instructions", '
             f'format="{reader}").to_table()  # every split of one config',
             "```", "",
             # pyarrow.dataset.dataset(folder) alone cannot read the folder: it takes README.md for data and
             # guesses one schema from the first file, while each config has its own columns. A union of
             # the configs unifies them (a column name has one type across the export).
             "The whole folder as one `pyarrow.dataset`: a union of the configs, a `config` column from the folder "
             "names, each config's columns side by side (null in another config's rows):", "",
             "```python",
             "import glob",
             "import pyarrow.dataset",
             'folder = "path/to/this/folder"',
             f"configs = {configs!r}",
             "export = pyarrow.dataset.dataset([",
             f'    pyarrow.dataset.dataset(sorted(glob.glob(f"{{folder}}/{{c}}/*.{fmt}")), format="{reader}",',
             '                            partitioning=["config"], partition_base_dir=folder)',
             "    for c in configs])",
             'gold = export.to_table(filter=pyarrow.dataset.field("config") == "gold_instructions")',
             "```", ""]
    if fmt == "csv":
        parts += ["In CSV, lists and structs (`world`, `subgoals`, `mes`, `qc_flags`, ...) are JSON text; the "
                  "Parquet and JSON Lines exports keep them nested.", ""]
    parts += ["### Field dictionary", ""]
    for c in configs:
        parts += [f"`{c}`: {CONFIG_DESCRIPTIONS[c]}", "",
                  _md_table([(f"`{f.name}`", _features_cell(c, f.name), FIELDS[c][f.name]) for f in CONFIGS[c]],
                            ("field", "type", "description")), ""]
    labels = sorted({(", ".join(v)) for v in CLASS_LABELS.values()})
    parts += ["Labels are Hugging Face `ClassLabel` features (`dataset_info` in the header); the files hold the "
              "class names, which `datasets` turns into class ids in the order given: " + "; ".join(labels) + ".",
              ""]
    return parts


def _bias(raw: Mapping[str, pd.DataFrame]) -> list[str]:
    from exeplan.collection.volunteers import HERE

    agreement = json.loads((HERE / "agreement.json").read_text(encoding="utf-8"))["all"]
    simulated = _simulated(raw)
    crowd = ("**The crowd is simulated.** exeplan's simulator wrote every crowd text and its gold from phrase "
             "banks and habits it was programmed with; a model trained on it learns that generator, and the gold "
             "is right by construction, not by reading. Report results on it as \"on the simulated crowd\"."
             if simulated else
             "The crowd's texts are AMT workers' answers to one HIT design; workers who take such HITs are not a "
             "sample of the people who will instruct a robot.")
    return ["## Bias, risks and limitations", "",
            f"- {crowd}",
            "- **The volunteers' texts (the validation and test splits of `gold_instructions`) were not written by "
            "people.** Each of the 22 writers is an AI language-model agent asked to write as one kind of person "
            "(a first-time user, a terse operator, a non-native speaker, ...), blind to the code and the crowd; "
            "their texts are more regular than a real crowd's and share the model's habits. Their gold was read "
            f"twice (the whole gold agreed on {agreement['gold_exact']:.1%} of the 660 instructions, Krippendorff's "
            f"alpha on MES {agreement['alpha_mes']:.3f}) and settled by a third reader.",
            "- One domain: English instructions for one robot workcell (drill a hole, clean a spot, install a screw "
            "at three spots of a board, eight tools). It is not a general instruction-following corpus, and a "
            "model's numbers on it say little about other robots or tasks.",
            "- Quality control is heuristic: a rejecting flag can mark an honest answer and spam can pass "
            "unflagged. Flagged rows are kept and marked; filter on `rejecting_flag`, not on the warnings.",
            "- Privacy: worker IDs are salted hashes, linkable across exports of the same workspace; the scrubber "
            "removes e-mail addresses and phone numbers only, so a name or another detail typed into an answer "
            "stays. Do not use the data to judge or identify workers.",
            "- Human labels (`labels`, where present) come from the project's annotation tool without a second "
            "annotator: no agreement is measured for them.", ""]


def data_card(workspace: Workspace, raw: Mapping[str, pd.DataFrame], out: Path, files: Sequence[SplitFile], fmt: str,
              *, contact: str | None = None) -> str:
    """The data card (README.md) of an export in ``out`` whose split files are ``files`` (already written)."""
    store = CorpusStore(workspace)
    a = store.table("assignments")
    flags = store.table("qc_flags")
    simulated = _simulated(raw)
    parts = [*_card_head(raw, files, fmt, simulated), *_structure(files, fmt), *_composition(raw, files, len(a)),
             *_labels(raw), *_quality_flags(flags, len(a)), *_collection_process(a, raw["workers"]),
             *_preprocessing(raw, flags, len(a), simulated), *_bias(raw),
             *_card_tail(workspace, raw, out, files, fmt, contact)]
    return "\n".join(parts)


def _card_head(raw: Mapping[str, pd.DataFrame], files: Sequence[SplitFile], fmt: str, simulated: bool) -> list[str]:
    """The card's Hugging Face YAML header, its title and what the data is."""
    n_main = len(raw["instructions"]) + len(raw["mes_answers"])
    crowd_creator = "machine-generated" if simulated else "crowdsourced"
    annotators = ["machine-generated", *(["expert-generated"] if "labels" in raw else [])]
    yaml = card_yaml(files, fmt, {
        "language": ["en"], "license": "cc-by-4.0", "pretty_name": _title(raw),
        "annotations_creators": annotators,
        "language_creators": sorted({crowd_creator, "machine-generated"}),
        "multilinguality": ["monolingual"], "size_categories": [_size_category(n_main)],
        "source_datasets": ["original"], "task_categories": ["text-classification", "text-generation"],
        "task_ids": ["multi-class-classification"],
        "tags": ["robotics", "instruction-following", "crowdsourcing", "amazon-mechanical-turk"]})
    parts = ["---", yaml.rstrip("\n"), "---", "",
             f"# exePlan robot instructions{' (simulated crowd)' if simulated else ''}", "",
             "Natural-language instructions for an industrial robot (drill a hole, clean a spot, install a "
             "screw at one of three spots of a board), collected with the two Amazon Mechanical Turk HITs of "
             "Liu & Zhang, *Generating machine-executable plans from end-user's natural-language "
             f"instructions*, and exported by exeplan {__version__}.", ""]
    if simulated:
        parts += ["> **Simulated data.** These answers were written by exeplan's simulated crowd (a "
                  "population of workers with their own habits, including spammers) and went through the "
                  "same ingest as real AMT batch results. Report results on it as \"on the simulated crowd\".",
                  ""]
    return parts


def _composition(raw: Mapping[str, pd.DataFrame], files: Sequence[SplitFile], n_assignments: int) -> list[str]:
    """Motivation and Composition: the tables' sizes, instructions per task and spot, MES answers."""
    instructions, sentences, mes = raw["instructions"], raw["sentences"], raw["mes_answers"]
    gold = {f.split: f.rows for f in files if f.config == "gold_instructions"}
    n_sent = len(sentences)
    parts = ["## Motivation", "",
             "The corpus trains and evaluates systems that turn end users' instructions into "
             "machine-executable robot plans: sentence-level sub-goal classification (DrillHole, CleanSpot, "
             "InstallScrew, Other), plan (task) identification and the extraction of the method execution "
             "specification (MES: location, actions, tool, requirement, precondition). It was made to "
             "reproduce the paper's evaluation; there is no public copy of the paper's own corpus.", "",
             "## Composition", "",
             _md_table([("instructions (plan-level answers)", len(instructions)),
                        ("sentences of the instructions", n_sent),
                        ("MES answers (one per MES type and assignment)", len(mes)),
                        ("assignments (all HITs)", n_assignments), ("workers", len(raw["workers"])),
                        *((f"gold instructions, {split} ({_SPLIT_SOURCES[('gold_instructions', split)]})", n)
                          for split, n in gold.items())],
                       ("table", "rows")), ""]
    if len(instructions):
        by = instructions.groupby(["task", "spot"], dropna=False).size().reset_index(name="n")
        parts += ["Instructions per task and spot:", "",
                  _md_table([(t, s, n) for t, s, n in by.itertuples(index=False)], ("task", "spot", "n")), "",
                  f"Sentences per instruction: mean {n_sent / len(instructions):.2f}; characters per "
                  f"instruction: median {int(instructions['text'].str.len().median())}.", ""]
    if len(mes):
        parts += ["MES answers per sub-goal and type:", "",
                  _md_table([(g, t, n) for (g, t), n in mes.groupby(["subgoal", "mes_type"], dropna=False)
                             .size().items()], ("subgoal", "mes_type", "n")), ""]
    return parts


def _labels(raw: Mapping[str, pd.DataFrame]) -> list[str]:
    """The Labels section: gold clause labels, plan types, spam, and the labels people made."""
    parts = ["### Labels", ""]
    if "gold_units" in raw:
        parts += ["Gold clause labels (`gold_units`, written by the simulator):", "",
                  _md_table(_counts(raw["gold_units"]["label"]), ("label", "units", "share")), ""]
    if "gold_instructions" in raw:
        g = raw["gold_instructions"]
        parts += ["Gold plan type (`gold_instructions.task`):", "",
                  _md_table(_counts(g["task"]), ("task", "instructions", "share")), ""]
        if "is_spam" in g:
            parts += [f"Spam instructions by construction: {int(g['is_spam'].sum())} of {len(g)}.", ""]
    if "gold_workers" in raw:
        gw = raw["gold_workers"]
        parts += [f"Spammers among the workers (gold): {int(gw['is_spammer'].sum())} of {len(gw)}.", ""]
    if "labels" in raw and "label" in raw["labels"]:
        parts += ["Labels made by people (`labels`):", "",
                  _md_table(_counts(raw["labels"]["label"]), ("label", "units", "share")), ""]
    if not any(n in raw for n in (*GOLD_TABLES, "labels")):
        parts += ["No labels are included in this export.", ""]
    return parts


def _quality_flags(flags: pd.DataFrame, n_assignments: int) -> list[str]:
    """The quality-control flags, each with its count, share and severity."""
    per_flag = flags.groupby("flag")["assignment_id"].nunique().sort_values(ascending=False)
    return ["Quality-control flags (an assignment may have several; share of all assignments):", "",
            _md_table([(f, int(n), f"{n / n_assignments:.1%}", "reject" if f in REJECT_FLAGS else "warn")
                       for f, n in per_flag.items()], ("flag", "assignments", "share", "severity")), ""]


def _collection_process(a: pd.DataFrame, workers: pd.DataFrame) -> list[str]:
    """The Collection process: the two HIT types, rewards, times, effective pay and statuses."""
    plan = a[a["question_type"] == "plan"]
    mes_a = a[a["question_type"] == "mes"]
    secs = a["work_time_s"].astype(float)
    total_hours = secs.sum() / 3600
    pay_overall = a["reward_usd"].sum() / total_hours if total_hours else float("nan")
    pay_workers = workers["hourly_pay_usd"].dropna()
    rewards = a.groupby("question_type")["reward_usd"].agg(["min", "max", "count"])
    times = a.groupby("question_type")["work_time_s"].agg(["median", "mean"])
    when = a["submit_time"].dropna()
    return ["## Collection process", "",
            "Two HIT types: plan level (\"For instructing a robot to perform the task '<task> at the <spot> "
            "spot', please give your step-by-step instructions\", one batch row per task x spot) and MES "
            "level (the five MES types for one sub-goal). "
            f"{len(plan)} plan-level and {len(mes_a)} MES-level assignments"
            + (f", submitted {when.min():%Y-%m-%d} to {when.max():%Y-%m-%d}" if len(when) else "") + ".", "",
            _md_table([(q, _money(r["min"]) + ("" if r["min"] == r["max"] else f" to {_money(r['max'])}"),
                        int(r["count"]), f"{times.loc[q, 'median']:.0f} s", f"{times.loc[q, 'mean']:.0f} s")
                       for q, r in rewards.iterrows()],
                      ("question type", "reward", "assignments", "median time", "mean time")), "",
            f"Effective pay: {_money(pay_overall)} per hour over all assignments (total reward "
            f"{_money(float(a['reward_usd'].sum()))} for {total_hours:.1f} hours of work); per worker, median "
            f"{_money(float(pay_workers.median()) if len(pay_workers) else float('nan'))} per hour. "
            f"Median time per assignment: {secs.median():.0f} s.", "",
            "Statuses: " + ", ".join(f"{k} {v}" for k, v in a["status"].value_counts().items()) + ".", ""]


def _preprocessing(raw: Mapping[str, pd.DataFrame], flags: pd.DataFrame, n_assignments: int,
                   simulated: bool) -> list[str]:
    """Preprocessing and labelling: ingest, sentence splitting, quality control, privacy."""
    reject_share = (flags[flags["flag"].isin(REJECT_FLAGS)]["assignment_id"].nunique() / n_assignments
                    if n_assignments else 0)
    return ["## Preprocessing and labelling", "",
            "Batch-results CSVs were ingested with `exeplan collection ingest` (validation of every row, "
            "assignments keyed by AssignmentId). HTML in answers was reduced to plain text; answers longer "
            "than 20,000 characters were kept out of the corpus. Instructions were split into sentences at "
            "., ! or ? followed by white space, and at line breaks. Quality control flagged "
            f"{reject_share:.1%} of the assignments with a rejecting flag (rushed, i.e. too fast with a low "
            "approval rate; empty, gibberish, off "
            "topic, copied prompt, near duplicate, oversized); flagged rows are kept and marked "
            "(`instructions.qc_flags`, `rejecting_flag`), not removed. "
            + ("Gold labels come from the simulator, which knows what each generated clause says. "
               if simulated else "")
            + ("Human labels (`labels`) were made in exeplan's annotation tool. " if "labels" in raw else ""),
            "",
            "Privacy: worker IDs are replaced by salted HMAC-SHA256 hashes (`worker_hash`, stable within "
            "this workspace); e-mail addresses and phone numbers in free text are replaced by `[email]` and "
            "`[phone]`.", ""]


def _card_tail(workspace: Workspace, raw: Mapping[str, pd.DataFrame], out: Path, files: Sequence[SplitFile],
               fmt: str, contact: str | None) -> list[str]:
    """Uses, Distribution, Maintenance, Version, Citation and Contact."""
    published_at = published(workspace)
    version = __version__
    return ["## Uses", "",
            "Training and evaluating sub-goal classifiers, plan identification and MES extraction for "
            "instruction-to-plan systems; studying crowd quality control. Not suitable for judging "
            "real workers, and (being about one robot workcell) not a general instruction corpus.", "",
            "## Distribution", "",
            "Files: " + ", ".join(f"`{f.path}`" for f in files) + "; `croissant.json` (Croissant 1.1) describes "
            "them. License: CC BY 4.0.", "",
            "## Maintenance", "",
            "Regenerate with `exeplan export --format " + fmt + "` from the workspace's store; the "
            "exeplan project maintains the code. Re-exports from the same workspace keep the same worker "
            "hashes.", "",
            "## Version", "",
            f"Dataset version {version} (exeplan {__version__}), from corpus store version "
            f"{store_version(workspace)}"
            + (f", last submission {published_at:%Y-%m-%d}" if published_at else "")
            + f". SHA-256 of the data files: `{data_digest(out, files)}`.", "",
            "## Citation", "",
            "```bibtex", citation(raw, published_at, version), "```", "",
            "## Contact", "",
            f"Questions and corrections: {contact or DEFAULT_CONTACT}.", ""]


def dataset_croissant(workspace: Workspace, raw: Mapping[str, pd.DataFrame], files: Sequence[SplitFile],
                      fmt: str) -> dict[str, Any]:
    """The Croissant JSON-LD of an export (:func:`exeplan.collection.hub.croissant`) with the card's name,
    description, citation and version."""
    when = published(workspace)
    description = ("Natural-language instructions for an industrial robot (drill a hole, clean a spot, install a "
                   "screw), collected with the two AMT HITs of Liu & Zhang's exePlan method, with gold plans; "
                   + ("the crowd is exeplan's simulated crowd; " if _simulated(raw) else "")
                   + "the validation and test splits of gold_instructions are the volunteers' dev and lab sets, "
                   "written by AI language-model agents (see the data card). Exported by exeplan "
                   f"{__version__} from corpus store version {store_version(workspace)}.")
    return croissant(files, fmt, name=_title(raw).replace(" ", "-").replace("(", "").replace(")", ""),
                     description=description, citation=citation(raw, when, __version__), version=__version__,
                     published=when, creator=CREATOR)
