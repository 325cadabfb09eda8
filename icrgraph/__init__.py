"""icrgraph: instantaneous kinematics of planar mechanisms."""

from .chain import Chain, Pair, kinematic_chain
from .errors import (
    IcrGraphError,
    MechanismFileError,
    MobilityError,
    Problem,
    TooLargeError,
    UnknownMechanismError,
)
from .library import bundled_names, load
from .model import Joint, Link, Mechanism

__version__ = "0.1.0"

__all__ = [
    "Chain",
    "IcrGraphError",
    "Joint",
    "Link",
    "Mechanism",
    "MechanismFileError",
    "MobilityError",
    "Pair",
    "Problem",
    "TooLargeError",
    "UnknownMechanismError",
    "bundled_names",
    "kinematic_chain",
    "load",
]
