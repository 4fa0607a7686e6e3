"""fe2flex: finite-element modal data to an explicit non-linear flexible-spacecraft model."""
from .errors import Fe2flexError, ModelError, ModelFileError, ReadError, ScenarioError, SpecError
from .model import FlexModel, SurfaceMesh, WheelCluster

__version__ = "0.1.0"


def load(path) -> FlexModel:
    """Read a model file (format fe2flex-model v1) into a FlexModel."""
    from .h5.read import read_model
    return read_model(path)


__all__ = ["FlexModel", "WheelCluster", "SurfaceMesh", "load", "Fe2flexError", "ModelError",
           "ModelFileError", "ReadError", "ScenarioError", "SpecError", "__version__"]
