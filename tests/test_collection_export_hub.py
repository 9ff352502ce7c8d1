"""The export as a Hugging Face and Croissant dataset (issue 19 item 4), with the network shut.

A small simulated crowd (every config: the store's tables, the crowd's gold, labels a person made) is
exported in each format; ``datasets.load_dataset`` must load every config with the features the card
declares (``ClassLabel`` for labels) and its splits, ``mlcroissant`` must validate ``croissant.json`` and
read the same records from it, and ``pyarrow.dataset`` must read every config's folder. The Hugging Face
libraries are offline (``tests/conftest.py`` sets ``HF_DATASETS_OFFLINE`` and ``HF_HUB_OFFLINE``), and
every socket connection fails while they run: nothing may come from the network.
"""

from __future__ import annotations

import json
import re
import socket
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import pytest
import yaml

from exeplan.annotation.data import save_label
from exeplan.cli import main as exeplan
from exeplan.collection.crowd import simulate_crowd
from exeplan.collection.export import export_dataset
from exeplan.collection.export_schema import CLASS_LABELS, CONFIGS, FIELDS
from exeplan.collection.hub import features
from exeplan.collection.store import CorpusStore
from exeplan.collection.volunteers import read_split
from exeplan.workspace import Workspace
from exeplan.world import World

READERS = {"parquet": "parquet", "jsonl": "json", "csv": "csv"}


@pytest.fixture
def no_network(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every attempt to open a connection fails (the libraries would otherwise try a Hub or a context URL)."""
    def refuse(*_a: Any, **_k: Any) -> None:
        raise OSError("the network is shut in this test")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


@pytest.fixture(scope="module")
def crowd_ws(tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    ws = Workspace(tmp_path_factory.mktemp("hub") / "ws")
    simulate_crowd(ws, workers=30, seed=3, volunteers=0)
    CorpusStore(ws).ingest(sorted(ws.crowd.glob("*_batch_*.csv")))
    units = pd.read_parquet(ws.crowd / "gold_units.parquet").head(3)
    for u in units.itertuples(index=False):
        save_label(ws, f"{u.assignment_id}:{u.sentence_index}:{u.unit_index}", u.text, u.label, "tester",
                   when=pd.Timestamp("2026-01-02T03:04:05Z").to_pydatetime())
    return ws


@pytest.fixture(scope="module")
def exports(crowd_ws: Workspace, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("exports")
    out = {}
    for fmt in READERS:
        out[fmt] = root / fmt
        export_dataset(crowd_ws, out[fmt], fmt=fmt)  # type: ignore[arg-type]
    return out


def header(out: Path) -> dict[str, Any]:
    return yaml.safe_load((out / "README.md").read_text(encoding="utf-8").split("---\n")[1])


def configs(out: Path) -> dict[str, dict[str, str]]:
    return {c["config_name"]: {f["split"]: f["path"] for f in c["data_files"]} for c in header(out)["configs"]}


def test_every_config_and_split_is_exported(exports: dict[str, Path]) -> None:
    out = exports["parquet"]
    found = configs(out)
    assert list(found) == list(CONFIGS)  # every config, simulated gold and human labels included
    assert found["gold_instructions"] == {s: f"gold_instructions/{s}.parquet" for s in ("train", "validation", "test")}
    assert all(splits == {"train": f"{c}/train.parquet"} for c, splits in found.items() if c != "gold_instructions")
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert on_disk == {"README.md", "croissant.json", *(p for s in found.values() for p in s.values())}


@pytest.mark.parametrize("fmt", list(READERS))
def test_load_dataset_loads_every_config_typed_with_its_splits(exports: dict[str, Path], fmt: str, tmp_path: Path,
                                                               no_network: None) -> None:
    import datasets

    out = exports[fmt]
    for config, splits in configs(out).items():
        ds = datasets.load_dataset(str(out), config, cache_dir=str(tmp_path / "cache"))
        assert list(ds) == list(splits), config
        for split in splits:
            assert ds[split].features == features(config, fmt), (config, split)
            assert ds[split].num_rows == pq.read_metadata(exports["parquet"] / config / f"{split}.parquet").num_rows
    gold = datasets.load_dataset(str(out), "gold_instructions", cache_dir=str(tmp_path / "cache"))
    assert (gold["validation"].num_rows, gold["test"].num_rows) == (len(read_split("dev")), len(read_split("lab")))
    first = read_split("lab")[0]
    row = gold["test"][0]
    task = gold["test"].features["task"]
    assert isinstance(task, datasets.ClassLabel) and task.int2str(row["task"]) == first["gold"]["task"]
    if fmt != "csv":  # CSV holds lists and structs as JSON text
        subgoals = gold["test"].features["subgoals"].feature
        assert [subgoals.int2str(i) for i in row["subgoals"]] == first["gold"]["subgoals"]
        assert row["world"] == World.from_json(first["world"]).to_json()  # nested, not a JSON string
    else:
        assert json.loads(row["world"]) == World.from_json(first["world"]).to_json()
    units = datasets.load_dataset(str(out), "gold_units", split="train", cache_dir=str(tmp_path / "cache"))
    names = pd.read_parquet(exports["parquet"] / "gold_units" / "train.parquet")["label"].tolist()
    assert units.features["label"].names == list(CLASS_LABELS[("gold_units", "label")])
    assert [units.features["label"].int2str(i) for i in units["label"]] == names


def test_the_crowds_gold_is_the_train_split_with_its_world(exports: dict[str, Path], crowd_ws: Workspace) -> None:
    train = pd.read_parquet(exports["parquet"] / "gold_instructions" / "train.parquet")
    raw = pd.read_parquet(crowd_ws.crowd / "gold_instructions.parquet")
    assert list(train["instruction_id"]) == list(raw["assignment_id"]) and set(train["source"]) == {"crowd"}
    texts = pd.read_parquet(exports["parquet"] / "instructions" / "train.parquet").set_index("instruction_id")["text"]
    assert (train.set_index("instruction_id")["text"] == texts.reindex(train["instruction_id"])).all()
    rows = pq.read_table(exports["parquet"] / "gold_instructions" / "train.parquet").to_pylist()
    assert rows[0]["world"] == World.from_json(json.loads(raw.iloc[0]["world_json"])).to_json()
    honest = next(r for r in rows if not r["is_spam"])
    spot = honest["spot"]
    assert honest["goal"][spot] is not None and honest["goal"]["center" if spot != "center" else "upper-right"] is None
    assert train[train["is_spam"]]["goal"].isna().all()
    assert not set(train["writer"]) & set(pd.read_parquet(crowd_ws.crowd / "gold_workers.parquet")["worker_id"])


def test_croissant_validates_and_reads_the_same_records(exports: dict[str, Path], no_network: None) -> None:
    import mlcroissant as mlc

    for fmt, out in exports.items():
        dataset = mlc.Dataset(jsonld=out / "croissant.json")  # raises mlc.ValidationError on an error
        assert not dataset.metadata.issues.errors and not dataset.metadata.issues.warnings, fmt
        for config, splits in configs(out).items():
            records = list(dataset.records(config))
            per_split: dict[str, int] = {}
            for r in records:
                split = r[f"{config}/split"].decode()
                per_split[split] = per_split.get(split, 0) + 1
            expected = {s: pq.read_metadata(exports["parquet"] / config / f"{s}.parquet").num_rows for s in splits}
            assert per_split == expected, (fmt, config)
        labels = {r["gold_units/label"].decode() for r in dataset.records("gold_units")}
        assert labels <= set(CLASS_LABELS[("gold_units", "label")])
    doc = json.loads((exports["parquet"] / "croissant.json").read_text(encoding="utf-8"))
    assert doc["citeAs"].startswith("@misc{exeplan_dataset") and doc["version"] and doc["license"]


@pytest.mark.parametrize("fmt", list(READERS))
def test_pyarrow_dataset_reads_every_config_folder(exports: dict[str, Path], fmt: str) -> None:
    out = exports[fmt]
    for config, splits in configs(out).items():
        table = pads.dataset(out / config, format=READERS[fmt]).to_table()
        rows = sum(pq.read_metadata(exports["parquet"] / config / f"{s}.parquet").num_rows for s in splits)
        assert table.num_rows == rows, config
        if fmt == "parquet":
            assert table.schema.equals(CONFIGS[config]), config
        else:
            assert set(table.column_names) == set(CONFIGS[config].names), config


def test_a_column_name_has_one_type_across_the_configs() -> None:
    types: dict[str, set[str]] = {}
    for schema in CONFIGS.values():
        for f in schema:
            types.setdefault(f.name, set()).add(str(f.type))
    assert {n: t for n, t in types.items() if len(t) > 1} == {}
    pa.unify_schemas(list(CONFIGS.values()))  # what a union of the configs needs


@pytest.mark.parametrize("fmt", list(READERS))
def test_pyarrow_dataset_reads_the_whole_folder_as_the_card_says(exports: dict[str, Path], fmt: str) -> None:
    out = exports[fmt]
    text = (out / "README.md").read_text(encoding="utf-8")
    snippet = re.findall(r"```python\n(.*?)```", text, re.S)[-1]
    assert "The whole folder as one `pyarrow.dataset`" in text and 'format="' + READERS[fmt] + '"' in snippet
    scope: dict[str, Any] = {}
    exec(snippet.replace("path/to/this/folder", out.as_posix()), scope)  # the card's own code, as a user runs it
    whole = scope["export"].to_table()
    expected = {c: sum(pq.read_metadata(exports["parquet"] / c / f"{s}.parquet").num_rows for s in splits)
                for c, splits in configs(out).items()}
    assert {r["values"]: r["counts"] for r in pc.value_counts(whole["config"]).to_pylist()} == expected
    columns = {f.name for schema in CONFIGS.values() for f in schema}
    assert set(whole.column_names) == columns | {"config"}
    if fmt == "parquet":  # the files' own types (JSON and CSV types are what pyarrow infers)
        for schema in CONFIGS.values():
            for f in schema:
                assert whole.schema.field(f.name).type == f.type, f.name
    gold = scope["gold"]
    assert gold.num_rows == expected["gold_instructions"] and set(gold["config"].to_pylist()) == {"gold_instructions"}
    assert sorted(gold["text"].to_pylist()) == sorted(
        pads.dataset(out / "gold_instructions", format=READERS[fmt]).to_table()["text"].to_pylist())


def test_card_has_the_field_dictionary_bias_citation_contact_and_version(crowd_ws: Workspace,
                                                                         tmp_path: Path) -> None:
    from huggingface_hub import DatasetCard

    out = tmp_path / "e"
    export_dataset(crowd_ws, out, contact="Jane Roe, robots@lab.example")
    card = DatasetCard.load(out / "README.md")  # the Hub's own reader
    assert card.data.license == "cc-by-4.0" and len(card.data.dataset_info) == len(CONFIGS)
    text = (out / "README.md").read_text(encoding="utf-8")
    for config, columns in FIELDS.items():
        for column, description in columns.items():
            assert f"| `{column}` |" in text and description in text, (config, column)
    for section in ("## Bias, risks and limitations", "## Citation", "## Contact", "## Version",
                    "### Field dictionary"):
        assert section in text
    assert "were not written by people" in text and "The crowd is simulated" in text
    assert "@article{liu_zhang_exeplan" in text and "Questions and corrections: Jane Roe, robots@lab.example." in text
    version = CorpusStore(crowd_ws).snapshot().name
    assert f"from corpus store version {version}" in text


def test_a_reexport_is_byte_identical_and_replaces_what_an_earlier_one_wrote(crowd_ws: Workspace,
                                                                             tmp_path: Path) -> None:
    out = tmp_path / "e"
    out.mkdir()
    (out / "instructions.parquet").write_bytes(b"the flat layout of an earlier release")
    (out / "notes.txt").write_text("mine")
    export_dataset(crowd_ws, out)
    first = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert not (out / "instructions.parquet").exists() and (out / "notes.txt").read_text() == "mine"
    export_dataset(crowd_ws, tmp_path / "again")
    again = {p.relative_to(tmp_path / "again"): p.read_bytes() for p in (tmp_path / "again").rglob("*") if p.is_file()}
    assert {p.relative_to(out): b for p, b in first.items() if p.name != "notes.txt"} == again
    export_dataset(crowd_ws, out, fmt="jsonl")  # another format into the same folder: no Parquet left behind
    assert not list(out.rglob("*.parquet")) and (out / "gold_instructions" / "test.jsonl").exists()


def test_the_command_says_where_the_croissant_file_is(crowd_ws: Workspace, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    assert exeplan(["export", "--workspace", str(crowd_ws.root), "--out", str(tmp_path / "cli")]) == 0
    stdout = capsys.readouterr().out
    assert "gold_instructions: " in stdout and " rows (train " in stdout and ", validation 330, test 330)" in stdout
    assert f"Croissant: {tmp_path / 'cli' / 'croissant.json'}" in stdout


def test_the_command_prints_one_json_summary_and_quiet_drops_the_per_config_lines(
        crowd_ws: Workspace, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert exeplan(["export", "--workspace", str(crowd_ws.root), "--out", str(tmp_path / "j"), "--json"]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    summary = json.loads(line)
    assert summary["command"] == "export" and summary["croissant"] == str(tmp_path / "j" / "croissant.json")
    assert summary["splits"]["gold_instructions"]["test"] == len(read_split("lab"))
    assert set(summary["rows"]) == set(configs(tmp_path / "j"))
    assert exeplan(["export", "--workspace", str(crowd_ws.root), "--out", str(tmp_path / "q"), "--quiet"]) == 0
    (line,) = capsys.readouterr().out.splitlines()
    assert line.startswith(f"wrote {tmp_path / 'q'} (data card: ")
