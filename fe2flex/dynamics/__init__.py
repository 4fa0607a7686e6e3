"""The dynamics core: the explicit and coupled equations of motion of a FlexModel
(MODEL.md sections 3-7), wheels, loads and the state layout."""
from .core import BACKENDS, FORMULATIONS, Dynamics, numba_available
from .hypotheses import HYPOTHESES, Hypothesis, hypothesis
from .inputs import DEFAULT_MODES, DRIVE_MODES, Loads, WheelDrive
from .kinematics import quaternion_rate, rotation_matrix
from .layout import StateLayout

__all__ = ["Dynamics", "StateLayout", "WheelDrive", "Loads", "HYPOTHESES", "FORMULATIONS", "BACKENDS",
           "DEFAULT_MODES", "DRIVE_MODES", "Hypothesis", "hypothesis", "numba_available",
           "rotation_matrix", "quaternion_rate"]
