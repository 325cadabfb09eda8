from ._analysis import Analysis as Analysis
from ._analysis import analyze as analyze
from ._analysis import as_robot as as_robot
from ._analysis import degrees as degrees
from ._avoidance import Reconfiguration as Reconfiguration
from ._avoidance import avoid as avoid
from ._avoidance import lambda_step as lambda_step
from ._between import (
    plan_between as plan_between,
)
from ._bottleneck import (
    bottleneck_path as bottleneck_path,
)
from ._centrodes import Centrode as Centrode
from ._centrodes import centrode as centrode
from ._centrodes import drive_linkage as drive_linkage
from ._maps import MAX_GRID_POINTS as MAX_GRID_POINTS
from ._maps import SelfMotionCurve as SelfMotionCurve
from ._maps import SingularityMap as SingularityMap
from ._maps import self_motion_curve as self_motion_curve
from ._maps import singularity_map as singularity_map
from ._paths import MAX_SAMPLES as MAX_SAMPLES
from ._paths import PlatformPath as PlatformPath
from ._plan_files import csv_beside as csv_beside
from ._plan_files import plans_to_dict as plans_to_dict
from ._plan_files import write_plans as write_plans
from ._planning import PLANNERS as PLANNERS
from ._planning import compare as compare
from ._planning import plan_path as plan_path
from ._plans import MAX_GRID_NODES as MAX_GRID_NODES
from ._plans import Plan as Plan
from ._scores import JACOBIAN as JACOBIAN
from ._sweep import SweepSpec as SweepSpec
from ._sweep import run_sweep as run_sweep
from ._transmission import IOSingularity as IOSingularity
from ._transmission import io_singularities as io_singularities

__all__ = [
    "JACOBIAN",
    "MAX_GRID_NODES",
    "MAX_GRID_POINTS",
    "MAX_SAMPLES",
    "PLANNERS",
    "Analysis",
    "Centrode",
    "IOSingularity",
    "Plan",
    "PlatformPath",
    "Reconfiguration",
    "SelfMotionCurve",
    "SingularityMap",
    "SweepSpec",
    "analyze",
    "as_robot",
    "avoid",
    "bottleneck_path",
    "centrode",
    "compare",
    "csv_beside",
    "degrees",
    "drive_linkage",
    "io_singularities",
    "lambda_step",
    "plan_between",
    "plan_path",
    "plans_to_dict",
    "run_sweep",
    "self_motion_curve",
    "singularity_map",
    "write_plans",
]
