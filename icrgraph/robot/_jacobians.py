"""A robot's Jacobians: its locked constraint matrix, the singularity function, the indices."""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.geometry import Frame
from icrgraph.kinematics._jacobian import direct_tables
from icrgraph.kinematics._legs import Leg, leg_distances, legs
from icrgraph.kinematics._state import State
from icrgraph.robot._core import RobotCore
from icrgraph.structure._chain import Chain

__all__ = ["Jacobians"]



class Jacobians:
    """A robot's Jacobians: the locked constraint matrix, the singularity function, the indices.

    Attributes
    ----------
    robot : RobotCore
        The robot (its data).

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> type(robot.jacobians).__name__
    'Jacobians'
    """

    def __init__(self, robot: RobotCore) -> None:
        self.robot = robot
        self._tables: dict[float, Any] = {}
        # the last configuration's direct Jacobian: an analysis asks twice, for J and the motion
        self._last_direct: tuple[tuple[bytes, bytes], Any] | None = None

    @property
    def free_chain(self) -> Chain:
        """The robot's kinematic chain with its actuators free (its topology's)."""
        return self.robot.structure.free

    @cached_property
    def legs(self) -> tuple[Leg, ...]:
        """The robot's legs, its platform and redundant parameters held (found once)."""
        return legs(self.robot.mechanism, self.robot.redundant, chain=self.free_chain)

    def leg_distances(self, points: npt.ArrayLike | None = None,
                      axes: npt.ArrayLike | None = None) -> Array:
        """Return each leg's distance from its inverse-kinematic singularity ``(..., legs)``.

        See :func:`~icrgraph.kinematics.leg_distances`, with the chain and legs held here.

        Parameters
        ----------
        points, axes : array_like, optional
            Joint positions and slide directions, one configuration or a batch (default: the
            robot's file).

        Returns
        -------
        ndarray, shape (..., legs)
            The distances, in the file's units; NaN for a leg with no geometric distance.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("3rrr"))
        >>> bool((robot.leg_distances() > 0).all())
        True
        """
        return leg_distances(self.robot.mechanism, self.robot.redundant, points, axes,
                             chain=self.free_chain, found=self.legs)

    def direct_tables(self, length: float = 1.0) -> tuple[Any, ...] | None:
        """Return the tables of the compiled direct Jacobian (written once for each length).

        Parameters
        ----------
        length : float
            The characteristic length of the angular entries.

        Returns
        -------
        tuple or None
            See :func:`~icrgraph.kinematics._jacobian.direct_tables`.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.jacobians.direct_tables() is robot.jacobians.direct_tables()
        True
        """
        if length not in self._tables:
            self._tables[length] = direct_tables(self.robot.mechanism, self.robot.redundant,
                                                 float(length), self.free_chain)
        return self._tables[length]

    @cached_property
    def joint_bodies(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """For each joint, a body of the free chain its point is fixed in, and its axis's guide.

        The guide is the body its axis turns with (the ground for a joint with no axis).
        """
        robot = self.robot
        chain = self.free_chain
        point = np.zeros(len(robot.mechanism.joints), dtype=np.intp)
        guide = np.zeros(len(robot.mechanism.joints), dtype=np.intp)
        for pair in chain.pairs:
            if pair.axis_joint is not None:   # a slide's point is the slider's, a slot's pin too
                point[pair.axis_joint], guide[pair.axis_joint] = pair.bodies[1], pair.bodies[0]
            elif pair.point is not None:
                point[pair.point] = pair.bodies[0]
        return point, guide

    @cached_property
    def mechanism_frame(self) -> tuple[float, float, float]:
        frame = Frame.of(self.robot.mechanism.points)
        return float(frame.centre[0, 0]), float(frame.centre[0, 1]), float(frame.scale[0])

    def direct_twists(self, points: Array, axes: Array) -> tuple[Array, Array] | None:
        """Return the compiled direct Jacobian and its twists at one configuration.

        See :func:`~icrgraph.kinematics._jacobian.direct_twists`, with L = 1. The last one is kept
        (an analysis asks twice: for J and for the self-motion).

        Parameters
        ----------
        points, axes : ndarray, shape (joints, 2)
            The configuration (world frame).

        Returns
        -------
        tuple of ndarray or None
            The direct Jacobian and the bodies' twists; None where the compiled kernel does
            not run (numba missing, or the numpy backend chosen).

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("baron2018-rpr")
        >>> found = icrgraph.Robot.of(m).jacobians.direct_twists(m.points, m.axes)
        >>> found is None or len(found) == 2
        True
        """
        from icrgraph.backend._launch import DIRECT, choose
        from icrgraph.kinematics._jacobian import direct_twists

        if choose("auto", 1, DIRECT) != "numba":
            return None
        key = (points.tobytes(), axes.tobytes())
        last = self._last_direct
        if last is not None and last[0] == key:
            return last[1]
        robot = self.robot
        found = direct_twists(robot.mechanism, points[None], axes[None], tuple(robot.redundant),
                              chain=self.free_chain, tables=self.direct_tables())
        self._last_direct = (key, found)
        return found

    @property
    def locked_chain(self) -> Any:
        """The kinematic chain of the robot with its actuators locked.

        Rigid when it is not at a singularity: the chain of :meth:`singularity_function`.
        """
        return self.robot.structure.locked

    def locked_matrix(self, points: Array, axes: Array) -> Array:
        """Return the constraint matrix of the locked chain, in the robot's frame.

        Parameters
        ----------
        points, axes : ndarray, shape (..., joints, 2)
            Configurations (world frame).

        Returns
        -------
        ndarray
            The rows of the velocity constraints on the bodies' twists.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("baron2018-rpr")
        >>> a = icrgraph.Robot.of(m).jacobians.locked_matrix(m.points, m.axes)
        >>> a.shape[-1] % 3 == 0
        True
        """
        local = self.robot.frame.to_local(np.asarray(points, dtype=np.float64))
        return self.locked_chain.constraint_matrix(local, np.asarray(axes, dtype=np.float64))

    def singularity_function(self, points: Array, axes: Array, *,
                             backend: str = "auto") -> Array:
        """Return a function of configurations that vanishes exactly at forward singularities.

        The function takes ``(N, joints, 2)`` and changes sign through the singularities: the
        determinant of the locked robot's velocity constraints (square for a robot whose locked
        mobility is zero), in the robot's frame. For an over-constrained (actuation-redundant)
        robot, which has no sign, the product of its singular values (never negative). ``backend``
        as for :func:`~icrgraph.backend._launch.choose`: compiled, the matrices are built and
        factorised one at a time instead of as a batch (the same values to rounding).

        Parameters
        ----------
        points, axes : ndarray, shape (N, joints, 2)
            Configurations.
        backend : {"auto", "numba", "numpy"}
            Where it is computed.

        Returns
        -------
        ndarray, shape (N,)
            Its values, zero at a forward singularity.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> bool(robot.singularity_function(m.points[None], m.axes[None])[0] != 0)
        True
        """
        from icrgraph.backend._launch import choose
        from icrgraph.backend._programs import determinant_kernel, locked_determinant

        points = np.asarray(points, dtype=np.float64)
        axes = np.asarray(axes, dtype=np.float64)
        chain = self.locked_chain
        kernel = determinant_kernel(chain)
        if kernel is not None and choose(backend, len(points), kernel) == "numba":
            # the factorisation of a non-finite matrix gives NaN: as the numpy path below
            return locked_determinant(chain, points, axes, self.robot.frame.centre[0],
                                      self.robot.scale)
        matrix = self.locked_matrix(points, axes)
        if matrix.shape[-1] == 0:
            return np.ones(len(matrix))
        # The matrix is made of the points and the (normalised) axes: finite where they are.
        finite = np.isfinite(points).all(axis=(1, 2)) & np.isfinite(axes).all(axis=(1, 2))
        if finite.all() and matrix.shape[-1] == matrix.shape[-2]:
            return np.linalg.det(matrix)   # no copy of the whole batch
        out = np.full(len(matrix), np.nan)
        rows = np.flatnonzero(finite)
        if rows.size:
            if matrix.shape[-1] == matrix.shape[-2]:
                out[rows] = np.linalg.det(matrix[rows])
            else:
                out[rows] = np.prod(np.linalg.svd(matrix[rows], compute_uv=False), axis=-1)
        return out

    def jacobian(self, states: State | None = None, *, length: float = 1.0) -> Any:
        """Compute Jacobian indices at ``states`` (one or a batch; default the file's).

        With the robot's redundant parameters as outputs (see :func:`~icrgraph.jacobian_indices`).

        Parameters
        ----------
        states : State, optional
            Configurations (default: the file's).
        length : float
            The characteristic length of the angular entries.

        Returns
        -------
        JacobianIndices
            Det J, 1/cond(J) and the rest.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).jacobian()
        >>> round(float(found.determinant), 3)
        -5.656
        """
        robot = self.robot
        state = robot.initial if states is None else states
        return self.jacobian_at(robot.positions.points(state), robot.positions.axes(state),
                                length=length)

    def jacobian_at(self, points: Array, axes: Array, *, length: float = 1.0) -> Any:
        """Run :meth:`jacobian` on joint positions and slide directions given.

        One configuration or a batch.

        Parameters
        ----------
        points, axes : ndarray
            Joint positions and slide directions, one configuration or a batch.
        length : float
            The characteristic length of the angular entries.

        Returns
        -------
        JacobianIndices
            Det J, 1/cond(J) and the rest.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> round(float(robot.jacobian_at(m.points, m.axes).determinant), 3)
        -5.656
        """
        from icrgraph.kinematics._jacobian import JacobianIndices, jacobian_indices

        if points.ndim == 2 and length == 1.0:
            found = self.direct_twists(points, axes)
            if found is not None:
                return JacobianIndices.of(found[0][0], length)
        return jacobian_indices(self.robot.mechanism, points, axes, redundant=self.robot.redundant,
                                length=length, chain=self.free_chain,
                                tables=self.direct_tables(length))
