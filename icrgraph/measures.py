"""The singularity measures: one registry, from which the command line, sweeps, plots, JSON
and the documentation all take their names.

Every measure is a function of a robot's distinct platform centres ICR(ground, platform),
one per group of sub-mechanisms, given as homogeneous points ``(N, G, 3)`` in the robot's own
frame (centred on its joints as in its file and scaled to their size), and returns ``(N,)``.
At a forward-kinematic singularity all the centres coincide: each measure vanishes there, but
not every one sees a singularity at infinity (all legs parallel), where the centres coincide
in a direction while their Euclidean distances grow without bound. Each entry says which.

Adding a measure is adding one :class:`Measure` to :data:`REGISTRY`.

Examples
--------
>>> from icrgraph.measures import REGISTRY, fit_for_maximising
>>> list(REGISTRY)
['distance', 'spread', 'content', 'projective', 'projective_spread']
>>> [m.name for m in fit_for_maximising()]
['projective', 'projective_spread']
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

from .errors import UnknownNameError
from .geometry import AT_INFINITY

__all__ = ["DEFAULT_MAXIMISE", "REGISTRY", "CentreSet", "Measure", "fit_for_maximising",
           "hull_area", "markdown_table", "measure"]

Array = npt.NDArray[np.float64]

# Two directions closer than this (sine of their angle) are the same point at infinity.
SAME_DIRECTION = 1e-9


def _pairs(groups: int) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """Every pair ``(i, j)``, ``i < j``, of ``groups`` centres, as two index arrays."""
    return np.triu_indices(groups, 1)


def _split(local: Array) -> tuple[Array, Array, Array]:
    """Finite mask ``(N, G)``, Cartesian ``(N, G, 2)`` (NaN at infinity) and unit
    directions ``(N, G, 2)`` (for the points at infinity) of homogeneous points."""
    xy, w = local[..., :2], local[..., 2]
    planar = np.hypot(xy[..., 0], xy[..., 1])
    finite = np.abs(w) > AT_INFINITY * planar
    with np.errstate(divide="ignore", invalid="ignore"):
        cartesian = np.where(finite[..., None], xy / w[..., None], np.nan)
        direction = xy / planar[..., None]
    return finite, cartesian, direction


def _euclidean_gaps(local: Array) -> Array:
    """Pairwise Euclidean distances ``(N, pairs)`` in the frame's unit. Two points at
    infinity in one direction are the same point (0); a finite point and a point at
    infinity, or two in different directions, are infinitely far apart."""
    i, j = _pairs(local.shape[-2])
    finite, xy, direction = _split(local)
    fi, fj = finite[:, i], finite[:, j]
    with np.errstate(invalid="ignore"):
        euclid = np.hypot(xy[:, i, 0] - xy[:, j, 0], xy[:, i, 1] - xy[:, j, 1])
        sine = np.abs(direction[:, i, 0] * direction[:, j, 1]
                      - direction[:, i, 1] * direction[:, j, 0])
    out = np.where(fi & fj, euclid, np.inf)
    out = np.where(~fi & ~fj & (sine <= SAME_DIRECTION), 0.0, out)
    undefined = np.isnan(local).any(-1)
    return np.where(undefined[:, i] | undefined[:, j], np.nan, out)


def _sine_gaps(local: Array) -> Array:
    """Pairwise sines of the angle between the points as unit 3-vectors ``(N, pairs)``."""
    i, j = _pairs(local.shape[-2])
    norm = np.linalg.norm(local, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = local / norm
    return np.linalg.norm(np.cross(u[:, i], u[:, j]), axis=-1)


class CentreSet:
    """Distinct centres ``(N, G, 3)`` in a robot's frame of unit ``scale``, with the pairwise
    gaps every measure shares computed once, on first use."""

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
    """

    name: str
    meaning: str
    power: Callable[[int], int]
    at_every_singularity: bool
    note: str
    function: Callable[[CentreSet], Array]

    def __call__(self, centres: CentreSet | Array, scale: float = 1.0) -> Array:
        """The values ``(N,)`` of :class:`CentreSet`, or of centres ``(N, G, 3)`` in a frame
        of unit ``scale``."""
        if not isinstance(centres, CentreSet):
            centres = CentreSet(np.asarray(centres, dtype=np.float64), scale)
        return self.function(centres)

    def unit(self, groups: int, length: str = "length") -> str:
        """The unit of the measure for ``groups`` distinct centres, given the length unit."""
        power = self.power(groups)
        return {0: "1", 1: length, 2: f"{length}²"}[power]

    def label(self, groups: int, length: str = "") -> str:
        """A label for plots: the meaning and the unit."""
        unit = self.unit(groups, length or "length")
        return self.meaning + ("" if unit == "1" else f" ({unit})")


REGISTRY: dict[str, Measure] = {m.name: m for m in (
    Measure(
        "distance", "smallest distance between two distinct centres", lambda g: 1, False,
        "zero at every singularity at a finite point, but it grows without bound as all the "
        "centres run to infinity together (legs turning parallel): it cannot see a "
        "singularity at infinity, and maximising it can drive the robot into one",
        lambda c: _reduce(c.euclidean, np.min) * c.scale),
    Measure(
        "spread", "largest distance between two distinct centres", lambda g: 1, False,
        "zero only where all the centres coincide; like distance, blind to singularities at "
        "infinity",
        lambda c: _reduce(c.euclidean, np.max) * c.scale),
    Measure(
        "content", "content of the centres' convex hull (length for two, area for more)",
        lambda g: 1 if g == 2 else 2, False,
        "with three or more centres it is also zero where they are collinear but apart, and "
        "infinite where one is at infinity",
        _content),
    Measure(
        "projective", "smallest projective distance between two distinct centres",
        lambda g: 0, True,
        "the sine of the angle between the centres as unit homogeneous vectors in the "
        "robot's frame: close to distance / size near the robot, bounded by 1, and zero at "
        "singularities at infinity too; for an actuation-redundant robot it also vanishes "
        "where only some sub-mechanisms' centres meet",
        lambda c: _reduce(c.sine, np.min)),
    Measure(
        "projective_spread", "largest projective distance between two distinct centres",
        lambda g: 0, True,
        "zero exactly where all the centres coincide, at infinity included: the measure for "
        "actuation-redundant robots, whose singularities need every centre to meet",
        lambda c: _reduce(c.sine, np.max)),
)}

DEFAULT_MAXIMISE = "projective"


def measure(name: str) -> Measure:
    """The measure called ``name``.

    Raises
    ------
    UnknownNameError
        If there is none; the message lists them.
    """
    try:
        return REGISTRY[name]
    except KeyError:
        raise UnknownNameError(f"unknown measure {name!r}; the measures are: "
                               f"{', '.join(REGISTRY)}") from None


def markdown_table() -> str:
    """The registry as the Markdown table of the documentation (docs/singularity.md)."""
    rows = ["| measure | meaning | unit | vanishes at every singularity, at infinity too | "
            "where it misleads |", "|---|---|---|---|---|"]
    for m in REGISTRY.values():
        unit = {0: "1", 1: "length"}.get(m.power(3), "area")
        if m.power(2) != m.power(3):
            unit = "length (2 centres), area (more)"
        rows.append(f"| `{m.name}` | {m.meaning} | {unit} | "
                    f"{'yes' if m.at_every_singularity else 'no'} | {m.note} |")
    return "\n".join(rows)


def fit_for_maximising() -> tuple[Measure, ...]:
    """The measures that vanish at every singularity, at infinity included."""
    return tuple(m for m in REGISTRY.values() if m.at_every_singularity)
