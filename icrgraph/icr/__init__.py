"""Instantaneous centres of rotation.

The topology-only plan of Kennedy steps, its evaluation, closed forms, and the straight-line
program it traces for the compiled backend.

Names are imported on first use (``lazy_loader``, from the stub ``__init__.pyi`` beside this file,
which is also what a type checker reads).
"""

import lazy_loader as _lazy

_getattr, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)


def __getattr__(name: str) -> object:
    if name == "CentreKernel":   # icrgraph 0.2's name for CentreTrace, kept with a warning
        import warnings

        warnings.warn("icrgraph.icr.CentreKernel is now CentreTrace (a kernel is the "
                      "backend's compiled function)", DeprecationWarning, stacklevel=2)
        return _getattr("CentreTrace")
    return _getattr(name)
