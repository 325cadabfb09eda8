"""Centrodes: the loci of an instantaneous centre as a mobility-1 linkage moves.

As the linkage is driven through a range of one joint variable (its input), ICR(i, j)
traces a curve in the frame of body i (the *fixed* centrode) and another in the frame of body
j (the *moving* centrode). The two roll on each other without slipping: at every instant
they touch at the centre, and the centre runs along both at the same speed.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError, IcrGraphWarning, UnreachableError
from icrgraph.icr._plan import icr_plan
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import State
from icrgraph.model._mechanism import Mechanism

__all__ = ["Centrode", "centrode", "drive_linkage"]



@dataclass(frozen=True)
class Centrode:
    """ICR(a, b) along a drive of ``input`` through ``values``.

    Attributes
    ----------
    pair : (str, str)
        The two links.
    input : Parameter
        The joint variable driven.
    values : ndarray, shape (K,)
        Its values reached (radians, or file units), in order.
    fixed, moving : ndarray, shape (K, 2)
        The centre in the frame of ``a`` and of ``b`` (each as that link sits in the
        file's configuration); NaN where it is at infinity.
    world : ndarray, shape (K, 2)
        The centre where it is.
    speed_fixed, speed_moving : ndarray, shape (K,)
        How fast the centre runs along each centrode, in lengths per unit of the input (per
        radian for an angle): the configuration solved a millionth either way of each sample
        (a central difference of the motion, so one configuration has one speed, however it
        was reached; one-sided where the drive's reach ends).
    mechanism : Mechanism
        The linkage, in the file's configuration.
    points, axes : ndarray, shape (K, joints, 2)
        The joint positions and slide directions at each value.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.analysis import centrode
    >>> curve = centrode(icrgraph.load("fourbar"), "1", "3")
    >>> curve.fixed.shape, curve.moving.shape
    ((73, 2), (73, 2))
    """

    pair: tuple[str, str]
    input: Parameter
    values: Array
    fixed: Array
    moving: Array
    world: Array
    speed_fixed: Array
    speed_moving: Array
    mechanism: Mechanism
    points: Array
    axes: Array

    def arc_steps(self) -> tuple[Array, Array]:
        """Return the lengths of the chords between consecutive samples of each centrode.

        Equal where the centrodes roll without slipping (to the sampling's second order).

        Returns
        -------
        tuple of ndarray
            The lengths of each step along the fixed and the moving centrode.

        Examples
        --------
        >>> import icrgraph
        >>> fixed, moving = centrode(icrgraph.load("fourbar"), "1", "3").arc_steps()
        >>> fixed.shape == moving.shape
        True
        """
        return (np.hypot(*np.diff(self.fixed, axis=0).T),
                np.hypot(*np.diff(self.moving, axis=0).T))


def drive_linkage(mechanism: Mechanism, *, input: str | None = None,
                  values: npt.ArrayLike | None = None, count: int = 73,
                  degrees: bool = False) -> tuple[PositionModel, Parameter, Array, State]:
    """Drive a linkage of mobility 1 by one joint variable.

    Returns its position model, the input, the values reached and the batch of states there.

    Parameters
    ----------
    mechanism : Mechanism
        A linkage of mobility 1 with its actuators free.
    input : str, optional
        The joint (or actuated link) driven; default: the mechanism's actuator, else its
        first joint variable that moves.
    values : array_like, optional
        The input's values, in order (default: ``count`` values over a turn for an angle,
        from the file's value; over ± the mechanism's size for a length or slide). Samples
        past the first that cannot be assembled end the drive there.
    count : int
        How many default values.
    degrees : bool
        Whether angular ``values`` are in degrees.

    Returns
    -------
    tuple
        ``(model, parameter, reached, states)``.

    Raises
    ------
    IcrGraphError
        If there is nothing to drive, or ``input`` is not a joint variable.
    UnreachableError
        If not even the first value can be assembled.

    Examples
    --------
    >>> import icrgraph
    >>> model, crank, reached, states = drive_linkage(icrgraph.load("fourbar"), count=5)
    >>> crank.name, len(reached), states.z.shape[0]
    ('O2', 5, 5)
    """
    m = mechanism
    model = PositionModel(m, driven=True)
    if input is None:
        driven = [p for p in model.actuators] or list(model.redundant)
        if not driven:
            raise IcrGraphError(f"{m.name} does not move: there is no input to drive")
        parameter = driven[0]
    else:
        parameter = model.parameter(input)
    here = float(model.values(model.initial, [parameter])[0])
    given = values is not None
    if values is None:   # (in radians already: ``degrees`` speaks of values given)
        span = (np.linspace(0, 2 * math.pi, count) if parameter.angular
                else np.linspace(-m.size, m.size, count))
        values = here + span
    else:
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        if degrees and parameter.angular:
            values = np.radians(values)
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    # Each way from the file's configuration, by continuation: a value past a limit of the
    # motion ends that side only, and says so.
    ahead = values[values >= here]
    behind = values[values < here][::-1]
    up, up_states = _drive(model, parameter, ahead)
    if not given and parameter.angular and len(up) < len(ahead):
        # a rocker does not turn round: the rest of the turn's samples, the other way
        step = float(values[1] - values[0]) if len(values) > 1 else 0.0
        behind = here - step * np.arange(1, len(ahead) - len(up) + 1)
    down, down_states = _drive(model, parameter, behind)
    for side, wanted, got in (("above", ahead, up), ("below", behind, down)):
        if len(got) < len(wanted):
            last = got[-1] if len(got) else here
            warnings.warn(f"{m.name}: the drive of {parameter.name} stops at "
                          f"{parameter.format(float(last))}: the linkage does not assemble "
                          f"{side} it, on this branch ({len(wanted) - len(got)} value(s) "
                          "left out)", IcrGraphWarning, stacklevel=2)
    reached = np.concatenate([down[::-1], up])
    states = [*down_states[::-1], *up_states]
    if not states:
        raise UnreachableError(f"{m.name}: {parameter.name} cannot be driven to any of the "
                               "values asked from the file's configuration")
    return model, parameter, reached, State.stack(states)


def _drive(model: PositionModel, parameter: Parameter, values: Array
           ) -> tuple[Array, list[State]]:
    """Drive along ``values`` from the file's configuration; nothing where the first fails."""
    if not len(values):
        return values, []
    try:
        return model.drive(parameter, values)
    except UnreachableError:
        return values[:0], []


def centrode(mechanism: Mechanism, a: str | int, b: str | int, *,
             input: str | None = None, values: npt.ArrayLike | None = None,
             degrees: bool = False) -> Centrode:
    """Trace the fixed and moving centrodes of ICR(a, b) as the linkage is driven.

    Parameters
    ----------
    mechanism : Mechanism
        A linkage of mobility 1 with its actuators free.
    a, b : str or int
        The two links: the fixed centrode is in the frame of ``a``, the moving one in that
        of ``b``.
    input : str, optional
        The joint (or actuated link) driven; default: the mechanism's actuator, else its
        first joint variable that moves.
    values : array_like, optional
        The input's values, in order (default: 73 values over a turn for an angle, from the
        file's value; over ± the mechanism's size for a length or slide). Samples past the
        first that cannot be assembled end the drive there.
    degrees : bool
        Whether angular ``values`` are in degrees.

    Returns
    -------
    Centrode
        The two centrodes, the driven input and its values.

    Raises
    ------
    IcrGraphError
        If the linkage has not mobility 1, or ``input`` is not one of its joint variables.
    UnreachableError
        If not even the first value can be assembled.

    Examples
    --------
    >>> import icrgraph
    >>> c = centrode(icrgraph.load("fourbar"), "1", "3")
    >>> fixed, moving = c.arc_steps()
    >>> bool(abs(fixed.sum() - moving.sum()) < 1e-3 * fixed.sum())   # they roll
    True
    """
    m = mechanism
    plan = icr_plan(m, actuators="free")
    model, parameter, reached, batch = drive_linkage(m, input=input, values=values,
                                                     degrees=degrees)
    points, axes = model.points(batch), model.axes(batch)
    found = plan.evaluate(points, axes)
    world = found.xy(a, b)
    i, j = (str(x) for x in (a, b))
    fixed = model.in_body_frame(batch, plan.chain.bodies[plan.chain.body_of(i)], world)
    moving = model.in_body_frame(batch, plan.chain.bodies[plan.chain.body_of(j)], world)

    # The speed along each centrode per unit of the input, at each sample: the configuration
    # solved a small step either way of it (a central difference of the motion itself, not of
    # the samples, so the same configuration has the same speed however it was reached).
    h = 1e-6 if parameter.angular else 1e-6 * m.size
    ahead: list[State] = []
    behind: list[State] = []
    spans = np.zeros(len(reached))   # the step each sample's difference spans
    for k, value in enumerate(reached):
        state = batch[k]
        for step, out in ((h, ahead), (-h, behind)):
            try:
                out.append(model.solve([value + step], start=state, parameters=[parameter]))
                spans[k] += h
            except UnreachableError:   # at the end of a drive's reach: that side is the sample
                out.append(state)
    sides = []   # each side's states and the centre there, found once for both centrodes
    for states in (ahead, behind):
        moved = State.stack(states)
        sides.append((moved, plan.evaluate(model.points(moved), model.axes(moved)).xy(a, b)))
    speeds = []
    for body in (i, j):
        name = plan.chain.bodies[plan.chain.body_of(body)]
        ends = [model.in_body_frame(moved, name, centre) for moved, centre in sides]
        with np.errstate(invalid="ignore", divide="ignore"):
            gap = ends[0] - ends[1]
            speeds.append(np.where(spans > 0, np.hypot(gap[:, 0], gap[:, 1]) / spans, np.nan))
    return Centrode((i, j), parameter, reached, fixed, moving, world, speeds[0], speeds[1], m,
                    points, axes)
