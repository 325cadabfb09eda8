from ._curve import Curve as Curve
from ._curve import trace_curve as trace_curve
from ._equations import (
    Equations as Equations,
)
from ._jacobian import CHUNK as CHUNK
from ._jacobian import JacobianIndices as JacobianIndices
from ._jacobian import jacobian_indices as jacobian_indices
from ._jacobian import velocity_jacobian as velocity_jacobian
from ._legs import Leg as Leg
from ._legs import leg_distances as leg_distances
from ._legs import legs as legs
from ._parameters import Angle as Angle
from ._parameters import Length as Length
from ._parameters import Parameter as Parameter
from ._parameters import Slide as Slide
from ._placement import (
    Placement as Placement,
)
from ._positions import (
    PositionModel as PositionModel,
)
from ._solver import (
    Solver as Solver,
)
from ._state import MAX_STEPS as MAX_STEPS
from ._state import PLACE_COMPILED_AT as PLACE_COMPILED_AT
from ._state import State as State
from ._state import newton_step as newton_step
from ._tables import (
    NewtonTables as NewtonTables,
)
from ._variables import (
    Variables as Variables,
)

__all__ = [
    "CHUNK",
    "MAX_STEPS",
    "PLACE_COMPILED_AT",
    "Angle",
    "Curve",
    "Equations",
    "JacobianIndices",
    "Leg",
    "Length",
    "NewtonTables",
    "Parameter",
    "Placement",
    "PositionModel",
    "Slide",
    "Solver",
    "State",
    "Variables",
    "jacobian_indices",
    "leg_distances",
    "legs",
    "newton_step",
    "trace_curve",
    "velocity_jacobian",
]
