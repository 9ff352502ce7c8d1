"""``exeplan export``: the corpus and its labels as a shareable dataset with a data card."""

from __future__ import annotations

import argparse

from exeplan.commands import UserError, add_workspace_argument, workspace_of


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export", help="export the corpus and its labels as a dataset with a data card",
        description="Export the corpus store (instructions, sentences, MES answers) and its labels (the\n"
                    "simulated crowd's gold where present, and WORKSPACE/store/labels.parquet if a person\n"
                    "made one) as Parquet, JSON Lines or CSV files, with a data card README.md (Hugging\n"
                    "Face YAML header and Datasheets-for-Datasets sections, numbers computed from the data).\n"
                    "Worker IDs are replaced by salted hashes (the salt is created once in the workspace, so\n"
                    "hashes are stable across exports); e-mail addresses and phone numbers are scrubbed.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    add_workspace_argument(p)
    p.add_argument("--format", choices=("parquet", "jsonl", "csv"), default="parquet",
                   help="file format of the tables (default: parquet)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: WORKSPACE/export)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from exeplan.collection.export import ExportTargetError, check_export_target, export_dataset
    from exeplan.collection.store import CorpusStore

    ws = workspace_of(args)
    try:  # before any work: a refused --out costs nothing
        out = check_export_target(ws, args.out) if args.out else ws.export
    except ExportTargetError as e:
        raise UserError(str(e)) from None
    store = CorpusStore(ws)
    if store.is_empty():
        raise UserError(f"the store {ws.store} is empty: run `exeplan collection ingest FILE.csv` first")
    result = export_dataset(ws, out, fmt=args.format)
    for name, n in result.counts.items():
        print(f"{name}: {n} rows")
    print(f"wrote {out} (data card: {out / 'README.md'})")
    return 0
