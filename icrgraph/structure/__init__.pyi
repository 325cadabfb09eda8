from ._chain import ActuatorChoice as ActuatorChoice
from ._chain import Chain as Chain
from ._chain import Pair as Pair
from ._chain import free_chain as free_chain
from ._chain import kinematic_chain as kinematic_chain
from ._chain import locked_actuators as locked_actuators
from ._topology import MAX_SUBSETS as MAX_SUBSETS
from ._topology import SubMechanism as SubMechanism
from ._topology import Topology as Topology
from ._topology import instantaneous_mobility as instantaneous_mobility
from ._topology import mobility as mobility
from ._topology import submechanisms as submechanisms
from ._topology import topology as topology
from ._topology import topology_graph as topology_graph
from ._velocity import RANK_TOLERANCE as RANK_TOLERANCE
from ._velocity import centres_from_twists as centres_from_twists
from ._velocity import null_dimension as null_dimension
from ._velocity import null_space as null_space
from ._velocity import twist_rank as twist_rank

__all__ = [
    "MAX_SUBSETS",
    "RANK_TOLERANCE",
    "ActuatorChoice",
    "Chain",
    "Pair",
    "SubMechanism",
    "Topology",
    "centres_from_twists",
    "free_chain",
    "instantaneous_mobility",
    "kinematic_chain",
    "locked_actuators",
    "mobility",
    "null_dimension",
    "null_space",
    "submechanisms",
    "topology",
    "topology_graph",
    "twist_rank",
]
