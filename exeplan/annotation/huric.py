"""HuRIC (evaluation only): parser accuracy on real robot commands and false sub-goal detections.

HuRIC 2.1's English part (``HURIC/en/``, Apache-2.0; Bastianelli et al. 2014, Vanzo et al. 2020; not
shipped with exeplan: a command's ``--huric DIR`` or ``$EXEPLAN_HURIC`` says where it is, and without
either the HuRIC numbers are skipped) holds 656 real commands to a house service robot with gold tokens, Penn tags and
Stanford basic dependencies. Two uses, never training:

- :func:`parser_accuracy` -- the spaCy pipeline runs on the *gold tokens* (so tokenisation does not
  interfere) and its Penn tags and heads are compared with the gold: PoS accuracy and unlabelled
  attachment score (UAS; all tokens, and without punctuation).
- :func:`false_detections` -- the commands in which a trained sub-goal detector finds a sub-goal.
  Almost all HuRIC commands lie outside the drill / clean / install domain, so these are false
  detections, with one caveat the corpus notes itself: a few ("clean the mirror") really are
  cleaning commands. They are listed so a person can judge them.

Examples
--------
>>> huric_folder("/nonexistent")  # no default place: a folder given, else $EXEPLAN_HURIC, else None
Traceback (most recent call last):
...
FileNotFoundError: HuRIC folder /nonexistent (--huric): no en/ folder in it (HuRIC 2.1's English part)
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from exeplan.annotation.detector import SubgoalDetector
from exeplan.annotation.parsing import Parser, load_model

#: The environment variable naming the HuRIC folder when a command is given no ``--huric DIR``.
ENV_VAR = "EXEPLAN_HURIC"
#: What the commands say when they skip the HuRIC numbers.
NOT_GIVEN = f"HuRIC not given (--huric DIR or ${ENV_VAR}): skipping the HuRIC numbers"


@dataclass(frozen=True, slots=True)
class HuricCommand:
    """One gold command of HuRIC with its gold parse, one entry per token in each tuple.

    Attributes
    ----------
    id, subset, sentence : str
        The command's id, the HuRIC subset it comes from and its text.
    words, tags : tuple of str
        The tokens' surface forms and Penn Treebank tags.
    heads : tuple of int
        Each token's head, 1-based (0: the root).
    deps : tuple of str
        Each token's dependency label.
    """

    id: str
    subset: str
    sentence: str
    words: tuple[str, ...]
    tags: tuple[str, ...]
    heads: tuple[int, ...]
    deps: tuple[str, ...]


def huric_folder(path: str | os.PathLike[str] | None = None) -> Path | None:
    """The HuRIC folder (holding ``en/``): ``path``, else ``$EXEPLAN_HURIC``; None when neither is given.

    There is no default location: HuRIC is not part of exeplan. A folder given that does not hold HuRIC
    (``HURIC/en/``, or ``en/`` itself) raises FileNotFoundError naming it and where it came from.
    """
    source = "--huric"
    if path is None or str(path) == "":
        path, source = os.environ.get(ENV_VAR) or None, f"${ENV_VAR}"
    if path is None:
        return None
    p = Path(path).expanduser()
    if (p / "en").is_dir():
        return p.resolve()
    if p.name == "en" and p.is_dir():
        return p.parent.resolve()
    raise FileNotFoundError(f"HuRIC folder {p} ({source}): no en/ folder in it (HuRIC 2.1's English part)")


def read_huric(folder: str | os.PathLike[str]) -> list[HuricCommand]:
    """All English commands (one per ``<command>``), sorted by subset and id."""
    root = Path(folder) / "en"
    out = []
    for f in sorted(root.rglob("*.hrc")):
        tree = ET.parse(f)
        ex_id = tree.getroot().get("id", f.stem)
        for k, cmd in enumerate(tree.getroot().iter("command")):
            tok_el, dep_el = cmd.find("tokens"), cmd.find("dependencies")
            toks = sorted(tok_el if tok_el is not None else [], key=lambda t: int(t.get("id", 0)))
            ids = [int(t.get("id", 0)) for t in toks]
            pos_of = {i: n for n, i in enumerate(ids)}
            heads = [0] * len(toks)
            deps = [""] * len(toks)
            for d in dep_el if dep_el is not None else []:
                to = int(d.get("to", 0))
                if to in pos_of:
                    heads[pos_of[to]] = int(d.get("from", 0))
                    deps[pos_of[to]] = d.get("type", "")
            out.append(HuricCommand(
                id=f"{ex_id}" if k == 0 else f"{ex_id}.{k}", subset=f.parent.name,
                sentence=(cmd.findtext("sentence") or "").strip(),
                words=tuple(t.get("surface", "") for t in toks), tags=tuple(t.get("pos", "") for t in toks),
                heads=tuple(pos_of.get(h, -1) + 1 if h else 0 for h in heads), deps=tuple(deps)))
    return out


def parser_accuracy(commands: Sequence[HuricCommand], model: str | None = None, batch_size: int = 128
                    ) -> dict[str, float]:
    """PoS accuracy and UAS of the spaCy pipeline against HuRIC's gold, on the gold tokens."""
    from spacy.tokens import Doc

    nlp = load_model(model)
    docs = [Doc(nlp.vocab, words=list(c.words)) for c in commands if c.words]
    gold = [c for c in commands if c.words]
    n = tag_ok = head_ok = 0
    n_np = head_ok_np = 0
    for c, doc in zip(gold, nlp.pipe(docs, batch_size=batch_size), strict=True):
        for i, t in enumerate(doc):
            n += 1
            tag_ok += t.tag_ == c.tags[i]
            pred_head = 0 if t.head.i == t.i else t.head.i + 1
            ok = pred_head == c.heads[i]
            head_ok += ok
            if t.tag_ not in (".", ",", ":", "``", "''", "-LRB-", "-RRB-", "HYPH") and c.tags[i] not in (".", ","):
                n_np += 1
                head_ok_np += ok
    return {"tokens": float(n), "commands": float(len(gold)), "pos_accuracy": tag_ok / n if n else 0.0,
            "uas": head_ok / n if n else 0.0, "uas_no_punct": head_ok_np / n_np if n_np else 0.0}


def subgoal_units(parsed: Sequence[Any], detector: Any) -> dict[str, list[tuple[str, str]]]:
    """``{instruction id: [(unit text, sub-goal label), ...]}``: the units ``detector`` labels with a
    sub-goal, in one call for all units (empty lists are left out)."""
    units = [u for ins in parsed for u in ins.units]
    labels = detector.predict(units) if units else []
    out: dict[str, list[tuple[str, str]]] = {}
    for u, lab in zip(units, labels, strict=True):
        if lab != "Other":
            out.setdefault(u.instruction_id, []).append((u.text, lab))
    return out


def false_detections(commands: Sequence[HuricCommand], detector: SubgoalDetector, parser: Parser
                     ) -> dict[str, Any]:
    """Commands in which ``detector`` finds a sub-goal: their share and the list.

    Returns ``{"n_commands", "n_detected", "share", "detected": [{"id", "sentence", "units":
    [[unit text, label], ...]}]}``.
    """
    parsed = parser.parse_instructions([c.sentence for c in commands], ids=[c.id for c in commands])
    found = subgoal_units(parsed, detector)
    detected = [{"id": c.id, "sentence": c.sentence, "units": [list(x) for x in found[c.id]]}
                for c in commands if found.get(c.id)]
    n = len(commands)
    return {"n_commands": n, "n_detected": len(detected), "share": len(detected) / n if n else 0.0,
            "detected": detected}
