"""A small hand-written labelled corpus for the annotation tests (instruction text, unit labels).

Each entry is one instruction and the labels of its clause units in text order. The paper's own
examples (Table 4) are *not* in here: the tests classify them with a detector trained on this.
"""

from __future__ import annotations

C, D, I, O = "CleanSpot", "DrillHole", "InstallScrew", "Other"  # noqa: E741

CORPUS: list[tuple[str, list[str]]] = [
    ("Drill a hole at the center.", [D]),
    ("Please drill a hole in the upper right corner.", [D]),
    ("Make a hole at the bottom right spot with the driller.", [D]),
    ("Bore a hole slowly in the middle.", [D]),
    ("Use the drilling machine to drill a hole at the center.", [D]),
    ("In the upper-right corner, drill a small hole.", [D]),
    ("Drill the bottom right point carefully.", [D]),
    ("You should drill a hole at the center point.", [D]),
    ("Now drill a hole there.", [D]),
    ("Clean the spot with a brush.", [C]),
    ("Wipe the dust off the center with a cloth.", [C]),
    ("Sweep the upper right corner with the broom.", [C]),
    ("Remove the chips from the hole with an air hose.", [C]),
    ("Remove the dirt at the bottom right spot.", [C]),
    ("Clean up the debris around the hole.", [C]),
    ("Brush off the dust in the middle.", [C]),
    ("Then wipe the surface clean with a rag.", [C]),
    ("Blow the shavings away with the air hose.", [C]),
    ("Install a screw in the hole.", [I]),
    ("Screw a screw into the hole at the center.", [I]),
    ("Put in a screw with the screwdriver.", [I]),
    ("Fasten a screw at the upper right hole firmly.", [I]),
    ("Insert the screw into the new hole.", [I]),
    ("Finally install the screw tightly.", [I]),
    ("Then screw in a screw at the bottom right.", [I]),
    ("Use the screwdriver to install a screw.", [I]),
    ("Thank you.", [O]),
    ("Be careful.", [O]),
    ("The drill is on the table.", [O]),
    ("Where is the drill?", [O]),
    ("The screwdriver is broken.", [O]),
    ("I will get the screws from the box.", [O]),
    ("I need to remove the boxes from the table.", [O]),
    ("Don't touch the brush.", [O]),
    ("The hole is too small.", [O]),
    ("Pick up the drill from the shelf.", [O]),
    ("Hold on, the screws are missing.", [O]),
    ("I will attach a new drill bit to the arm.", [O]),
    ("Let me remove the cables first.", [O]),
    ("The cloth is dirty.", [O]),
    ("Do not clean the table.", [O]),
    ("Good job, robot.", [O]),
    ("Drill a hole and then install a screw.", [D, I]),
    ("Drill a hole at the center, then clean the dust with the brush.", [D, C]),
    ("Before you drill, wipe the spot.", [D, C]),
    ("After you drill the hole, blow away the chips.", [D, C]),
    ("Clean the spot and then drill a hole.", [C, D]),
    ("Wipe the surface, drill a hole, and install a screw.", [C, D, I]),
    ("Drill a hole. Then clean the dust with a brush.", [D, C]),
    ("Drill a hole at the top right. Insert a screw there. Remove the dust.", [D, I, C]),
    ("Make a hole in the middle. Then put a screw in it.", [D, I]),
    ("Sweep the bottom right corner. Drill a hole there. Thanks.", [C, D, O]),
    ("First clean the center. Then drill a hole. Finally install a screw.", [C, D, I]),
    ("Hello robot. Please install a screw at the center.", [O, I]),
    ("The drill is ready. Drill a hole at the bottom right.", [O, D]),
    ("The screws are in the box. Screw one into the hole.", [O, I]),
]


def flat(parser: object) -> tuple[list[object], list[str]]:
    """Parse the corpus; returns (units, labels). Raises if the clause rule cuts an entry differently."""
    texts = [t for t, _ in CORPUS]
    parsed = parser.parse_instructions(texts, ids=[f"fx{i}" for i in range(len(texts))])  # type: ignore[attr-defined]
    units, labels = [], []
    for ins, (text, labs) in zip(parsed, CORPUS, strict=True):
        if len(ins.units) != len(labs):
            raise AssertionError(f"{text!r}: {[u.text for u in ins.units]} vs {labs}")
        units.extend(ins.units)
        labels.extend(labs)
    return units, labels
