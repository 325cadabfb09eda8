from ._centres import (
    Centres as Centres,
)
from ._plan import ICRPlan as ICRPlan
from ._plan import icr_plan as icr_plan
from ._solve import MAX_CANCEL as MAX_CANCEL
from ._solve import PointAtInfinity as PointAtInfinity
from ._solve import closed_form as closed_form
from ._solve import instant_centres as instant_centres
from ._solve import velocity_centres as velocity_centres
from ._steps import BOUND as BOUND
from ._steps import FLAGS as FLAGS
from ._steps import METHODS as METHODS
from ._steps import How as How
from ._steps import Step as Step
from ._steps import Steps as Steps
from ._trace import OPCODES as OPCODES
from ._trace import CentreTrace as CentreTrace
from ._trace import Program as Program

__all__ = [
    "BOUND",
    "FLAGS",
    "MAX_CANCEL",
    "METHODS",
    "OPCODES",
    "CentreTrace",
    "Centres",
    "How",
    "ICRPlan",
    "PointAtInfinity",
    "Program",
    "Step",
    "Steps",
    "closed_form",
    "icr_plan",
    "instant_centres",
    "velocity_centres",
]
