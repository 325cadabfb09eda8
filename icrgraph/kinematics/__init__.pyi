from ._jacobian import CHUNK as CHUNK
from ._jacobian import JacobianIndices as JacobianIndices
from ._jacobian import jacobian_indices as jacobian_indices
from ._jacobian import velocity_jacobian as velocity_jacobian
from ._legs import Leg as Leg
from ._legs import leg_distances as leg_distances
from ._legs import legs as legs
from ._positions import Parameter as Parameter
from ._positions import PositionModel as PositionModel
from ._positions import State as State
from ._positions import newton_step as newton_step

__all__ = [
    "CHUNK",
    "JacobianIndices",
    "Leg",
    "Parameter",
    "PositionModel",
    "State",
    "jacobian_indices",
    "leg_distances",
    "legs",
    "newton_step",
    "velocity_jacobian",
]
