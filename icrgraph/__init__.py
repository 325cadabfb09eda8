"""icrgraph: instantaneous kinematics of planar mechanisms.

Describe a mechanism in YAML, then ask for its topology (mobility, redundancy, mobility-1
sub-mechanisms), its instantaneous centres of rotation, its geometric distance to
singularity, and a reconfiguration through its redundancy that moves it away.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.load()          # the bundled robot of Baron, Philippides & Rojas (2018)
>>> icrgraph.mobility(robot), icrgraph.mobility(robot, actuators="locked")
(4, 0)
>>> icrgraph.instant_centres(robot, without=[4]).xy(1, 7).round(2)
array([9.33, 8.22])
"""

from .avoidance import Analysis, Reconfiguration, analyze, avoid
from .chain import Chain, Pair, kinematic_chain
from .errors import (
    IcrGraphError,
    MechanismFileError,
    MobilityError,
    Problem,
    TooLargeError,
    UnknownMechanismError,
)
from .fileformat import schema
from .icr import (
    METHODS,
    Centres,
    ICRPlan,
    Step,
    closed_form,
    icr_plan,
    instant_centres,
    velocity_centres,
)
from .jacobian import JacobianIndices, jacobian_indices, velocity_jacobian
from .kinematics import Parameter, PositionModel, State, UnreachableError
from .library import bundled_names, bundled_path, load
from .model import Joint, Link, Mechanism
from .singularity import Measures, SingularityModel
from .topology import (
    SubMechanism,
    Topology,
    instantaneous_mobility,
    mobility,
    submechanisms,
    topology,
    topology_graph,
)

__version__ = "0.1.0"

__all__ = [
    "METHODS",
    "Analysis",
    "Centres",
    "Chain",
    "ICRPlan",
    "IcrGraphError",
    "JacobianIndices",
    "Joint",
    "Link",
    "Measures",
    "Mechanism",
    "MechanismFileError",
    "MobilityError",
    "Pair",
    "Parameter",
    "PositionModel",
    "Problem",
    "Reconfiguration",
    "SingularityModel",
    "State",
    "Step",
    "SubMechanism",
    "TooLargeError",
    "Topology",
    "UnknownMechanismError",
    "UnreachableError",
    "analyze",
    "avoid",
    "bundled_names",
    "bundled_path",
    "closed_form",
    "icr_plan",
    "instant_centres",
    "instantaneous_mobility",
    "jacobian_indices",
    "kinematic_chain",
    "load",
    "mobility",
    "schema",
    "submechanisms",
    "topology",
    "topology_graph",
    "velocity_centres",
    "velocity_jacobian",
]
