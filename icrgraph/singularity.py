"""Geometric distance to singularity (Baron, Philippides & Rojas 2018, sections 2 and 3).

Each mobility-1 sub-mechanism of a robot has a centre ICR(ground, platform). At a forward
kinematic singularity they all coincide, so how far apart they are measures how far the robot
is from one, in units of length. Sub-mechanisms that always share their centre (for the
paper's robot, those without 5, without 6 and without 2, 5, 6 all give S) are grouped: the
measures are taken over the distinct centres.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import IcrGraphError
from .geometry import Frame, canonical, convex_hull, projective_distance
from .icr import ICRPlan, icr_plan
from .model import Mechanism
from .topology import SubMechanism, submechanisms

__all__ = ["Measures", "SingularityModel", "pairwise_distance", "simplex_content"]

Array = npt.NDArray[np.float64]


def pairwise_distance(a: Array, b: Array) -> Array:
    """Euclidean distance of canonical homogeneous points; two points at infinity in the
    same direction are the same point (distance 0), otherwise a point at infinity is
    infinitely far."""
    a, b = canonical(a), canonical(b)
    finite_a, finite_b = a[..., 2] != 0, b[..., 2] != 0
    both = finite_a & finite_b
    euclid = np.hypot(a[..., 0] - b[..., 0], a[..., 1] - b[..., 1])
    same_direction = np.abs(a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]) <= 1e-9
    neither = ~finite_a & ~finite_b
    out = np.where(both, euclid, np.inf)
    out = np.where(neither & same_direction, 0.0, out)
    return np.where(np.isnan(a).any(-1) | np.isnan(b).any(-1), np.nan, out)


def simplex_content(points: Array) -> Array:
    """Content of the simplex of ``(..., k, 3)`` homogeneous points: the length for two,
    the area for three; for more, the area of their convex hull (a plane holds no
    higher simplex). Infinite where a point is at infinity, unless all coincide there."""
    points = canonical(points)
    k = points.shape[-2]
    if k < 2:
        return np.zeros(points.shape[:-2])
    if k == 2:
        return pairwise_distance(points[..., 0, :], points[..., 1, :])
    xy = points[..., :2]
    finite = (points[..., 2] != 0).all(axis=-1)
    if k == 3:
        u, v = xy[..., 1, :] - xy[..., 0, :], xy[..., 2, :] - xy[..., 0, :]
        area = 0.5 * np.abs(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])
    else:
        area = _hull_area(xy)
    together = np.ones(points.shape[:-2], dtype=bool)
    for i in range(1, k):
        together &= pairwise_distance(points[..., 0, :], points[..., i, :]) == 0
    return np.where(finite, area, np.where(together, 0.0, np.inf))


def _hull_area(xy: Array) -> Array:
    flat = xy.reshape(-1, xy.shape[-2], 2)
    out = np.empty(flat.shape[0])
    for n, pts in enumerate(flat):   # k > 3 is rare; the hull of a handful of points
        if not np.isfinite(pts).all():
            out[n] = np.inf
            continue
        xs, ys = convex_hull(pts).T
        out[n] = 0.5 * abs(float(xs @ np.roll(ys, -1) - ys @ np.roll(xs, -1)))
    return out.reshape(xy.shape[:-2])


@dataclass(frozen=True)
class Measures:
    """Singularity measures of one configuration or a batch (leading axes).

    ``centres`` ``(..., groups, 3)``: one homogeneous ICR(ground, platform) per distinct
    centre. ``distance``: the smallest distance between two of them (a length; zero at a
    singularity); ``spread``: the largest; ``content``: the simplex content (length for two
    centres, area for three); ``projective``: the smallest distance as the sine of the angle
    between unit homogeneous vectors in a frame centred on the robot's joints (in its file
    configuration) and scaled to their size, bounded by 1 and meaningful near infinity;
    ``relative``: ``distance`` over ``length``.
    """

    centres: Array
    distance: Array
    spread: Array
    content: Array
    length: float
    frame: tuple[Array, float]

    @property
    def relative(self) -> Array:
        return self.distance / self.length

    @cached_property
    def projective(self) -> Array:
        centre, scale = self.frame
        h = canonical(self.centres)
        w = h[..., 2]
        local = np.stack([(h[..., 0] - centre[0] * w) / scale,
                          (h[..., 1] - centre[1] * w) / scale, w], axis=-1)
        groups = h.shape[-2]
        gaps = [projective_distance(local[..., i, :], local[..., j, :])
                for i, j in itertools.combinations(range(groups), 2)]
        return np.min(gaps, axis=0)

    def __getitem__(self, index: Any) -> Measures:
        return Measures(self.centres[index], self.distance[index], self.spread[index],
                        self.content[index], self.length, self.frame)


@dataclass(frozen=True)
class SingularityModel:
    """The mobility-1 sub-mechanisms of a robot, their closure plans, and which of them
    share their platform centre. Built once from the topology; evaluated on any
    configuration or batch."""

    mechanism: Mechanism
    submechanisms: tuple[SubMechanism, ...]
    plans: tuple[ICRPlan, ...]
    groups: tuple[tuple[int, ...], ...]

    @classmethod
    def build(cls, mechanism: Mechanism, *, max_removed: int | None = None) -> SingularityModel:
        """Plans for every mobility-1 sub-mechanism, grouped by shared centre.

        Two sub-mechanisms are grouped when their centres coincide at the mechanism's
        configuration and at a few random displacements of it: a property of the topology
        (such as two sub-mechanisms that keep the same two legs), not a coincidence.
        """
        if mechanism.platform is None:
            raise IcrGraphError(f"{mechanism.name} names no platform: singularity measures "
                                "compare the platform's centres (add platform: LINK)")
        subs = submechanisms(mechanism, max_removed=max_removed)
        if len(subs) < 2:
            raise IcrGraphError(
                f"{mechanism.name} has {len(subs)} mobility-1 sub-mechanism(s); the geometric "
                "distance to singularity compares the platform centres of at least two")
        plans = tuple(icr_plan(mechanism, without=s.removed, actuators="locked") for s in subs)
        rng = np.random.default_rng(20180625)
        base = mechanism.points
        trials = np.concatenate([
            base[None],
            base + rng.uniform(-1, 1, (3, *base.shape)) * 0.1 * mechanism.size,
        ])
        centres = np.stack([_platform_centre(p, trials) for p in plans], axis=1)
        frame = Frame(trials)
        groups: list[list[int]] = []
        for s in range(len(subs)):
            for group in groups:
                gap = projective_distance(frame.to_local_homogeneous(centres[:, group[0]]),
                                          frame.to_local_homogeneous(centres[:, s]))
                if (gap < 1e-9).all():
                    group.append(s)
                    break
            else:
                groups.append([s])
        return cls(mechanism, subs, plans, tuple(tuple(g) for g in groups))

    def centres(self, points: npt.ArrayLike | None = None,
                axes: npt.ArrayLike | None = None) -> Array:
        """ICR(ground, platform) of every sub-mechanism, ``(..., submechanisms, 3)``."""
        single, batch, axes_batch = self.mechanism.batch(points, axes)
        out = np.stack([_platform_centre(p, batch, axes_batch) for p in self.plans], axis=1)
        return out[0] if single else out

    def group_label(self, group: int) -> str:
        return " = ".join(self.submechanisms[s].label for s in self.groups[group])

    def measures(self, points: npt.ArrayLike | None = None,
                 axes: npt.ArrayLike | None = None, *,
                 length: float | None = None, fast: bool | None = None) -> Measures:
        """The measures over the distinct centres, for one configuration or a batch.

        Batches of 256 or more go through the compiled fast path (:mod:`icrgraph.kernel`)
        unless ``fast=False``; the configurations it flags (degenerate steps, centres at
        infinity) are redone by the general path, so both give the same results.
        """
        single, batch, axes_batch = self.mechanism.batch(points, axes)
        use_fast = (len(batch) >= 256 if fast is None else fast) and self.kernel is not None
        length = self.mechanism.size if length is None else float(length)
        result = (self._fast if use_fast else self._general)(batch, axes_batch, length)
        return result[0] if single else result

    @cached_property
    def frame(self) -> tuple[Array, float]:
        """Centre and scale of the mechanism's joints in its own configuration."""
        points = self.mechanism.points
        centre = points.mean(axis=0)
        return centre, float(np.sqrt(((points - centre) ** 2).sum(-1).mean())) or 1.0

    def _general(self, batch: Array, axes: Array, length: float) -> Measures:
        distinct = np.stack([_platform_centre(self.plans[g[0]], batch, axes)
                             for g in self.groups], axis=1)
        gaps = np.stack([pairwise_distance(distinct[:, i], distinct[:, j])
                         for i, j in self.pairs], axis=-1)
        return Measures(distinct, gaps.min(axis=-1), gaps.max(axis=-1),
                        simplex_content(distinct), length, self.frame)

    @cached_property
    def kernel(self) -> Any:
        """The compiled centres and measures (None where a plan cannot compile)."""
        from .kernel import MeasureKernel

        m = self.mechanism
        try:
            return MeasureKernel([self.plans[g[0]] for g in self.groups], m.ground, m.platform)
        except ValueError:
            return None

    def _fast(self, batch: Array, axes: Array, length: float) -> Measures:
        centres, smallest, largest, content, redo = self.kernel(batch, axes)
        result = Measures(centres, smallest, largest, content, length, self.frame)
        if redo.any():
            rows = np.flatnonzero(redo)
            slow = self._general(batch[rows], axes[rows], length)
            for name in ("centres", "distance", "spread", "content"):
                getattr(result, name)[rows] = getattr(slow, name)
        return result

    @cached_property
    def pairs(self) -> tuple[tuple[int, int], ...]:
        return tuple(itertools.combinations(range(len(self.groups)), 2))


def _platform_centre(plan: ICRPlan, points: Array, axes: npt.ArrayLike | None = None) -> Array:
    m = plan.chain.mechanism
    return plan.centre(m.ground, m.platform, points, axes)
