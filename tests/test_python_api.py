"""The Python API (issue 19, item 2): importing the planner is cheap, and ``Planner.plan_many`` streams."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from planning_helpers import keyword_planner

ROOT = Path(__file__).resolve().parents[1]

#: What a plan needs but an import must not load (each costs from 0.3 to 1.4 s; spaCy and its model more).
HEAVY = ("sklearn", "spacy", "scipy", "pandas", "pyarrow", "thinc")


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def test_importing_the_planner_loads_neither_scikit_learn_nor_spacy() -> None:
    code = ("import sys, json; import exeplan.planning.planner; from exeplan import Plan, Planner, World; "
            f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                         env=_env())
    assert json.loads(out.stdout) == []


def test_loading_and_planning_load_them_when_needed(tmp_path: Path) -> None:
    from planning_helpers import ready_workspace

    ready_workspace(tmp_path)
    code = ("import sys, json; from exeplan import Planner; p = Planner.load(sys.argv[1]); "
            "plan = p.plan('Drill a hole at the center.'); "
            f"print(json.dumps([plan.subgoals, [m for m in {HEAVY[:2]!r} if m in sys.modules]]))")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True, text=True,
                         check=True, env=_env())
    assert json.loads(out.stdout) == [["DrillHole"], ["sklearn", "spacy"]]


def test_plan_many_streams_batch_by_batch() -> None:
    planner = keyword_planner()
    texts = ["Drill a hole at the center.", "Clean the upper right spot.", "Install a screw.",
             "Wipe the bottom right corner, then drill there.", "Thank you."]
    read: list[int] = []

    def source() -> Iterator[tuple[str, str, Any]]:
        for k, t in enumerate(texts):
            read.append(k)
            yield str(k), t, None

    batches: list[int] = []
    disambiguate = planner.disambiguate

    def counting(ts: Any, ids: Any = None) -> Any:
        batches.append(len(ts))
        return disambiguate(ts, ids)

    planner.disambiguate = counting  # type: ignore[method-assign]
    stream = planner.plan_many(source(), batch_size=2)
    assert read == []  # nothing is read before a plan is asked for
    first = next(stream)
    assert first.id == "0" and read == [0, 1]  # one batch read, not the whole source
    rest = list(stream)
    assert [p.id for p in rest] == ["1", "2", "3", "4"] and read == [0, 1, 2, 3, 4]
    assert batches == [2, 2, 1]  # parsing and detection once per batch
    one_by_one = [keyword_planner().plan(t, id=str(k)) for k, t in enumerate(texts)]
    assert [p.to_json() for p in [first, *rest]] == [p.to_json() for p in one_by_one]


def test_plan_many_refuses_an_empty_batch() -> None:
    with pytest.raises(ValueError, match="batch_size must be at least 1"):
        next(keyword_planner().plan_many([("a", "Drill a hole.", None)], batch_size=0))


def test_the_readmes_python_api_example_runs_and_prints_what_it_says(tmp_path: Path,
                                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    import ast
    import re

    from planning_helpers import ready_workspace

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Python API", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)  # type: ignore[union-attr]
    *body, said = code.rstrip().splitlines()
    assert said.startswith("# ")  # the block ends with the value of its last line, as a comment
    ready_workspace(tmp_path / "workspace")
    monkeypatch.chdir(tmp_path)  # the example loads "workspace" from the current folder
    scope: dict[str, Any] = {}
    exec(compile("\n".join(body[:-1]), "README.md", "exec"), scope)
    assert eval(body[-1], scope) == ast.literal_eval(said[2:])
