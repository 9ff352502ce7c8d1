"""The two HIT designs of the paper, for Amazon Mechanical Turk: plan level and MES level.

For each design this module writes

- ``template.html``: a crowd-html-elements form (``<crowd-form>``, ``<crowd-instructions>`` with good and
  bad examples) with ``${variable}`` placeholders, for a batch project on the requester website;
- ``batch_input.csv``: the batch input that fills the placeholders (plan level: one row per task x
  spot; MES level: one row per sub-goal);
- ``questions/<row>.xml``: for each batch row, the filled form wrapped in the 2011-11-11 ``HTMLQuestion``
  schema, which is what ``create_hit(Question=...)`` of boto3's ``mturk`` client takes;
- ``hit.json``: the HIT's title, description, keywords, reward and durations.

The form's input names are the answer fields of CONTRACTS.md (``instructions``; ``precon``, ``loc``,
``act``, ``tool``, ``req``), so that the batch results go through :mod:`exeplan.collection.ingest`.
Nothing here calls the network. To publish the designs in the MTurk sandbox with boto3 (not a
dependency of exeplan; ``pip install boto3`` and configure AWS credentials first)::

    import json, pathlib
    import boto3

    mturk = boto3.client("mturk", region_name="us-east-1",
                         endpoint_url="https://mturk-requester-sandbox.us-east-1.amazonaws.com")
    design = pathlib.Path("workspace/hits/plan")          # written by `exeplan collection hits`
    meta = json.loads((design / "hit.json").read_text())
    for xml in sorted((design / "questions").glob("*.xml")):
        hit = mturk.create_hit(
            Title=meta["title"], Description=meta["description"], Keywords=meta["keywords"],
            Reward=meta["reward"], MaxAssignments=meta["max_assignments"],
            LifetimeInSeconds=meta["lifetime_s"], AssignmentDurationInSeconds=meta["assignment_duration_s"],
            AutoApprovalDelayInSeconds=meta["auto_approval_delay_s"], Question=xml.read_text())
        print(xml.stem, "https://workersandbox.mturk.com/mturk/preview?groupId="
              + hit["HIT"]["HITGroupId"])

Drop ``endpoint_url`` to publish for real (and pay real money). Batch results downloaded from the
requester website are ingested with ``exeplan collection ingest FILE.csv``.

Examples
--------
>>> d = plan_design()
>>> sorted(placeholders(d.template))
['spot', 'task_phrase']
>>> len(d.rows), d.rows[0]["task_phrase"]
(9, 'drill a hole')
>>> plan_question({"task_phrase": "install a screw", "spot": "upper-right"})
"For instructing a robot to perform the task 'install a screw at the upper-right spot', please give \
your step-by-step instructions."
"""

from __future__ import annotations

import csv
import html
import io
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final

from exeplan.vocabulary import CLEAN, DRILL, INSTALL, SPOTS, SUBGOAL_OF_TASK, SUBGOALS, TASKS
from exeplan.workspace import atomic_write_json, atomic_write_text

#: The namespace of the HTMLQuestion schema that ``create_hit`` accepts.
HTML_QUESTION_NS: Final = ("http://mechanicalturk.amazonaws.com/AWSMechanicalTurkDataSchemas/"
                           "2011-11-11/HTMLQuestion.xsd")
CROWD_ELEMENTS_JS: Final = "https://assets.crowd.aws/crowd-html-elements.js"

#: How the HITs name each task (the batch input's ``task_phrase``).
TASK_PHRASES: Final[Mapping[str, str]] = {"drill": "drill a hole", "clean": "clean the spot",
                                          "install": "install a screw"}
SUBGOAL_PHRASES: Final[Mapping[str, str]] = {DRILL: "drill a hole", CLEAN: "clean a spot",
                                             INSTALL: "install a screw"}
#: The paper's plan-level question, with the batch input's columns as fields.
PLAN_QUESTION: Final = ("For instructing a robot to perform the task '{task_phrase} at the {spot} spot', "
                        "please give your step-by-step instructions.")
#: The paper's MES-level question.
MES_QUESTION: Final = ("For the robot step '{subgoal_phrase}', please describe the five types of MES "
                       "parameters (location, actions sequence, tool usage, human requirement, working "
                       "precondition) according to your expression habits.")
#: The MES-level form's fields: answer name -> what the worker is asked.
MES_FIELDS: Final[Mapping[str, str]] = {
    "loc": "Location: where does the robot do this step?",
    "act": "Actions sequence: which actions, in which order?",
    "tool": "Tool usage: which tool does the robot use?",
    "req": "Human requirement: how should the robot do it (e.g. speed, care)?",
    "precon": "Working precondition: what must be true before the step can start?",
}

_PLACEHOLDER: Final = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")


def plan_question(inputs: Mapping[str, str]) -> str:
    """The plan-level question a worker saw for one batch input row."""
    phrase = inputs.get("task_phrase") or TASK_PHRASES.get(inputs.get("task", ""), inputs.get("task", ""))
    return PLAN_QUESTION.format(task_phrase=phrase, spot=inputs.get("spot", ""))


def mes_question(inputs: Mapping[str, str]) -> str:
    """The MES-level question a worker saw for one batch input row."""
    subgoal = inputs.get("subgoal", "")
    return MES_QUESTION.format(subgoal_phrase=inputs.get("subgoal_phrase") or SUBGOAL_PHRASES.get(subgoal,
                                                                                                subgoal))


def question_text(question_type: str, inputs: Mapping[str, str]) -> str:
    """The question of a HIT of ``question_type`` (``plan``/``mes``), else ``""``."""
    if question_type == "plan":
        return plan_question(inputs)
    if question_type == "mes":
        text = mes_question(inputs)
        return text + " " + " ".join(MES_FIELDS.values())
    return ""


@dataclass(frozen=True, slots=True)
class HitDesign:
    """One HIT design: the form, its batch input rows and the HIT's properties."""

    name: str
    title: str
    description: str
    keywords: str
    reward: str
    template: str
    rows: tuple[Mapping[str, str], ...]
    frame_height: int = 0  # 0: the worker's browser sizes the frame (AMT's recommendation)
    max_assignments: int = 9
    lifetime_s: int = 7 * 24 * 3600
    assignment_duration_s: int = 1800
    auto_approval_delay_s: int = 3 * 24 * 3600

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(self.rows[0])


def placeholders(template: str) -> set[str]:
    """The ``${name}`` placeholders of a template."""
    return set(_PLACEHOLDER.findall(template))


def render(template: str, row: Mapping[str, str]) -> str:
    """Fill the placeholders with HTML-escaped values, as the requester website does for a batch."""
    missing = placeholders(template) - set(row)
    if missing:
        raise KeyError(f"no value for placeholder(s) {sorted(missing)}")
    return _PLACEHOLDER.sub(lambda m: html.escape(str(row[m.group(1)])), template)


def html_question(html_content: str, frame_height: int = 0) -> str:
    """The HTMLQuestion XML that ``create_hit(Question=...)`` accepts, around a complete HTML page.

    >>> import xml.etree.ElementTree as ET
    >>> root = ET.fromstring(html_question("<p>hi ]]> there</p>"))
    >>> root.tag == "{%s}HTMLQuestion" % HTML_QUESTION_NS, root[0].text.strip()
    (True, '<p>hi ]]> there</p>')
    """
    # "]]>" would end the CDATA section early: split it across two sections.
    body = html_content.replace("]]>", "]]]]><![CDATA[>")
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<HTMLQuestion xmlns="{HTML_QUESTION_NS}">\n'
            f"  <HTMLContent><![CDATA[\n{body}\n]]></HTMLContent>\n"
            f"  <FrameHeight>{int(frame_height)}</FrameHeight>\n</HTMLQuestion>\n")


def _page(title: str, form: str) -> str:
    return ("<!DOCTYPE html>\n<html>\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n"
            f'<script src="{CROWD_ELEMENTS_JS}"></script>\n</head>\n<body>\n{form}</body>\n</html>\n')


_PLAN_FORM: Final = """\
<crowd-form answer-format="flatten-objects">
  <crowd-instructions link-text="View instructions" link-type="button">
    <short-summary>
      <p>Tell a robot arm, in your own words, how to do a task on a work board, step by step.</p>
    </short-summary>
    <detailed-instructions>
      <p>The robot works on a board with three spots: <b>center</b>, <b>upper-right</b> and
      <b>bottom-right</b>. It has a driller, a screwdriver and cleaning tools (brush, air hose, cloth,
      rag, broom, sweeper). Write the instructions you would give it, as you would say them to a
      helper: which steps, in which order, where, with which tool, and how (e.g. slowly, firmly).</p>
      <p>Write in English, in full sentences. Do not copy the question.</p>
    </detailed-instructions>
    <positive-example>
      <p>Task: install a screw at the upper-right spot.</p>
      <p>"Go to the upper right corner. First drill a hole there with the driller. Then brush the chips
      away. Finally take a screw and tighten it into the hole with the screwdriver, firmly."</p>
    </positive-example>
    <negative-example>
      <p>"install a screw at the upper-right spot" (copies the question, no steps)</p>
      <p>"good job asdf" (not instructions)</p>
    </negative-example>
  </crowd-instructions>

  <p><strong>For instructing a robot to perform the task '${task_phrase} at the ${spot} spot', please
  give your step-by-step instructions.</strong></p>
  <crowd-text-area name="instructions" rows="6" max-length="4000" required
    placeholder="Step-by-step instructions for the robot"></crowd-text-area>
</crowd-form>
"""

_MES_FIELD: Final = """\
  <p>{question}</p>
  <crowd-text-area name="{name}" rows="2" max-length="1000" required></crowd-text-area>
"""

_MES_FORM: Final = """\
<crowd-form answer-format="flatten-objects">
  <crowd-instructions link-text="View instructions" link-type="button">
    <short-summary>
      <p>Describe, in your own words, the details a robot needs for one step of a task.</p>
    </short-summary>
    <detailed-instructions>
      <p>The robot works on a board with three spots (center, upper-right, bottom-right) and has a
      driller, a screwdriver and cleaning tools. For the step shown, say how you would tell the robot
      each of the five kinds of detail (MES parameters): location, actions sequence, tool usage,
      human requirement and working precondition. Use your own words; several ways are welcome.</p>
    </detailed-instructions>
    <positive-example>
      <p>Step: drill a hole. Location: "at the middle of the board". Actions: "move there, drill, then
      pull back". Tool: "use the drilling machine". Requirement: "go slowly and precisely".
      Precondition: "the point must be clean and have no hole yet".</p>
    </positive-example>
    <negative-example>
      <p>Location: "location" (repeats the field name). Tool: "n/a". Requirement: "asdf qwer".</p>
    </negative-example>
  </crowd-instructions>

  <p><strong>For the robot step '${subgoal_phrase}', please describe the five types of MES parameters
  (location, actions sequence, tool usage, human requirement, working precondition) according to your
  expression habits.</strong></p>
{fields}</crowd-form>
"""


def plan_design(reward: str = "0.10") -> HitDesign:
    """The plan-level HIT: one batch row per task x spot."""
    rows = tuple({"task": t, "spot": s, "task_phrase": TASK_PHRASES[t]} for t in TASKS for s in SPOTS)
    return HitDesign(
        name="plan", title="Give a robot step-by-step instructions for a simple task",
        description="Write, in your own words, how a robot arm should drill, clean or install a screw "
                    "at a spot on a board.",
        keywords="instructions, robot, writing, English", reward=reward,
        template=_page("Robot instructions", _PLAN_FORM), rows=rows)


def mes_design(reward: str = "0.15") -> HitDesign:
    """The MES-level HIT: one batch row per sub-goal, five answer fields (the MES types)."""
    fields = "".join(_MES_FIELD.format(question=html.escape(q), name=n) for n, q in MES_FIELDS.items())
    rows = tuple({"subgoal": g, "subgoal_phrase": SUBGOAL_PHRASES[g],
                  "task": next(t for t in TASKS if SUBGOAL_OF_TASK[t] == g)} for g in SUBGOALS)
    return HitDesign(
        name="mes", title="Describe the details of one robot step in your own words",
        description="Say how you would tell a robot the location, actions, tool, requirements and "
                    "preconditions of one step (drill, clean or install a screw).",
        keywords="robot, instructions, description, English", reward=reward,
        template=_page("Robot step details", _MES_FORM.replace("{fields}", fields)), rows=rows)


def _row_name(row: Mapping[str, str]) -> str:
    """A file name for one batch row: its unit (annotation HITs), sub-goal (MES level) or task and spot."""
    if "unit_key" in row:
        parts = [row["unit_key"]]
    else:
        parts = [row["subgoal"]] if "subgoal" in row else [row["task"], row["spot"]]
    return "_".join(re.sub(r"[^A-Za-z0-9]+", "-", p) for p in parts)


def _csv(rows: Sequence[Mapping[str, str]]) -> str:
    # Verbatim, not spreadsheet-escaped (exeplan.spreadsheet): AMT pastes each cell into the HIT page,
    # where an escaping quote would show to the worker. Do not open this file in a spreadsheet.
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def write_design(design: HitDesign, out: str | Path) -> list[Path]:
    """Write one design's files into ``out/<design.name>/``; returns the paths written."""
    folder = Path(out) / design.name
    written = [atomic_write_text(folder / "template.html", design.template),
               atomic_write_text(folder / "batch_input.csv", _csv(design.rows)),
               atomic_write_json(folder / "hit.json", {
                   "title": design.title, "description": design.description, "keywords": design.keywords,
                   "reward": design.reward, "max_assignments": design.max_assignments,
                   "lifetime_s": design.lifetime_s, "assignment_duration_s": design.assignment_duration_s,
                   "auto_approval_delay_s": design.auto_approval_delay_s,
                   "frame_height": design.frame_height, "columns": list(design.columns)})]
    for row in design.rows:
        xml = html_question(render(design.template, row), design.frame_height)
        written.append(atomic_write_text(folder / "questions" / f"{_row_name(row)}.xml", xml))
    return written


def write_hit_designs(out: str | Path) -> list[Path]:
    """Write both designs (plan and MES level) into ``out``; returns the paths written.

    >>> import tempfile
    >>> paths = write_hit_designs(tempfile.mkdtemp())
    >>> sorted({p.parent.name for p in paths})
    ['mes', 'plan', 'questions']
    >>> len([p for p in paths if p.suffix == ".xml"])
    12
    """
    return [*write_design(plan_design(), out), *write_design(mes_design(), out)]

