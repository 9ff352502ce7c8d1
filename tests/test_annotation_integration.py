"""The annotation stage on a small simulated crowd: gold matching, self-training, the lab set, HuRIC, CLI."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from exeplan.annotation import stage
from exeplan.annotation.huric import false_detections, huric_folder, parser_accuracy, read_huric
from exeplan.annotation.parsing import Parser
from exeplan.pipeline.artifacts import Artifacts
from exeplan.workspace import Workspace

HURIC = huric_folder()
# HuRIC is not shipped with exeplan; .ci/run points $EXEPLAN_HURIC at the machine's copy.
needs_huric = pytest.mark.skipif(HURIC is None, reason="HuRIC not given (set EXEPLAN_HURIC to its folder, "
                                                      "the one holding en/, to run these tests)")


@pytest.fixture(scope="module")
def ws(tmp_path_factory) -> Workspace:
    from exeplan.collection.crowd import simulate_crowd
    from exeplan.collection.store import CorpusStore

    w = Workspace(tmp_path_factory.mktemp("annot"))
    simulate_crowd(w, workers=90, seed=11, volunteers=6)
    CorpusStore(w).ingest(sorted(w.crowd.glob("*_batch_*.csv")))
    return w


@pytest.fixture(scope="module")
def corpus(ws: Workspace) -> stage.LabelledCorpus:
    return stage.labelled_corpus(ws, Parser(ws, progress=False), "gold", log=lambda s: None)


@pytest.fixture(scope="module")
def run(corpus: stage.LabelledCorpus) -> stage.SelfTrainRun:
    split = stage.split_for_selftrain(corpus, np.random.default_rng(0), n_seed=50, n_unlabelled=4000, n_test=50)
    return stage.run_selftrain(corpus, split, mode="batch", log=lambda s: None)


def test_gold_matches_most_units(corpus: stage.LabelledCorpus) -> None:
    assert len(corpus.labels) >= 0.9 * len(corpus.units)
    assert set(corpus.labels.values()) == {"CleanSpot", "DrillHole", "InstallScrew", "Other"}


def test_split_is_stratified_and_disjoint(corpus: stage.LabelledCorpus) -> None:
    split = stage.split_for_selftrain(corpus, np.random.default_rng(1), n_seed=50, n_unlabelled=100, n_test=50)
    assert len(split.seed) == len(split.test) == 50 and len(split.pool) == 100
    assert not (set(split.seed) & set(split.test) or set(split.pool) & (set(split.seed) | set(split.test)))
    for part in (split.seed, split.test):
        assert {corpus.labels[corpus.units[i].key] for i in part} == {"CleanSpot", "DrillHole", "InstallScrew",
                                                                       "Other"}


def test_self_trained_detector_on_the_lab_set(ws: Workspace, run: stage.SelfTrainRun) -> None:
    assert run.result.final_precision >= 0.85
    assert run.pool_gold_agreement >= 0.85
    table = stage.lab_table(stage.read_lab(Artifacts(ws).generated_lab()), run.detector, Parser(ws, progress=False))
    subgoals = [table[s] for s in ("CleanSpot", "DrillHole", "InstallScrew") if s in table]
    assert np.mean([t["precision"] for t in subgoals]) >= 0.85
    assert np.mean([t["recall"] for t in subgoals]) >= 0.85


def test_paper_table4_with_the_crowd_trained_detector(corpus: stage.LabelledCorpus) -> None:
    # Trained on the crowd's gold labels (supervised): the self-trained SVM from 50 seeds still calls
    # the rare "remove the tools" distractor CleanSpot at times (see the report).
    from exeplan.annotation.detector import SubgoalDetector

    units = [u for u in corpus.units if u.key in corpus.labels]
    detector = SubgoalDetector().fit(units, [corpus.labels[u.key] for u in units])
    p = Parser(progress=False)
    cases = {"Remove the dust in middle with a brush.": "CleanSpot",
             "At the bottom-right corner drill a hole.": "DrillHole",
             "Then install a screw at the created hole.": "InstallScrew",
             "Wait, I need to remove the tools on the surface.": None,
             "Eh, the drill is missing.": None,
             "First I will install a drill on your arm.": None}
    for text, want in cases.items():
        got = [lab for lab in detector.predict(list(p.parse_instructions([text])[0].units)) if lab != "Other"]
        assert got == ([want] if want else []), text


@needs_huric
def test_huric_parser_accuracy() -> None:
    commands = read_huric(HURIC)
    assert len(commands) == 656
    acc = parser_accuracy(commands[:200])
    assert acc["pos_accuracy"] > 0.85 and acc["uas"] > 0.8


@needs_huric
def test_huric_false_detections(run: stage.SelfTrainRun) -> None:
    commands = read_huric(HURIC)
    res = false_detections(commands, run.detector, Parser(progress=False))
    assert res["n_commands"] == 656
    assert res["share"] <= 0.02, res["detected"]


def test_cli_parse_and_evaluate(ws: Workspace, run: stage.SelfTrainRun, capsys: pytest.CaptureFixture[str]) -> None:
    from exeplan.cli import main

    assert main(["annotate", "parse", "--workspace", str(ws.root)]) == 0  # flagged instructions too
    capsys.readouterr()
    assert main(["annotate", "parse", "--workspace", str(ws.root)]) == 0
    assert "0 sentences parsed now" in capsys.readouterr().out  # the second run parses nothing
    run.detector.save(ws.models / "annotation" / "detector-svm-tc.json")
    assert main(["annotate", "evaluate", "--workspace", str(ws.root), "--no-track"]) == 0
    out = capsys.readouterr().out
    assert "Lab set" in out and "Average" in out
    report = json.loads((ws.reports / "annotation_evaluation.json").read_text())
    assert "lab_table3" in report
    if HURIC is not None:
        assert "HuRIC" in out and report["huric"]["detections"]["share"] <= 0.02


def test_cli_label_reads_stdin(ws: Workspace, monkeypatch: pytest.MonkeyPatch,
                               capsys: pytest.CaptureFixture[str]) -> None:
    from exeplan.cli import main

    monkeypatch.setattr("sys.stdin", io.StringIO("d\no\nq\n"))
    assert main(["annotate", "label", "--workspace", str(ws.root), "--annotator", "tester"]) == 0
    assert "2 answers saved" in capsys.readouterr().out
