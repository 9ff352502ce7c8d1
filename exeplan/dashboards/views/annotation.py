"""Annotation: label units (clauses) by hand, see the self-training learning curve and crowd agreement.

Labelling: units of the store's instructions (quality-flagged ones left out, as
:func:`exeplan.annotation.data.store_instructions` does), least certain first for the trained detector
(:func:`exeplan.annotation.labelling.uncertainty_order`, the terminal labeller's order). Each unit is
shown in its instruction with its dependency parse drawn by spaCy's displaCy; every answer is saved at
once to ``store/labels.parquet`` (:func:`exeplan.annotation.data.save_label`), undo removes it
(:func:`~exeplan.annotation.data.remove_last_label`).

The learning curve comes from ``reports/annotation_table3.json`` (``exeplan annotate selftrain``), the
crowd agreement from ``crowd/label_answers.parquet`` and ``store/crowd_labels.parquet``
(``exeplan annotate crowdlabel``) through :func:`exeplan.annotation.crowd_labels.agreement`.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

import altair as alt
import pandas as pd
import streamlit as st

from exeplan.annotation.data import current_labels, label_counts, read_labels, remove_last_label, save_label
from exeplan.annotation.parsing import Unit
from exeplan.collection.sentences import split_sentences
from exeplan.collection.store import CorpusStore
from exeplan.dashboards.common import md_escape, mtimes, produced, show_table, workspace_page
from exeplan.pipeline.artifacts import Artifacts
from exeplan.vocabulary import LABELS
from exeplan.workspace import Workspace

#: Keyboard shortcuts of the label buttons (Streamlit reserves C and R, so digits).
KEYS = {"CleanSpot": "1", "DrillHole": "2", "InstallScrew": "3", "Other": "4"}


@st.cache_resource(show_spinner="Parsing the store's instructions ...", max_entries=2)
def _units(root: str, key: tuple[tuple[str, int], ...]) -> tuple[dict[str, str], list[Unit]]:
    """(instruction texts by id, units in labelling order); ``key``: store and detector mtimes."""
    from exeplan.annotation.data import store_instructions
    from exeplan.annotation.detector import SubgoalDetector
    from exeplan.annotation.labelling import uncertainty_order
    from exeplan.annotation.parsing import Parser

    ws = Workspace(Path(root))
    instructions = store_instructions(ws, Parser(ws, progress=False))
    units = [u for ins in instructions for u in ins.units]
    det_path = Artifacts(ws).planner_detector()
    detector = SubgoalDetector.load(det_path) if det_path.exists() else None
    order = uncertainty_order(units, detector)
    return {ins.instruction_id: ins.text for ins in instructions}, [units[k] for k in order]


@st.cache_resource(show_spinner=False, max_entries=2)
def _detector(path: str, key: tuple[tuple[str, int], ...]) -> Any:
    from exeplan.annotation.detector import SubgoalDetector

    return SubgoalDetector.load(path)


def dependency_svg(unit: Unit) -> str:
    """The unit's parse (from the stage's parser) as displaCy's SVG.

    The tokens already carry the parse, so displaCy draws them in its ``manual`` mode instead of
    parsing again; displaCy escapes the words, and the tags and labels are escaped here.
    """
    from spacy import displacy

    words = [{"text": t.text, "tag": html.escape(t.tag)} for t in unit.tokens]
    arcs = [{"start": min(t.i, t.head), "end": max(t.i, t.head), "label": html.escape(t.dep),
             "dir": "left" if t.i < t.head else "right"} for t in unit.tokens if t.head != t.i]
    return displacy.render({"words": words, "arcs": arcs}, style="dep", manual=True, jupyter=False,
                           options={"compact": True, "distance": 95, "offset_x": 30})


def _save(ws: Workspace, unit: Unit, label: str) -> None:
    save_label(ws, unit.key, unit.text, label, st.session_state.get("label.annotator") or "dashboard")
    st.session_state["label.history"].append(unit.key)


def _skip(unit: Unit) -> None:
    st.session_state["label.skipped"].append(unit.key)


def _undo(ws: Workspace) -> None:
    history = st.session_state["label.history"]
    if history:
        remove_last_label(ws, history.pop())


def labelling_section(ws: Workspace) -> None:
    st.subheader("Label units")
    store = CorpusStore(ws)
    if not produced(store.path("instructions"), "the corpus store", "exeplan collection ingest FILE.csv"):
        return
    st.session_state.setdefault("label.history", [])
    st.session_state.setdefault("label.skipped", [])
    key = mtimes(store.path("instructions"), store.path("qc_flags"), Artifacts(ws).planner_detector())
    texts, units = _units(str(ws.root), key)
    done = current_labels(ws)
    skipped = set(st.session_state["label.skipped"])
    pending = [u for u in units if u.key not in done and u.key not in skipped]
    if not pending and skipped:  # every unit left was skipped: offer them again
        st.session_state["label.skipped"] = []
        pending = [u for u in units if u.key not in done]
    c1, c2, c3 = st.columns([2, 1, 1])
    c1.text_input("Annotator", value="dashboard", key="label.annotator")
    c2.metric("labelled", sum(1 for u in units if u.key in done))
    c3.metric("to label", len(pending))
    if not pending:
        st.success("Every unit of the store is labelled.")
    else:
        unit = pending[0]
        text = texts.get(unit.instruction_id, "")
        sentences = split_sentences(text)
        sentence = sentences[unit.sentence_index] if unit.sentence_index < len(sentences) else unit.text
        st.caption(f"Unit {unit.key} (instruction {unit.instruction_id}, sentence {unit.sentence_index + 1} "
                   f"of {len(sentences)})")
        before, after = sentence[:unit.start], sentence[unit.start + len(unit.text):]
        st.markdown(md_escape(before) + f":violet-background[**{md_escape(unit.text)}**]" + md_escape(after))
        with st.expander("Whole instruction"):
            st.text(text)
        det_path = Artifacts(ws).planner_detector()
        guess = _detector(str(det_path), mtimes(det_path)).predict([unit])[0] if det_path.exists() else None
        if guess is not None:
            st.caption(f"The trained detector says: {guess} (its button is preselected: Enter accepts it)")
        dependency_tree(unit)
        cols = st.columns(5)
        for col, label in zip(cols[:4], LABELS, strict=True):
            # The model's suggestion is the one primary button, and Enter presses it: one key to accept.
            suggested = label == guess
            col.button(label, key=f"label.{label}", on_click=_save,
                       args=(ws, unit, label), type="primary" if suggested else "secondary", width="stretch",
                       shortcut="Enter" if suggested else KEYS[label],
                       help=f"shortcut: {'Enter' if suggested else KEYS[label]}")
        cols[4].button("Skip", key="label.skip", on_click=_skip, args=(unit,), width="stretch", shortcut="s",
                       help="shortcut: s")
    history = st.session_state["label.history"]
    st.button("Undo the last label", key="label.undo", on_click=_undo, args=(ws,), disabled=not history,
              shortcut="u", help="shortcut: u")
    labels = read_labels(ws)
    if len(labels):
        st.markdown("**Labels so far** (`store/labels.parquet`; the latest answer per unit counts)")
        counts = label_counts(current_labels(ws))
        show_table(pd.DataFrame([counts]), key="label.counts", width="content")
        show_table(labels.tail(20).iloc[::-1], key="label.table")


def zoomed_domain(values: pd.Series, pad: float = 0.05, lo: float = 0.0, hi: float = 1.0) -> list[float]:
    """An axis range around the data (``pad`` of its span, at least 0.02, each side), inside ``[lo, hi]``.

    A fixed 0..1 axis drew curves between 0.9 and 1.0 as flat lines along the top.

    >>> zoomed_domain(pd.Series([0.92, 0.97]))
    [0.9, 0.99]
    """
    vmin, vmax = float(values.min()), float(values.max())
    margin = max(pad * (vmax - vmin), 0.02)
    return [round(max(lo, vmin - margin), 4), round(min(hi, vmax + margin), 4)]


def learning_curve(df: pd.DataFrame) -> alt.Chart:
    """Test precision against the units added, the y-axis zoomed to the data (:func:`zoomed_domain`)."""
    y = alt.Y("test precision:Q", scale=alt.Scale(domain=zoomed_domain(df["test precision"]), zero=False),
              axis=alt.Axis(format=".2f"))
    return (alt.Chart(df).mark_line(point=True, clip=True)
            .encode(x="unlabelled units added:Q", y=y, color="model:N",
                    tooltip=["model", "unlabelled units added", alt.Tooltip("test precision:Q", format=".3f")])
            .properties(height=300))


def dependency_tree(unit: Unit) -> None:
    """The unit's dependency parse at its natural size, in a box that scrolls sideways when it is wider
    than the page (shrunk to the page's width, a long clause's words and labels were unreadable)."""
    svg = dependency_svg(unit)
    width = _svg_width(svg)
    # As an image: the browser draws the SVG without running anything in it.
    # A style rule of our own (no crowd text in it): the tree's box scrolls sideways instead of overflowing.
    st.html("<style>.st-key-label-tree { overflow-x: auto; }</style>")
    with st.container(horizontal=True, key="label.tree", horizontal_alignment="left"):
        st.image(svg, caption="dependency parse (spaCy, drawn by displaCy)", width=width or "content")


def _svg_width(svg: str) -> int | None:
    import re

    m = re.search(r'<svg[^>]*\bwidth="(\d+)', svg)
    return int(m.group(1)) if m else None


def learning_curve_section(ws: Workspace) -> None:
    st.subheader("Self-training learning curve (Algorithm 1)")
    path = Artifacts(ws).table3_report()
    if not produced(path, "the self-training report (reports/annotation_table3.json)", "exeplan annotate selftrain"):
        return
    report = json.loads(path.read_text(encoding="utf-8"))
    rows = [{"model": name, "unlabelled units added": n, "test precision": p}
            for name, run in report.get("selftrain", {}).items() for n, p in run.get("curve", [])]
    if rows:
        st.altair_chart(learning_curve(pd.DataFrame(rows)), width="stretch")
    runs = [{"model": name, "fits": run.get("fits"), "seconds": run.get("seconds"),
             "pool labels = gold": run.get("pool_gold_agreement")} for name, run in report.get("selftrain", {}).items()]
    if runs:
        show_table(pd.DataFrame(runs), key="selftrain.runs", digits=3, width="content")
    split = report.get("split")
    if split:
        st.caption(f"Seeds {split.get('seed')}, unlabelled pool {split.get('pool')}, test {split.get('test')} units.")


@st.cache_data(show_spinner="Computing agreement ...", max_entries=2)
def _agreement(root: str, key: tuple[tuple[str, int], ...]) -> dict[str, Any]:
    from exeplan.annotation.crowd_labels import agreement

    art = Artifacts(Workspace(Path(root)))
    answers = pd.read_parquet(art.crowd_label_answers())
    agg_path = art.crowd_labels()
    aggregated = None
    if agg_path.exists():
        agg = pd.read_parquet(agg_path)
        aggregated = pd.Series(agg["label"].to_numpy(), index=agg["unit_key"].to_numpy())
    return agreement(answers, aggregated)


def agreement_section(ws: Workspace) -> None:
    st.subheader("Crowd label agreement")
    art = Artifacts(ws)
    answers = art.crowd_label_answers()
    where = answers.relative_to(ws.root).as_posix()
    if not produced(answers, f"crowd labels ({where})", "exeplan annotate crowdlabel"):
        return
    ag = _agreement(str(ws.root), mtimes(answers, art.crowd_labels()))
    c1, c2, c3 = st.columns(3)
    c1.metric("Krippendorff's alpha", f"{ag['alpha']:.3f}")
    c2.metric("answers", ag["n_answers"])
    c3.metric("units", ag["n_tasks"])
    acc = pd.DataFrame(sorted(ag["worker_accuracy"].items(), key=lambda kv: kv[1]),
                       columns=["worker", "accuracy vs aggregate"])
    st.altair_chart(alt.Chart(acc).mark_bar().encode(
        x=alt.X("worker:N", sort="y"), y=alt.Y("accuracy vs aggregate:Q", scale=alt.Scale(domain=[0, 1])),
        tooltip=["worker", "accuracy vs aggregate"]).properties(height=260), width="stretch")
    st.caption("Per-worker accuracy against the Dawid-Skene aggregate (crowd-kit).")


def main() -> None:
    workspace_page("Annotation", {"Labelling": labelling_section, "Learning curve": learning_curve_section,
                                  "Crowd agreement": agreement_section})


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
