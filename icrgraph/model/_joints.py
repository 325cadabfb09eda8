"""Joint kinds: everything that depends on what kind a joint is, in one place.

Each kind is a class in :data:`KINDS`, looked up by the ``type`` a mechanism file gives. A kind
declares its freedoms (Grübler's f: the relative motions it allows), its joint variable (the
angle or slide an actuator drives), what its primary centre is (a point, a point at infinity
or a line on which the centre lies), whether it has an axis and how many links it may join;
it writes its velocity-constraint rows (3 - f of them), its primary centre and its position
equations (on a :class:`~icrgraph.kinematics.PositionModel`). A new kind is one class here,
its entry in the JSON Schema, and its tests.

The velocity constraints act on body twists ``(ω, vx, vy)``, the velocity of the body point at
the origin; a body point p moves at ``(vx - ω p_y, vy + ω p_x)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, ClassVar, Protocol

import numpy as np
import numpy.typing as npt

from icrgraph.geometry import wrap
from icrgraph.model._parts import Joint

__all__ = ["KINDS", "Cam", "Gear", "JointKind", "PinInSlot", "Point", "Prismatic", "Profile",
           "Revolute", "Rolling", "kind"]

Array = npt.NDArray[np.float64]


# What a kind reads of the layers above it, as protocols: a kind is written once, here, and the
# chain (structure), the position model (kinematics) and the mechanism pass themselves in,
# without this module importing any of them.
class Mechanism(Protocol):
    """What a kind reads of a mechanism (:class:`~icrgraph.model.Mechanism`)."""

    @property
    def joints(self) -> Sequence[Any]: ...

    def joint_index(self, name: str) -> int: ...


class Pair(Protocol):
    """What a kind reads of a chain's pair (:class:`~icrgraph.structure.Pair`)."""

    @property
    def bodies(self) -> tuple[int, int]: ...
    @property
    def point(self) -> int | None: ...
    @property
    def axis_joint(self) -> int | None: ...
    @property
    def profile(self) -> Profile | None: ...

    def contact(self, points: Array) -> Array: ...


class Chain(Protocol):
    """What a kind reads of a kinematic chain (:class:`~icrgraph.structure.Chain`)."""

    @property
    def pairs(self) -> Sequence[Any]: ...

    def slide(self, pair: Any, points: Array, axes: Array) -> Array: ...


class PositionModel(Protocol):
    """What a kind reads of a position model (:class:`~icrgraph.kinematics.PositionModel`)."""

    mechanism: Any
    rigid: list[str]
    unknowns: int
    scale: float
    reference: Array
    reference_axes: Array

    def pose(self, z: Array, platform: Array, body: str) -> tuple[Array, Array, int | None]: ...

    def body_point(self, z: Array, platform: Array, body: str, p: Array,
                   jacobian: bool = True) -> tuple[Array, Any]: ...

    def joint_point(self, z: Array, platform: Array, j: int,
                    jacobian: bool = True) -> tuple[Array, Any]: ...

    def body_code(self, body: str) -> int: ...


class JointKind:
    """What a kind of joint is (one instance per kind, in :data:`KINDS`).

    Attributes
    ----------
    code : str
        The ``type`` of the joint in a mechanism file.
    title : str
        Its name in words.
    freedoms : int
        The relative freedoms it allows: Grübler's f (1 for R and P, 2 for a pin in a slot).
    variable : str or None
        The joint variable an actuator on it drives: ``"angle"`` or ``"slide"``.
    centre : str
        Its primary centre: ``"point"`` (the pin), ``"direction"`` (a point at infinity,
        normal to the slide), ``"line"`` (the common normal: the centre lies on it) or
        ``"none"`` (a point of one link, which joins no pair).
    axis : bool
        Whether it has an axis (a slide or slot direction) in the file.
    max_links : int or None
        How many links it may join (None: any, a multiple joint).
    min_links : int
        How many it must join (1 for a point, which joins nothing).

    Examples
    --------
    >>> cam = KINDS["cam"]
    >>> cam.freedoms, cam.constraints, cam.centre
    (2, 1, 'line')
    >>> sorted(KINDS)
    ['P', 'R', 'cam', 'gear', 'point', 'rolling', 'slot']
    """

    code: ClassVar[str]
    title: ClassVar[str]
    freedoms: ClassVar[int]
    variable: ClassVar[str | None]
    centre: ClassVar[str]
    axis: ClassVar[bool] = False
    max_links: ClassVar[int | None] = 2
    min_links: ClassVar[int] = 2
    #: how a line-valued centre is said, ``{}`` the joint's name
    line_words: ClassVar[str] = ""
    #: its code in the compiled kernels' pair tables (0 R, 1 P, 2 slot); None: not compiled
    compiled: ClassVar[int | None] = None
    #: whether it is a pin of its links, as an actuated length's two ends must be
    pin: ClassVar[bool] = False
    #: whether its ``at`` is a contact that follows its profiles (a point of neither link)
    contact: ClassVar[bool] = False
    #: whether it carries profiles (circles, faces), which must be on rigid links
    profiled: ClassVar[bool] = False
    #: the fields of a mechanism file that only this kind has (besides type, links, at)
    fields: ClassVar[tuple[str, ...]] = ()

    @property
    def constraints(self) -> int:
        """Velocity-constraint rows a pair of this kind writes: 3 - freedoms."""
        return 3 - self.freedoms

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's ``at`` is a point fixed in ``link``.

        A pin of it: one of the points that give the link its shape.

        Parameters
        ----------
        links : tuple of str
            The joint's links.
        link : str
            A link.

        Returns
        -------
        bool
            Whether the joint's point is fixed in that link.

        Examples
        --------
        >>> KINDS["R"].fixes_point(("1", "2"), "2"), KINDS["slot"].fixes_point(("3", "2"), "3")
        (True, False)
        """
        return False

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's axis is a direction fixed in ``link``.

        Parameters
        ----------
        links : tuple of str
            The joint's links.
        link : str
            A link.

        Returns
        -------
        bool
            Whether its axis is fixed in that link.

        Examples
        --------
        >>> KINDS["slot"].fixes_axis(("3", "2"), "3")
        True
        """
        return False

    def outlines(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's ``at`` is one of the points a drawing of ``link`` joins.

        Its pins, and the pin in a slot of it.

        Parameters
        ----------
        links : tuple of str
            The joint's links.
        link : str
            A link.

        Returns
        -------
        bool
            Whether a drawing of the link joins its point.

        Examples
        --------
        >>> KINDS["slot"].outlines(("3", "2"), "3")
        True
        """
        return self.fixes_point(links, link)

    def carries(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's ``at`` moves with ``link``.

        A pin of it, or the point of a slider, of a pin in a slot or of a cam's follower.

        Parameters
        ----------
        links : tuple of str
            The joint's links.
        link : str
            A link.

        Returns
        -------
        bool
            Whether its point moves with that link.

        Examples
        --------
        >>> KINDS["P"].carries(("1", "3"), "3"), KINDS["P"].carries(("1", "3"), "1")
        (True, False)
        """
        return self.fixes_point(links, link) or (self.axis and link == links[1])

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        """Write the pair's constraint rows into ``rows`` ``(rows, 3 * bodies, N)`` from ``start``.

        The batch axis is last.

        Parameters
        ----------
        rows : ndarray, shape (rows, 3 * bodies, N)
            The constraint rows, batch axis last.
        start : int
            The pair's first row.
        pair : Pair
            The pair.
        chain : Chain
            Its chain.
        points, axes : ndarray, shape (N, joints, 2)
            Joint positions and slide directions.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> import numpy as np
        >>> rows = np.zeros((1, 9, 1))
        >>> KINDS["cam"].write(rows, 0, cam, chain, m.points[None], m.axes[None])
        >>> bool(np.abs(rows).sum() > 0)
        True
        """
        raise NotImplementedError

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        """Return the primary centre ``(N, 3)``, homogeneous: a point, or a line for ``"line"``.

        Parameters
        ----------
        pair : Pair
            The pair.
        chain : Chain
            Its chain.
        points, axes : ndarray, shape (N, joints, 2)
            Joint positions and slide directions.

        Returns
        -------
        ndarray, shape (N, 3)
            The primary centre (a point, or a line).

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> KINDS["cam"].primary(cam, chain, m.points[None], m.axes[None]).shape
        (1, 3)
        """
        raise NotImplementedError

    def line(self, pair: Pair) -> tuple[str, int, int]:
        """Say what a ``"line"`` primary centre is, for closed forms and compiled programs.

        ``("normal", p, a)``, the line through joint p's point normal to joint a's axis, or
        ``("join", p, q)``, the line through joints p's and q's points.

        Parameters
        ----------
        pair : Pair
            A pair of a line-valued kind.

        Returns
        -------
        (str, int, int)
            How the line is made, and from which joints.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> KINDS["cam"].line(cam)                      # through K and C
        ('join', 2, 1)
        """
        raise NotImplementedError(f"a {self.title} has no line for its centre")

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        """Write the joint's position equations on ``model`` (joint ``j``), in the model's frame.

        Residuals ``(N, k)`` and their Jacobian ``(N, k, unknowns)``, or None if it writes none (a
        pin held by one rigid link only).

        Parameters
        ----------
        model : PositionModel
            The position model.
        j : int
            The joint.
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.

        Returns
        -------
        tuple of ndarray or None
            Residuals ``(N, k)`` and their Jacobian ``(N, k, n)``.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> from icrgraph.kinematics import PositionModel
        >>> model = PositionModel(m, driven=True)
        >>> z, platform = model.as_batch(model.initial)
        >>> [a.shape for a in KINDS["cam"].equations(model, 2, z, platform)]
        [(1, 1), (1, 1, 6)]
        """
        raise NotImplementedError

    def profile(self, mechanism: Mechanism, j: int) -> Profile | None:
        """Return what a pair of this kind carries besides its point and axis (a cam's profile).

        Parameters
        ----------
        mechanism : Mechanism
            The mechanism.
        j : int
            The joint.

        Returns
        -------
        Profile or None
            A cam's profile.

        Examples
        --------
        >>> import icrgraph
        >>> KINDS["cam"].profile(icrgraph.load("cam-follower"), 2)
        Profile(at=1, radius=2.5, roller=0.5)
        """
        return None

    def configured(self, mechanism: Mechanism, j: int, points: Array, axes: Array) -> Joint:
        """Move joint ``j`` of ``mechanism`` to the configuration of ``points`` and ``axes``.

        Each ``(joints, 2)``.

        Parameters
        ----------
        mechanism : Mechanism
            The mechanism.
        j : int
            The joint.
        points, axes : ndarray, shape (joints, 2)
            The new configuration.

        Returns
        -------
        Joint
            The joint there.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("fourbar")
        >>> KINDS["R"].configured(m, 0, m.points + 1.0, m.axes).at
        (1.0, 1.0)
        """
        joint = mechanism.joints[j]
        axis = (float(axes[j, 0]), float(axes[j, 1])) if self.axis else None
        return replace(joint, at=(float(points[j, 0]), float(points[j, 1])), axis=axis)

    def newton_rows(self, model: PositionModel, j: int
                    ) -> list[tuple[tuple[int, int, int, int], list[float]]] | None:
        """Write the joint's equations as rows of the compiled Newton iteration's tables.

        The tables of :meth:`~icrgraph.kinematics.PositionModel.newton_tables`, each row a code row
        and six numbers, two equations a row; None if the compiled iteration cannot write them.

        Parameters
        ----------
        model : PositionModel
            The position model.
        j : int
            The joint.

        Returns
        -------
        list or None
            The rows, or None where the compiled iteration cannot write the kind.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.kinematics import PositionModel
        >>> model = PositionModel(icrgraph.load("cam-follower"), driven=True)
        >>> KINDS["cam"].newton_rows(model, 2) is None, len(KINDS["P"].newton_rows(model, 3))
        (True, 1)
        """
        return None

    def __repr__(self) -> str:
        return f"<joint kind {self.code}: {self.title}>"


def _velocity_along(rows: Array, row: int, pair: Pair, x: Array, y: Array, nx: Array,
                    ny: Array) -> None:
    """Row: the velocity of the second body relative to the first at (x, y), along n, is 0."""
    a, b = pair.bodies
    for body, sign in ((b, 1.0), (a, -1.0)):
        rows[row, 3 * body] = sign * (nx * -y + ny * x)
        rows[row, 3 * body + 1] = sign * nx
        rows[row, 3 * body + 2] = sign * ny


def _homogeneous(xy: Array) -> Array:
    """Points ``(N, 2)`` as homogeneous points ``(N, 3)``."""
    return np.concatenate([xy, np.ones((xy.shape[0], 1))], axis=-1)


def _pin_rows(rows: Array, start: int, pair: Pair, x: Array, y: Array) -> None:
    """Write two rows: the two bodies' velocities at (x, y) are equal.

    v_b(p) - v_a(p) = 0 with v(p) = (vx - omega y, vy + omega x).
    """
    a, b = pair.bodies
    for body, sign in ((b, 1.0), (a, -1.0)):
        rows[start, 3 * body] = -sign * y
        rows[start, 3 * body + 1] = sign
        rows[start + 1, 3 * body] = sign * x
        rows[start + 1, 3 * body + 2] = sign


class Revolute(JointKind):
    """A pin: the two links turn about a common point.

    A multiple joint of k links is k - 1 pairs at one pin.

    Examples
    --------
    >>> KINDS["R"].freedoms, KINDS["R"].centre
    (1, 'point')
    """

    code = "R"
    title = "revolute"
    freedoms = 1
    variable = "angle"
    centre = "point"
    max_links = None
    compiled = 0
    pin = True

    def newton_rows(self, model: PositionModel, j: int
                    ) -> list[tuple[tuple[int, int, int, int], list[float]]] | None:
        owners = [name for name in model.mechanism.joints[j].links if name in model.rigid]
        return [((0, model.body_code(owners[0]), model.body_code(other), j), [0.0] * 6)
                for other in owners[1:]]

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link in links

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        _pin_rows(rows, start, pair, points[:, pair.point, 0], points[:, pair.point, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(points[:, pair.point])

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        # the bodies sharing the pin agree on where it is
        owners = [name for name in model.mechanism.joints[j].links if name in model.rigid]
        if len(owners) < 2:
            return None   # the pin of actuated lengths alone: its own unknowns place it
        p, jp = model.body_point(z, platform, owners[0], model.reference[j])
        rows, jacs = [], []
        for other in owners[1:]:
            q, jq = model.body_point(z, platform, other, model.reference[j])
            rows.append(q - p)
            jacs.append(jq - jp)
        return np.concatenate(rows, axis=1), np.concatenate(jacs, axis=1)


def _on_line(model: PositionModel, j: int, z: Array, platform: Array, point: Array,
             anchor: Array, offset: float, turns: bool) -> tuple[Array, Array]:
    """Hold a point of the second link at ``offset`` from a line of the first.

    ``point`` (reference) is kept at ``offset`` from the line through ``anchor`` (reference) along
    the joint's axis; with ``turns`` false, the two links also keep their relative angle (a slide).
    """
    guide, slider = model.mechanism.joints[j].links
    _, thg, kg = model.pose(z, platform, guide)
    _, ths, ks = model.pose(z, platform, slider)
    jac = np.zeros((len(z), 2, model.unknowns))
    if ks is not None:
        jac[:, 0, ks + 2] += 1.0
    if kg is not None:
        jac[:, 0, kg + 2] -= 1.0
    ps, jps = model.body_point(z, platform, slider, point)
    pg, jpg = model.body_point(z, platform, guide, anchor)
    n0 = np.array([-model.reference_axes[j][1], model.reference_axes[j][0]])
    c, s = np.cos(thg), np.sin(thg)
    normal = np.stack([c * n0[0] - s * n0[1], s * n0[0] + c * n0[1]], axis=-1)
    w = ps - pg
    jac[:, 1] = np.einsum("nk,nkj->nj", normal, jps - jpg)
    if kg is not None:
        jac[:, 1, kg + 2] += w[:, 0] * -normal[:, 1] + w[:, 1] * normal[:, 0]
    gap = (w * normal).sum(-1) - offset
    if turns:
        return gap[:, None], jac[:, 1:]
    return np.stack([ths - thg, gap], axis=-1), jac


class Prismatic(JointKind):
    """A slide: the second link (the slider) translates along an axis fixed in the first.

    Examples
    --------
    >>> KINDS["P"].freedoms, KINDS["P"].centre
    (1, 'direction')
    """

    code = "P"
    title = "prismatic"
    freedoms = 1
    variable = "slide"
    centre = "direction"
    axis = True
    compiled = 1
    fields = ("axis",)

    def newton_rows(self, model: PositionModel, j: int
                    ) -> list[tuple[tuple[int, int, int, int], list[float]]] | None:
        guide, slider = model.mechanism.joints[j].links
        u = model.reference_axes[j]
        return [((1, model.body_code(guide), model.body_code(slider), j),
                 [-float(u[1]), float(u[0]), 0.0, 0.0, 0.0, 0.0])]

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        return link in links   # guide and slider never turn relative to each other

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        a, b = pair.bodies
        for body, sign in ((b, 1.0), (a, -1.0)):   # no relative turn
            rows[start, 3 * body] = sign
        direction, anchor = chain.slide(pair, points, axes)
        _velocity_along(rows, start + 1, pair, anchor[:, 0], anchor[:, 1], -direction[:, 1],
                        direction[:, 0])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        direction, _ = chain.slide(pair, points, axes)
        return np.stack([-direction[:, 1], direction[:, 0], np.zeros(direction.shape[0])],
                        axis=-1)

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        # no relative turn, and the slider's point on the guide's line
        a = model.reference[j]
        return _on_line(model, j, z, platform, a, a, 0.0, turns=False)


class PinInSlot(JointKind):
    """A pin on the second link running in a straight slot of the first.

    The slot is the line through ``at`` along ``axis``, and the pin is at ``at`` in the file's
    configuration. The pin may turn and slide (two freedoms); its centre lies on the line through
    the pin normal to the slot.

    Examples
    --------
    >>> KINDS["slot"].freedoms, KINDS["slot"].centre
    (2, 'line')
    """

    code = "slot"
    title = "pin in slot"
    line_words = "the normal to slot {} through its pin"
    compiled = 2
    fields = ("axis",)
    freedoms = 2
    variable = None
    centre = "line"
    axis = True

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[1]   # the pin is a point of the second link

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[0]   # the slot is a line of the first

    def outlines(self, links: tuple[str, ...], link: str) -> bool:
        return link in links      # the pin, and where the slotted link's slot holds it

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        direction, _ = chain.slide(pair, points, axes)
        pin = points[:, pair.point]
        _velocity_along(rows, start, pair, pin[:, 0], pin[:, 1], -direction[:, 1],
                        direction[:, 0])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        # the points x with d·x = d·p: the normal to the slot through the pin
        direction, _ = chain.slide(pair, points, axes)
        return _normal_line(direction, points[:, pair.point])

    def line(self, pair: Pair) -> tuple[str, int, int]:
        return ("normal", pair.point, pair.axis_joint)

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        # the pin on the slot's line
        a = model.reference[j]
        return _on_line(model, j, z, platform, a, a, 0.0, turns=True)


def _normal_line(direction: Array, point: Array) -> Array:
    """Return the line ``(N, 3)`` through ``point`` normal to ``direction``: d·x = d·p."""
    return np.stack([direction[:, 0], direction[:, 1], -(direction * point).sum(axis=-1)],
                    axis=-1)


class Rolling(Revolute):
    """Two circular profiles rolling on each other without slipping.

    Friction wheels, or the pitch circles of gears: ``at`` is the contact point, ``centres`` the
    pins at the two profiles' centres (one of each link) and ``radii`` their radii (negative for an
    internal, concave profile, as a ring gear's). At the instant, the links' relative velocity
    vanishes at the contact point: the constraints and the centre of a pin there (one freedom, as
    the issue of rolling without slip has it); the contact point moves along both profiles, so it is
    a point of neither link.

    Examples
    --------
    >>> KINDS["rolling"].freedoms, KINDS["rolling"].centre
    (1, 'point')
    """

    code = "rolling"
    title = "rolling contact"
    variable = None
    max_links = 2
    compiled = None
    pin = False
    contact = True
    profiled = True
    fields = ("centres", "radii")

    def newton_rows(self, model: PositionModel, j: int
                    ) -> list[tuple[tuple[int, int, int, int], list[float]]] | None:
        return None

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return False

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        contact = pair.contact(points)
        _pin_rows(rows, start, pair, contact[:, 0], contact[:, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(pair.contact(points))

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        return _contact_equations(model, j, z, platform, touching=True)


def _contact_equations(model: PositionModel, j: int, z: Array, platform: Array,
                       touching: bool) -> tuple[Array, Array]:
    """Write a gear mesh's equation and, with ``touching``, its profiles held together.

    The mesh: no slip, r_a (θ_a - Δφ) + r_b (θ_b - Δφ) = 0, Δφ the turn of the line of the centres;
    a rolling contact also holds |c_b - c_a| = |r_a + r_b|, in model units. Returns ``(N, 1 or 2)``
    and their Jacobian.
    """
    m = model.mechanism
    joint = m.joints[j]
    a, b = joint.links
    ra, rb = joint.radii
    ja, jb = (m.joint_index(c) for c in joint.centres)
    pa, dpa = model.joint_point(z, platform, ja)
    pb, dpb = model.joint_point(z, platform, jb)
    d, dd = pb - pa, dpb - dpa                                   # (N, 2), (N, 2, n)
    norm2 = (d * d).sum(-1)
    phi = np.arctan2(d[:, 1], d[:, 0])
    dphi = (d[:, 0, None] * dd[:, 1] - d[:, 1, None] * dd[:, 0]) / norm2[:, None]
    ref = model.reference[jb] - model.reference[ja]
    turn = wrap(phi - math.atan2(ref[1], ref[0]))
    _, tha, ka = model.pose(z, platform, a)
    _, thb, kb = model.pose(z, platform, b)
    residual = [ra * (tha - turn) + rb * (thb - turn)]
    jac = -(ra + rb) * dphi
    if ka is not None:
        jac[:, ka + 2] += ra
    if kb is not None:
        jac[:, kb + 2] += rb
    jacs = [jac]
    if touching:
        length = np.sqrt(norm2)
        residual.append(length - abs(ra + rb) / model.scale)
        jacs.append((d[:, 0, None] * dd[:, 0] + d[:, 1, None] * dd[:, 1]) / length[:, None])
    return np.stack(residual, axis=-1), np.stack(jacs, axis=1)


class Gear(JointKind):
    """A gear mesh: the pitch circles of two gears touch at the pitch point ``at``.

    ``centres`` are the pins at their centres, one of each link; ``radii`` are negative for an
    internal gear. The teeth roll and slide: two freedoms, one constraint (no slip along the common
    tangent; the centre distance is the links' to hold). Its centre is the pitch point.

    Examples
    --------
    >>> KINDS["gear"].freedoms, KINDS["gear"].centre
    (2, 'point')
    """

    code = "gear"
    title = "gear mesh"
    freedoms = 2
    variable = None
    centre = "point"
    contact = True
    profiled = True
    fields = ("centres", "radii")

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        # the pitch point's relative velocity along the tangent (normal to the centres' line)
        direction, _ = chain.slide(pair, points, axes)
        pitch = pair.contact(points)
        _velocity_along(rows, start, pair, pitch[:, 0], pitch[:, 1], -direction[:, 1],
                        direction[:, 0])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(pair.contact(points))

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return False

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        return _contact_equations(model, j, z, platform, touching=False)


class Point(JointKind):
    """A point of one link that joins nothing: no freedoms, no constraints, no pair.

    It places what a link carries besides its joints: the centre of a cam's circular profile, a
    point of its flat face, or any point to follow as the mechanism moves.

    Examples
    --------
    >>> KINDS["point"].freedoms, KINDS["point"].max_links
    (0, 1)
    """

    code = "point"
    title = "point"
    freedoms = 0
    variable = None
    centre = "none"
    max_links = 1
    min_links = 1

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link in links

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        return None   # placed by its link, like a pin of one link

    def newton_rows(self, model: PositionModel, j: int
                    ) -> list[tuple[tuple[int, int, int, int], list[float]]] | None:
        return []


@dataclass(frozen=True)
class Profile:
    """A cam's profile on its first link: a circle, or a flat face.

    A circle of ``radius`` about joint ``at``'s point, or a flat face (``radius`` None) through it
    along the cam joint's axis; ``roller`` is the radius of the follower's circle (0 for a point).

    Attributes
    ----------
    at : int
        The joint at the circle's centre, or on the face.
    radius : float or None
        The circle's radius; None for a flat face.
    roller : float
        The follower's radius.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> chain = kinematic_chain(icrgraph.load("cam-follower"), actuators="free")
    >>> chain.pairs[1].profile.radius, chain.pairs[1].profile.roller
    (2.5, 0.5)
    """

    at: int
    radius: float | None
    roller: float


class Cam(JointKind):
    """A cam contact: the follower's circle sliding and rolling on a profile of the first link.

    The follower's circle is ``radius`` about ``at``, a point of the second link (0 for a knife edge
    or a point). The profile is a circle (``profile: {centre: POINT, radius: R}``) or a flat face
    (``profile: {point: POINT, axis: [ux, uy]}``), POINT a point or pin of the first link. Two
    freedoms, one constraint: no relative velocity along the common normal (the line through ``at``
    normal to the face, or through the circle's centre), on which the centre lies. A roller on a
    flat face is a pin in a slot offset by the roller's radius.

    Examples
    --------
    >>> KINDS["cam"].freedoms, KINDS["cam"].fields
    (2, ('radius', 'profile'))
    """

    code = "cam"
    title = "cam contact"
    line_words = "the common normal of cam {}"
    profiled = True
    fields = ("radius", "profile")
    freedoms = 2
    variable = None
    centre = "line"
    axis = True   # a flat face's direction (none for a circle)

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[1]   # the follower's point (its roller's centre)

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[0]

    def profile(self, mechanism: Mechanism, j: int) -> Profile | None:
        joint = mechanism.joints[j]
        return Profile(mechanism.joint_index(joint.profile), joint.profile_radius,
                       joint.radius or 0.0)

    def normal(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        """Return the unit common normal ``(N, 2)`` at the follower's point.

        Parameters
        ----------
        pair : Pair
            The pair.
        chain : Chain
            Its chain.
        points, axes : ndarray, shape (N, joints, 2)
            Joint positions and slide directions.

        Returns
        -------
        ndarray, shape (N, 2)
            The unit common normal at the follower's point.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> KINDS["cam"].normal(cam, chain, m.points[None], m.axes[None])
        array([[0., 1.]])
        """
        if pair.profile.radius is None:
            direction, _ = chain.slide(pair, points, axes)
            return np.stack([-direction[:, 1], direction[:, 0]], axis=-1)
        w = points[:, pair.point] - points[:, pair.profile.at]
        norm = np.hypot(w[:, 0], w[:, 1])[:, None]
        return w / np.where(norm > 0, norm, 1.0)

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        n = self.normal(pair, chain, points, axes)
        at = points[:, pair.point]
        _velocity_along(rows, start, pair, at[:, 0], at[:, 1], n[:, 0], n[:, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        n = self.normal(pair, chain, points, axes)
        return _normal_line(np.stack([n[:, 1], -n[:, 0]], axis=-1), points[:, pair.point])

    def line(self, pair: Pair) -> tuple[str, int, int]:
        if pair.profile.radius is None:
            return ("normal", pair.point, pair.axis_joint)
        return ("join", pair.point, pair.profile.at)

    def equations(self, model: PositionModel, j: int, z: Array, platform: Array
                  ) -> tuple[Array, Array] | None:
        m = model.mechanism
        joint = m.joints[j]
        at = model.reference[j]
        c = m.joint_index(joint.profile)
        if joint.profile_radius is None:   # the roller's centre at its offset from the face
            n0 = np.array([-model.reference_axes[j][1], model.reference_axes[j][0]])
            centre = model.reference[c]
            return _on_line(model, j, z, platform, at, centre, float(n0 @ (at - centre)),
                            turns=True)
        # the roller's centre at its distance from the circle's
        p, jp = model.body_point(z, platform, joint.links[1], at)
        q, jq = model.joint_point(z, platform, c)
        w = p - q
        length = np.hypot(w[:, 0], w[:, 1])
        jac = np.einsum("nk,nkj->nj", w / length[:, None], jp - jq)
        gap = float(np.hypot(*(at - model.reference[c])))
        return (length - gap)[:, None], jac[:, None]

    def configured(self, mechanism: Mechanism, j: int, points: Array, axes: Array) -> Joint:
        moved = super().configured(mechanism, j, points, axes)
        return moved if mechanism.joints[j].profile_radius is None else replace(moved, axis=None)


#: Every joint kind, by its ``type`` in a mechanism file.
KINDS: dict[str, JointKind] = {k.code: k for k in (Revolute(), Prismatic(), PinInSlot(),
                                                   Rolling(), Gear(), Cam(), Point())}


def kind(code: str) -> JointKind:
    """Return the joint kind of a file's ``type``.

    Parameters
    ----------
    code : str
        A key of :data:`KINDS`: ``"R"``, ``"P"``, ``"slot"``, ``"rolling"``, ``"gear"``,
        ``"cam"`` or ``"point"``.

    Returns
    -------
    JointKind
        The kind's one instance.

    Raises
    ------
    KeyError
        If there is no such kind (a file is checked before it gets here).

    Examples
    --------
    >>> kind("slot").freedoms
    2
    """
    return KINDS[code]
