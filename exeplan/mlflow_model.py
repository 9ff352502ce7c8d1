"""The planner as an MLflow model (``mlflow.pyfunc``), registered as ``exeplan-planner``.

``exeplan train`` (and ``exeplan reproduce``, whose train stage is the same code) logs the three model
files the planner loads (:meth:`exeplan.planning.planner.Planner.load`: the detector, the MLN weights and
the knowledge base, plain JSON) as the artifacts of a pyfunc model, with a signature and an input example,
and registers a new version of :data:`REGISTERED_NAME` per training::

    import mlflow, pandas as pd
    model = mlflow.pyfunc.load_model("models:/exeplan-planner/latest")
    model.predict(pd.DataFrame({"text": ["drill a hole in the middle"], "world": [{"spots": {}}]}))
    # -> [{"id": "1", "method": "exeplan", "task": "drill", ...}]: the lines `exeplan plan` writes

The model is defined by code (MLflow's "models from code": :data:`CODE_FILE` is logged and run on load),
not pickled, like every model file of exeplan. Loading it needs the exeplan package (the base install)
and MLflow.

Input columns: ``text`` (string), ``world`` (optional: an object as in DESIGN 5.1, or its JSON text; missing
or null is the default world) and ``id`` (optional string; default the row's 1-based number, as ``exeplan
plan`` names a line without an id). The output is one plan record per row, in row order, exactly what
``exeplan plan`` writes for the same lines (error lines included).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from exeplan.workspace import Workspace

#: The registered model's name; each training adds a version.
REGISTERED_NAME = "exeplan-planner"
#: The name of the model in its run (its artifact folder).
MODEL_NAME = "planner"
#: The file MLflow logs and runs to rebuild the model (models from code).
CODE_FILE = Path(__file__).with_name("mlflow_model_code.py")

#: An input example (also the one logged with the model).
EXAMPLE = {"id": ["example-1"], "text": ["Wipe the center clean, then drill a hole there."],
           "world": [{"spots": {"center": {"dirty": True}}}]}

try:  # the base install has no MLflow: this module stays importable (the names below need the train extra)
    from mlflow.pyfunc import PythonModel
except ImportError:  # pragma: no cover - exercised by the base-install check (scripts/check-base-install)
    PythonModel = object  # type: ignore[assignment,misc]


def _cell(value: Any) -> Any:
    """A DataFrame cell as JSON: NaN / None are missing; a JSON string is read."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # a numpy scalar
        value = value.item()
    return value


def _world_cell(value: Any) -> Any:
    value = _cell(value)
    if isinstance(value, str):
        try:
            return json.loads(value)
        except json.JSONDecodeError:
            return value  # the schema check of the line reports it (a world must be an object)
    return value


def input_lines(rows: Any) -> list[Any]:
    """Input rows (a DataFrame, or its records) as the lines ``exeplan plan`` reads (one JSON object each)."""
    from exeplan.lines import InputLine

    records = rows.to_dict(orient="records") if hasattr(rows, "to_dict") else list(rows)
    lines = []
    for number, row in enumerate(records, start=1):
        obj: dict[str, Any] = {"text": _cell(row.get("text"))}
        if _cell(row.get("id")) is not None:
            obj["id"] = _cell(row["id"])
        if _world_cell(row.get("world")) is not None:
            obj["world"] = _world_cell(row["world"])
        lines.append(InputLine(number, json.dumps(obj, ensure_ascii=False)))
    return lines


class PlannerModel(PythonModel):  # type: ignore[misc,valid-type]
    """``mlflow.pyfunc`` face of :class:`exeplan.planning.planner.Planner` (see the module docstring)."""

    def load_context(self, context: Any) -> None:
        from exeplan.annotation.parsing import Parser
        from exeplan.planning.planner import Planner

        a = context.artifacts
        self.planner_ = Planner.from_files(a["detector"], a["weights"], a["knowledge"],
                                           parser=Parser(progress=False))

    # MLflow reads predict's type hints; a DataFrame hint leaves the input as it is (the logged signature
    # is the schema).
    def predict(self, context: Any, model_input: pd.DataFrame,
                params: dict[str, Any] | None = None) -> list[dict[str, Any]]:
        """One plan record per input row (``text``, ``world``, ``id``), in row order."""
        from exeplan.planlines import BATCH, plan_lines

        lines = input_lines(model_input)
        out: list[dict[str, Any]] = []
        for start in range(0, len(lines), BATCH):
            out.extend(plan_lines(self.planner_, lines[start:start + BATCH]))
        return out


def signature() -> Any:
    """The model's signature: ``text`` (string), optional ``world`` (any) and ``id`` (string); a record per row."""
    from mlflow.models import ModelSignature
    from mlflow.types.schema import AnyType, ColSpec, DataType, Schema

    return ModelSignature(
        inputs=Schema([ColSpec(DataType.string, "text"), ColSpec(AnyType(), "world", required=False),
                       ColSpec(DataType.string, "id", required=False)]),
        outputs=Schema([ColSpec(AnyType())]))


def log_planner(model_files: Sequence[Path], *, register: bool = True) -> Any:
    """Log the planner of ``model_files`` (detector, weights, knowledge base) to the active run.

    Returns MLflow's ``ModelInfo``; with ``register`` a new version of :data:`REGISTERED_NAME` is made.
    """
    import mlflow

    from exeplan import __version__

    detector, weights, knowledge = (str(p) for p in model_files)
    return mlflow.pyfunc.log_model(
        name=MODEL_NAME, python_model=str(CODE_FILE),
        artifacts={"detector": detector, "weights": weights, "knowledge": knowledge},
        signature=signature(), input_example=pd.DataFrame(EXAMPLE),
        # Written out, not inferred: inference would load the model in a subprocess only to list imports.
        pip_requirements=[f"exeplan=={__version__}", f"mlflow=={mlflow.__version__}"],
        registered_model_name=REGISTERED_NAME if register else None)


def log_corpus(workspace: Workspace) -> None:
    """Record the store's instructions table as the active run's input (``mlflow.log_input``).

    A pandas dataset named ``corpus`` with MLflow's digest of its rows and the Parquet file as its source.
    """
    import mlflow
    from mlflow.data.dataset_source_registry import get_registered_sources

    from exeplan.collection.store import CorpusStore

    path = CorpusStore(workspace).path("instructions")
    frame = pd.read_parquet(path)
    # The local-file source named outright: MLflow registers it twice (for "" and "file:") and warns that a
    # path string is ambiguous between the two, which are the same class.
    local = next(s for s in get_registered_sources() if s.__name__ == "LocalArtifactDatasetSource")
    dataset = mlflow.data.from_pandas(frame, source=local(path.resolve().as_uri()), name="corpus")
    mlflow.log_input(dataset, context="training")
