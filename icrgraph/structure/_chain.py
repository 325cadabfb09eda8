"""The kinematic chain of a mechanism: rigid bodies joined by one-freedom pairs.

This is the form every computation works on. A multiple joint of k links becomes k - 1
pairs at one point. A *free* actuated-length link becomes two bodies joined by a slide along
the line of its two pins; a *locked* one is one rigid body, and a locked actuated joint welds
its two links into one body. Which actuators are locked is chosen per call, for all of them
at once or one by one (:func:`locked_actuators`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from icrgraph._memo import memo
from icrgraph.errors import ArgumentError, IcrGraphError, InternalError, UnknownNameError
from icrgraph.model._joints import JointKind, Profile
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism

__all__ = ["ActuatorChoice", "Chain", "Pair", "free_chain", "kinematic_chain", "locked_actuators"]

ActuatorChoice = Literal["auto", "free", "locked"] | Iterable[str]


@dataclass(frozen=True)
class Pair:
    """A joint between two bodies, of kind ``kind`` (a :data:`~icrgraph.model.KINDS` code).

    ``point`` is the index (in the mechanism's joints) of its pin (an R pair, or the pin of a
    pin-in-slot). The slide (or slot) of a P pair is the axis of joint ``axis_joint``, or the
    line through the pins ``axis_pins`` (the slide of an actuated-length link).

    Examples
    --------
    >>> import icrgraph
    >>> pair = kinematic_chain(icrgraph.load("fourbar"), actuators="free").pairs[0]
    >>> pair.kind, pair.bodies, pair.source
    ('R', (0, 1), 'O2')
    """

    kind: str
    bodies: tuple[int, int]
    source: str
    point: int | None = None
    axis_joint: int | None = None
    axis_pins: tuple[int, int] | None = None
    #: a contact's place on the line of its profiles' centres ``axis_pins``: the contact is
    #: at ``c1 + ratio (c2 - c1)`` (r1 / (r1 + r2) of the signed radii)
    ratio: float | None = None
    #: a cam's profile (see :class:`~icrgraph.model.Profile`)
    profile: Profile | None = None

    def contact(self, points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Return a rolling or gear contact's point ``(N, 2)`` where its profiles' centres are.

        Parameters
        ----------
        points : ndarray, shape (N, joints, 2)
            Joint positions.

        Returns
        -------
        ndarray, shape (N, 2)
            The contact point.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("geared-fivebar")
        >>> mesh = next(p for p in kinematic_chain(m, actuators="free").pairs if p.kind == "gear")
        >>> mesh.contact(m.points[None])
        array([[1.6, 0. ]])
        """
        c1, c2 = self.pins
        return points[:, c1] + self.fraction * (points[:, c2] - points[:, c1])

    # The fields a kind leaves empty are None; these read one the kind must have, so that a
    # pair built without it is caught where it is read, as icrgraph's own error.
    @property
    def pin(self) -> int:
        """The index of the pair's pin (``point``) in the mechanism's joints."""
        return _given(self.point, self, "point")

    @property
    def pins(self) -> tuple[int, int]:
        """The two pins ``axis_pins`` whose line carries the pair's slide or contact."""
        return _given(self.axis_pins, self, "axis_pins")

    @property
    def slide_axis(self) -> int:
        """The index of the joint whose axis is the pair's slide (``axis_joint``)."""
        return _given(self.axis_joint, self, "axis_joint")

    @property
    def cam(self) -> Profile:
        """A cam's profile (``profile``)."""
        return _given(self.profile, self, "profile")

    @property
    def fraction(self) -> float:
        """A contact's place on the line of its profiles' centres (``ratio``)."""
        return _given(self.ratio, self, "ratio")

    @property
    def joint_kind(self) -> JointKind:
        """The kind's class instance: its freedoms, constraints and primary centre."""
        return KINDS[self.kind]


_T = TypeVar("_T")


def _given(value: _T | None, pair: Pair, field: str) -> _T:
    if value is None:
        raise InternalError(f"the {pair.kind} pair of joint {pair.source} has no {field}")
    return value


@dataclass(frozen=True)
class Chain:
    """Bodies and pairs of a mechanism, with some actuators locked and some links removed.

    ``bodies[0]`` is the ground. ``members[b]`` lists the mechanism links in body ``b``.
    ``locked`` names the locked actuators (rigid lengths, welded joints); the others are
    free, like any joint.

    Examples
    --------
    >>> import icrgraph
    >>> chain = kinematic_chain(icrgraph.load("fourbar"), actuators="free")
    >>> chain.bodies, chain.grubler
    (('1', '2', '3', '4'), 1)
    """

    mechanism: Mechanism
    bodies: tuple[str, ...]
    members: tuple[tuple[str, ...], ...]
    pairs: tuple[Pair, ...]
    locked: frozenset[str]
    removed: tuple[str, ...] = ()
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def actuators(self) -> str:
        """How the actuators are held: ``"free"``, ``"locked"``, or which are locked."""
        names = [a.name for a in self.mechanism.actuators]
        if not self.locked:
            return "free"
        if self.locked == set(names):
            return "locked"
        return ", ".join(f"{n} {'locked' if n in self.locked else 'free'}" for n in names)

    @property
    def freedoms(self) -> int:
        """F: the freedoms of all the pairs (1 for R and P, 2 for a pin in a slot)."""
        return sum(pair.joint_kind.freedoms for pair in self.pairs)

    @property
    def grubler(self) -> int:
        """Mobility by the extended Chebyshev–Kutzbach–Grübler formula (paper, eq. 1).

        M = F - 3 (J - L + 1), F the sum of the pairs' freedoms.
        """
        joints, links = len(self.pairs), len(self.bodies)
        return self.freedoms - 3 * (joints - links + 1)

    @memo
    def row_starts(self) -> tuple[int, ...]:
        """The first row of each pair in :meth:`constraint_matrix` (and the row count)."""
        starts = [0]
        for pair in self.pairs:
            starts.append(starts[-1] + pair.joint_kind.constraints)
        return tuple(starts)

    @memo
    def body_index(self) -> dict[str, int]:
        """Each body's index, by its name."""
        return {name: i for i, name in enumerate(self.bodies)}

    def body_of(self, link: str | int) -> int:
        """Return the body named ``link``, or the body holding that link.

        For a split actuated link, the body of its first end.

        Parameters
        ----------
        link : str or int
            A link.

        Returns
        -------
        int
            The body holding it.

        Raises
        ------
        UnknownNameError
            If the link is not in the chain (removed, or not a link of the mechanism).

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> kinematic_chain(icrgraph.load("baron2018-rpr"), without=[4]).body_of("7")
        5
        """
        name = str(link)
        if name in self.body_index:
            return self.body_index[name]
        for index, members in enumerate(self.members):
            if name in members:
                return index
        if name in self.removed:
            raise UnknownNameError(f"link {name!r} is removed from {self.describe()}")
        self.mechanism.link(name)   # names the links if there is no such link
        raise UnknownNameError(f"link {name!r} is not in {self.describe()}")

    def pair_of(self, a: str | int, b: str | int) -> tuple[int, int]:
        """Return the bodies ``(i, j)``, ``i < j``, of links ``a`` and ``b``.

        Parameters
        ----------
        a, b : str or int
            Two links.

        Returns
        -------
        (int, int)
            Their bodies, in order.

        Raises
        ------
        IcrGraphError
            If ``a`` and ``b`` are the same link, or lie in one body (welded by a locked
            actuator): they have no relative motion, hence no centre.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> kinematic_chain(icrgraph.load("baron2018-rpr"), without=[4]).pair_of(1, 7)
        (0, 5)
        """
        i, j = self.body_of(a), self.body_of(b)
        if i == j:
            if str(a) == str(b):
                raise IcrGraphError(f"ICR({a},{b}): a centre needs two different links")
            raise IcrGraphError(
                f"links {a} and {b} are one body in {self.describe()} (welded by a locked "
                f"actuator: {self.bodies[i]}), so they have no relative motion and no centre; "
                "free the actuator (actuators='free', or --free on the command line)")
        return (i, j) if i < j else (j, i)

    @memo
    def body_pairs(self) -> tuple[tuple[int, int], ...]:
        """Every unordered pair of bodies, ``(i, j)`` with ``i < j``, in a fixed order."""
        n = len(self.bodies)
        return tuple((i, j) for i in range(n) for j in range(i + 1, n))

    @memo
    def pair_position(self) -> dict[tuple[int, int], int]:
        """Each body pair's index in :attr:`body_pairs`."""
        return {pair: k for k, pair in enumerate(self.body_pairs)}

    def position(self, a: int, b: int) -> int:
        """Index of the body pair ``{a, b}`` in :attr:`body_pairs`.

        Parameters
        ----------
        a, b : int
            Two bodies.

        Returns
        -------
        int
            The index of their pair in :attr:`body_pairs`.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> kinematic_chain(icrgraph.load("fourbar"), actuators="free").position(1, 0)
        0
        """
        return self.pair_position[(a, b) if a < b else (b, a)]

    def describe(self) -> str:
        """``NAME without LINKS (actuators ...)``, for messages and titles.

        Returns
        -------
        str
            The mechanism, the links removed and how the actuators are held.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> kinematic_chain(icrgraph.load("baron2018-rpr"), without=[4]).describe()
        'baron2018-rpr without 4 (actuators locked)'
        """
        what = f"{self.mechanism.name}"
        if self.removed:
            what += f" without {', '.join(self.removed)}"
        return f"{what} (actuators {self.actuators})"

    # -- velocity constraints ---------------------------------------------------------------
    def constraint_matrix(
        self, points: npt.NDArray[np.float64], axes: npt.NDArray[np.float64]
    ) -> npt.NDArray[np.float64]:
        """Velocity constraints ``A t = 0`` on the body twists, batch axis first.

        ``points`` and ``axes`` have shape ``(N, joints, 2)``; the result has shape
        ``(N, rows, 3 * (bodies - 1))``, each pair writing its kind's rows (2 for R and P, 1
        for a pin in a slot: see :attr:`row_starts`). A body's twist is ``(omega, vx, vy)``,
        the velocity of the body point at the origin; the ground's twist is zero.

        Parameters
        ----------
        points, axes : ndarray, shape (N, joints, 2)
            Joint positions and slide directions.

        Returns
        -------
        ndarray, shape (N, rows, 3 * (bodies - 1))
            The constraints on the body twists.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("fourbar")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> chain.constraint_matrix(m.points[None], m.axes[None]).shape
        (1, 8, 9)
        """
        batch = points.shape[0]
        # Built batch axis last, so that every entry written is one contiguous run, then
        # turned batch axis first (one copy).
        starts = self.row_starts
        rows = np.zeros((starts[-1], 3 * len(self.bodies), batch))
        for k, pair in enumerate(self.pairs):
            pair.joint_kind.write(rows, starts[k], pair, self, points, axes)
        return np.ascontiguousarray(rows[:, 3:].transpose(2, 0, 1))

    def slide(
        self, pair: Pair, points: npt.NDArray[np.float64], axes: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Return the unit direction and a point of the slide of a P pair, each ``(N, 2)``.

        Parameters
        ----------
        pair : Pair
            A slide (or slot) pair.
        points, axes : ndarray, shape (N, joints, 2)
            Joint positions and slide directions.

        Returns
        -------
        tuple of ndarray
            The unit direction and a point of the slide, ``(N, 2)`` each.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("slider-crank")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> slide = next(p for p in chain.pairs if p.kind == "P")
        >>> chain.slide(slide, m.points[None], m.axes[None])[0]
        array([[1., 0.]])
        """
        if pair.axis_pins is not None:
            start, end = pair.axis_pins
            vector = points[:, end] - points[:, start]
            anchor = points[:, start]
        else:
            vector = axes[:, pair.axis_joint]
            anchor = points[:, pair.axis_joint]
        norm = np.linalg.norm(vector, axis=-1, keepdims=True)
        return vector / np.where(norm > 0, norm, 1.0), anchor


def locked_actuators(mechanism: Mechanism, actuators: ActuatorChoice = "auto",
                     without: Iterable[str | int] = ()) -> frozenset[str]:
    """Return the names of the actuators that ``actuators`` locks.

    ``"auto"`` locks them all when links are removed (a sub-mechanism of a robot, as Baron et
    al. define it: links removed, actuators locked) and none otherwise; ``"free"`` locks none,
    ``"locked"`` all, and a collection of actuator names locks those and frees the others.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.
    actuators : {"auto", "free", "locked"} or collection of str
        The choice.
    without : collection of str or int
        Links removed (for ``"auto"``).

    Returns
    -------
    frozenset of str
        The actuators locked.

    Raises
    ------
    UnknownNameError
        If a name is not one of the mechanism's actuators.
    ValueError
        If ``actuators`` is neither a choice nor a collection of names.

    Examples
    --------
    >>> import icrgraph
    >>> sorted(locked_actuators(icrgraph.load("baron2018-rpr"), without=[4]))
    ['3', '4', '5', '6']
    >>> sorted(locked_actuators(icrgraph.load("3rrr"), ["A1"]))
    ['A1']
    """
    names = [a.name for a in mechanism.actuators]
    if isinstance(actuators, str):
        if actuators == "auto":
            return frozenset(names) if tuple(without) else frozenset()
        if actuators in ("free", "locked"):
            return frozenset(names if actuators == "locked" else ())
        raise ArgumentError(f"actuators={actuators!r}: give 'auto', 'free', 'locked' or a "
                         "collection of actuator names to lock, such as ['A1']")
    chosen = frozenset(str(a) for a in actuators)
    unknown = sorted(chosen - set(names))
    if unknown:
        raise UnknownNameError(
            f"{', '.join(map(repr, unknown))} {'is' if len(unknown) == 1 else 'are'} not "
            f"an actuator of {mechanism.name}; its actuators: {', '.join(names) or 'none'}")
    return chosen


def kinematic_chain(
    mechanism: Mechanism,
    *,
    actuators: ActuatorChoice = "auto",
    without: Iterable[str | int] | None = (),
) -> Chain:
    """Build the chain of ``mechanism`` without links ``without``.

    Actuators held as ``actuators`` says (see :func:`locked_actuators`).

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked (default: all of them when links are removed, else none).
    without : collection of str or int, optional
        Links removed.

    Returns
    -------
    Chain
        Its bodies and one-freedom pairs.

    Raises
    ------
    UnknownNameError
        If a removed link or a named actuator does not exist.
    IcrGraphError
        If the ground or the platform is removed.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> kinematic_chain(robot).grubler                    # actuators free
    4
    >>> kinematic_chain(robot, actuators="locked").grubler
    0
    >>> kinematic_chain(robot, without=[4]).grubler       # a sub-mechanism: locked
    1
    """
    removed = tuple(dict.fromkeys(str(name) for name in (without or ())))
    for name in removed:
        mechanism.link(name)  # raises naming the links
        if name in (mechanism.ground, mechanism.platform):
            role = "ground" if name == mechanism.ground else "platform"
            raise IcrGraphError(f"link {name!r} is the {role}; it cannot be removed")
    locked = locked_actuators(mechanism, actuators, removed)
    active = [link.name for link in mechanism.links if link.name not in removed]
    is_active = set(active)

    # An actuated length that is free is two bodies, one at each end (its cylinder and rod):
    # its parts are (link, end joint); any other link is one part, (link, None).
    split = {
        link.name
        for link in mechanism.links
        if link.actuated == "length" and link.name not in locked and link.name in is_active
    }
    ends = {name: [pin.name for pin in mechanism.pins_of(name)] for name in split}

    def part(link: str, joint: str | None) -> tuple[str, str | None]:
        if link not in split:
            return (link, None)
        # a joint at the link that is not one of its ends goes with its first end
        return (link, joint if joint in ends[link] else ends[link][0])

    parts = [(name, pin) for name in active for pin in (ends[name] if name in split else [None])]
    # Welds: a locked actuated joint makes the parts it joins one body.
    parent = {p: p for p in parts}

    def root(p: tuple[str, str | None]) -> tuple[str, str | None]:
        while parent[p] != p:
            parent[p] = parent[parent[p]]
            p = parent[p]
        return p

    for joint in mechanism.joints:
        if joint.name in locked and all(m in is_active for m in joint.links):
            first, *others = (part(m, joint.name) for m in joint.links)
            for other in others:
                a, b = root(first), root(other)
                if a != b:
                    parent[b] = a
    groups: dict[tuple[str, str | None], list[tuple[str, str | None]]] = {}
    for p in parts:
        groups.setdefault(root(p), []).append(p)
    ordered = sorted(groups.values(), key=lambda g: (
        all(link != mechanism.ground for link, _ in g), active.index(g[0][0])))

    bodies: list[str] = []
    members: list[tuple[str, ...]] = []
    body_at: dict[tuple[str, str | None], int] = {}   # part -> body
    for group in ordered:
        names = [link if pin is None else f"{link}@{pin}" for link, pin in group]
        links = tuple(dict.fromkeys(link for link, _ in group))
        for p in group:
            body_at[p] = len(bodies)
        bodies.append(mechanism.ground if mechanism.ground in links else "+".join(names))
        members.append(links)

    def body(link: str, joint: str) -> int:
        return body_at[part(link, joint)]

    pairs: list[Pair] = []
    for index, joint in enumerate(mechanism.joints):
        touched = list(dict.fromkeys(body(m, joint.name) for m in joint.links if m in is_active))
        for peer in touched[1:]:
            joint_kind = KINDS[joint.type]
            # a contact follows its profiles' centres: on their line, at the radii's ratio
            centres: tuple[int, int] | None = None
            ratio = None
            if joint.centres and joint.radii:
                centres = (mechanism.joint_index(joint.centres[0]),
                           mechanism.joint_index(joint.centres[1]))
                ratio = joint.radii[0] / (joint.radii[0] + joint.radii[1])
            pairs.append(Pair(joint.type, (touched[0], peer), joint.name,
                              point=None if joint_kind.centre == "direction" else index,
                              axis_joint=index if joint.axis is not None else None,
                              axis_pins=centres, ratio=ratio,
                              profile=joint_kind.profile(mechanism, index)))
    for name in sorted(split, key=active.index):
        start, end = (mechanism.joint_index(pin) for pin in ends[name])
        slid = (body(name, ends[name][0]), body(name, ends[name][1]))
        if slid[0] != slid[1]:   # (both ends welded to one body: no slide left)
            pairs.append(Pair("P", slid, name, axis_pins=(start, end)))
    return Chain(
        mechanism=mechanism,
        bodies=tuple(bodies),
        members=tuple(members),
        pairs=tuple(pairs),
        locked=locked,
        removed=removed,
    )


def free_chain(mechanism: Mechanism) -> Chain:
    """Return the chain of ``mechanism`` with its actuators free.

    Built anew at each call: a :class:`~icrgraph.robot.Robot` keeps its own
    (``robot.jacobians.free_chain``), and the functions that take ``chain=`` use it.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.

    Returns
    -------
    Chain
        ``kinematic_chain(mechanism, actuators="free")``.

    Examples
    --------
    >>> import icrgraph
    >>> m = icrgraph.load("fourbar")
    >>> free_chain(m).grubler
    1
    """
    return kinematic_chain(mechanism, actuators="free")
