from ._plan import BOUND as BOUND
from ._plan import FLAGS as FLAGS
from ._plan import METHODS as METHODS
from ._plan import Centres as Centres
from ._plan import ICRPlan as ICRPlan
from ._plan import PointAtInfinity as PointAtInfinity
from ._plan import Step as Step
from ._plan import closed_form as closed_form
from ._plan import icr_plan as icr_plan
from ._plan import instant_centres as instant_centres
from ._plan import velocity_centres as velocity_centres
from ._trace import OPCODES as OPCODES
from ._trace import CentreKernel as CentreKernel
from ._trace import Program as Program

__all__ = [
    "BOUND",
    "FLAGS",
    "METHODS",
    "OPCODES",
    "CentreKernel",
    "Centres",
    "ICRPlan",
    "PointAtInfinity",
    "Program",
    "Step",
    "closed_form",
    "icr_plan",
    "instant_centres",
    "velocity_centres",
]
