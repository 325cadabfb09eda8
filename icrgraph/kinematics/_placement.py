"""Placing a position model's bodies and points: the state layout, poses, points and axes."""

from __future__ import annotations

import math
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Indices
from icrgraph.backend._config import one_blas_thread
from icrgraph.errors import UnsupportedJointError
from icrgraph.geometry import Frame
from icrgraph.kinematics._state import PLACE_COMPILED_AT, State
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism

__all__ = ["Placement"]



class Placement:
    """The state layout of a position model and where it puts every body and point.

    Every rigid link is a body with a pose ``(tx, ty, θ)`` in the unknowns (the ground and the
    held body excepted); a joint point is where its owner body puts it. Everything inside is in the
    mechanism's own frame (centred on its joints, scaled to their spread).

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.
    driven : bool
        Whether the model drives a linkage by its joint variables (no platform held).

    Attributes
    ----------
    mechanism : Mechanism
        The mechanism.
    unknowns : int
        How many unknowns a state has.
    backend : str
        The backend of the Newton iterations and of placing large batches.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> type(model.placement).__name__
    'Placement'
    """

    @one_blas_thread()
    def __init__(self, mechanism: Mechanism, *, driven: bool = False) -> None:
        platform = None if driven else mechanism.require_platform(
            "position kinematics with the platform pose given need one")
        profiled = [j.name for j in mechanism.joints if KINDS[j.type].profiled
                    and any(link.actuated == "length" for link in mechanism.links
                            if link.name in j.links)]
        if profiled:
            raise UnsupportedJointError(
                f"{mechanism.name}: a rolling contact, gear or cam on an actuated length "
                f"({', '.join(profiled)}) has no position equations: put the profile on a "
                "rigid link")
        self.mechanism = mechanism
        m = mechanism
        #: The body besides the ground whose pose a state gives: the platform, or with
        #: ``driven`` (a linkage moved by its joint variables) none, the ground standing in.
        self.held: str = m.ground if platform is None else platform
        self.rigid = [link.name for link in m.links if link.actuated != "length"]
        self.fixed = {m.ground, self.held}
        moving = [name for name in self.rigid if name not in self.fixed]
        self.body_slot = {name: 3 * i for i, name in enumerate(moving)}
        offset = 3 * len(moving)
        self.owner: dict[int, str | None] = {}
        self.free_slot: dict[int, int] = {}
        rigid = set(self.rigid)
        for j, joint in enumerate(m.joints):
            if KINDS[joint.type].axis:
                self.owner[j] = joint.links[1]   # a point of the slider, or the pin in a slot
                continue
            owners = [name for name in joint.links if name in rigid]
            # A pin on the ground or the platform is where that body puts it, exactly.
            owners.sort(key=lambda name: name not in self.fixed)
            self.owner[j] = owners[0] if owners else None
            if not owners:
                self.free_slot[j] = offset
                offset += 2
        self.unknowns = offset
        # Everything inside is in the mechanism's own frame (centred on its joints, scaled to
        # their spread), so that every tolerance is relative to its size and position: the
        # same robot scaled by 1e12 or moved by 1e9 solves alike. Values cross into and out
        # of that frame only at the public methods.
        frame = Frame.of(m.points)
        self.centre, self.scale = np.array(frame.centre[0]), float(frame.scale[0])
        self.reference = (np.array(m.points) - self.centre) / self.scale
        self.origin = -self.centre / self.scale   # the world origin, where slides measure from
        self.size = m.size / self.scale
        self.reference_axes = np.array(m.axes)
        pins = m.pins_of(self.held)
        self._platform_pins = [m.joint_index(p.name) for p in pins]
        self.platform_reference = (self.reference[self._platform_pins].mean(axis=0)
                                   if pins else np.zeros(2))
        self.platform_world = (np.array(m.points)[self._platform_pins].mean(axis=0)
                               if pins else self.centre)
        self.platform_angle = 0.0
        if len(pins) >= 2:
            d = self.reference[self._platform_pins[1]] - self.reference[self._platform_pins[0]]
            self.platform_angle = math.atan2(d[1], d[0])
        self.initial = State(np.zeros(self.unknowns), np.zeros(3))
        #: The backend of the Newton iterations (see :func:`~icrgraph.backend._launch.choose`).
        self.backend = "auto"

    @staticmethod
    def as_batch(state: State) -> tuple[Array, Array]:
        """Return the unknowns ``(N, n)`` and platform poses ``(N, 3)`` of a state, as a batch.

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        tuple of ndarray
            The unknowns ``(N, n)`` and the platform poses ``(N, 3)``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> [a.shape for a in model.as_batch(state)]
        [(1, 3), (1, 3)]
        """
        z = state.z if state.z.ndim == 2 else state.z[None]
        platform = state.platform if state.platform.ndim == 2 else state.platform[None]
        if platform.shape[0] != z.shape[0]:
            platform = np.broadcast_to(platform, (z.shape[0], 3))
        return z, platform

    def pose(self, z: Array, platform: Array, body: str) -> tuple[Array, Array, int | None]:
        """Return translation ``(N, 2)``, angle ``(N,)`` and unknown slot of ``body``.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        body : str
            A rigid link.

        Returns
        -------
        tuple
            Its translation ``(N, 2)``, angle ``(N,)`` and first unknown (None for the ground
            and the held body).

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> z, platform = model.as_batch(state)
        >>> model.pose(z, platform, "2")[2]          # the moving base: unknowns from 0
        0
        """
        if body == self.mechanism.ground:
            return np.zeros((len(z), 2)), np.zeros(len(z)), None
        if body == self.held:
            return platform[:, :2], platform[:, 2], None
        k = self.body_slot[body]
        return z[:, k : k + 2], z[:, k + 2], k

    def body_point(self, z: Array, platform: Array, body: str,
                    p: Array, jacobian: bool = True) -> tuple[Array, Any]:
        """Return the world position ``(N, 2)`` of the body point at ``p`` and its Jacobian.

        ``p`` is a reference position; the Jacobian is ``(N, 2, n)`` (None without ``jacobian``).

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        body : str
            A rigid link.
        p : ndarray, shape (2,)
            The point, where it is in the file's configuration (model frame).
        jacobian : bool
            Whether to return the Jacobian.

        Returns
        -------
        tuple
            The point's positions ``(N, 2)`` and their Jacobian ``(N, 2, n)`` (None without
            ``jacobian``).

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> z, platform = model.as_batch(state)
        >>> [a.shape for a in model.body_point(z, platform, "2", model.reference[2])]
        [(1, 2), (1, 2, 3)]
        """
        t, theta, k = self.pose(z, platform, body)
        c, s = np.cos(theta), np.sin(theta)
        rp = np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1)
        if not jacobian:
            return rp + t, None
        jac = np.zeros((len(z), 2, self.unknowns))
        if k is not None:
            jac[:, 0, k] = jac[:, 1, k + 1] = 1.0
            jac[:, 0, k + 2] = -rp[:, 1]
            jac[:, 1, k + 2] = rp[:, 0]
        return rp + t, jac

    def joint_point(self, z: Array, platform: Array, j: int,
                     jacobian: bool = True) -> tuple[Array, Any]:
        """Return the world position ``(N, 2)`` of joint ``j``'s point and its Jacobian.

        The point in the model frame; the Jacobian ``(N, 2, n)``, as :meth:`body_point`.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        j : int
            The joint.
        jacobian : bool
            Whether to return the Jacobian.

        Returns
        -------
        tuple
            The joint's positions ``(N, 2)`` and their Jacobian ``(N, 2, n)``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> z, platform = model.as_batch(state)
        >>> model.joint_point(z, platform, 2)[0].shape
        (1, 2)
        """
        owner = self.owner[j]
        if owner is None:
            k = self.free_slot[j]
            if not jacobian:
                return self.reference[j] + z[:, k : k + 2], None
            jac = np.zeros((len(z), 2, self.unknowns))
            jac[:, 0, k] = jac[:, 1, k + 1] = 1.0
            return self.reference[j] + z[:, k : k + 2], jac
        return self.body_point(z, platform, owner, self.reference[j], jacobian)

    def in_body_frame(self, state: State, body: str, world: npt.ArrayLike) -> Array:
        """Carry world points ``(N, 2)`` of a batch of states back with ``body``.

        Back to where the body is in the file's configuration: the points in the frame of that body.

        Parameters
        ----------
        state : State
            A batch of configurations (or one).
        body : str
            A rigid link.
        world : array_like, shape (N, 2)
            World points.

        Returns
        -------
        ndarray, shape (N, 2)
            The points where ``body`` carries them back to in the file's configuration.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> turned = model.solve([math.radians(140)])   # the moving base about P3
        >>> model.in_body_frame(turned, "2", [[9.0, 1.0]])  # P3 stays where it was
        array([[9., 1.]])
        """
        z, platform = self.as_batch(state)
        t, theta, _ = self.pose(z, platform, body)
        local = (np.asarray(world, dtype=np.float64) - self.centre) / self.scale - t
        c, s = np.cos(-theta), np.sin(-theta)
        back = np.stack([c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1]],
                        axis=-1)
        return back * self.scale + self.centre

    @cached_property
    def layout(self) -> tuple[Indices, ...]:
        """Where each joint's point and axis are held, for the batched placement.

        The index of its owner (and of its guide) in the table of poses (ground, held body, the
        moving bodies in slot order), and the joints that are free points with their slots.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> len(model.placement.layout)
        5
        """
        m = self.mechanism
        order = {self.held: 1, m.ground: 0}   # the ground first, when it is the held body
        order.update({name: 2 + slot // 3 for name, slot in self.body_slot.items()})
        held_by = [self.owner[j] for j in range(len(m.joints))]
        owners = np.array([0 if owner is None else order[owner] for owner in held_by],
                          dtype=np.intp)
        free = np.array(sorted(self.free_slot), dtype=np.intp)
        slots = np.array([self.free_slot[j] for j in free], dtype=np.intp)
        turned = np.array([j for j, joint in enumerate(m.joints) if KINDS[joint.type].axis],
                          dtype=np.intp)
        guides = np.array([order[m.joints[j].links[0]] for j in turned], dtype=np.intp)
        return owners, free, slots, turned, guides

    def _poses(self, z: Array, platform: Array) -> Array:
        """Every body's pose ``(N, 2 + moving bodies, 3)``.

        The ground, the held body, the moving bodies.
        """
        moving = len(self.body_slot)
        poses = np.zeros((len(z), 2 + moving, 3))
        poses[:, 1] = platform
        poses[:, 2:] = z[:, :3 * moving].reshape(len(z), moving, 3)
        return poses

    def points(self, state: State) -> Array:
        """Joint positions ``(joints, 2)``, or ``(N, joints, 2)`` for a batch.

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray
            Joint positions ``(joints, 2)``, or ``(N, joints, 2)``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.points(state)[6]                   # P7
        array([10.,  6.])
        """
        z, platform = self.as_batch(state)
        # As a change from the file's configuration: a joint that has not moved is exactly
        # where the file puts it.
        out = self.mechanism.points + self.scale * (self.local_points(z, platform)
                                                    - self.reference)
        return out if state.z.ndim == 2 else out[0]

    def local_points(self, z: Array, platform: Array) -> Array:
        """Return the joint positions ``(N, joints, 2)`` in the model's frame.

        Compiled for a large batch where :func:`~icrgraph.backend._launch.choose` says so: the
        same to rounding.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.

        Returns
        -------
        ndarray, shape (N, joints, 2)
            Where every joint is.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> z, platform = model.as_batch(model.initial)
        >>> bool(abs(model.placement.local_points(z, platform)[0] - model.reference).max() < 1e-12)
        True
        """
        if len(z) >= PLACE_COMPILED_AT:
            from icrgraph.backend._launch import POINTS, choose

            if choose(self.backend, len(z), POINTS) == "numba":
                kind, slot, ref = self.point_tables
                out = np.empty((len(z), len(ref), 2))
                z = np.ascontiguousarray(z, dtype=np.float64)
                platform = np.ascontiguousarray(np.broadcast_to(platform, (len(z), 3)),
                                                dtype=np.float64)
                POINTS.launch(len(z), (z, platform, kind, slot, ref, out))
                return out
        owners, free, slots, _, _ = self.layout
        poses = self._poses(z, platform)[:, owners]             # (N, joints, 3)
        c, s = np.cos(poses[..., 2]), np.sin(poses[..., 2])
        p = self.reference
        out = np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]], axis=-1)
        out += poses[..., :2]
        if free.size:   # a point of no rigid link (between actuated lengths): its unknowns
            out[:, free] = p[free] + np.stack([z[:, slots], z[:, slots + 1]], axis=-1)
        return out

    def axes(self, state: State) -> Array:
        """Slide directions ``(joints, 2)`` (zero rows for R joints), batched like points.

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray
            Slide directions, shaped like :meth:`points`.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.axes(state).shape
        (7, 2)
        """
        z, platform = self.as_batch(state)
        _, _, _, turned, guides = self.layout
        out = np.zeros((len(z), *self.reference.shape))
        if turned.size:   # a slide (or slot) turns with its guide
            theta = self._poses(z, platform)[:, guides, 2]
            c, s = np.cos(theta), np.sin(theta)
            u = self.reference_axes[turned]
            out[:, turned] = np.stack([c * u[:, 0] - s * u[:, 1], s * u[:, 0] + c * u[:, 1]],
                                      axis=-1)
        return out if state.z.ndim == 2 else out[0]

    def configuration(self, state: State) -> Mechanism:
        """Return the mechanism in ``state`` (one configuration), as a new :class:`Mechanism`.

        Parameters
        ----------
        state : State
            One configuration.

        Returns
        -------
        Mechanism
            The mechanism there.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.configuration(model.solve([math.radians(140)])).joint("P6").at
        (6.0, 6.0)
        """
        return self.mechanism.with_configuration(self.points(state), self.axes(state))

    def body_code(self, body: str) -> int:
        """Return a body's code in the compiled tables.

        -1 the ground, -2 the held body, else the first of its unknowns.

        Parameters
        ----------
        body : str
            A rigid link.

        Returns
        -------
        int
            Its code.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.body_code("1"), model.body_code("7"), model.body_code("2")
        (-1, -2, 0)
        """
        if body == self.mechanism.ground:
            return -1
        if body == self.held:
            return -2
        return self.body_slot[body]

    @cached_property
    def point_tables(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], Array]:
        """Where each joint's point is held, as the compiled kernels read it.

        Kind (0 a point of a body, 3 a free point), slot (the body's code, or the point's first
        unknown) and the reference positions.
        """
        m = self.mechanism
        kind = np.array([3 if self.owner[j] is None else 0 for j in range(len(m.joints))],
                        dtype=np.int64)
        owners = [self.owner[j] for j in range(len(m.joints))]
        slot = np.array([self.free_slot[j] if owner is None else self.body_code(owner)
                         for j, owner in enumerate(owners)], dtype=np.int64)
        return kind, slot, np.ascontiguousarray(self.reference, dtype=np.float64)
