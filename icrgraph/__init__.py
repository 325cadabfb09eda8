"""icrgraph: instantaneous kinematics of planar mechanisms.

Describe a mechanism in YAML, then ask for its topology (mobility, redundancy, mobility-1
sub-mechanisms) and its instantaneous centres of rotation.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.load()          # the bundled robot of Baron, Philippides & Rojas (2018)
>>> icrgraph.mobility(robot), icrgraph.mobility(robot, actuators="locked")
(4, 0)
>>> icrgraph.instant_centres(robot, without=[4]).xy(1, 7).round(2)
array([9.33, 8.22])
"""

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
from .library import bundled_names, bundled_path, load
from .model import Joint, Link, Mechanism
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
    "Centres",
    "Chain",
    "ICRPlan",
    "IcrGraphError",
    "Joint",
    "Link",
    "Mechanism",
    "MechanismFileError",
    "MobilityError",
    "Pair",
    "Problem",
    "Step",
    "SubMechanism",
    "TooLargeError",
    "Topology",
    "UnknownMechanismError",
    "bundled_names",
    "bundled_path",
    "closed_form",
    "icr_plan",
    "instant_centres",
    "instantaneous_mobility",
    "kinematic_chain",
    "load",
    "mobility",
    "schema",
    "submechanisms",
    "topology",
    "topology_graph",
    "velocity_centres",
]
