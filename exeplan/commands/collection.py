"""``exeplan collection``: the collection stage's jobs (HIT design, crowd simulation, ingest, review).

Each subcommand is added by one small ``_add_<name>(group)`` function listed in :data:`SUBCOMMANDS`;
``register`` builds the ``collection`` group and calls them in pipeline order. To add a subcommand,
write its ``_add_...`` function in its own section below and list it in :data:`SUBCOMMANDS`.
Handlers import their stage lazily so that ``exeplan --help`` stays fast.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from exeplan.commands import (
    Reporter,
    UserError,
    add_report_arguments,
    add_workspace_argument,
    output_file,
    workspace_of,
)
from exeplan.limits import share


def out_fields(report: object) -> dict[str, object]:
    """A stage's report (a dataclass) as the fields of a ``--json`` summary."""
    from exeplan.commands import plain

    fields = plain(report)
    return fields if isinstance(fields, dict) else {"report": fields}


def _parser(group: argparse._SubParsersAction, name: str, summary: str, description: str,
            ) -> argparse.ArgumentParser:
    """A subcommand parser with the shared formatting and the ``--workspace`` option."""
    p = group.add_parser(name, help=summary, description=description,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    add_workspace_argument(p)
    return p


# --- hits -------------------------------------------------------------------------------------------

#: ``exeplan collection hits --help``: what the subcommand does.
_HITS = """\
Write the two HIT designs of the paper (plan level and MES level) for Amazon Mechanical
Turk: a crowd-html-elements template with ${variable} placeholders for the requester
website, the batch input CSV that fills them, and one HTMLQuestion XML per batch row
that boto3's mturk create_hit(Question=...) accepts. Nothing is sent anywhere."""


def _add_hits(group: argparse._SubParsersAction) -> None:
    p = _parser(group, "hits", "write the HIT designs (HTML templates, batch input CSVs, HTMLQuestion XML)", _HITS)
    p.add_argument("--out", metavar="DIR", default=None, help="output folder (default: WORKSPACE/hits)")
    add_report_arguments(p)  # --quiet: not every file written, only the count
    p.set_defaults(func=_run_hits)


def _run_hits(args: argparse.Namespace) -> int:
    from exeplan.collection.hits import write_hit_designs

    out = Path(args.out) if args.out else workspace_of(args).hits
    written = write_hit_designs(out)
    report = Reporter(args)
    for path in written:
        report.detail(path)
    report.say(f"wrote {len(written)} files to {out}")
    report.summary({"command": "collection hits", "out": out, "files": written})
    return 0


# --- simulate (exeplan.collection.crowd) ------------------------------------------------------------

#: ``exeplan collection simulate --help``: what the subcommand does.
_SIMULATE = """\
Simulate the paper's crowd (800 workers, 2400 plan-level instructions, MES-level answers)
and write genuine AMT batch-results CSVs with their gold tables into WORKSPACE/crowd/,
plus the lab evaluation set lab.jsonl (20 volunteers x 3 tasks, phrased with templates
the crowd never uses). The same seed writes byte-identical files. Ingest the result
with `exeplan collection ingest WORKSPACE/crowd/*.csv`."""


def _add_simulate(group: argparse._SubParsersAction) -> None:
    p = _parser(group, "simulate", "write the simulated crowd: AMT batch CSVs, gold tables, the lab set", _SIMULATE)
    p.add_argument("--workers", type=int, default=800, metavar="N", help="crowd size (default: 800)")
    p.add_argument("--instructions", type=int, default=None, metavar="N",
                   help="plan-level instructions (default: 3 per worker, 2400 for 800 workers)")
    p.add_argument("--volunteers", type=int, default=20, metavar="N",
                   help="lab volunteers, 3 instructions each (default: 20; 0: no lab set)")
    p.add_argument("--seed", type=int, default=7, metavar="N", help="random seed (default: 7)")
    p.add_argument("--styles", type=share, default=0.0, metavar="SHARE",
                   help="share of honest workers who write in a style of their own (fragments, speech, "
                        "non-native, goal statements; default: 0, none; e.g. 0.25)")
    add_report_arguments(p)  # --quiet: not every file written, only the summary
    p.set_defaults(func=_run_simulate)


def _run_simulate(args: argparse.Namespace) -> int:
    from exeplan.collection.crowd import simulate_crowd

    if args.workers < 1:
        raise UserError("--workers must be at least 1")
    if args.instructions is not None and args.instructions < args.workers:
        raise UserError("--instructions must be at least --workers (every worker answers at least once)")
    if args.volunteers < 0:
        raise UserError("--volunteers must not be negative")
    report = simulate_crowd(workspace_of(args), workers=args.workers, instructions=args.instructions,
                            seed=args.seed, volunteers=args.volunteers, styles=args.styles)
    out = Reporter(args)
    for name in report.files:
        out.detail(report.directory / name)
    out.say(report.summary())
    out.summary({"command": "collection simulate", **out_fields(report)})
    return 0



# --- ingest -----------------------------------------------------------------------------------------

#: ``exeplan collection ingest --help``: what the subcommand does.
_INGEST = """\
Read Amazon Mechanical Turk batch-results CSV files (as downloaded from the requester
website, or written by the simulated crowd) into the corpus store WORKSPACE/store/.
Assignments are keyed by AssignmentId: ingesting a file again adds nothing, and a file
whose assignments changed status (Submitted -> Approved/Rejected) updates them.
Every file is validated completely before anything is written; a malformed file is
rejected with its file name, line and column, and the store is left as it was.
Quality-control flags and the per-worker summary are recomputed after each ingest."""


def _add_ingest(group: argparse._SubParsersAction) -> None:
    p = _parser(group, "ingest", "read AMT batch-results CSVs into the corpus store", _INGEST)
    p.add_argument("files", nargs="+", metavar="FILE.csv", help="batch-results CSV files")
    p.add_argument("--skip-bad", action="store_true",
                   help="ingest the valid files and report the malformed ones (default: reject all)")
    p.add_argument("--max-file-mb", type=float, default=200, metavar="MB",
                   help="refuse batch files larger than this, unread (default: 200)")
    p.add_argument("--max-answer-chars", type=int, default=20_000, metavar="N",
                   help="answers longer than this (as plain text) stay out of the corpus tables, whole, and "
                        "are flagged 'oversized' (default: 20000)")
    add_report_arguments(p)  # --quiet: no progress bar
    p.set_defaults(func=_run_ingest)


def _run_ingest(args: argparse.Namespace) -> int:
    from exeplan.collection.ingest import IngestError
    from exeplan.collection.store import CorpusStore

    if args.max_file_mb <= 0 or args.max_answer_chars < 1:
        raise UserError("--max-file-mb and --max-answer-chars must be positive")
    store = CorpusStore(workspace_of(args), max_answer_chars=args.max_answer_chars)
    try:
        report = store.ingest([Path(f) for f in args.files], on_error="skip" if args.skip_bad else "raise",
                              progress=not args.quiet, max_file_bytes=round(args.max_file_mb * 1024 * 1024))
    except IngestError as e:
        raise UserError(f"{e}\nnothing was written; the store is unchanged") from e
    out = Reporter(args)
    out.say(report.summary())
    out.summary({"command": "collection ingest", **out_fields(report)})
    return 1 if report.errors else 0


# --- review -----------------------------------------------------------------------------------------

#: ``exeplan collection review --help``: what the subcommand does.
_REVIEW = """\
Write the review decisions in AMT's own re-upload format: the batch-results columns,
with an X under Approve for assignments without a rejecting quality-control flag and
the reasons under Reject for flagged ones (exactly one of the two per row). Only
assignments still Submitted are listed, since AMT refuses to review others twice.
Upload the file on the batch's 'Review results' page; with several batches, write one
file per batch with --batch."""


def _add_review(group: argparse._SubParsersAction) -> None:
    p = _parser(group, "review", "write the approve/reject CSV to upload to AMT", _REVIEW)
    p.add_argument("--out", metavar="FILE", default=None,
                   help="output CSV (default: WORKSPACE/reports/review.csv)")
    p.add_argument("--batch", metavar="NAME", default=None,
                   help="only the assignments ingested from this batch file (its file name; default: every batch)")
    add_report_arguments(p, quiet=False)
    p.set_defaults(func=_run_review)


def _run_review(args: argparse.Namespace) -> int:
    from exeplan.collection.review import write_review
    from exeplan.collection.store import CorpusStore

    ws = workspace_of(args)
    out = output_file(args.out) if args.out else ws.reports / "review.csv"  # checked before the work starts
    store = CorpusStore(ws)
    if store.is_empty():
        raise UserError(f"the store {ws.store} is empty: run `exeplan collection ingest FILE.csv` first")
    counts = write_review(store, out, batch=args.batch)
    report = Reporter(args)
    report.say(f"wrote {out}: {counts['approve']} to approve, {counts['reject']} to reject")
    report.summary({"command": "collection review", "out": out, "batch": args.batch, **counts})
    return 0


# --- verify -----------------------------------------------------------------------------------------

#: ``exeplan collection verify --help``: what the subcommand does.
_VERIFY = """\
Check the corpus store's current version: every table file against the version's
manifest (present, size, SHA-256, row count) and the tables against each other (every
instruction has its plan-level assignment, sentences and MES answers point at existing
instructions and assignments, the workers table matches the assignments).
With --repair, an inconsistent store is mended: the derived tables are rebuilt from the
assignments when those are intact, else the last good version is made current again.
Exit code 0: consistent (or repaired); 1: inconsistent and not repaired."""


def _add_verify(group: argparse._SubParsersAction) -> None:
    p = _parser(group, "verify", "check the corpus store's consistency (and repair it with --repair)", _VERIFY)
    p.add_argument("--repair", action="store_true", help="repair an inconsistent store")
    add_report_arguments(p, quiet=False)
    p.set_defaults(func=_run_verify)


def _run_verify(args: argparse.Namespace) -> int:
    from exeplan.collection.store import CorpusStore

    store = CorpusStore(workspace_of(args))
    report = store.repair() if args.repair else store.verify()
    out = Reporter(args)
    out.say(report.summary())
    if not report.ok and not args.repair:
        out.say("run `exeplan collection verify --repair` to repair it")
    out.summary({"command": "collection verify", "ok": report.ok, **out_fields(report)})
    return 0 if report.ok else 1


#: The subcommands of ``exeplan collection``, in the order ``--help`` lists them (the pipeline's order).
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [_add_hits, _add_simulate, _add_ingest,
                                                                   _add_verify, _add_review]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``exeplan collection`` and its subcommands to the top-level parser."""
    parser = subparsers.add_parser(
        "collection", help="crowd collection: HIT designs, AMT ingest, quality control, review",
        description="The collection stage: design the crowd tasks (HITs), simulate or ingest the\n"
                    "crowd's answers, check their quality, and write the approve/reject decisions.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    group = parser.add_subparsers(dest="collection_command", metavar="SUBCOMMAND", required=True)
    for add in SUBCOMMANDS:
        add(group)
