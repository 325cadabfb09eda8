"""Joint kinds: everything that depends on what kind a joint is, in one place.

Each kind is a class in :data:`KINDS`, looked up by the ``type`` a mechanism file gives. A kind
declares its freedoms (Grübler's f: the relative motions it allows), its joint variable (the
angle or slide an actuator drives), what its primary centre is (a point, a point at infinity
or a line on which the centre lies), whether it has an axis and how many links it may join;
it writes its velocity-constraint rows (3 - f of them) and its primary centre. A new kind is
one class here, its entry in the JSON Schema, and its tests.

The velocity constraints act on body twists ``(ω, vx, vy)``, the velocity of the body point at
the origin; a body point p moves at ``(vx - ω p_y, vy + ω p_x)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from .chain import Chain, Pair

__all__ = ["KINDS", "Gear", "JointKind", "PinInSlot", "Prismatic", "Revolute", "Rolling",
           "kind"]

Array = npt.NDArray[np.float64]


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
        normal to the slide) or ``"line"`` (the common normal: the centre lies on it).
    axis : bool
        Whether it has an axis (a slide or slot direction) in the file.
    max_links : int or None
        How many links it may join (None: any, a multiple joint).
    """

    code: ClassVar[str]
    title: ClassVar[str]
    freedoms: ClassVar[int]
    variable: ClassVar[str | None]
    centre: ClassVar[str]
    axis: ClassVar[bool] = False
    max_links: ClassVar[int | None] = 2

    @property
    def constraints(self) -> int:
        """Velocity-constraint rows a pair of this kind writes: 3 - freedoms."""
        return 3 - self.freedoms

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's ``at`` is a point fixed in ``link`` (a pin of it, one of the
        points that give the link its shape)."""
        return False

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        """Whether the joint's axis is a direction fixed in ``link``."""
        return False

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        """Write the pair's constraint rows into ``rows`` ``(rows, 3 * bodies, N)`` (batch
        axis last) from row ``start``."""
        raise NotImplementedError

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        """The primary centre ``(N, 3)``, homogeneous: a point, or a line for ``"line"``."""
        raise NotImplementedError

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
    """Two rows: the two bodies' velocities at (x, y) are equal, v_b(p) - v_a(p) = 0 with
    v(p) = (vx - omega y, vy + omega x)."""
    a, b = pair.bodies
    for body, sign in ((b, 1.0), (a, -1.0)):
        rows[start, 3 * body] = -sign * y
        rows[start, 3 * body + 1] = sign
        rows[start + 1, 3 * body] = sign * x
        rows[start + 1, 3 * body + 2] = sign


class Revolute(JointKind):
    """A pin: the two links turn about a common point (a multiple joint of k links is k - 1
    pairs at one pin)."""

    code = "R"
    title = "revolute"
    freedoms = 1
    variable = "angle"
    centre = "point"
    max_links = None

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link in links

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        _pin_rows(rows, start, pair, points[:, pair.point, 0], points[:, pair.point, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(points[:, pair.point])


class Prismatic(JointKind):
    """A slide: the second link (the slider) translates along an axis fixed in the first."""

    code = "P"
    title = "prismatic"
    freedoms = 1
    variable = "slide"
    centre = "direction"
    axis = True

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


class PinInSlot(JointKind):
    """A pin on the second link running in a straight slot of the first: the slot is the line
    through ``at`` along ``axis``, and the pin is at ``at`` in the file's configuration. The
    pin may turn and slide (two freedoms); its centre lies on the line through the pin
    normal to the slot."""

    code = "slot"
    title = "pin in slot"
    freedoms = 2
    variable = None
    centre = "line"
    axis = True

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[1]   # the pin is a point of the second link

    def fixes_axis(self, links: tuple[str, ...], link: str) -> bool:
        return link == links[0]   # the slot is a line of the first

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        direction, _ = chain.slide(pair, points, axes)
        pin = points[:, pair.point]
        _velocity_along(rows, start, pair, pin[:, 0], pin[:, 1], -direction[:, 1],
                        direction[:, 0])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        # the points x with d·x = d·p: the normal to the slot through the pin
        direction, _ = chain.slide(pair, points, axes)
        pin = points[:, pair.point]
        return np.stack([direction[:, 0], direction[:, 1],
                         -(direction * pin).sum(axis=-1)], axis=-1)


class Rolling(Revolute):
    """Two circular profiles rolling on each other without slipping (friction wheels, the
    pitch circles of gears): ``at`` is the contact point, ``centres`` the pins at the two
    profiles' centres (one of each link) and ``radii`` their radii (negative for an internal,
    concave profile, as a ring gear's). At the instant, the links' relative velocity vanishes
    at the contact point: the constraints and the centre of a pin there (one freedom, as the
    issue of rolling without slip has it); the contact point moves along both profiles, so
    it is a point of neither link."""

    code = "rolling"
    title = "rolling contact"
    variable = None
    max_links = 2

    def fixes_point(self, links: tuple[str, ...], link: str) -> bool:
        return False

    def write(self, rows: Array, start: int, pair: Pair, chain: Chain, points: Array,
              axes: Array) -> None:
        contact = pair.contact(points)
        _pin_rows(rows, start, pair, contact[:, 0], contact[:, 1])

    def primary(self, pair: Pair, chain: Chain, points: Array, axes: Array) -> Array:
        return _homogeneous(pair.contact(points))


class Gear(JointKind):
    """A gear mesh: the pitch circles of two gears (``centres``: the pins at their centres,
    one of each link; ``radii``, negative for an internal gear) touch at the pitch point
    ``at``. The teeth roll and slide: two freedoms, one constraint (no slip along the
    common tangent; the centre distance is the links' to hold). Its centre is the pitch
    point."""

    code = "gear"
    title = "gear mesh"
    freedoms = 2
    variable = None
    centre = "point"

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


#: Every joint kind, by its ``type`` in a mechanism file.
KINDS: dict[str, JointKind] = {k.code: k for k in (Revolute(), Prismatic(), PinInSlot(),
                                                   Rolling(), Gear())}


def kind(code: str) -> JointKind:
    """The joint kind of a file's ``type``.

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
