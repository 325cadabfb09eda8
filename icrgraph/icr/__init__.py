"""Instantaneous centres of rotation.

The topology-only plan of Kennedy steps, its evaluation, closed forms, and the straight-line
program it traces for the compiled backend.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi`` beside this file,
which is also what a type checker reads).
"""

import lazy_loader as _lazy

from icrgraph._moved import renamed as _renamed

_getattr, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)

# icrgraph 0.2's name for CentreTrace, kept with a warning
__getattr__ = _renamed(__name__, {"CentreKernel": "CentreTrace"}, _getattr,
                       " (a kernel is the backend's compiled function)")
