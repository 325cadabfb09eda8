"""icrgraph: instantaneous kinematics of planar mechanisms.

Describe a mechanism in YAML, then ask for its structure (mobility, redundancy, mobility-1
sub-mechanisms), its instantaneous centres of rotation, its geometric distance to
singularity, and a reconfiguration through its redundancy that moves it away.

Names are imported on first use (PEP 562), so ``import icrgraph`` and the command line's
``--help`` stay cheap.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.load()          # the bundled robot of Baron, Philippides & Rojas (2018)
>>> icrgraph.mobility(robot), icrgraph.mobility(robot, actuators="locked")
(4, 0)
>>> icrgraph.instant_centres(robot, without=[4]).xy(1, 7).round(2)
array([9.33, 8.22])
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.2.0"

# Public name -> the module that holds it.
_HOMES = {
    "Analysis": "avoidance",
    "Reconfiguration": "avoidance",
    "analyze": "avoidance",
    "avoid": "avoidance",
    "lambda_step": "avoidance",
    "Chain": "chain",
    "Pair": "chain",
    "kinematic_chain": "chain",
    "locked_actuators": "chain",
    "BackendError": "errors",
    "IcrGraphError": "errors",
    "IndeterminateCentreError": "errors",
    "MechanismFileError": "errors",
    "MobilityError": "errors",
    "NoPlatformError": "errors",
    "NoRedundancyError": "errors",
    "OutputPathError": "errors",
    "Problem": "errors",
    "TooLargeError": "errors",
    "UnknownMechanismError": "errors",
    "UnknownNameError": "errors",
    "UnreachableError": "errors",
    "schema": "fileformat",
    "METHODS": "icr",
    "Centres": "icr",
    "ICRPlan": "icr",
    "PointAtInfinity": "icr",
    "Step": "icr",
    "closed_form": "icr",
    "icr_plan": "icr",
    "instant_centres": "icr",
    "velocity_centres": "icr",
    "JacobianIndices": "jacobian",
    "jacobian_indices": "jacobian",
    "velocity_jacobian": "jacobian",
    "Parameter": "kinematics",
    "PositionModel": "kinematics",
    "State": "kinematics",
    "bundled_names": "library",
    "bundled_path": "library",
    "load": "library",
    "SingularityMap": "maps",
    "SelfMotionCurve": "maps",
    "self_motion_curve": "maps",
    "singularity_map": "maps",
    "Measure": "measures",
    "PathFileError": "paths",
    "PlatformPath": "paths",
    "NoPlanError": "planning",
    "Plan": "planning",
    "plan_between": "planning",
    "plan_path": "planning",
    "Joint": "model",
    "Link": "model",
    "Mechanism": "model",
    "Arc": "robot",
    "Evaluation": "robot",
    "Robot": "robot",
    "SelfMotion": "robot",
    "SingularityModel": "singularity",
    "SubMechanism": "structure",
    "Topology": "structure",
    "instantaneous_mobility": "structure",
    "mobility": "structure",
    "submechanisms": "structure",
    "topology": "structure",
    "topology_graph": "structure",
}

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'icrgraph' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_HOMES])
