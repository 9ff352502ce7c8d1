"""Export: choose a format, export the corpus with its labels, preview the data card, download the dataset.

The export is the collection stage's :func:`exeplan.collection.export.export_dataset` (salted worker
hashes, scrubbed free text, the data card with numbers computed from the data); this page picks the
format, writes into ``WORKSPACE/export/<format>/`` and zips that folder for the download.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import pandas as pd
import streamlit as st

from exeplan.collection.store import CorpusStore
from exeplan.dashboards.common import current_workspace, extra_missing, not_yet, tree_mtimes
from exeplan.extras import ExtraMissing, require
from exeplan.pipeline.artifacts import Artifacts


@st.cache_data(show_spinner="Packing the dataset ...", max_entries=3)
def zipped(folder: str, key: tuple[tuple[str, int], ...]) -> bytes:
    """The export folder as a ZIP archive (``key``: its files' mtimes, so a new export is packed again)."""
    buf = io.BytesIO()
    root = Path(folder)
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for path, _ in key:
            p = Path(path)
            zf.write(p, arcname=str(Path(root.name) / p.relative_to(root)))
    return buf.getvalue()


def split_card(card: str) -> tuple[str, str]:
    """(YAML header, Markdown body) of a data card that starts with a ``---`` block."""
    if card.startswith("---\n"):
        end = card.find("\n---", 4)
        if end >= 0:
            return card[4:end], card[end + 4:].lstrip("\n")
    return "", card


def preview_table(path: Path) -> pd.DataFrame:
    """The first rows of one exported table, whatever its format."""
    if path.suffix == ".parquet":
        return pd.read_parquet(path).head(20)
    if path.suffix == ".jsonl":
        return pd.read_json(path, lines=True, nrows=20)
    return pd.read_csv(path, nrows=20)


def main() -> None:
    ws = current_workspace()
    st.title("Export")
    from exeplan.collection.export import FORMATS, export_dataset

    try:
        require("export", what="The dataset export")  # the card's Hugging Face header and Croissant file
    except ExtraMissing as e:
        extra_missing(e)
        return
    if CorpusStore(ws).is_empty():
        not_yet("the corpus store", "exeplan collection simulate` and `exeplan collection ingest WORKSPACE/crowd/*.csv")
        return
    fmt = st.selectbox("Format", FORMATS, key="export.format",
                       help="Parquet keeps the types; JSON Lines and CSV are read everywhere.")
    out = ws.inside(Artifacts(ws).export_dir(fmt))  # a fixed folder per format, never a typed path
    st.caption(f"Writes into {out}. Worker IDs become salted hashes; e-mail addresses and phone numbers in "
               "free text are scrubbed.")
    if st.button("Export the dataset", type="primary", key="export.run"):
        with st.spinner("Exporting ..."):
            result = export_dataset(ws, out, fmt=fmt)
        st.success(f"Exported {len(result.files)} files to {result.out}.")
        st.dataframe(pd.DataFrame(sorted(result.counts.items()), columns=["table", "rows"]), hide_index=True,
                     key="export.counts")
    card_path = out / "README.md"
    if not card_path.exists():
        st.info(f"No {fmt} export yet: press the button to make one.")
        return
    header, body = split_card(card_path.read_text(encoding="utf-8"))
    st.subheader("Data card")
    rendered, source = st.tabs(["Rendered", "README.md"])
    with rendered:
        if header:
            with st.expander("Hugging Face YAML header"):
                st.code(header, language="yaml")
        # The card is written by the export from counts and canonical values; rendered without HTML.
        st.markdown(body)
    with source:
        st.code(card_path.read_text(encoding="utf-8"), language="markdown")
    tables = sorted(p for p in out.rglob(f"*.{fmt}"))  # one folder per config: OUT/<config>/<split>.<fmt>
    if tables:
        st.subheader("Tables")
        chosen = st.selectbox("Preview", tables, format_func=lambda p: str(p.relative_to(out)), key="export.preview")
        st.dataframe(preview_table(chosen), hide_index=True, width="stretch", key="export.table")
    key = tree_mtimes(out)
    st.download_button(f"Download the {fmt} dataset (ZIP)", zipped(str(out), key), file_name=f"exeplan-{fmt}.zip",
                       mime="application/zip", key="export.download", type="primary")


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
