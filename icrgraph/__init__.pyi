__version__: str

from . import analysis as analysis
from . import backend as backend
from . import errors as errors
from . import geometry as geometry
from . import icr as icr
from . import kinematics as kinematics
from . import measures as measures
from . import model as model
from . import plots as plots
from . import robot as robot
from . import structure as structure
from .analysis import Analysis as Analysis
from .analysis import Plan as Plan
from .analysis import PlatformPath as PlatformPath
from .analysis import Reconfiguration as Reconfiguration
from .analysis import SelfMotionCurve as SelfMotionCurve
from .analysis import SingularityMap as SingularityMap
from .analysis import analyze as analyze
from .analysis import avoid as avoid
from .analysis import lambda_step as lambda_step
from .analysis import plan_between as plan_between
from .analysis import plan_path as plan_path
from .analysis import self_motion_curve as self_motion_curve
from .analysis import singularity_map as singularity_map
from .errors import BackendError as BackendError
from .errors import CacheWarning as CacheWarning
from .errors import IcrGraphError as IcrGraphError
from .errors import IcrGraphWarning as IcrGraphWarning
from .errors import IndeterminateCentreError as IndeterminateCentreError
from .errors import MechanismFileError as MechanismFileError
from .errors import MobilityError as MobilityError
from .errors import NoPlanError as NoPlanError
from .errors import NoPlatformError as NoPlatformError
from .errors import NoRedundancyError as NoRedundancyError
from .errors import OutputPathError as OutputPathError
from .errors import PathFileError as PathFileError
from .errors import Problem as Problem
from .errors import TooLargeError as TooLargeError
from .errors import UndefinedMeasureError as UndefinedMeasureError
from .errors import UnknownMechanismError as UnknownMechanismError
from .errors import UnknownNameError as UnknownNameError
from .errors import UnreachableError as UnreachableError
from .icr import METHODS as METHODS
from .icr import Centres as Centres
from .icr import ICRPlan as ICRPlan
from .icr import PointAtInfinity as PointAtInfinity
from .icr import Step as Step
from .icr import closed_form as closed_form
from .icr import icr_plan as icr_plan
from .icr import instant_centres as instant_centres
from .icr import velocity_centres as velocity_centres
from .kinematics import JacobianIndices as JacobianIndices
from .kinematics import Parameter as Parameter
from .kinematics import PositionModel as PositionModel
from .kinematics import State as State
from .kinematics import jacobian_indices as jacobian_indices
from .kinematics import velocity_jacobian as velocity_jacobian
from .measures import DEFAULT_MEASURE as DEFAULT_MEASURE
from .measures import Measure as Measure
from .model import Joint as Joint
from .model import Link as Link
from .model import Mechanism as Mechanism
from .model import bundled_names as bundled_names
from .model import bundled_path as bundled_path
from .model import load as load
from .model import schema as schema
from .robot import Arc as Arc
from .robot import Evaluation as Evaluation
from .robot import Robot as Robot
from .robot import SelfMotion as SelfMotion
from .robot import SingularityModel as SingularityModel
from .structure import Chain as Chain
from .structure import Pair as Pair
from .structure import SubMechanism as SubMechanism
from .structure import Topology as Topology
from .structure import instantaneous_mobility as instantaneous_mobility
from .structure import kinematic_chain as kinematic_chain
from .structure import locked_actuators as locked_actuators
from .structure import mobility as mobility
from .structure import submechanisms as submechanisms
from .structure import topology as topology
from .structure import topology_graph as topology_graph

__all__ = [
    "DEFAULT_MEASURE",
    "METHODS",
    "Analysis",
    "Arc",
    "BackendError",
    "CacheWarning",
    "Centres",
    "Chain",
    "Evaluation",
    "ICRPlan",
    "IcrGraphError",
    "IcrGraphWarning",
    "IndeterminateCentreError",
    "JacobianIndices",
    "Joint",
    "Link",
    "Measure",
    "Mechanism",
    "MechanismFileError",
    "MobilityError",
    "NoPlanError",
    "NoPlatformError",
    "NoRedundancyError",
    "OutputPathError",
    "Pair",
    "Parameter",
    "PathFileError",
    "Plan",
    "PlatformPath",
    "PointAtInfinity",
    "PositionModel",
    "Problem",
    "Reconfiguration",
    "Robot",
    "SelfMotion",
    "SelfMotionCurve",
    "SingularityMap",
    "SingularityModel",
    "State",
    "Step",
    "SubMechanism",
    "TooLargeError",
    "Topology",
    "UndefinedMeasureError",
    "UnknownMechanismError",
    "UnknownNameError",
    "UnreachableError",
    "analysis",
    "analyze",
    "avoid",
    "backend",
    "bundled_names",
    "bundled_path",
    "closed_form",
    "errors",
    "geometry",
    "icr",
    "icr_plan",
    "instant_centres",
    "instantaneous_mobility",
    "jacobian_indices",
    "kinematic_chain",
    "kinematics",
    "lambda_step",
    "load",
    "locked_actuators",
    "measures",
    "mobility",
    "model",
    "plan_between",
    "plan_path",
    "plots",
    "robot",
    "schema",
    "self_motion_curve",
    "singularity_map",
    "structure",
    "submechanisms",
    "topology",
    "topology_graph",
    "velocity_centres",
    "velocity_jacobian",
]
