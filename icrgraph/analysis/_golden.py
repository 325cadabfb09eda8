"""A golden-section search over a batch of stretches at once, carrying a continuation."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from icrgraph._types import Array

__all__ = ["golden_minima"]

RATIO = (math.sqrt(5) - 1) / 2


def golden_minima(f: Callable[[Array, Array], tuple[Array, Array]], a: Array, c: Array,
                  carry: Array, tolerance: float) -> Array:
    """Return the smallest value ``f`` meets on each stretch ``[a, c]``, by golden section.

    Each stretch is narrowed until it is at most ``tolerance`` wide; every stretch moves in
    step, one evaluation of the whole batch per step. ``f(t, carry)`` returns the values at
    ``t`` ``(K,)`` (``inf`` where undefined) and the carry to start from near ``t`` (for a
    solve by continuation, the state it reached; where it failed, the one it was given).

    Parameters
    ----------
    f : callable
        The function of each stretch, batched.
    a, c : ndarray, shape (K,)
        The stretches' ends.
    carry : ndarray, shape (K, ...)
        Where ``f`` starts from at ``a``.
    tolerance : float
        The width at which the search stops.

    Returns
    -------
    ndarray, shape (K,)
        The smallest value met inside each stretch (its ends are not evaluated).

    Examples
    --------
    >>> import numpy as np
    >>> f = lambda t, carry: ((t - 0.3) ** 2 + 1.0, carry)
    >>> golden_minima(f, np.zeros(2), np.ones(2), np.zeros((2, 1)), 1e-6).round(9).tolist()
    [1.0, 1.0]
    """
    x1, x2 = c - RATIO * (c - a), a + RATIO * (c - a)
    f1, z1 = f(x1, carry)
    f2, z2 = f(x2, z1)
    best = np.minimum(f1, f2)
    while (c - a).max() > tolerance:
        left = f1 <= f2   # the minimum is in [a, x2]: x1 becomes the new x2
        a, c = np.where(left, a, x1), np.where(left, x2, c)
        t = np.where(left, c - RATIO * (c - a), a + RATIO * (c - a))
        shape = (-1,) + (1,) * (carry.ndim - 1)
        side = left.reshape(shape)
        fresh, zf = f(t, np.where(side, z1, z2))
        x1, x2 = np.where(left, t, x2), np.where(left, x1, t)
        f1, f2 = np.where(left, fresh, f2), np.where(left, f1, fresh)
        z1, z2 = np.where(side, zf, z2), np.where(side, z1, zf)
        best = np.minimum(best, fresh)
    return best
