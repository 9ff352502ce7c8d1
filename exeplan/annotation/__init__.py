"""Annotation: parsing, the task-centered feature space, semi-supervised SVM labelling, crowd labels.

Modules
-------
``parsing``       spaCy parse, clause units, word normalisation, the parse cache (``Parser``, ``Unit``,
                  ``Token``, ``ParsedInstruction``)
``features``      the TC and nonTC feature spaces (``tc_features``, ``nontc_features``, ``UnitVectorizer``)
``detector``      ``SubgoalDetector`` (SVM / NB over TC / nonTC; JSON persistence; ``top_features``)
``selftrain``     the paper's Algorithm 1 (``SelfTraining``, ``self_train``: faithful, fast and batch modes),
                  stratified seeds
``linear_svm``    ``WarmLinearSVC``: LinearSVC's problem, warm-started between refits (fast self-training)
``data``          the store's units, gold matching, ``store/labels.parquet``, Table 3 arithmetic
``labelling``     the terminal labelling loop (``label_session``), most uncertain first
``crowd_labels``  the annotation HIT, simulated labellers, crowd-kit aggregation and agreement
``huric``         HuRIC: parser accuracy and false sub-goal detections (evaluation only)
``stage``         end to end: self-training runs, the lab-set Table 3, HuRIC report

The command line face is ``exeplan annotate parse|selftrain|label|crowdlabel|evaluate``.
"""
