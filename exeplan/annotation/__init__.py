"""Annotation: parsing, the task-centered feature space, semi-supervised SVM labelling, crowd labels."""
