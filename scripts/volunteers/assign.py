"""Draw the writing assignments of the volunteers' corpus (how exeplan/collection/volunteers/ was made).

Each writer gets about 30 HIT prompts (task x spot, every one of the 9 at least three times) and, for each,
a world that makes the case meaningful: a dirty spot before a drill, a spot without a hole before an install,
an existing hole or screw elsewhere, a missing cleaning tool. The writers' texts and golds were then written
blind by helpers who saw only ``BRIEF.md`` (their persona, the HIT prompt, DESIGN sections 2 and 3 and the
world); see the data card.

    python scripts/volunteers/assign.py OUT_DIR
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from exeplan.vocabulary import SPOTS, TASKS, TOOLS, TOOLS_FOR

TASK_PHRASES = {"drill": "drill a hole", "clean": "clean the spot", "install": "install a screw"}
PER_WRITER = 30


def draw_world(rng: np.random.Generator, task: str, spot: str) -> dict:
    spots: dict[str, dict[str, bool]] = {}
    for s in SPOTS:
        hole = bool(rng.random() < 0.25)
        spots[s] = {"dirty": bool(rng.random() < 0.3), "hole": hole, "screw": hole and bool(rng.random() < 0.4)}
    here = spots[spot]
    if task == "drill":
        here.update(dirty=bool(rng.random() < 0.45), hole=False, screw=False)
    elif task == "clean":
        here.update(dirty=bool(rng.random() < 0.9))
        here["screw"] = here["screw"] and here["hole"]
    else:
        hole = bool(rng.random() < 0.5)
        here.update(hole=hole, screw=False, dirty=bool(rng.random() < (0.2 if hole else 0.4)))
    tools = list(TOOLS)
    if rng.random() < 0.3:  # a cleaning tool or two missing from the rack
        cleaning = list(TOOLS_FOR["CleanSpot"])
        for t in rng.choice(cleaning, size=int(rng.integers(1, 3)), replace=False):
            tools.remove(str(t))
    return {"spots": spots, "tools": sorted(tools)}


def assignments(writer: str, seed: int) -> list[dict]:
    rng = np.random.default_rng(seed)
    combos = [(t, s) for t in TASKS for s in SPOTS] * 3
    combos += [combos[int(i)] for i in rng.choice(len(combos), PER_WRITER - len(combos), replace=False)]
    order = rng.permutation(len(combos))
    out = []
    for k, i in enumerate(order, 1):
        task, spot = combos[int(i)]
        out.append({"item": f"{writer}-{k:02d}", "prompt": {"task": task, "location": spot},
                    "hit_prompt": (f"For instructing a robot to perform the task '{TASK_PHRASES[task]} at the "
                                   f"{spot} spot', please give your step-by-step instructions."),
                    "world": draw_world(rng, task, spot)})
    return out


def main(out_dir: str) -> None:
    writers = json.loads((Path(__file__).parent / "personas.json").read_text())
    for n, w in enumerate(writers):
        d = Path(out_dir) / w["writer"]
        d.mkdir(parents=True, exist_ok=True)
        (d / "assignments.jsonl").write_text(
            "".join(json.dumps(a) + "\n" for a in assignments(w["writer"], 1000 + n)))


if __name__ == "__main__":
    main(sys.argv[1])
