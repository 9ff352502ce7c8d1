"""A stage graph: :class:`Stage` and what is checked and drawn from a tuple of them.

A stage reads artefacts (named as in :data:`exeplan.pipeline.artifacts.ARTIFACTS`), writes others, and
depends on some parameters of the run; its ``run`` does the work and returns a one-line summary. The
graph is a tuple of stages in the order they run: every input is a source (package data) or the output
of an earlier stage, and every output has one producer (:func:`check`).

Examples
--------
>>> a = Stage("a", (), ("x",), ("seed",), lambda _ctx: "done")
>>> b = Stage("b", ("x",), ("y",), (), lambda _ctx: "done")
>>> check((a, b))
>>> producers((a, b))
{'x': 'a', 'y': 'b'}
>>> check((b, a))
Traceback (most recent call last):
...
ValueError: stage 'b' reads 'x' before a stage writes it (written by 'a')
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True, slots=True)
class Stage:
    """One stage of the pipeline.

    Parameters
    ----------
    name : str
        The stage's name (its cache marker's and its MLflow run's).
    inputs, outputs : tuple of str
        The artefacts it reads and writes (names of :data:`exeplan.pipeline.artifacts.ARTIFACTS`).
    params : tuple of str
        The parameters its cache key depends on (fields of
        :class:`~exeplan.pipeline.config.ReproduceConfig`, or package data hashed by the graph's owner).
    run : callable
        ``run(context) -> summary``: does the stage's work in the context's workspace.
    doc : str
        What the stage does, in one line (the diagram's and the architecture page's).
    """

    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    params: tuple[str, ...]
    run: Callable[[Any], str]
    doc: str = ""


def producers(stages: Sequence[Stage]) -> dict[str, str]:
    """Each output's producer, ``artefact -> stage name``; ValueError when two stages write one artefact."""
    out: dict[str, str] = {}
    for stage in stages:
        for name in stage.outputs:
            if name in out:
                raise ValueError(f"artefact {name!r} is written by both {out[name]!r} and {stage.name!r}")
            out[name] = stage.name
    return out


def check(stages: Sequence[Stage], sources: frozenset[str] = frozenset()) -> None:
    """Raise ValueError unless the stages' order is a topological order of their inputs and outputs.

    ``sources`` are the artefacts no stage writes (package data). Stage names are unique, every output
    has one producer, and every input is a source or the output of an earlier stage.
    """
    names = [s.name for s in stages]
    if len(set(names)) != len(names):
        raise ValueError(f"stage names repeat: {names}")
    made = producers(stages)
    written: set[str] = set()
    for stage in stages:
        for name in stage.inputs:
            if name in written or name in sources:
                continue
            where = f" (written by {made[name]!r})" if name in made else " and it is no source"
            raise ValueError(f"stage {stage.name!r} reads {name!r} before a stage writes it{where}")
        written.update(stage.outputs)


def _node(prefix: str, name: str) -> str:
    return prefix + "".join(c if c.isalnum() else "_" for c in name)


def mermaid(stages: Sequence[Stage], sources: frozenset[str] = frozenset()) -> str:
    """The graph as a Mermaid flowchart: stages as boxes (with their parameters), artefacts as rounded
    nodes (package data as a cylinder), an arrow from each input to its reader and from each stage to
    its outputs. The same graph gives the same text, line for line."""
    lines = ["flowchart TD"]
    artefacts = sorted({a for s in stages for a in (*s.inputs, *s.outputs)},
                       key=lambda a: (a not in sources, a))
    for a in artefacts:
        shape = ('[("', '")]') if a in sources else ('("', '")')
        lines.append(f"    {_node('a_', a)}{shape[0]}{a}{shape[1]}")
    for s in stages:
        params = f"<br/><small>{', '.join(s.params)}</small>" if s.params else ""
        lines.append(f'    {_node("s_", s.name)}["<b>{s.name}</b>{params}"]')
    for s in stages:
        lines.extend(f"    {_node('a_', a)} --> {_node('s_', s.name)}" for a in s.inputs)
        lines.extend(f"    {_node('s_', s.name)} --> {_node('a_', a)}" for a in s.outputs)
    return "\n".join(lines) + "\n"
