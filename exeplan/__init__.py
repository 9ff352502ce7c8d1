"""exePlan: crowd-collected natural-language robot instructions turned into machine-executable plans.

The subpackages follow the pipeline: ``collection`` -> ``annotation`` -> ``planning`` (with its
learner in ``training``) -> ``evaluation`` and ``simulation``; ``dashboards`` and the ``exeplan``
command (``exeplan.cli`` with one module per job in ``exeplan.commands``) are faces over them.
"""

__version__ = "0.1.0"
