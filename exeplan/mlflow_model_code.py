"""The code MLflow logs with the planner model and runs when it loads it (MLflow's "models from code").

Kept to these lines: the model is :class:`exeplan.mlflow_model.PlannerModel`, read from the installed
exeplan; its learned state is the model's artifacts (plain JSON), so nothing is pickled.
"""

from mlflow.models import set_model

from exeplan.mlflow_model import PlannerModel

set_model(PlannerModel())
