"""The compiled backend: numba kernels compiled once per machine, their cache and configuration.

The kernels are ordinary source (``_kernels.py``), copied into the kernel cache and compiled
there once; :mod:`icrgraph.backend` chooses between them and the numpy reference path at each
call (:data:`config`, or ``ICRGRAPH_BACKEND``). Names are imported on first use, from the stub
``__init__.pyi`` beside this file.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
