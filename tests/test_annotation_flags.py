"""Which quality flags keep an instruction out of the annotation stage."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from exeplan.annotation.data import flagged_assignments
from exeplan.workspace import Workspace


def test_only_rejecting_flags_drop_an_assignment(tmp_path: Path) -> None:
    ws = Workspace(tmp_path)
    assert flagged_assignments(ws) == set()  # no quality control yet
    pd.DataFrame({"assignment_id": ["A1", "A2", "A3", "A3"], "worker_id": ["W"] * 4,
                  "flag": ["too_fast", "gibberish", "low_approval", "rushed"],
                  "reason": ["fast", "nonsense", "87%", "fast and low"]}).to_parquet(ws.store / "qc_flags.parquet")
    # A1 only has a warning: an honest but quick worker keeps their instruction.
    assert flagged_assignments(ws) == {"A2", "A3"}
