"""``exeplan annotate``: parse, self-train the sub-goal detectors, label by hand, crowd-label, evaluate."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from exeplan.commands import (
    Reporter,
    UserError,
    add_huric_argument,
    add_report_arguments,
    add_workspace_argument,
    huric_of,
    needs,
    workspace_of,
)
from exeplan.distributed import EngineError, add_engine_arguments
from exeplan.limits import positive_int
from exeplan.parallel import bar_enabled, default_jobs
from exeplan.pipeline.artifacts import Artifacts

#: What ``--detector`` defaults to, in the help (the file is :meth:`Artifacts.detector`'s).
DEFAULT_DETECTOR = "the self-trained SVM-TC detector"


def _tracking(args: argparse.Namespace) -> tuple[str, ...]:
    """MLflow (the train extra) unless ``--no-track``."""
    return () if args.no_track else ("train",)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "annotate", help="annotation: parse, self-train detectors, label units, evaluate",
        description="The annotation stage: parse the store's instructions into clause units (cached), self-train\n"
                    "the sub-goal detectors (the paper's Algorithm 1), label units by hand or through the\n"
                    "(simulated) crowd, and evaluate on the lab set and on HuRIC.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="annotate_command", metavar="JOB", required=True)
    for add in (_add_parse, _add_selftrain, _add_label, _add_crowdlabel, _add_evaluate):
        add(sub)


def _add_parse(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    q = sub.add_parser("parse", help="parse the store's instructions into units (only new sentences are parsed)")
    add_workspace_argument(q)
    q.add_argument("--show", type=int, default=0, metavar="N",
                   help="print the units of the first N instructions (default: %(default)s, none)")
    add_engine_arguments(q, "the sentences the cache lacks parsed")
    add_report_arguments(q)  # --quiet: no progress bar while parsing
    q.set_defaults(func=_parse)
    needs(q, lambda a: ("ray",) if a.engine == "ray" else ())


def _add_selftrain(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    q = sub.add_parser("selftrain", help="self-train detectors (Algorithm 1) and score them on the lab set",
                       description="Self-train detectors from stratified seeds (default: the simulated crowd's\n"
                                   "gold; --labels file: store/labels.parquet) and print the lab-set Table 3.\n"
                                   "With --compare, run the three modes (faithful, fast, batch) and report their\n"
                                   "agreement with the faithful one.",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_workspace_argument(q)
    q.add_argument("--classifier", choices=("svm", "nb", "all"), default="all",
                   help="the SVM, naive Bayes or both (default: %(default)s)")
    q.add_argument("--features", choices=("tc", "nontc", "all"), default="all",
                   help="task-centered features, bag of words or both (default: %(default)s)")
    q.add_argument("--mode", choices=("faithful", "fast", "batch"), default="fast",
                   help="Algorithm 1 as written (refit per addition), the same with warm starts, or in batches "
                        "(default: %(default)s)")
    q.add_argument("--compare", action="store_true",
                   help="run faithful, fast and batch (SVM, TC) on the same split; report time and label agreement")
    q.add_argument("--labels", choices=("gold", "file"), default="gold",
                   help="where seed and test labels come from (default: %(default)s)")
    q.add_argument("--n-seed", type=int, default=50, help="labelled seed units (default: %(default)s)")
    q.add_argument("--n-unlabelled", type=int, default=4000,
                   help="unlabelled units the detector labels itself (default: %(default)s)")
    q.add_argument("--n-test", type=int, default=50, help="labelled test units (default: %(default)s)")
    q.add_argument("--eval-every", type=int, default=100, metavar="K",
                   help="test precision every K additions (default: %(default)s)")
    q.add_argument("--C", type=float, default=1.0, help="SVM trade-off C (default: %(default)s)")
    q.add_argument("--alpha", type=float, default=0.1, help="NB smoothing (default: %(default)s)")
    q.add_argument("--seed", type=int, default=7,
                   help="seed of the split into seed, pool and test (default: %(default)s, the one default seed)")
    q.add_argument("--no-track", action="store_true", help="do not log to MLflow")
    q.add_argument("--jobs", type=positive_int, default=None, metavar="N",
                   help=f"processes for the detectors self-trained side by side (default: all cores, "
                        f"{default_jobs()} here); the results do not depend on N")
    add_report_arguments(q)  # --quiet: no progress bars on stderr
    q.set_defaults(func=_selftrain)
    needs(q, _tracking)


def _add_label(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    q = sub.add_parser("label", help="label units in the terminal, most uncertain first")
    add_workspace_argument(q)
    q.add_argument("--annotator", default="annotator",
                   help="your name or id, stored with each answer (default: %(default)s)")
    q.add_argument("--detector", default=None, help=f"detector JSON for the order (default: {DEFAULT_DETECTOR})")
    q.add_argument("--limit", type=int, default=None, help="stop after N answers (default: no limit)")
    q.set_defaults(func=_label)


def _add_crowdlabel(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    q = sub.add_parser("crowdlabel", help="annotation HIT + simulated crowd answers, aggregated with crowd-kit")
    add_workspace_argument(q)
    q.add_argument("--n-units", type=int, default=500,
                   help="units to send (drawn from those with gold; default: %(default)s)")
    q.add_argument("--workers", type=int, default=40, help="size of the simulated labeller pool (default: %(default)s)")
    q.add_argument("--seed", type=int, default=7,
                   help="seed of the draw and the labellers (default: %(default)s, the one default seed)")
    add_report_arguments(q)  # --quiet: no progress bar while parsing
    q.set_defaults(func=_crowdlabel)
    needs(q, ("crowd",))


def _add_evaluate(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    q = sub.add_parser("evaluate", help="lab-set formula detection and HuRIC (parser accuracy, false detections)")
    add_workspace_argument(q)
    q.add_argument("--detector", default=None, help=f"detector JSON (default: {DEFAULT_DETECTOR})")
    add_huric_argument(q)
    q.add_argument("--no-track", action="store_true", help="do not log to MLflow")
    add_report_arguments(q)  # --quiet: no line per HuRIC command with a detection
    q.set_defaults(func=_evaluate)
    needs(q, _tracking)


def _require_store(ws: Any) -> None:
    from exeplan.collection.store import CorpusStore

    path = CorpusStore(ws).path("instructions")
    if not path.exists():
        raise UserError(f"{path} does not exist: simulate/ingest the corpus first "
                        "(`exeplan collection ...`)")


def _parse(args: argparse.Namespace) -> int:
    from exeplan.annotation.data import store_instructions
    from exeplan.annotation.parsing import Parser

    ws = workspace_of(args)
    _require_store(ws)
    pipe = None
    if getattr(args, "engine", "local") == "ray":
        from exeplan.distributed import parse_pipe

        pipe = parse_pipe(args.address)
    report = Reporter(args)
    parser = Parser(ws, pipe=pipe, progress=not report.quiet)
    try:
        parsed = store_instructions(ws, parser, drop_flagged=False)
    except EngineError as e:
        raise UserError(str(e)) from None
    n_units = sum(len(p.units) for p in parsed)
    report.say(f"{len(parsed)} instructions, {n_units} units; {parser.n_parsed_} sentences parsed now, "
               f"the rest from the cache ({ws.cache / 'parse'})")
    for p in parsed[: args.show]:
        report.say(f"{p.instruction_id}: " + " | ".join(u.text for u in p.units))
    report.summary({"command": "annotate parse", "instructions": len(parsed), "units": n_units,
                    "parsed_now": parser.n_parsed_, "cache": ws.cache / "parse",
                    "shown": [{"id": p.instruction_id, "units": [u.text for u in p.units]}
                              for p in parsed[: args.show]]})
    return 0


def _selftrain(args: argparse.Namespace) -> int:
    import numpy as np

    from exeplan.annotation import stage
    from exeplan.annotation.parsing import Parser

    ws = workspace_of(args)
    art = Artifacts(ws)
    _require_store(ws)
    report = Reporter(args)
    parser = Parser(ws, progress=not args.quiet)
    bar = bar_enabled(args.quiet)
    try:
        if args.compare:
            from exeplan.pipeline.config import ReproduceConfig
            from exeplan.pipeline.stages import Context, run_selftrain_modes

            config = ReproduceConfig(seed=args.seed, n_seed=args.n_seed, n_unlabelled=args.n_unlabelled,
                                     n_test=args.n_test, detector_C=args.C)
            summary = run_selftrain_modes(Context(ws, config, progress=bar, _parser=parser), source=args.labels,
                                          eval_every=args.eval_every, track=not args.no_track, log=report.log)
            for m, r in summary.items():
                report.say(f"{m:9}: {r['seconds']:8.1f} s, {r['fits']:5d} fits, labels = faithful on "
                           f"{r['agreement_with_faithful']:.4f}, final test precision {r['final_test_precision']:.3f}")
            report.summary({"command": "annotate selftrain", "compare": summary, "report": art.selftrain_modes()})
            return 0
        if args.classifier == "all" and args.features == "all":
            table = stage.table3(ws, art.generated_lab(), parser=parser, seed=args.seed, n_seed=args.n_seed,
                                  n_unlabelled=args.n_unlabelled, n_test=args.n_test, mode=args.mode,
                                  source=args.labels, eval_every=args.eval_every, C=args.C, alpha=args.alpha,
                                  track=not args.no_track, jobs=args.jobs, progress=bar, log=report.log)
            report.say(stage.format_table3(table["table3"]))
            report.say(f"wrote {art.table3_report()} and {art.detector().parent}")
            report.summary({"command": "annotate selftrain", "table3": table["table3"],
                            "report": art.table3_report(), "models": art.detector().parent})
            return 0
        corpus = stage.labelled_corpus(ws, parser, args.labels, log=report.log)
        split = stage.split_for_selftrain(corpus, np.random.default_rng(args.seed), args.n_seed,
                                          args.n_unlabelled, args.n_test)
        records = stage.read_lab(art.generated_lab()) if art.generated_lab().exists() else None
        clfs = ("svm", "nb") if args.classifier == "all" else (args.classifier,)
        feats = ("tc", "nontc") if args.features == "all" else (args.features,)
        specs = [(c, f) for c in clfs for f in feats]
        runs = stage.selftrain_all(corpus, split, specs, jobs=args.jobs, progress=bar, mode=args.mode, C=args.C,
                                   alpha=args.alpha, eval_every=args.eval_every)
        detectors = []
        for (c, f), run in zip(specs, runs, strict=True):
            if not args.no_track:
                stage.log_selftrain(run, ws)
            report.say(stage.selftrain_summary(run))
            path = run.detector.save(art.detector(c, f))
            report.say(f"saved {path}")
            one = {"classifier": c, "features": f, "detector": path, "test_precision": run.result.final_precision,
                   "pool_gold_agreement": run.pool_gold_agreement, "fits": run.result.n_fits,
                   "seconds": run.result.seconds}
            if records is not None:
                avg = stage.lab_table(records, run.detector, parser)["Average"]
                report.say(f"lab set {c}/{f}: precision {avg['precision']:.3f}, recall {avg['recall']:.3f}")
                one["lab_average"] = avg
            detectors.append(one)
        report.summary({"command": "annotate selftrain", "detectors": detectors})
    except (FileNotFoundError, ValueError) as e:
        raise UserError(str(e)) from e
    return 0


def _load_detector(ws: Any, path: str | None) -> Any:
    from exeplan.annotation.detector import SubgoalDetector

    p = Path(path) if path else Artifacts(ws).detector("svm", "tc")
    if not p.exists():
        raise UserError(f"no detector at {p}: run `exeplan annotate selftrain` first (or pass --detector)")
    return SubgoalDetector.load(p)


def _label(args: argparse.Namespace) -> int:
    from exeplan.annotation.data import store_instructions
    from exeplan.annotation.labelling import label_session
    from exeplan.annotation.parsing import Parser

    ws = workspace_of(args)
    _require_store(ws)
    det_path = Path(args.detector) if args.detector else Artifacts(ws).detector("svm", "tc")
    detector = _load_detector(ws, str(det_path)) if det_path.exists() else None
    units = [u for ins in store_instructions(ws, Parser(ws)) for u in ins.units]
    res = label_session(ws, units, detector=detector, annotator=args.annotator, limit=args.limit)
    print(f"{res.answered} answers saved to {ws.store / 'labels.parquet'} ({res.skipped} skipped, {res.undone} undone)")
    return 0


def _crowdlabel(args: argparse.Namespace) -> int:
    import numpy as np
    import pandas as pd

    from exeplan.annotation import crowd_labels as cl
    from exeplan.annotation import stage
    from exeplan.annotation.parsing import Parser
    from exeplan.collection.sentences import split_sentences
    from exeplan.workspace import atomic_write_with

    ws = workspace_of(args)
    _require_store(ws)
    report = Reporter(args)
    try:
        corpus = stage.labelled_corpus(ws, Parser(ws, progress=not report.quiet), "gold", log=report.log)
    except FileNotFoundError as e:
        raise UserError(str(e)) from e
    rng = np.random.default_rng(args.seed)
    labelled = [u for u in corpus.units if u.key in corpus.labels]
    pick = rng.choice(len(labelled), size=min(args.n_units, len(labelled)), replace=False)
    units = [labelled[int(i)] for i in sorted(pick)]
    sentences = {(ins.instruction_id, k): s for ins in corpus.instructions
                 for k, s in enumerate(split_sentences(ins.text))}
    paths = cl.write_label_hit(units, ws.hits, sentences=sentences)
    truth = [corpus.labels[u.key] for u in units]
    answers = cl.simulate_answers([u.key for u in units], truth, rng, cl.sample_labellers(rng, args.workers))
    art = Artifacts(ws)
    atomic_write_with(art.crowd_label_answers(), lambda p: answers.to_parquet(p, index=False))
    result = cl.crowd_label_report(answers, dict(zip([u.key for u in units], truth, strict=True)))
    agg = pd.DataFrame({"unit_key": result["ds"]["labels"].index, "label": result["ds"]["labels"].to_numpy(),
                        "mv_label": result["mv"]["labels"].reindex(result["ds"]["labels"].index).to_numpy()})
    atomic_write_with(art.crowd_labels(), lambda p: agg.to_parquet(p, index=False))
    ag = result["agreement"]
    acc = ag["worker_accuracy"]
    report.say(f"HIT design: {paths[0].parent} ({len(units)} units)")
    report.say(f"{ag['n_answers']} answers from {len(acc)} workers on {ag['n_tasks']} units")
    report.say(f"Krippendorff's alpha: {ag['alpha']:.3f}")
    report.say(f"accuracy vs gold: majority vote {result['mv']['accuracy']:.3f}, "
               f"Dawid-Skene {result['ds']['accuracy']:.3f}")
    vals = sorted(acc.values())
    report.say(f"worker accuracy vs the aggregate: min {vals[0]:.2f}, median {vals[len(vals) // 2]:.2f}, "
               f"max {vals[-1]:.2f}")
    report.say(f"wrote {art.crowd_label_answers()} and {art.crowd_labels()}")
    report.summary({"command": "annotate crowdlabel", "hit": paths[0].parent, "units": len(units),
                    "answers": ag["n_answers"], "workers": len(acc), "alpha": ag["alpha"],
                    "accuracy": {"majority_vote": result["mv"]["accuracy"], "dawid_skene": result["ds"]["accuracy"]},
                    "worker_accuracy": {"min": vals[0], "median": vals[len(vals) // 2], "max": vals[-1]},
                    "files": [art.crowd_label_answers(), art.crowd_labels()]})
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    from exeplan.annotation import stage
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.annotation.parsing import Parser
    from exeplan.evaluation.detectors import evaluate_detectors

    ws = workspace_of(args)
    huric = huric_of(args)
    art = Artifacts(ws)
    out = Reporter(args)
    parser = Parser(ws, progress=False)
    detector = _load_detector(ws, args.detector)
    # The lab set's Table 3 of the given detector, else of the four self-trained ones that exist.
    detectors = ({("SVM", "TC"): detector} if args.detector else
                 {col: SubgoalDetector.load(path) for col, path in art.detectors().items() if path.exists()})
    report = evaluate_detectors(ws, parser, detector, detectors=detectors, huric=huric,
                                track=not args.no_track, name=args.detector or str(art.detector("svm", "tc")))
    if "lab_table3" in report:
        out.say(f"Lab set ({report['n_lab_instructions']} instructions), formula detection per instruction "
                "(Table 3): each detector's labels through the planner's disambiguation, as in 'exeplan reproduce':")
        out.say(stage.format_table3(report["lab_table3"]))
        out.say("\nThe detectors alone (sub-goals as labelled, transitions in mention order):")
        out.say(stage.format_table3(report["lab_table3_detector_alone"]))
    else:
        out.say(f"no lab set at {art.generated_lab()}: skipping the lab-set table")
    if "huric" not in report:
        from exeplan.annotation.huric import NOT_GIVEN

        out.say(NOT_GIVEN)
    else:
        p, d = report["huric"]["parser"], report["huric"]["detections"]
        out.say(f"\nHuRIC ({int(p['commands'])} commands, {int(p['tokens'])} gold tokens):")
        out.say(f"  parser PoS accuracy {p['pos_accuracy']:.4f}, UAS {p['uas']:.4f} "
                f"(without punctuation {p['uas_no_punct']:.4f})")
        out.say(f"  commands with a detected sub-goal: {d['n_detected']} / {d['n_commands']} = {d['share']:.2%}")
        for item in d["detected"]:
            found = ", ".join(f"{lab}: {t!r}" for t, lab in item["units"])
            out.detail(f"    {item['id']}: {item['sentence']!r} -> {found}")
    out.say(f"wrote {art.annotation_evaluation()}")
    out.summary({"command": "annotate evaluate", **report, "report": art.annotation_evaluation()})
    return 0
