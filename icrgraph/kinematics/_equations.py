"""A position model's equations: their residual and Jacobian, the tangent, velocities."""

from __future__ import annotations

from functools import cached_property

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._placement import Placement
from icrgraph.kinematics._state import State
from icrgraph.kinematics._variables import Variables
from icrgraph.model._kinds import KINDS

__all__ = ["Equations", "null_basis"]



def null_basis(jac: Array, unknowns: int) -> Array:
    """Return an orthonormal basis of the motions the joint equations ``jac`` leave free.

    Its rank is relative to the largest singular value (``1e-9`` of it): the frame is the
    model's unit frame.

    Parameters
    ----------
    jac : ndarray, shape (m, unknowns)
        The equations' Jacobian at one configuration.
    unknowns : int
        The number of unknowns (the columns, also where there are no equations).

    Returns
    -------
    ndarray, shape (unknowns, r)
        The free directions, one a column.

    Examples
    --------
    >>> null_basis(np.array([[1.0, 0.0]]), 2).ravel().tolist()
    [0.0, 1.0]
    """
    if jac.shape[0] == 0:
        return np.eye(unknowns)
    _, s, vh = np.linalg.svd(jac)
    scale = s[0] if len(s) else 1.0
    rank = int((s > 1e-9 * max(scale, 1e-300)).sum())
    found: Array = vh[rank:].T
    return found


class Equations:
    """The position equations of a model, their Jacobian, the self-motion's tangent, velocities.

    Each joint kind writes its own rows (:meth:`~icrgraph.model.JointKind.equations`).

    Attributes
    ----------
    placement : Placement
        The model's placement.
    variables : Variables
        The model's variables.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> type(model.equations).__name__
    'Equations'
    """

    def __init__(self, placement: Placement, variables: Variables) -> None:
        self.placement = placement
        self.variables = variables

    def local_constraints(self, z: Array, platform: Array) -> tuple[Array, Array]:
        """Return the residual ``(N, m)`` of the position equations and its Jacobian ``(N, m, n)``.

        Each joint kind writes its own rows; in the model's frame.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.

        Returns
        -------
        tuple of ndarray
            The residual and its Jacobian with respect to ``z``.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> z, platform = model.as_batch(model.initial)
        >>> residual, jac = model.equations.local_constraints(z, platform)
        >>> bool(abs(residual).max() < 1e-12), jac.shape[2] == model.unknowns
        (True, True)
        """
        rows: list[Array] = []
        jacs: list[Array] = []
        for j, joint in enumerate(self.placement.mechanism.joints):
            found = KINDS[joint.type].equations(self.placement, j, z, platform)
            if found is not None:
                rows.append(found[0])
                jacs.append(found[1])
        if not rows:
            return np.zeros((len(z), 0)), np.zeros((len(z), 0, self.placement.unknowns))
        return np.concatenate(rows, axis=1), np.concatenate(jacs, axis=1)

    def constraints(self, state: State) -> tuple[Array, Array]:
        """Return the residuals of the joint equations and their Jacobian by ``z``.

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        tuple of ndarray
            The residuals and their Jacobian.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> residual, jacobian = model.constraints(state)
        >>> float(abs(residual).max()), jacobian.shape
        (0.0, (2, 3))
        """
        z, platform = self.placement.as_batch(state)
        residual, jac = self.local_constraints(z, platform)
        return (residual, jac) if state.z.ndim == 2 else (residual[0], jac[0])

    def tangent(self, state: State) -> Array:
        """Return a basis ``(n, r)`` of the self-motion at ``state`` (platform fixed).

        Parameters
        ----------
        state : State
            One configuration.

        Returns
        -------
        ndarray, shape (n, r)
            The self-motion's tangent basis.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.tangent(state).shape
        (3, 1)
        """
        _, jac = self.constraints(state)
        return null_basis(jac, self.placement.unknowns)

    def velocities(self, state: State) -> tuple[Array, Array]:
        """How the joints and slide directions move along the self-motion at ``state``.

        Per unit change of each redundant parameter, at one configuration: the joints
        ``(joints, 2, r)`` and the slide directions.

        Parameters
        ----------
        state : State
            One configuration.

        Returns
        -------
        tuple of ndarray
            The joints' and slide directions' rates, ``(joints, 2, r)`` each.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.velocities(state)[0].shape
        (7, 2, 1)
        """
        placement = self.placement
        basis = self.tangent(state)
        z, platform = placement.as_batch(state)
        rows = np.array([self.variables.local_value(z, platform, p)[1][0] for p in self.redundant])
        if not len(rows):
            shape = (*placement.reference.shape, 0)
            return np.zeros(shape), np.zeros(shape)
        # per unit of the world value of each parameter (a length in file units)
        per_unit = (basis @ np.linalg.inv(rows @ basis)   # (n, r)
                    / self.variables.unit(self.redundant))
        z, platform = placement.as_batch(state)
        jac = np.stack([placement.joint_point(z, platform, j)[1][0]
                        for j in range(len(placement.owner))])       # (joints, 2, n)
        axes = placement.axes(state)
        turning = np.zeros((len(placement.owner), placement.unknowns))
        for j, joint in enumerate(placement.mechanism.joints):
            if KINDS[joint.type].axis:
                _, _, k = placement.pose(z, platform, joint.links[0])
                if k is not None:
                    turning[j, k + 2] = 1.0
        spin = np.stack([-axes[:, 1], axes[:, 0]], axis=-1)     # d(axis)/d(angle)
        axis_rates = spin[:, :, None] * (turning @ per_unit)[:, None, :]
        return placement.scale * (jac @ per_unit), axis_rates

    @cached_property
    def redundant(self) -> tuple[Parameter, ...]:
        """The redundant parameters: named in the file, or else found from the self-motion.

        Named by ``redundant:``, or else the first joint variables, ground joints first, that move
        independently under the self-motion.
        """
        placement = self.placement
        variables = self.variables
        m = placement.mechanism
        basis = self.tangent(placement.initial)
        r = basis.shape[1]
        if m.redundant:
            named = []
            for name in m.redundant:
                match = [p for p in variables.parameters if p.name == name]
                named.append(match[0])
            rows = np.array([variables.local_value(*placement.as_batch(placement.initial), p)[1][0]
                             for p in named]) @ basis
            if len(named) != r or (r and np.linalg.matrix_rank(rows, tol=1e-9) < r):
                raise IcrGraphError(
                    f"{m.name}: the file names redundant parameters {list(m.redundant)}, but "
                    f"the self-motion has {r} freedom(s) and these do not span it; name {r} "
                    "joint(s) or actuated link(s) whose variables change independently")
            return tuple(named)
        chosen: list[Parameter] = []
        taken: list[Array] = []
        for parameter in variables.parameters:
            if len(chosen) == r:
                break
            initial = placement.as_batch(placement.initial)
            row = variables.local_value(*initial, parameter)[1][0] @ basis
            trial = np.array([*taken, row])
            if np.linalg.matrix_rank(trial, tol=1e-7 * max(1.0, np.abs(trial).max())) > len(taken):
                chosen.append(parameter)
                taken.append(row)
        return tuple(chosen)
