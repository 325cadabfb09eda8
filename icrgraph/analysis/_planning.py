"""Planning the redundancy along a platform path, and paths between two poses.

With the ICR clearance: the paper's future work, "geometric planners of singularity-free paths".

The *clearance* of a configuration is a measure of the registry that vanishes at every
singularity (default :data:`~icrgraph.measures.DEFAULT_MEASURE`, the projective spread of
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
    sample, ranking plans one criterion after another: the smallest clearance along the
    whole path (a bottleneck path; by default of both kinds, the ICR measure and the legs'
    distance to their inverse singularities), then the smallest distance along the
    self-motion to a singularity, then each sample's worst clearance within a margin of
    its redundancy, then its total less a price of the travel; then refined on a finer grid in a
    tube around the result, ranked the same way.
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

import itertools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.analysis._bottleneck import (
    GridMoves,
    Programme,
    TableMoves,
    robust_clearance,
    sign_distance,
)
from icrgraph.analysis._controllers import CONTROLLERS, describe_rate, plan_local, sign_at
from icrgraph.analysis._grids import Grid, redundancy_grid, solve_grid
from icrgraph.analysis._insert import insert_samples
from icrgraph.analysis._margins import margin_reach
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._plans import (
    MAX_CONFIGURATIONS,
    Plan,
    Request,
)
from icrgraph.analysis._scores import JACOBIAN, scores_and_legs, scores_of
from icrgraph.errors import IcrGraphError, NoPlanError, NoRedundancyError, UnreachableError
from icrgraph.geometry import wrap
from icrgraph.kinematics._state import State
from icrgraph.measures import DEFAULT_MEASURE
from icrgraph.measures import measure as lookup
from icrgraph.robot._robot import Robot

__all__ = ["GLOBAL", "PLANNERS", "compare", "plan_path"]

Progress = Callable[[int, int, str], None]

#: The global planners (dynamic programming over a redundancy grid at every sample), by name,
#: with the index each maximises (None: the request's clearance measure).
GLOBAL: dict[str, str | None] = {"dp": None, "jacobian": JACOBIAN}
#: The price of moving the redundancy by the whole rate limit, in the global planners' last
#: criterion, as a fraction of the largest clearance value there is.
TRAVEL_PRICE = 0.5
#: The planners :func:`plan_path` offers, by name: the local step rules, then the global.
PLANNERS = (*CONTROLLERS, *GLOBAL)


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


def place_start(robot: Robot, path: PlatformPath, start: State | None) -> State:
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
              measure: str = DEFAULT_MEASURE, rate: npt.ArrayLike | None = None,
              per_second: bool = False, grid: int | Sequence[int] | None = None,
              refine: int = 8, lam: float = 2.0, start: State | None = None,
              begin: str = "arc", inverse_clearance: float | None = None,
              margin: npt.ArrayLike | None = None, kinds: str = "both",
              progress: Progress | None = None) -> Plan:
    """Plan the redundant parameters along a platform path.

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot, at the configuration to start from.
    path : PlatformPath
        The platform poses.
    method : str
        One of :data:`PLANNERS` (see the module's description).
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
    margin : float or array_like, optional
        For dp and jacobian, the error of each redundant parameter the plan should stand
        (radians or lengths; default a quarter of the rate limit). Among the plans of the
        largest smallest clearance and, then, the largest distance along the self-motion to
        the nearest singularity (ranked up to 10°, or 10% of the size), the plan keeps the
        largest smallest value of each sample's worst clearance within that error of its
        redundancy (0 where a singularity, or the end of an actuator's range, lies within
        it), so that it keeps to broad clear regions rather than narrow peaks beside a
        singularity; among those, the largest total of it less a price of the redundancy
        travel (:data:`TRAVEL_PRICE`). 0: each sample's own clearance.
    kinds : {"both", "forward"}
        What the clearance dp maximises sees. ``"both"`` (the default): the smaller of the
        forward kind (the measure) and the inverse kind (the nearest leg's distance to its
        inverse singularity, over the scale of the robot's unit frame, the length the measure
        is scaled by), so that the plan keeps its legs long as well as its centres apart;
        ``"forward"``: the measure alone. The clearance asked (``clearance``) is the measure's
        either way, and both kinds are reported per sample.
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
    if method not in PLANNERS:
        raise IcrGraphError(f"unknown method {method!r}; the methods are {', '.join(PLANNERS)}")
    if kinds not in ("both", "forward"):
        raise IcrGraphError(f"kinds is 'both' or 'forward', not {kinds!r}")
    if begin not in ("arc", "current", "free"):
        raise IcrGraphError(f"begin is 'arc', 'current' or 'free', not {begin!r}")
    lookup(measure)
    if not robot.redundant:
        raise NoRedundancyError(robot.no_redundancy())
    if method != "jacobian":   # the others plan on (fixed: report) the ICR clearance
        robot.require_centres(f"the {method} method plans on its {measure} clearance")
    if not math.isfinite(clearance):
        raise IcrGraphError(f"the clearance must be a finite number; got {clearance}")
    if not (math.isfinite(lam) and lam > 1):
        raise IcrGraphError(f"λ must be a finite number greater than 1 (the moving centre goes "
                            f"to S + λ d, away from the fixed one); got {lam}")
    check_inverse(robot, inverse_clearance)
    rates = _rates(robot, path, rate, per_second)
    # A plan is a long computation of small batches: the compiled kernels, where they pay
    robot.prepare(len(path) * (360 if grid is None else int(np.prod(grid)))
                  if method in GLOBAL else len(path))
    if method == "lambda":   # a Newton iteration of about ten evaluations a sample
        from icrgraph.backend._launch import prepare

        prepare([robot.lambda_kernel], 10 * len(path))
    first = place_start(robot, path, start)
    request = Request(robot=robot, path=path, measure=measure, clearance=float(clearance),
                      rate=rates, inverse_clearance=inverse_clearance)
    if method in GLOBAL:
        margins = _margins(robot, rates, margin)
        legs = kinds == "both" and GLOBAL[method] is None and any(
            leg.geometric for leg in robot.legs)
        return _plan_dp(first, rates, method, grid, refine, begin, progress, request, margins,
                        legs)
    rule = CONTROLLERS[method](first, rates, request, lam)
    return plan_local(first, rates, rule, progress, request)


def _margins(robot: Robot, rates: Array, margin: npt.ArrayLike | None) -> Array:
    """Return the error of each redundant parameter a global plan stands (default rate / 4)."""
    if margin is None:
        return np.asarray(rates.min(axis=0) / 4, dtype=np.float64)
    try:
        out = np.broadcast_to(np.asarray(margin, dtype=np.float64),
                              (len(robot.redundant),)).copy()
    except (TypeError, ValueError):
        out = np.array([np.nan])
    if out.shape != (len(robot.redundant),) or not np.isfinite(out).all() or (out < 0).any():
        raise IcrGraphError(f"the margin must be one finite value of 0 or more, or one per "
                            f"redundant parameter ({len(robot.redundant)}); got {margin}")
    return out


def check_inverse(robot: Robot, inverse_clearance: float | None) -> None:
    """Check that an inverse clearance is a finite length and a leg has a geometric distance."""
    if inverse_clearance is None:
        return

    if not math.isfinite(inverse_clearance) or inverse_clearance < 0:
        raise IcrGraphError("the inverse clearance must be a finite length of 0 or more; got "
                            f"{inverse_clearance}")
    if not any(leg.geometric for leg in robot.legs):
        raise IcrGraphError(
            f"no leg of {robot.mechanism.name} has a geometric distance to its "
            "inverse-kinematic singularity (docs/kinematics.md), so an inverse clearance "
            "cannot be kept: leave it out")












def _plan_dp(first: State, rates: Array, method: str, counts: Any, refine: int,
             begin: str, progress: Progress | None, request: Request, margins: Array,
             legs: bool = False) -> Plan:
    robot, path = request.robot, request.path
    criterion = GLOBAL[method] or request.measure
    # the planner on the clearance keeps it; the one on another index only ranks by it
    required = request.clearance if GLOBAL[method] is None else -math.inf
    params = robot.redundant
    K = len(path)
    grid = redundancy_grid(robot, first, rates[0],
                           None if counts is None else np.atleast_1d(counts))
    n = len(grid.values)
    if K * n > MAX_CONFIGURATIONS:
        raise IcrGraphError(f"{K} samples × {n} grid nodes is more than "
                            f"{MAX_CONFIGURATIONS:,} configurations: use fewer samples or a "
                            "coarser grid")
    z, platform = _solve_samples(robot, grid, first, path, method, progress)
    unknowns = first.z.shape[0]
    flat = State(z.reshape(K * n, unknowns), platform.reshape(K * n, 3))
    shape = (K, *grid.shape)
    inverse = request.inverse_clearance
    values, signs, forward = (a.reshape(shape) for a in scores_and_legs(
        robot, flat, criterion, inverse, legs=legs))
    _every_sample_has_a_node(robot, path, grid, values, criterion, inverse)
    windows = np.floor(rates / grid.steps[None] + 1e-9).astype(int)
    here = robot.positions.values(first, params)
    home = tuple(int(np.argmin(np.abs(wrap(a - v) if p.angular else a - v)))
                 for a, v, p in zip(grid.axes, here, params, strict=True))
    start_node = home if begin == "current" else None
    if begin == "arc":   # only the singularity-free region of the first grid that holds it
        region = _region(grid, signs[0], values[0], int(np.ravel_multi_index(home, grid.shape)))
        values[0] = np.where(region.reshape(grid.shape), values[0], -np.inf)
    usable = np.isfinite(values) & (signs != 0)
    if start_node is not None:
        only = np.zeros(grid.shape, dtype=bool)
        only[start_node] = True
        usable[0] &= only
    kinds = np.where(usable, signs, 0.0)
    moves = GridMoves(kinds, windows, wrap=grid.wrap, cost=grid.steps / rates.max(axis=0))
    asked = np.floor(margins / grid.steps + 0.5).astype(int)
    # the distance is ranked up to the reach a plan's margins are measured to: beyond it,
    # being farther from a singularity does not outrank the clearance
    reach = float(np.min(margin_reach(robot) / grid.steps))
    distance = np.minimum(sign_distance(kinds, usable, wrap=grid.wrap), reach)
    picks, ranked = _rank(Programme(moves, usable), values, forward, distance, required, asked,
                          lambda m: robust_clearance(values, kinds, m.tolist(), wrap=grid.wrap),
                          legs)
    value = ranked["value"]
    notes = [grid.describe(), f"rate limit per step: {describe_rate(params, rates)} "
             f"(up to {windows.min(axis=0).tolist()} grid step(s))",
             {"arc": "redundancy at the first sample: free within the singularity-free region "
                     "that holds the start configuration",
              "current": "redundancy at the first sample as in the start configuration",
              "free": "redundancy free at the first sample (any working mode)"}[begin]]
    if not picks:
        raise NoPlanError(
            f"no singularity-free plan of {robot.mechanism.name} along the path at this "
            f"resolution ({grid.describe()}; {K} samples): every redundancy trajectory "
            "within the rate limit is cut by a singularity or leaves the actuator ranges"
            + ("" if inverse is None else
               f" or comes nearer than {inverse:g} to a leg's inverse-kinematic singularity")
            + "; relax the rate limit, refine the grid, or change the path")
    scale = robot.jacobians.mechanism_frame[2]
    ranked_by = f"min({criterion}, nearest leg / {scale:.6g})" if legs else criterion
    notes.append(_ranking_note(params, ranked_by, criterion if legs else None, margins,
                               asked * grid.steps, ranked["distance"] * grid.steps,
                               reach * grid.steps))
    index = np.array(picks)
    chosen = State(z[np.arange(K), index], platform[np.arange(K), index])
    if refine > 0:
        chosen, better = _refine_tube(robot, chosen, grid, rates, criterion, refine,
                                      start_node is not None, begin == "arc" and
                                      sign_at(robot, first), inverse, required, legs,
                                      margins, distance.reshape(K, -1)[np.arange(K), index])
        if better:
            notes.append(f"refined in a tube of ±1 grid step at "
                         f"{2 * _levels(refine, len(params)) + 1} values per parameter, "
                         "ranked the same way")
    plan = Plan(states=chosen, method=method, notes=tuple(notes), criterion=ranked_by,
                meta={"grid_value": value, "grid": grid.describe(),
                      "kinds": "both" if legs else "forward"}, **request.fields())
    plan = insert_samples(plan, lambda states: scores_of(robot, states, criterion, inverse,
                                                         legs=legs))
    final, final_signs = scores_of(robot, plan.states, criterion, inverse)
    final = np.where((final_signs != 0) & ~np.isnan(final), final, -np.inf)
    if float(final.min()) < required:
        _too_little(robot, criterion, required, inverse, float(final.min()),
                    (int(np.argmin(final)), value), f"({grid.describe()}; {K} samples)",
                    plan.path)
    return plan


def _too_little(robot: Robot, criterion: str, required: float, inverse: float | None,
                best: float, worst: tuple[int, float], resolution: str,
                path: PlatformPath) -> None:
    """Raise the error of a plan whose clearance stays below the one asked.

    ``worst``: the sample where it is lowest, and the grid's best smallest value.
    """
    pose = path.poses[worst[0]]
    where = (f" (the grid's {worst[1]:.6g}), lowest at sample {worst[0]} (pose "
             f"{pose[0]:.6g}, {pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg)")
    raise NoPlanError(
        f"no plan of {robot.mechanism.name} keeps the clearance ({criterion}) at or above "
        f"{required:g} along the path"
        + ("" if inverse is None else
           f" with its legs {inverse:g} from their inverse-kinematic singularities")
        + f": the best reaches {best:.6g}{where}, at this resolution {resolution}; ask for "
        "less clearance, relax the rate limit, refine the grid, or change the path")


def _every_sample_has_a_node(robot: Robot, path: PlatformPath, grid: Grid, values: Array,
                             criterion: str, inverse: float | None) -> None:
    """Raise where a sample has no grid node to use, saying why: the legs, or the workspace."""
    K = len(path)
    empty = np.flatnonzero(~np.isfinite(values.reshape(K, -1)).any(axis=1))
    if not empty.size:
        return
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


def _solve_samples(robot: Robot, grid: Grid, first: State, path: PlatformPath, method: str,
                   progress: Progress | None) -> tuple[Array, Array]:
    """Solve every grid node at every sample by continuation from the sample before.

    The unknowns ``(K, n, unknowns)`` and the held body's poses ``(K, n, 3)``.
    """
    K, n = len(path), len(grid.values)
    z = np.full((K, n, first.z.shape[0]), np.nan)
    platform = np.zeros((K, n, 3))
    states = solve_grid(robot, grid, first, None, None)
    for k in range(K):
        if k:
            states = solve_grid(robot, grid, first, path.poses[k], states)
        if not np.isfinite(states.z).any():
            pose = path.poses[k]
            raise UnreachableError(
                f"the path leaves the workspace at sample {k} (pose {pose[0]:.6g}, "
                f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): no value of the "
                f"redundancy on the grid assembles there ({grid.describe()})")
        z[k], platform[k] = states.z, states.platform
        if progress is not None and (k % 25 == 0 or k == K - 1):
            progress(k + 1, K, f"{method}: configurations")
    return z, platform


def _rank(programme: Programme, values: Array, forward: Array, distance: Array,
          required: float, asked: Array, robust_of: Callable[[Array], Array],
          both: bool = False) -> tuple[list[int], dict[str, Any]]:
    """Rank the plans of a programme one criterion after another; return the best and its values.

    0. The clearance asked, of the forward kind (``forward``): kept at every sample (where
       no plan keeps it, the best there is, for a finer search to reach it or the error to
       say so).
    1. The clearance ranked by (``values``): its smallest value along the plan, the largest
       there is; where it is of both kinds, then the forward kind's, which the inverse kind
       may have decided at another sample.
    2. The distance along the self-motion to the nearest singularity (``distance``): its
       smallest value along the plan.
    3. Each candidate's worst clearance within an error of ``asked`` steps of its redundancy
       (``robust_of(asked)``; 0 where a singularity or a range's end lies within it): its
       smallest value along the plan.
    4. Among what is left, the largest total of that worst clearance less a price of the
       redundancy travel (:data:`TRAVEL_PRICE` of its largest value per rate limit moved):
       the bottleneck is decided at one sample, and the total keeps the others in broad
       clear regions too, where that is worth the move.
    """
    if math.isfinite(required):
        best = programme.bottleneck(forward)
        if not math.isfinite(best):
            return [], {"value": best}
        # on a coarse grid the clearance asked may lie between its nodes: the best there is
        programme.keep(forward >= min(best, required))
    value = programme.bottleneck(values)
    if not math.isfinite(value):
        return [], {"value": value}
    programme.keep(values >= value)
    if both:   # then the forward kind's own smallest value
        programme.keep(forward >= programme.bottleneck(forward))
    far = programme.bottleneck(distance)
    programme.keep(distance >= far)
    robust = robust_of(asked)
    programme.keep(robust >= programme.bottleneck(robust))
    # the bottleneck is decided at one sample: at the others, the total, less a price of
    # travel (a move by the whole rate limit is worth TRAVEL_PRICE of the best value)
    gain = np.maximum(robust, 0.0)
    top = float(np.max(gain, initial=0.0))
    picks = programme.best(gain, TRAVEL_PRICE * top)
    return picks, {"value": value, "distance": far}


def _ranking_note(params: Sequence[Any], ranked_by: str, forward: str | None, margins: Array,
                  window: Array, distance: Array, reach: Array) -> str:
    """Say how the candidates were ranked, in the order :func:`_rank` ranks them."""
    def said(values: Array) -> str:
        return describe_rate(list(params), np.broadcast_to(values, (1, len(params))))

    far = float(np.min(distance))
    near = (f"up to {said(reach)}" if far >= float(np.min(reach)) - 1e-12 else
            f"at least {said(np.full(len(params), far))} on the grid")
    own = "" if forward is None else f", then {forward}'s own"
    rounded = "" if np.allclose(window, margins) else f", to the grid's step: {said(window)}"
    worst = (f"its worst value within the margin {said(margins)} of the redundancy"
             f"{rounded} (0 where a singularity or a range's end lies within it)"
             if (window > 0).any() else "its value")
    return (f"ranked by {ranked_by}: its smallest value along the path{own}, then the distance "
            f"along the self-motion to the nearest singularity ({near}), then {worst}, its "
            f"smallest along the path, then its total less {TRAVEL_PRICE:g} of its largest "
            "value per rate limit of redundancy travel")


def _levels(refine: int, r: int) -> int:
    """Tube levels each side per parameter: ``refine`` for one parameter, fewer for several.

    The tube has (2 levels + 1)^r candidates a sample.
    """
    return refine if r == 1 else max(1, min(refine, 2 if r == 2 else 1))


def _region(grid: Grid, sign: Array, value: Array, home: int) -> Array:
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




def _refine_tube(robot: Robot, chosen: State, grid: Grid, rates: Array, criterion: str,
                 refine: int, fixed_start: bool, start_sign: float = 0.0,
                 inverse: float | None = None, required: float = -math.inf,
                 legs: bool = False, margins: Array | None = None,
                 coarse: Array | None = None
                 ) -> tuple[State, bool]:
    """Run the programme again on a finer lattice within one grid step of the plan.

    The same ranking (:func:`_rank`) with the same rate limits, among candidates that hold
    the plan, so it is never worse by the first criterion. The lattice reaches one grid step
    beyond the candidates, so that a singularity within it is placed to the finer step;
    beyond it, the distance is bounded by the grid's (``coarse``, per sample, in grid steps).
    """
    positions = robot.positions
    params = robot.redundant
    K, r = len(chosen), len(params)
    base = positions.values(chosen, params)
    levels = _levels(refine, r)
    ticks = np.arange(-2 * levels, 2 * levels + 1)
    lattice = np.array(list(itertools.product(*[ticks] * r)), dtype=float).reshape(-1, r)
    inner = np.flatnonzero((np.abs(lattice) <= levels).all(axis=1))
    offsets = lattice * (grid.steps / levels)[None]
    L = len(offsets)
    targets = (base[:, None, :] + offsets[None]).reshape(K * L, r)
    starts = State(np.repeat(chosen.z, L, axis=0), np.repeat(chosen.platform, L, axis=0))
    moved, ok = positions.solve_batch(targets, start=starts, max_step=math.radians(1))
    moved.z[~ok] = np.nan
    values, signs, forward = (a.reshape(K, L) for a in scores_and_legs(
        robot, moved, criterion, inverse, legs=legs))
    usable = np.isfinite(values) & (signs != 0)
    kinds = np.where(usable, signs, 0.0)
    shape = (K, *([len(ticks)] * r))
    found = sign_distance(kinds.reshape(shape), usable.reshape(shape)).reshape(K, L)
    if coarse is None:
        coarse = np.full(K, np.inf)
    # beyond the lattice: at least its edge, and at least the grid's distance less the move
    edge = (2 * levels - np.abs(lattice)).min(axis=1) + 0.5
    bound = np.maximum(edge[None], (np.asarray(coarse)[:, None] - 0.5) * levels
                       - np.abs(lattice).max(axis=1)[None])
    distance = np.minimum(np.where(np.isinf(found), bound, found),
                          float(np.min(margin_reach(robot) / (grid.steps / levels))))
    margins = np.zeros(r) if margins is None else margins
    asked = np.floor(margins / (grid.steps / levels) + 0.5).astype(int)

    whole_values, whole_kinds = values.reshape(shape), kinds.reshape(shape)

    def robust_of(steps: Array) -> Array:
        out = robust_clearance(whole_values, whole_kinds, steps.tolist())
        return out.reshape(K, L)[:, inner]

    # the candidates: within one grid step of the plan
    values, signs, usable, distance, forward = (
        a[:, inner] for a in (values, signs, usable, distance, forward))
    cand = targets.reshape(K, L, r)[:, inner]
    M = len(inner)
    angular = np.array([p.angular for p in params])
    centre = int(np.argmin(np.abs(lattice[inner]).sum(axis=1)))
    if fixed_start:
        usable[0] = False
        usable[0, centre] = True
    elif start_sign:   # the first sample stays in the start's region (within a grid step)
        usable[0] &= signs[0] == start_sign
    scale = rates.max(axis=0)

    def gaps(k: int) -> Array:
        gap = cand[k + 1][:, None, :] - cand[k][None, :, :]
        return np.where(angular, wrap(gap), gap)

    tables: dict[int, Array] = {}   # each step's table, made once for every criterion

    def allowed(k: int) -> Array:
        if k not in tables:
            inside = (np.abs(gaps(k)) <= rates[k][None, None, :] * (1 + 1e-12)).all(axis=-1)
            tables[k] = inside & (signs[k + 1][:, None] == signs[k][None, :])
        return tables[k]

    def travel(k: int) -> Array:
        return np.asarray((np.abs(gaps(k)) / scale).sum(axis=-1), dtype=np.float64)

    programme = Programme(TableMoves(allowed, travel, K, M), usable)
    picks, _ = _rank(programme, values, forward, distance, required, asked, robust_of, legs)
    if not picks or all(p == centre for p in picks):
        return chosen, False
    rows = (np.arange(K) * L + inner[np.array(picks)])
    return State(moved.z[rows], moved.platform[rows]), True


def compare(robot: Robot, path: PlatformPath, *, methods: Sequence[str] = PLANNERS,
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
        Methods of :data:`PLANNERS`, in the order wanted.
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


