"""The pipeline of ``exeplan reproduce`` declared once: its stages, their artefacts and the walk over them.

- :mod:`exeplan.pipeline.artifacts` -- :class:`~exeplan.pipeline.artifacts.Artifacts`, where every stage's
  files are (the commands and the dashboards read them through it).
- :mod:`exeplan.pipeline.graph` -- :class:`~exeplan.pipeline.graph.Stage` and what is checked and drawn
  from a graph of them (order, producers, the Mermaid diagram of ``docs/ARCHITECTURE.md``).
- :mod:`exeplan.pipeline.stages` -- the eight stages and their run functions.
- :mod:`exeplan.pipeline.config` -- the parameters of a run.

``python -m exeplan.pipeline --mermaid`` prints the diagram; ``--write docs/ARCHITECTURE.md`` puts it into
the page.
"""
