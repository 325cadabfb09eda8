"""Lexicographic dynamic programmes over a redundancy grid at every sample of a path.

A plan is one state per sample; a step joins two states of the same sign (a step between
signs crosses a singularity) within a rate limit. A :class:`Programme` ranks plans by a
sequence of criteria: it maximises the smallest value of one along the path (a bottleneck),
keeps only the states at least that good, goes on to the next, and at the end takes the
shortest redundancy travel among what is left. The planner's criteria (the clearance, its
worst value within a margin of the redundancy, the distance to the nearest singularity)
are grids of values computed here too.

Two kinds of moves: :class:`GridMoves` on a regular grid (a window of index changes, found
by maximum filters) and :class:`TableMoves` between any candidates (an explicit table of the
allowed steps).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Literal, Protocol

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.backend._launch import GRID_BEST, GRID_BOTTLENECK, Kernel, choose

__all__ = ["GridMoves", "Programme", "TableMoves", "bottleneck_path", "robust_clearance",
           "sign_distance"]


# -- the criteria on a grid ----------------------------------------------------------------
def sign_distance(sign: npt.ArrayLike, usable: npt.ArrayLike, *,
                  wrap: Sequence[bool] | None = None) -> Array:
    """Return each state's distance, in grid steps, to the nearest state of another kind.

    Along each grid axis alone (the others held), at its own sample: the nearest state of
    the other sign or that cannot be used, less half a step (the singularity lies between
    the two states, to ±0.5 step); the smallest over the axes. ``inf`` where an axis has no
    other kind (a full turn without a singularity), 0 where the state cannot be used.

    Parameters
    ----------
    sign : array_like, shape (K, n1, ..., nr)
        The singularity function's sign of each state.
    usable : array_like of bool, shape (K, n1, ..., nr)
        Which states may be used.
    wrap : sequence of bool, optional
        Which axes wrap around (a full turn).

    Returns
    -------
    ndarray, shape (K, n1, ..., nr)

    Examples
    --------
    >>> s = [[1, 1, 1, -1, -1, 1]]
    >>> sign_distance(s, [[True] * 6]).tolist()
    [[2.5, 1.5, 0.5, 0.5, 0.5, 0.5]]
    >>> sign_distance(s, [[True] * 6], wrap=[True]).tolist()
    [[1.5, 1.5, 0.5, 0.5, 0.5, 0.5]]
    >>> sign_distance([[1, 1, 1]], [[True] * 3]).tolist()
    [[inf, inf, inf]]
    """
    s = np.asarray(sign, dtype=np.float64)
    ok = np.asarray(usable, dtype=bool)
    kind = np.where(ok, s, 0.0)
    r = s.ndim - 1
    wrap = [False] * r if wrap is None else list(wrap)
    best = np.full(s.shape, np.inf)
    for a in range(r):
        line = np.moveaxis(kind, a + 1, -1)
        n = line.shape[-1]
        # a full turn: run round twice, so that every state sees its neighbours across the seam
        laps = np.concatenate([line, line], axis=-1) if wrap[a] else line
        near = np.full(line.shape, np.inf)
        for step in (1, -1):
            run = np.full(line.shape[:-1], np.inf)
            seen = np.full(laps.shape, np.inf)
            order = range(laps.shape[-1]) if step == 1 else range(laps.shape[-1] - 1, -1, -1)
            previous = None
            for i in order:
                here = laps[..., i]
                if previous is not None:
                    run = np.where(here != previous, 1.0, run + 1.0)
                seen[..., i] = run
                previous = here
            part = (seen[..., n:] if step == 1 else seen[..., :n]) if wrap[a] else seen
            near = np.minimum(near, part)
        best = np.minimum(best, np.moveaxis(near, -1, a + 1))
    return np.where(ok, best - 0.5, 0.0)


def robust_clearance(clearance: npt.ArrayLike, sign: npt.ArrayLike, margin: Sequence[int], *,
                     wrap: Sequence[bool] | None = None) -> Array:
    """Return each state's worst clearance within ``margin`` grid steps of it, at its sample.

    The clearance a state keeps if its redundancy is off by up to ``margin[a]`` steps along
    each axis ``a``: the smallest clearance within that window, and 0 where a state of the
    other sign, or one that cannot be used, lies in it (a singularity, or the end of an
    actuator's range, within the margin). States that cannot be used (``-inf``, NaN, sign 0)
    stay ``-inf``.

    Parameters
    ----------
    clearance : array_like, shape (K, n1, ..., nr)
        The clearance of each state (``-inf`` or NaN where it cannot be used).
    sign : array_like, shape (K, n1, ..., nr)
        The sign of each state (+1 or -1; 0 where it cannot be used).
    margin : sequence of int
        The window's half-width per grid axis, in grid steps (0: the clearance itself).
    wrap : sequence of bool, optional
        Which axes wrap around (a full turn).

    Returns
    -------
    ndarray, shape (K, n1, ..., nr)

    Examples
    --------
    >>> import numpy as np
    >>> c = np.array([[0.1, 0.2, 0.9, 0.3, 0.3, 0.3, 0.3]])   # a narrow peak by a sign change
    >>> s = np.array([[-1, 1, 1, 1, 1, 1, 1]])
    >>> robust_clearance(c, s, [1]).round(2).tolist()
    [[0.0, 0.0, 0.2, 0.3, 0.3, 0.3, 0.3]]
    """
    from scipy.ndimage import maximum_filter, minimum_filter

    c = np.array(clearance, dtype=np.float64)
    s = np.array(sign, dtype=np.float64)
    usable = np.isfinite(c) & (s != 0)
    c = np.where(usable, c, -np.inf)
    r = c.ndim - 1
    wrap = [False] * r if wrap is None else list(wrap)
    if not any(int(m) for m in margin):
        return c
    size = [1, *[2 * int(m) + 1 for m in margin]]
    modes: list[Literal["wrap", "constant"]] = [
        "constant", *["wrap" if w else "constant" for w in wrap]]
    out = np.full(c.shape, -np.inf)
    for want in (-1.0, 1.0):
        mine = usable & (s == want)
        if not mine.any():
            continue
        worst = minimum_filter(np.where(mine, c, np.inf), size=size, mode=modes, cval=np.inf)
        # a state not of this kind in the window (the grid's edge is not one: beyond it the
        # grid says nothing)
        other = maximum_filter((~mine).astype(np.int8), size=size, mode=modes, cval=0) > 0
        out = np.where(mine, np.where(other, np.minimum(worst, 0.0), worst), out)
    return out


# -- moves ---------------------------------------------------------------------------------
class Moves(Protocol):
    """The steps a programme may take from each sample's states to the next's."""

    samples: int
    size: int

    def carry(self, k: int, score: Array) -> Array:
        """Return the best score of an allowed predecessor at ``k``, per state at ``k + 1``."""

    def cheapest(self, k: int, score: Array, weight: float = 1.0) -> tuple[Array, Array]:
        """Return the best ``score - weight * cost`` of a predecessor, and which.

        Per state at ``k + 1``; among equals, the smallest move.
        """


def _offsets(window: Sequence[int]) -> Array:
    """Every index change within the window, the smallest first (so that ties keep those)."""
    out = np.array(list(itertools.product(*[range(-int(w), int(w) + 1) for w in window])),
                   dtype=int).reshape(-1, len(window))
    return out[np.argsort(np.abs(out).sum(axis=1), kind="stable")]


class GridMoves:
    """Moves on a regular grid: index changes within a window per axis, of one sign.

    Parameters
    ----------
    sign : ndarray, shape (K, n1, ..., nr)
        The sign of each state (0: cannot be used).
    window : array_like of int, shape (K - 1, r) or (r,)
        The largest index change per axis at each step.
    wrap : sequence of bool, optional
        Which axes wrap around.
    cost : array_like, shape (r,), optional
        The travel of one grid step along each axis (default 1).
    """

    def __init__(self, sign: Array, window: npt.ArrayLike, *, wrap: Sequence[bool] | None = None,
                 cost: npt.ArrayLike | None = None) -> None:
        self.sign = np.asarray(sign, dtype=np.float64)
        self.samples, self.shape = self.sign.shape[0], self.sign.shape[1:]
        self.size = int(np.prod(self.shape, dtype=int))
        r = len(self.shape)
        self.wrap = [False] * r if wrap is None else list(wrap)
        self.window = np.broadcast_to(np.array(window, dtype=int).reshape(-1, r),
                                      (max(self.samples - 1, 1), r))
        self.cost = np.ones(r) if cost is None else np.asarray(cost, dtype=np.float64)

    def carry(self, k: int, score: Array) -> Array:
        from scipy.ndimage import maximum_filter

        score = score.reshape(self.shape)
        best = np.full(self.shape, -np.inf)
        size = [2 * int(w) + 1 for w in self.window[k]]
        modes: list[Literal["wrap", "constant"]] = ["wrap" if c else "constant"
                                                    for c in self.wrap]
        for want in (-1.0, 1.0):
            masked = np.where(self.sign[k] == want, score, -np.inf)
            if not np.isfinite(masked).any():
                continue
            reach = maximum_filter(masked, size=size, mode=modes, cval=-np.inf)
            best = np.where(self.sign[k + 1] == want, reach, best)
        return best.ravel()

    def _shift(self, values: npt.NDArray[np.generic], offset: Array, fill: float
               ) -> npt.NDArray[np.generic]:
        """Return ``values[node - offset]`` at each node (``fill`` beyond an unwrapped edge)."""
        out = values
        for a, o in enumerate(offset):
            if not o:
                continue
            out = np.roll(out, int(o), axis=a)
            if not self.wrap[a]:
                cut = [slice(None)] * len(self.shape)
                cut[a] = slice(0, int(o)) if o > 0 else slice(int(o), None)
                out = out.copy()
                out[tuple(cut)] = fill
        return out

    def cheapest(self, k: int, score: Array, weight: float = 1.0) -> tuple[Array, Array]:
        score = score.reshape(self.shape)
        index = np.arange(self.size).reshape(self.shape)
        best = np.full(self.shape, -np.inf)
        back = np.full(self.shape, -1)
        for offset in _offsets(self.window[k]):
            came = np.asarray(self._shift(score, offset, -np.inf), dtype=np.float64)
            same = self._shift(self.sign[k], offset, 0.0) == self.sign[k + 1]
            value = np.where(same, came - weight * float(np.abs(offset) @ self.cost), -np.inf)
            better = value > best
            best = np.where(better, value, best)
            back = np.where(better, self._shift(index, offset, -1), back)
        return best.ravel(), back.ravel()


class TableMoves:
    """Moves between any candidates, by an explicit table of the allowed steps.

    Parameters
    ----------
    allowed : callable
        ``allowed(k)`` gives the bool table ``(M, M)`` of steps from sample ``k``'s
        candidates (columns) to sample ``k + 1``'s (rows).
    cost : callable
        ``cost(k)`` gives each step's travel ``(M, M)``.
    samples, size : int
        The samples, and the candidates at each.
    """

    def __init__(self, allowed: Callable[[int], Array], cost: Callable[[int], Array],
                 samples: int, size: int) -> None:
        self.allowed, self.travel = allowed, cost
        self.samples, self.size = samples, size

    def carry(self, k: int, score: Array) -> Array:
        table = np.where(self.allowed(k), score[None, :], -np.inf)
        return np.asarray(table.max(axis=1), dtype=np.float64)

    def cheapest(self, k: int, score: Array, weight: float = 1.0) -> tuple[Array, Array]:
        table = np.where(self.allowed(k), score[None, :] - weight * self.travel(k), -np.inf)
        back = table.argmax(axis=1)
        return table[np.arange(self.size), back], back


# -- the programme -------------------------------------------------------------------------
class Programme:
    """Plans through the states of every sample, ranked by criteria one after another.

    Parameters
    ----------
    moves : Moves
        The allowed steps.
    usable : ndarray of bool, shape (K, size)
        The states a plan may use (narrowed by :meth:`keep`).

    Examples
    --------
    >>> import numpy as np
    >>> c = np.array([[1, 5, 1], [1, 1, 4], [3, 1, 1]], dtype=float)
    >>> p = Programme(GridMoves(np.ones((3, 3)), [1]), np.ones((3, 3), dtype=bool))
    >>> p.bottleneck(c)
    1.0
    >>> p.keep(c >= 1)
    >>> p.shortest()
    [0, 0, 0]
    """

    def __init__(self, moves: Moves, usable: npt.ArrayLike) -> None:
        self.moves = moves
        self.usable = np.array(usable, dtype=bool).reshape(moves.samples, moves.size)

    def bottleneck(self, values: npt.ArrayLike) -> float:
        """Return the largest smallest value along a plan of usable states (``-inf``: none)."""
        v = np.asarray(values, dtype=np.float64).reshape(self.usable.shape)
        v = np.where(self.usable & ~np.isnan(v), v, -np.inf)
        compiled = _compiled(self.moves, GRID_BOTTLENECK)
        if compiled is not None:
            moves, kernel = compiled
            return float(kernel.call(np.ascontiguousarray(v),
                                     np.ascontiguousarray(moves.sign.reshape(v.shape)),
                                     np.ascontiguousarray(moves.window[:, 0]),
                                     bool(moves.wrap[0])))
        score = v[0]
        for k in range(self.moves.samples - 1):
            score = np.minimum(v[k + 1], self.moves.carry(k, score))
        return float(score.max()) if score.size else -math.inf

    def keep(self, mask: npt.ArrayLike) -> None:
        """Use only the states of ``mask`` from now on."""
        self.usable &= np.asarray(mask, dtype=bool).reshape(self.usable.shape)

    def shortest(self) -> list[int]:
        """Return the usable plan of shortest travel: a state index per sample ([] if none)."""
        return self.best(np.zeros(self.usable.shape), 1.0)

    def widest(self, gain: npt.ArrayLike) -> list[int]:
        """Return the usable plan of largest total ``gain`` (among equals, the smaller moves)."""
        return self.best(np.asarray(gain, dtype=np.float64), 0.0)

    def best(self, gain: Array, weight: float) -> list[int]:
        """Return the usable plan that maximises its total gain less ``weight`` × its travel."""
        gain = np.asarray(gain, dtype=np.float64).reshape(self.usable.shape)
        compiled = _compiled(self.moves, GRID_BEST)
        backs: list[Array] | Array
        if compiled is not None:
            moves, kernel = compiled
            score = np.empty(self.usable.shape[1])
            backs = np.full((max(self.moves.samples - 1, 0), self.usable.shape[1]), -1,
                            dtype=np.int64)
            kernel.call(np.ascontiguousarray(gain), np.ascontiguousarray(self.usable),
                        np.ascontiguousarray(moves.sign.reshape(gain.shape)),
                        np.ascontiguousarray(moves.window[:, 0]), bool(moves.wrap[0]),
                        float(weight), float(moves.cost[0]), backs, score)
        else:
            score = np.where(self.usable[0], gain[0], -np.inf)
            backs = []
            for k in range(self.moves.samples - 1):
                best, back = self.moves.cheapest(k, score, weight)
                score = np.where(self.usable[k + 1], gain[k + 1] + best, -np.inf)
                backs.append(back)
        if not np.isfinite(score).any():
            return []
        picks = [int(np.argmax(score))]
        for back in reversed(backs):
            picks.append(int(back[picks[-1]]))
        picks.reverse()
        return picks


def _compiled(moves: Moves, kernel: Kernel) -> tuple[GridMoves, Kernel] | None:
    """Return the moves and the kernel where a grid of one parameter takes the compiled path."""
    if not isinstance(moves, GridMoves) or len(moves.shape) != 1:
        return None
    if choose("auto", moves.samples * moves.size, kernel) != "numba":
        return None
    return moves, kernel


def bottleneck_path(clearance: npt.ArrayLike, sign: npt.ArrayLike, window: npt.ArrayLike, *,
                    wrap: Sequence[bool] | None = None,
                    start: tuple[int, ...] | None = None) -> tuple[list[tuple[int, ...]], float]:
    """Find the path through a grid of states that maximises the smallest clearance.

    One state per sample; among those paths, the one of shortest travel (the sum of the index
    changes).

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

    Examples
    --------
    >>> c = [[1, 5, 1], [1, 1, 4], [3, 1, 1]]
    >>> bottleneck_path(c, [[1] * 3] * 3, [1])
    ([(0,), (0,), (0,)], 1.0)
    >>> bottleneck_path([[1, 5, 1], [1, 3, 4], [3, 2, 1]], [[1] * 3] * 3, [1])
    ([(1,), (1,), (0,)], 3.0)
    """
    c = np.array(clearance, dtype=np.float64)
    s = np.array(sign, dtype=np.float64)
    usable = np.isfinite(c) & (s != 0)
    shape = c.shape[1:]
    if start is not None:
        first = np.zeros(shape, dtype=bool)
        first[start] = True
        usable[0] &= first
    programme = Programme(GridMoves(np.where(usable, s, 0.0), window, wrap=wrap), usable)
    value = programme.bottleneck(c)
    if not math.isfinite(value):
        return [], -math.inf
    programme.keep(c >= value)
    path = [tuple(int(v) for v in np.unravel_index(i, shape)) for i in programme.shortest()]
    return path, value
