"""What a robot's evaluation returns: the measures of a batch, a self-motion, an arc."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import ArgumentError, UnknownNameError
from icrgraph.icr._steps import EPS, input_inflation
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._state import State
from icrgraph.measures import measure
from icrgraph.robot._core import RobotCore

__all__ = ["Arc", "Evaluation", "SelfMotion"]


#: A configuration whose locked constraint matrix (unit frame) has 1/cond below this is
#: singular: its arc is empty.
SINGULAR_RCOND = 1e-10
#: Joints farther than this many sizes from the origin get it said when their centres are
#: flagged: their coordinates' rounding, not the geometry, is the likely cause.
FAR = 1e4
#: Roots refined by Brent's method along one sweep beyond the arc's two ends.
MAX_REFINED = 24


# Reasons a configuration is invalid, by code (0: valid).
VALID, NOT_FINITE, NOT_PLACED, NOT_RECONFIGURED, OUT_OF_RANGE, ILL_CONDITIONED = range(6)
REASONS = (
    "",
    "the pose, the redundant parameters or the joint positions are not finite numbers",
    "the platform cannot be placed at this pose: the path from the start leaves the "
    "reachable set (a leg would have to stretch, or it crosses a singularity)",
    "the redundant parameters cannot be brought to these values at this pose",
    "an actuator is outside its range",
    "a sub-mechanism's centre is ill-conditioned here (its error may exceed the stated "
    "bound), or the sub-mechanism is at a singular configuration of its own: the measures "
    "are not given rather than guessed",
)


def bracketed_root(f: Any, a: float, b: float, fa: float, fb: float, *,
                   xtol: float = 1e-12, iterations: int = 100) -> float:
    """Find a root of ``f`` between ``a`` and ``b`` to ``xtol``.

    ``fa = f(a)`` and ``fb = f(b)`` have opposite signs: regula falsi with the Illinois modification
    (superlinear, and never leaves the bracket). Where ``f`` is not a number inside the bracket, or
    does not converge, the middle of what is left of the bracket.

    Examples
    --------
    >>> round(bracketed_root(lambda x: x * x - 2, 1.0, 2.0, -1.0, 2.0), 12)
    1.414213562373
    """
    side, last = 0, math.inf
    for _ in range(iterations):
        if abs(b - a) <= xtol:
            break
        c = b - fb * (b - a) / (fb - fa)
        if not a < c < b and not b < c < a:
            c = 0.5 * (a + b)
        if abs(c - last) <= 0.5 * xtol:   # the estimate has stopped moving
            return c
        last = c
        fc = f(c)
        if not math.isfinite(fc):
            return 0.5 * (a + b)
        if fc == 0:
            return c
        if (fc > 0) == (fb > 0):   # c replaces b; a stays, so halve its weight
            b, fb = c, fc
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb *= 0.5
            side = 1
    return 0.5 * (a + b) if abs(b - a) > xtol else (a if abs(fa) < abs(fb) else b)


def unit_rows(h: Array) -> Array:
    """Homogeneous points as unit 3-vectors (zero vectors become NaN)."""
    norm = np.sqrt(np.einsum("...i,...i->...", h, h))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm[..., None] > 0, h / norm[..., None], np.nan)


@dataclass(frozen=True)
class Evaluation:
    """Centres and measures of a robot at one configuration or a batch.

    Attributes
    ----------
    robot : Robot
        The robot evaluated.
    local : ndarray, shape (N, G, 3)
        Its distinct centres ICR(ground, platform) in the robot's frame, as unit homogeneous
        vectors (NaN where the configuration is invalid).
    values : mapping of str to ndarray, shape (N,)
        Every measure asked for, by name (NaN where undefined or invalid).
    valid : ndarray of bool, shape (N,)
        Whether the configuration could be assembled, with every actuator in range.
    codes : ndarray of int, shape (N,)
        Why a configuration is invalid, as an index into :data:`REASONS` (0: valid).
    points, axes : ndarray, shape (N, joints, 2)
        Joint positions and slide directions.
    states : State or None
        The position model's states, when the configurations were placed by it.
    single : bool
        Whether one configuration was asked for: then indexing gives scalars.

    Examples
    --------
    >>> import icrgraph
    >>> found = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).evaluate([[8.0, 6.0, 0.0]])
    >>> found.valid.tolist(), found.centres.shape
    ([True], (1, 3, 3))
    """

    robot: RobotCore
    local: Array
    values: Mapping[str, Array]
    valid: npt.NDArray[np.bool_]
    codes: npt.NDArray[np.int8]
    points: Array
    axes: Array
    states: State | None
    single: bool

    def __len__(self) -> int:
        return len(self.valid)

    def _out(self, array: Array) -> Any:
        return array[0] if self.single else array

    def __getitem__(self, name: str) -> Any:
        """Return the values of measure ``name``: a float for one configuration, else ``(N,)``."""
        if name not in self.values:
            measure(name)   # an unknown name raises, listing the measures
            raise UnknownNameError(f"{name!r} was not asked for; asked: {', '.join(self.values)}")
        value = self._out(self.values[name])
        return float(value) if self.single else value

    @property
    def centres(self) -> Array:
        """The distinct centres in world coordinates, canonical.

        ``(x, y, 1)``, or a unit direction ``(dx, dy, 0)`` at infinity; ``(G, 3)`` or ``(N, G, 3)``.
        """
        return self._out(self.robot.frame.canonical_world(self.local))

    @property
    def valid_mask(self) -> Any:
        """:attr:`valid`, as a bool for one configuration."""
        return bool(self.valid[0]) if self.single else self.valid

    def reason(self, index: int = 0) -> str:
        """Why configuration ``index`` is invalid ('' if it is valid).

        Parameters
        ----------
        index : int
            A configuration.

        Returns
        -------
        str
            Why it is invalid, or empty.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.evaluate([[8.0, 6.0, 0.0]]).reason(0)
        ''
        """
        code = int(self.codes[index])
        text = REASONS[code]
        if code == ILL_CONDITIONED:
            # far from the origin the coordinates as given lose the digits the bound needs
            size = self.robot.mechanism.size
            away = float(input_inflation(self.points[index][None], size)[0]) - 1
            if away > FAR:
                text += (f"; its joints are {away:.3g} times its size from the origin, where "
                         f"the coordinates as given are known to {EPS * away:.2g} of the "
                         "size: give them from a nearby origin (every result but the "
                         "coordinates stays the same)")
        return text

    def undefined(self, name: str, index: int = 0) -> str:
        """Say why measure ``name`` has no finite value at configuration ``index``.

        The empty string if it has one.

        Parameters
        ----------
        name : str
            A measure.
        index : int
            A configuration.

        Returns
        -------
        str
            Why the measure is undefined there, or empty.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.evaluate([[8.0, 6.0, 0.0]]).undefined("distance")
        ''
        """
        value = float(self.values[name][index])
        if math.isfinite(value):
            return ""
        if not self.valid[index]:
            return self.reason(index)
        groups = self.local.shape[1]
        if groups < 2:
            return (f"the robot has {'one' if groups == 1 else 'no'} distinct platform "
                    "centre; the measures compare two or more")
        if np.isnan(self.local[index]).any():
            return ("a sub-mechanism's centre is undefined at this configuration (its "
                    "platform does not move relative to the ground)")
        if math.isinf(value):
            return ("a centre is at infinity: the Euclidean measures are infinite there "
                    "(see projective)")
        return "undefined at this configuration"

    def row(self, index: int) -> Evaluation:
        """Return configuration ``index`` alone, as a single evaluation.

        Parameters
        ----------
        index : int
            A configuration.

        Returns
        -------
        Evaluation
            That configuration alone (indexing gives scalars).

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> round(robot.evaluate([[8.0, 6.0, 0.0]]).row(0)["distance"], 4)
        1.5073
        """
        states = None if self.states is None else self.states[index : index + 1]
        return Evaluation(self.robot, self.local[index : index + 1],
                          {k: v[index : index + 1] for k, v in self.values.items()},
                          self.valid[index : index + 1], self.codes[index : index + 1],
                          self.points[index : index + 1], self.axes[index : index + 1],
                          states, True)

    def state(self, index: int = 0) -> State:
        """Return the position model's state of configuration ``index``.

        Parameters
        ----------
        index : int
            A configuration.

        Returns
        -------
        State
            Its position-model state.

        Raises
        ------
        ValueError
            If the configurations were given as joint positions, not placed.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.evaluate([[8.0, 6.0, 0.0]]).state(0).batched
        False
        """
        if self.states is None:
            raise ArgumentError("these configurations were given as joint positions, not placed")
        return State(self.states.z[index], self.states.platform[index])


@dataclass(frozen=True)
class SelfMotion:
    """Configurations along a one-parameter self-motion, continuous with the start.

    Attributes
    ----------
    parameter : Parameter
        The redundant parameter followed.
    values : ndarray, shape (K,)
        Its values.
    states : State
        The batch of configurations.
    in_range : ndarray of bool, shape (K,)
        Whether every actuator is in range.
    start : int
        The index of the starting configuration.

    Examples
    --------
    >>> import icrgraph
    >>> sweep = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).self_motion()
    >>> sweep.parameter.name, bool(sweep.in_range.any())
    ('P3', True)
    """

    parameter: Parameter
    values: Array
    states: State
    in_range: npt.NDArray[np.bool_]
    start: int


@dataclass(frozen=True)
class Arc:
    """The singularity-free stretch of the self-motion that holds a configuration.

    Along one redundant parameter (the others held).

    Attributes
    ----------
    parameter : Parameter
        The redundant parameter.
    value : float
        Its value at the configuration.
    low, high : float
        The arc's ends (radians, or file units).
    low_end, high_end : str
        What ends it on each side: ``"singularity"``, ``"range"`` (an actuator reaches the
        end of its declared range first, there exactly), ``"assembly"`` (the self-motion
        cannot be assembled further), ``"turn"`` (a full turn without one) or ``"singular"``
        (the configuration itself is singular: the arc is empty).
    singularities : tuple of float
        Every singular value found along the sweep, in order (the arc lies between two).
        The two that end the arc are refined by Brent's method to 1e-12; the others too
        while there are at most ``MAX_REFINED``, else they are the midpoints of their
        brackets (one sweep step).

    Examples
    --------
    >>> import icrgraph
    >>> arc = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).arc()
    >>> arc.low_end, arc.high_end
    ('singularity', 'singularity')
    """

    parameter: Parameter
    value: float
    low: float
    high: float
    low_end: str
    high_end: str
    singularities: tuple[float, ...]

    @property
    def margins(self) -> tuple[float, float]:
        """How far the configuration is from each end, in the parameter's unit."""
        return self.value - self.low, self.high - self.value

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies inside the arc.

        Parameters
        ----------
        value : float
            A value of its parameter.

        Returns
        -------
        bool
            Whether it lies inside the arc.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> arc = robot.arc()
        >>> arc.contains(arc.value)
        True
        """
        return bool(self.low <= value <= self.high)

    def crossed(self, value: float) -> int:
        """How many singularities lie between the configuration and ``value``.

        Parameters
        ----------
        value : float
            A value of its parameter.

        Returns
        -------
        int
            The singularities a move from the arc's value to it crosses (as far as the sweep
            saw).

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> arc = robot.arc()
        >>> arc.crossed(arc.high + 0.1)
        1
        """
        low, high = sorted((self.value, value))
        return int(sum(low < s < high for s in self.singularities))

    def to_dict(self) -> dict[str, Any]:
        """Plain data (angles in degrees).

        Returns
        -------
        dict
            Plain data (degrees for an angle).

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> sorted(robot.arc().to_dict())[:2]
        ['high', 'high_end']
        """
        unit = math.degrees if self.parameter.angular else float
        return {"parameter": self.parameter.name, "value": unit(self.value),
                "low": unit(self.low), "high": unit(self.high), "low_end": self.low_end,
                "high_end": self.high_end,
                "margins": [unit(m) for m in self.margins],
                "singularities": [unit(v) for v in self.singularities],
                "unit": "deg" if self.parameter.angular else "length"}
