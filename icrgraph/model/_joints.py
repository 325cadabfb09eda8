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

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, ClassVar, Literal, Protocol

from icrgraph._types import Array
from icrgraph.errors import UnsupportedJointError
from icrgraph.model._parts import Joint

__all__ = ["JointKind", "Profile"]



# What a kind reads of the layers above it, as protocols: a kind is written once, here, and the
# chain (structure), the position model (kinematics) and the mechanism pass themselves in,
# without this module importing any of them.
#: The variable a joint kind has: an angle or a slide (a length is a link's).
Variable = Literal["angle", "slide"]


class Mechanism(Protocol):
    """What a kind reads of a mechanism (:class:`~icrgraph.model.Mechanism`)."""

    @property
    def joints(self) -> Sequence[Any]: ...
    @property
    def ground(self) -> str: ...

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
    @property
    def pin(self) -> int: ...
    @property
    def slide_axis(self) -> int: ...
    @property
    def cam(self) -> Profile: ...

    def contact(self, points: Array) -> Array: ...


class Chain(Protocol):
    """What a kind reads of a kinematic chain (:class:`~icrgraph.structure.Chain`)."""

    @property
    def pairs(self) -> Sequence[Any]: ...

    def slide(self, pair: Any, points: Array, axes: Array) -> tuple[Array, Array]: ...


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
    >>> from icrgraph.model import KINDS
    >>> cam = KINDS["cam"]
    >>> cam.freedoms, cam.constraints, cam.centre
    (2, 1, 'line')
    >>> sorted(KINDS)
    ['P', 'R', 'cam', 'gear', 'point', 'rolling', 'slot']
    """

    code: ClassVar[str]
    title: ClassVar[str]
    freedoms: ClassVar[int]
    variable: ClassVar[Variable | None]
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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

        Raises
        ------
        UnsupportedJointError
            If the kind's primary centre is a point, not a line.

        Examples
        --------
        >>> from icrgraph.model import KINDS
        >>> import icrgraph
        >>> from icrgraph.structure import kinematic_chain
        >>> m = icrgraph.load("cam-follower")
        >>> chain = kinematic_chain(m, actuators="free")
        >>> cam = chain.pairs[1]                             # the cam contact K
        >>> KINDS["cam"].line(cam)                      # through K and C
        ('join', 2, 1)
        """
        raise UnsupportedJointError(f"a {self.title} has no line for its centre")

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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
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
        >>> from icrgraph.model import KINDS
        >>> import icrgraph
        >>> from icrgraph.kinematics import PositionModel
        >>> model = PositionModel(icrgraph.load("cam-follower"), driven=True)
        >>> KINDS["cam"].newton_rows(model, 2) is None, len(KINDS["P"].newton_rows(model, 3))
        (True, 1)
        """
        return None

    def __repr__(self) -> str:
        return f"<joint kind {self.code}: {self.title}>"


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


