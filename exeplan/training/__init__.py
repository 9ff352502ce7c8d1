"""Training: sub-goal classifiers, the 1-slack structural SVM for MLN weights, MLflow tracking."""
