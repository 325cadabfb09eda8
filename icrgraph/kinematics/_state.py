"""The state of a position model and the joint variables it is read in.

A :class:`State` holds the unknowns (every moving body's pose, in the mechanism's frame) and the
held body's pose, for one configuration or a batch (the joint variables it is read in or driven by
are in :mod:`icrgraph.kinematics._parameters`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import ArgumentTypeError

__all__ = ["MAX_STEPS", "PLACE_COMPILED_AT", "State", "newton_step"]



# The longest continuation followed (in steps of at most 5 degrees, or 5% of the size).
MAX_STEPS = 2000


@dataclass(frozen=True)
class State:
    """Where every body is: the unknowns ``z`` and the platform's pose ``(tx, ty, θ)``.

    Both are relative to the model's reference configuration.

    Examples
    --------
    >>> import icrgraph
    >>> state = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr")).initial
    >>> state.batched, state.z.shape
    (False, (3,))
    """

    z: Array
    platform: Array

    @property
    def batched(self) -> bool:
        """Whether this holds a batch ``(N, ...)`` rather than one configuration."""
        return self.z.ndim == 2

    def __len__(self) -> int:
        return len(self.z) if self.batched else 1

    def __getitem__(self, index: Any) -> State:
        """One configuration (an integer) or a sub-batch (a slice, mask or index array)."""
        if not self.batched:
            raise ArgumentTypeError("a single State cannot be indexed")
        return State(self.z[index], self.platform[index])

    @classmethod
    def stack(cls, states: Sequence[State]) -> State:
        """One batch from single states.

        Parameters
        ----------
        states : sequence of State
            Single configurations.

        Examples
        --------
        >>> import icrgraph
        >>> state = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr")).initial
        >>> State.stack([state, state]).z.shape
        (2, 3)
        """
        return cls(np.stack([s.z for s in states]), np.stack([s.platform for s in states]))


#: Batches of states at least this large are placed by the compiled kernel (where loaded).
PLACE_COMPILED_AT = 4096


def rotate(theta: float, p: Array) -> Array:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def newton_step(jac: npt.ArrayLike, residual: npt.ArrayLike) -> Array:
    """Return the Newton steps ``-pinv(J) r`` of a batch of systems.

    A square system is solved directly. A system with more unknowns than equations takes the
    least-norm step and one with more equations the least-squares step, by the normal
    equations (a tenth of the batched SVD's time); the rows where those lost the step, as they
    do where J is ill-conditioned (its condition squared), are redone by the SVD, as is a
    batch where any matrix is singular.

    Parameters
    ----------
    jac : array_like, shape (N, equations, unknowns)
        The Jacobians.
    residual : array_like, shape (N, equations)
        The residuals.

    Returns
    -------
    ndarray, shape (N, unknowns)
        The steps, ``-pinv(J) r`` to rounding.

    Examples
    --------
    >>> newton_step([[[1.0, 1.0]]], [[2.0]])          # one equation, two unknowns
    array([[-1., -1.]])
    """
    jac = np.asarray(jac, dtype=np.float64)
    residual = np.asarray(residual, dtype=np.float64)
    k, n = jac.shape[1:]
    column = residual[..., None]
    try:
        with np.errstate(all="ignore"):
            if k == n:
                return np.linalg.solve(jac, -column)[..., 0]
            jt = jac.transpose(0, 2, 1)
            if k < n:
                step = -(jt @ np.linalg.solve(jac @ jt, column))[..., 0]
                miss = np.linalg.norm((jac @ step[..., None] + column)[..., 0], axis=-1)
                scale = np.linalg.norm(residual, axis=-1)
            else:
                step = -np.linalg.solve(jt @ jac, jt @ column)[..., 0]
                miss = np.linalg.norm((jt @ (jac @ step[..., None] + column))[..., 0], axis=-1)
                scale = np.linalg.norm((jt @ column)[..., 0], axis=-1)
    except np.linalg.LinAlgError:
        return -(np.linalg.pinv(jac) @ column)[..., 0]
    redo = ~(miss <= 1e-8 * scale) | ~np.isfinite(step).all(axis=-1)
    if redo.any():
        step[redo] = -(np.linalg.pinv(jac[redo]) @ column[redo])[..., 0]
    return step
