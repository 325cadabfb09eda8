"""A plan: the states along a path, their clearances, how they were found; as JSON and CSV."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from dataclasses import fields as dataclass_fields
from typing import Any

import numpy as np

from icrgraph._memo import memo
from icrgraph._types import Array, Indices
from icrgraph.analysis._certify import Certificate, certify, nearest_leg
from icrgraph.analysis._golden import golden_minima
from icrgraph.analysis._margins import Margins, self_motion_margins
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._scores import both_kinds, plan_jacobian, scores_of
from icrgraph.errors import UnreachableError
from icrgraph.geometry import wrap
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__ = [
    "MAX_GRID_NODES",
    "Plan",
]






#: The most redundancy grid nodes per sample (several redundant parameters).
MAX_GRID_NODES = 4096
#: The most configurations a plan may hold (samples × grid nodes, or poses × grid nodes):
#: each keeps its state (a few hundred bytes), so this bounds the memory to about 1 GB.
MAX_CONFIGURATIONS = 4_000_000




def unwrap(values: Array, parameters: Sequence[Parameter]) -> Array:
    out = np.array(values, dtype=np.float64)
    for k, p in enumerate(parameters):
        if p.angular:
            column = out[:, k]
            good = np.isfinite(column)
            column[good] = np.unwrap(column[good])
    return out


# -- the result ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Request:
    """What a plan is asked for, whichever method plans it.

    Attributes
    ----------
    robot : Robot
        The robot.
    path : PlatformPath
        The platform's path.
    measure : str
        The clearance's measure, a name in :data:`~icrgraph.measures.REGISTRY`.
    clearance : float
        The least clearance asked for (the dp method's).
    rate : ndarray
        The redundancy's rate limit between samples, one a redundant parameter.
    inverse_clearance : float or None
        The least leg length kept, where asked.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((2, 3)))
    >>> request = Request(robot, path, "projective", 0.1, np.array([0.5]), None)
    >>> sorted(request.fields())[:3]
    ['clearance', 'inverse_clearance', 'measure']
    """

    robot: Robot
    path: PlatformPath
    measure: str
    clearance: float
    rate: Array
    inverse_clearance: float | None

    def fields(self) -> dict[str, Any]:
        """Return the request as the keyword arguments of a :class:`Plan`.

        Returns
        -------
        dict
            ``robot``, ``path``, ``measure``, ``clearance``, ``rate``, ``inverse_clearance``.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> from icrgraph.analysis import PlatformPath
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((2, 3)))
        >>> Request(robot, path, "projective", 0.1, np.array([0.5]), None).fields()["measure"]
        'projective'
        """
        # not dataclasses.asdict: that deep-copies the robot
        return {f.name: getattr(self, f.name) for f in dataclass_fields(self)}


@dataclass(frozen=True)
class Plan:
    """A redundancy trajectory along a platform path, and everything measured on it.

    Attributes
    ----------
    robot : Robot
    path : PlatformPath
        The platform poses planned for (for :func:`plan_between`, the path found).
    method : str
        One of :data:`~icrgraph.analysis.PLANNERS`, or ``"between"``.
    measure : str
        The clearance's measure (a name in the registry).
    clearance : float
        The clearance asked for.
    inverse_clearance : float or None
        The distance asked for from inverse-kinematic (leg) singularities, in the file's
        units (None: none asked for).
    states : State
        One configuration per sample (NaN from a sample where a local method could not go
        on: see :attr:`failed`).
    notes : tuple of str
        How it was planned: grid resolution, rate limit, and what happened.
    failed : int or None
        The first sample a local method could not assemble.

    Examples
    --------
    >>> import icrgraph
    >>> import numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> plan = icrgraph.analysis.plan_path(robot, path, method="fixed")
    >>> len(plan), plan.crossed, plan.rate_ok
    (3, 0, True)
    """

    robot: Robot
    path: PlatformPath
    method: str
    measure: str
    clearance: float
    states: State
    rate: Array
    notes: tuple[str, ...] = ()
    failed: int | None = None
    criterion: str = ""
    meta: dict[str, Any] = field(default_factory=dict)
    inverse_clearance: float | None = None
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.path)

    @memo
    def evaluation(self) -> Any:
        """Every measure of the registry at every sample (an :class:`Evaluation`)."""
        return self.robot.evaluate_states(self.states)

    @memo
    def jacobian(self) -> Any:
        """Jacobian indices at every sample."""
        return plan_jacobian(self.robot, self.states)

    @memo
    def signs(self) -> Array:
        """The sign of the singularity function at every sample (0 where not assembled)."""
        return scores_of(self.robot, self.states)[1]

    @memo
    def redundant(self) -> Array:
        """The redundant parameters ``(N, r)``, radians or lengths, angles unwrapped."""
        values = self.robot.positions.values(self.states, self.robot.redundant)
        return unwrap(values, self.robot.redundant)

    @property
    def values(self) -> Array:
        """The clearance at every sample (NaN where undefined or not assembled)."""
        return np.asarray(self.evaluation.values[self.measure], dtype=np.float64)

    @memo
    def inverse(self) -> Array:
        """The nearest leg's distance to an inverse-kinematic singularity at every sample.

        See :mod:`icrgraph.kinematics`; in the file's units; NaN where not assembled or where no leg
        has a geometric distance.
        """
        evaluation = self.evaluation
        nearest = nearest_leg(self.robot, evaluation.points, evaluation.axes)
        return np.where(np.isfinite(self.states.z).all(axis=1), nearest, np.nan)

    @property
    def combined(self) -> Array:
        """The smaller of the two kinds at every sample (what dp ranks by with ``kinds="both"``).

        The clearance (:attr:`values`, the forward kind) and the nearest leg's distance to its
        inverse singularity (:attr:`inverse`) over the scale of the robot's unit frame; the
        clearance alone where no leg has a geometric distance.
        """
        return both_kinds(self.robot, self.values, self.inverse)

    @memo
    def margins(self) -> Margins:
        """How far each sample is from a singularity along its self-motion (a :class:`Margins`).

        Each redundant parameter moved alone, the pose and the others held, followed both ways
        up to :func:`~icrgraph.analysis._margins.margin_reach` (10°, or 10% of the robot's
        size): the error of the redundancy each sample stands before the robot meets a
        singularity, whatever index the plan maximised.
        """
        return self_motion_margins(self.robot, self.states)

    def smallest_margin(self) -> tuple[float | None, int, str]:
        """Return the plan's smallest margin, the sample where it occurs, and its unit.

        Degrees or lengths where every redundant parameter is of one kind, else the fraction
        of each parameter's reach (:attr:`Margins.smallest`); None for a plan without states.

        Returns
        -------
        tuple of (float or None, int, str)
            The margin, its sample, and ``"deg"``, ``"length"`` or ``"fraction of reach"``.

        Examples
        --------
        >>> import icrgraph
        >>> import numpy as np
        >>> from icrgraph.analysis import PlatformPath
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((2, 3)))
        >>> value, sample, unit = icrgraph.analysis.plan_path(robot, path, method="fixed"
        ...                                                   ).smallest_margin()
        >>> round(value, 3), sample, unit
        (10.0, 0, 'deg')
        """
        margins = self.margins
        params = self.robot.redundant
        kinds = {p.angular for p in params}
        if len(kinds) == 1:
            per = margins.distance()
            unit = "deg" if params[0].angular else "length"
        else:
            per, unit = margins.smallest, "fraction of reach"
        if not per.size:
            return None, 0, unit
        k = int(np.argmin(per))
        value = float(per[k])
        return (math.degrees(value) if unit == "deg" else value), k, unit

    @property
    def smallest(self) -> tuple[float, int]:
        """The smallest clearance along the plan, and the sample where it occurs.

        At the samples and between them (:attr:`between`, each dip's minimum refined by
        :attr:`dips`; where it dips between two samples, the first of the two); 0 for an
        undefined one (a singular or unassembled
        configuration), and 0 at the first crossing for a plan that crosses a singularity.
        """
        values = np.where(np.isfinite(self.values), self.values, 0.0)
        dips, hidden = self.dips
        if len(values) > 1 and dips.size:
            values = np.minimum(values, np.concatenate([np.nan_to_num(dips, nan=np.inf),
                                                        [np.inf]]))
        changes = self._crossings()
        if changes.size:   # the interval of the first (each a sample, then those between)
            first = int(changes[0]) // self.BETWEEN
            return 0.0, min([first, *np.flatnonzero(hidden).tolist()])
        if hidden.any():
            return 0.0, int(np.flatnonzero(hidden)[0])
        k = int(np.argmin(values))
        return float(values[k]), k

    @property
    def failure(self) -> str:
        """Why the plan stops short, in words ('' for a whole plan)."""
        if self.failed is None:
            return ""
        return f"failed: not assembled at sample {self.failed}, and followed no further"

    #: The configurations checked between two samples, evenly along the straight move of the
    #: pose and the redundancy from one to the next.
    BETWEEN = 4

    @memo
    def between(self) -> tuple[Array, Array]:
        """The clearance and the singularity function's sign between each two samples.

        Each interval at :data:`BETWEEN` - 1 configurations, solved by continuation from its
        first sample (NaN and 0 where one does not assemble, or a sample is not assembled);
        shapes ``(samples - 1, BETWEEN - 1)``. A singularity crossed and crossed back between
        two samples shows here, not at them.
        """
        values, signs, _, _ = self._between_states
        return values, signs

    @memo
    def _between_states(self) -> tuple[Array, Array, Array, Array]:
        """Return :attr:`between`, with the states it solved.

        The unknowns ``(samples - 1, BETWEEN - 1, n)`` and the held body's poses
        ``(samples - 1, BETWEEN - 1, 3)``.
        """
        count = max(len(self) - 1, 0)
        inner = self.BETWEEN - 1
        values = np.full((count, inner), np.nan)
        signs = np.zeros((count, inner))
        z = np.full((count, inner, self.states.z.shape[1]), np.nan)
        platform = np.zeros((count, inner, self.states.platform.shape[1]))
        if count < 1 or inner < 1:
            return values, signs, z, platform
        ok = np.all(np.isfinite(self.states.z), axis=1)
        intervals = np.flatnonzero(ok[:-1] & ok[1:])
        if not intervals.size:
            return values, signs, z, platform
        k = np.repeat(intervals, inner)
        t = np.tile(np.arange(1, self.BETWEEN) / self.BETWEEN, intervals.size)
        measured, sign, found = self._along(k, t, self.states[k])
        values[intervals] = measured.reshape(intervals.size, inner)
        signs[intervals] = sign.reshape(intervals.size, inner)
        z[intervals] = found.z.reshape(intervals.size, inner, -1)
        platform[intervals] = found.platform.reshape(intervals.size, inner, -1)
        return values, signs, z, platform

    def fine_states(self, intervals: Indices) -> State:
        """Return the states checked along each of ``intervals``, in order along it.

        Its first sample, the :data:`BETWEEN` - 1 configurations of :attr:`between`, its last
        sample: ``len(intervals) * (BETWEEN + 1)`` configurations (NaN unknowns where one does
        not assemble).

        Parameters
        ----------
        intervals : ndarray of int
            The intervals, each by its first sample.

        Returns
        -------
        State
            Their configurations, interval by interval.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> from icrgraph.analysis import PlatformPath, plan_path
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> pose = robot.positions.platform_pose(robot.initial)
        >>> plan = plan_path(robot, PlatformPath(pose + [[0, 0, 0], [0.1, 0, 0]]), method="fixed")
        >>> fine = plan.fine_states(np.array([0]))
        >>> len(fine), robot.positions.platform_pose(fine[2]).round(3).tolist()
        (5, [8.05, 6.0, 0.0])
        """
        _, _, z, platform = self._between_states
        ends = self.states

        def along(first: Array, inside: Array, last: Array) -> Array:
            out = np.concatenate([first[intervals, None], inside[intervals],
                                  last[intervals + 1, None]], axis=1)
            return out.reshape(-1, out.shape[-1])

        return State(along(ends.z, z, ends.z), along(ends.platform, platform, ends.platform))

    def along_states(self, k: Indices, t: Array, start: State) -> State:
        """Return the states at fraction ``t`` of the moves from samples ``k`` to ``k + 1``.

        The straight move of the pose and the redundancy, solved by continuation from
        ``start``; NaN unknowns where it does not assemble.

        Parameters
        ----------
        k : ndarray of int, shape (K,)
            The samples the moves start from.
        t : ndarray, shape (K,)
            How far along each, from 0 to 1.
        start : State
            Where each solve starts (``K`` configurations).

        Returns
        -------
        State
            The ``K`` configurations reached.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> from icrgraph.analysis import PlatformPath, plan_path
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> pose = robot.positions.platform_pose(robot.initial)
        >>> plan = plan_path(robot, PlatformPath(pose + [[0, 0, 0], [0.1, 0, 0]]), method="fixed")
        >>> half = plan.along_states(np.array([0]), np.array([0.5]), plan.states[[0]])
        >>> robot.positions.platform_pose(half[0]).round(3).tolist()
        [8.05, 6.0, 0.0]
        """
        redundant = self.redundant
        targets = redundant[k] + t[:, None] * (redundant[k + 1] - redundant[k])
        found, good = self.robot.positions.solve_batch(targets, poses=self.path.along(k, t),
                                                       start=start)
        return State(np.where(good[:, None], found.z, np.nan), found.platform)

    def _along(self, k: Indices, t: Array, start: State) -> tuple[Array, Array, State]:
        """Return the clearance, the singularity function's sign and the state at fraction ``t``.

        Of :meth:`along_states`; NaN, 0 and NaN unknowns where it does not assemble.
        """
        robot = self.robot
        found = self.along_states(k, t, start)
        measured = np.full(len(k), np.nan)
        sign = np.zeros(len(k))
        rows = np.flatnonzero(np.isfinite(found.z).all(axis=1))
        if rows.size:
            evaluated = robot.evaluate_states(found[rows], measures=[self.measure])
            measured[rows] = np.asarray(evaluated.values[self.measure], dtype=np.float64)
            # (from the joints placed once, as scores_of signs them)
            sign[rows] = np.sign(np.nan_to_num(robot.singularity_function(evaluated.points,
                                                                          evaluated.axes)))
        return measured, sign, found

    @memo
    def certificate(self) -> Certificate:
        """Between each two samples, whether det J keeps its sign and no leg is met.

        A :class:`~icrgraph.analysis._certify.Certificate`, by adaptive bisection of each
        interval (see :func:`~icrgraph.analysis._certify.certify`).
        """
        return certify(self)

    #: The bracket's width, as a fraction of the interval, at which a dip's search stops.
    DIP_TOLERANCE = 1e-3

    @memo
    def dips(self) -> tuple[Array, Array]:
        """The smallest clearance inside each interval between two samples, and hidden crossings.

        Where the clearance at the samples and the :attr:`between` configurations is lowest in an
        interval, the stretch from the configuration before it to the one after it (or to the
        next one, at a sample) is searched by golden section along the move, down to
        :data:`DIP_TOLERANCE` of the interval. Returns the minimum found in each interval
        ``(samples - 1,)`` (NaN where none is defined), and whether the search met the
        singularity function's opposite sign where the samples and the configurations between
        them had one sign (a crossing and its return, hidden between two of them).
        """
        values, signs, _, _ = self._between_states
        count = len(values)
        hidden = np.zeros(count, dtype=bool)
        if count < 1 or not values.size:
            return np.full(count, np.nan), hidden
        samples = np.asarray(self.values, dtype=np.float64)
        fine = np.concatenate([samples[:-1, None], values, samples[1:, None]], axis=1)
        safe = np.where(np.isfinite(fine), fine, np.inf)
        dips = safe[:, 1:-1].min(axis=1)
        j = np.argmin(safe, axis=1)
        lo, hi = np.maximum(j - 1, 0), np.minimum(j + 1, self.BETWEEN)
        every = np.arange(count)
        rows = np.flatnonzero(np.isfinite(safe[every, lo]) & np.isfinite(safe[every, hi]))
        if rows.size:
            grid = np.arange(self.BETWEEN + 1) / self.BETWEEN
            ends = np.asarray(self.signs, dtype=np.float64)
            # continuation from the configuration at the stretch's start (a sample, or between)
            start = self.fine_states(rows)[np.arange(rows.size) * (self.BETWEEN + 1) + lo[rows]]
            found, met = self._search(rows, grid[lo[rows]], grid[hi[rows]], start)
            dips[rows] = np.minimum(dips[rows], found)
            one = (ends[rows] == ends[rows + 1]) & (ends[rows] != 0) & np.all(
                (signs[rows] == ends[rows, None]) | (signs[rows] == 0), axis=1)
            hidden[rows] = one & (met == -ends[rows])
        return np.where(np.isfinite(dips), dips, np.nan), hidden

    def _search(self, rows: Indices, a: Array, c: Array, start: State) -> tuple[Array, Array]:
        """Search the clearance by golden section over the stretches ``[a, c]`` of ``rows``.

        Returns the smallest clearance met inside each, and the singularity function's sign
        opposite to the interval's first sample where the search met one (else 0).
        """
        ends = np.asarray(self.signs, dtype=np.float64)[rows]
        met = np.zeros(len(rows))

        def at(t: Array, z: Array) -> tuple[Array, Array]:
            value, sign, state = self._along(rows, t, State(z, start.platform))
            met[:] = np.where((sign != 0) & (sign == -ends), sign, met)
            # a point that did not assemble: the next starts from where this one started
            return (np.where(np.isfinite(value), value, np.inf),
                    np.where(np.isfinite(state.z), state.z, z))

        best = golden_minima(at, a, c, start.z, self.DIP_TOLERANCE)
        return best, met

    def _crossings(self) -> Indices:
        """Where along the fine signs (:meth:`_fine_signs`) the sign changes, past zeros.

        Each index is the last nonzero sign before a change: a zero (undefined) between two
        opposite signs does not hide the crossing.
        """
        fine = self._fine_signs(self.between[1])
        nonzero = np.flatnonzero(fine != 0)
        changed: Indices = nonzero[:-1][fine[nonzero[1:]] != fine[nonzero[:-1]]]
        return changed

    def _fine_signs(self, between: Array) -> Array:
        """Return the signs at the samples and between them, in order along the plan."""
        signs = np.asarray(self.signs, dtype=np.float64)
        if between.ndim != 2 or not between.size:
            return signs
        out = np.concatenate([signs[:-1, None], between], axis=1).ravel()
        return np.concatenate([out, signs[-1:]])

    @property
    def crossed(self) -> int:
        """How many times the plan crosses a singularity.

        The sign changes of the singularity function along it, at the samples and between
        them (:attr:`between`), or of det J where the singularity function is undefined.
        """
        return int(self._crossings().size) + 2 * int(self.dips[1].sum())

    @property
    def travel(self) -> Array:
        """The total change of each redundant parameter along the plan ``(r,)``.

        Radians or lengths; NaN steps (a sample not assembled) left out.
        """
        steps = np.abs(np.diff(self.redundant, axis=0))
        return np.asarray(np.nansum(steps, axis=0), dtype=np.float64)

    @property
    def largest_step(self) -> Array:
        """The largest change of each redundant parameter between two samples ``(r,)``."""
        steps = np.abs(np.diff(self.redundant, axis=0))
        if not np.isfinite(steps).any():
            return np.zeros(steps.shape[1])
        return np.asarray(np.nanmax(steps, axis=0), dtype=np.float64)

    @property
    def rate_ok(self) -> bool:
        """Whether every change of a redundant parameter is within the rate limit."""
        steps = np.abs(np.diff(self.redundant, axis=0))
        steps = steps[np.isfinite(steps).all(axis=1)]
        return bool((steps <= self.rate[: len(steps)] * (1 + 1e-9) + 1e-12).all())

    @memo
    def out_of_range(self) -> Indices:
        """The samples where an actuator is outside its declared range (assembled ones only)."""
        ok = np.isfinite(self.states.z).all(axis=1)
        inside = np.ones(len(self), dtype=bool)
        if ok.any():
            live = np.flatnonzero(ok)
            inside[live] = np.asarray(self.robot.positions.in_range(self.states[live]))
        return np.flatnonzero(~inside)

    @property
    def range_ok(self) -> bool:
        """Whether every actuator stays inside its declared range at every sample."""
        return not self.out_of_range.size

    @property
    def inverse_ok(self) -> bool:
        """Whether every sample keeps :attr:`inverse_clearance` from the legs' singularities.

        True when none was asked for.
        """
        if self.inverse_clearance is None:
            return True
        return bool((np.nan_to_num(self.inverse, nan=-np.inf) >= self.inverse_clearance).all())

    @property
    def meets(self) -> bool:
        """Whether the plan meets everything asked of it.

        It is whole, never crosses a singularity, keeps to the rate limit and the actuators'
        ranges, has clearance at least :attr:`clearance` at every sample and, if asked for,
        keeps :attr:`inverse_clearance` from the legs' singularities, and it is certified
        between its samples (:attr:`certificate`: det J keeps its sign and every actuator
        its range along every move from one sample to the next).
        """
        return (self.failed is None and self.crossed == 0 and self.rate_ok and self.range_ok
                and self.smallest[0] >= self.clearance and self.inverse_ok
                and self.certificate.certified)

    @property
    def pose_error(self) -> float:
        """The largest gap between the platform's pose and the path's, over the samples.

        Relative to the robot's size (angles times the size).
        """
        ok = np.isfinite(self.states.platform).all(axis=1)
        if not ok.any():
            return math.nan
        poses = self.robot.positions.platform_pose(self.states[np.flatnonzero(ok)])
        gap = poses - self.path.poses[ok]
        gap[:, 2] = wrap(gap[:, 2])
        size = self.robot.mechanism.size
        return float(np.max(np.abs(gap[:, :2])) / size + np.max(np.abs(gap[:, 2])))

    def analysis(self, k: int) -> Any:
        """Return the :class:`~icrgraph.analysis.Analysis` of sample ``k`` (centres, d, indices).

        Parameters
        ----------
        k : int
            A sample.

        Returns
        -------
        Analysis
            The robot's analysis at that sample.

        Raises
        ------
        UnreachableError
            If sample ``k`` was not assembled.

        Examples
        --------
        >>> import icrgraph
        >>> import numpy as np
        >>> from icrgraph.analysis import PlatformPath
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
        >>> plan = icrgraph.analysis.plan_path(robot, path, method="fixed")
        >>> type(plan.analysis(0)).__name__
        'Analysis'
        """
        from icrgraph.analysis._analysis import analyze

        state = self.states[k]
        if not np.isfinite(state.z).all():
            raise UnreachableError(f"sample {k} of the {self.method} plan was not assembled")
        return analyze(self.robot, state=state)

    def summary(self) -> dict[str, Any]:
        """Plain data: the method, what was asked, and how the plan did.

        Returns
        -------
        dict
            The method, what was asked and how the plan did.

        Examples
        --------
        >>> import icrgraph
        >>> import numpy as np
        >>> from icrgraph.analysis import PlatformPath
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
        >>> plan = icrgraph.analysis.plan_path(robot, path, method="fixed")
        >>> plan.summary()["meets"], plan.summary()["singularities_crossed"]
        (True, 0)
        """
        value, where = self.smallest
        rcond = np.asarray(self.jacobian.reciprocal_condition, dtype=np.float64)
        finite = rcond[np.isfinite(rcond)]
        margin, margin_at, margin_unit = self.smallest_margin()
        return {
            "method": self.method,
            "criterion": self.criterion or self.measure,
            "measure": self.measure,
            "clearance_required": self.clearance,
            "smallest_clearance": value,
            "at_sample": where,
            "at_time": None if self.path.times is None else float(self.path.times[where]),
            "at_pose": [float(self.path.poses[where, 0]), float(self.path.poses[where, 1]),
                        math.degrees(float(self.path.poses[where, 2]))],
            "smallest_reciprocal_condition": float(finite.min()) if finite.size else None,
            "smallest_inverse_distance": (float(np.nanmin(self.inverse))
                                          if np.isfinite(self.inverse).any() else None),
            "smallest_combined_clearance": (float(np.nanmin(self.combined))
                                            if np.isfinite(self.combined).any() else None),
            "inverse_clearance_required": self.inverse_clearance,
            "inverse_ok": self.inverse_ok,
            "singularities_crossed": self.crossed,
            "smallest_margin": margin,
            "margin_at_sample": margin_at,
            "margin_unit": margin_unit,
            # no singularity within the reach at any sample: the margin is at least the reach
            "margin_beyond_reach": bool(self.margins.smallest.size
                                        and self.margins.smallest.min() >= 1 - 1e-12),
            "margin_reach": [math.degrees(float(v)) if p.angular else float(v)
                             for v, p in zip(self.margins.reach, self.robot.redundant,
                                             strict=True)],
            "certified": self.certificate.certified,
            "smallest_inverse_distance_between": (
                float(np.nanmin(self.certificate.nearest_leg))
                if np.isfinite(self.certificate.nearest_leg).any() else None),
            "certificate": self.certificate.reason or None,
            "redundancy_travel": {p.name: (math.degrees(float(v)) if p.angular else float(v))
                                  for p, v in zip(self.robot.redundant, self.travel,
                                                  strict=True)},
            "largest_step": {p.name: (math.degrees(float(v)) if p.angular else float(v))
                             for p, v in zip(self.robot.redundant, self.largest_step,
                                             strict=True)},
            "within_rate": self.rate_ok,
            "within_ranges": self.range_ok,
            "out_of_range_at_sample": (int(self.out_of_range[0]) if self.out_of_range.size
                                       else None),
            "meets": self.meets,
            "failed_at_sample": self.failed,
            "failure": self.failure or None,
            "samples": len(self),
            "notes": list(self.notes),
        }

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table, text

        rows = [(key, text(v) if isinstance(v, float) else str(v))
                for key, v in self.summary().items() if key != "notes"]
        return html_table(f"{self.robot.mechanism.name}: {self.method} plan", rows)

    def rows(self) -> list[dict[str, Any]]:
        """One mapping per sample, angles in degrees.

        Pose, redundant parameters, actuators, joint positions, measures, det J, 1/cond and the
        singularity function's sign.

        Returns
        -------
        list of dict
            One row per sample (the CSV's).

        Examples
        --------
        >>> import icrgraph
        >>> import numpy as np
        >>> from icrgraph.analysis import PlatformPath
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
        >>> plan = icrgraph.analysis.plan_path(robot, path, method="fixed")
        >>> len(plan.rows()), "P1.x" in plan.rows()[0]
        (3, True)
        """
        robot = self.robot
        positions = robot.positions
        actuators = positions.actuators
        ok = np.isfinite(self.states.z).all(axis=1)
        values = np.full((len(self), len(actuators)), np.nan)
        if ok.any():
            values[ok] = positions.actuator_values(self.states[np.flatnonzero(ok)])
        values = unwrap(values, actuators)
        points = self.evaluation.points
        joints = robot.mechanism.joints
        measures = self.evaluation.values
        jac = self.jacobian
        redundant = self.redundant
        margins = self.margins
        combined = self.combined
        inserted = set(self.meta.get("inserted", ()))
        out = []
        for k in range(len(self)):
            row: dict[str, Any] = {"sample": k}
            if self.path.times is not None:
                row["t"] = float(self.path.times[k])
            x, y, phi = self.path.poses[k]
            row.update(x=float(x), y=float(y), phi_deg=math.degrees(float(phi)))
            for j, p in enumerate(robot.redundant):
                v = float(redundant[k, j])
                row[f"redundant.{p.name}"] = math.degrees(v) if p.angular else v
            for j, p in enumerate(robot.redundant):
                v = float(min(margins.below[k, j], margins.above[k, j]))
                row[f"margin.{p.name}"] = math.degrees(v) if p.angular else v
            for j, p in enumerate(actuators):
                v = float(values[k, j])
                row[f"actuator.{p.name}"] = math.degrees(v) if p.angular else v
            for j, joint in enumerate(joints):
                row[f"{joint.name}.x"] = float(points[k, j, 0])
                row[f"{joint.name}.y"] = float(points[k, j, 1])
            for name, array in measures.items():
                row[name] = float(array[k])
            row["inverse_distance"] = float(self.inverse[k])
            row["combined_clearance"] = float(combined[k])
            row["inserted"] = int(k in inserted)
            row["det_J"] = float(np.atleast_1d(jac.determinant)[k])
            row["reciprocal_condition"] = float(np.atleast_1d(jac.reciprocal_condition)[k])
            row["singularity_sign"] = int(self.signs[k])
            out.append(row)
        return out
