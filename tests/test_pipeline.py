"""The stage graph of ``exeplan reproduce`` (``exeplan.pipeline``): its order, its producers, its accessors and
the architecture page's diagram drawn from it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from exeplan.metrics import flatten, metric_name
from exeplan.pipeline.__main__ import main as pipeline_main
from exeplan.pipeline.__main__ import rewritten, section
from exeplan.pipeline.artifacts import ARTIFACTS, Artifacts
from exeplan.pipeline.config import ReproduceConfig
from exeplan.pipeline.graph import Stage, check, mermaid, producers
from exeplan.pipeline.stages import SOURCES, STAGES, stage_params
from exeplan.workspace import Workspace

PAGE = Path(__file__).resolve().parents[1] / "docs" / "ARCHITECTURE.md"


def test_the_stages_run_in_the_order_reproduce_reports() -> None:
    assert [s.name for s in STAGES] == ["crowd", "ingest", "parse", "selftrain", "train", "plan", "simulate",
                                        "report"]


def test_the_order_is_a_topological_order_of_inputs_and_outputs() -> None:
    # Counted here without graph.check: each input is package data or written by an earlier stage.
    written: set[str] = set()
    for s in STAGES:
        assert set(s.inputs) <= written | SOURCES, (s.name, set(s.inputs) - written - SOURCES)
        written |= set(s.outputs)
    assert SOURCES.isdisjoint(written)  # package data is never written by a stage


def test_every_output_has_one_producer_and_every_artefact_an_accessor() -> None:
    outputs = [a for s in STAGES for a in s.outputs]
    assert len(outputs) == len(set(outputs))
    assert set(producers(STAGES)) == set(outputs)
    named = {a for s in STAGES for a in (*s.inputs, *s.outputs)}
    assert named == set(ARTIFACTS)


def test_check_refuses_a_read_before_the_write_and_two_producers() -> None:
    def run(_ctx: object) -> str:
        return ""

    a, b = Stage("a", (), ("x",), (), run), Stage("b", ("x",), ("y",), (), run)
    check((a, b))
    with pytest.raises(ValueError, match="'b' reads 'x' before"):
        check((b, a))
    with pytest.raises(ValueError, match="'x' is written by both 'a' and 'c'"):
        check((a, Stage("c", (), ("x",), (), run)))
    with pytest.raises(ValueError, match="'z' before a stage writes it and it is no source"):
        check((Stage("d", ("z",), (), (), run),))
    check((Stage("d", ("z",), (), (), run),), sources=frozenset({"z"}))


def test_every_parameter_is_a_setting_or_package_data() -> None:
    config = ReproduceConfig(seed=11, bootstrap=3)
    for s in STAGES:
        params = stage_params(s, config)
        assert list(params) == list(s.params)
    assert stage_params(STAGES[-1], config) == {"seed": 11, "bootstrap": 3, "huric": None}
    plan = next(s for s in STAGES if s.name == "plan")
    assert len(stage_params(plan, config)["volunteers_lab"]) == 16  # a hash of the volunteers' corpus


def test_the_detector_accessor_is_table3s_four(tmp_path: Path) -> None:
    from exeplan.annotation.stage import DETECTORS, selftrained_detector_path

    art = Artifacts(Workspace(tmp_path))
    assert list(art.detectors()) == [(clf, space) for clf, space, _, _ in DETECTORS]
    assert art.detector("nb", "nontc") == selftrained_detector_path(art.ws, "nb", "nontc")
    with pytest.raises(ValueError, match="no detector svm-words: Table 3's are svm-tc, svm-nontc"):
        art.detector("svm", "words")
    with pytest.raises(ValueError, match="no lab set 'dev'"):
        art.tables("dev")
    with pytest.raises(KeyError, match="no artefact 'model'"):
        art.paths("model")


def test_the_accessors_give_the_files_the_stages_wrote(small_workspace: Path) -> None:
    art = Artifacts(Workspace(small_workspace))
    for s in STAGES:
        if s.name == "simulate":  # the shared workspace is made with --no-simulate
            continue
        for name in s.outputs:
            paths = art.paths(name)
            assert paths and all(p.exists() for p in paths), (s.name, name, [p for p in paths if not p.exists()])
    # ... and no other detector, plans or tables file than the accessors name.
    assert set((small_workspace / "models" / "annotation").glob("detector-*.json")) == set(art.detectors().values())
    written = {p for p in (small_workspace / "reports").rglob("*") if p.name.startswith(("plans_", "tables"))}
    assert written == set(art.paths("plans")) | set(art.paths("tables"))
    assert json.loads(art.tables("generated").read_text())["lab"]["name"] == "generated"
    from exeplan.workspace import StageCache

    cache = StageCache(art.ws)
    assert all(cache.info(s.name).get("key") for s in STAGES if s.name != "simulate")  # each ran and was marked


def test_intervals_are_keyed_by_the_metric_names_of_tables_json(small_workspace: Path) -> None:
    # The one interval format (what the dashboards' ci_of reads): every cell of tables.json that has an
    # interval has it under metric_name(path), and nothing else is there.
    art = Artifacts(Workspace(small_workspace))
    tables = json.loads(art.tables().read_text())
    intervals = json.loads(art.intervals().read_text())["intervals"]
    names = {metric_name(p) for p, v in flatten(tables).items() if isinstance(v, float)}
    assert set(intervals) <= names and len(intervals) > 100
    assert all(len(v) == 2 and v[0] <= v[1] for v in intervals.values())


def test_the_architecture_pages_diagram_is_the_graph_now() -> None:
    page = PAGE.read_text(encoding="utf-8")
    assert rewritten(page) == page, "run: python -m exeplan.pipeline --write docs/ARCHITECTURE.md"
    assert f"```mermaid\n{mermaid(STAGES, SOURCES)}```" in page
    for s in STAGES:
        assert f's_{s.name}["<b>{s.name}</b>' in page
    assert pipeline_main(["--check", str(PAGE)]) == 0


def test_a_changed_graph_makes_the_page_out_of_date(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    page = tmp_path / "ARCHITECTURE.md"
    old = PAGE.read_text(encoding="utf-8").replace("s_report --> a_figures", "s_report --> a_sims")
    page.write_text(old, encoding="utf-8")
    assert pipeline_main(["--check", str(page)]) == 1
    assert "out of date" in capsys.readouterr().err
    assert pipeline_main(["--write", str(page)]) == 0
    assert page.read_text(encoding="utf-8") == PAGE.read_text(encoding="utf-8")
    assert section() in page.read_text(encoding="utf-8")
    (tmp_path / "bare.md").write_text("# no markers\n", encoding="utf-8")
    with pytest.raises(SystemExit):
        pipeline_main(["--check", str(tmp_path / "bare.md")])


@pytest.mark.parametrize("module", ["exeplan.pipeline.artifacts", "exeplan.pipeline.graph"])
def test_the_examples_run(module: str) -> None:
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0


def test_annotate_evaluate_gives_the_report_stages_table3(small_workspace: Path, tmp_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    # `exeplan annotate evaluate` computes Table 3 on the generated lab set with the report stage's own
    # function, so its cells are those of tables_generated_lab.json (which rounds them to 4 places).
    import shutil

    from exeplan.cli import main as exeplan

    ws = tmp_path / "ws"
    shutil.copytree(small_workspace, ws, ignore=shutil.ignore_patterns("mlflow.db", "mlartifacts"))
    monkeypatch.delenv("EXEPLAN_HURIC", raising=False)  # no HuRIC: its numbers are skipped
    assert exeplan(["annotate", "evaluate", "--workspace", str(ws), "--no-track"]) == 0
    art = Artifacts(Workspace(ws))
    ours = flatten(json.loads(art.annotation_evaluation().read_text())["lab_table3"])
    reported = flatten({k: v for k, v in json.loads(art.tables("generated").read_text())["table3"].items()
                        if k in ("SVM", "NB")})
    assert set(ours) == set(reported) and len(ours) > 20
    for path, value in ours.items():
        assert value == (None if reported[path] is None else pytest.approx(reported[path], abs=5e-5)), path


def test_annotate_selftrain_compare_runs_through_the_stage(small_workspace: Path, tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    # `annotate selftrain --compare` is the selftrain stage's run_selftrain_modes: its report is the one
    # the accessor names, with the three modes and the faithful one as the reference.
    import shutil

    from exeplan.annotation.stage import MODES
    from exeplan.cli import main as exeplan
    from exeplan.pipeline import stages

    ws = tmp_path / "ws"
    shutil.copytree(small_workspace, ws, ignore=shutil.ignore_patterns("mlflow.db", "mlartifacts"))
    seen: list[ReproduceConfig] = []
    real = stages.run_selftrain_modes

    def spy(ctx: stages.Context, **kw: object) -> object:
        seen.append(ctx.config)
        return real(ctx, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(stages, "run_selftrain_modes", spy)
    assert exeplan(["annotate", "selftrain", "--compare", "--workspace", str(ws), "--no-track", "--n-unlabelled",
                    "60", "--eval-every", "20", "--quiet"]) == 0
    assert [c.n_unlabelled for c in seen] == [60]  # the command's settings reached the stage
    report = json.loads(Artifacts(Workspace(ws)).selftrain_modes().read_text())
    assert list(report) == list(MODES) and report["faithful"]["agreement_with_faithful"] == 1.0
    assert all(0.0 <= r["agreement_with_faithful"] <= 1.0 and r["fits"] >= 1 for r in report.values())
