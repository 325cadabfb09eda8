"""Velocity analysis: the null space of the velocity constraints of a chain.

It gives the instantaneous mobility (the null space's dimension) and, for a mobility-1 chain,
every instantaneous centre at once: the centre of bodies i and j is where their relative
twist has zero velocity. This is independent of Kennedy closure, so it serves both as its
check and as its fallback.
"""

from __future__ import annotations

import numpy as np

from icrgraph._types import Array
from icrgraph.structure._chain import Chain

__all__ = ["RANK_TOLERANCE", "centres_from_twists", "null_dimension", "null_space", "twist_rank"]


# Singular values below this fraction of the largest count as zero. Coordinates are in a
# frame where the mechanism has size about 1, so this is relative to the mechanism's size.
RANK_TOLERANCE = 1e-9


def null_space(chain: Chain, points: Array, axes: Array) -> tuple[Array, Array]:
    """Find twists spanning the null space of the constraints, and its dimension.

    ``points`` and ``axes`` are ``(N, joints, 2)`` in a frame of size about 1. Returns the
    basis ``(N, 3 * (bodies - 1), 3 * (bodies - 1))`` (right singular vectors, the last
    ``dimension`` of them span the null space) and ``dimension`` ``(N,)``.

    Parameters
    ----------
    chain : Chain
        The chain.
    points, axes : ndarray, shape (N, joints, 2)
        Configurations in a unit frame.

    Returns
    -------
    tuple of ndarray
        The null-space basis of the constraints and its dimension, per configuration.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("fourbar")
    >>> chain = kinematic_chain(m, actuators="free")
    >>> basis, dimension = null_space(chain, m.points[None], m.axes[None])
    >>> dimension.tolist()          # mobility 1
    [1]
    """
    matrix = chain.constraint_matrix(points, axes)
    unknowns = matrix.shape[-1]
    if unknowns == 0:
        return np.zeros((points.shape[0], 0, 0)), np.zeros(points.shape[0], dtype=int)
    if matrix.shape[-2] == 0:
        basis = np.broadcast_to(np.eye(unknowns), (points.shape[0], unknowns, unknowns))
        return basis, np.full(points.shape[0], unknowns)
    _, values, vh = np.linalg.svd(matrix, full_matrices=True)
    return vh, unknowns - _rank(values, points.shape[0])


def null_dimension(chain: Chain, points: Array, axes: Array, *,
                   held: int | None = None) -> Array:
    """Return the dimension ``(N,)`` of the chain's instantaneous motions, without a basis.

    The same rank as :func:`null_space` (singular values alone: for a chain of a thousand links
    a fraction of the cost). With ``held``, the motions that leave that body at rest.

    Parameters
    ----------
    chain : Chain
        The chain.
    points, axes : ndarray, shape (N, joints, 2)
        Configurations in a unit frame.
    held : int, optional
        A body whose twist the motions counted must keep zero.

    Returns
    -------
    ndarray, shape (N,)
        The dimension of the null space of the constraints (with ``held``'s twist).

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("fourbar")
    >>> chain = kinematic_chain(m, actuators="free")
    >>> null_dimension(chain, m.points[None], m.axes[None]).tolist()
    [1]
    >>> null_dimension(chain, m.points[None], m.axes[None], held=1).tolist()   # crank held
    [0]
    """
    matrix = chain.constraint_matrix(points, axes)
    n, unknowns = points.shape[0], matrix.shape[-1]
    if held is not None and held > 0 and unknowns:
        rows = np.zeros((n, 3, unknowns))
        rows[:, [0, 1, 2], [3 * (held - 1), 3 * (held - 1) + 1, 3 * (held - 1) + 2]] = 1.0
        matrix = np.concatenate([matrix, rows], axis=1)
    if unknowns == 0 or matrix.shape[-2] == 0:
        return np.full(n, unknowns)
    values = np.asarray(np.linalg.svd(matrix, compute_uv=False), dtype=np.float64)
    return np.asarray(unknowns - _rank(values, n))


def _rank(values: Array, n: int) -> Array:
    """Return the numerical rank of each row of singular values, relative to the largest."""
    largest = values[..., :1] if values.shape[-1] else np.ones((n, 1))
    rank: Array = (values > RANK_TOLERANCE * np.maximum(largest, 1e-300)).sum(axis=-1)
    return rank


def body_twists(chain: Chain, flat: Array) -> Array:
    """Twists ``(N, bodies, 3)`` from the stacked unknowns ``(N, 3 * (bodies - 1))``."""
    twists = np.zeros((flat.shape[0], len(chain.bodies), 3))
    twists[:, 1:, :] = flat.reshape(flat.shape[0], -1, 3)
    return twists


def centres_from_twists(chain: Chain, twists: Array) -> Array:
    """Compute homogeneous centres ``(N, pairs, 3)`` of every body pair from body twists.

    Parameters
    ----------
    chain : Chain
        The chain.
    twists : ndarray, shape (N, bodies, 3)
        Body twists.

    Returns
    -------
    ndarray, shape (N, pairs, 3)
        Every relative centre, homogeneous.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("fourbar")
    >>> chain = kinematic_chain(m, actuators="free")
    >>> basis, _ = null_space(chain, m.points[None], m.axes[None])
    >>> twists = body_twists(chain, basis[:, -1])            # the null vector
    >>> centres_from_twists(chain, twists).shape             # every body pair
    (1, 6, 3)
    """
    i, j = np.array(chain.body_pairs, dtype=int).reshape(-1, 2).T
    relative = twists[:, j, :] - twists[:, i, :]
    omega, vx, vy = relative[..., 0], relative[..., 1], relative[..., 2]
    return np.stack([-vy, vx, omega], axis=-1)


def twist_rank(chain: Chain, points: Array, axes: Array, body: int, *,
               dimension: Array | None = None) -> Array:
    """Rank ``(N,)`` of the twists that ``body`` can have over all motions of the chain.

    The motions' dimension less that of those which hold the body at rest (the image of the
    null space under the body's twist, by rank–nullity): singular values alone.

    Parameters
    ----------
    chain : Chain
        The chain.
    points, axes : ndarray, shape (N, joints, 2)
        Configurations in a unit frame.
    body : int
        The body.
    dimension : ndarray, shape (N,), optional
        The chain's :func:`null_dimension` at these configurations, where the caller has it
        (for a chain of a thousand links, one singular value decomposition fewer).

    Returns
    -------
    ndarray, shape (N,)
        The rank of that body's twists over the null space.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("fourbar")
    >>> chain = kinematic_chain(m, actuators="free")
    >>> twist_rank(chain, m.points[None], m.axes[None], 1).tolist()   # the crank moves
    [1]
    """
    if body == 0:
        return np.zeros(points.shape[0], dtype=int)
    free = null_dimension(chain, points, axes) if dimension is None else dimension
    return np.asarray(free - null_dimension(chain, points, axes, held=body))
