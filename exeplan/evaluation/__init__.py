"""Evaluation: the paper's metrics and tables, baselines, ``exeplan reproduce``."""
