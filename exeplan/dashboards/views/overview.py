"""Overview: what the workspace holds, which command makes what is missing, and the way to each page."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pandas as pd
import streamlit as st

from exeplan.dashboards.common import current_workspace
from exeplan.pipeline.artifacts import Artifacts
from exeplan.workspace import Workspace

#: (what, where it is, the command that makes it, the page that shows it).
ARTIFACTS: tuple[tuple[str, Callable[[Artifacts], Path], str, str], ...] = (
    ("AMT batch results of the simulated crowd", Artifacts.crowd_manifest, "exeplan collection simulate",
     "Collection"),
    ("the corpus store", Artifacts.store_pointer, "exeplan collection ingest WORKSPACE/crowd/*.csv", "Collection"),
    ("labels made by people", Artifacts.human_labels, "the Annotation page or exeplan annotate label",
     "Annotation"),
    ("self-training report", Artifacts.table3_report, "exeplan annotate selftrain", "Annotation"),
    ("crowd labels", Artifacts.crowd_label_answers, "exeplan annotate crowdlabel", "Annotation"),
    ("trained models", Artifacts.mln_weights, "exeplan train", "Training"),
    ("MLflow tracking store", Artifacts.tracking_store, "exeplan train", "Training"),
    ("the lab set", Artifacts.generated_lab, "exeplan collection simulate", "Evaluation"),
    ("reproduced tables", lambda art: art.tables(), "exeplan reproduce", "Evaluation"),
    ("plans of the lab set", lambda art: art.plans("exeplan"), "exeplan reproduce", "Evaluation"),
    ("dataset export", lambda art: art.export_dir(), "the Export page or exeplan export", "Export"),
)


def status(ws: Workspace) -> pd.DataFrame:
    art = Artifacts(ws)
    rows = []
    for what, where, command, page in ARTIFACTS:
        p = where(art)
        rel = p.relative_to(ws.root).as_posix()
        here = p.exists() and (p.is_file() or any(p.iterdir()))
        if p == art.tracking_store() and os.environ.get("MLFLOW_TRACKING_URI"):
            here, rel = True, os.environ["MLFLOW_TRACKING_URI"]
        rows.append({"present": "yes" if here else "no", "what": what, "where": rel, "page": page,
                     "made by": "" if here else command})
    return pd.DataFrame(rows)


def main() -> None:
    ws = current_workspace()
    st.title("exeplan")
    st.markdown("Crowd-collected natural-language robot instructions turned into machine-executable plans "
                "(the exePlan method of Liu & Zhang). These pages show what each stage wrote into the workspace.")
    st.caption(f"Workspace: {ws.root}")
    st.table(status(ws).set_index("what"))
    from exeplan.dashboards.app import PAGES, VIEWS

    cols = st.columns(3)
    for i, (script, title, icon) in enumerate(p for p in PAGES if p[0] != "overview.py"):
        cols[i % 3].page_link(VIEWS / script, label=title, icon=icon)

if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
