"""Analyses built on the robot.

Avoidance (reconfiguration), maps, self-motion curves, planning, platform paths, sweeps,
centrodes, and input-output singularities.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi`` beside this file,
which is also what a type checker reads).
"""

import lazy_loader as _lazy

_getattr, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)


def __getattr__(name: str) -> object:
    if name == "METHODS":   # icrgraph 0.2's name for PLANNERS, kept with a warning
        from icrgraph.analysis import _plans

        return _plans.__getattr__(name)
    return _getattr(name)
