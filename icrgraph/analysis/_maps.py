"""Maps and curves of a robot's distance to singularity.

Computed through its one pipeline (:meth:`~icrgraph.robot.Robot.evaluate`), for
:mod:`icrgraph.plots` to draw.

:func:`singularity_map` gives a measure over a grid of platform positions, at one
orientation or the worst over several, with the redundancy as in the file or chosen for the
largest value at each point. :func:`self_motion_curve` gives a measure and 1/cond(J) along
the self-motion.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from icrgraph._report import progress
from icrgraph._types import Array
from icrgraph.errors import IcrGraphError, TooLargeError
from icrgraph.kinematics._parameters import Parameter
from icrgraph.measures import DEFAULT_MEASURE, LENGTH_MEASURE
from icrgraph.measures import measure as lookup
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._results import Evaluation
from icrgraph.robot._robot import Robot

__all__ = ["MAX_GRID_POINTS", "SelfMotionCurve", "SingularityMap", "self_motion_curve",
           "singularity_map"]


# Grid points times orientations times samples of the redundancy: past this, refuse.
MAX_GRID_POINTS = 50_000_000


def _robot(robot: Robot | Mechanism) -> Robot:
    return robot if isinstance(robot, Robot) else Robot.of(robot)


@dataclass(frozen=True)
class SingularityMap:
    """A measure over a grid of platform positions.

    At one orientation, or the worst over several.

    Attributes
    ----------
    xs, ys : ndarray
        The grid's coordinates.
    values : ndarray, shape (ny, nx)
        The measure; NaN where the platform cannot be placed (or an actuator leaves its
        range) at some orientation.
    measure : str
        Its name in :data:`~icrgraph.measures.REGISTRY`.
    mode : str
        ``"fixed"`` (redundant parameters as in the file) or ``"maximize"`` (the best of
        several values of them at every point).
    orientations : tuple of float
        Platform orientations, radians.
    robot : Robot
        The robot mapped.

    Examples
    --------
    >>> import icrgraph
    >>> found = singularity_map(icrgraph.load("3rpr"), grid=6)
    >>> found.values.shape, found.measure, found.kind
    ((6, 6), 'projective', 'direct')
    """

    xs: Array
    ys: Array
    values: Array
    measure: str
    mode: str
    orientations: tuple[float, ...]
    robot: Robot
    #: ``"direct"`` (the measure), ``"inverse"`` (the nearest leg's distance to its
    #: inverse-kinematic singularity) or ``"both"`` (the smaller of the two, in lengths)
    kind: str = "direct"

    @property
    def mechanism(self) -> Mechanism:
        """The robot's mechanism."""
        return self.robot.mechanism

    @property
    def orientation(self) -> float:
        """The first orientation, radians."""
        return self.orientations[0]


def _choices(robot: Robot, mode: str, samples: int) -> Array:
    """Return the values of the redundant parameters tried at each grid point, the file's first."""
    current = robot.positions.values(robot.initial, robot.redundant)
    if mode == "fixed" or not robot.redundant:
        return current[None]
    if len(robot.redundant) == 1 and robot.redundant[0].angular:
        steps = np.arange(1, samples // 2 + 1) * (2 * np.pi / samples)
        # Alternating +, -, +, -, ... so that sample i continues from sample i - 2.
        offsets = np.ravel(np.column_stack([steps, -steps]))[: samples - 1]
        return (current[0] + np.concatenate([[0.0], offsets]))[:, None]
    rng = np.random.default_rng(0)
    half = np.array([np.pi if p.angular else 0.3 * robot.mechanism.size
                     for p in robot.redundant])
    choices = current + rng.uniform(-1, 1, (samples, len(current))) * half
    choices[0] = current
    return choices


def singularity_map(
    robot: Robot | Mechanism,
    *,
    grid: int = 100,
    orientation: float | Sequence[float] | None = None,
    bounds: tuple[float, float, float, float] | None = None,
    mode: Literal["fixed", "maximize"] = "fixed",
    measure: str | None = None,
    samples: int = 24,
    chunk: int = 20000,
    degrees: bool = False,
    kind: Literal["direct", "inverse", "both"] = "direct",
) -> SingularityMap:
    """Map a measure over platform positions (its pins' centroid), in batches.

    Each grid point is reached from the file's configuration along a straight path of the
    platform (the assembly branch continuous with it). Given several orientations, the value
    at a point is the smallest over them (the distance to singularity the robot keeps
    whatever the orientation in that range), and a point is reachable only if it is at
    every one.

    Parameters
    ----------
    robot : Robot or Mechanism
        The robot.
    grid : int
        Points along each side (at least 2).
    orientation : float or sequence of float, optional
        Platform orientation(s) (default: as in the file).
    bounds : (xmin, xmax, ymin, ymax), optional
        The grid's extent (default: the joints' box with room around it).
    mode : {"fixed", "maximize"}
        Redundant parameters as in the file, or the best of ``samples`` values of them at
        each point (evenly over a turn for one angle, at random over their box otherwise).
    measure : str, optional
        A measure of :data:`~icrgraph.measures.REGISTRY` (default
        :data:`~icrgraph.measures.DEFAULT_MEASURE`; with ``kind="both"``, ``"distance"``, as
        the legs' distances it is compared with are lengths).
    samples : int
        Values of the redundancy tried per point with ``mode="maximize"``.
    chunk : int
        Grid points solved at once.
    degrees : bool
        Whether ``orientation`` is in degrees.
    kind : {"direct", "inverse", "both"}
        Map the measure (singularities of the direct kind), the nearest leg's distance to
        its inverse-kinematic singularity (:func:`~icrgraph.kinematics.leg_distances`), or the
        smaller of the two (the measure must then be a length, such as ``distance``).

    Returns
    -------
    SingularityMap
        The grid and its values.

    Raises
    ------
    IcrGraphError
        If the grid has fewer than 2 points a side or the mode is unknown.
    TooLargeError
        If the work would exceed :data:`MAX_GRID_POINTS` evaluations.
    UnknownNameError
        If the measure is unknown.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> found = singularity_map(icrgraph.load("3rpr"), grid=12)
    >>> found.values.shape, bool(np.nanmin(found.values) >= 0)
    ((12, 12), True)
    """
    robot = _robot(robot)
    if measure is None:   # the recommended one; "both" compares lengths: the distance
        measure = LENGTH_MEASURE if kind == "both" else DEFAULT_MEASURE
    lookup(measure)
    if not isinstance(grid, int | np.integer) or grid < 2:
        raise IcrGraphError(f"the grid needs at least 2 points a side; got {grid}")
    if mode not in ("fixed", "maximize"):
        raise IcrGraphError(f"mode must be 'fixed' or 'maximize', not {mode!r}")
    if kind not in ("direct", "inverse", "both"):
        raise IcrGraphError(f"the kind must be 'direct', 'inverse' or 'both', not {kind!r}")
    if kind != "inverse":   # the inverse kind is the legs' distances: no centre needed
        robot.require_centres(f"there is no {measure} to map (--type inverse maps the legs)")
    if kind == "both" and lookup(measure).power(robot.groups) != 1:
        raise IcrGraphError(f"--type both compares the measure with the legs' distances, "
                            f"in lengths: {measure!r} is not a length; use --measure distance "
                            "(or spread, projective_spread)")
    positions = robot.positions
    pose0 = positions.platform_pose(robot.initial)
    angles = (float(pose0[2]),) if orientation is None else tuple(
        float(a) for a in np.atleast_1d(np.asarray(orientation, dtype=np.float64)))
    if degrees and orientation is not None:
        angles = tuple(math.radians(a) for a in angles)
    choices = _choices(robot, mode, samples)
    work = grid * grid * len(angles) * len(choices)
    if work > MAX_GRID_POINTS:
        raise TooLargeError(
            f"a {grid} x {grid} grid at {len(angles)} orientation(s) with {len(choices)} "
            f"value(s) of the redundancy is {work:,} evaluations, more than the limit of "
            f"{MAX_GRID_POINTS:,}: use a smaller grid, fewer orientations or fewer samples")
    if bounds is None:   # the joints' box, with room around it for the platform to go
        lo, hi = robot.mechanism.points.min(axis=0), robot.mechanism.points.max(axis=0)
        pad = 0.3 * robot.mechanism.size
        bounds = (lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad)
    xs = np.linspace(bounds[0], bounds[1], grid)
    ys = np.linspace(bounds[2], bounds[3], grid)
    gx, gy = np.meshgrid(xs, ys)
    incremental = len(robot.redundant) == 1 and robot.redundant[0].angular
    blocks = range(0, gx.size, chunk)
    total, done = len(angles) * len(blocks) * len(choices), 0
    maximized = mode == "maximize" and bool(robot.redundant)

    def mapped(result: Any) -> Array:
        """Return the value mapped at each configuration of an evaluation."""
        if kind == "direct":
            return result.values[measure]
        with warnings.catch_warnings():   # a row of NaN (not placed) stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            inverse = np.nanmin(robot.leg_distances(result.points, result.axes), axis=-1)
        inverse = np.where(result.valid, inverse, np.nan)
        return inverse if kind == "inverse" else np.fmin(result.values[measure], inverse)

    def best_at(phi: float) -> Array:
        nonlocal done
        poses = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, phi)])
        best = np.full(len(poses), -np.inf)
        for start in blocks:
            block = poses[start:start + chunk]
            # The platform moves with the redundancy as in the file, then the redundancy
            # moves with the platform where it is: a path that keeps to the file's branch.
            placed = robot.evaluate(block, measures=[measure])
            previous: dict[int | None, Evaluation] = {}
            for index, choice in enumerate(choices):
                result = placed
                if maximized:
                    # One angle: walk outwards from the file's value, each sample from the
                    # last one on its side, so every step of the continuation is short.
                    # Two back on the same side: the prediction of the next (see
                    # PositionModel.solve_batch).
                    side = index - 2 if incremental and index >= 2 else None
                    begin = previous.get(side, placed)
                    before = previous.get(side - 2) if side is not None and side >= 1 else None
                    result = robot.evaluate(redundant=np.broadcast_to(choice, (len(block),
                                                                               len(choice))),
                                            start=begin.states, measures=[measure],
                                            previous=None if before is None else before.states)
                    previous[index] = result
                value = mapped(result)
                found = np.where(np.isfinite(value), value, -np.inf)
                best[start:start + len(block)] = np.maximum(best[start:start + len(block)],
                                                            found)
                done += 1
                progress(done, total, f"map of {robot.mechanism.name}")
        return np.where(np.isfinite(best), best, np.nan)

    # The worst over the orientations; NaN (unreachable at one of them) wins.
    worst = np.minimum.reduce([best_at(phi) for phi in angles])
    values = np.where(np.isfinite(worst), worst, np.nan).reshape(gy.shape)
    return SingularityMap(xs, ys, values, measure, "maximize" if maximized else "fixed",
                          angles, robot, kind)


@dataclass(frozen=True)
class SelfMotionCurve:
    """A measure and 1/cond(J) along the self-motion of a robot.

    Along its first redundant parameter.

    Attributes
    ----------
    parameter : Parameter
        The redundant parameter swept.
    values : ndarray, shape (K,)
        Its values (radians for an angle).
    measure : str
        The measure's name.
    measured : ndarray, shape (K,)
        The measure (NaN where undefined).
    rcn : ndarray, shape (K,)
        1/cond(J).
    in_range : ndarray of bool, shape (K,)
        Whether every actuator is in range.
    start : int
        The index of the starting configuration.
    robot : Robot
        The robot.

    Examples
    --------
    >>> import icrgraph
    >>> curve = self_motion_curve(icrgraph.load("baron2018-rpr"))
    >>> curve.parameter.name
    'P3'
    """

    parameter: Parameter
    values: Array
    measure: str
    measured: Array
    rcn: Array
    in_range: npt.NDArray[np.bool_]
    start: int
    robot: Robot


def self_motion_curve(robot: Robot | Mechanism, *, measure: str = DEFAULT_MEASURE,
                      jacobian_length: float = 1.0) -> SelfMotionCurve:
    """Trace a measure and 1/cond(J) along the self-motion (the first redundant parameter).

    Parameters
    ----------
    robot : Robot or Mechanism
        A kinematically redundant robot.
    measure : str, optional
        A measure of :data:`~icrgraph.measures.REGISTRY` (default
        :data:`~icrgraph.measures.DEFAULT_MEASURE`; with ``kind="both"``, ``"distance"``, as
        the legs' distances it is compared with are lengths).
    jacobian_length : float
        The characteristic length of the Jacobian's angular entries.

    Returns
    -------
    SelfMotionCurve
        The curve.

    Raises
    ------
    NoRedundancyError
        If the robot has no self-motion.

    Examples
    --------
    >>> import icrgraph
    >>> curve = self_motion_curve(icrgraph.load("baron2018-rpr"))
    >>> curve.parameter.name, len(curve.values) > 100
    ('P3', True)
    """
    robot = _robot(robot)
    lookup(measure)
    sweep = robot.self_motion()
    # Actuator ranges are shown on the curve, not applied: measure every sample.
    points, axes = robot.positions.points(sweep.states), robot.positions.axes(sweep.states)
    measured = robot.measure(points, axes, measures=[measure]).values[measure]
    rcn = robot.jacobian(sweep.states, length=jacobian_length).reciprocal_condition
    return SelfMotionCurve(sweep.parameter, sweep.values, measure, measured, rcn,
                           sweep.in_range, sweep.start, robot)
