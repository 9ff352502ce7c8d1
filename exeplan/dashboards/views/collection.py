"""Collection: batches, assignments and workers; quality-control flags; time and length; pay; review.

Reads the corpus store (:class:`exeplan.collection.store.CorpusStore`); answer texts come from
:func:`exeplan.collection.quality.prepare`, the review decisions from
:func:`exeplan.collection.review.review_rows` and are written with
:func:`exeplan.collection.review.write_review_rows` (AMT's re-upload CSV), so the page decides nothing.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import altair as alt
import pandas as pd
import streamlit as st

from exeplan.collection.quality import REJECT_FLAGS, prepare
from exeplan.collection.store import SCHEMAS, CorpusStore
from exeplan.dashboards.common import current_workspace, md_escape, mtimes, not_yet, show_table, tabbed
from exeplan.vocabulary import words
from exeplan.workspace import Workspace


@st.cache_data(show_spinner=False, max_entries=16)
def store_table(root: str, name: str, key: tuple[tuple[str, int], ...]) -> pd.DataFrame:
    """One table of the store; ``key`` (its file's mtime) makes a new ingest visible."""
    return CorpusStore(Workspace(Path(root))).table(name)


@st.cache_data(show_spinner="Reading the answers ...", max_entries=4)
def answers(root: str, key: tuple[tuple[str, int], ...]) -> pd.DataFrame:
    """Assignments with their plain answer text and its length in words (quality's ``prepare``)."""
    data = prepare(CorpusStore(Workspace(Path(root))).table("assignments"))
    data["n_words"] = [len(words(t)) for t in data["text"]]
    return data


def table(ws: Workspace, name: str) -> pd.DataFrame:
    store = CorpusStore(ws)
    return store_table(str(ws.root), name, mtimes(store.path(name)))


def histogram(df: pd.DataFrame, column: str, title: str, color: str | None = None) -> alt.Chart:
    """A binned count chart of one column (optionally stacked by a category)."""
    enc = {"x": alt.X(f"{column}:Q", bin=alt.Bin(maxbins=40), title=title), "y": alt.Y("count():Q", title="answers")}
    if color:
        enc["color"] = alt.Color(f"{color}:N")
    # Only the charted columns go to the browser (the answers' text would make the chart heavy).
    return alt.Chart(df[[column, *([color] if color else [])]]).mark_bar().encode(**enc).properties(height=260)


def batches_section(data: pd.DataFrame, flagged: set[str]) -> None:
    st.subheader("Batches")
    d = data.assign(flagged=data["assignment_id"].isin(flagged))
    g = d.groupby("batch_file", sort=True)
    batches = pd.DataFrame({
        "question type": g["question_type"].agg(lambda s: ", ".join(sorted(set(s)))),
        "assignments": g.size(), "HITs": g["hit_id"].nunique(), "workers": g["worker_id"].nunique(),
        "flagged": g["flagged"].sum(), "median work time (s)": g["work_time_s"].median(),
        "reward (USD)": g["reward_usd"].sum(),
        "status": g["status"].agg(lambda s: ", ".join(f"{k} {v}" for k, v in s.value_counts().items())),
    }).reset_index()
    show_table(batches, key="batches")


def assignments_section(data: pd.DataFrame, flags: pd.DataFrame) -> None:
    st.subheader("Assignments")
    per = flags.groupby("assignment_id")["flag"].agg(lambda f: ", ".join(sorted(set(f)))).to_dict()
    c1, c2, c3 = st.columns(3)
    batch = c1.selectbox("Batch", ["(all)", *sorted(data["batch_file"].unique())], key="asg.batch")
    qtype = c2.selectbox("Question type", ["(all)", *sorted(data["question_type"].unique())], key="asg.qtype")
    only_flagged = c3.toggle("Only flagged", key="asg.flagged")
    d = data
    if batch != "(all)":
        d = d[d["batch_file"] == batch]
    if qtype != "(all)":
        d = d[d["question_type"] == qtype]
    d = d.assign(flags=d["assignment_id"].map(per).fillna(""))
    if only_flagged:
        d = d[d["flags"] != ""]
    cols = ["assignment_id", "worker_id", "batch_file", "question_type", "status", "work_time_s", "reward_usd",
            "n_words", "flags", "text"]
    show_table(d[cols], key="assignments")


def workers_section(workers: pd.DataFrame) -> None:
    st.subheader("Workers and effective hourly pay")
    c1, c2, c3 = st.columns(3)
    c1.metric("workers", len(workers))
    pay = workers["hourly_pay_usd"].dropna()
    c2.metric("median hourly pay", f"${pay.median():.2f}" if len(pay) else "n/a")
    c3.metric("workers with flagged work", int((workers["n_flagged"] > 0).sum()))
    chart = (alt.Chart(workers.dropna(subset=["hourly_pay_usd"])).mark_bar()
             .encode(x=alt.X("worker_id:N", sort="-y", title="worker", axis=alt.Axis(labels=len(workers) <= 60)),
                     y=alt.Y("hourly_pay_usd:Q", title="effective hourly pay (USD)"),
                     color=alt.Color("flag_rate:Q", title="flag rate"),
                     tooltip=["worker_id", "hourly_pay_usd", "n_assignments", "flag_rate", "median_work_time_s"])
             .properties(height=280))
    st.altair_chart(chart, width="stretch")
    show_table(workers, key="workers")


def flag_chart(flags: pd.DataFrame) -> alt.LayerChart:
    """One bar per flag, each labelled: its name on the axis (never cut short) and its count at its end."""
    counts = (flags.groupby("flag").size().rename("assignments").reset_index()
              .assign(severity=lambda d: d["flag"].map(lambda f: "reject" if f in REJECT_FLAGS else "warn")))
    y = alt.Y("flag:N", sort="-x", title="flag", axis=alt.Axis(labelLimit=0, labelOverlap=False))
    bars = alt.Chart(counts).mark_bar().encode(
        x=alt.X("assignments:Q", title="assignments flagged"), y=y,
        color=alt.Color("severity:N", title="severity", scale=alt.Scale(domain=["reject", "warn"])),
        tooltip=["flag", "severity", "assignments"])
    text = bars.mark_text(align="left", dx=4).encode(text="assignments:Q", color=alt.value("black"))
    return (bars + text).properties(height=28 * len(counts) + 40)


def flags_section(data: pd.DataFrame, flags: pd.DataFrame) -> None:
    st.subheader("Quality-control flags")
    if flags.empty:
        st.write("No assignment was flagged.")
        return
    st.altair_chart(flag_chart(flags), width="stretch")
    chosen = st.multiselect("Flags", sorted(flags["flag"].unique()), key="flags.filter",
                            placeholder="all flags")
    f = flags[flags["flag"].isin(chosen)] if chosen else flags
    text = data.set_index("assignment_id")["text"]
    shown = f.assign(answer=f["assignment_id"].map(text))
    show_table(shown, key="flags")


def distributions_section(data: pd.DataFrame) -> None:
    st.subheader("Answer length and work time")
    c1, c2 = st.columns(2)
    c1.altair_chart(histogram(data, "n_words", "answer length (words)", "question_type"), width="stretch")
    c2.altair_chart(histogram(data, "work_time_s", "work time (s)", "question_type"), width="stretch")


def review_section(ws: Workspace) -> None:
    """Quality control's decisions for the Submitted assignments, editable, written as AMT's CSV."""
    from exeplan.collection.review import review_rows, write_review_rows

    st.subheader("Review: approve / reject")
    store = CorpusStore(ws)
    batches = sorted(table(ws, "assignments")["batch_file"].unique())
    batch = st.selectbox("Batch to review", ["(all)", *batches], key="review.batch")
    columns, rows = review_rows(store, None if batch == "(all)" else batch)
    if not rows:
        st.write("No assignment is waiting for review (AMT reviews only Submitted assignments).")
        return
    decisions = pd.DataFrame({
        "assignment id": [r.get("AssignmentId", "") for r in rows],
        "worker id": [r.get("WorkerId", "") for r in rows],
        "approve": [bool(r["Approve"]) for r in rows],
        "reject reason": [r["Reject"] for r in rows],
    })
    st.caption("Quality control's proposal. Untick *approve* and give a reason to reject; tick it to approve "
               "(the reason is then dropped). The reason is what the worker reads.")
    edited = st.data_editor(decisions, hide_index=True, width="stretch", key="review.editor",
                            disabled=["assignment id", "worker id"],
                            column_config={"approve": st.column_config.CheckboxColumn("approve"),
                                           "reject reason": st.column_config.TextColumn("reject reason",
                                                                                        max_chars=1024)})
    name = "review.csv" if batch == "(all)" else f"review_{Path(batch).stem}.csv"
    out = ws.inside(Path("reports") / name)
    if st.button(f"Write {out.name}", key="review.write"):
        final = [{**r, "Approve": "X" if ok else "", "Reject": "" if ok else str(reason or "")}
                 for r, ok, reason in zip(rows, edited["approve"], edited["reject reason"], strict=True)]
        try:
            counts = write_review_rows(out, columns, final)
        except ValueError as e:
            st.error(md_escape(str(e)))
        else:
            st.success(f"Wrote {out}: {counts['approve']} to approve, {counts['reject']} to reject. Upload it on "
                       "the batch's *Review results* page.")
    if out.exists():
        st.download_button(f"Download {out.name}", out.read_bytes(), file_name=out.name, mime="text/csv",
                           key="review.download")


def main() -> None:
    ws = current_workspace()
    st.title("Collection")
    store = CorpusStore(ws)
    if store.is_empty():
        not_yet("the corpus store", "exeplan collection simulate` and `exeplan collection ingest WORKSPACE/crowd/*.csv")
        return
    data = answers(str(ws.root), mtimes(store.path("assignments")))
    flags = table(ws, "qc_flags")
    workers = table(ws, "workers")
    rejecting = set(flags.loc[flags["flag"].isin(REJECT_FLAGS), "assignment_id"])
    c = st.columns(5)
    c[0].metric("assignments", len(data))
    c[1].metric("instructions", len(table(ws, "instructions")))
    c[2].metric("MES answers", len(table(ws, "mes_answers")))
    c[3].metric("workers", len(workers))
    c[4].metric("flagged (reject)", len(rejecting))

    def batches_and_assignments() -> None:
        batches_section(data, rejecting)
        assignments_section(data, flags)

    tabbed({"Batches & assignments": batches_and_assignments, "Quality flags": partial(flags_section, data, flags),
            "Distributions": partial(distributions_section, data), "Workers & pay": partial(workers_section, workers),
            "Review": partial(review_section, ws)})
    st.caption(f"Store tables: {', '.join(SCHEMAS)} in {store.folder}")


if __name__ == "__main__":  # Streamlit runs the script as __main__; importing it runs nothing
    main()
