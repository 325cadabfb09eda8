"""The state of a position model and the joint variables it is read in.

A :class:`State` holds the unknowns (every moving body's pose, in the mechanism's frame) and the
held body's pose, for one configuration or a batch; a :class:`Parameter` is a joint variable (an
angle, a slide, an actuated length) that a state is read in or driven by.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import ArgumentError, ArgumentTypeError
from icrgraph.model._kinds import KINDS
from icrgraph.model._parts import Joint, Link

__all__ = ["MAX_STEPS", "PLACE_COMPILED_AT", "Parameter", "State", "newton_step"]



# The longest continuation followed (in steps of at most 5 degrees, or 5% of the size).
MAX_STEPS = 2000


@dataclass(frozen=True)
class Parameter:
    """A joint variable: an R joint's angle, a P joint's slide, or an actuated link's length.

    ``kind`` is ``"angle"`` (radians), ``"slide"`` or ``"length"``; ``name`` is the joint's
    (or the link's) name.

    Examples
    --------
    >>> import icrgraph
    >>> icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr")).parameter("P3").angular
    True
    """

    name: str
    kind: Literal["angle", "slide", "length"]

    @classmethod
    def of(cls, part: Joint | Link) -> Parameter:
        """Return the variable of an actuated link (its length) or of a joint.

        Parameters
        ----------
        part : Joint or Link
            A joint with a variable (an R joint's angle, a P joint's slide), or a link (an
            actuated length).

        Returns
        -------
        Parameter
            Its variable.

        Raises
        ------
        ArgumentError
            If the joint is of a kind without a single variable (a slot, a cam, a gear).

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("baron2018-rpr")
        >>> Parameter.of(m.joint("P3")), Parameter.of(m.link("5"))
        (Parameter(name='P3', kind='angle'), Parameter(name='5', kind='length'))
        """
        if isinstance(part, Link):
            return cls(part.name, "length")
        variable = KINDS[part.type].variable
        if variable is None:
            raise ArgumentError(f"joint {part.name!r} is a {KINDS[part.type].title}, which has "
                                "no single variable")
        return cls(part.name, variable)

    @property
    def angular(self) -> bool:
        """Whether the parameter is an angle (radians inside, degrees at the edges)."""
        return self.kind == "angle"

    def format(self, value: float) -> str:
        """Return the value as the command line prints it (degrees for an angle).

        Parameters
        ----------
        value : float
            Its value (radians for an angle).

        Returns
        -------
        str
            As the command line prints it.

        Examples
        --------
        >>> import icrgraph
        >>> import math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> model.parameter("P3").format(math.radians(140))
        '140 deg'
        """
        if self.angular:
            return f"{math.degrees(value):.6g} deg"
        return f"{value:.6g}"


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
