"""The simulated crowd: the embedded default corpus every other stage trains and is evaluated on.

A population of workers (800 by default, about 5% spammers) with their own habits answers
plan-level HITs (2400 instructions, about 4100 sentences) and MES-level HITs, and writes genuine
AMT batch-results CSVs with gold tables beside them; a lab set of 20 volunteers x 3 tasks is
generated from phrase banks the crowd never uses. See docs/CONTRACTS.md for the files.

Modules: ``phrasing`` (the crowd's phrase banks), ``workers`` (the population), ``scenarios`` (plans
and worlds), ``compose`` (sentences from slots), ``mes`` (MES-level answers), ``writer`` (AMT CSVs),
``lab`` (the lab set), ``simulate`` (end to end).

Examples
--------
>>> import tempfile
>>> report = simulate_crowd(tempfile.mkdtemp(), workers=20, seed=3, volunteers=1)
>>> report.workers, report.instructions
(20, 60)
"""

from exeplan.collection.crowd.lab import generate_lab, simulate_lab
from exeplan.collection.crowd.simulate import CrowdCorpus, CrowdReport, generate_crowd, simulate_crowd

__all__ = ["CrowdCorpus", "CrowdReport", "generate_crowd", "generate_lab", "simulate_crowd", "simulate_lab"]
