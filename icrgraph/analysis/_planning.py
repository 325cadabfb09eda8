"""Planning the redundancy along a platform path, and paths between two poses.

With the ICR clearance: the paper's future work, "geometric planners of singularity-free paths".

The *clearance* of a configuration is a measure of the registry that vanishes at every
singularity (default :data:`~icrgraph.measures.DEFAULT_MAXIMISE`, the projective spread of
the platform-base centres; see docs/singularity.md). Five methods plan the redundant
parameters along a given path of platform poses:

``fixed``
    The redundancy held at its starting value: the baseline.
``lambda``
    The paper's λ method at every sample: the moving centre is put at S + λ d, d the
    centres' gap the robot would have at that pose with its redundancy fixed (one
    redundant parameter).
``gradient``
    A local controller: each sample climbs the clearance's gradient with respect to the
    redundant parameters, the pose held, by the centres' analytic rates along the
    self-motion (joint velocities per unit of each parameter), with a step adapted per
    parameter (grown while the gradient keeps its sign, halved when it flips).
``dp``
    The global planner: dynamic programming over a grid of the redundancy at every
    sample, maximising the smallest clearance along the whole path (a bottleneck path;
    among those, the largest total clearance), then refined on a finer grid in a tube
    around the result.
``jacobian``
    The same planner on 1/cond(J), the index planners use today.

Every method keeps to one assembly branch (each configuration is reached by continuation
from its neighbour), inside the actuator ranges, within a rate limit (the largest change
of each redundant parameter per sample, or per second for a timed path), and never across a
singularity: a transition joins only configurations where the sign of the singularity
function (:meth:`Robot.singularity_function <icrgraph.robot.Robot.singularity_function>`) is
the same. The local methods (fixed, lambda, gradient) are followed as they go, and their
result says where they fall below the clearance or cross a singularity.

:func:`plan_between` searches a platform path and a redundancy trajectory from pose A to
pose B (redundancy free at both ends) on a grid of pose × redundancy, with networkx.

Examples
--------
>>> import icrgraph
>>> from icrgraph.analysis import PlatformPath
>>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
>>> path = PlatformPath.from_waypoints([[8, 6, 0], [8.5, 6.2, 5]], samples=5)
>>> result = plan_path(robot, path, method="dp", grid=90)
>>> bool(result.meets), result.crossed
(True, 0)
"""

from __future__ import annotations

import csv
import io
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph.analysis._paths import PlatformPath
from icrgraph.errors import IcrGraphError, NoRedundancyError, UnreachableError
from icrgraph.geometry import wrap
from icrgraph.kinematics._positions import Parameter, State
from icrgraph.measures import DEFAULT_MAXIMISE
from icrgraph.measures import measure as lookup
from icrgraph.robot._robot import Robot

__all__ = [
    "JACOBIAN",
    "MAX_GRID_NODES",
    "METHODS",
    "NoPlanError",
    "Plan",
    "bottleneck_path",
    "compare",
    "csv_beside",
    "plan_between",
    "plan_path",
    "plans_to_dict",
    "write_plans",
]

Array = npt.NDArray[np.float64]
Progress = Callable[[int, int, str], None]

METHODS = ("fixed", "lambda", "gradient", "dp", "jacobian")
#: The clearance name of the jacobian method.
JACOBIAN = "reciprocal_condition"
#: The most redundancy grid nodes per sample (several redundant parameters).
MAX_GRID_NODES = 4096
#: The most configurations a plan may hold (samples × grid nodes, or poses × grid nodes):
#: each keeps its state (a few hundred bytes), so this bounds the memory to about 1 GB.
MAX_CONFIGURATIONS = 4_000_000
_CHUNK = 50_000


class NoPlanError(IcrGraphError, ValueError):
    """No plan meets the clearance asked for, at the resolution stated in the message.

    Examples
    --------
    >>> issubclass(NoPlanError, IcrGraphError)
    True
    """


def _unwrap(values: Array, parameters: Sequence[Parameter]) -> Array:
    out = np.array(values, dtype=np.float64)
    for k, p in enumerate(parameters):
        if p.angular:
            column = out[:, k]
            good = np.isfinite(column)
            column[good] = np.unwrap(column[good])
    return out


# -- the result ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Plan:
    """A redundancy trajectory along a platform path, and everything measured on it.

    Attributes
    ----------
    robot : Robot
    path : PlatformPath
        The platform poses planned for (for :func:`plan_between`, the path found).
    method : str
        One of :data:`METHODS`, or ``"between"``.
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
    >>> plan = plan_path(robot, path, method="fixed")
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

    def __len__(self) -> int:
        return len(self.path)

    @cached_property
    def evaluation(self) -> Any:
        """Every measure of the registry at every sample (an :class:`Evaluation`)."""
        return self.robot.evaluate_states(self.states)

    @cached_property
    def jacobian(self) -> Any:
        """Jacobian indices at every sample."""
        return _jacobian(self.robot, self.states)

    @cached_property
    def signs(self) -> Array:
        """The sign of the singularity function at every sample (0 where not assembled)."""
        return _scores(self.robot, self.states)[1]

    @cached_property
    def redundant(self) -> Array:
        """The redundant parameters ``(N, r)``, radians or lengths, angles unwrapped."""
        values = self.robot.positions.values(self.states, self.robot.redundant)
        return _unwrap(values, self.robot.redundant)

    @property
    def values(self) -> Array:
        """The clearance at every sample (NaN where undefined or not assembled)."""
        return np.asarray(self.evaluation.values[self.measure], dtype=np.float64)

    @cached_property
    def inverse(self) -> Array:
        """The nearest leg's distance to an inverse-kinematic singularity at every sample.

        See :mod:`icrgraph.kinematics`; in the file's units; NaN where not assembled or where no leg
        has a geometric distance.
        """
        evaluation = self.evaluation
        nearest = _nearest_leg(self.robot, evaluation.points, evaluation.axes)
        return np.where(np.isfinite(self.states.z).all(axis=1), nearest, np.nan)

    @property
    def smallest(self) -> tuple[float, int]:
        """The smallest clearance and the sample where it occurs.

        0 for an undefined one, which is a singular or unassembled configuration.
        """
        values = np.where(np.isfinite(self.values), self.values, 0.0)
        k = int(np.argmin(values))
        return float(values[k]), k

    @property
    def crossed(self) -> int:
        """How many times the plan crosses a singularity.

        The sign changes of the singularity function along it, or of det J where the singularity
        function is undefined.
        """
        signs = self.signs[self.signs != 0]
        return int(np.count_nonzero(signs[1:] != signs[:-1]))

    @property
    def rate_ok(self) -> bool:
        """Whether every change of a redundant parameter is within the rate limit."""
        steps = np.abs(np.diff(self.redundant, axis=0))
        steps = steps[np.isfinite(steps).all(axis=1)]
        return bool((steps <= self.rate[: len(steps)] * (1 + 1e-9) + 1e-12).all())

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

        It is whole, never crosses a singularity, keeps to the rate limit, has clearance at least
        :attr:`clearance` at every sample and, if asked for, keeps :attr:`inverse_clearance` from
        the legs' singularities.
        """
        return (self.failed is None and self.crossed == 0 and self.rate_ok
                and self.smallest[0] >= self.clearance and self.inverse_ok)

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
        >>> plan = plan_path(robot, path, method="fixed")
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
        >>> plan = plan_path(robot, path, method="fixed")
        >>> plan.summary()["meets"], plan.summary()["singularities_crossed"]
        (True, 0)
        """
        value, where = self.smallest
        rcond = np.asarray(self.jacobian.reciprocal_condition, dtype=np.float64)
        finite = rcond[np.isfinite(rcond)]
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
            "inverse_clearance_required": self.inverse_clearance,
            "inverse_ok": self.inverse_ok,
            "singularities_crossed": self.crossed,
            "within_rate": self.rate_ok,
            "meets": self.meets,
            "failed_at_sample": self.failed,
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
        >>> plan = plan_path(robot, path, method="fixed")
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
        values = _unwrap(values, actuators)
        points = self.evaluation.points
        joints = robot.mechanism.joints
        measures = self.evaluation.values
        jac = self.jacobian
        redundant = self.redundant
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
            for j, p in enumerate(actuators):
                v = float(values[k, j])
                row[f"actuator.{p.name}"] = math.degrees(v) if p.angular else v
            for j, joint in enumerate(joints):
                row[f"{joint.name}.x"] = float(points[k, j, 0])
                row[f"{joint.name}.y"] = float(points[k, j, 1])
            for name, array in measures.items():
                row[name] = float(array[k])
            row["inverse_distance"] = float(self.inverse[k])
            row["det_J"] = float(np.atleast_1d(jac.determinant)[k])
            row["reciprocal_condition"] = float(np.atleast_1d(jac.reciprocal_condition)[k])
            row["singularity_sign"] = int(self.signs[k])
            out.append(row)
        return out


def _jacobian(robot: Robot, states: State) -> Any:
    from icrgraph.kinematics._jacobian import JacobianIndices

    ok = np.flatnonzero(np.isfinite(states.z).all(axis=1))
    count = len(states)
    det, rc, vol = (np.full(count, np.nan) for _ in range(3))
    shape: tuple[int, int] = (0, 0)
    reference, length = "", 1.0
    for block in np.array_split(ok, max(1, math.ceil(len(ok) / _CHUNK))):
        if block.size == 0:
            continue
        found = robot.jacobian(states[block])
        det[block] = found.determinant
        rc[block] = found.reciprocal_condition
        vol[block] = found.volume
        shape, reference, length = found.shape, found.reference, found.length
    return JacobianIndices(det, rc, vol, shape, length, reference)


def _scores(robot: Robot, states: State, name: str | None = None,
            inverse: float | None = None) -> tuple[Array, Array]:
    """Score every state by clearance ``name`` and sign its singularity function.

    The clearance is ``-inf`` where undefined, unassembled or out of range, and NaN with ``inverse``
    where nearer than that to a leg's singularity (none asked: all ``-inf``); the sign is 0 where
    not assembled. The joint positions are computed once per block.
    """
    positions = robot.positions
    values = np.full(len(states), -np.inf)
    signs = np.zeros(len(states))
    ok = np.flatnonzero(np.isfinite(states.z).all(axis=1))
    # small blocks: the constraint matrices of one block stay in cache
    for block in np.array_split(ok, max(1, math.ceil(len(ok) / 8192))):
        if not block.size:
            continue
        part = states[block]
        points, axes = positions.points(part), positions.axes(part)
        signs[block] = np.sign(np.nan_to_num(robot.singularity_function(points, axes)))
        if name is None:
            continue
        if name == JACOBIAN:
            found = np.asarray(robot.jacobian(part).reciprocal_condition)
        else:
            found = robot.measure(points, axes, measures=[name]).values[name]
        found = np.where(positions.in_range(part), found, np.nan)
        found = np.where(np.isfinite(found), found, -np.inf)
        if inverse is not None:   # too near a leg's singularity: not a node to use (NaN)
            near = ~(_nearest_leg(robot, points, axes) >= inverse)
            found = np.where(near & np.isfinite(found), np.nan, found)
        values[block] = found
    return values, signs


def _nearest_leg(robot: Robot, points: Array, axes: Array) -> Array:
    """Return the nearest leg's distance to an inverse-kinematic singularity ``(N,)``.

    NaN where no leg has a geometric distance or the configuration is undefined.
    """
    import warnings

    from icrgraph.kinematics._legs import leg_distances

    with warnings.catch_warnings():   # a row of NaN stays NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmin(leg_distances(robot.mechanism, robot.redundant, points, axes),
                         axis=-1)


# -- the bottleneck dynamic programme ------------------------------------------------------
def _window_max(values: Array, window: Sequence[int], wrap: Sequence[bool]) -> Array:
    from scipy.ndimage import maximum_filter

    if values.ndim == 1 and not wrap[0]:
        w = int(window[0])
        if w == 0:
            return values.copy()
    size = [2 * int(w) + 1 for w in window]
    modes = ["wrap" if c else "constant" for c in wrap]
    return maximum_filter(values, size=size, mode=modes, cval=-np.inf)


def _offsets(window: Sequence[int]) -> Array:
    return np.array(list(itertools.product(*[range(-int(w), int(w) + 1) for w in window])),
                    dtype=int).reshape(-1, len(window))


def _predecessor(score: Array, sign: Array, node: tuple[int, ...], window: Sequence[int],
                 wrap: Sequence[bool], want: float) -> tuple[int, ...]:
    """Return the best node within the window of ``node`` at the previous sample.

    Of the same sign: the highest score, the smallest move among equals.
    """
    shape = score.shape
    best, key = None, None
    for offset in _offsets(window):
        j = np.array(node) + offset
        for a, n in enumerate(shape):
            if wrap[a]:
                j[a] %= n
        if ((j < 0) | (j >= np.array(shape))).any():
            continue
        t = tuple(int(v) for v in j)
        if sign[t] != want or not np.isfinite(score[t]):
            continue
        k = (score[t], -float(np.abs(offset).sum()))
        if key is None or k > key:
            best, key = t, k
    if best is None:
        raise RuntimeError("no predecessor (the programme is inconsistent)")
    return best


def bottleneck_path(clearance: npt.ArrayLike, sign: npt.ArrayLike, window: npt.ArrayLike, *,
                    wrap: Sequence[bool] | None = None,
                    start: tuple[int, ...] | None = None) -> tuple[list[tuple[int, ...]], float]:
    """Find the path through a grid of states that maximises the smallest clearance.

    One state per sample; among those paths, the one of largest total clearance.

    A step from sample k to k + 1 may change grid index a by at most ``window[k, a]``
    (a rate limit), and joins only states of the same sign (the singularity function's:
    a step between signs crosses a singularity).

    Parameters
    ----------
    clearance : array_like, shape (K, n1, ..., nr)
        The clearance of each state (``-inf`` or NaN where it cannot be used).
    sign : array_like, shape (K, n1, ..., nr)
        The sign of each state (+1 or -1; 0 where it cannot be used).
    window : array_like of int, shape (K - 1, r) or (r,)
        The largest index change per axis at each step.
    wrap : sequence of bool, optional
        Which axes wrap around (a full turn).
    start : tuple of int, optional
        The state at sample 0 (default: free).

    Returns
    -------
    path : list of tuple of int
        The grid index at every sample.
    value : float
        Its smallest clearance (``-inf`` if there is no path at all).

    Raises
    ------
    RuntimeError
        If a node on the path found has no predecessor of its sign: an inconsistent programme,
        a bug (never for grids as described).

    Examples
    --------
    >>> c = [[1, 5, 1], [1, 1, 4], [3, 1, 1]]
    >>> bottleneck_path(c, [[1] * 3] * 3, [1])
    ([(1,), (2,), (1,)], 1.0)
    """
    c = np.array(clearance, dtype=np.float64)
    s = np.array(sign, dtype=np.float64)
    c = np.where(np.isfinite(c) & (s != 0), c, -np.inf)
    K, shape = c.shape[0], c.shape[1:]
    r = len(shape)
    wrap = [False] * r if wrap is None else list(wrap)
    w = np.broadcast_to(np.array(window, dtype=int).reshape(-1, r), (max(K - 1, 1), r))

    def forward(score0: Array, combine: Callable[[Array, Array], Array],
                c: Array) -> list[Array]:
        scores = [score0]
        for k in range(K - 1):
            best = np.full(shape, -np.inf)
            for want in (-1.0, 1.0):
                masked = np.where(s[k] == want, scores[-1], -np.inf)
                if not np.isfinite(masked).any():
                    continue
                reach = _window_max(masked, w[k], wrap)
                best = np.where(s[k + 1] == want, reach, best)
            scores.append(np.where(np.isfinite(best), combine(c[k + 1], best), -np.inf))
        return scores

    first = c[0].copy()
    if start is not None:
        keep = np.full(shape, -np.inf)
        keep[start] = first[start]
        first = keep
    bottleneck = forward(first, np.minimum, c)
    value = float(bottleneck[-1].max())
    if not np.isfinite(value):
        return [], -math.inf
    # Second pass: only states at least as clear as the bottleneck, the total maximised.
    usable = c >= value
    first = np.where(usable[0] & np.isfinite(first), c[0], -np.inf)
    totals = forward(first, np.add, np.where(usable, c, -np.inf))
    end = np.unravel_index(int(np.argmax(totals[-1])), shape)
    path = [tuple(int(v) for v in end)]
    for k in range(K - 1, 0, -1):
        path.append(_predecessor(totals[k - 1], s[k - 1], path[-1], w[k - 1], wrap,
                                 s[k][path[-1]]))
    path.reverse()
    return path, value


# -- grids of the redundancy ---------------------------------------------------------------
@dataclass(frozen=True)
class _Grid:
    parameters: tuple[Parameter, ...]
    axes: tuple[Array, ...]
    wrap: tuple[bool, ...]
    steps: Array

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @cached_property
    def values(self) -> Array:
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def describe(self) -> str:
        parts = []
        for p, a, step, w in zip(self.parameters, self.axes, self.steps, self.wrap,
                                 strict=True):
            f = math.degrees if p.angular else float
            unit = " deg" if p.angular else ""
            parts.append(f"{p.name}: {len(a)} values, step {f(step):.4g}{unit}"
                         + (" (a full turn)" if w else
                            f", from {f(a[0]):.4g} to {f(a[-1]):.4g}{unit}"))
        return "redundancy grid " + "; ".join(parts)

    def neighbours(self) -> list[Array]:
        """For each axis and direction, the flat index of each node's neighbour (-1 none)."""
        shape = self.shape
        index = np.arange(int(np.prod(shape))).reshape(shape)
        out = []
        for a in range(len(shape)):
            for d in (-1, 1):
                moved = np.roll(index, -d, axis=a)
                if not self.wrap[a]:
                    edge = [slice(None)] * len(shape)
                    edge[a] = slice(-1, None) if d == 1 else slice(0, 1)
                    moved[tuple(edge)] = -1
                out.append(moved.ravel())
        return out


def _bounds(robot: Robot, state: State, k: int) -> tuple[float, float, bool]:
    """Return the interval of redundant parameter ``k`` to grid, and whether it wraps."""
    p = robot.redundant[k]
    positions = robot.positions
    bounds = positions.range_of(p)
    if bounds is not None:
        return float(bounds[0]), float(bounds[1]), False
    if p.angular:
        here = float(positions.values(state, robot.redundant)[k])
        return here - math.pi, here + math.pi, True
    sweep = robot.self_motion(state, which=k)
    return float(sweep.values[0]), float(sweep.values[-1]), False


def _grid(robot: Robot, state: State, rate: Array, counts: Sequence[int] | None) -> _Grid:
    r = len(robot.redundant)
    here = robot.positions.values(state, robot.redundant)
    if counts is None:
        counts = [360] if r == 1 else [max(3, int(MAX_GRID_NODES ** (1 / r)))] * r
    counts = [int(c) for c in counts]
    if len(counts) == 1 and r > 1:
        counts = counts * r
    if len(counts) != r or min(counts) < 2 or math.prod(counts) > max(MAX_GRID_NODES, 100_000):
        raise IcrGraphError(f"the redundancy grid needs 2 or more values for each of the "
                            f"{r} redundant parameter(s), at most "
                            f"{max(MAX_GRID_NODES, 100_000):,} in all; got {counts}")
    axes, wraps, steps = [], [], []
    for k in range(r):
        low, high, wrap = _bounds(robot, state, k)
        span = high - low
        n = counts[k]
        step = span / n if wrap else span / (n - 1)
        if r > 1:   # several parameters: the grid's step is the rate, so neighbours connect
            step = min(step, float(rate[k]))
            wrap = wrap and step * n >= 2 * math.pi - 1e-12
        offsets = np.arange(n) - n // 2
        values = here[k] + step * offsets
        if not wrap:   # anchored at the current value, clipped to the interval
            values = here[k] + step * np.arange(math.ceil((low - here[k]) / step - 1e-9),
                                                math.floor((high - here[k]) / step + 1e-9) + 1)
            if len(values) > n:
                centre = int(np.argmin(np.abs(values - here[k])))
                lo = max(0, min(centre - n // 2, len(values) - n))
                values = values[lo: lo + n]
            if len(values) < 2:
                values = np.array([low, high])
                step = high - low
        axes.append(values)
        wraps.append(bool(wrap))
        steps.append(step)
    return _Grid(tuple(robot.redundant), tuple(axes), tuple(wraps), np.array(steps))


def _solve_grid(robot: Robot, grid: _Grid, start: State, pose: Array | None,
                base: State | None) -> State:
    """Solve states at every grid node.

    From ``base`` (one state per node, the previous sample) moved to ``pose``, or all from
    ``start``; nodes that fail are reached from solved neighbours, layer by layer.
    """
    positions = robot.positions
    targets = grid.values
    n = len(targets)
    if base is None:
        states, ok = positions.solve_batch(targets, start=start)
    else:
        states = State(base.z.copy(), base.platform.copy())
        ok = np.isfinite(base.z).all(axis=1)
        rows = np.flatnonzero(ok)
        if rows.size:
            moved, done = positions.solve_batch(targets[rows], poses=pose[None], start=base[rows])
            states.z[rows] = moved.z
            states.platform[rows] = moved.platform
            ok[rows[~done]] = False
        states.platform[:] = positions.platform_state(pose)
    neighbours = grid.neighbours()
    for _ in range(max(grid.shape) + 1):
        missing = np.flatnonzero(~ok)
        if not missing.size:
            break
        source = np.full(n, -1)
        for nb in neighbours:
            candidate = nb[missing]
            good = (candidate >= 0) & (source[missing] < 0)
            good[good] &= ok[candidate[good]]
            source[missing[good]] = candidate[good]
        rows = np.flatnonzero(source >= 0)
        if not rows.size:
            break
        moved, done = positions.solve_batch(targets[rows], start=states[source[rows]])
        states.z[rows[done]] = moved.z[done]
        ok[rows[done]] = True
        # a node that fails from every solved neighbour is not tried again
        if not done.any():
            break
    states.z[~ok] = np.nan
    return states


# -- planning along a path -----------------------------------------------------------------
def _rates(robot: Robot, path: PlatformPath, rate: npt.ArrayLike | None,
           per_second: bool) -> Array:
    """Return the largest change of each redundant parameter at each step ``(K - 1, r)``."""
    params = robot.redundant
    if rate is None:
        limit = np.array([math.radians(5) if p.angular else 0.05 * robot.mechanism.size
                          for p in params])
        per_second = False
    else:
        limit = np.broadcast_to(np.array(rate, dtype=np.float64).reshape(-1),
                                (len(params),)).copy()
        if not (np.isfinite(limit).all() and (limit > 0).all()):
            raise IcrGraphError(f"the rate limit must be positive and finite; got {rate}")
    steps = max(len(path) - 1, 1)
    if per_second:
        if path.times is None:
            raise IcrGraphError("a rate per second needs a path with times (t); give the "
                                "rate per sample instead, or add times to the path")
        return np.diff(path.times)[:, None] * limit[None]
    return np.broadcast_to(limit, (steps, len(params))).copy()


def _place_start(robot: Robot, path: PlatformPath, start: State | None) -> State:
    state = robot.initial if start is None else start
    placed, codes = robot.place(path.poses[0], start=state)
    if codes[0] != 0 and not np.isfinite(placed.z).all():
        pose = path.poses[0]
        raise UnreachableError(
            f"the path's first pose ({pose[0]:.6g}, {pose[1]:.6g}, "
            f"{math.degrees(pose[2]):.6g} deg) cannot be reached from {robot.mechanism.name}'s "
            "configuration with its redundancy held: it is outside the workspace, or "
            "across a singularity")
    return placed[0]


def plan_path(robot: Robot, path: PlatformPath, *, method: str = "dp", clearance: float = 0.0,
              measure: str = DEFAULT_MAXIMISE, rate: npt.ArrayLike | None = None,
              per_second: bool = False, grid: int | Sequence[int] | None = None,
              refine: int = 8, lam: float = 2.0, start: State | None = None,
              begin: str = "arc", inverse_clearance: float | None = None,
              progress: Progress | None = None) -> Plan:
    """Plan the redundant parameters along a platform path.

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot, at the configuration to start from.
    path : PlatformPath
        The platform poses.
    method : str
        One of :data:`METHODS` (see the module's description).
    clearance : float
        The smallest clearance asked for, in the measure's unit.
    measure : str
        The clearance: a measure of the registry (one that vanishes at every singularity).
    rate : float or array_like, optional
        The largest change of each redundant parameter per sample (radians or lengths;
        default 5 degrees, or 5% of the size), or per second with ``per_second``.
    per_second : bool
        Whether ``rate`` is per second (the path must have times).
    grid : int or sequence of int, optional
        Grid values per redundant parameter for dp and jacobian (default 360 for one, about
        4096 nodes in all for several, whose step is then at most the rate).
    refine : int
        For dp and jacobian, the finer grid in a tube around the grid's result has
        ``2 * refine + 1`` values per parameter within one grid step (0: no refinement).
    lam : float
        The λ of the lambda method.
    start : State, optional
        The configuration to start from (default: the file's).
    begin : {"arc", "current", "free"}
        dp and jacobian: the redundancy at the first sample is anywhere the start
        configuration reaches at the first pose without crossing a singularity (``"arc"``,
        the default: the singularity-free region of the grid that holds it), held at the
        start's (``"current"``), or anything (``"free"``: the robot may have to be assembled
        in another working mode).
    inverse_clearance : float, optional
        The smallest distance of every leg from its inverse-kinematic singularity, in the
        file's units (:mod:`icrgraph.kinematics`): dp, jacobian and :func:`plan_between` drop the
        configurations nearer than that; the local methods (fixed, lambda, gradient) report
        where they come nearer (:attr:`Plan.inverse_ok`).
    progress : callable, optional
        Called as ``progress(done, total, label)``.

    Returns
    -------
    Plan
        The planned redundancy along ``path``, with its clearances and checks.

    Raises
    ------
    NoRedundancyError
        If the robot has no kinematic redundancy.
    UnreachableError
        If the path leaves the workspace (no configuration assembles at some sample).
    NoPlanError
        dp: if no plan has clearance ``clearance`` at the grid's resolution.
    IcrGraphError
        If ``method``, ``begin``, the clearance, the rate limit, the redundancy grid or the
        inverse clearance is not one the planner can use (the message says which).

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> pose = robot.positions.platform_pose(robot.initial)
    >>> path = PlatformPath(pose + np.linspace([0, 0, 0], [0.5, 0.5, 0], 6))
    >>> plan = plan_path(robot, path, clearance=0.1, grid=72)
    >>> plan.meets, plan.crossed
    (True, 0)
    """
    if method not in METHODS:
        raise IcrGraphError(f"unknown method {method!r}; the methods are {', '.join(METHODS)}")
    if begin not in ("arc", "current", "free"):
        raise IcrGraphError(f"begin is 'arc', 'current' or 'free', not {begin!r}")
    lookup(measure)
    if not robot.redundant:
        raise NoRedundancyError(robot.no_redundancy())
    if not math.isfinite(clearance):
        raise IcrGraphError(f"the clearance must be a finite number; got {clearance}")
    _check_inverse(robot, inverse_clearance)
    rates = _rates(robot, path, rate, per_second)
    from icrgraph.backend._launch import NEWTON, POINTS, prepare
    from icrgraph.backend._programs import determinant_kernel

    # A plan is a long computation of small batches: the compiled kernels, where they pay
    prepare([NEWTON, POINTS, determinant_kernel(robot.locked_chain), robot.compiled],
            len(path) * (360 if grid is None else int(np.prod(grid)))
            if method in ("dp", "jacobian") else len(path))
    first = _place_start(robot, path, start)
    common = dict(robot=robot, path=path, measure=measure, clearance=float(clearance),
                  rate=rates, inverse_clearance=inverse_clearance)
    if method in ("dp", "jacobian"):
        return _plan_dp(first, rates, method, grid, refine, begin, progress, common)
    if method == "lambda" and len(robot.redundant) != 1:
        raise NoRedundancyError(f"the lambda method moves one redundant parameter; "
                                f"{robot.mechanism.name} has {len(robot.redundant)}")
    return _plan_local(first, rates, method, lam, progress, common)


def _check_inverse(robot: Robot, inverse_clearance: float | None) -> None:
    """Check that an inverse clearance is a finite length and a leg has a geometric distance."""
    if inverse_clearance is None:
        return
    from icrgraph.kinematics._legs import legs

    if not math.isfinite(inverse_clearance) or inverse_clearance < 0:
        raise IcrGraphError("the inverse clearance must be a finite length of 0 or more; got "
                            f"{inverse_clearance}")
    if not any(leg.geometric for leg in legs(robot.mechanism, robot.redundant)):
        raise IcrGraphError(
            f"no leg of {robot.mechanism.name} has a geometric distance to its "
            "inverse-kinematic singularity (docs/kinematics.md), so an inverse clearance "
            "cannot be kept: leave it out")


def _local_step(robot: Robot, state: State, targets: Array, pose: Array) -> State | None:
    moved, ok = robot.positions.solve_batch(targets[None], poses=pose[None], start=state)
    return moved[0] if ok[0] else None


def _plan_local(first: State, rates: Array, method: str, lam: float,
                progress: Progress | None, common: dict[str, Any]) -> Plan:
    robot: Robot = common["robot"]
    path: PlatformPath = common["path"]
    name = common["measure"]
    positions = robot.positions
    params = robot.redundant
    angular = np.array([p.angular for p in params])
    K = len(path)
    z = np.full((K, first.z.shape[0]), np.nan)
    platform = np.full((K, 3), np.nan)
    z[0], platform[0] = first.z, first.platform
    state = first
    held = positions.values(first, params)
    failed = None
    notes = [f"rate limit per step: {_describe_rate(params, rates)}"]
    eta = rates[0] / 4                      # gradient: the adapted step per parameter
    last_gradient = np.zeros(len(params))
    h = np.array([1e-6 if p.angular else 1e-6 * robot.mechanism.size for p in params])
    sign = _sign_at(robot, first)
    for k in range(1, K):
        pose = path.poses[k]
        here = positions.values(state, params)
        nxt = None
        if method == "gradient":
            # The controller's step is taken from the last configuration's gradient, with the
            # pose move in the same solve: one position solve a sample.
            g = _gradient(robot, state, name, h)
            if np.isfinite(g).all() and np.any(g != 0):
                flip = np.sign(g) * np.sign(last_gradient)
                eta = np.where(flip > 0, eta * 1.2, np.where(flip < 0, eta * 0.5, eta))
                eta = np.clip(eta, rates[k - 1] * 1e-4, rates[k - 1])
                last_gradient = g
                nxt = _local_step(robot, state, here + np.sign(g) * eta, pose)
        if nxt is None:   # the pose move alone (fixed; or the step does not assemble)
            nxt = _local_step(robot, state, here, pose)
        if nxt is None:
            failed = k
            break
        if method == "lambda":
            target = _lambda_target(robot, nxt, held, pose, lam, here)
            gap = target - here
            gap = np.where(angular, wrap(gap), gap)
            gap = np.clip(gap, -rates[k - 1], rates[k - 1])
            moved = _local_step(robot, nxt, here + gap, pose) if np.any(gap != 0) else nxt
            if moved is not None and sign != 0 and _sign_at(robot, moved) != sign:
                moved = None            # the λ step would cross: hold instead
            nxt = moved if moved is not None else nxt
        state = nxt
        z[k], platform[k] = state.z, state.platform
        if progress is not None and (k % 50 == 0 or k == K - 1):
            progress(k, K - 1, f"{method} plan")
    if failed is not None:
        pose = path.poses[failed]
        notes.append(f"could not be assembled at sample {failed} (pose {pose[0]:.6g}, "
                     f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): followed no further")
    if method == "lambda":
        notes.append(f"λ = {lam:g} at every sample, d from the fixed-redundancy configuration")
    return Plan(states=State(z, platform), method=method, notes=tuple(notes), failed=failed,
                **common)


def _lambda_target(robot: Robot, state: State, held: Array, pose: Array, lam: float,
                   here: Array) -> Array:
    """Return the redundant parameter that puts the moving centre at S + λ d.

    d is the gap the robot has at this pose with the redundancy ``held``; ``here`` if there is none.
    """
    from icrgraph.analysis._analysis import analyze
    from icrgraph.analysis._avoidance import lambda_step

    fixed_state = _local_step(robot, state, held, pose)
    if fixed_state is None:
        return here
    try:
        reference = analyze(robot, state=fixed_state)
        if reference.d is None:
            return here
        moved = lambda_step(robot, lam, state=state, d=np.asarray(reference.d))
    except (IcrGraphError, np.linalg.LinAlgError):
        return here
    return robot.positions.values(moved, robot.redundant)


def _gradient(robot: Robot, state: State, name: str, h: Array) -> Array:
    """Differentiate the clearance by the redundant parameters at ``state``, the pose held.

    Central differences along the analytic joint rates of the self-motion (no position solve).
    """
    positions = robot.positions
    rates, axis_rates = positions.velocities(state)
    points, axes = positions.points(state), positions.axes(state)
    r = rates.shape[-1]
    batch = np.concatenate([points + s * h[i] * rates[..., i][None]
                            for i in range(r) for s in (1.0, -1.0)])
    turned = np.concatenate([axes + s * h[i] * axis_rates[..., i][None]
                             for i in range(r) for s in (1.0, -1.0)])
    norm = np.linalg.norm(turned, axis=-1, keepdims=True)
    turned = np.divide(turned, norm, out=turned.copy(), where=norm > 0)   # R joints: zero
    values = robot.measure(batch, turned, measures=[name]).values[name].reshape(r, 2)
    return (values[:, 0] - values[:, 1]) / (2 * h)


def _describe_rate(params: Sequence[Parameter], rates: Array) -> str:
    parts = []
    for k, p in enumerate(params):
        low, high = float(rates[:, k].min()), float(rates[:, k].max())
        f = math.degrees if p.angular else float
        unit = " deg" if p.angular else ""
        parts.append(f"{p.name} {f(low):.4g}{unit}" if high - low <= 1e-12 * high else
                     f"{p.name} {f(low):.4g} to {f(high):.4g}{unit}")
    return ", ".join(parts)


def _plan_dp(first: State, rates: Array, method: str, counts: Any, refine: int,
             begin: str, progress: Progress | None, common: dict[str, Any]) -> Plan:
    robot: Robot = common["robot"]
    path: PlatformPath = common["path"]
    criterion = JACOBIAN if method == "jacobian" else common["measure"]
    required = common["clearance"] if method == "dp" else -math.inf
    params = robot.redundant
    K = len(path)
    grid = _grid(robot, first, rates[0], None if counts is None else np.atleast_1d(counts))
    n = len(grid.values)
    if K * n > MAX_CONFIGURATIONS:
        raise IcrGraphError(f"{K} samples × {n} grid nodes is more than "
                            f"{MAX_CONFIGURATIONS:,} configurations: use fewer samples or a "
                            "coarser grid")
    unknowns = first.z.shape[0]
    z = np.full((K, n, unknowns), np.nan)
    platform = np.zeros((K, n, 3))
    states = _solve_grid(robot, grid, first, None, None)
    for k in range(K):
        if k:
            states = _solve_grid(robot, grid, first, path.poses[k], states)
        if not np.isfinite(states.z).any():
            pose = path.poses[k]
            raise UnreachableError(
                f"the path leaves the workspace at sample {k} (pose {pose[0]:.6g}, "
                f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): no value of the "
                f"redundancy on the grid assembles there ({grid.describe()})")
        z[k], platform[k] = states.z, states.platform
        if progress is not None and (k % 25 == 0 or k == K - 1):
            progress(k + 1, K, f"{method}: configurations")
    flat = State(z.reshape(K * n, unknowns), platform.reshape(K * n, 3))
    shape = (K, *grid.shape)
    inverse = common["inverse_clearance"]
    values, signs = (a.reshape(shape) for a in _scores(robot, flat, criterion, inverse))
    empty = np.flatnonzero(~np.isfinite(values.reshape(K, -1)).any(axis=1))
    if empty.size:
        k = int(empty[0])
        pose = path.poses[k]
        if np.isnan(values[k]).any():
            raise NoPlanError(
                f"no plan of {robot.mechanism.name} keeps its legs {inverse:g} from their "
                f"inverse-kinematic singularities at sample {k} (pose {pose[0]:.6g}, "
                f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): every value of the "
                f"redundancy on the grid that assembles there comes nearer "
                f"({grid.describe()}); ask for a smaller inverse clearance, or change the path")
        raise UnreachableError(
            f"the path leaves the workspace at sample {k} (pose {pose[0]:.6g}, "
            f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): no value of the redundancy on "
            f"the grid gives a configuration there with every actuator in its range and "
            f"{criterion} defined ({grid.describe()})")
    windows = np.floor(rates / grid.steps[None] + 1e-9).astype(int)
    here = robot.positions.values(first, params)
    home = tuple(int(np.argmin(np.abs(wrap(a - v) if p.angular else a - v)))
                 for a, v, p in zip(grid.axes, here, params, strict=True))
    start_node = home if begin == "current" else None
    if begin == "arc":   # only the singularity-free region of the first grid that holds it
        region = _region(grid, signs[0], values[0], int(np.ravel_multi_index(home, grid.shape)))
        values[0] = np.where(region.reshape(grid.shape), values[0], -np.inf)
    nodes, value = bottleneck_path(values, signs, windows, wrap=grid.wrap, start=start_node)
    notes = [grid.describe(), f"rate limit per step: {_describe_rate(params, rates)} "
             f"(up to {windows.min(axis=0).tolist()} grid step(s))",
             {"arc": "redundancy at the first sample: free within the singularity-free region "
                     "that holds the start configuration",
              "current": "redundancy at the first sample as in the start configuration",
              "free": "redundancy free at the first sample (any working mode)"}[begin]]
    if not nodes:
        raise NoPlanError(
            f"no singularity-free plan of {robot.mechanism.name} along the path at this "
            f"resolution ({grid.describe()}; {K} samples): every redundancy trajectory "
            "within the rate limit is cut by a singularity or leaves the actuator ranges"
            + ("" if inverse is None else
               f" or comes nearer than {inverse:g} to a leg's inverse-kinematic singularity")
            + "; relax the rate limit, refine the grid, or change the path")
    index = [int(np.ravel_multi_index(node, grid.shape)) for node in nodes]
    chosen = State(z[np.arange(K), index], platform[np.arange(K), index])
    if refine > 0:
        chosen, better = _refine_tube(robot, chosen, grid, rates, criterion, refine,
                                      start_node is not None, begin == "arc" and
                                      _sign_at(robot, first), inverse)
        if better:
            notes.append(f"refined in a tube of ±1 grid step at "
                         f"{2 * _levels(refine, len(params)) + 1} values per parameter")
    final, final_signs = _scores(robot, chosen, criterion, inverse)
    final = np.where((final_signs != 0) & ~np.isnan(final), final, -np.inf)
    if float(final.min()) < required:
        worst = int(np.argmin(final))
        pose = path.poses[worst]
        raise NoPlanError(
            f"no plan of {robot.mechanism.name} keeps the clearance ({criterion}) at or above "
            f"{required:g} along the path"
            + ("" if inverse is None else
               f" with its legs {inverse:g} from their inverse-kinematic singularities")
            + f": the best reaches {float(final.min()):.6g} "
            f"(the grid's {value:.6g}), lowest at sample {worst} (pose {pose[0]:.6g}, "
            f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg), at this resolution "
            f"({grid.describe()}; {K} samples); ask for less clearance, relax the rate "
            "limit, refine the grid, or change the path")
    return Plan(states=chosen, method=method, notes=tuple(notes), criterion=criterion,
                meta={"grid_value": value, "grid": grid.describe()}, **common)


def _levels(refine: int, r: int) -> int:
    """Tube levels each side per parameter: ``refine`` for one parameter, fewer for several.

    The tube has (2 levels + 1)^r candidates a sample.
    """
    return refine if r == 1 else max(1, min(refine, 2 if r == 2 else 1))


def _region(grid: _Grid, sign: Array, value: Array, home: int) -> Array:
    """Return the nodes of one sample's grid joined to ``home`` through neighbours.

    Neighbours of its sign that assemble: the singularity-free region that holds it.
    """
    sign, value = sign.ravel(), value.ravel()
    usable = (sign == sign[home]) & (sign != 0) & np.isfinite(value)
    reach = np.zeros(len(sign), dtype=bool)
    reach[home] = usable[home]
    neighbours = grid.neighbours()
    while True:
        grown = reach.copy()
        for nb in neighbours:
            ok = nb >= 0
            grown[ok] |= reach[nb[ok]]
        grown &= usable
        if (grown == reach).all():
            return reach
        reach = grown


def _sign_at(robot: Robot, state: State) -> float:
    positions = robot.positions
    return float(np.sign(np.nan_to_num(robot.singularity_function(
        positions.points(state)[None], positions.axes(state)[None])[0])))


def _refine_tube(robot: Robot, chosen: State, grid: _Grid, rates: Array, criterion: str,
                 refine: int, fixed_start: bool, start_sign: float = 0.0,
                 inverse: float | None = None) -> tuple[State, bool]:
    """Run a second programme on a finer grid within one grid step of the plan.

    The same bottleneck with the same rate limits, so it is never worse than the plan.
    """
    positions = robot.positions
    params = robot.redundant
    K = len(chosen)
    base = positions.values(chosen, params)
    fine = np.linspace(-1.0, 1.0, 2 * _levels(refine, len(params)) + 1)
    offsets = np.array(list(itertools.product(*[fine] * len(params)))) * grid.steps[None]
    M = len(offsets)
    targets = (base[:, None, :] + offsets[None]).reshape(K * M, len(params))
    starts = State(np.repeat(chosen.z, M, axis=0), np.repeat(chosen.platform, M, axis=0))
    moved, ok = positions.solve_batch(targets, start=starts, max_step=math.radians(1))
    moved.z[~ok] = np.nan
    values, signs = (a.reshape(K, M) for a in _scores(robot, moved, criterion, inverse))
    # Explicit transitions: the rate limit between candidate values of consecutive samples.
    cand = targets.reshape(K, M, len(params))
    angular = np.array([p.angular for p in params])
    score = np.where(np.isfinite(values) & (signs != 0), values, -np.inf)
    centre = int(np.argmin(np.abs(offsets).sum(axis=1)))
    if fixed_start:
        keep = np.full(M, -np.inf)
        keep[centre] = score[0, centre]
        score[0] = keep
    elif start_sign:   # the first sample stays in the start's region (within a grid step)
        score[0] = np.where(signs[0] == start_sign, score[0], -np.inf)

    def allowed(k: int) -> Array:
        gap = cand[k + 1][:, None, :] - cand[k][None, :, :]
        gap = np.where(angular, wrap(gap), gap)
        inside = (np.abs(gap) <= rates[k][None, None, :] * (1 + 1e-12)).all(axis=-1)
        return inside & (signs[k + 1][:, None] == signs[k][None, :])

    def forward(first: Array, combine: Callable[[Array, Array], Array],
                c: Array) -> tuple[list[Array], list[Array]]:
        scores, back = [first], []
        for k in range(K - 1):
            table = np.where(allowed(k), scores[-1][None, :], -np.inf)
            best = table.max(axis=1)
            back.append(table.argmax(axis=1))
            scores.append(np.where(np.isfinite(best), combine(c[k + 1], best), -np.inf))
        return scores, back

    bottleneck, _ = forward(score[0], np.minimum, score)
    value = float(bottleneck[-1].max())
    old = float(np.min(score[np.arange(K), centre]))
    if not np.isfinite(value) or value <= old:
        return chosen, False
    usable = np.where(score >= value, score, -np.inf)
    totals, back = forward(usable[0], np.add, usable)
    picks = [int(np.argmax(totals[-1]))]
    for k in range(K - 2, -1, -1):
        picks.append(int(back[k][picks[-1]]))
    picks.reverse()
    rows = np.arange(K) * M + np.array(picks)
    return State(moved.z[rows], moved.platform[rows]), True


def compare(robot: Robot, path: PlatformPath, *, methods: Sequence[str] = METHODS,
            progress: Progress | None = None, **options: Any) -> dict[str, Plan]:
    """Plan with several methods on the same path and limits (see :func:`plan_path`).

    The lambda method is left out for a robot with more than one redundant parameter.

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot.
    path : PlatformPath
        The platform poses.
    methods : sequence of str
        Methods of :data:`METHODS`, in the order wanted.
    progress : callable, optional
        Called as ``progress(done, total, label)``.
    **options
        The options of :func:`plan_path` (clearance, measure, rate, ...).

    Returns
    -------
    dict of str to Plan
        By method, in the order asked.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> pose = robot.positions.platform_pose(robot.initial)
    >>> path = PlatformPath(pose + np.linspace([0, 0, 0], [0.5, 0.5, 0], 6))
    >>> plans = compare(robot, path, methods=["fixed", "dp"], clearance=0.1, grid=72)
    >>> {method: plan.crossed for method, plan in plans.items()}
    {'fixed': 0, 'dp': 0}
    """
    out = {}
    for method in methods:
        if method == "lambda" and len(robot.redundant) != 1:
            continue
        out[method] = plan_path(robot, path, method=method, progress=progress, **options)
    return out


# -- point to point ------------------------------------------------------------------------
def plan_between(robot: Robot, a: Sequence[float], b: Sequence[float], *, clearance: float,
                 measure: str = DEFAULT_MAXIMISE, steps: int = 12, width: int = 4,
                 turns: int = 2, redundancy: int | None = None, margin: float = 0.25,
                 degrees: bool = False, inverse_clearance: float | None = None,
                 progress: Progress | None = None) -> Plan:
    """Plan a platform path from pose A to pose B and a redundancy trajectory along it.

    With clearance at least ``clearance`` everywhere, the redundancy free at both ends.

    The search runs on a lattice of poses: ``steps`` intervals from A to B (and a quarter
    as many beyond each end), ``2 * width + 1`` lines across (spaced as the steps), and
    ``2 * turns + 1`` orientations about the straight interpolation (spaced as its steps),
    times a grid of ``redundancy`` values of each redundant parameter. Configurations are
    placed by continuation from A's; a node with clearance below ``clearance`` is dropped;
    neighbours (one step in one coordinate) of the same singularity sign are joined, and
    networkx finds the shortest path (in platform travel, angles times the size).

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot, at the configuration to start from.
    a, b : (x, y, φ)
        The two poses.
    clearance : float
        The smallest clearance allowed, in the measure's unit.
    measure : str
        The clearance's measure.
    steps, width, turns : int
        The lattice of poses (see above).
    redundancy : int, optional
        Values of each redundant parameter (default 36 for one, 6 each for several).
    margin : float
        How far the lattice reaches beyond A and B, as a fraction of A-B.
    degrees : bool
        Whether φ is in degrees.
    inverse_clearance : float, optional
        The smallest distance of every leg from its inverse-kinematic singularity (file
        units): nearer nodes are dropped.
    progress : callable, optional
        Called as ``progress(done, total, label)``.

    Returns
    -------
    Plan
        With method ``"between"``; its path is the poses found.

    Raises
    ------
    NoPlanError
        If no path exists on the lattice (the message states the lattice and clearance).
    UnreachableError
        If A cannot be reached from the robot's configuration.
    NoRedundancyError
        If the robot has no kinematic redundancy.
    IcrGraphError
        If the lattice or the inverse clearance is not one the planner can use.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> a = robot.positions.platform_pose(robot.initial)
    >>> plan = plan_between(robot, a, a + [1, 0, 0], clearance=0.1, steps=4, width=1,
    ...                     turns=0)
    >>> plan.meets, plan.method
    (True, 'between')
    """
    import networkx as nx

    lookup(measure)
    if not robot.redundant:
        raise NoRedundancyError(robot.no_redundancy())
    _check_inverse(robot, inverse_clearance)
    pa, pb = (np.array(p, dtype=np.float64) for p in (a, b))
    if degrees:
        pa[2], pb[2] = math.radians(pa[2]), math.radians(pb[2])
    if not (np.isfinite(pa).all() and np.isfinite(pb).all()):
        raise IcrGraphError("the poses must be finite numbers x,y,phi")
    size = robot.mechanism.size
    along = pb - pa
    length = float(np.hypot(along[0], along[1]))
    if length < 1e-9 * size and abs(along[2]) < 1e-12:
        raise IcrGraphError("A and B are the same pose: there is nothing to plan")
    across = (np.array([-along[1], along[0], 0.0]) / length if length > 1e-9 * size
              else np.array([0.0, 1.0, 0.0]))
    step = 1.0 / steps
    extra = max(0, round(margin * steps))
    s_values = np.arange(-extra, steps + extra + 1) * step
    spacing = max(length, 0.1 * size) * step
    t_values = np.arange(-width, width + 1) * spacing
    turn = max(abs(float(along[2])) * step, math.radians(2))
    w_values = np.arange(-turns, turns + 1) * turn
    lattice = np.array([(s, t, w) for s in s_values for t in t_values for w in w_values])
    poses = pa[None] + lattice[:, :1] * along[None] + lattice[:, 1:2] * across[None]
    poses[:, 2] += lattice[:, 2]
    shape = (len(s_values), len(t_values), len(w_values))
    P = len(poses)
    first = _place_start(robot, PlatformPath(pa[None].repeat(2, 0)), None)
    rate = np.array([math.pi if p.angular else size for p in robot.redundant])
    if redundancy is None:
        redundancy = 36 if len(robot.redundant) == 1 else 6
    grid = _grid(robot, first, rate, [redundancy] * len(robot.redundant))
    n = len(grid.values)
    if P * n > MAX_CONFIGURATIONS:
        raise IcrGraphError(
            f"the lattice of {shape[0]} × {shape[1]} × {shape[2]} poses times {n} redundancy "
            f"values is {P * n:,} configurations, more than {MAX_CONFIGURATIONS:,}: use "
            "fewer redundancy values (redundancy=, --grid), or fewer steps")
    unknowns = first.z.shape[0]
    z = np.full((P, n, unknowns), np.nan)
    platform = np.full((P, n, 3), np.nan)
    home = int(np.ravel_multi_index((extra, width, turns), shape))
    states = _solve_grid(robot, grid, first, None, None)
    z[home], platform[home] = states.z, states.platform
    # Continuation over the lattice, breadth first from A.
    index = np.arange(P).reshape(shape)
    done = np.zeros(P, dtype=bool)
    done[home] = True
    frontier = [home]
    solved = 1
    while frontier:
        nxt: list[int] = []
        for node in frontier:
            i = np.unravel_index(node, shape)
            for axis in range(3):
                for d in (-1, 1):
                    j = list(i)
                    j[axis] += d
                    if not 0 <= j[axis] < shape[axis]:
                        continue
                    other = int(index[tuple(j)])
                    if done[other]:
                        continue
                    done[other] = True
                    base = State(z[node], platform[node])
                    found = _solve_grid(robot, grid, first, poses[other], base)
                    z[other], platform[other] = found.z, found.platform
                    nxt.append(other)
                    solved += 1
        frontier = nxt
        if progress is not None:
            progress(solved, P, "between: configurations")
    flat = State(z.reshape(P * n, unknowns), platform.reshape(P * n, 3))
    values, signs = (a.reshape(P, n) for a in _scores(robot, flat, measure,
                                                      inverse_clearance))
    keep = (values >= clearance) & (signs != 0)
    graph = nx.Graph()
    nb = grid.neighbours()
    weight_r = 1e-3 * size
    for p in range(P):
        good = np.flatnonzero(keep[p])
        graph.add_nodes_from((p, int(g)) for g in good)
        for m in nb:   # redundancy moves at one pose
            other = m[good]
            ok = (other >= 0)
            ok[ok] &= keep[p, other[ok]] & (signs[p, other[ok]] == signs[p, good[ok]])
            graph.add_edges_from(((p, int(g)), (p, int(o)), {"weight": weight_r})
                                 for g, o in zip(good[ok], other[ok], strict=True))
        i = np.unravel_index(p, shape)
        for axis in range(3):   # pose moves, the redundancy held
            j = list(i)
            j[axis] += 1
            if j[axis] >= shape[axis]:
                continue
            q = int(index[tuple(j)])
            both = np.flatnonzero(keep[p] & keep[q] & (signs[p] == signs[q]))
            travel = float(np.hypot(*(poses[q, :2] - poses[p, :2])) + size * abs(
                poses[q, 2] - poses[p, 2]))
            graph.add_edges_from(((p, int(g)), (q, int(g)), {"weight": travel}) for g in both)
    goal = int(np.ravel_multi_index((extra + steps, width, turns), shape))
    sources = [(home, int(g)) for g in np.flatnonzero(keep[home])]
    targets = {(goal, int(g)) for g in np.flatnonzero(keep[goal])}
    resolution = (f"a lattice of {shape[0]} × {shape[1]} × {shape[2]} poses (steps "
                  f"{length * step:.4g} along, {spacing:.4g} across, "
                  f"{math.degrees(turn):.4g} deg) × {grid.describe()}")
    route = None
    if sources and targets:
        graph.add_node("A")
        graph.add_node("B")
        graph.add_edges_from(("A", s, {"weight": 0.0}) for s in sources)
        graph.add_edges_from((t, "B", {"weight": 0.0}) for t in targets)
        try:
            route = nx.shortest_path(graph, "A", "B", weight="weight")[1:-1]
        except nx.NetworkXNoPath:
            route = None
    if not route:
        raise NoPlanError(
            f"no path of {robot.mechanism.name} from A to B keeps the clearance ({measure}) "
            f"at or above {clearance:g}"
            + ("" if inverse_clearance is None else
               f" and {inverse_clearance:g} from the legs' singularities")
            + f" on {resolution}"
            + ("" if sources else ": A itself has no configuration that clear")
            + ("" if targets else ": B has no configuration that clear, reachable from A")
            + "; ask for less clearance, or a finer or wider lattice")
    chosen = State(np.stack([z[p, g] for p, g in route]),
                   np.stack([platform[p, g] for p, g in route]))
    found_path = PlatformPath(poses[[p for p, _ in route]], None, "plan_between")
    rates = np.abs(np.diff(_unwrap(robot.positions.values(chosen, robot.redundant),
                                   robot.redundant), axis=0))
    limit = np.broadcast_to(np.maximum(rates.max(axis=0, initial=0.0), grid.steps),
                            (max(len(route) - 1, 1), len(robot.redundant)))
    return Plan(robot=robot, path=found_path, method="between", measure=measure,
                clearance=float(clearance), states=chosen, rate=np.array(limit),
                notes=(resolution, f"{len(route)} nodes on the path found"),
                inverse_clearance=inverse_clearance)


# -- writing -------------------------------------------------------------------------------
def plans_to_dict(plans: Sequence[Plan]) -> dict[str, Any]:
    """Return plain data of one or more plans on one path: summaries and every sample.

    Angles in degrees; undefined numbers as null with a reason.

    Parameters
    ----------
    plans : sequence of Plan
        Plans on one path.

    Returns
    -------
    dict
        Plain data, undefined numbers null with their reason.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> data = plans_to_dict([plan_path(robot, path, method="fixed")])
    >>> data["samples"], list(data["methods"])
    (3, ['fixed'])
    """
    from icrgraph._report import clean

    first = plans[0]
    undefined: dict[str, str] = {}
    data = {"mechanism": first.robot.mechanism.name, "path": first.path.source,
            "samples": len(first), "measure": first.measure,
            "clearance_required": first.clearance,
            "methods": {plan.method: {"summary": plan.summary(), "samples": plan.rows()}
                        for plan in plans}}
    out = clean(data, undefined)
    if undefined:   # one note for all: a sample's value is null where it is not defined
        out["undefined"] = {"values": len(undefined), "meaning": (
            "null where not defined at that sample: not assembled (a local method that could "
            "not go on), a centre at a singular configuration of its own, or det J of a "
            "non-square J")}
    return out


def csv_beside(path: str | Any) -> str:
    """Return the CSV that :func:`write_plans` writes beside the YAML ``path``.

    Parameters
    ----------
    path : str or path-like
        The plans' YAML file.

    Returns
    -------
    str
        The CSV file beside it, the same stem.

    Examples
    --------
    >>> csv_beside("out/plan.yaml")
    'out/plan.csv'
    """
    from pathlib import Path

    return str(Path(path).with_suffix(".csv"))


def write_plans(plans: Sequence[Plan], path: str | Any, *, overwrite: bool = False) -> list[str]:
    """Write plans as YAML and CSV, each atomically; both paths are checked first.

    The YAML at ``path`` holds summaries and samples; the CSV beside it, of the same stem, one row
    per method and sample.

    Parameters
    ----------
    plans : sequence of Plan
        Plans on one path.
    path : str or path-like
        The YAML file.
    overwrite : bool
        Whether to replace existing files.

    Returns
    -------
    list of str
        The files written.

    Raises
    ------
    OutputPathError
        If either file cannot be written (nothing is written then).

    Examples
    --------
    >>> import icrgraph, numpy as np, pathlib, tempfile
    >>> from icrgraph.analysis import PlatformPath
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> plan = plan_path(robot, path, method="fixed")
    >>> [pathlib.Path(f).name for f in write_plans([plan], folder / "p.yaml")]
    ['p.yaml', 'p.csv']
    """
    import yaml

    from icrgraph._files import check_outputs, write_atomic

    target = str(path)
    csv_path = csv_beside(target)
    check_outputs([target, csv_path], overwrite=overwrite, suffixes=[(".yaml", ".yml"),
                                                                      (".csv",)])
    data = plans_to_dict(plans)
    columns: list[str] = ["method"]
    rows = []
    for plan in plans:
        for row in plan.rows():
            rows.append({"method": plan.method, **row})
            for key in row:
                if key not in columns:
                    columns.append(key)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else
                             (repr(v) if isinstance(v, float) else v))
                         for k, v in row.items()})
    write_atomic(target, yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
    write_atomic(csv_path, buffer.getvalue())
    return [target, csv_path]
