"""Overview: what the workspace holds, which command makes what is missing, and the way to each page."""

from __future__ import annotations

import os

import pandas as pd
import streamlit as st

from exeplan.dashboards.common import current_workspace
from exeplan.workspace import Workspace

#: (what, path under the workspace, the command that makes it, the page that shows it).
ARTIFACTS: tuple[tuple[str, str, str, str], ...] = (
    ("AMT batch results of the simulated crowd", "crowd/manifest.json", "exeplan collection simulate", "Collection"),
    ("the corpus store", "store/CURRENT", "exeplan collection ingest WORKSPACE/crowd/*.csv",
     "Collection"),
    ("labels made by people", "store/labels.parquet", "the Annotation page or exeplan annotate label",
     "Annotation"),
    ("self-training report", "reports/annotation_table3.json", "exeplan annotate selftrain", "Annotation"),
    ("crowd labels", "crowd/label_answers.parquet", "exeplan annotate crowdlabel", "Annotation"),
    ("trained models", "models/mln_weights.json", "exeplan train", "Training"),
    ("MLflow tracking store", "mlflow.db", "exeplan train", "Training"),
    ("the lab set", "crowd/lab.jsonl", "exeplan collection simulate", "Evaluation"),
    ("reproduced tables", "reports/tables.json", "exeplan reproduce", "Evaluation"),
    ("plans of the lab set", "reports/plans_exeplan.jsonl", "exeplan reproduce", "Evaluation"),
    ("dataset export", "export", "the Export page or exeplan export", "Export"),
)


def status(ws: Workspace) -> pd.DataFrame:
    rows = []
    for what, rel, command, page in ARTIFACTS:
        p = ws.root / rel
        here = p.exists() and (p.is_file() or any(p.iterdir()))
        if rel == "mlflow.db" and os.environ.get("MLFLOW_TRACKING_URI"):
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
