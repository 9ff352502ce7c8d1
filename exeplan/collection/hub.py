"""The export's machine-readable descriptions: Hugging Face features and card YAML, and a Croissant file.

- :func:`features` -- a config's ``datasets.Features``: the Arrow schema of
  :mod:`exeplan.collection.export_schema`, label columns as ``ClassLabel`` (the files hold the class
  names; ``datasets`` turns them into class ids when it loads them).
- :func:`card_yaml` -- the data card's YAML header, written with ``huggingface_hub.DatasetCardData``:
  the Hub's metadata, one ``configs`` entry per config with its split files, and ``dataset_info``
  (features and split sizes) from ``datasets.DatasetInfosDict``.
- :func:`croissant` -- ``croissant.json`` (Croissant 1.1, written with ``mlcroissant``): a file set per
  config, a record set per config whose ``split`` field comes from the file name, the splits and the
  class names as enumerations that the label fields reference.

These need the ``export`` extra (``datasets``, ``huggingface_hub``, ``mlcroissant``), imported here only
when called. Nothing is fetched: the descriptions are built from the files on disk.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import TYPE_CHECKING, Any, Final

import pyarrow as pa

from exeplan.collection.export_schema import CLASS_LABELS, CONFIG_DESCRIPTIONS, CONFIGS, FIELDS, SPLITS

if TYPE_CHECKING:
    import datasets

#: The encoding format of each file format (Croissant's ``encodingFormat``).
ENCODINGS: Final[Mapping[str, str]] = {"parquet": "application/x-parquet", "jsonl": "application/jsonlines",
                                       "csv": "text/csv"}


@dataclass(frozen=True, slots=True)
class SplitFile:
    """One exported file: its config, split, path relative to the export folder and row count."""

    config: str
    split: str
    path: str
    rows: int
    num_bytes: int


def _nested(t: pa.DataType) -> bool:
    return pa.types.is_list(t) or pa.types.is_struct(t)


def features(config: str, fmt: str = "parquet") -> datasets.Features:
    """The ``datasets.Features`` of ``config``'s files in format ``fmt``.

    CSV cannot hold lists or structs: there they are JSON text, and their feature is a string.
    """
    import datasets

    schema = CONFIGS[config]
    if fmt == "csv":
        schema = pa.schema([pa.field(f.name, pa.string()) if _nested(f.type) else f for f in schema])
    out = datasets.Features.from_arrow_schema(schema)
    for path, names in CLASS_LABELS.items():
        if path[0] != config or (fmt == "csv" and _nested(CONFIGS[config].field(path[1]).type)):
            continue
        label = datasets.ClassLabel(names=list(names))
        column = path[1]
        if len(path) == 2:
            out[column] = datasets.List(label) if isinstance(out[column], datasets.List) else label
        else:  # a field of the structs of a list column (gold_instructions.mes.subgoal)
            out[column].feature[path[2]] = label
    return out


def card_yaml(files: Sequence[SplitFile], fmt: str, metadata: Mapping[str, Any]) -> str:
    """The YAML header (without the ``---`` lines) of the data card, by ``huggingface_hub.DatasetCardData``.

    ``metadata`` holds the Hub's card fields (``license``, ``pretty_name``, ``size_categories``, ...);
    ``configs`` and ``dataset_info`` are made here from ``files``.
    """
    import datasets
    from datasets.info import DatasetInfosDict
    from huggingface_hub import DatasetCardData

    by_config: dict[str, list[SplitFile]] = {}
    for f in files:
        by_config.setdefault(f.config, []).append(f)
    configs = [{"config_name": name, "data_files": [{"split": f.split, "path": f.path} for f in fs],
                **({"default": True} if i == 0 else {})} for i, (name, fs) in enumerate(by_config.items())]
    card = DatasetCardData(**metadata, configs=configs)
    infos = DatasetInfosDict({
        name: datasets.DatasetInfo(
            config_name=name, features=features(name, fmt),
            splits=datasets.SplitDict({f.split: datasets.SplitInfo(name=f.split, num_bytes=f.num_bytes,
                                                                   num_examples=f.rows) for f in fs}),
            dataset_size=sum(f.num_bytes for f in fs))
        for name, fs in by_config.items()})
    infos.to_dataset_card_data(card)
    return card.to_yaml()


# --- Croissant -----------------------------------------------------------------------------------------

def _data_type(t: pa.DataType) -> Any:
    import mlcroissant as mlc

    if pa.types.is_list(t):
        return _data_type(t.value_type)
    if pa.types.is_boolean(t):
        return mlc.DataType.BOOL
    if pa.types.is_integer(t):
        return mlc.DataType.INTEGER
    if pa.types.is_floating(t):
        return mlc.DataType.FLOAT
    if pa.types.is_timestamp(t):
        return mlc.DataType.DATETIME
    return mlc.DataType.TEXT




def _enum_id(names: tuple[str, ...]) -> str:
    return "classes_" + "_".join(n.lower() for n in names)


def _json_path(parts: Sequence[str]) -> str:
    # A quoted name where it is not a plain identifier ("upper-right").
    return ".".join(p if re.fullmatch(r"[A-Za-z_]\w*", p) else f"'{p}'" for p in parts)


def _field(config: str, file_set: str, column: str, t: pa.DataType, fmt: str, description: str) -> Any:
    """The Croissant field of one column (sub-fields for a struct; an array for a list)."""
    import mlcroissant as mlc

    fid = f"{config}/{column}"
    source = mlc.Source(file_set=file_set, extract=mlc.Extract(column=column))
    if fmt == "csv" and _nested(t):
        return mlc.Field(id=fid, name=column, description=description + " (JSON text in CSV)",
                         data_types=[mlc.DataType.TEXT], source=source)
    labels = CLASS_LABELS.get((config, column))
    references = mlc.Source(field=f"{_enum_id(labels)}/name") if labels else None
    if pa.types.is_struct(t) or (pa.types.is_list(t) and pa.types.is_struct(t.value_type)):
        return mlc.Field(id=fid, name=column, description=description, data_types=[],
                         is_array=pa.types.is_list(t) or None, array_shape="-1" if pa.types.is_list(t) else None,
                         sub_fields=_sub_fields(config, file_set, column, t, ()))
    return mlc.Field(id=fid, name=column, description=description, data_types=[_data_type(t)], source=source,
                     references=references, is_array=pa.types.is_list(t) or None,
                     array_shape="-1" if pa.types.is_list(t) else None)


def _sub_fields(config: str, file_set: str, column: str, t: pa.DataType, parents: tuple[str, ...]) -> list[Any]:
    import mlcroissant as mlc

    many = pa.types.is_list(t)
    struct = t.value_type if many else t
    out = []
    for f in struct:
        parts = (*parents, f.name)
        fid = "/".join((config, column, *parts))
        if pa.types.is_struct(f.type):
            out.append(mlc.Field(id=fid, name=f.name, data_types=[],
                                 sub_fields=_sub_fields(config, file_set, column, f.type, parts)))
            continue
        path = ("[*]." if many else "") + _json_path(parts)
        labels = CLASS_LABELS.get((config, column, f.name))
        out.append(mlc.Field(
            id=fid, name=f.name, data_types=[_data_type(f.type)],
            source=mlc.Source(file_set=file_set, extract=mlc.Extract(column=column),
                              transforms=[mlc.Transform(json_path=path)]),
            references=mlc.Source(field=f"{_enum_id(labels)}/name") if labels else None,
            is_array=(many or pa.types.is_list(f.type)) or None,
            array_shape="-1" if many or pa.types.is_list(f.type) else None))
    return out


def croissant(files: Sequence[SplitFile], fmt: str, *, name: str, description: str, citation: str,
              version: str, published: datetime | None, creator: str) -> dict[str, Any]:
    """The Croissant JSON-LD of an export (validated by ``mlcroissant`` as it is built).

    Raises
    ------
    ValueError
        If ``mlcroissant`` finds an error in the description (a bug here, not in the data).
    """
    import mlcroissant as mlc

    ext = files[0].path.rsplit(".", 1)[-1] if files else fmt
    configs = list(dict.fromkeys(f.config for f in files))
    distribution = [mlc.FileSet(id=f"{c}-files", name=f"{c}-files", encoding_formats=[ENCODINGS[fmt]],
                                includes=[f"{c}/*.{ext}"], description=f"the {c} config's split files")
                    for c in configs]
    enums = [mlc.RecordSet(id=_enum_id(names), name=_enum_id(names), key=[f"{_enum_id(names)}/name"],
                           description="class names: " + ", ".join(names),
                           fields=[mlc.Field(id=f"{_enum_id(names)}/name", name="name",
                                             data_types=[mlc.DataType.TEXT])],
                           data=[{f"{_enum_id(names)}/name": n} for n in names])
             for names in dict.fromkeys(v for k, v in CLASS_LABELS.items() if k[0] in configs)]
    record_sets = list(enums)
    for c in configs:
        present = [s for s in SPLITS if any(f.config == c and f.split == s for f in files)]
        record_sets.append(mlc.RecordSet(
            id=f"{c}_splits", name=f"{c}_splits", data_types=[mlc.DataType.SPLIT], key=[f"{c}_splits/name"],
            description=f"the splits of {c}",
            fields=[mlc.Field(id=f"{c}_splits/name", name="name", data_types=[mlc.DataType.TEXT])],
            data=[{f"{c}_splits/name": s} for s in present]))
        split = mlc.Field(
            id=f"{c}/split", name="split", description="the split, from the file name", data_types=[mlc.DataType.TEXT],
            source=mlc.Source(file_set=f"{c}-files", extract=mlc.Extract(file_property=mlc.FileProperty.fullpath),
                              transforms=[mlc.Transform(regex=rf"^(?:.*/)?({'|'.join(SPLITS)})(?:\.{ext})?$")]),
            references=mlc.Source(field=f"{c}_splits/name"))
        fields = [_field(c, f"{c}-files", f.name, f.type, fmt, FIELDS[c][f.name]) for f in CONFIGS[c]]
        record_sets.append(mlc.RecordSet(id=c, name=c, description=CONFIG_DESCRIPTIONS[c], fields=[split, *fields]))
    metadata = mlc.Metadata(
        name=name, description=description, cite_as=citation, version=version,
        license=["https://creativecommons.org/licenses/by/4.0/"], date_published=published,
        creators=[mlc.Organization(name=creator)], in_language=["en"],
        keywords=["robotics", "instruction following", "crowdsourcing", "Amazon Mechanical Turk"],
        distribution=distribution, record_sets=record_sets)
    if metadata.issues.errors:
        raise ValueError("the Croissant description is invalid: " + "; ".join(sorted(metadata.issues.errors)))
    return metadata.to_json()
