"""Position kinematics: self-motion and inverse kinematics with the platform pose given.

Every rigid link (every link but the actuated lengths) is a body with a pose ``(tx, ty, θ)``
relative to the mechanism's own configuration, so a body point at ``p`` in that configuration
is at ``R(θ) p + t``. Pins then keep their distances by construction; an actuated length is
the distance between its two pins, free to change. Joints give the equations: the bodies
sharing a pin agree on where it is; a slide keeps its two bodies' relative angle and the
slider's point on the guide's line. With the platform pose given, what is left is the
self-motion, of dimension the degree of redundancy; fixing the redundant parameters makes
the system square, and it is solved by Newton's method with continuation from the current
configuration, so the assembly branch found is the one continuous with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from icrgraph.backend._config import one_blas_thread
from icrgraph.errors import IcrGraphError, NoPlatformError, UnreachableError, UnsupportedJointError
from icrgraph.geometry import Frame, wrap
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.model._parts import Joint

__all__ = [
    "Parameter",
    "PositionModel",
    "State",
    "newton_step",
]

Array = npt.NDArray[np.float64]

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
    >>> PositionModel(icrgraph.load("baron2018-rpr")).parameter("P3").angular
    True
    """

    name: str
    kind: Literal["angle", "slide", "length"]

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
        >>> PositionModel(icrgraph.load("baron2018-rpr")).parameter("P3").format(math.radians(140))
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
    >>> state = PositionModel(icrgraph.load("baron2018-rpr")).initial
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
            raise TypeError("a single State cannot be indexed")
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
        >>> state = PositionModel(icrgraph.load("baron2018-rpr")).initial
        >>> State.stack([state, state]).z.shape
        (2, 3)
        """
        return cls(np.stack([s.z for s in states]), np.stack([s.platform for s in states]))


#: Batches of states at least this large are placed by the compiled kernel (where loaded).
PLACE_COMPILED_AT = 4096


def _rotate(theta: float, p: Array) -> Array:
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


class PositionModel:
    """Position kinematics of ``mechanism`` about its own configuration.

    Examples
    --------
    >>> import icrgraph, math
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> model = PositionModel(robot)
    >>> [p.name for p in model.redundant]       # derived: the moving base's pivot
    ['P3']
    >>> moved = model.solve([math.radians(-10)])   # rotate the moving base by -10 degrees
    >>> model.points(moved)[robot.joint_index("P6")]   # the platform does not move
    array([6., 6.])
    """

    @one_blas_thread()
    def __init__(self, mechanism: Mechanism, *, driven: bool = False) -> None:
        if mechanism.platform is None and not driven:
            raise NoPlatformError(f"{mechanism.name} names no platform: position kinematics "
                                "with the platform pose given need one (add platform: LINK)")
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
        self.held = m.ground if driven else m.platform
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

    # -- bodies and points (batched: a state holds one configuration or a batch) ---------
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
    def _layout(self) -> tuple[Array, ...]:
        """Where each joint's point and axis are held, for the batched placement.

        The index of its owner (and of its guide) in the table of poses (ground, held body, the
        moving bodies in slot order), and the joints that are free points with their slots.
        """
        m = self.mechanism
        order = {self.held: 1, m.ground: 0}   # the ground first, when it is the held body
        order.update({name: 2 + slot // 3 for name, slot in self.body_slot.items()})
        owners = np.array([0 if self.owner[j] is None else order[self.owner[j]]
                           for j in range(len(m.joints))], dtype=np.intp)
        free = np.array(sorted(self.free_slot), dtype=np.intp)
        slots = np.array([self.free_slot[j] for j in free], dtype=np.intp)
        turned = np.array([j for j, joint in enumerate(m.joints) if KINDS[joint.type].axis],
                          dtype=np.intp)
        guides = np.array([order[m.joints[j].links[0]] for j in turned], dtype=np.intp)
        return owners, free, slots, turned, guides

    @cached_property
    def axis_tables(self) -> tuple[Array, Array, Array]:
        """The joints whose axis turns (slides and slots), with their guides and directions.

        The code of each one's guide as in :meth:`newton_tables` (-1 the ground, -2 the held body,
        else its first unknown) and its direction in the file's configuration.
        """
        m = self.mechanism
        turned = self._layout[3]
        guides = [self.body_code(m.joints[j].links[0]) for j in turned]
        return (turned.astype(np.int64), np.array(guides, dtype=np.int64),
                np.ascontiguousarray(self.reference_axes[turned], dtype=np.float64)
                .reshape(-1, 2))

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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.points(state)[6]                   # P7
        array([10.,  6.])
        """
        z, platform = self.as_batch(state)
        # As a change from the file's configuration: a joint that has not moved is exactly
        # where the file puts it.
        out = self.mechanism.points + self.scale * (self._local_points(z, platform)
                                                    - self.reference)
        return out if state.z.ndim == 2 else out[0]

    def _local_points(self, z: Array, platform: Array) -> Array:
        """Joint positions ``(N, joints, 2)`` in the model's frame.

        Compiled for a large batch where :func:`~icrgraph.backend._launch.choose` says so: the
        same to rounding.
        """
        if len(z) >= PLACE_COMPILED_AT:
            from icrgraph.backend._launch import POINTS, choose

            if choose(self.backend, len(z), POINTS) == "numba":
                kind, slot, ref = self._point_tables
                out = np.empty((len(z), len(ref), 2))
                z = np.ascontiguousarray(z, dtype=np.float64)
                platform = np.ascontiguousarray(np.broadcast_to(platform, (len(z), 3)),
                                                dtype=np.float64)
                POINTS.launch(len(z), (z, platform, kind, slot, ref, out))
                return out
        owners, free, slots, _, _ = self._layout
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.axes(state).shape
        (7, 2)
        """
        z, platform = self.as_batch(state)
        _, _, _, turned, guides = self._layout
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.configuration(model.solve([math.radians(140)])).joint("P6").at
        (6.0, 6.0)
        """
        return self.mechanism.with_configuration(self.points(state), self.axes(state))

    # -- joint variables ------------------------------------------------------------------
    @cached_property
    def parameters(self) -> tuple[Parameter, ...]:
        """Every joint variable, in the order in which redundant parameters are sought.

        Joints at the ground first, then the others, then the actuated lengths.
        """
        m = self.mechanism
        at_ground = [j for j in m.joints if m.ground in j.links]
        others = [j for j in m.joints if m.ground not in j.links]
        found = [Parameter(j.name, KINDS[j.type].variable) for j in (*at_ground, *others)
                 if KINDS[j.type].variable]
        found += [Parameter(link.name, "length") for link in m.links if link.actuated]
        return tuple(found)

    @cached_property
    def actuators(self) -> tuple[Parameter, ...]:
        """The actuated joint variables (and actuated lengths)."""
        m = self.mechanism
        out = [Parameter(link.name, "length") for link in m.links if link.actuated]
        out += [Parameter(j.name, KINDS[j.type].variable) for j in m.joints if j.actuated]
        return tuple(out)

    def _direction(self, z: Array, platform: Array, link: str,
                   joint: Joint, jacobian: bool = True) -> tuple[Array, Any]:
        """Angle ``(N,)`` of ``link`` seen from ``joint``, and its Jacobian ``(N, n)``.

        The Jacobian is None without ``jacobian``.
        """
        m = self.mechanism
        if link in self.rigid:
            _, theta, k = self.pose(z, platform, link)
            if not jacobian:
                return theta + self._reference_direction(link, joint), None
            jac = np.zeros((len(z), self.unknowns))
            if k is not None:
                jac[:, k + 2] = 1.0
            return theta + self._reference_direction(link, joint), jac
        a, b = (m.joint_index(p.name) for p in m.pins_of(link))
        here = m.joint_index(joint.name)
        start, end = (a, b) if here == a else (b, a)
        p, jp = self.joint_point(z, platform, start, jacobian)
        q, jq = self.joint_point(z, platform, end, jacobian)
        d = q - p
        if not jacobian:
            return np.arctan2(d[:, 1], d[:, 0]), None
        norm2 = (d * d).sum(-1)
        dj = jq - jp
        jac = (d[:, 0, None] * dj[:, 1] - d[:, 1, None] * dj[:, 0]) / norm2[:, None]
        return np.arctan2(d[:, 1], d[:, 0]), jac

    def _reference_direction(self, link: str, joint: Joint) -> float:
        key = (link, joint.name)
        cache = self.__dict__.setdefault("_directions", {})
        if key not in cache:
            cache[key] = self._find_reference_direction(link, joint)
        return cache[key]

    def _find_reference_direction(self, link: str, joint: Joint) -> float:
        m = self.mechanism
        if link == m.ground:
            return 0.0
        here = np.array(joint.at)
        for other in m.pins_of(link):
            if other.name != joint.name:
                d = np.array(other.at) - here
                if math.hypot(*d) > 1e-12 * m.size:
                    return math.atan2(d[1], d[0])
        for other in m.joints_of(link):
            if KINDS[other.type].fixes_axis(other.links, link) and other.axis is not None:
                return math.atan2(other.axis[1], other.axis[0])
        return 0.0

    def _value(self, z: Array, platform: Array, parameter: Parameter,
               jacobian: bool = True) -> tuple[Array, Any]:
        """Return a joint variable ``(N,)`` in model units and its Jacobian ``(N, n)``.

        The Jacobian is None without ``jacobian``.
        """
        m = self.mechanism
        if parameter.kind == "length":
            a, b = (m.joint_index(p.name) for p in m.pins_of(parameter.name))
            p, jp = self.joint_point(z, platform, a, jacobian)
            q, jq = self.joint_point(z, platform, b, jacobian)
            d = q - p
            length = np.hypot(d[:, 0], d[:, 1])
            if not jacobian:
                return length, None
            unit = d / length[:, None]
            return length, np.einsum("nk,nkj->nj", unit, jq - jp)
        joint = m.joint(parameter.name)
        if KINDS[joint.type].variable == "angle":
            first, jf = self._direction(z, platform, joint.links[0], joint, jacobian)
            second, js = self._direction(z, platform, joint.links[1], joint, jacobian)
            return second - first, (js - jf if jacobian else None)
        guide, slider = joint.links
        j = m.joint_index(joint.name)
        ps, jps = self.body_point(z, platform, slider, self.reference[j], jacobian)
        origin, jo = self.body_point(z, platform, guide, self.origin, jacobian)
        _, theta, k = self.pose(z, platform, guide)
        u0 = self.reference_axes[j]
        u = np.stack([np.cos(theta) * u0[0] - np.sin(theta) * u0[1],
                      np.sin(theta) * u0[0] + np.cos(theta) * u0[1]], axis=-1)
        w = ps - origin
        if not jacobian:
            return (w * u).sum(-1), None
        jac = np.einsum("nk,nkj->nj", u, jps - jo)
        if k is not None:
            jac[:, k + 2] += w[:, 0] * -u[:, 1] + w[:, 1] * u[:, 0]
        return (w * u).sum(-1), jac

    def _unit(self, parameters: Sequence[Parameter]) -> Array:
        """Return the world value of one model unit of each parameter.

        The scale for lengths and slides, 1 for angles.
        """
        return np.array([1.0 if p.angular else self.scale for p in parameters])

    def value(self, state: State, parameter: Parameter) -> tuple[Any, Array]:
        """Return a joint variable's value and its Jacobian with respect to ``z``.

        The value in radians, or file units; batched like the state.

        Parameters
        ----------
        state : State
            One configuration or a batch.
        parameter : Parameter
            A joint variable.

        Returns
        -------
        tuple
            Its value and its Jacobian with respect to the unknowns.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> value, jacobian = model.value(state, model.parameter("P3"))
        >>> round(math.degrees(value), 3), jacobian.shape
        (143.767, (3,))
        """
        z, platform = self.as_batch(state)
        value, jac = self._value(z, platform, parameter)
        unit = self._unit([parameter])[0]
        value, jac = unit * value, unit * jac
        return (value, jac) if state.z.ndim == 2 else (float(value[0]), jac[0])

    def values(self, state: State, parameters: Sequence[Parameter]) -> Array:
        """Joint variables ``(len(parameters),)``, or ``(N, len(parameters))`` for a batch.

        Parameters
        ----------
        state : State
            One configuration or a batch.
        parameters : sequence of Parameter
            Joint variables.

        Returns
        -------
        ndarray
            Their values, ``(len(parameters),)`` or ``(N, len(parameters))``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.values(state, model.redundant).round(4)
        array([2.5092])
        """
        z, platform = self.as_batch(state)
        out = self._local_values(z, platform, parameters) * self._unit(parameters)
        return out if state.z.ndim == 2 else out[0]

    def _local_values(self, z: Array, platform: Array,
                      parameters: Sequence[Parameter]) -> Array:
        if not parameters:
            return np.zeros((len(z), 0))
        points = None
        out = []
        for p in parameters:
            if p.kind == "length":   # from the joints placed once: the same products
                if points is None:
                    points = self._local_points(z, platform)
                a, b = self._ends[p.name]
                d = points[:, b] - points[:, a]
                out.append(np.hypot(d[:, 0], d[:, 1]))
            else:
                out.append(self._value(z, platform, p, False)[0])
        return np.stack(out, axis=-1)

    @cached_property
    def _ends(self) -> dict[str, tuple[int, int]]:
        """The pins of each actuated length, as joint indices."""
        m = self.mechanism
        return {link.name: tuple(m.joint_index(p.name) for p in m.pins_of(link.name))
                for link in m.links if link.actuated == "length"}

    def actuator_values(self, state: State) -> Array:
        """Return the actuated joint variables, as :meth:`values`.

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray
            The actuated joint variables.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.actuator_values(state).round(3)       # the four leg lengths
        array([7.211, 7.211, 3.019, 6.202])
        """
        return self.values(state, self.actuators)

    # -- constraints ------------------------------------------------------------------------
    def _constraints(self, z: Array, platform: Array) -> tuple[Array, Array]:
        rows: list[Array] = []
        jacs: list[Array] = []
        for j, joint in enumerate(self.mechanism.joints):
            found = KINDS[joint.type].equations(self, j, z, platform)
            if found is not None:
                rows.append(found[0])
                jacs.append(found[1])
        if not rows:
            return np.zeros((len(z), 0)), np.zeros((len(z), 0, self.unknowns))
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> residual, jacobian = model.constraints(state)
        >>> float(abs(residual).max()), jacobian.shape
        (0.0, (2, 3))
        """
        z, platform = self.as_batch(state)
        residual, jac = self._constraints(z, platform)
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.tangent(state).shape
        (3, 1)
        """
        _, jac = self.constraints(state)
        if jac.shape[0] == 0:
            return np.eye(self.unknowns)
        _, s, vh = np.linalg.svd(jac)
        scale = s[0] if len(s) else 1.0
        rank = int((s > 1e-9 * max(scale, 1e-300)).sum())
        return vh[rank:].T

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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.velocities(state)[0].shape
        (7, 2, 1)
        """
        basis = self.tangent(state)
        z, platform = self.as_batch(state)
        rows = np.array([self._value(z, platform, p)[1][0] for p in self.redundant])
        if not len(rows):
            shape = (*self.reference.shape, 0)
            return np.zeros(shape), np.zeros(shape)
        # per unit of the world value of each parameter (a length in file units)
        per_unit = basis @ np.linalg.inv(rows @ basis) / self._unit(self.redundant)  # (n, r)
        z, platform = self.as_batch(state)
        jac = np.stack([self.joint_point(z, platform, j)[1][0]
                        for j in range(len(self.owner))])       # (joints, 2, n)
        axes = self.axes(state)
        turning = np.zeros((len(self.owner), self.unknowns))
        for j, joint in enumerate(self.mechanism.joints):
            if KINDS[joint.type].axis:
                _, _, k = self.pose(z, platform, joint.links[0])
                if k is not None:
                    turning[j, k + 2] = 1.0
        spin = np.stack([-axes[:, 1], axes[:, 0]], axis=-1)     # d(axis)/d(angle)
        axis_rates = spin[:, :, None] * (turning @ per_unit)[:, None, :]
        return self.scale * (jac @ per_unit), axis_rates

    @cached_property
    def redundant(self) -> tuple[Parameter, ...]:
        """The redundant parameters: named in the file, or else found from the self-motion.

        Named by ``redundant:``, or else the first joint variables, ground joints first, that move
        independently under the self-motion.
        """
        m = self.mechanism
        basis = self.tangent(self.initial)
        r = basis.shape[1]
        if m.redundant:
            named = []
            for name in m.redundant:
                match = [p for p in self.parameters if p.name == name]
                named.append(match[0])
            rows = np.array([self._value(*self.as_batch(self.initial), p)[1][0]
                             for p in named]) @ basis
            if len(named) != r or (r and np.linalg.matrix_rank(rows, tol=1e-9) < r):
                raise IcrGraphError(
                    f"{m.name}: the file names redundant parameters {list(m.redundant)}, but "
                    f"the self-motion has {r} freedom(s) and these do not span it; name {r} "
                    "joint(s) or actuated link(s) whose variables change independently")
            return tuple(named)
        chosen: list[Parameter] = []
        rows: list[Array] = []
        for parameter in self.parameters:
            if len(chosen) == r:
                break
            row = self._value(*self.as_batch(self.initial), parameter)[1][0] @ basis
            trial = np.array([*rows, row])
            if np.linalg.matrix_rank(trial, tol=1e-7 * max(1.0, np.abs(trial).max())) > len(rows):
                chosen.append(parameter)
                rows.append(row)
        return tuple(chosen)

    # -- solving -------------------------------------------------------------------------------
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
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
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
    def _point_tables(self) -> tuple[Array, Array, Array]:
        """Where each joint's point is held, as the compiled kernels read it.

        Kind (0 a point of a body, 3 a free point), slot (the body's code, or the point's first
        unknown) and the reference positions.
        """
        m = self.mechanism
        kind = np.array([3 if self.owner[j] is None else 0 for j in range(len(m.joints))],
                        dtype=np.int64)
        slot = np.array([self.free_slot[j] if self.owner[j] is None
                         else self.body_code(self.owner[j]) for j in range(len(m.joints))],
                        dtype=np.int64)
        return kind, slot, np.ascontiguousarray(self.reference, dtype=np.float64)

    def newton_tables(self, parameters: Sequence[Parameter]) -> tuple[Array, ...] | None:
        """Write the equations as the tables of the compiled Newton iteration.

        The joint equations and the equations of ``parameters``, as the tables of
        :data:`~icrgraph.backend._launch.NEWTON`; None where the system is not square (the numpy
        path, with its pseudo-inverse, solves those).

        Parameters
        ----------
        parameters : sequence of Parameter
            The variables held with the joints' equations.

        Returns
        -------
        tuple of ndarray or None
            The tables, or None.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.newton_tables(model.redundant) is None
        False
        """
        key = tuple(parameters)
        cache = self.__dict__.setdefault("_tables", {})
        if key in cache:
            return cache[key]
        m = self.mechanism
        rigid = set(self.rigid)
        written = [KINDS[joint.type].newton_rows(self, j) for j, joint in enumerate(m.joints)]
        if any(w is None for w in written):
            cache[key] = None   # a kind the compiled iteration does not write
            return None
        kind, slot, reference = self._point_tables
        rows: list[tuple[int, int, int, int]] = []
        data: list[list[float]] = []
        for found in written:
            for row, numbers in found:
                rows.append(row)
                data.append(numbers)
        count = 2 * len(rows)
        wraps = [False] * count
        for c, parameter in enumerate(parameters):
            if parameter.kind == "length":
                a, b = (m.joint_index(p.name) for p in m.pins_of(parameter.name))
                rows.append((2, a, b, c))
                data.append([0.0] * 6)
            elif parameter.kind == "angle":
                joint = m.joint(parameter.name)
                here = m.joint_index(joint.name)
                codes, numbers = [], [0.0] * 6
                for side, link in enumerate(joint.links[:2]):
                    if link in rigid:
                        codes.append(self.body_code(link))
                        numbers[4 + side] = self._reference_direction(link, joint)
                    else:
                        a, b = (m.joint_index(p.name) for p in m.pins_of(link))
                        codes.append(-3)
                        numbers[2 * side: 2 * side + 2] = [here, b if here == a else a]
                rows.append((3, codes[0], codes[1], c))
                data.append([float(v) for v in numbers])
            else:
                joint = m.joint(parameter.name)
                guide, slider = joint.links
                j = m.joint_index(joint.name)
                u = self.reference_axes[j]
                rows.append((4, self.body_code(guide), self.body_code(slider), c))
                data.append([float(u[0]), float(u[1]), float(j), float(self.origin[0]),
                             float(self.origin[1]), 0.0])
            wraps.append(parameter.angular)
            count += 1
        tables = None
        if count == self.unknowns and self.unknowns:
            tables = (kind, slot, reference, np.array(rows, dtype=np.int64).reshape(-1, 4),
                      np.array(data, dtype=np.float64).reshape(-1, 6),
                      np.array(wraps, dtype=np.bool_))
        cache[key] = tables
        return tables

    def _newton_batch(self, z: Array, platform: Array, parameters: Sequence[Parameter],
                      targets: Array, iterations: int = 15) -> tuple[Array, Array]:
        """Run Newton's method on every element at once; return ``z`` and which converged.

        Compiled where :func:`~icrgraph.backend._launch.choose` says so, with the configurations
        whose step it cannot take (a singular Jacobian) redone here.
        """
        from icrgraph.backend._launch import NEWTON, choose

        tables = self.newton_tables(parameters)
        if tables is not None and choose(self.backend, len(z), NEWTON) == "numba":
            kind, slot, reference, rows, data, wraps = tables
            start = z
            z = np.array(z, dtype=np.float64, order="C")
            platform = np.ascontiguousarray(platform, dtype=np.float64)
            if targets.shape != (len(z), len(parameters)):
                targets = np.broadcast_to(targets, (len(z), len(parameters)))
            targets = np.ascontiguousarray(targets, dtype=np.float64)
            status = np.empty(len(z), dtype=np.int8)
            tolerance = 1e-11 * self.size
            head = (kind, slot, reference, rows, data)
            NEWTON.launch(len(z), (z, platform, *head, targets, wraps, tolerance, iterations,
                                   status))
            if status.min(initial=0) < 0:
                again = np.flatnonzero(status < 0)
                z[again], redone = self._newton_numpy(start[again], platform[again],
                                                      parameters, targets[again], iterations)
                status[again] = redone
            return z, status == 1
        return self._newton_numpy(z, platform, parameters, targets, iterations)

    def _newton_numpy(self, z: Array, platform: Array, parameters: Sequence[Parameter],
                      targets: Array, iterations: int = 15) -> tuple[Array, Array]:
        """Newton's method on every element at once, in numpy (the reference)."""
        z = z.copy()
        tolerance = 1e-11 * self.size
        active = np.ones(len(z), dtype=bool)
        done = np.zeros(len(z), dtype=bool)
        angular = np.array([p.angular for p in parameters], dtype=bool)
        for _ in range(iterations):
            rows = np.flatnonzero(active)
            if rows.size == 0:
                break
            zz, pp = z[rows], platform[rows]
            residual, jac = self._constraints(zz, pp)
            if parameters:
                extra = [self._value(zz, pp, p) for p in parameters]
                gaps = np.stack([v for v, _ in extra], axis=-1) - targets[rows]
                gaps = np.where(angular, (gaps + math.pi) % (2 * math.pi) - math.pi, gaps)
                residual = np.concatenate([residual, gaps], axis=1)
                jac = np.concatenate([jac, np.stack([d for _, d in extra], axis=1)], axis=1)
            converged = np.abs(residual).max(axis=1) < tolerance if residual.shape[1] else (
                np.ones(len(rows), dtype=bool))
            done[rows[converged]] = True
            active[rows[converged]] = False
            going = ~converged
            if not going.any():
                break
            step = newton_step(jac[going], residual[going])
            moved = rows[going]
            z[moved] += step
            bad = ~np.isfinite(z[moved]).all(axis=1)
            active[moved[bad]] = False
        if active.any():   # ran out of iterations: accept what is close enough
            rows = np.flatnonzero(active)
            residual, _ = self._constraints(z[rows], platform[rows])
            close = (np.abs(residual).max(axis=1) < 1e3 * tolerance if residual.shape[1]
                     else np.ones(len(rows), dtype=bool))
            done[rows[close]] = True
        return z, done

    def _newton(self, state: State, parameters: Sequence[Parameter], targets: Array,
                iterations: int = 15) -> State | None:
        z, platform = self.as_batch(state)
        z, ok = self._newton_batch(z, platform, parameters, np.atleast_2d(targets), iterations)
        return State(z[0], platform[0]) if ok[0] else None

    def parameter(self, name: str) -> Parameter:
        """Return the joint variable of the joint (or actuated link) ``name``.

        Parameters
        ----------
        name : str
            A joint or actuated link.

        Returns
        -------
        Parameter
            Its variable.

        Raises
        ------
        IcrGraphError
            If it is not one, naming those there are.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.parameter("P3")
        Parameter(name='P3', kind='angle')
        """
        for p in self.parameters:
            if p.name == name:
                return p
        raise IcrGraphError(f"{name!r} is not a joint variable of {self.mechanism.name}; its "
                            f"joint variables are {', '.join(p.name for p in self.parameters)}")

    def drive(self, parameter: Parameter, values: npt.ArrayLike, *,
              start: State | None = None) -> tuple[Array, list[State]]:
        """Drive the linkage along ``values`` of ``parameter``; return values and states reached.

        The other variables as the motion takes them, each state by continuation from the one
        before, until one cannot be reached.

        Parameters
        ----------
        parameter : Parameter
            The variable driven.
        values : array_like
            Its values, in order.
        start : State, optional
            Where to start (default: the file's configuration).

        Returns
        -------
        tuple
            The values reached and their states.

        Raises
        ------
        UnreachableError
            If not even the first value can be reached.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> model = PositionModel(icrgraph.load("fourbar"), driven=True)
        >>> crank = model.parameter("O2")
        >>> here = float(model.values(model.initial, [crank])[0])
        >>> reached, states = model.drive(crank, here + np.radians([0, 10, 20]))
        >>> len(states)
        3
        """
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        states: list[State] = []
        state = self.initial if start is None else start
        for value in values:
            try:
                state = self.solve([value], start=state, parameters=[parameter],
                                   max_step=math.radians(2))
            except UnreachableError:
                if not states:
                    raise
                break
            states.append(state)
        return values[:len(states)], states

    def solve_batch(self, targets: npt.ArrayLike, *, poses: npt.ArrayLike | None = None,
                    start: State | None = None, parameters: Sequence[Parameter] | None = None,
                    max_step: float = math.radians(5), previous: State | None = None
                    ) -> tuple[State, Array]:
        """Solve the inverse kinematics of a batch; return the states and which assembled.

        ``targets`` ``(N, r)`` and platform ``poses`` ``(N, 3)`` (default: where the platform is),
        each reached from ``start`` along a straight path in a common number of steps. The states
        that did not assemble are NaN.

        With ``previous``, the sample before ``start`` on a continuation (batched like it),
        each is first solved from the secant prediction ``2 start - previous``, where Newton's
        method needs a couple of iterations and no intermediate steps; where that does not
        converge, or converges farther from the prediction than half the way from
        ``previous`` to ``start`` (the error of a secant step is of second order: farther
        is another branch, or a previous off the continuation), it is solved from
        ``start``.

        Parameters
        ----------
        targets : array_like, shape (N, r)
            The values of ``parameters`` (radians for angles).
        poses : array_like, shape (N, 3), optional
            Platform poses (default: where the platform is).
        start : State, optional
            Where each is reached from (default: the file's configuration).
        parameters : sequence of Parameter, optional
            The variables set (default: the redundant parameters).
        max_step : float
            The largest step of an angle (radians; 5% of the size for a length).
        previous : State, optional
            The sample before ``start``, for the secant prediction.

        Returns
        -------
        tuple of (State, ndarray of bool)
            The states (NaN where not assembled) and which assembled.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> states, ok = model.solve_batch([[math.radians(140)], [math.radians(150)]])
        >>> ok.tolist()
        [True, True]
        """
        parameters = tuple(self.redundant if parameters is None else parameters)
        start = self.initial if start is None else start
        if previous is not None:
            z0, p0 = self.as_batch(start)
            z1, _ = self.as_batch(previous)
            guess = State(2 * z0 - z1, p0)
            found, ok = self.solve_batch(targets, poses=poses, start=guess,
                                         parameters=parameters, max_step=max_step)
            with np.errstate(invalid="ignore"):
                ok &= (np.abs(found.z - guess.z).max(axis=1, initial=0.0)
                       <= 0.5 * np.abs(z0 - z1).max(axis=1, initial=0.0))
            if not ok.all():
                rows = np.flatnonzero(~ok)
                count = len(found.z)
                wide = State(np.broadcast_to(z0, (count, self.unknowns))[rows],
                             np.broadcast_to(p0, (count, 3))[rows])
                given = np.asarray(targets, dtype=np.float64).reshape(-1, len(parameters))
                again, good = self.solve_batch(
                    np.broadcast_to(given, (count, len(parameters)))[rows],
                    poses=None if poses is None else np.broadcast_to(
                        np.asarray(poses, dtype=np.float64).reshape(-1, 3), (count, 3))[rows],
                    start=wide, parameters=parameters, max_step=max_step)
                found.z[rows], found.platform[rows], ok[rows] = again.z, again.platform, good
            return found, ok
        targets = (np.asarray(targets, dtype=np.float64).reshape(-1, len(parameters))
                   / self._unit(parameters) if parameters else np.zeros((1, 0)))
        z0, p0 = self.as_batch(start)
        count = max(len(targets), len(z0),
                    0 if poses is None else len(np.asarray(poses).reshape(-1, 3)))
        targets = np.broadcast_to(targets, (count, len(parameters)))
        z0 = np.broadcast_to(z0, (count, self.unknowns)).copy()
        p0 = np.broadcast_to(p0, (count, 3)).copy()
        end_pose = p0 if poses is None else self.platform_state(
            np.asarray(poses, dtype=float).reshape(-1, 3))
        begin = self._local_values(z0, p0, parameters)
        angular = np.array([p.angular for p in parameters], dtype=bool)
        gaps = targets - begin
        gaps = np.where(angular, (gaps + math.pi) % (2 * math.pi) - math.pi, gaps)
        size = self.size
        scales = np.where(angular, max_step, max_step * size)
        pose_gap = end_pose - p0
        spans = [np.abs(gaps) / scales if gaps.size else np.zeros((count, 1)),
                 np.abs(pose_gap[:, :2]) / (max_step * size), np.abs(pose_gap[:, 2:]) / max_step]
        spans = [np.nan_to_num(s, nan=np.inf) for s in spans]
        need = np.max(np.concatenate([np.atleast_2d(s).reshape(count, -1) for s in spans],
                                     axis=1), axis=1, initial=0.0)
        # A start that did not assemble (NaN) cannot go anywhere; a target farther than
        # MAX_STEPS steps of the continuation is not followed (it would never end).
        z, ok = z0, np.isfinite(z0).all(axis=1) & np.isfinite(begin).all(axis=1)
        ok &= need <= MAX_STEPS
        steps = max(1, math.ceil(float(np.max(need[ok], initial=0.0))))
        before = None   # the step before: each step after the first starts from the line
        # through the last two (the path is straight and its steps short: the error is of
        # second order), and where Newton's method does not settle from there, from the last
        for step in range(1, steps + 1):
            f = step / steps
            rows = np.flatnonzero(ok)
            if rows.size == 0:
                break
            poses_now, targets_now = p0[rows] + f * pose_gap[rows], begin[rows] + f * gaps[rows]
            guess = z[rows] if before is None else 2 * z[rows] - before[rows]
            zz, good = self._newton_batch(guess, poses_now, parameters, targets_now)
            if before is not None and not good.all():
                again = np.flatnonzero(~good)
                zz[again], good[again] = self._newton_batch(
                    z[rows[again]], poses_now[again], parameters, targets_now[again])
            before = z.copy()
            z[rows] = zz
            ok[rows[~good]] = False
        z[~ok] = np.nan
        return State(z, end_pose), ok

    def platform_state(self, pose: npt.ArrayLike) -> Array:
        """Platform body pose ``(tx, ty, θ)`` from a platform pose ``(x, y, φ)``.

        The pose is the centroid of the platform's pins and the direction from its first pin to its
        second. Poses ``(N, 3)`` give ``(N, 3)``.

        Parameters
        ----------
        pose : array_like
            A platform pose ``(x, y, φ)``, or ``(N, 3)``.

        Returns
        -------
        ndarray
            The held body's pose, its change from the file's configuration.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.platform_state([8.0, 6.0, 0.0])         # where the file has it
        array([0., 0., 0.])
        """
        pose = np.asarray(pose, dtype=np.float64)
        p = self.platform_reference
        if pose.ndim == 1:   # one pose: the same arithmetic on numbers
            theta = float(pose[2]) - self.platform_angle
            hx = p[0] + (float(pose[0]) - self.platform_world[0]) / self.scale
            hy = p[1] + (float(pose[1]) - self.platform_world[1]) / self.scale
            c, s = math.cos(theta), math.sin(theta)
            return np.array([hx - (c * p[0] - s * p[1]), hy - (s * p[0] + c * p[1]), theta])
        x, y, phi = pose[..., 0], pose[..., 1], pose[..., 2]
        theta = phi - self.platform_angle
        hx = p[0] + (x - self.platform_world[0]) / self.scale
        hy = p[1] + (y - self.platform_world[1]) / self.scale
        c, s = np.cos(theta), np.sin(theta)
        return np.stack([hx - (c * p[0] - s * p[1]), hy - (s * p[0] + c * p[1]), theta],
                        axis=-1)

    def platform_pose(self, state: State) -> Array:
        """Return the platform pose ``(x, y, φ)`` of ``state`` (``(N, 3)`` for a batch).

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray
            The platform pose ``(x, y, φ)``, or ``(N, 3)``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.platform_pose(state)
        array([8., 6., 0.])
        """
        _, platform = self.as_batch(state)
        theta = platform[:, 2]
        c, s = np.cos(theta), np.sin(theta)
        p = self.platform_reference
        centre = np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1) + platform[:, :2]
        out = np.column_stack([self.platform_world + self.scale * (
            centre - self.platform_reference), self.platform_angle + theta])
        return out if state.z.ndim == 2 else out[0]

    def solve(self, targets: Sequence[float], *, pose: Sequence[float] | None = None,
              start: State | None = None, parameters: Sequence[Parameter] | None = None,
              max_step: float = math.radians(5), degrees: bool = False) -> State:
        """Solve the inverse kinematics, continuous with ``start``.

        The state with the platform at ``pose`` (default: where it is) and the redundant
        ``parameters`` at ``targets``.

        The path from ``start`` is followed in steps (at most ``max_step`` radians, or as
        much of the mechanism's size for lengths), each corrected by Newton's method; a step
        that fails is halved.

        Parameters
        ----------
        targets : sequence of float
            Values of ``parameters`` (default: the redundant parameters).
        pose : (x, y, φ), optional
            The platform pose (see :meth:`platform_state`).
        start : State, optional
            Where to start (default: the model's reference configuration).
        parameters : sequence of Parameter, optional
            The joint variables ``targets`` are for.
        max_step : float
            The largest step of the continuation, radians.
        degrees : bool
            Whether the angles in ``targets`` and ``pose`` are in degrees.

        Returns
        -------
        State
            The configuration reached.

        Raises
        ------
        UnreachableError
            Where the path cannot go on.
        ValueError
            If ``targets`` is not one value per redundant parameter.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> moved = model.solve([math.radians(140)])
        >>> round(math.degrees(float(model.values(moved, model.redundant)[0])), 6)
        140.0
        """
        parameters = tuple(self.redundant if parameters is None else parameters)
        start = self.initial if start is None else start
        targets = np.array(targets, dtype=np.float64)
        if degrees:
            angular = np.array([p.angular for p in parameters], dtype=bool)
            if targets.shape == angular.shape:
                targets[angular] = np.radians(targets[angular])
            if pose is not None:
                pose = (pose[0], pose[1], math.radians(pose[2]))
        if targets.shape != (len(parameters),):
            raise ValueError(f"expected {len(parameters)} target(s) for "
                             f"{[p.name for p in parameters]}, got {targets.shape}")
        targets = targets / self._unit(parameters)
        begin_values = self._local_values(*self.as_batch(start), parameters)[0]
        begin_pose = start.platform
        end_pose = begin_pose if pose is None else self.platform_state(pose)
        gaps = np.array([wrap(t - v) if p.angular else t - v
                         for t, v, p in zip(targets, begin_values, parameters, strict=True)])
        size = self.size
        scales = np.array([max_step if p.angular else max_step * size for p in parameters])
        pose_gap = end_pose - begin_pose
        spans = [*(np.abs(gaps) / scales), *(np.abs(pose_gap[:2]) / (max_step * size)),
                 abs(pose_gap[2]) / max_step]
        far = max(spans, default=0)
        if not far <= MAX_STEPS:
            raise UnreachableError(
                f"{self.mechanism.name}: the target is {far:.3g} continuation steps away (more "
                f"than {MAX_STEPS}, of {math.degrees(max_step):.3g} degrees or "
                f"{max_step:.3g} of the size each): too far from the start to follow")
        steps = max(1, math.ceil(far))
        state, done, fraction = start, 0.0, 1.0 / steps
        while done < 1.0 - 1e-12:
            nxt = min(1.0, done + fraction)
            trial = State(state.z, begin_pose + nxt * pose_gap)
            solved = self._newton(trial, parameters, begin_values + nxt * gaps)
            if solved is None:
                fraction /= 2
                if fraction < 1e-2 / steps:
                    reached = ", ".join(
                        f"{p.name} = {p.format(v)}" for p, v in zip(
                            parameters, (begin_values + done * gaps) * self._unit(parameters),
                            strict=True))
                    raise UnreachableError(
                        f"{self.mechanism.name} cannot be assembled past {reached}"
                        + (" with the platform moved" if pose is not None else "")
                        + ": the target is out of reach (a link would have to stretch, or "
                        "the path crosses a singularity of the self-motion)")
                continue
            state, done = solved, nxt
            fraction = min(1.0 / steps, fraction * 2)
        return state

    def range_of(self, parameter: Parameter) -> tuple[float, float] | None:
        """Return the range the file gives the link or joint behind ``parameter`` (or None).

        Parameters
        ----------
        parameter : Parameter
            A joint variable.

        Returns
        -------
        (float, float) or None
            Its range.

        Examples
        --------
        >>> import icrgraph
        >>> model = PositionModel(icrgraph.load("3rpr"))
        >>> model.range_of(model.actuators[0])
        (1.0, 12.0)
        """
        m = self.mechanism
        holder = m.link(parameter.name) if parameter.kind == "length" else (
            m.joint(parameter.name))
        return holder.range

    def _checked(self, state: State) -> list[tuple[Parameter, tuple[float, float], Array, Array]]:
        """For each ranged actuator: its range, its values and whether each is inside.

        The values ``(N,)`` have angles brought into the range's turn.
        """
        values = self.actuator_values(state)
        batch = values if values.ndim == 2 else values[None]
        out = []
        for k, parameter, bounds in self._ranged:
            low, high = bounds
            value = batch[:, k]
            if parameter.angular:
                value = low + (value - low) % (2 * math.pi)
            out.append((parameter, bounds, value,
                        (value >= low - 1e-9) & (value <= high + 1e-9)))
        return out

    @cached_property
    def _ranged(self) -> list[tuple[int, Parameter, tuple[float, float]]]:
        """The actuators with a range: their index, parameter and range."""
        found = [(k, p, self.range_of(p)) for k, p in enumerate(self.actuators)]
        return [(k, p, bounds) for k, p, bounds in found if bounds is not None]

    def in_range(self, state: State) -> Array:
        """Whether every actuator is inside its range, per element of a batch (or one).

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray of bool or bool
            Whether every actuator is inside its range.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> bool(model.in_range(state))
        True
        """
        ok = np.ones(len(self.as_batch(state)[0]), dtype=bool)
        for _, _, _, inside in self._checked(state):
            ok &= inside
        return ok if state.z.ndim == 2 else bool(ok[0])

    def out_of_range(self, state: State) -> list[str]:
        """Why ``state`` (one configuration) leaves an actuator range (empty if it does not).

        Parameters
        ----------
        state : State
            One configuration.

        Returns
        -------
        list of str
            One sentence per actuator out of its range.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.out_of_range(state)
        []
        """
        reasons = []
        for parameter, (low, high), value, inside in self._checked(state):
            if not inside[0]:
                what = "length" if parameter.kind == "length" else parameter.kind
                reasons.append(
                    f"{parameter.name} {what} {parameter.format(float(value[0]))} is outside "
                    f"its range [{parameter.format(low)}, {parameter.format(high)}]")
        return reasons
