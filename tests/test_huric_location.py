"""Where HuRIC comes from (issue 19 item 5): ``--huric DIR``, else ``$EXEPLAN_HURIC``, else nowhere.

HuRIC is not shipped with exeplan, so no command may look for it at a default place outside the package
(the old default was ``../shared/corpora/huric``); without either, the HuRIC numbers are skipped with a
message saying how to get them, and a folder given that does not hold HuRIC is an error before any work.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from exeplan.annotation.huric import ENV_VAR, NOT_GIVEN, huric_folder
from exeplan.cli import main as exeplan
from exeplan.commands import HURIC_HELP
from exeplan.evaluation.reproduce import ReproduceConfig
from exeplan.pipeline.stages import STAGES, stage_params


@pytest.fixture
def fake_huric(tmp_path: Path) -> Path:
    (tmp_path / "huric" / "en").mkdir(parents=True)
    return tmp_path / "huric"


def test_the_folder_given_else_the_variable_else_none(fake_huric: Path, tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    # A checkout beside shared/corpora/huric (this machine's layout) finds nothing by itself.
    (tmp_path / "shared" / "corpora").mkdir(parents=True)
    (fake_huric).rename(tmp_path / "shared" / "corpora" / "huric")
    (tmp_path / "checkout").mkdir()
    monkeypatch.chdir(tmp_path / "checkout")
    assert huric_folder() is None
    there = tmp_path / "shared" / "corpora" / "huric"
    assert huric_folder(there) == there.resolve() and huric_folder(there / "en") == there.resolve()
    monkeypatch.setenv(ENV_VAR, str(there))
    assert huric_folder() == there.resolve()
    other = tmp_path / "other"
    (other / "en").mkdir(parents=True)
    assert huric_folder(other) == other.resolve()  # the folder given beats the variable


def test_a_folder_without_huric_is_an_error_naming_it_and_where_it_came_from(tmp_path: Path,
                                                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    with pytest.raises(FileNotFoundError, match=r"HuRIC folder .*nowhere \(--huric\): no en/ folder"):
        huric_folder(tmp_path / "nowhere")
    monkeypatch.setenv(ENV_VAR, str(tmp_path))
    with pytest.raises(FileNotFoundError, match=r"\(\$EXEPLAN_HURIC\): no en/ folder"):
        huric_folder()


@pytest.mark.parametrize("command", [["annotate", "evaluate"], ["reproduce"], ["sweep", "--seeds", "1"]])
def test_commands_refuse_a_wrong_folder_before_any_work(command: list[str], tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str],
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_VAR, raising=False)
    ws = tmp_path / "ws"
    assert exeplan([*command, "--workspace", str(ws), "--huric", str(tmp_path / "nowhere"), "--no-track"]) == 2
    err = capsys.readouterr().err
    assert "no en/ folder in it" in err and "nowhere" in err
    assert not (ws / "crowd").exists() and not (ws / "reports").exists()  # nothing was done


def test_every_huric_option_says_where_the_default_comes_from() -> None:
    from exeplan.cli import build_parser

    found = []

    def walk(parser: argparse.ArgumentParser, path: tuple[str, ...]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, (*path, name))
            elif "--huric" in action.option_strings:
                found.append(path)
                assert action.default is None and action.help == HURIC_HELP, path

    walk(build_parser(), ())
    assert sorted(found) == [("annotate", "evaluate"), ("reproduce",), ("sweep",)]
    assert "$EXEPLAN_HURIC" in HURIC_HELP and "skipped" in HURIC_HELP and "../" not in HURIC_HELP
    assert "--huric DIR" in NOT_GIVEN and "$EXEPLAN_HURIC" in NOT_GIVEN


def test_the_report_stage_is_keyed_by_the_huric_it_measured() -> None:
    # A run without HuRIC must not be reused by one given it (nor the other way round).
    report = next(s for s in STAGES if s.name == "report")
    assert stage_params(report, ReproduceConfig())["huric"] is None
    assert stage_params(report, ReproduceConfig(huric="/data/huric"))["huric"] == "/data/huric"


def test_no_module_looks_for_huric_outside_the_package() -> None:
    import exeplan

    root = Path(exeplan.__file__).parent
    offenders = [p.relative_to(root).as_posix() for p in root.rglob("*.py")
                 if "corpora/huric" in (text := p.read_text(encoding="utf-8")) or '"shared"' in text]
    assert offenders == []
