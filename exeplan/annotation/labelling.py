"""Labelling by people: units one at a time in the terminal, most uncertain first.

Keys: ``c`` CleanSpot, ``d`` DrillHole, ``i`` InstallScrew, ``o`` Other, ``s`` skip, ``u`` undo the last
answer, ``q`` quit (end of input quits too). Each answer is written to ``store/labels.parquet`` at once
(atomically), so an interrupted session loses nothing that was answered.

Order (active learning): the units the current detector is least sure of (smallest gap between its
two best scores) come first. The detector is the one given, or, once the answers cover two labels,
one trained on the answers so far; it is retrained every ``retrain_every`` answers and the remaining
units re-ranked.

The loop reads ``input`` and writes ``output`` (streams), so a test or another front end drives it.

Examples
--------
>>> import io, tempfile, pathlib
>>> from exeplan.annotation.parsing import Parser
>>> from exeplan.workspace import Workspace
>>> ws = Workspace(pathlib.Path(tempfile.mkdtemp()))
>>> units = [u for ins in Parser(progress=False).parse_instructions(["Drill a hole. Thanks."]) for u in ins.units]
>>> out = io.StringIO()
>>> res = label_session(ws, units, input=io.StringIO("d\\no\\n"), output=out, annotator="ann")
>>> res.answered, sorted(current_labels(ws).values())
(2, ['DrillHole', 'Other'])
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from exeplan.annotation.data import current_labels, remove_last_label, save_label
from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.parsing import Unit
from exeplan.workspace import Workspace

KEYS: dict[str, str] = {"c": "CleanSpot", "d": "DrillHole", "i": "InstallScrew", "o": "Other"}
HELP = "[c]lean  [d]rill  [i]nstall  [o]ther  [s]kip  [u]ndo  [q]uit"


@dataclass(frozen=True)
class SessionResult:
    """What a labelling session did."""

    answered: int
    skipped: int
    undone: int
    quit: bool


def uncertainty_order(units: Sequence[Unit], detector: SubgoalDetector | None) -> list[int]:
    """Indices of ``units``, least certain first (input order without a detector)."""
    if detector is None or not units:
        return list(range(len(units)))
    gap = detector.margin(units)
    return [int(k) for k in np.argsort(gap, kind="stable")]


def label_session(workspace: Workspace, units: Sequence[Unit], *, detector: SubgoalDetector | None = None,
                  annotator: str = "annotator", input: TextIO | None = None, output: TextIO | None = None,
                  retrain_every: int = 10, limit: int | None = None) -> SessionResult:
    """Ask for labels of the ``units`` not yet labelled, one at a time (see the module docstring)."""
    inp = input if input is not None else sys.stdin
    out = output if output is not None else sys.stdout
    done = current_labels(workspace)
    pending = [u for u in units if u.key not in done]
    by_key = {u.key: u for u in units}
    current = detector

    def ranked(rest: list[Unit]) -> list[Unit]:
        return [rest[k] for k in uncertainty_order(rest, current)]

    queue = ranked(pending)
    history: list[str] = []  # unit keys answered in this session, for undo
    answered = skipped = undone = 0
    since_retrain = run_of_skips = 0
    print(f"{len(queue)} units to label. {HELP}", file=out)
    while queue and (limit is None or answered < limit):
        unit = queue[0]
        hint = ""
        if current is not None:
            hint = f"  (detector: {current.predict([unit])[0]})"
        print(f"\n[{unit.key}] {unit.text}{hint}", file=out)
        print("> ", end="", file=out)
        out.flush()
        line = inp.readline()
        if not line:  # end of input: stop, everything answered is saved
            print("", file=out)
            return SessionResult(answered, skipped, undone, True)
        key = line.strip().lower()[:1]
        if key == "q":
            return SessionResult(answered, skipped, undone, True)
        if key == "s":
            queue.append(queue.pop(0))
            skipped += 1
            run_of_skips += 1
            if run_of_skips >= len(queue):  # every unit left was skipped in a row: stop asking
                break
            continue
        run_of_skips = 0
        if key == "u":
            if not history:
                print("nothing to undo", file=out)
                continue
            last = history.pop()
            remove_last_label(workspace, last)
            queue.insert(0, by_key[last])
            answered -= 1
            undone += 1
            print(f"undone: {last}", file=out)
            continue
        if key not in KEYS:
            print(HELP, file=out)
            continue
        save_label(workspace, unit.key, unit.text, KEYS[key], annotator)
        history.append(unit.key)
        queue.pop(0)
        answered += 1
        since_retrain += 1
        print(f"saved {KEYS[key]}", file=out)
        if since_retrain >= retrain_every and queue:
            since_retrain = 0
            labels = current_labels(workspace)
            have = [u for u in units if u.key in labels]
            if len({labels[u.key] for u in have}) >= 2:
                current = SubgoalDetector().fit(have, [labels[u.key] for u in have])
                queue = ranked(queue)
    return SessionResult(answered, skipped, undone, False)
