"""A position model's joint variables: their values in a state, the parameters, the ranges."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache, cached_property
from typing import Any

import numpy as np

from icrgraph._types import Array, Bools
from icrgraph.errors import IcrGraphError
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._placement import Placement
from icrgraph.kinematics._state import State
from icrgraph.model._kinds import KINDS
from icrgraph.model._parts import Joint

__all__ = ["Variables"]



class Variables:
    """The joint variables of a position model: values, parameters, actuators and ranges.

    Read from the placement of a state; an angle in radians, a slide or length in the file's units.

    Attributes
    ----------
    placement : Placement
        The model's placement.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> type(model.variables).__name__
    'Variables'
    """

    def __init__(self, placement: Placement) -> None:
        self.placement = placement
        # the direction each joint angle is measured from, by link and joint, found once
        self._directions: dict[tuple[str, str], float] = {}

    @cached_property
    def parameters(self) -> tuple[Parameter, ...]:
        """Every joint variable, in the order in which redundant parameters are sought.

        Joints at the ground first, then the others, then the actuated lengths.
        """
        m = self.placement.mechanism
        at_ground = [j for j in m.joints if m.ground in j.links]
        others = [j for j in m.joints if m.ground not in j.links]
        found = [Parameter.of(j) for j in (*at_ground, *others) if KINDS[j.type].variable]
        found += [Parameter.of(link) for link in m.links if link.actuated]
        return tuple(found)

    @cached_property
    def actuators(self) -> tuple[Parameter, ...]:
        """The actuated joint variables (and actuated lengths)."""
        m = self.placement.mechanism
        return tuple(Parameter.of(part) for part in m.actuators)

    def direction(self, z: Array, platform: Array, link: str,
                  joint: Joint, jacobian: bool = True) -> tuple[Array, Any]:
        """Return the angle ``(N,)`` of ``link`` seen from ``joint``, and its Jacobian.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        link : str
            A link of the joint.
        joint : Joint
            The joint.
        jacobian : bool
            Whether to return the Jacobian ``(N, n)`` (else None).

        Returns
        -------
        tuple
            The direction (radians, counter-clockwise from the x axis) and its Jacobian.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("fourbar"), driven=True)
        >>> z, platform = model.as_batch(model.initial)
        >>> m = model.mechanism
        >>> angle, jac = model.variables.direction(z, platform, "2", m.joint("O2"))
        >>> angle.shape, jac.shape == (1, model.unknowns)
        ((1,), True)
        """
        placement = self.placement
        m = placement.mechanism
        if link in placement.rigid:
            _, theta, k = placement.pose(z, platform, link)
            if not jacobian:
                return theta + self.reference_direction(link, joint), None
            jac = np.zeros((len(z), placement.unknowns))
            if k is not None:
                jac[:, k + 2] = 1.0
            return theta + self.reference_direction(link, joint), jac
        a, b = (m.joint_index(p.name) for p in m.pins_of(link))
        here = m.joint_index(joint.name)
        start, end = (a, b) if here == a else (b, a)
        p, jp = placement.joint_point(z, platform, start, jacobian)
        q, jq = placement.joint_point(z, platform, end, jacobian)
        d = q - p
        if not jacobian:
            return np.arctan2(d[:, 1], d[:, 0]), None
        norm2 = (d * d).sum(-1)
        dj = jq - jp
        jac = (d[:, 0, None] * dj[:, 1] - d[:, 1, None] * dj[:, 0]) / norm2[:, None]
        return np.arctan2(d[:, 1], d[:, 0]), jac

    def reference_direction(self, link: str, joint: Joint) -> float:
        """Return the direction a joint's angle is measured from on ``link``, in radians.

        Found once for each link and joint, from the file's configuration.

        Parameters
        ----------
        link : str
            The link.
        joint : Joint
            A joint of that link.

        Returns
        -------
        float
            The direction, counter-clockwise from the x axis.

        Examples
        --------
        >>> import icrgraph, math
        >>> m = icrgraph.load("fourbar")
        >>> model = icrgraph.kinematics.PositionModel(m, driven=True)
        >>> math.isfinite(model.variables.reference_direction("2", m.joint("O2")))
        True
        """
        key = (link, joint.name)
        cache = self._directions
        if key not in cache:
            cache[key] = self._find_reference_direction(link, joint)
        return cache[key]

    def _find_reference_direction(self, link: str, joint: Joint) -> float:
        m = self.placement.mechanism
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

    def local_value(self, z: Array, platform: Array, parameter: Parameter,
               jacobian: bool = True) -> tuple[Array, Any]:
        """Return a joint variable ``(N,)`` in model units and its Jacobian ``(N, n)``.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        parameter : Parameter
            The joint variable.
        jacobian : bool
            Whether to return the Jacobian (else None).

        Returns
        -------
        tuple
            The values and the Jacobian (or None).

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> z, platform = model.as_batch(model.initial)
        >>> value, jac = model.variables.local_value(z, platform, model.redundant[0])
        >>> value.shape, jac.shape == (1, model.unknowns)
        ((1,), True)
        """
        return parameter.local_value(self, z, platform, jacobian)

    def unit(self, parameters: Sequence[Parameter]) -> Array:
        """Return the world value of one model unit of each parameter.

        Parameters
        ----------
        parameters : sequence of Parameter
            The joint variables.

        Returns
        -------
        ndarray
            The scale for lengths and slides, 1 for angles.

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> model.variables.unit(model.redundant)
        array([1.])
        """
        return np.array([1.0 if p.angular else self.placement.scale for p in parameters])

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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> value, jacobian = model.value(state, model.parameter("P3"))
        >>> round(math.degrees(value), 3), jacobian.shape
        (143.767, (3,))
        """
        z, platform = self.placement.as_batch(state)
        value, jac = self.local_value(z, platform, parameter)
        unit = self.unit([parameter])[0]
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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.values(state, model.redundant).round(4)
        array([2.5092])
        """
        z, platform = self.placement.as_batch(state)
        out = self.local_values(z, platform, parameters) * self.unit(parameters)
        return out if state.z.ndim == 2 else out[0]

    def local_values(self, z: Array, platform: Array,
                     parameters: Sequence[Parameter]) -> Array:
        """Return joint variables ``(N, k)`` in model units, without their Jacobian.

        Parameters
        ----------
        z : ndarray, shape (N, n)
            The unknowns.
        platform : ndarray, shape (N, 3)
            The held body's poses.
        parameters : sequence of Parameter
            The joint variables.

        Returns
        -------
        ndarray, shape (N, k)
            Their values (angles in radians, lengths over the model's scale).

        Examples
        --------
        >>> import icrgraph
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> z, platform = model.as_batch(model.initial)
        >>> model.variables.local_values(z, platform, model.redundant).shape
        (1, 1)
        """
        if not parameters:
            return np.zeros((len(z), 0))
        # the joints placed once for every length read from them: the same products
        placed = cache(lambda: self.placement.local_points(z, platform))
        return np.stack([p.placed_value(self, z, platform, placed) for p in parameters], axis=-1)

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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.actuator_values(state).round(3)       # the four leg lengths
        array([7.211, 7.211, 3.019, 6.202])
        """
        return self.values(state, self.actuators)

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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.parameter("P3")
        Angle(name='P3')
        """
        for p in self.parameters:
            if p.name == name:
                return p
        raise IcrGraphError(f"{name!r} is not a joint variable of "
                            f"{self.placement.mechanism.name}; its joint variables are "
                            f"{', '.join(p.name for p in self.parameters)}")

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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("3rpr"))
        >>> model.range_of(model.actuators[0])
        (1.0, 12.0)
        """
        return parameter.holder(self.placement.mechanism).range

    def _checked(self, state: State) -> list[tuple[Parameter, tuple[float, float], Array, Bools]]:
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

    def in_range(self, state: State) -> Bools | bool:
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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> bool(model.in_range(state))
        True
        """
        ok = np.ones(len(self.placement.as_batch(state)[0]), dtype=bool)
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
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.out_of_range(state)
        []
        """
        reasons = []
        for parameter, (low, high), value, inside in self._checked(state):
            if not inside[0]:
                shown = parameter.format(float(value[0]))
                reasons.append(
                    f"{parameter.name} {parameter.kind} {shown} is outside "
                    f"its range [{parameter.format(low)}, {parameter.format(high)}]")
        return reasons
