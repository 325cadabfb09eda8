from ._robot import Arc as Arc
from ._robot import Evaluation as Evaluation
from ._robot import Robot as Robot
from ._robot import SelfMotion as SelfMotion
from ._submechanisms import (
    SingularityModel as SingularityModel,
)

__all__ = [
    "Arc",
    "Evaluation",
    "Robot",
    "SelfMotion",
    "SingularityModel",
]
