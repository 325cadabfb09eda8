"""The bottleneck dynamic programme: the path through a grid whose smallest clearance is largest."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import InternalError

__all__ = ["bottleneck_path"]



# -- the bottleneck dynamic programme ------------------------------------------------------
def _window_max(values: Array, window: Sequence[int], wrap: Sequence[bool]) -> Array:
    from scipy.ndimage import maximum_filter

    if values.ndim == 1 and not wrap[0]:
        w = int(window[0])
        if w == 0:
            return values.copy()
    size = [2 * int(w) + 1 for w in window]
    modes: list[Literal["wrap", "constant"]] = ["wrap" if c else "constant" for c in wrap]
    return maximum_filter(values, size=size, mode=modes, cval=-np.inf)


def _offsets(window: Sequence[int]) -> Array:
    return np.array(list(itertools.product(*[range(-int(w), int(w) + 1) for w in window])),
                    dtype=int).reshape(-1, len(window))


def _predecessor(score: Array, sign: Array, node: tuple[int, ...], window: Sequence[int],
                 wrap: Sequence[bool], want: float) -> tuple[int, ...]:
    """Return the best node within the window of ``node`` at the previous sample.

    Of the same sign: the highest score, the smallest move among equals.
    """
    shape = score.shape
    best, key = None, None
    for offset in _offsets(window):
        j = np.array(node) + offset
        for a, n in enumerate(shape):
            if wrap[a]:
                j[a] %= n
        if ((j < 0) | (j >= np.array(shape))).any():
            continue
        t = tuple(int(v) for v in j)
        if sign[t] != want or not np.isfinite(score[t]):
            continue
        k = (score[t], -float(np.abs(offset).sum()))
        if key is None or k > key:
            best, key = t, k
    if best is None:
        raise InternalError("no predecessor (the programme is inconsistent)")
    return best


def bottleneck_path(clearance: npt.ArrayLike, sign: npt.ArrayLike, window: npt.ArrayLike, *,
                    wrap: Sequence[bool] | None = None,
                    start: tuple[int, ...] | None = None) -> tuple[list[tuple[int, ...]], float]:
    """Find the path through a grid of states that maximises the smallest clearance.

    One state per sample; among those paths, the one of largest total clearance.

    A step from sample k to k + 1 may change grid index a by at most ``window[k, a]``
    (a rate limit), and joins only states of the same sign (the singularity function's:
    a step between signs crosses a singularity).

    Parameters
    ----------
    clearance : array_like, shape (K, n1, ..., nr)
        The clearance of each state (``-inf`` or NaN where it cannot be used).
    sign : array_like, shape (K, n1, ..., nr)
        The sign of each state (+1 or -1; 0 where it cannot be used).
    window : array_like of int, shape (K - 1, r) or (r,)
        The largest index change per axis at each step.
    wrap : sequence of bool, optional
        Which axes wrap around (a full turn).
    start : tuple of int, optional
        The state at sample 0 (default: free).

    Returns
    -------
    path : list of tuple of int
        The grid index at every sample.
    value : float
        Its smallest clearance (``-inf`` if there is no path at all).

    Raises
    ------
    RuntimeError
        If a node on the path found has no predecessor of its sign: an inconsistent programme,
        a bug (never for grids as described).

    Examples
    --------
    >>> c = [[1, 5, 1], [1, 1, 4], [3, 1, 1]]
    >>> bottleneck_path(c, [[1] * 3] * 3, [1])
    ([(1,), (2,), (1,)], 1.0)
    """
    c = np.array(clearance, dtype=np.float64)
    s = np.array(sign, dtype=np.float64)
    c = np.where(np.isfinite(c) & (s != 0), c, -np.inf)
    K, shape = c.shape[0], c.shape[1:]
    r = len(shape)
    wrap = [False] * r if wrap is None else list(wrap)
    w = np.broadcast_to(np.array(window, dtype=int).reshape(-1, r), (max(K - 1, 1), r))

    def forward(score0: Array, combine: Callable[[Array, Array], Array],
                c: Array) -> list[Array]:
        scores = [score0]
        for k in range(K - 1):
            best = np.full(shape, -np.inf)
            for want in (-1.0, 1.0):
                masked = np.where(s[k] == want, scores[-1], -np.inf)
                if not np.isfinite(masked).any():
                    continue
                reach = _window_max(masked, w[k], wrap)
                best = np.where(s[k + 1] == want, reach, best)
            scores.append(np.where(np.isfinite(best), combine(c[k + 1], best), -np.inf))
        return scores

    first = c[0].copy()
    if start is not None:
        keep = np.full(shape, -np.inf)
        keep[start] = first[start]
        first = keep
    bottleneck = forward(first, np.minimum, c)
    value = float(bottleneck[-1].max())
    if not np.isfinite(value):
        return [], -math.inf
    # Second pass: only states at least as clear as the bottleneck, the total maximised.
    usable = c >= value
    first = np.where(usable[0] & np.isfinite(first), c[0], -np.inf)
    totals = forward(first, np.add, np.where(usable, c, -np.inf))
    end = np.unravel_index(int(np.argmax(totals[-1])), shape)
    path = [tuple(int(v) for v in end)]
    for k in range(K - 1, 0, -1):
        path.append(_predecessor(totals[k - 1], s[k - 1], path[-1], w[k - 1], wrap,
                                 s[k][path[-1]]))
    path.reverse()
    return path, value
