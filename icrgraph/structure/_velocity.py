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

__all__ = ["RANK_TOLERANCE", "centres_from_twists", "null_space", "twist_rank"]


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
    largest = values[..., :1] if values.shape[-1] else np.ones((points.shape[0], 1))
    rank = (values > RANK_TOLERANCE * np.maximum(largest, 1e-300)).sum(axis=-1)
    return vh, unknowns - rank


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
               space: tuple[Array, Array] | None = None) -> Array:
    """Rank ``(N,)`` of the twists that ``body`` can have over all motions of the chain.

    Parameters
    ----------
    chain : Chain
        The chain.
    points, axes : ndarray, shape (N, joints, 2)
        Configurations in a unit frame.
    body : int
        The body.
    space : tuple of ndarray, optional
        The chain's :func:`null_space` at these configurations, where the caller has it (one
        SVD of the constraints, the whole cost for a large chain, not two).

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
    vh, dimension = null_space(chain, points, axes) if space is None else space
    ranks = np.zeros(points.shape[0], dtype=int)
    if body == 0 or vh.shape[-1] == 0:
        return ranks
    for n in range(points.shape[0]):
        if dimension[n] == 0:   # a structure: no motion at all
            continue
        basis = vh[n, vh.shape[-1] - dimension[n] :, :]
        twists = body_twists(chain, basis)[:, body, :]
        if twists.size:
            values = np.linalg.svd(twists, compute_uv=False)
            ranks[n] = int((values > RANK_TOLERANCE * max(values[0], 1e-300)).sum())
    return ranks
