from ._core import (
    RobotCore as RobotCore,
)
from ._evaluator import (
    Evaluator as Evaluator,
)
from ._jacobians import (
    Jacobians as Jacobians,
)
from ._motion import (
    Motion as Motion,
)
from ._results import Arc as Arc
from ._results import Evaluation as Evaluation
from ._results import SelfMotion as SelfMotion
from ._robot import (
    Robot as Robot,
)
from ._submechanisms import (
    SingularityModel as SingularityModel,
)

__all__ = [
    "Arc",
    "Evaluation",
    "Evaluator",
    "Jacobians",
    "Motion",
    "Robot",
    "RobotCore",
    "SelfMotion",
    "SingularityModel",
]
