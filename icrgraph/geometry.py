"""Projective plane geometry on batches: a point is a homogeneous 3-vector, ``w = 0`` at infinity.

The line through two points and the meet of two lines are both cross products, so parallel
lines, vertical lines and points at infinity need no special case. Every function works on
arrays whose last axis holds the three coordinates.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from icrgraph._types import Array

__all__ = [
    "AT_INFINITY",
    "Frame",
    "canonical",
    "cartesian",
    "convex_hull",
    "join",
    "meet",
    "projective_distance",
    "unit",
    "wrap",
]


# A point whose w is below this fraction of its (x, y), in a frame where the mechanism has
# size about 1, is farther than 1e12 mechanism sizes: it is reported at infinity.
AT_INFINITY = 1e-12


def join(p: Array, q: Array) -> Array:
    """Return the line through points ``p`` and ``q`` (also: the meet of two lines).

    Parameters
    ----------
    p, q : array_like, shape (..., 3)
        Homogeneous points (or lines), ``w = 0`` at infinity.

    Returns
    -------
    ndarray, shape (..., 3)
        Their cross product: the line (or the meet), not normalised.

    Examples
    --------
    >>> join([0, 0, 1], [1, 1, 1])                   # the line y = x
    array([-1,  1,  0])
    >>> join([1, -1, 0], [0, 1, 0])                  # x = y meets x = 0 at the origin
    array([0, 0, 1])
    """
    # Written out: np.cross costs ~20 us of axis handling a call, the general path's
    # Kennedy steps make thousands of calls, and the products are the same.
    p, q = np.asarray(p), np.asarray(q)
    return np.stack([p[..., 1] * q[..., 2] - p[..., 2] * q[..., 1],
                     p[..., 2] * q[..., 0] - p[..., 0] * q[..., 2],
                     p[..., 0] * q[..., 1] - p[..., 1] * q[..., 0]], axis=-1)


meet = join


def wrap(angle: Any) -> Any:
    """Wrap an angle, or an array of them, into [-π, π).

    Parameters
    ----------
    angle : float or array_like
        Radians.

    Returns
    -------
    float or ndarray
        The same angle, wrapped.

    Examples
    --------
    >>> round(wrap(3 * math.pi / 2), 6)
    -1.570796
    """
    return (angle + math.pi) % (2 * math.pi) - math.pi


def unit(v: Array) -> tuple[Array, Array]:
    """``v`` scaled to unit length along the last axis, and the lengths (zero stays zero).

    Parameters
    ----------
    v : array_like, shape (..., k)
        Vectors.

    Returns
    -------
    tuple of ndarray
        The unit vectors (zero stays zero) and the lengths.

    Examples
    --------
    >>> unit(np.array([[3.0, 4.0], [0.0, 0.0]]))
    (array([[0.6, 0.8],
           [0. , 0. ]]), array([5., 0.]))
    """
    norm = np.sqrt(np.einsum("...i,...i->...", v, v))
    safe = np.where(norm > 0, norm, 1.0)
    return v / safe[..., None], norm


def canonical(h: Array) -> Array:
    """Scale homogeneous points to their canonical form.

    Finite points as ``(x, y, 1)``; points at infinity as a unit direction ``(dx, dy, 0)`` pointing
    to the right (or up, when vertical). Zero vectors become NaN.

    Parameters
    ----------
    h : array_like, shape (..., 3)
        Homogeneous points.

    Returns
    -------
    ndarray, shape (..., 3)
        The same points, canonical.

    Examples
    --------
    >>> canonical([2.0, 4.0, 2.0])
    array([1., 2., 1.])
    >>> canonical([0.0, -3.0, 0.0])                  # vertical: pointing up
    array([0., 1., 0.])
    """
    h = np.asarray(h, dtype=np.float64)
    planar = np.hypot(h[..., 0], h[..., 1])
    infinite = np.abs(h[..., 2]) <= AT_INFINITY * planar
    out = np.empty(h.shape, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        finite = h / h[..., 2:3]
        direction = h / planar[..., None]
    # Rounding leaves a vertical direction with dx = +-1e-17: treat such dx as zero.
    level = np.abs(direction[..., 0]) <= AT_INFINITY
    flip = np.where(level, direction[..., 1] < 0, direction[..., 0] < 0)
    direction = np.where(flip[..., None], -direction, direction) + 0.0   # no -0
    direction[..., 2] = 0.0
    out[...] = np.where(infinite[..., None], direction, finite)
    undefined = (planar == 0) & (h[..., 2] == 0)
    out[undefined] = np.nan
    return out


def cartesian(h: Array) -> Array:
    """Return ``(x, y)`` of homogeneous points; NaN for points at infinity.

    Points at infinity are those with ``w = 0`` exactly: the points are expected canonical, already
    decided finite or not in their frame.

    Parameters
    ----------
    h : array_like, shape (..., 3)
        Homogeneous points.

    Returns
    -------
    ndarray, shape (..., 2)
        X, y (NaN for points at infinity).

    Examples
    --------
    >>> cartesian([[2.0, 4.0, 2.0], [1.0, 0.0, 0.0]])
    array([[ 1.,  2.],
           [nan, nan]])
    """
    h = np.asarray(h, dtype=np.float64)
    w = h[..., 2:3]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(w != 0, h[..., :2] / w, np.nan)


def convex_hull(points: Array) -> Array:
    """Return the convex hull of a few 2-D points, counter-clockwise (monotone chain).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        Points.

    Returns
    -------
    ndarray, shape (m, 2)
        The hull's corners, counter-clockwise.

    Examples
    --------
    >>> convex_hull(np.array([[0, 0], [2, 0], [1, 1], [0, 2], [2, 2]], dtype=float))
    array([[0., 0.],
           [2., 0.],
           [2., 2.],
           [0., 2.]])
    """
    order = sorted(map(tuple, np.asarray(points, dtype=np.float64)))
    if len(order) < 3:
        return np.array(order).reshape(-1, 2)
    hull: list[tuple[float, float]] = []
    for sweep in (order, order[::-1]):
        start = len(hull)
        for p in sweep:
            while len(hull) - start >= 2 and (
                (hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])) <= 0:
                hull.pop()
            hull.append(p)
        hull.pop()
    return np.array(hull)


def projective_distance(p: Array, q: Array) -> Array:
    """Sine of the angle between two homogeneous points as unit 3-vectors.

    For points in a frame where the mechanism has size about 1 this is close to their
    distance near the mechanism, and compares points at infinity by their direction.

    Parameters
    ----------
    p, q : array_like, shape (..., 3)
        Homogeneous points.

    Returns
    -------
    ndarray, shape (...)
        The sine of the angle between them as unit 3-vectors, in [0, 1].

    Examples
    --------
    >>> float(projective_distance([0.0, 0.0, 1.0], [1.0, 0.0, 1.0]).round(6))
    0.707107
    """
    pu, _ = unit(p)
    qu, _ = unit(q)
    return np.linalg.norm(np.cross(pu, qu), axis=-1)


class Frame:
    """A similarity that maps a batch of mechanisms to size about 1 around the origin.

    Working in this frame makes every tolerance relative to the mechanism's size. ``points``
    has shape ``(N, joints, 2)``: one frame per configuration, centred on its joints and
    scaled by their root-mean-square distance from that centre. A frame built from one
    configuration ``(1, joints, 2)`` applies to a whole batch (:meth:`of`).

    Parameters
    ----------
    points : ndarray, shape (N, joints, 2)
        The configurations.

    Attributes
    ----------
    centre : ndarray, shape (N, 2)
        Each configuration's centroid.
    scale : ndarray, shape (N,)
        Its joints' root-mean-square distance from it (1 where they coincide).

    Examples
    --------
    >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])
    >>> frame.centre, frame.scale
    (array([[1., 0.]]), array([1.]))
    >>> frame.to_local(np.array([[[0.0, 0.0], [2.0, 0.0]]]))
    array([[[-1.,  0.],
            [ 1.,  0.]]])
    """

    def __init__(self, points: Array) -> None:
        self.centre = points.mean(axis=1)
        offsets = points - self.centre[:, None, :]
        # The root-mean-square distance, scaled first so that it neither overflows at 1e300
        # nor underflows at 1e-300.
        largest = np.abs(offsets).max(axis=(1, 2)) if offsets.size else np.zeros(len(points))
        safe = np.where(largest > 0, largest, 1.0)
        spread = safe * np.sqrt(((offsets / safe[:, None, None]) ** 2).sum(axis=-1).mean(axis=1))
        self.scale = np.where((largest > 0) & np.isfinite(spread), spread, 1.0)

    @classmethod
    def of(cls, points: Array) -> Frame:
        """One frame, from one configuration ``(joints, 2)``, for any batch.

        Parameters
        ----------
        points : array_like, shape (joints, 2)
            One configuration.

        Returns
        -------
        Frame
            Its frame, for any batch.

        Examples
        --------
        >>> import numpy as np
        >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])        # centre (1, 0), scale 1
        >>> frame.centre, frame.scale
        (array([[1., 0.]]), array([1.]))
        """
        return cls(np.asarray(points, dtype=np.float64)[None])

    def to_local(self, points: Array) -> Array:
        """Carry points ``(N, joints, 2)`` into this frame.

        Parameters
        ----------
        points : ndarray, shape (N, joints, 2)
            Points.

        Returns
        -------
        ndarray, shape (N, joints, 2)
            The points in the frame.

        Examples
        --------
        >>> import numpy as np
        >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])        # centre (1, 0), scale 1
        >>> frame.to_local(np.array([[[2.0, 0.0]]]))
        array([[[1., 0.]]])
        """
        return (points - self.centre[:, None, :]) / self.scale[:, None, None]

    def _shaped(self, h: Array) -> tuple[Array, Array, Array]:
        """Scale and centre shaped to broadcast against ``h`` ``(N, ..., 3)``."""
        shape = (len(self.scale),) + (1,) * (h.ndim - 2)
        return (self.scale.reshape(shape), self.centre[:, 0].reshape(shape),
                self.centre[:, 1].reshape(shape))

    def to_local_homogeneous(self, h: Array) -> Array:
        """Carry homogeneous points ``(N, ..., 3)`` from world coordinates into this frame.

        Parameters
        ----------
        h : ndarray, shape (N, ..., 3)
            Homogeneous world points.

        Returns
        -------
        ndarray
            The points in the frame.

        Examples
        --------
        >>> import numpy as np
        >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])        # centre (1, 0), scale 1
        >>> frame.to_local_homogeneous(np.array([[[2.0, 0.0, 1.0]]]))
        array([[[1., 0., 1.]]])
        """
        scale, cx, cy = self._shaped(h)
        w = h[..., 2]
        return np.stack([(h[..., 0] - cx * w) / scale, (h[..., 1] - cy * w) / scale, w],
                        axis=-1)

    def canonical_world(self, h: Array) -> Array:
        """Carry homogeneous points ``(N, ..., 3)`` of this frame to canonical world points.

        Each ``(x, y, 1)`` or a unit direction ``(dx, dy, 0)``.

        Whether a point is at infinity is decided here, in the frame, where the mechanism has
        size about 1: the test does not depend on the mechanism's scale or position.

        Parameters
        ----------
        h : ndarray, shape (N, ..., 3)
            Homogeneous points of the frame.

        Returns
        -------
        ndarray
            Canonical world points.

        Examples
        --------
        >>> import numpy as np
        >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])        # centre (1, 0), scale 1
        >>> frame.canonical_world(np.array([[[1.0, 0.0, 1.0]]]))
        array([[[2., 0., 1.]]])
        """
        local = canonical(h)     # the infinity test, in the frame
        scale, cx, cy = self._shaped(local)
        finite = local[..., 2] != 0
        out = local.copy()
        out[..., 0] = np.where(finite, scale * local[..., 0] + cx, local[..., 0])
        out[..., 1] = np.where(finite, scale * local[..., 1] + cy, local[..., 1])
        return out

    def to_world(self, h: Array) -> Array:
        """Carry homogeneous points ``(N, ..., 3)`` from this frame back to world coordinates.

        Parameters
        ----------
        h : ndarray, shape (N, ..., 3)
            Homogeneous points of the frame.

        Returns
        -------
        ndarray
            The same points in world coordinates.

        Examples
        --------
        >>> import numpy as np
        >>> frame = Frame.of([[0.0, 0.0], [2.0, 0.0]])        # centre (1, 0), scale 1
        >>> frame.to_world(np.array([[[1.0, 0.0, 1.0]]]))
        array([[[2., 0., 1.]]])
        """
        scale, cx, cy = self._shaped(h)
        w = h[..., 2]
        return np.stack([scale * h[..., 0] + cx * w, scale * h[..., 1] + cy * w, w], axis=-1)
