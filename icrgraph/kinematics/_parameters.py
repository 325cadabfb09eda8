"""The joint variables a state is read in or driven by: one class per kind.

A :class:`Parameter` is an R joint's angle (:class:`Angle`), a P joint's slide (:class:`Slide`)
or an actuated link's length (:class:`Length`). Each kind writes its own formulas for every layer
that reads a variable, so no layer branches on the kind: its value and Jacobian in a placed state
(:meth:`Parameter.local_value`), its row of the compiled Newton iteration
(:meth:`Parameter.newton_row`), its rate in the free chain's body twists
(:meth:`Parameter.twist_weights`, and :attr:`Parameter.rate_code` with
:meth:`Parameter.rate_pins` for the compiled Jacobian).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal, Protocol

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import ArgumentError
from icrgraph.model._kinds import KINDS
from icrgraph.model._parts import Joint, Link

if TYPE_CHECKING:
    from icrgraph.kinematics._placement import Placement
    from icrgraph.model._mechanism import Mechanism
    from icrgraph.structure._chain import Chain

__all__ = ["Angle", "Length", "Parameter", "Reader", "Slide"]

# A row of the compiled Newton iteration: (code, first, second, column) and its six numbers.
NewtonRow = tuple[tuple[int, int, int, int], list[float]]


class Reader(Protocol):
    """What a variable is read through: a placement and the directions its angles start from.

    A position model's :class:`~icrgraph.kinematics.Variables` is one.
    """

    placement: Placement

    def direction(self, z: Array, platform: Array, link: str, joint: Joint,
                  jacobian: bool = True) -> tuple[Array, Any]:
        """Return the angle ``(N,)`` of ``link`` seen from ``joint``, and its Jacobian."""

    def reference_direction(self, link: str, joint: Joint) -> float:
        """Return the direction a joint's angle is measured from on ``link``, in radians."""


@dataclass(frozen=True)
class Parameter:
    """A joint variable: an R joint's angle, a P joint's slide, or an actuated link's length.

    Built by :meth:`of` from the joint or link; ``name`` is the joint's (or the link's) name and
    the class is its kind (``kind`` says it as a word: ``"angle"`` in radians, ``"slide"`` or
    ``"length"`` in the file's units).

    Attributes
    ----------
    name : str
        The joint's name, or the actuated link's.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> p3 = model.parameter("P3")
    >>> p3, p3.kind, p3.angular
    (Angle(name='P3'), 'angle', True)
    """

    name: str
    kind: ClassVar[Literal["angle", "slide", "length"]]
    angular: ClassVar[bool] = False
    at_joint: ClassVar[bool] = True
    # the code of its rate in the compiled direct-Jacobian table (the kernel reads it)
    rate_code: ClassVar[int]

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
        (Angle(name='P3'), Length(name='5'))
        """
        if isinstance(part, Link):
            return Length(part.name)
        variable = KINDS[part.type].variable
        if variable is None:
            raise ArgumentError(f"joint {part.name!r} is a {KINDS[part.type].title}, which has "
                                "no single variable")
        return _OF_JOINT[variable](part.name)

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

    def holder(self, mechanism: Mechanism) -> Joint | Link:
        """Return the joint (or, for a length, the link) the variable belongs to.

        Parameters
        ----------
        mechanism : Mechanism
            Its mechanism.

        Returns
        -------
        Joint or Link
            The part the file describes it with (its ``range``, its ``actuated``).

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("3rpr")
        >>> Parameter.of(m.actuators[0]).holder(m).range
        (1.0, 12.0)
        """
        return mechanism.joint(self.name)

    def bodies(self, mechanism: Mechanism, chain: Chain) -> tuple[int, int]:
        """Return the two bodies of the free chain whose relative motion the variable measures.

        Parameters
        ----------
        mechanism : Mechanism
            Its mechanism.
        chain : Chain
            The mechanism's free chain (every variable free).

        Returns
        -------
        (int, int)
            The bodies' indices in the chain, the variable counting the second's motion
            relative to the first.

        Examples
        --------
        >>> import icrgraph
        >>> from icrgraph.structure import free_chain
        >>> m = icrgraph.load("baron2018-rpr")
        >>> chain = free_chain(m)
        >>> [chain.bodies[k] for k in Parameter.of(m.link("5")).bodies(m, chain)]
        ['5@P4', '5@P6']
        """
        joint = mechanism.joint(self.name)
        first, second = (chain.body_of(link) for link in joint.links[:2])
        return first, second

    def rate_pins(self, mechanism: Mechanism) -> tuple[int, int]:
        """Return the joint indices the compiled Jacobian's rate reads (-1 where none).

        Parameters
        ----------
        mechanism : Mechanism
            Its mechanism.

        Returns
        -------
        (int, int)
            A length's two pins, a slide's joint and -1, or -1 and -1 for an angle.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("3rpr")
        >>> [Parameter.of(part).rate_pins(m) for part in (m.joint("A1"), m.link("2"))]
        [(-1, -1), (0, 3)]
        """
        return -1, -1

    def twist_weights(self, mechanism: Mechanism, points: Array, axes: Array) -> Array:
        """Return the weights ``(N, 3)`` that turn a relative twist into the variable's rate.

        The rate is ``weights · (twist(second) - twist(first))`` for the :meth:`bodies`, twists
        ``(ω, vx, vy)`` at the frame's origin.

        Parameters
        ----------
        mechanism : Mechanism
            Its mechanism.
        points : ndarray, shape (N, joints, 2)
            The joints' positions.
        axes : ndarray, shape (N, joints, 2)
            The joints' unit axes.

        Returns
        -------
        ndarray, shape (N, 3)
            The weights of ``ω``, ``vx`` and ``vy``.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> m = icrgraph.load("slider-crank")
        >>> points, axes = np.asarray(m.points)[None], np.asarray(m.axes)[None]
        >>> Parameter.of(m.joint("S")).twist_weights(m, points, axes)
        array([[0., 1., 0.]])
        """
        raise NotImplementedError

    def local_value(self, variables: Reader, z: Array, platform: Array,
                    jacobian: bool) -> tuple[Array, Any]:
        """Return the variable ``(N,)`` in model units and its Jacobian ``(N, n)`` (or None).

        :meth:`Variables.local_value` is the form a position model's user calls.

        Parameters
        ----------
        variables : Reader
            The model's variables (its placement and the directions angles start from).
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        jacobian : bool
            Whether to return the Jacobian with respect to ``z`` (else None).

        Returns
        -------
        tuple
            The values (radians, or lengths over the model's scale) and the Jacobian.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("3rpr"), driven=True)
        >>> z, platform = model.as_batch(model.initial)
        >>> leg = model.actuators[0]
        >>> value, jac = leg.local_value(model.variables, z, platform, True)
        >>> float(value[0] * model.placement.scale) == float(model.values(model.initial, [leg])[0])
        True
        """
        raise NotImplementedError

    def placed_value(self, variables: Reader, z: Array, platform: Array,
                     placed: Callable[[], Array]) -> Array:
        """Return the variable ``(N,)`` in model units, given the joints' local positions.

        Parameters
        ----------
        variables : Reader
            The model's variables.
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        placed : callable
            Returns the joints' local positions ``(N, joints, 2)``, placed once for every
            variable read in one state (a length reads them; the others place what they need).

        Returns
        -------
        ndarray, shape (N,)
            The values.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("3rpr"), driven=True)
        >>> z, platform = model.as_batch(model.initial)
        >>> leg = model.actuators[0]
        >>> placed = lambda: model.placement.local_points(z, platform)
        >>> bool(leg.placed_value(model.variables, z, platform, placed)
        ...      == leg.local_value(model.variables, z, platform, False)[0])
        True
        """
        return self.local_value(variables, z, platform, False)[0]

    def newton_row(self, variables: Reader, column: int) -> NewtonRow:
        """Return the variable's row of the compiled Newton iteration, held at ``column``.

        Parameters
        ----------
        variables : Reader
            The model's variables.
        column : int
            The variable's place among those the iteration holds at given values.

        Returns
        -------
        tuple
            The row's codes ``(kind, first, second, column)`` and its six numbers, as the kernel
            reads them (:class:`~icrgraph.kinematics.NewtonTables`).

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("3rpr"), driven=True)
        >>> model.actuators[0].newton_row(model.variables, 0)
        ((2, 0, 3, 0), [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        """
        raise NotImplementedError


@dataclass(frozen=True)
class Angle(Parameter):
    """An R joint's angle: the second link's turn relative to the first, in radians.

    Attributes
    ----------
    name : str
        The joint's name, or the actuated link's.

    Examples
    --------
    >>> import icrgraph
    >>> Parameter.of(icrgraph.load("fourbar").joint("O2"))
    Angle(name='O2')
    """

    kind: ClassVar[Literal["angle", "slide", "length"]] = "angle"
    angular: ClassVar[bool] = True
    rate_code: ClassVar[int] = 0

    def twist_weights(self, mechanism: Mechanism, points: Array, axes: Array) -> Array:
        weights = np.zeros((len(points), 3))
        weights[:, 0] = 1.0
        return weights

    def local_value(self, variables: Reader, z: Array, platform: Array,
                    jacobian: bool) -> tuple[Array, Any]:
        joint = variables.placement.mechanism.joint(self.name)
        first, jf = variables.direction(z, platform, joint.links[0], joint, jacobian)
        second, js = variables.direction(z, platform, joint.links[1], joint, jacobian)
        return second - first, (js - jf if jacobian else None)

    def newton_row(self, variables: Reader, column: int) -> NewtonRow:
        placement = variables.placement
        m = placement.mechanism
        joint = m.joint(self.name)
        here = m.joint_index(joint.name)
        codes, numbers = [], [0.0] * 6
        for side, link in enumerate(joint.links[:2]):
            if link in placement.rigid:
                codes.append(placement.body_code(link))
                numbers[4 + side] = variables.reference_direction(link, joint)
            else:   # an actuated length's link: its direction from this joint to its other pin
                a, b = (m.joint_index(p.name) for p in m.pins_of(link))
                codes.append(-3)
                numbers[2 * side: 2 * side + 2] = [here, b if here == a else a]
        return (3, codes[0], codes[1], column), [float(v) for v in numbers]


@dataclass(frozen=True)
class Slide(Parameter):
    """A P joint's slide: the slider's pin along the guide's axis, from the world origin.

    Attributes
    ----------
    name : str
        The joint's name, or the actuated link's.

    Examples
    --------
    >>> import icrgraph
    >>> m = icrgraph.load("slider-crank")
    >>> next(Parameter.of(j) for j in m.joints if j.type == "P")
    Slide(name='S')
    """

    kind: ClassVar[Literal["angle", "slide", "length"]] = "slide"
    rate_code: ClassVar[int] = 1

    def rate_pins(self, mechanism: Mechanism) -> tuple[int, int]:
        return mechanism.joint_index(self.name), -1

    def twist_weights(self, mechanism: Mechanism, points: Array, axes: Array) -> Array:
        weights = np.zeros((len(points), 3))
        weights[:, 1:] = axes[:, mechanism.joint_index(self.name)]
        return weights

    def local_value(self, variables: Reader, z: Array, platform: Array,
                    jacobian: bool) -> tuple[Array, Any]:
        placement = variables.placement
        joint = placement.mechanism.joint(self.name)
        guide, slider = joint.links
        j = placement.mechanism.joint_index(joint.name)
        ps, jps = placement.body_point(z, platform, slider, placement.reference[j], jacobian)
        origin, jo = placement.body_point(z, platform, guide, placement.origin, jacobian)
        _, theta, k = placement.pose(z, platform, guide)
        u0 = placement.reference_axes[j]
        u = np.stack([np.cos(theta) * u0[0] - np.sin(theta) * u0[1],
                      np.sin(theta) * u0[0] + np.cos(theta) * u0[1]], axis=-1)
        w = ps - origin
        if not jacobian:
            return (w * u).sum(-1), None
        jac = np.einsum("nk,nkj->nj", u, jps - jo)
        if k is not None:   # the guide's turn carries the axis with it
            jac[:, k + 2] += w[:, 0] * -u[:, 1] + w[:, 1] * u[:, 0]
        return (w * u).sum(-1), jac

    def newton_row(self, variables: Reader, column: int) -> NewtonRow:
        placement = variables.placement
        m = placement.mechanism
        guide, slider = m.joint(self.name).links
        j = m.joint_index(self.name)
        u = placement.reference_axes[j]
        return ((4, placement.body_code(guide), placement.body_code(slider), column),
                [float(u[0]), float(u[1]), float(j), float(placement.origin[0]),
                 float(placement.origin[1]), 0.0])


@dataclass(frozen=True)
class Length(Parameter):
    """An actuated link's length: the distance between its two pins.

    Attributes
    ----------
    name : str
        The joint's name, or the actuated link's.

    Examples
    --------
    >>> import icrgraph
    >>> Parameter.of(icrgraph.load("3rpr").link("5")).kind
    'length'
    """

    kind: ClassVar[Literal["angle", "slide", "length"]] = "length"
    at_joint: ClassVar[bool] = False
    rate_code: ClassVar[int] = 2

    def holder(self, mechanism: Mechanism) -> Joint | Link:
        return mechanism.link(self.name)

    def rate_pins(self, mechanism: Mechanism) -> tuple[int, int]:
        first, second = (mechanism.joint_index(p.name) for p in mechanism.pins_of(self.name))
        return first, second

    def bodies(self, mechanism: Mechanism, chain: Chain) -> tuple[int, int]:
        # the free chain splits the link into one body at each pin, sliding on each other
        first, second = (chain.body_index[f"{self.name}@{p.name}"]
                         for p in mechanism.pins_of(self.name))
        return first, second

    def twist_weights(self, mechanism: Mechanism, points: Array, axes: Array) -> Array:
        # the two halves turn together, so their velocities differ by the same vector everywhere
        first, second = self.rate_pins(mechanism)
        u = points[:, second] - points[:, first]
        weights = np.zeros((len(points), 3))
        weights[:, 1:] = u / np.linalg.norm(u, axis=-1, keepdims=True)
        return weights

    def local_value(self, variables: Reader, z: Array, platform: Array,
                    jacobian: bool) -> tuple[Array, Any]:
        placement = variables.placement
        a, b = self.rate_pins(placement.mechanism)
        p, jp = placement.joint_point(z, platform, a, jacobian)
        q, jq = placement.joint_point(z, platform, b, jacobian)
        d = q - p
        length = np.hypot(d[:, 0], d[:, 1])
        if not jacobian:
            return length, None
        unit = d / length[:, None]
        return length, np.einsum("nk,nkj->nj", unit, jq - jp)

    def placed_value(self, variables: Reader, z: Array, platform: Array,
                     placed: Callable[[], Array]) -> Array:
        a, b = self.rate_pins(variables.placement.mechanism)
        points = placed()
        d = points[:, b] - points[:, a]
        return np.asarray(np.hypot(d[:, 0], d[:, 1]), dtype=np.float64)

    def newton_row(self, variables: Reader, column: int) -> NewtonRow:
        a, b = self.rate_pins(variables.placement.mechanism)
        return (2, a, b, column), [0.0] * 6


_OF_JOINT: dict[str, type[Parameter]] = {"angle": Angle, "slide": Slide}
