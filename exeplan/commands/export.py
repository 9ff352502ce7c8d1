"""``exeplan export``: the corpus and its labels as a shareable dataset with a data card."""

from __future__ import annotations

import argparse

from exeplan.commands import Reporter, UserError, add_report_arguments, add_workspace_argument, needs, workspace_of

#: ``exeplan export --help``: what the command does.
_DESCRIPTION = """\
Export the corpus store (instructions, sentences, MES answers) and its labels (the
simulated crowd's gold where present, the volunteers' dev and lab sets as the validation
and test splits of gold_instructions, and WORKSPACE/store/labels.parquet if a person made
one) as Parquet, JSON Lines or CSV files, one folder per config and one file per split,
with a data card README.md (Hugging Face YAML header with features and splits,
Datasheets-for-Datasets sections with numbers computed from the data, a field
dictionary) and a Croissant croissant.json. Needs the 'export' extra.
Worker IDs are replaced by salted hashes (the salt is created once in the workspace, so
hashes are stable across exports); e-mail addresses and phone numbers are scrubbed."""


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("export", help="export the corpus and its labels as a dataset with a data card",
                              description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_workspace_argument(p)
    p.add_argument("--format", choices=("parquet", "jsonl", "csv"), default="parquet",
                   help="file format of the tables (default: parquet)")
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: WORKSPACE/export)")
    p.add_argument("--contact", metavar="TEXT", default=None,
                   help="who answers questions about the data, for the card's Contact section (default: the "
                        "exeplan project's maintainers)")
    add_report_arguments(p)  # --quiet: no line per config
    needs(p, ("export",))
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
    report = Reporter(args)
    result = export_dataset(ws, out, fmt=args.format, contact=args.contact)
    for name, splits in result.splits.items():
        report.detail(f"{name}: {result.counts[name]} rows"
                      + ("" if list(splits) == ["train"] else f" ({', '.join(f'{s} {n}' for s, n in splits.items())})"))
    report.say(f"wrote {out} (data card: {out / 'README.md'}, Croissant: {out / 'croissant.json'})")
    report.summary({"command": "export", "out": out, "format": args.format, "rows": dict(result.counts),
                    "splits": {c: dict(s) for c, s in result.splits.items()}, "card": out / "README.md",
                    "croissant": out / "croissant.json"})
    return 0
