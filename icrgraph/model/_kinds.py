"""The joint kinds, one class each, and :data:`KINDS`, the registry a file's ``type`` looks up.

A new kind is one class here (a subclass of :class:`~icrgraph.model.JointKind`, whose
docstrings say what each method is), its entry in :data:`KINDS` and in the JSON Schema, and its
tests.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import ClassVar

import numpy as np

from icrgraph._types import Array
from icrgraph.geometry import wrap
from icrgraph.model._joints import (
    Chain,
    JointKind,
    Mechanism,
    Pair,
    PositionModel,
    Profile,
    Variable,
)
from icrgraph.model._parts import Joint

__all__ = ["KINDS", "Cam", "Gear", "PinInSlot", "Point", "Prismatic", "Revolute", "Rolling", "kind"]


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
    variable: ClassVar[Variable | None] = "angle"
    centre = "point"
    max_links: ClassVar[int | None] = None
    compiled: ClassVar[int | None] = 0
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
        _pin_rows(rows, start, pair, points[:, pair.pin, 0], points[:, pair.pin, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(points[:, pair.pin])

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
        pin = points[:, pair.pin]
        _velocity_along(rows, start, pair, pin[:, 0], pin[:, 1], -direction[:, 1],
                        direction[:, 0])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        # the points x with d·x = d·p: the normal to the slot through the pin
        direction, _ = chain.slide(pair, points, axes)
        return _normal_line(direction, points[:, pair.pin])

    def line(self, pair: Pair) -> tuple[str, int, int]:
        return ("normal", pair.pin, pair.slide_axis)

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
    variable: ClassVar[Variable | None] = None
    max_links: ClassVar[int | None] = 2
    compiled: ClassVar[int | None] = None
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


def _carrier(m: Mechanism, joint: Joint) -> str | None:
    """Return the link (not a profile's own) holding both profiles' centres, ground first."""
    if not joint.centres:
        return None
    first, second = (set(m.joints[m.joint_index(c)].links) for c in joint.centres)
    common = (first & second) - set(joint.links)
    if m.ground in common:
        return m.ground
    return min(common) if common else None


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
    carrier = _carrier(m, joint)
    if carrier is not None:
        # The line of the centres is fixed in the link that holds both (the ground, or a
        # planet's arm): its turn is that link's, continuous however far it goes round (the
        # angle of the line itself, wrapped, jumped by 2π r_a / r_b past half a turn).
        _, turn, kc = model.pose(z, platform, carrier)
        dphi = np.zeros_like(dd[:, 0])
        if kc is not None:
            dphi[:, kc + 2] = 1.0
    else:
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
        if pair.cam.radius is None:
            direction, _ = chain.slide(pair, points, axes)
            return np.stack([-direction[:, 1], direction[:, 0]], axis=-1)
        w = points[:, pair.pin] - points[:, pair.cam.at]
        norm = np.hypot(w[:, 0], w[:, 1])[:, None]
        return w / np.where(norm > 0, norm, 1.0)

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        n = self.normal(pair, chain, points, axes)
        at = points[:, pair.pin]
        _velocity_along(rows, start, pair, at[:, 0], at[:, 1], n[:, 0], n[:, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        n = self.normal(pair, chain, points, axes)
        return _normal_line(np.stack([n[:, 1], -n[:, 0]], axis=-1), points[:, pair.pin])

    def line(self, pair: Pair) -> tuple[str, int, int]:
        if pair.cam.radius is None:
            return ("normal", pair.pin, pair.slide_axis)
        return ("join", pair.pin, pair.cam.at)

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
