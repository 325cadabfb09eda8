"""icrgraph: instantaneous kinematics of planar mechanisms.

Describe a mechanism in YAML, then ask for its structure (mobility, redundancy, mobility-1
sub-mechanisms), its instantaneous centres of rotation, its geometric distance to
singularity, and a reconfiguration through its redundancy that moves it away.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi``, which is
also what a type checker reads), so ``import icrgraph`` and the command line's ``--help`` stay
cheap. The package is laid out in the order of the data flow: :mod:`icrgraph.model` →
:mod:`icrgraph.structure` → :mod:`icrgraph.icr` and :mod:`icrgraph.kinematics` →
:mod:`icrgraph.robot` → :mod:`icrgraph.analysis` → :mod:`icrgraph.plots`, with
:mod:`icrgraph.backend` (the compiled kernels) below them and ``icrgraph`` (the command line)
on top; ``docs/architecture.md`` is the map.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.load()          # the bundled robot of Baron, Philippides & Rojas (2018)
>>> icrgraph.mobility(robot), icrgraph.mobility(robot, actuators="locked")
(4, 0)
>>> icrgraph.instant_centres(robot, without=[4]).xy(1, 7).round(2)
array([9.33, 8.22])
"""

import lazy_loader as _lazy

from ._moved import as_attributes as _as_attributes
from ._moved import install as _install_moved

__version__ = "0.2.0"

_lookup, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
__getattr__ = _as_attributes(__name__, _lookup)

# the flat modules of 0.2 (icrgraph.avoidance, icrgraph.plotting, ...) still import, with a
# DeprecationWarning naming their new home
_install_moved()
