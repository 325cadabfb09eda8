"""The array types of the package, one name for each kind of array it passes around.

Coordinates, centres and measures are float64 (:data:`Array`); masks are :data:`Bools`;
indices :data:`Indices`; the centres' method codes and flags :data:`Codes`; a value per
configuration, scalar for one, :data:`Values`.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["Array", "Bools", "Codes", "Indices", "Values"]

Array = npt.NDArray[np.float64]
Bools = npt.NDArray[np.bool_]
Indices = npt.NDArray[np.intp]
Codes = npt.NDArray[np.int8]
#: A result that is a scalar for one configuration and an array ``(N,)`` for a batch.
Values = Array | np.float64
