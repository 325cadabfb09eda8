"""The robot model and its one pipeline.

One immutable object holding what every analysis of a robot needs, and the one pipeline that places,
reconfigures and measures it.

A :class:`Robot` is built once from a :class:`~icrgraph.model.Mechanism` (in the manner of
pinocchio's Model, kept apart from the states and results computed on it). It holds the
position model, the sub-mechanisms with their closure plans and centre groups, the compiled
centre kernel, the actuator ranges and one **reference frame**, the robot's own, from its
file's configuration. Every measure of every configuration, before and after a
reconfiguration, across a map or the design variants of a sweep, is taken in that frame, so
that values compare.

:meth:`Robot.evaluate` is the pipeline: platform poses and redundant parameters in, an
:class:`Evaluation` out, with the centres, every measure, a validity mask and the reason for
each invalid configuration. ``analyze``, ``avoid``, maps, the self-motion, sweeps and the
benchmark all go through it.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
>>> robot.groups, robot.kinematic_redundancy, robot.actuation_redundancy
(3, 1, 0)
>>> result = robot.evaluate()                       # the file's configuration
>>> round(float(result["distance"]), 4)
1.5073
>>> batch = robot.evaluate([[8, 6, 0], [8.5, 6, 0]], [[140], [150]], degrees=True)
>>> batch.valid
array([ True,  True])
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph.errors import NoPlatformError, NoRedundancyError, UnreachableError
from icrgraph.geometry import Frame, canonical
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import Parameter, State
from icrgraph.measures import REGISTRY, CentreSet, measure
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._submechanisms import SingularityModel
from icrgraph.structure._topology import Topology, topology

__all__ = ["Arc", "Evaluation", "Robot", "SelfMotion"]

#: A configuration whose locked constraint matrix (unit frame) has 1/cond below this is
#: singular: its arc is empty.
SINGULAR_RCOND = 1e-10
#: Roots refined by Brent's method along one sweep beyond the arc's two ends.
MAX_REFINED = 24

Array = npt.NDArray[np.float64]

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


def _unit(h: Array) -> Array:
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
    >>> found = Robot.of(icrgraph.load("baron2018-rpr")).evaluate([[8.0, 6.0, 0.0]])
    >>> found.valid.tolist(), found.centres.shape
    ([True], (1, 3, 3))
    """

    robot: Robot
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
            raise KeyError(f"{name!r} was not asked for; asked: {', '.join(self.values)}")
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
        return REASONS[int(self.codes[index])]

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
            raise ValueError("these configurations were given as joint positions, not placed")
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
    >>> sweep = Robot.of(icrgraph.load("baron2018-rpr")).self_motion()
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
        What ends it on each side: ``"singularity"``, ``"assembly"`` (the self-motion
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
    >>> arc = Robot.of(icrgraph.load("baron2018-rpr")).arc()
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


class Robot:
    """A robot's model: built once from a mechanism, immutable, evaluated on any batch.

    Parameters
    ----------
    mechanism : Mechanism
        The robot at its reference configuration. It needs a platform held by two or more
        joints.
    frame : Frame, optional
        The reference frame of the measures (default: the robot's own, from the joints of
        ``mechanism``). Design variants of one robot share the frame of the original.
    max_removed : int, optional
        Bound on the links a sub-mechanism removes.

    Raises
    ------
    NoPlatformError
        If the mechanism has no platform, a platform held by a single joint, or no
        mobility-1 sub-mechanism.

    Examples
    --------
    >>> import icrgraph
    >>> robot = Robot(icrgraph.load("3rpr"))
    >>> [robot.singularity.group_label(g) for g in range(robot.groups)]
    ['without 2', 'without 3', 'without 4']
    """

    def __init__(self, mechanism: Mechanism, *, frame: Frame | None = None,
                 max_removed: int | None = None) -> None:
        m = mechanism
        if m.platform is None:
            raise NoPlatformError(
                f"{m.name} names no platform: a robot's analysis compares the centres of its "
                "platform (add platform: LINK to the file)")
        held = m.joints_of(m.platform)
        if len(held) < 2:
            raise NoPlatformError(
                f"{m.name}: the platform {m.platform!r} is held by "
                f"{'one joint, ' + held[0].name if held else 'no joint'}: a point "
                "end-effector, free to turn about it, so its orientation is no task freedom "
                "and no sub-mechanism moves it. icrgraph analyses a platform link held by two "
                "or more joints: make the platform a link that carries the end-effector's "
                "joints (for a five-bar, one of the two distal links)")
        structure = topology(m, max_removed=max_removed)
        values = {
            "mechanism": m,
            "structure": structure,
            "positions": PositionModel(m),
            "singularity": SingularityModel.build(m, found=structure.submechanisms),
            "frame": frame if frame is not None else Frame.of(m.points),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    mechanism: Mechanism
    structure: Topology
    positions: PositionModel
    singularity: SingularityModel
    frame: Frame

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a Robot is immutable; build another one")

    def __repr__(self) -> str:
        return (f"<Robot {self.mechanism.name!r}: {len(self.singularity.submechanisms)} "
                f"sub-mechanisms, {self.groups} distinct centres, kinematic redundancy "
                f"{self.kinematic_redundancy}, actuation redundancy "
                f"{self.actuation_redundancy}>")

    @classmethod
    def of(cls, mechanism: Mechanism) -> Robot:
        """Return the robot of ``mechanism``, built once and reused (cached per mechanism).

        Parameters
        ----------
        mechanism : Mechanism
            The robot's file.

        Returns
        -------
        Robot
            The model, built once per mechanism.

        Examples
        --------
        >>> import icrgraph
        >>> Robot.of(icrgraph.load("baron2018-rpr")) is Robot.of(icrgraph.load("baron2018-rpr"))
        True
        """
        return _cached(mechanism)

    def variant(self, mechanism: Mechanism) -> Robot:
        """Return a design variant, measured in this robot's frame.

        The same topology, other joint positions.

        Parameters
        ----------
        mechanism : Mechanism
            The same topology with other joint positions.

        Returns
        -------
        Robot
            Its model, in this robot's frame (so that measures compare).

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> robot.variant(m.with_configuration(m.points * 1.1)).groups
        3
        """
        return Robot(mechanism, frame=self.frame)

    # -- what it is ----------------------------------------------------------------------------
    @property
    def groups(self) -> int:
        """The number of distinct platform centres."""
        return len(self.singularity.groups)

    @property
    def redundant(self) -> tuple[Parameter, ...]:
        """The redundant parameters: one per freedom of the self-motion."""
        return self.positions.redundant

    @property
    def actuators(self) -> tuple[Parameter, ...]:
        """The actuated joint variables."""
        return self.positions.actuators

    @property
    def kinematic_redundancy(self) -> int:
        """The dimension of the self-motion with the platform held."""
        return self.structure.kinematic_redundancy

    @property
    def actuation_redundancy(self) -> int:
        """How many more actuators than freedoms."""
        return self.structure.actuation_redundancy

    @property
    def initial(self) -> State:
        """The state of the file's configuration."""
        return self.positions.initial

    @property
    def scale(self) -> float:
        """The length unit of the robot's frame (its joints' root-mean-square spread)."""
        return float(self.frame.scale[0])

    @cached_property
    def kernel(self) -> Any:
        """The compiled centres (:class:`~icrgraph.icr.CentreKernel`).

        None where a plan cannot compile.
        """
        from icrgraph.icr._trace import CentreKernel

        m = self.mechanism
        plans = [self.singularity.plans[g[0]] for g in self.singularity.groups]
        try:
            return CentreKernel(plans, m.ground, m.platform, self.frame)
        except ValueError:
            return None

    # -- the pipeline ------------------------------------------------------------------------
    def _targets(self, values: npt.ArrayLike | None, width: int, degrees: bool,
                 angular: Sequence[bool]) -> Array | None:
        if values is None:
            return None
        out = np.array(values, dtype=np.float64)
        out = out.reshape(-1, width) if width else out.reshape(-1, 0)
        if degrees:
            out[:, np.asarray(angular, dtype=bool)] = np.radians(
                out[:, np.asarray(angular, dtype=bool)])
        return out

    def place(self, poses: npt.ArrayLike | None = None, redundant: npt.ArrayLike | None = None,
              *, start: State | None = None, degrees: bool = False,
              previous: State | None = None) -> tuple[State, npt.NDArray[np.int8]]:
        """Place the platform and set the redundancy: states and reason codes.

        The platform is moved from ``start`` (default: the file's configuration) to each
        pose along a straight path, its redundant parameters held; then the redundant
        parameters go to their targets with the platform held. The assembly branch is the
        one continuous with the start.

        Parameters
        ----------
        poses : array_like, shape (N, 3) or (3,), optional
            Platform poses ``(x, y, φ)``: the centroid of its pins and the direction from its
            first pin to its second (default: where it is).
        redundant : array_like, shape (N, r) or (r,), optional
            Values of the redundant parameters (default: as they are).
        start : State, optional
            Where to start from, one state or a batch.
        degrees : bool
            Whether the angles given (φ and angular redundant parameters) are in degrees.
        previous : State, optional
            The samples before ``start`` on a continuation (batched like it): the first
            solve from ``start`` is predicted from both (see
            :meth:`~icrgraph.kinematics.PositionModel.solve_batch`).

        Returns
        -------
        states : State
            A batch of states (NaN where not placed).
        codes : ndarray of int8, shape (N,)
            Why each configuration is invalid, as an index into :data:`REASONS` (0: valid).

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> states, codes = robot.place([[8.0, 6.0, 0.0]], [[135.0]], degrees=True)
        >>> codes.tolist()                              # 0: placed
        [0]
        """
        positions = self.positions
        parameters = self.redundant
        angular = [p.angular for p in parameters]
        pose_rows = self._targets(poses, 3, degrees, [False, False, True])
        targets = self._targets(redundant, len(parameters), degrees, angular)
        start = start if start is not None else self.initial
        count = max(len(start), len(pose_rows) if pose_rows is not None else 1,
                    len(targets) if targets is not None else 1)
        z0, p0 = positions.as_batch(start)
        state = State(np.broadcast_to(z0, (count, z0.shape[1])).copy(),
                      np.broadcast_to(p0, (count, 3)).copy())
        before = None
        if previous is not None:
            z1, p1 = positions.as_batch(previous)
            before = State(np.broadcast_to(z1, (count, z1.shape[1])),
                           np.broadcast_to(p1, (count, 3)))
        codes = np.zeros(count, dtype=np.int8)
        for given in (pose_rows, targets):
            if given is not None:
                bad = ~np.isfinite(np.broadcast_to(given, (count, given.shape[1]))).all(axis=1)
                codes[bad] = NOT_FINITE
        if pose_rows is not None:
            current = positions.values(state, parameters)
            ok = codes == VALID
            rows = np.flatnonzero(ok)
            placed, done = positions.solve_batch(
                current[rows], poses=np.broadcast_to(pose_rows, (count, 3))[rows],
                start=state[rows], previous=None if before is None else before[rows])
            before = None
            state.z[rows], state.platform[rows] = placed.z, placed.platform
            codes[rows[~done]] = NOT_PLACED
        if targets is not None and parameters:
            rows = np.flatnonzero(codes == VALID)
            moved, done = positions.solve_batch(
                np.broadcast_to(targets, (count, len(parameters)))[rows], start=state[rows],
                previous=None if before is None else before[rows])
            state.z[rows], state.platform[rows] = moved.z, moved.platform
            codes[rows[~done]] = NOT_RECONFIGURED
        rows = np.flatnonzero(codes == VALID)
        if rows.size:
            inside = positions.in_range(state[rows])
            codes[rows[~inside]] = OUT_OF_RANGE
        invalid = codes != VALID
        state.z[invalid] = np.nan
        state.platform[invalid] = np.nan
        return state, codes

    def evaluate(self, poses: npt.ArrayLike | None = None,
                 redundant: npt.ArrayLike | None = None, *,
                 measures: Iterable[str] | None = None, start: State | None = None,
                 degrees: bool = False, previous: State | None = None) -> Evaluation:
        """Place, reconfigure, mask and measure: the robot's one pipeline.

        Parameters
        ----------
        poses : array_like, shape (N, 3) or (3,), optional
            Platform poses ``(x, y, φ)``, as for :meth:`place`. With neither poses nor
            redundant parameters, the configuration of ``start`` (default: the file's) is
            measured.
        redundant : array_like, shape (N, r) or (r,), optional
            Values of the redundant parameters (default: as they are).
        measures : iterable of str, optional
            Names in :data:`~icrgraph.measures.REGISTRY` (default: all).
        start : State, optional
            Where to start from, one state or a batch.
        degrees : bool
            Whether the angles given (φ and angular redundant parameters) are in degrees.
        previous : State, optional
            The samples before ``start`` on a continuation, as for :meth:`place`.

        Returns
        -------
        Evaluation
            One configuration if ``poses`` and ``redundant`` are single (or absent), else a
            batch.

        Raises
        ------
        UnknownNameError
            If a measure is unknown.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> found = robot.evaluate([[8.0, 6.0, 0.0]])
        >>> found.valid.tolist(), found["distance"].round(4).tolist()
        ([True], [1.5073])
        """
        single = all(v is None or np.ndim(v) <= 1 for v in (poses, redundant)) and (
            start is None or not start.batched)
        state, codes = self.place(poses, redundant, start=start, degrees=degrees,
                                  previous=previous)
        return self._measured(state, codes, measures, single)

    def evaluate_states(self, states: State, *,
                        measures: Iterable[str] | None = None) -> Evaluation:
        """Measure configurations already placed by the position model (one or a batch).

        Those outside the actuator ranges are masked.

        Parameters
        ----------
        states : State
            Configurations placed by :attr:`positions`.
        measures : iterable of str, optional
            The measures (default: all).

        Returns
        -------
        Evaluation
            The centres and measures, invalid where an actuator is out of range.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> round(float(robot.evaluate_states(robot.initial)["projective"]), 4)
        0.2018
        """
        single = not states.batched
        batch = states if states.batched else State(states.z[None], states.platform[None])
        codes = np.zeros(len(batch), dtype=np.int8)
        finite = np.isfinite(batch.z).all(axis=1) & np.isfinite(batch.platform).all(axis=1)
        codes[~finite] = NOT_PLACED
        rows = np.flatnonzero(finite)
        if rows.size:
            codes[rows[~self.positions.in_range(batch[rows])]] = OUT_OF_RANGE
        return self._measured(batch, codes, measures, single)

    def measure(self, points: npt.ArrayLike, axes: npt.ArrayLike | None = None, *,
                measures: Iterable[str] | None = None, check: bool = False,
                backend: str = "auto") -> Evaluation:
        """Measure joint positions ``(joints, 2)`` or ``(N, joints, 2)`` given directly.

        No placement and no range check: any geometry with the robot's topology. With ``check=True``
        each configuration also has the velocity check of every sub-mechanism (slower: the general
        path), which finds those at singular configurations of their own. ``backend`` is ``"auto"``,
        ``"numba"`` or ``"numpy"`` (see :func:`~icrgraph.backend._launch.choose`): the results are
        the same.

        Parameters
        ----------
        points : array_like
            Joint positions, ``(joints, 2)`` or ``(N, joints, 2)``.
        axes : array_like, optional
            Slide directions (default: the file's).
        measures : iterable of str, optional
            The measures (default: all).
        check : bool
            Whether to add the velocity check of every sub-mechanism.
        backend : {"auto", "numba", "numpy"}
            Where the centres are computed.

        Returns
        -------
        Evaluation
            The centres and measures.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.measure(robot.mechanism.points).values["distance"].round(4).tolist()
        [1.5073]
        """
        single, batch, axes_batch = self.mechanism.batch(points, axes)
        # codes None: the inputs' finiteness is checked where it is cheapest (after the
        # compiled kernel, only on the configurations it could not do)
        return self._evaluate(batch, axes_batch, None, None, measures, single, check,
                              backend)

    def _measured(self, states: State, codes: npt.NDArray[np.int8],
                  measures: Iterable[str] | None, single: bool) -> Evaluation:
        points = self.positions.points(states)
        axes = self.positions.axes(states)
        return self._evaluate(points, axes, codes, states, measures, single)

    def _evaluate(self, points: Array, axes: Array, codes: npt.NDArray[np.int8] | None,
                  states: State | None, measures: Iterable[str] | None,
                  single: bool, check: bool = False, backend: str = "auto") -> Evaluation:
        names = list(REGISTRY) if measures is None else list(dict.fromkeys(measures))
        chosen = [measure(name) for name in names]
        n = len(points)
        # With the check, the compiled path runs where the compiled check does too: the
        # configurations it flags (a sub-mechanism singular, or its platform at rest) go to
        # the general path, which flags them as before.
        compiled = (self._compiled(backend, n) if n and (not check or self._checkable(
            backend, n)) else None)
        unchecked = codes is None
        if codes is None:
            codes = np.zeros(n, dtype=np.int8)
            if compiled is None:
                codes[~np.isfinite(points).all(axis=(1, 2))] = NOT_FINITE
        valid = codes == VALID
        rows = np.flatnonzero(valid)
        everything = rows.size == n

        def take(array: Array, at: npt.NDArray[np.intp]) -> Array:
            return array if at is rows and everything else array[at]

        flagged = np.zeros(n, dtype=bool)
        if compiled is not None:
            found, measured, redo = compiled(take(points, rows), take(axes, rows))
            at = {m.name: k for k, m in enumerate(compiled.measures)}
            if everything:   # the common case: the kernel's arrays are the results
                local, values = found, {m.name: measured[at[m.name]] for m in chosen}
            else:
                local = np.full((n, self.groups, 3), np.nan)
                local[rows] = found
                values = {m.name: np.full(n, np.nan) for m in chosen}
                for m in chosen:
                    values[m.name][rows] = measured[at[m.name]]
            rest = rows[redo]
            if check:
                doubtful = self._check(take(points, rows), take(axes, rows))
                if doubtful.size:
                    rest = np.union1d(rest, rows[doubtful])
            if unchecked and rest.size:   # not finite numbers: not for the general path
                bad = ~np.isfinite(points[rest]).all(axis=(1, 2))
                codes[rest[bad]], local[rest[bad]] = NOT_FINITE, np.nan
                rest = rest[~bad]
            if rest.size:
                local[rest], flagged[rest] = self._general_local(points[rest], axes[rest],
                                                                 check)
        else:
            local = np.full((n, self.groups, 3), np.nan)
            values = {m.name: np.full(n, np.nan) for m in chosen}
            rest = rows
            if rows.size:
                local[rows], flagged[rows] = self.centres_local(
                    take(points, rows), take(axes, rows), flags=True, check=check,
                    backend="numpy")
        good = rest[~flagged[rest]]
        if good.size:
            shared = CentreSet(local if good.size == n else local[good], self.scale)
            with np.errstate(invalid="ignore"):
                for m in chosen:
                    values[m.name][good] = m(shared)
        codes = codes.copy()
        codes[valid & flagged] = ILL_CONDITIONED
        return Evaluation(self, local, values, codes == VALID, codes, points, axes, states,
                          single)

    @cached_property
    def compiled(self) -> Any:
        """The compiled centres and measures (:class:`~icrgraph.backend._programs.MeasureKernel`).

        None where the plans have no compiled form; built on first use, compiled (or loaded from the
        cache) on its first call.
        """
        from icrgraph.backend._programs import MeasureKernel

        return None if self.kernel is None else MeasureKernel(self.kernel, REGISTRY.values())

    @cached_property
    def lambda_kernel(self) -> Any:
        """The compiled λ step (:data:`~icrgraph.backend._launch.LAMBDA`, shared by every robot).

        None where the centres have no compiled form.
        """
        from icrgraph.backend._launch import LAMBDA

        return None if self.kernel is None else LAMBDA

    @cached_property
    def _check_tables(self) -> tuple[Array, ...] | None:
        """The distinct centres' sub-mechanisms as the tables of the compiled velocity check.

        The tables of :data:`~icrgraph.backend._launch.CHECK`, or None where one has a pair it
        does not write.
        """
        from icrgraph.backend._programs import pair_tables

        singularity = self.singularity
        chains = [singularity.plans[g[0]].chain for g in singularity.groups]
        tables = pair_tables(chains)
        if tables is None:
            return None
        platform = np.array([c.body_of(self.mechanism.platform) for c in chains],
                            dtype=np.int64)
        return (*tables, platform)

    def _checkable(self, backend: str, size: int) -> bool:
        from icrgraph.backend._launch import CHECK, choose

        return (self._check_tables is not None and choose(backend, size, CHECK) == "numba"
                and self._compiled(backend, size) is not None)

    def _check(self, points: Array, axes: Array) -> npt.NDArray[np.bool_]:
        """Find where a sub-mechanism is not plainly regular, by the compiled check.

        It may be at a singular configuration of its own, or its platform at rest: the general
        path's velocity check decides.
        """
        from icrgraph.backend._launch import CHECK
        from icrgraph.backend._programs import batch_axes

        points = np.ascontiguousarray(points, dtype=np.float64)
        axes, step = batch_axes(axes)
        doubtful = np.empty(len(points), dtype=np.bool_)
        head = (step, *self._check_head)
        CHECK.launch(len(points), (points, axes, *head, doubtful))
        return np.flatnonzero(doubtful)

    @cached_property
    def _check_head(self) -> tuple[Any, ...]:
        from icrgraph.icr._steps import EPS
        from icrgraph.structure._velocity import RANK_TOLERANCE

        frame = self.frame
        # a thousand times wider than the general path's bounds on each side
        return (float(frame.centre[0, 0]), float(frame.centre[0, 1]), float(frame.scale[0]),
                *self._check_tables, 1e3 * RANK_TOLERANCE, 1e6 * EPS)

    def _compiled(self, backend: str, size: int) -> Any:
        """Return the compiled kernel if ``backend`` runs a batch of ``size`` there, else None.

        ``backend`` as for :func:`~icrgraph.backend._launch.choose`.
        """
        from icrgraph.backend._config import LOAD_AT
        from icrgraph.backend._launch import CENTRES, choose

        if backend == "numpy":
            return None
        if backend == "auto" and size < LOAD_AT and not (CENTRES.loaded or CENTRES.prepared):
            return None   # a small batch would not load it (nor trace the robot's program)
        if choose(backend, size, self.compiled) == "numba" and self.compiled is not None:
            return self.compiled
        return None

    def _general_local(self, points: Array, axes: Array, check: bool
                       ) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Centres in the frame by the general path, and which are flagged."""
        world, marks = self.singularity.distinct(points, axes, flags=True, check=check)
        flagged = (marks != 0).any(axis=-1) if marks.size else np.zeros(len(points), bool)
        return _unit(self.frame.to_local_homogeneous(world)), flagged

    def centres_local(self, points: Array, axes: Array, *, flags: bool = False,
                      check: bool = False, backend: str = "auto") -> Any:
        """Compute the distinct centres ``(N, G, 3)`` of joint positions ``(N, joints, 2)``.

        As unit homogeneous vectors in the robot's frame: by the compiled kernel (numba, or its
        numpy form: ``backend`` as for :func:`~icrgraph.backend._launch.choose`), with the
        configurations it flags redone by the general path. With ``flags=True``, also which
        configurations have a centre that is ill-conditioned even there ``(N,)``; with
        ``check=True`` every configuration takes the general path with its velocity check, which
        also flags a sub-mechanism at a singular configuration of its own.

        Parameters
        ----------
        points, axes : ndarray, shape (N, joints, 2)
            Configurations.
        flags : bool
            Whether to return each centre's flags too.
        check : bool
            Whether to add the velocity check.
        backend : {"auto", "numba", "numpy"}
            Where they are computed.

        Returns
        -------
        ndarray, shape (N, G, 3)
            The centres (and their flags with ``flags``).

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> robot.centres_local(m.points[None], m.axes[None]).shape
        (1, 3, 3)
        """
        kernel = self.kernel
        compiled = None if check else self._compiled(backend, len(points))
        if compiled is not None:
            local, redo = compiled.centres(points, axes)
        elif kernel is not None and not check:
            local, redo = kernel(points, axes)
        else:
            local, redo = np.empty((len(points), self.groups, 3)), np.ones(len(points), bool)
        flagged = np.zeros(len(points), dtype=bool)
        if redo.any():
            rows = np.flatnonzero(redo)
            local[rows], flagged[rows] = self._general_local(points[rows], axes[rows], check)
        return (local, flagged) if flags else local

    # -- along the self-motion ------------------------------------------------------------
    def self_motion(self, state: State | None = None, *, which: int = 0,
                    step: float | None = None, span: float | None = None) -> SelfMotion:
        """Follow the self-motion both ways from ``state`` along redundant parameter ``which``.

        Any others held, until it cannot be assembled, or half a turn each way (angles), or ``span``
        each way (lengths and slides, default twice the size).

        Parameters
        ----------
        state : State, optional
            Where to start (default: the file's configuration).
        which : int
            The redundant parameter followed.
        step : float, optional
            The step (default 1 degree, or 1% of the size).
        span : float, optional
            How far each way.

        Returns
        -------
        SelfMotion
            The values, states and range flags along it.

        Raises
        ------
        NoRedundancyError
            If the robot has no kinematic redundancy.

        Examples
        --------
        >>> import icrgraph
        >>> sweep = Robot.of(icrgraph.load("baron2018-rpr")).self_motion()
        >>> sweep.parameter.name, len(sweep.values)
        ('P3', 361)
        """
        positions = self.positions
        if not self.redundant:
            raise NoRedundancyError(self.no_redundancy())
        state = self.initial if state is None else state
        parameter = self.redundant[which]
        size = self.mechanism.size
        if step is None:
            step = math.radians(1.0) if parameter.angular else 0.01 * size
        if span is None:
            span = math.pi if parameter.angular else 2.0 * size
        here = positions.values(state, self.redundant)
        start_value = float(here[which])
        count = int(span / step)
        # radians for an angle, a fraction of the size for a length (as solve_batch reads it)
        max_step = min(step, math.radians(5)) if parameter.angular else 0.05
        # Both ways at once, each sample solved from the two before it (a secant prediction,
        # see solve_batch: a couple of Newton iterations a sample): the branch a sweep step by
        # step follows, a side stopping where it can no longer be assembled.
        sides = [-1.0, 1.0]
        found: list[list[State]] = [[], []]
        current = State(np.stack([state.z, state.z]), np.stack([state.platform] * 2))
        previous = None
        for k in range(1, count + 1):
            targets = np.repeat(here[None], len(sides), axis=0)
            targets[:, which] = [start_value + side * k * step for side in sides]
            batch, ok = positions.solve_batch(targets, start=current, max_step=max_step,
                                              previous=previous)
            for row, side in enumerate(sides):
                if ok[row]:
                    found[side > 0].append(State(batch.z[row], batch.platform[row]))
            previous = current
            if not ok.all():
                sides = [side for side, good in zip(sides, ok, strict=True) if good]
                if not sides:
                    break
                batch = State(batch.z[ok], batch.platform[ok])
                previous = State(previous.z[ok], previous.platform[ok])
            current = batch
        reach = [len(found[0]), len(found[1])]
        ordered = [*found[0][::-1], state, *found[1]]
        states = State(np.stack([s.z for s in ordered]), np.stack([s.platform for s in ordered]))
        values = start_value + step * np.arange(-reach[0], reach[1] + 1)
        return SelfMotion(parameter, values, states, positions.in_range(states), reach[0])

    def centre_speeds(self, state: State | None = None) -> Array:
        """Measure how fast each distinct centre moves along the self-motion at ``state``.

        Length per radian (or per unit length) of the redundant parameters, the norm over them;
        infinite for a centre at infinity, zero without redundancy. By central differences along the
        self-motion's tangent, in one batch of 1 + 2r configurations.

        Parameters
        ----------
        state : State, optional
            The configuration (default: the file's).

        Returns
        -------
        ndarray, shape (G,)
            Each distinct centre's speed along the self-motion.

        Examples
        --------
        >>> import icrgraph
        >>> speeds = Robot.of(icrgraph.load("baron2018-rpr")).centre_speeds()
        >>> speeds.shape, bool((speeds >= 0).all())
        ((3,), True)
        """
        positions = self.positions
        state = self.initial if state is None else state
        if not self.redundant:
            return np.zeros(self.groups)
        return self.speeds_at(state, positions.points(state), positions.axes(state))

    def speeds_at(self, state: State, points: Array, axes: Array) -> Array:
        """Run :meth:`centre_speeds` of a state given by its joint positions and slide directions.

        One configuration.

        Parameters
        ----------
        state : State
            One configuration.
        points, axes : ndarray, shape (joints, 2)
            Its joint positions and slide directions.

        Returns
        -------
        ndarray, shape (G,)
            The centres' speeds.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> p = robot.positions
        >>> robot.speeds_at(robot.initial, p.points(robot.initial), p.axes(robot.initial)).shape
        (3,)
        """
        if not self.redundant:
            return np.zeros(self.groups)
        rates, axis_rates = self.self_motion_rates(state, points, axes)
        h = self._speed_steps
        steps = rates.transpose(2, 0, 1) * h[:, None, None]          # (r, joints, 2)
        turns = axis_rates.transpose(2, 0, 1) * h[:, None, None]
        local = self.centres_local(np.concatenate([points + steps, points - steps]),
                                   np.concatenate([axes + turns, axes - turns]))
        # canonical in the frame, where the centres are decided finite or not; a difference
        # of world points is the frame's difference scaled
        found = canonical(local)
        at_infinity = (found[..., 2] == 0).any(axis=0)
        r = len(h)
        gap = (found[:r, :, :2] - found[r:, :, :2]) * (self.scale / (2 * h[:, None, None]))
        speed = np.sqrt((gap ** 2).sum(axis=(0, 2)))
        return np.where(at_infinity | ~np.isfinite(speed), np.inf, speed)

    @cached_property
    def _speed_steps(self) -> Array:
        """The steps of the central differences of :meth:`centre_speeds`.

        1e-6 radians, or 1e-6 of the size for a length, of each redundant parameter.
        """
        return np.array([1e-6 if p.angular else 1e-6 * self.mechanism.size
                         for p in self.redundant])

    @cached_property
    def _joint_bodies(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """For each joint, a body of the free chain its point is fixed in, and its axis's guide.

        The guide is the body its axis turns with (the ground for a joint with no axis).
        """
        from icrgraph.structure._chain import free_chain

        chain = free_chain(self.mechanism)
        point = np.zeros(len(self.mechanism.joints), dtype=np.intp)
        guide = np.zeros(len(self.mechanism.joints), dtype=np.intp)
        for pair in chain.pairs:
            if pair.axis_joint is not None:   # a slide's point is the slider's, a slot's pin too
                point[pair.axis_joint], guide[pair.axis_joint] = pair.bodies[1], pair.bodies[0]
            elif pair.point is not None:
                point[pair.point] = pair.bodies[0]
        return point, guide

    @cached_property
    def _mechanism_frame(self) -> tuple[float, float, float]:
        frame = Frame.of(self.mechanism.points)
        return float(frame.centre[0, 0]), float(frame.centre[0, 1]), float(frame.scale[0])

    def _direct(self, points: Array, axes: Array) -> tuple[Array, Array] | None:
        """Return the compiled direct Jacobian and its twists at one configuration.

        See :func:`~icrgraph.kinematics._jacobian.direct_twists`, with L = 1; None where it does not
        run. The last one is kept (an analysis asks twice: for J and for the self-motion).
        """
        from icrgraph.backend._launch import DIRECT, choose
        from icrgraph.kinematics._jacobian import direct_twists

        if choose("auto", 1, DIRECT) != "numba":
            return None
        key = (points.tobytes(), axes.tobytes())
        last = self.__dict__.get("_last_direct")
        if last is not None and last[0] == key:
            return last[1]
        found = direct_twists(self.mechanism, points[None], axes[None], tuple(self.redundant))
        self.__dict__["_last_direct"] = (key, found)
        return found

    def self_motion_rates(self, state: State, points: Array, axes: Array
                           ) -> tuple[Array, Array]:
        """How the joints and slide directions move along the self-motion.

        Per unit of each redundant parameter (see :meth:`PositionModel.velocities`): from the
        compiled direct Jacobian's body twists where it is loaded (its columns for the redundant
        outputs are the self-motion, the platform still), else from the position model.

        Parameters
        ----------
        state : State
            One configuration.
        points, axes : ndarray, shape (joints, 2)
            Its joint positions and slide directions.

        Returns
        -------
        tuple of ndarray
            The joints' and the directions' rates, ``(joints, 2, r)`` each.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> p = robot.positions
        >>> moves, turns = robot.self_motion_rates(robot.initial, p.points(robot.initial),
        ...                                       p.axes(robot.initial))
        >>> moves.shape
        (7, 2, 1)
        """
        found = self._direct(points, axes)
        if found is None or not np.isfinite(found[1]).all():
            return self.positions.velocities(state)
        r = len(self.redundant)
        columns = found[1][0, :, 3:3 + r]                              # (unknowns, r)
        twists = np.concatenate([np.zeros((1, 3, r)), columns.reshape(-1, 3, r)])
        cx, cy, scale = self._mechanism_frame
        omega = twists[:, 0]
        vx = scale * twists[:, 1] + omega * cy     # the velocity of the world origin
        vy = scale * twists[:, 2] - omega * cx
        body, guide = self._joint_bodies
        w = omega[body]
        rates = np.stack([vx[body] - w * points[:, 1:2], vy[body] + w * points[:, 0:1]],
                         axis=1)                                        # (joints, 2, r)
        spin = np.stack([-axes[:, 1], axes[:, 0]], axis=-1)
        return rates, spin[:, :, None] * omega[guide][:, None, :]

    @cached_property
    def locked_chain(self) -> Any:
        """The kinematic chain of the robot with its actuators locked.

        Rigid when it is not at a singularity: the chain of :meth:`singularity_function`.
        """
        from icrgraph.structure._chain import kinematic_chain

        return kinematic_chain(self.mechanism, actuators="locked")

    def _locked_matrix(self, points: Array, axes: Array) -> Array:
        local = self.frame.to_local(np.asarray(points, dtype=np.float64))
        return self.locked_chain.constraint_matrix(local, np.asarray(axes, dtype=np.float64))

    def singularity_function(self, points: Array, axes: Array, *,
                             backend: str = "auto") -> Array:
        """Return a function of configurations that vanishes exactly at forward singularities.

        The function takes ``(N, joints, 2)`` and changes sign through the singularities: the
        determinant of the locked robot's velocity constraints (square for a robot whose locked
        mobility is zero), in the robot's frame. For an over-constrained (actuation-redundant)
        robot, which has no sign, the product of its singular values (never negative). ``backend``
        as for :func:`~icrgraph.backend._launch.choose`: compiled, the matrices are built and
        factorised one at a time instead of as a batch (the same values to rounding).

        Parameters
        ----------
        points, axes : ndarray, shape (N, joints, 2)
            Configurations.
        backend : {"auto", "numba", "numpy"}
            Where it is computed.

        Returns
        -------
        ndarray, shape (N,)
            Its values, zero at a forward singularity.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> bool(robot.singularity_function(m.points[None], m.axes[None])[0] != 0)
        True
        """
        from icrgraph.backend._launch import choose
        from icrgraph.backend._programs import determinant_kernel, locked_determinant

        points = np.asarray(points, dtype=np.float64)
        axes = np.asarray(axes, dtype=np.float64)
        chain = self.locked_chain
        kernel = determinant_kernel(chain)
        if kernel is not None and choose(backend, len(points), kernel) == "numba":
            # the factorisation of a non-finite matrix gives NaN: as the numpy path below
            return locked_determinant(chain, points, axes, self.frame.centre[0], self.scale)
        matrix = self._locked_matrix(points, axes)
        if matrix.shape[-1] == 0:
            return np.ones(len(matrix))
        # The matrix is made of the points and the (normalised) axes: finite where they are.
        finite = np.isfinite(points).all(axis=(1, 2)) & np.isfinite(axes).all(axis=(1, 2))
        if finite.all() and matrix.shape[-1] == matrix.shape[-2]:
            return np.linalg.det(matrix)   # no copy of the whole batch
        out = np.full(len(matrix), np.nan)
        rows = np.flatnonzero(finite)
        if rows.size:
            if matrix.shape[-1] == matrix.shape[-2]:
                out[rows] = np.linalg.det(matrix[rows])
            else:
                out[rows] = np.prod(np.linalg.svd(matrix[rows], compute_uv=False), axis=-1)
        return out

    def arc(self, state: State | None = None, *, which: int = 0,
            sweep: SelfMotion | None = None) -> Arc:
        """Find the singularity-free arc of the self-motion that holds ``state``.

        Along redundant parameter ``which``.

        The singular configurations are found as roots: sign changes of
        :meth:`singularity_function` along the sampled self-motion, each refined within
        its bracket by the Illinois method (so a pole, where one centre passes through
        infinity while the others do not, is never taken for one: the function has no
        poles).

        Parameters
        ----------
        state : State, optional
            The configuration (default: the file's).
        which : int
            The redundant parameter.
        sweep : SelfMotion, optional
            A sweep already followed from ``state``.

        Returns
        -------
        Arc
            Its ends, what ends them, and the margins.

        Raises
        ------
        NoRedundancyError
            If the robot has no self-motion.

        Examples
        --------
        >>> import icrgraph
        >>> arc = Robot.of(icrgraph.load("baron2018-rpr")).arc()
        >>> arc.low_end, arc.high_end
        ('singularity', 'singularity')
        """
        state = self.initial if state is None else state
        positions = self.positions
        if not self.redundant:
            raise NoRedundancyError(self.no_redundancy())
        # Scale-free test of the configuration itself (the constraint matrix is in the unit
        # frame): a singular configuration has an empty arc, and sweeping it is wasted work.
        matrix = self._locked_matrix(positions.points(state)[None],
                                     positions.axes(state)[None])
        if matrix.shape[-1] and (not np.isfinite(matrix).all() or np.linalg.cond(
                matrix[0]) * SINGULAR_RCOND > 1):
            value = float(positions.values(state, self.redundant)[which])
            return Arc(self.redundant[which], value, value, value, "singular", "singular",
                       (value,))
        sweep = self.self_motion(state, which=which) if sweep is None else sweep
        values = self.singularity_function(positions.points(sweep.states),
                                           positions.axes(sweep.states))
        others = positions.values(state, self.redundant)

        def at(value: float, base: int) -> float:
            targets = others.copy()
            targets[which] = value
            try:
                found = positions.solve(targets, start=sweep.states[base])
            except UnreachableError:
                return math.nan
            return float(self.singularity_function(positions.points(found)[None],
                                                   positions.axes(found)[None])[0])

        here = float(sweep.values[sweep.start])
        brackets = [i for i in range(len(values) - 1)
                    if np.isfinite(values[i]) and np.isfinite(values[i + 1])
                    and values[i] * values[i + 1] < 0]
        exact = [float(sweep.values[i]) for i in range(len(values))
                 if values[i] == 0 and i != sweep.start]
        below = [i for i in brackets if sweep.values[i + 1] <= here]
        above = [i for i in brackets if sweep.values[i] >= here]
        # The ends of the arc are refined always; the other roots only while few (a sweep
        # with hundreds of sign changes is a degenerate robot, and each root costs solves).
        refine = set(brackets) if len(brackets) <= MAX_REFINED else (
            set(below[-1:]) | set(above[:1]))
        roots: list[float] = list(exact)
        for i in brackets:
            a, b = float(sweep.values[i]), float(sweep.values[i + 1])
            if i not in refine:
                roots.append(0.5 * (a + b))
                continue
            roots.append(bracketed_root(lambda v, i=i: at(v, i), a, b, values[i],
                                        values[i + 1]))
        below = [r for r in roots if r < here]
        above = [r for r in roots if r > here]
        full = sweep.parameter.angular and len(sweep.values) > 2 * 179
        low_end = "singularity" if below else ("turn" if full else "assembly")
        high_end = "singularity" if above else ("turn" if full else "assembly")
        low = max(below) if below else float(sweep.values[0])
        high = min(above) if above else float(sweep.values[-1])
        return Arc(sweep.parameter, here, low, high, low_end, high_end, tuple(sorted(roots)))

    def no_redundancy(self) -> str:
        """Why the robot has no self-motion, in words (for messages).

        Returns
        -------
        str
            The message.

        Examples
        --------
        >>> import icrgraph
        >>> Robot.of(icrgraph.load("3rpr")).no_redundancy().startswith("3rpr has no kinematic")
        True
        """
        m = self.mechanism
        text = (f"{m.name} has no kinematic redundancy: with its platform held it cannot "
                "move (its self-motion is a single configuration), so there is nothing to "
                "reconfigure")
        if self.actuation_redundancy:
            text += (f". It is actuation-redundant instead ({len(self.actuators)} actuators "
                     f"for {self.structure.instantaneous_free} freedoms): the extra actuators "
                     "over-constrain it, they do not add a motion")
        return text + f"; `icrgraph analyze {m.name}` still gives its distance to singularity"

    def jacobian(self, states: State | None = None, *, length: float = 1.0) -> Any:
        """Compute Jacobian indices at ``states`` (one or a batch; default the file's).

        With the robot's redundant parameters as outputs (see :func:`~icrgraph.jacobian_indices`).

        Parameters
        ----------
        states : State, optional
            Configurations (default: the file's).
        length : float
            The characteristic length of the angular entries.

        Returns
        -------
        JacobianIndices
            Det J, 1/cond(J) and the rest.

        Examples
        --------
        >>> import icrgraph
        >>> found = Robot.of(icrgraph.load("baron2018-rpr")).jacobian()
        >>> round(float(found.determinant), 3)
        -5.656
        """
        state = self.initial if states is None else states
        return self.jacobian_at(self.positions.points(state), self.positions.axes(state),
                                length=length)

    def jacobian_at(self, points: Array, axes: Array, *, length: float = 1.0) -> Any:
        """Run :meth:`jacobian` on joint positions and slide directions given.

        One configuration or a batch.

        Parameters
        ----------
        points, axes : ndarray
            Joint positions and slide directions, one configuration or a batch.
        length : float
            The characteristic length of the angular entries.

        Returns
        -------
        JacobianIndices
            Det J, 1/cond(J) and the rest.

        Examples
        --------
        >>> import icrgraph
        >>> robot = Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> round(float(robot.jacobian_at(m.points, m.axes).determinant), 3)
        -5.656
        """
        from icrgraph.kinematics._jacobian import JacobianIndices, jacobian_indices

        if points.ndim == 2 and length == 1.0:
            found = self._direct(points, axes)
            if found is not None:
                return JacobianIndices.of(found[0][0], length)
        return jacobian_indices(self.mechanism, points, axes, redundant=self.redundant,
                                length=length)


@lru_cache(maxsize=64)
def _cached(mechanism: Mechanism) -> Robot:
    return Robot(mechanism)
