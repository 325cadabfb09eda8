"""The singularity measures, in one registry.

The command line, sweeps, plots, JSON and the documentation all take their names from it.

Every measure is a function of a robot's distinct platform centres ICR(ground, platform),
one per group of sub-mechanisms, given as homogeneous points ``(N, G, 3)`` in the robot's own
frame (centred on its joints as in its file and scaled to their size), and returns ``(N,)``.
At a forward-kinematic singularity all the centres coincide: each measure vanishes there, but
not every one sees a singularity at infinity (all legs parallel), where the centres coincide
in a direction while their Euclidean distances grow without bound. Each entry says which.

Adding a measure is adding one :class:`Measure` to :data:`REGISTRY`.

Examples
--------
>>> from icrgraph.measures import REGISTRY, fit_for_maximizing
>>> list(REGISTRY)
['distance', 'spread', 'content', 'projective', 'projective_spread']
>>> [m.name for m in fit_for_maximizing()]
['projective', 'projective_spread']
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from icrgraph._moved import renamed
from icrgraph._types import Array, Bools
from icrgraph.errors import UnknownNameError
from icrgraph.geometry import AT_INFINITY

__all__ = ["DEFAULT_MEASURE", "LENGTH_MEASURE", "REGISTRY", "CentreSet", "Measure",
           "fit_for_maximizing", "hull_area", "markdown_table", "measure"]


# Two directions closer than this (sine of their angle) are the same point at infinity.
SAME_DIRECTION = 1e-9


def _pairs(groups: int) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Every pair ``(i, j)``, ``i < j``, of ``groups`` centres, as two index arrays."""
    return np.triu_indices(groups, 1)


def _split(local: Array) -> tuple[Bools, Array, Array]:
    """Split homogeneous points into a finite mask, Cartesian points and directions.

    Finite mask ``(N, G)``, Cartesian ``(N, G, 2)`` (NaN at infinity) and unit directions
    ``(N, G, 2)`` (for the points at infinity).
    """
    xy, w = local[..., :2], local[..., 2]
    # sqrt of the sum of squares, not hypot: in the frame no coordinate is near overflow;
    # one reciprocal per point, then products (the scalar form does the same arithmetic)
    planar = np.sqrt(xy[..., 0] * xy[..., 0] + xy[..., 1] * xy[..., 1])
    finite = np.abs(w) > AT_INFINITY * planar
    with np.errstate(divide="ignore", invalid="ignore"):
        cartesian = np.where(finite[..., None], xy * (1.0 / w)[..., None], np.nan)
        direction = xy * (1.0 / planar)[..., None]
    return finite, cartesian, direction


def _euclidean_gaps(local: Array) -> Array:
    """Pairwise Euclidean distances ``(N, pairs)`` in the frame's unit.

    Two points at infinity in one direction are the same point (0); a finite point and a point at
    infinity, or two in different directions, are infinitely far apart.
    """
    i, j = _pairs(local.shape[-2])
    finite, xy, direction = _split(local)
    fi, fj = finite[:, i], finite[:, j]
    with np.errstate(invalid="ignore"):
        dx, dy = xy[:, i, 0] - xy[:, j, 0], xy[:, i, 1] - xy[:, j, 1]
        euclid = np.sqrt(dx * dx + dy * dy)
        sine = np.abs(direction[:, i, 0] * direction[:, j, 1]
                      - direction[:, i, 1] * direction[:, j, 0])
    out = np.where(fi & fj, euclid, np.inf)
    out = np.where(~fi & ~fj & (sine <= SAME_DIRECTION), 0.0, out)
    undefined: Bools = np.asarray(np.isnan(local).any(-1))
    return np.where(undefined[:, i] | undefined[:, j], np.nan, out)


def _sine_gaps(local: Array) -> Array:
    """Pairwise sines of the angle between the points as unit 3-vectors ``(N, pairs)``."""
    i, j = _pairs(local.shape[-2])
    x, y, w = local[..., 0], local[..., 1], local[..., 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        u = local * (1.0 / np.sqrt(x * x + y * y + w * w))[..., None]
    return np.linalg.norm(np.cross(u[:, i], u[:, j]), axis=-1)


class CentreSet:
    """Distinct centres ``(N, G, 3)`` in a robot's frame of unit ``scale``.

    The pairwise gaps every measure shares are computed once, on first use.

    Examples
    --------
    >>> import numpy as np
    >>> centres = CentreSet(np.array([[[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]]), 1.0)
    >>> measure("distance").function(centres).round(6).tolist()
    [1.0]
    """

    def __init__(self, local: Array, scale: float) -> None:
        self.local = local
        self.scale = scale

    @cached_property
    def euclidean(self) -> Array:
        """Pairwise Euclidean distances ``(N, pairs)``, in the frame's unit."""
        return _euclidean_gaps(self.local)

    @cached_property
    def sine(self) -> Array:
        """Pairwise projective distances ``(N, pairs)``."""
        return _sine_gaps(self.local)


def _reduce(gaps: Array, how: Callable[..., Array]) -> Array:
    if gaps.shape[-1] == 0:
        return np.full(gaps.shape[0], np.nan)
    return how(gaps, axis=-1)


def hull_area(xy: Array) -> Array:
    """Area of the convex hull of ``(N, G, 2)`` finite points, vectorised over the batch.

    Andrew's monotone chain, with the stack of every batch element held in one array: the
    cost grows as G times the number of pops, never with a Python loop over the batch.

    Parameters
    ----------
    xy : ndarray, shape (N, G, 2)
        Points.

    Returns
    -------
    ndarray, shape (N,)
        The area of each set's convex hull.

    Examples
    --------
    >>> hull_area(np.array([[[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.5]]], dtype=float))
    array([2.])
    """
    xy = np.asarray(xy, dtype=np.float64)
    n, g = xy.shape[:2]
    if g < 3:
        return np.zeros(n)
    order = np.lexsort((xy[..., 1], xy[..., 0]), axis=-1)
    p = np.take_along_axis(xy, order[..., None], axis=1)
    rows = np.arange(n)
    twice = np.zeros(n)
    for points in (p, p[:, ::-1]):
        stack = np.zeros((n, g), dtype=np.intp)
        size = np.zeros(n, dtype=np.intp)
        for t in range(g):
            pt = points[:, t]
            while True:
                a = points[rows, stack[rows, np.maximum(size - 2, 0)]]
                b = points[rows, stack[rows, np.maximum(size - 1, 0)]]
                cross = ((b[:, 0] - a[:, 0]) * (pt[:, 1] - a[:, 1])
                         - (b[:, 1] - a[:, 1]) * (pt[:, 0] - a[:, 0]))
                pop = (size >= 2) & ~(cross > 0)
                if not pop.any():
                    break
                size[pop] -= 1
            stack[rows, size] = t
            size += 1
        for k in range(g - 1):   # shoelace over the chain's edges
            edge = k + 1 < size
            a = points[rows, stack[:, k]]
            b = points[rows, stack[:, min(k + 1, g - 1)]]
            twice += np.where(edge, a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], 0.0)
    return 0.5 * np.abs(twice)


def _content(centres: CentreSet) -> Array:
    local, scale = centres.local, centres.scale
    groups = local.shape[-2]
    if groups < 2:
        return np.full(local.shape[0], np.nan)
    if groups == 2:
        return centres.euclidean[:, 0] * scale
    finite, xy, _ = _split(local)
    all_finite = finite.all(axis=-1)
    area = np.full(local.shape[0], np.inf)
    rows = np.flatnonzero(all_finite)
    if groups == 3:
        u, v = xy[rows, 1] - xy[rows, 0], xy[rows, 2] - xy[rows, 0]
        area[rows] = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    elif rows.size:
        area[rows] = hull_area(xy[rows])
    together = (centres.euclidean == 0).all(axis=-1)
    area = np.where(together, 0.0, area)
    return np.where(np.isnan(local).any(axis=(-2, -1)), np.nan, area * scale * scale)


# -- one configuration, scalars only ----------------------------------------------------------
# The same definitions as the vectorised functions above, for centres ``c`` ``(G, 3)`` of one
# configuration. They use nothing but arithmetic, math functions and loops, so that the
# compiled backend can take their source as it is; SCALAR_HELPERS lists what they call.

def scalar_centre(c: Array, i: int, work: Array) -> None:
    """Write what the measures need of centre ``i`` into row ``i`` of ``work`` ``(G, 11)``.

    Whether it is undefined (NaN) and finite, its Cartesian coordinates, its direction and its unit
    3-vector (as :func:`_split` and :func:`_sine_gaps`); columns 9 and 10 are scratch.
    """
    x, y, w = c[i, 0], c[i, 1], c[i, 2]
    planar = math.sqrt(x * x + y * y)
    norm = math.sqrt(x * x + y * y + w * w)
    work[i, 0] = 1.0 if (x != x or y != y or w != w) else 0.0
    work[i, 1] = 1.0 if abs(w) > AT_INFINITY * planar else 0.0
    inverse = 1.0 / w
    work[i, 2], work[i, 3] = x * inverse, y * inverse
    inverse = 1.0 / planar
    work[i, 4], work[i, 5] = x * inverse, y * inverse
    inverse = 1.0 / norm
    work[i, 6], work[i, 7], work[i, 8] = x * inverse, y * inverse, w * inverse


def pair_euclidean(work: Array, i: int, j: int) -> float:
    """Return the Euclidean gap of centres ``i`` and ``j``, as :func:`_euclidean_gaps`.

    The centres are rows of :func:`scalar_centre`.
    """
    if work[i, 0] != 0.0 or work[j, 0] != 0.0:
        return math.nan
    fi, fj = work[i, 1] != 0.0, work[j, 1] != 0.0
    if fi and fj:
        dx, dy = work[i, 2] - work[j, 2], work[i, 3] - work[j, 3]
        return math.sqrt(dx * dx + dy * dy)
    if not fi and not fj:
        sine = abs(work[i, 4] * work[j, 5] - work[i, 5] * work[j, 4])
        if sine <= SAME_DIRECTION:
            return 0.0
    return math.inf


def pair_sine(work: Array, i: int, j: int) -> float:
    """Return the projective gap of centres ``i`` and ``j``, as :func:`_sine_gaps`.

    The centres are rows of :func:`scalar_centre`.
    """
    a0, a1, a2 = work[i, 6], work[i, 7], work[i, 8]
    b0, b1, b2 = work[j, 6], work[j, 7], work[j, 8]
    x, y, z = a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0
    return math.sqrt(x * x + y * y + z * z)


def scalar_gaps(c: Array, euclidean: Array, sine: Array, work: Array) -> None:
    """Fill ``euclidean`` and ``sine`` ``(pairs,)`` with one configuration's gaps.

    The gaps of every pair ``i < j`` of the centres ``(G, 3)``, in the order of :func:`_pairs` (as
    :class:`CentreSet`); ``work`` ``(G, 11)`` is filled with :func:`scalar_centre`'s rows.
    """
    g = c.shape[0]
    for i in range(g):
        scalar_centre(c, i, work)
    k = 0
    for i in range(g):
        for j in range(i + 1, g):
            euclidean[k] = pair_euclidean(work, i, j)
            sine[k] = pair_sine(work, i, j)
            k += 1


def extreme(gaps: Array, largest: bool) -> float:
    """Return the smallest or largest of ``gaps``; NaN if one is NaN or there is none.

    As :func:`_reduce`.
    """
    best = math.nan
    for k in range(gaps.shape[0]):
        v = gaps[k]
        if v != v:
            return math.nan
        if k == 0 or (v > best if largest else v < best):
            best = v
    return best


def scalar_hull_area(work: Array) -> float:
    """Area of the convex hull of the finite centres of :func:`scalar_centre`'s rows.

    Their Cartesian coordinates are in columns 2 and 3, as :func:`hull_area`; columns 9 and 10 hold
    the sort order and the chain (indices, as floats: no allocation per configuration).
    """
    g = work.shape[0]
    x, y, order, stack = work[:, 2], work[:, 3], work[:, 9], work[:, 10]
    for k in range(g):   # insertion sort by x, then y (stable, as lexsort)
        order[k] = k
        m = k
        while m > 0:
            p, q = int(order[m - 1]), int(order[m])
            if not (x[p] > x[q] or (x[p] == x[q] and y[p] > y[q])):
                break
            order[m - 1], order[m] = order[m], order[m - 1]
            m -= 1
    twice = 0.0
    for sweep in range(2):
        size = 0
        for t in range(g):
            p = int(order[t] if sweep == 0 else order[g - 1 - t])
            while size >= 2:
                a, b = int(stack[size - 2]), int(stack[size - 1])
                cross = (x[b] - x[a]) * (y[p] - y[a]) - (y[b] - y[a]) * (x[p] - x[a])
                if cross > 0:
                    break
                size -= 1
            stack[size] = p
            size += 1
        for k in range(size - 1):
            a, b = int(stack[k]), int(stack[k + 1])
            twice += x[a] * y[b] - y[a] * x[b]
    return 0.5 * abs(twice)


def scalar_distance(c: Array, work: Array, euclidean: Array, sine: Array,
                    scale: float) -> float:
    """``distance`` at one configuration, from its centres and their gaps."""
    return extreme(euclidean, False) * scale


def scalar_spread(c: Array, work: Array, euclidean: Array, sine: Array,
                  scale: float) -> float:
    """``spread`` at one configuration, from its centres and their gaps."""
    return extreme(euclidean, True) * scale


def scalar_projective(c: Array, work: Array, euclidean: Array, sine: Array,
                      scale: float) -> float:
    """``projective`` at one configuration, from its centres and their gaps."""
    return extreme(sine, False)


def scalar_projective_spread(c: Array, work: Array, euclidean: Array, sine: Array,
                             scale: float) -> float:
    """``projective_spread`` at one configuration, from its centres and their gaps."""
    return extreme(sine, True)


def scalar_content(c: Array, work: Array, euclidean: Array, sine: Array,
                   scale: float) -> float:
    """``content`` at one configuration, from its centres and their gaps."""
    g = c.shape[0]
    if g < 2:
        return math.nan
    for i in range(g):
        if work[i, 0] != 0.0:
            return math.nan
    if g == 2:
        return euclidean[0] * scale
    together = True
    for k in range(euclidean.shape[0]):
        if euclidean[k] != 0.0:
            together = False
    if together:
        return 0.0
    for i in range(g):
        if work[i, 1] == 0.0:   # at infinity
            return math.inf
    if g == 3:
        x0, y0, x1, y1 = work[0, 2], work[0, 3], work[1, 2], work[1, 3]
        x2, y2 = work[2, 2], work[2, 3]
        area = 0.5 * abs((x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0))
    else:
        area = scalar_hull_area(work)
    return area * scale * scale


#: The functions the scalar measures call, in the order a compiled module defines them.
SCALAR_HELPERS = (scalar_centre, pair_euclidean, pair_sine, scalar_gaps, extreme,
                  scalar_hull_area)


@dataclass(frozen=True)
class Measure:
    """One singularity measure.

    Parameters
    ----------
    name : str
        Its name on the command line, in sweeps, JSON keys and plot labels.
    meaning : str
        One line saying what it is.
    power : callable
        The power of length of its unit, given the number of distinct centres (1 for a
        length, 2 for an area, 0 for a pure number).
    at_every_singularity : bool
        Whether it vanishes at every forward-kinematic singularity, including those at
        infinity (all legs parallel), and nowhere near one grows without bound: only such a
        measure is fit for maximising away from singularities.
    note : str
        Where it misleads.
    function : callable
        ``function(centres)``: the values ``(N,)`` from :class:`CentreSet`, the centres
        ``(N, G, 3)`` in the robot's frame with their shared pairwise gaps.
    scalar : callable
        ``scalar(c, work, euclidean, sine, scale)``: the value at one configuration from its
        centres ``(G, 3)``, what :func:`scalar_gaps` found of each (``work``) and their
        pairwise gaps (shared by every measure as :class:`CentreSet` shares them), written
        with loops over scalars only, so that :mod:`icrgraph.backend` can compile it into
        the batch kernel; in plain Python it is also the one-configuration reference the
        vectorised ``function`` is tested against.

    Examples
    --------
    >>> measure("projective").at_every_singularity, measure("distance").at_every_singularity
    (True, False)
    """

    name: str
    meaning: str
    power: Callable[[int], int]
    at_every_singularity: bool
    note: str
    function: Callable[[CentreSet], Array]
    scalar: Callable[[Array, Array, Array, Array, float], float]

    def __call__(self, centres: CentreSet | Array, scale: float = 1.0) -> Array:
        """Return the values ``(N,)`` of a :class:`CentreSet` or of centres ``(N, G, 3)``.

        The centres in a frame of unit ``scale``.
        """
        if not isinstance(centres, CentreSet):
            centres = CentreSet(np.asarray(centres, dtype=np.float64), scale)
        return self.function(centres)

    def scalar_value(self, c: Array, scale: float = 1.0) -> float:
        """Return the value at one configuration's centres ``c`` ``(G, 3)`` by the scalar form.

        Gaps included: the one-configuration reference of the vectorised function.

        Parameters
        ----------
        c : ndarray, shape (G, 3)
            Unit homogeneous centres in the robot's frame.
        scale : float
            The frame's unit.

        Returns
        -------
        float
            The measure of one configuration, in the frame's unit.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> centres = robot.centres_local(m.points[None], m.axes[None])[0]
        >>> round(float(measure("distance").scalar_value(centres)), 6)
        0.261609
        """
        pairs = c.shape[0] * (c.shape[0] - 1) // 2
        euclidean, sine = np.empty(pairs), np.empty(pairs)
        work = np.empty((c.shape[0], 11))
        with np.errstate(divide="ignore", invalid="ignore"):
            scalar_gaps(c, euclidean, sine, work)
            return self.scalar(c, work, euclidean, sine, scale)

    def unit(self, groups: int, length: str = "length") -> str:
        """Return the unit of the measure for ``groups`` distinct centres, given the length unit.

        Parameters
        ----------
        groups : int
            The number of distinct centres.
        length : str
            The length unit.

        Returns
        -------
        str
            The measure's unit.

        Examples
        --------
        >>> measure("distance").unit(3, "cm"), measure("content").unit(3, "cm")
        ('cm', 'cm²')
        """
        power = self.power(groups)
        return {0: "1", 1: length, 2: f"{length}²"}[power]

    def label(self, groups: int, length: str = "") -> str:
        """Return a label for plots: the meaning and the unit.

        Parameters
        ----------
        groups : int
            The number of distinct centres.
        length : str
            The length unit.

        Returns
        -------
        str
            Its meaning and unit, for an axis or a colour bar.

        Examples
        --------
        >>> measure("distance").label(3, "cm")
        'smallest distance between two distinct centres (cm)'
        """
        unit = self.unit(groups, length or "length")
        return self.meaning + ("" if unit == "1" else f" ({unit})")


REGISTRY: dict[str, Measure] = {m.name: m for m in (
    Measure(
        "distance", "smallest distance between two distinct centres", lambda g: 1, False,
        "zero at every singularity at a finite point, but it grows without bound as all the "
        "centres run to infinity together (legs turning parallel): it cannot see a "
        "singularity at infinity, and maximising it can drive the robot into one",
        lambda c: _reduce(c.euclidean, np.min) * c.scale, scalar_distance),
    Measure(
        "spread", "largest distance between two distinct centres", lambda g: 1, False,
        "zero only where all the centres coincide; like distance, blind to singularities at "
        "infinity",
        lambda c: _reduce(c.euclidean, np.max) * c.scale, scalar_spread),
    Measure(
        "content", "content of the centres' convex hull (length for two, area for more)",
        lambda g: 1 if g == 2 else 2, False,
        "with three or more centres it is also zero where they are collinear but apart, and "
        "infinite where one is at infinity",
        _content, scalar_content),
    Measure(
        "projective", "smallest projective distance between two distinct centres",
        lambda g: 0, True,
        "the sine of the angle between the centres as unit homogeneous vectors in the "
        "robot's frame: close to distance / size near the robot, bounded by 1, and zero at "
        "singularities at infinity too; for an actuation-redundant robot it also vanishes "
        "where only some sub-mechanisms' centres meet",
        lambda c: _reduce(c.sine, np.min), scalar_projective),
    Measure(
        "projective_spread", "largest projective distance between two distinct centres",
        lambda g: 0, True,
        "zero exactly where all the centres coincide, at infinity included: the measure for "
        "actuation-redundant robots, whose singularities need every centre to meet",
        lambda c: _reduce(c.sine, np.max), scalar_projective_spread),
)}

#: The measure of a robot's distance to singularity that icrgraph maximizes and plans by when
#: none is named: it vanishes at every singularity, centres at infinity included.
DEFAULT_MEASURE = "projective"
#: The measure where a length is needed (compared with the legs' distances): the smallest
#: distance between the platform's centres, in the file's unit.
LENGTH_MEASURE = "distance"

# names of icrgraph 0.2, kept with a warning (one spelling: maximize)
__getattr__ = renamed(__name__, {"DEFAULT_MAXIMISE": "DEFAULT_MEASURE",
                                 "fit_for_maximising": "fit_for_maximizing"})


def measure(name: str) -> Measure:
    """Return the measure called ``name``.

    Parameters
    ----------
    name : str
        A name in :data:`REGISTRY`.

    Returns
    -------
    Measure
        What it measures, its unit, whether it vanishes at every singularity.

    Raises
    ------
    UnknownNameError
        If there is none; the message lists them.

    Examples
    --------
    >>> measure("projective").at_every_singularity
    True
    """
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownNameError(f"unknown measure {name!r}; the measures are: "
                               f"{', '.join(REGISTRY)}") from None


def markdown_table() -> str:
    """Write the registry as the Markdown table of the documentation (docs/singularity.md).

    Returns
    -------
    str
        The registry as a Markdown table (docs/singularity.md holds it).

    Examples
    --------
    >>> markdown_table().splitlines()[0].startswith("|")
    True
    """
    rows = ["| measure | meaning | unit | vanishes at every singularity, at infinity too | "
            "where it misleads |", "|---|---|---|---|---|"]
    for m in REGISTRY.values():
        unit = {0: "1", 1: "length"}.get(m.power(3), "area")
        if m.power(2) != m.power(3):
            unit = "length (2 centres), area (more)"
        rows.append(f"| `{m.name}` | {m.meaning} | {unit} | "
                    f"{'yes' if m.at_every_singularity else 'no'} | {m.note} |")
    return "\n".join(rows)


def fit_for_maximizing() -> tuple[Measure, ...]:
    """Return the measures that vanish at every singularity, at infinity included.

    Returns
    -------
    tuple of Measure
        The measures that vanish at every singularity.

    Examples
    --------
    >>> [m.name for m in fit_for_maximizing()]
    ['projective', 'projective_spread']
    """
    return tuple(m for m in REGISTRY.values() if m.at_every_singularity)
