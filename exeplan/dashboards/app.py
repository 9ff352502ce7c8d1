"""The exeplan dashboards: a Streamlit multipage app over every stage.

Run it with ``exeplan dashboard [--workspace DIR] [--port N]``, or directly::

    python -m streamlit run exeplan/dashboards/app.py -- --workspace DIR

Each page is a script in ``views/``; pages only call the stages' public functions and show what they
return (DESIGN section 9: the dashboards are a face and hold no logic of their own).
"""

from __future__ import annotations

from pathlib import Path

import streamlit as st

from exeplan.dashboards.common import current_workspace

VIEWS = Path(__file__).resolve().parent / "views"

#: (script, title, icon) of each page: the overview (the default page, at "/"), then the pipeline's order.
PAGES: tuple[tuple[str, str, str], ...] = (
    ("overview.py", "Overview", ":material/home:"),
    ("collection.py", "Collection", ":material/groups:"),
    ("annotation.py", "Annotation", ":material/label:"),
    ("training.py", "Training", ":material/model_training:"),
    ("evaluation.py", "Evaluation", ":material/table_chart:"),
    ("planner.py", "Planner", ":material/precision_manufacturing:"),
    ("export.py", "Export", ":material/download:"),
)


def main() -> None:
    st.set_page_config(page_title="exeplan", page_icon=":material/precision_manufacturing:", layout="wide")
    ws = current_workspace()
    pages = [st.Page(VIEWS / script, title=title, icon=icon, url_path=Path(script).stem)
             for script, title, icon in PAGES]
    nav = st.navigation(pages)
    with st.sidebar:
        st.caption("Workspace")
        st.code(str(ws.root), language=None)
    nav.run()


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
