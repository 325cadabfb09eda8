"""Analyses built on the robot.

Avoidance (reconfiguration), maps, self-motion curves, planning, platform paths, sweeps,
centrodes, and input-output singularities.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi`` beside this file,
which is also what a type checker reads).
"""

import lazy_loader as _lazy

from icrgraph._moved import renamed as _renamed

_getattr, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)

# icrgraph 0.2's name for the planners, kept with a warning
__getattr__ = _renamed(__name__, {"METHODS": "PLANNERS"}, _getattr)
