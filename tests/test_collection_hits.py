"""HIT designs: templates, batch input CSVs and HTMLQuestion XML for both question types."""

from __future__ import annotations

import csv
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser
from pathlib import Path

import pytest

from exeplan.collection.hits import (
    HTML_QUESTION_NS,
    mes_design,
    placeholders,
    plan_design,
    render,
    write_hit_designs,
)
from exeplan.vocabulary import MES_TYPES, SPOTS, SUBGOALS, TASKS


class _Names(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.names: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        self.names += [v for k, v in attrs if k == "name" and v]


def parse(html: str) -> _Names:
    p = _Names()
    p.feed(html)
    return p


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("hits")
    write_hit_designs(out)
    return out


def test_files_of_both_designs(written: Path) -> None:
    for name, n_rows in (("plan", len(TASKS) * len(SPOTS)), ("mes", len(SUBGOALS))):
        folder = written / name
        assert (folder / "template.html").exists() and (folder / "hit.json").exists()
        with open(folder / "batch_input.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        assert len(rows) == n_rows
        assert len(list((folder / "questions").glob("*.xml"))) == n_rows


def test_placeholders_match_the_batch_csv(written: Path) -> None:
    for name in ("plan", "mes"):
        template = (written / name / "template.html").read_text()
        with open(written / name / "batch_input.csv", newline="") as fh:
            reader = csv.DictReader(fh)
            columns = set(reader.fieldnames or [])
            rows = list(reader)
        used = placeholders(template)
        assert used and used <= columns, (name, used, columns)
        for row in rows:
            assert "${" not in render(template, row)


def test_plan_rows_cover_every_task_and_spot() -> None:
    rows = plan_design().rows
    assert {(r["task"], r["spot"]) for r in rows} == {(t, s) for t in TASKS for s in SPOTS}
    assert {r["subgoal"] for r in mes_design().rows} == set(SUBGOALS)


def test_forms_use_crowd_elements_and_contract_field_names() -> None:
    plan = parse(plan_design().template)
    for tag in ("crowd-form", "crowd-instructions", "positive-example", "negative-example", "short-summary"):
        assert tag in plan.tags
    assert plan.names == ["instructions"]
    assert sorted(parse(mes_design().template).names) == sorted(MES_TYPES)
    assert "https://assets.crowd.aws/crowd-html-elements.js" in plan_design().template


def test_html_question_xml(written: Path) -> None:
    xml = (written / "plan" / "questions" / "install_upper-right.xml").read_text()
    root = ET.fromstring(xml)
    assert root.tag == f"{{{HTML_QUESTION_NS}}}HTMLQuestion"
    assert HTML_QUESTION_NS.endswith("/2011-11-11/HTMLQuestion.xsd")
    content = root.find(f"{{{HTML_QUESTION_NS}}}HTMLContent")
    height = root.find(f"{{{HTML_QUESTION_NS}}}FrameHeight")
    assert content is not None and height is not None and height.text is not None
    assert int(height.text) >= 0
    assert "<![CDATA[" in xml
    html = content.text or ""
    assert html.strip().startswith("<!DOCTYPE html>")
    assert ("For instructing a robot to perform the task 'install a screw at the upper-right spot', please"
            in re.sub(r"\s+", " ", html))
    assert "${" not in html


def test_values_are_escaped_when_rendered() -> None:
    out = render("<p>${task_phrase}</p>", {"task_phrase": "<script>x</script>"})
    assert out == "<p>&lt;script&gt;x&lt;/script&gt;</p>"
    with pytest.raises(KeyError, match="spot"):
        render("${spot}", {})
