"""Planning: disambiguation, interpretation, the Markov-logic plan model, executability, the LI baseline.

Public API
----------
- :class:`exeplan.planning.planner.Planner` -- ``Planner.load(workspace).plan(text, world=None, id="")``
  returns an :class:`exeplan.plans.Plan` (DESIGN 5.1); ``plan_many(items)`` streams the plans of any
  iterable of ``(id, text, world)``, batch by batch. It reads ``models/detector.json``,
  ``models/mln_weights.json`` and ``models/knowledge.json``.
- :class:`exeplan.planning.literal.LiteralPlanner` -- the LI baseline, same ``plan`` signature.
- :mod:`exeplan.planning.disambiguation` -- ``skeleton_from_labels(texts, labels, sentences)``: the
  instructed sub-goals in execution order and their formulas.
- :mod:`exeplan.planning.interpretation` -- :class:`Interpreter`: MES extraction (``extract``) and
  filling with inferred steps (``fill``).
- :mod:`exeplan.planning.knowledge` -- :class:`KnowledgeBase` learned from the MES-level answers.
- :mod:`exeplan.planning.mln` -- ``phi``, :class:`PlanModel` (the structured model the SSVM fits),
  :class:`FormulaWeights` (the learned 3 x 9 table).
- :mod:`exeplan.planning.executability` -- ``assess(task, steps, world, weights)``: hard constraints
  and the executability score (the exact formula is in that module's docstring).
- :mod:`exeplan.planning.spelling` -- :class:`SpellingNormaliser` for misspelt task words.

Planning never imports :mod:`exeplan.training` (DESIGN 9); it loads what training saved.
"""
