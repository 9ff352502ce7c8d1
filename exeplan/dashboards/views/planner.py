"""Planner: type an instruction, set the world, and see what the planner makes of it.

Shows the detected sub-goals (each clause highlighted with its label), the plan step by step with every
MES parameter and whether the text stated it or interpretation filled it in, the executability broken
down by formula (the learned weights of the plan's task, grounded and satisfied formulas, the hard
checks per step), the notice when the plan is not executable, and, on request, the plan validated in
the MuJoCo workcell with its rendered frames.

Everything is the planning stage's own work: the plan is :meth:`exeplan.planning.planner.Planner.plan`
(what ``exeplan plan`` writes), the clauses come from its ``disambiguate``, the breakdown from
:func:`exeplan.planning.executability.assess`; this page only lays them out.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import pandas as pd
import streamlit as st

from exeplan.dashboards.common import (
    current_workspace,
    extra_missing,
    highlight,
    md_escape,
    mtimes,
    not_yet,
    show_table,
)
from exeplan.extras import ExtraMissing
from exeplan.pipeline.artifacts import Artifacts
from exeplan.plans import Plan
from exeplan.vocabulary import MES_TYPES, SPOTS, SUBGOALS, TOOLS
from exeplan.workspace import Workspace
from exeplan.world import World

PLAN_ID = "dashboard"
EXAMPLE = "Drill a hole at the upper right corner, then clean the dust with a brush."


@st.cache_resource(show_spinner="Loading the planner's models ...", max_entries=2)
def _planner(root: str, key: tuple[tuple[str, int], ...]) -> Any:
    """The planner of the workspace; ``key`` (the model files' mtimes) reloads it after training."""
    from exeplan.planning.planner import Planner

    return Planner.load(Workspace(Path(root)))


def load_planner(ws: Workspace) -> Any | None:
    """The workspace's planner, or None (after saying why) when it cannot be loaded."""
    from exeplan.planning.planner import models_present

    if not models_present(ws):
        not_yet("the trained models (models/detector.json, mln_weights.json, knowledge.json)", "exeplan train")
        return None
    try:
        return _planner(str(ws.root), mtimes(*Artifacts(ws).planner_models()))
    except (OSError, ValueError, KeyError) as e:  # a model file that is half-written or of another version
        st.error(f"The models in {ws.models} cannot be loaded ({type(e).__name__}: {md_escape(str(e))}); "
                 "run `exeplan train` again.")
        return None


@st.cache_data(show_spinner=False, max_entries=2)
def lab_examples(path: str, key: tuple[tuple[str, int], ...]) -> list[dict[str, Any]]:
    """The lab set's instructions with their worlds (JSON), read by the evaluation stage's gold reader."""
    from exeplan.evaluation.evaluate import read_gold

    return [{"id": g.id, "text": g.text, "world": g.world.to_json()} for g in read_gold(path)]


def _use_example(examples: list[dict[str, Any]]) -> None:
    """Put the chosen lab instruction and its world into the widgets (runs before they are drawn)."""
    chosen = st.session_state.get("example")
    example = next((e for e in examples if e["id"] == chosen), None)
    if example is None:
        return
    st.session_state["instruction"] = example["text"]
    for spot, state in example["world"]["spots"].items():
        for attr, value in state.items():
            st.session_state[f"world.{spot}.{attr}"] = bool(value)
    st.session_state["world.tools"] = list(example["world"]["tools"])


def example_picker(ws: Workspace) -> None:
    """A choice of the lab set's instructions (when the workspace has one), to try the planner quickly."""
    lab = Artifacts(ws).generated_lab()
    if not lab.exists():
        return
    examples = lab_examples(str(lab), mtimes(lab))
    labels = {e["id"]: f"{e['id']}: {e['text'][:90]}" for e in examples}
    st.selectbox("Try an instruction of the lab set (sets the text and its world)", list(labels),
                 format_func=labels.get, index=None, key="example", placeholder="choose one ...",
                 on_change=_use_example, args=(examples,))


def world_editor() -> World:
    """Widgets for each spot's dirt, hole and screw and the tools on the rack; returns the world."""
    st.subheader("World")
    cols = st.columns(len(SPOTS))
    spots: dict[str, dict[str, bool]] = {}
    for col, spot in zip(cols, SPOTS, strict=True):
        with col:
            st.markdown(f"**{spot}**")
            spots[spot] = {attr: st.checkbox(attr, key=f"world.{spot}.{attr}")
                           for attr in ("dirty", "hole", "screw")}
    tools = st.multiselect("Tools on the rack", TOOLS, default=list(TOOLS), key="world.tools")
    return World.from_json({"spots": spots, "tools": list(tools)})


def marks(text: str, skeleton: Any) -> list[tuple[int, int, str]]:
    """``(start, end, label)`` of every clause text of the skeleton's events in ``text`` (the text as the
    planner read it), in text order; negated (dropped) steps are labelled ``dropped``."""
    wanted = [(t, e.subgoal) for e in skeleton.events for t in e.texts]
    wanted += [(t, "dropped") for e in skeleton.dropped for t in e.texts]
    found: list[tuple[int, int, str]] = []
    for piece, label in wanted:
        piece = piece.strip()
        k = text.find(piece) if piece else -1
        while k >= 0 and any(k < b and k + len(piece) > a for a, b, _ in found):  # already taken
            k = text.find(piece, k + 1)
        if k >= 0:
            found.append((k, k + len(piece), label))
    return sorted(found)


def show_subgoals(text: str, read_as: str, skeleton: Any) -> None:
    """The instruction with each step's clause on its sub-goal's colour, and the execution order."""
    st.subheader("Detected sub-goals")
    st.markdown("  ".join(highlight(lab, lab) for lab in SUBGOALS) + "  " + highlight("negated (dropped)", "Other"))
    if read_as != text:
        st.caption("Read as (task words' spelling corrected):")
    pieces, pos = [], 0
    for a, b, label in marks(read_as, skeleton):
        pieces.append(md_escape(read_as[pos:a]))
        chunk = read_as[a:b]
        pieces.append(highlight(chunk, "Other") if label == "dropped" else highlight(chunk, label))
        pos = b
    pieces.append(md_escape(read_as[pos:]))
    st.markdown("".join(pieces) or "_(empty)_")
    order = " → ".join(f"**{e.subgoal}**" for e in skeleton.events) or "_none_"
    st.markdown(f"Execution order: {order}")
    rows = [{"#": str(i + 1), "sub-goal": e.subgoal, "stated by": e.text} for i, e in enumerate(skeleton.events)]
    rows += [{"#": "dropped (negated)", "sub-goal": e.subgoal, "stated by": e.text} for e in skeleton.dropped]
    if rows:
        st.dataframe(pd.DataFrame(rows), hide_index=True, width="stretch")


def _value(v: Any) -> str:
    if isinstance(v, tuple | list):
        return ", ".join(v) if v else "(none)"
    return "(none)" if v is None else str(v)


def show_steps(plan: Plan) -> None:
    """Each step with every MES parameter and whether the text stated it or it was filled in."""
    st.subheader(f"Plan: task {plan.task or '(none)'}, {len(plan.steps)} step(s)")
    if not plan.steps:
        st.write("The plan has no steps.")
    for i, step in enumerate(plan.steps, 1):
        mes = step.mes.to_json()
        origin = "inferred by interpretation" if step.origin == "inferred" else "instructed"
        st.markdown(f"**Step {i}: {step.subgoal}** ({origin})")
        rows = []
        for t in MES_TYPES:
            empty = mes[t] in (None, [], ())
            source = ("stated" if t in step.stated else
                      "—" if empty else "filled in (inferred step)" if step.origin == "inferred" else "filled in")
            rows.append({"MES": t, "value": _value(mes[t]), "source": source})
        st.dataframe(pd.DataFrame(rows), hide_index=True, width="stretch", key=f"step.{i}")


def show_executability(plan: Plan, planner: Any) -> None:
    """The score, the formulas behind it (weights of the task's block) and the hard checks."""
    from exeplan.planning.executability import THRESHOLD, assess

    st.subheader("Executability")
    a = assess(plan.task, plan.steps, plan.world, planner.weights)
    c1, c2, c3 = st.columns(3)
    c1.metric("executability", f"{plan.executability:.2f}", help=f"executable when ≥ {THRESHOLD}")
    c2.metric("executable", "yes" if plan.executable else "no")
    c3.metric("hard constraints", "hold" if a.hard_ok else "violated")
    if plan.notice:
        st.warning(f"Not executable: {md_escape(plan.notice)}", icon=":material/report:")
    else:
        st.success("The plan is executable.", icon=":material/check_circle:")
    row = planner.weights.row(plan.task) if plan.task else {}
    formulas = [{"formula": f, f"weight ({plan.task})": row.get(f), "grounded": f in a.grounded,
                 "satisfied": f in a.satisfied} for f in a.grounded]
    if formulas:
        show_table(pd.DataFrame(formulas), key="formulas")
    checks = [{"step": c.index + 1, "sub-goal": c.subgoal, "at": c.loc or "(no spot)",
               "hard checks": "; ".join(c.problems) or "ok"} for c in a.checks]
    if checks:
        st.dataframe(pd.DataFrame(checks), hide_index=True, width="stretch", key="checks")
    if a.goal_problem:
        st.caption(f"Goal: {md_escape(a.goal_problem)}")


def show_simulation(ws: Workspace, plan: Plan) -> None:
    """A button that validates the plan in the workcell; the result and frames stay until the plan changes."""
    st.subheader("Simulation")
    line = json.dumps(plan.to_json(), sort_keys=True)
    digest = hashlib.sha256(line.encode()).hexdigest()[:16]
    # Frames go under the workspace's cache, in a folder named by the plan's hash (never a typed path).
    render_dir = ws.inside(Path("cache") / "dashboard" / "frames" / digest)
    results: dict[str, Any] = st.session_state.setdefault("sim_results", {})
    if st.button("Validate the plan in simulation", key="simulate", disabled=not plan.steps):
        try:
            from exeplan.simulation.validate import validate_plan
        except ExtraMissing as e:  # the sim extra (MuJoCo) is optional
            extra_missing(e)
            return
        with st.spinner("Executing the plan in the MuJoCo workcell ..."):
            results[digest] = validate_plan(plan, render_dir=render_dir)
    result = results.get(digest)
    if result is None:
        st.caption("Runs the plan in the MuJoCo workcell from the world above and renders key frames.")
        return
    if result.success:
        st.success(f"Validated: the plan reached its goal in {result.sim_seconds:.1f} simulated seconds.")
    else:
        st.error(f"Failed: {md_escape(str(result.failure))}")
    if result.events:
        show_table(pd.DataFrame(list(result.events)), key="events")
    frames = sorted(render_dir.glob("*.png")) if render_dir.exists() else []
    gifs = sorted(render_dir.glob("*.gif")) if render_dir.exists() else []
    if gifs:
        st.image(str(gifs[0]), caption="the run")
    if frames:
        cols = st.columns(3)
        for k, frame in enumerate(frames):
            cols[k % 3].image(str(frame), caption=frame.stem.split("_", 1)[-1])
    elif not gifs:
        st.caption("No frames were rendered (off-screen rendering needs EGL or OSMesa).")


def main() -> None:
    ws = current_workspace()
    st.title("Planner")
    planner = load_planner(ws)
    example_picker(ws)
    text = st.text_area("Instruction", key="instruction", placeholder=EXAMPLE, height=100,
                        help="Press Ctrl+Enter or click outside the box to plan.")
    world = world_editor()
    if planner is None:
        return
    if not text.strip():
        st.info("Type an instruction to see its plan.")
        return
    # The plan is exactly what `exeplan plan` makes; the skeleton (the planner's own disambiguation of the
    # same text) only tells which clauses stated which step.
    plan = planner.plan(text, world, id=PLAN_ID)
    skeleton = planner.disambiguate([text], [PLAN_ID])[0]
    read_as = planner.normalise(text)
    left, right = st.columns(2)
    with left:
        show_subgoals(text, read_as, skeleton)
        show_executability(plan, planner)
    with right:
        show_steps(plan)
    show_simulation(ws, plan)
    with st.expander("The plan as `exeplan plan` writes it"):
        st.json(plan.to_json())
        st.download_button("Download plan (JSON)", json.dumps(plan.to_json(), indent=2), file_name="plan.json",
                           mime="application/json", key="download_plan")


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
