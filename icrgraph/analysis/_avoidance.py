"""A robot's reconfiguration through its redundancy, away from singularity (:func:`avoid`).

:func:`avoid` moves the redundant parameter(s), the platform pose held fixed, either to push
the chosen moving centre to ``R* = S + λ d`` (the paper's method, generalised) or to maximise a
measure over the reachable range, and measures before and after with
:func:`~icrgraph.analysis.analyze` in the robot's one frame.

The fixed and the moving centre are named, everywhere, by the links their sub-mechanism
removes (``fixed=[5], move=[4]`` for the paper's S and R).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.analysis._analysis import Analysis, analyze, as_robot, edge_value
from icrgraph.errors import IcrGraphError, NoRedundancyError, UnreachableError
from icrgraph.kinematics._state import State
from icrgraph.measures import DEFAULT_MEASURE, REGISTRY, measure
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._results import Arc, SelfMotion
from icrgraph.robot._robot import Robot

__all__ = ["Reconfiguration", "avoid", "lambda_step"]


# -- reconfiguration ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Reconfiguration:
    """The result of :func:`avoid`.

    The analyses before and after, in one frame, and the new configuration as a mechanism.

    Examples
    --------
    >>> import icrgraph
    >>> moved = icrgraph.avoid(icrgraph.load("baron2018-rpr"), lam=2.0)
    >>> moved.method, moved.pose_change < 1e-9
    ('lambda=2', True)
    """

    before: Analysis
    after: Analysis
    mechanism: Mechanism
    method: str
    target: Array | None = None                 # R* (λ method)
    rejected: tuple[float, ...] = field(default=())   # spurious roots (poles) rejected
    alternatives: tuple[float, ...] = field(default=())  # other genuine roots
    crossed: int = 0                            # singularities the move passes
    arc: Arc | None = None                      # the singularity-free arc it started in
    warnings: tuple[str, ...] = field(default=())

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table

        rows = [(label, before, after) for (label, before), (_, after)
                in zip(self.before.rows(), self.after.rows(), strict=False)]
        return html_table(f"{self.before.robot.mechanism.name}: {self.method}", rows,
                          ("", "before", "after"))

    @property
    def pose_change(self) -> float:
        """The largest change of the platform pose's coordinates (solver precision)."""
        positions = self.before.robot.positions
        a = positions.platform_pose(self.before.state)
        b = positions.platform_pose(self.after.state)
        return float(np.abs(a - b).max())

    def to_dict(self) -> dict[str, Any]:
        """Plain data for JSON.

        Returns
        -------
        dict
            Plain data of both analyses and the move.

        Examples
        --------
        >>> import icrgraph
        >>> moved = icrgraph.avoid(icrgraph.load("baron2018-rpr"), lam=2.0)
        >>> sorted(moved.to_dict())[:3]
        ['after', 'arc', 'before']
        """
        out: dict[str, Any] = {"method": self.method, "before": self.before.to_dict(),
                               "after": self.after.to_dict(),
                               "platform_pose_change": self.pose_change}
        if self.target is not None:
            out["target"] = [float(v) for v in self.target]
        parameter = self.before.redundant[0] if len(self.before.redundant) == 1 else None
        if parameter is not None:
            out["rejected_poles"] = [edge_value(parameter, v) for v in self.rejected]
            out["other_roots"] = [edge_value(parameter, v) for v in self.alternatives]
        out["singularities_crossed"] = self.crossed
        if self.arc is not None:
            out["arc"] = self.arc.to_dict()
        out["warnings"] = list(self.warnings)
        return out


def avoid(robot: Robot | Mechanism, *, lam: float | None = None, maximize: str | None = None,
          fixed: Iterable[str | int] | None = None, move: Iterable[str | int] | None = None,
          jacobian_length: float = 1.0, cross_singularities: bool = False) -> Reconfiguration:
    """Reconfigure a redundant robot away from singularity, its platform pose fixed.

    Parameters
    ----------
    robot : Robot or Mechanism
        The robot, at the configuration to start from.
    lam : float, optional
        With λ > 1, the moving centre goes to ``R* = S + λ d``: the redundant parameter is
        the root of ``f = (R - S)·d / |d|² - λ`` nearest the current configuration along the
        self-motion and inside the actuator ranges (sign changes at poles, where a centre
        passes through infinity, are rejected).
    maximize : str, optional
        A measure of :data:`~icrgraph.measures.REGISTRY` to maximise over the reachable
        range: a global sweep first, then a local refinement. A measure that does not vanish
        at every singularity (the Euclidean ones, blind to singularities at infinity) is
        used, with a warning in the result.
    fixed, move : collection of str or int, optional
        The fixed and moving centres, by the links their sub-mechanisms remove.
    jacobian_length : float
        The characteristic length of the Jacobian's angular entries.
    cross_singularities : bool
        Search the whole self-motion. By default the search stays inside the
        singularity-free arc that holds the current configuration (see
        :meth:`~icrgraph.robot.Robot.arc`): a move through a singularity cannot be made by
        the real robot. The result counts the singularities crossed.

    Returns
    -------
    Reconfiguration
        Before and after, and the new configuration.

    Raises
    ------
    NoRedundancyError
        If the robot has no kinematic redundancy.
    UnreachableError
        If no reachable configuration does what is asked.
    IcrGraphError
        If neither or both of ``lam`` and ``maximize`` are given, λ is not above 1, or d
        cannot be scaled (the robot is at a singularity, or a centre is at infinity).

    Examples
    --------
    >>> import icrgraph
    >>> result = avoid(icrgraph.load("baron2018-rpr"), lam=3)
    >>> result.after.d.round(2)                     # the paper's d* = (4, 2.67)
    array([4.  , 2.67])
    """
    if (lam is None) == (maximize is None):
        raise IcrGraphError("give either a λ (--lambda) or a measure to maximise (--maximize)")
    robot = as_robot(robot)
    if maximize is not None:
        measure(maximize)   # an unknown name raises, listing the measures
    if not robot.redundant:
        raise NoRedundancyError(robot.no_redundancy())
    if maximize is not None:
        robot.require_centres(f"there is no {maximize} to maximise")
    before = analyze(robot, fixed=fixed, move=move, jacobian_length=jacobian_length)
    if lam is not None:
        return _avoid_lambda(before, float(lam), jacobian_length, cross_singularities)
    return _maximize(before, str(maximize), jacobian_length, cross_singularities)


def maximizing_warning(name: str) -> str:
    """Why maximising measure ``name`` is unsafe ('' if it is fit)."""
    entry = measure(name)
    if entry.at_every_singularity:
        return ""
    fit = ", ".join(m.name for m in REGISTRY.values() if m.at_every_singularity)
    return (f"maximising {name!r}, which does not vanish at every singularity: {entry.note}. "
            f"The measures fit for maximising are {fit} (the default: {DEFAULT_MEASURE})")


def _finish(before: Analysis, state: State, method: str, jacobian_length: float,
            **extra: Any) -> Reconfiguration:
    robot = before.robot
    reasons = robot.positions.out_of_range(state)
    if reasons:
        raise UnreachableError("the reconfiguration leaves the actuator ranges: "
                               + "; ".join(reasons))
    groups = robot.singularity.groups
    subs = robot.singularity.submechanisms

    def removed(group: int | None) -> tuple[str, ...] | None:
        return None if group is None else subs[groups[group][0]].removed

    after = analyze(robot, state=state, fixed=removed(before.fixed_group),
                    move=removed(before.moving_group), jacobian_length=jacobian_length)
    return Reconfiguration(before, after, robot.positions.configuration(state), method, **extra)


def _gap(robot: Robot, fixed: int, moving: int, states: State) -> Array:
    """Return the moving centre minus the fixed centre ``(..., 2)``.

    At one state or a batch; infinite where either is at infinity.
    """
    positions = robot.positions
    single = not states.batched
    points, axes = positions.points(states), positions.axes(states)
    if single:
        points, axes = points[None], axes[None]
    centres = robot.frame.canonical_world(robot.centres_local(points, axes))
    a, b = centres[:, fixed], centres[:, moving]
    gap = np.where(((a[:, 2] == 0) | (b[:, 2] == 0))[:, None], np.inf, b[:, :2] - a[:, :2])
    return gap[0] if single else gap


def _avoid_lambda(before: Analysis, lam: float, jacobian_length: float,
                  cross: bool = False) -> Reconfiguration:
    if not lam > 1:
        raise IcrGraphError(f"λ must be greater than 1 to move the centres apart; got {lam}")
    fixed, moving = before.d_groups
    d0 = before.d
    if d0 is None or float(d0 @ d0) == 0:
        raise IcrGraphError(f"d cannot be scaled: {before.d_undefined or 'the centres coincide'}"
                            " (the robot is at a singularity, or a centre is at infinity)")
    robot = before.robot
    positions = robot.positions
    fixed_centre = before.centres[fixed][:2]
    target = fixed_centre + lam * d0
    if len(robot.redundant) > 1:
        return _lambda_newton(before, lam, d0, target, jacobian_length, cross)

    def residual(states: State) -> Array | float:
        gap = _gap(robot, fixed, moving, states)
        return gap @ d0 / (d0 @ d0) - lam

    sweep = robot.self_motion(before.state)
    values = np.asarray(residual(sweep.states), dtype=np.float64)
    genuine: list[tuple[float, State]] = []
    rejected: list[float] = []
    for i in range(len(values) - 1):
        a, b = values[i], values[i + 1]
        if not (np.isfinite(a) and np.isfinite(b)) or np.sign(a) == np.sign(b):
            continue
        root, state = _refine(robot, sweep, i, residual)
        if abs(float(residual(state))) > 1e-8 * (1.0 + lam):
            rejected.append(root)     # a pole: the residual changes sign through infinity
        else:
            genuine.append((root, state))
    start_value = sweep.values[sweep.start]
    reachable = _reachable_interval(sweep)
    arc = robot.arc(before.state, sweep=sweep)
    in_range = [(v, s) for v, s in genuine if reachable[0] <= v <= reachable[1]]
    inside = in_range if cross else [(v, s) for v, s in in_range if arc.contains(v)]
    parameter = robot.redundant[0]
    if not inside:
        target_text = f"R* = ({target[0]:.6g}, {target[1]:.6g}) (λ = {lam:g})"
        if in_range:
            beyond = ", ".join(f"{parameter.format(v)} ({arc.crossed(v)} singularit"
                               f"{'y' if arc.crossed(v) == 1 else 'ies'} away)"
                               for v, _ in in_range)
            raise UnreachableError(
                f"no configuration in the singularity-free arc [{parameter.format(arc.low)}, "
                f"{parameter.format(arc.high)}] of {parameter.name} puts the moving centre at "
                f"{target_text}: the solutions at {beyond} lie beyond a singularity, which "
                "the real robot cannot pass (--cross-singularities to go there anyway)")
        where = "; ".join(f"{parameter.name} = {parameter.format(v)} ("
                          + ("; ".join(positions.out_of_range(s)) or "beyond an unreachable "
                             "stretch") + ")" for v, s in genuine)
        raise UnreachableError(
            f"no configuration reachable from the current one puts the moving centre at "
            f"{target_text}"
            + (f": the solutions {where} lie outside the actuator ranges" if genuine else
               ": the self-motion never takes it there"))
    best_value, best_state = min(inside, key=lambda vs: abs(vs[0] - start_value))
    others = tuple(v for v, _ in genuine if v != best_value)
    return _finish(before, best_state, f"lambda={lam:g}", jacobian_length, target=target,
                   rejected=tuple(rejected), alternatives=others,
                   crossed=arc.crossed(best_value), arc=arc)


def _reachable_interval(sweep: SelfMotion) -> tuple[float, float]:
    """Return the stretch of the sweep around the start where every actuator is in range."""
    low = high = sweep.start
    if not sweep.in_range[sweep.start]:
        return (math.inf, -math.inf)
    while low > 0 and sweep.in_range[low - 1]:
        low -= 1
    while high < len(sweep.values) - 1 and sweep.in_range[high + 1]:
        high += 1
    return float(sweep.values[low]), float(sweep.values[high])


def _refine(robot: Robot, sweep: SelfMotion, i: int, residual: Any) -> tuple[float, State]:
    """Brent's method between samples i and i + 1 of the sweep, states by continuation."""
    from scipy.optimize import brentq

    positions = robot.positions
    parameter = sweep.parameter
    base = sweep.states[i]

    def at(value: float) -> State:
        return positions.solve([value], start=base, parameters=(parameter,))

    def f(value: float) -> float:
        return float(residual(at(value)))

    try:
        root = brentq(f, float(sweep.values[i]), float(sweep.values[i + 1]), xtol=1e-14,
                      rtol=4 * np.finfo(float).eps, maxiter=200)
    except (ValueError, RuntimeError, UnreachableError):
        root = float(sweep.values[i])
    return float(root), at(float(root))


def _lambda_newton(before: Analysis, lam: float, d0: Array, target: Array,
                   jacobian_length: float, cross: bool = False) -> Reconfiguration:
    """Take the λ step for several redundant parameters.

    The smallest change (Gauss–Newton, minimum norm) that makes the moving centre minus the fixed
    one equal λ d.
    """
    robot = before.robot
    positions = robot.positions
    parameters = robot.redundant
    state = before.state
    values = positions.values(state, parameters)
    goal = lam * d0
    size = robot.mechanism.size

    def gap(s: State) -> Array:
        return _gap(robot, *before.d_groups, s)

    for _ in range(60):
        here = gap(state)
        error = here - goal
        # The centres are only as accurate as the assembly (Newton to 1e-11 of the size).
        if np.linalg.norm(error) < 1e-8 * size:
            crossed = _crossings(robot, before.state, values)
            if crossed and not cross:
                raise UnreachableError(
                    f"the configuration that puts the moving centre at R* = ({target[0]:.6g}, "
                    f"{target[1]:.6g}) lies beyond a singularity of the self-motion, which the "
                    "real robot cannot pass (--cross-singularities to go there anyway)")
            return _finish(before, state, f"lambda={lam:g}", jacobian_length, target=target,
                           crossed=crossed)
        jac = np.zeros((2, len(parameters)))
        for k, p in enumerate(parameters):
            h = 1e-6 if p.angular else 1e-6 * size
            trial = values.copy()
            trial[k] += h
            jac[:, k] = (gap(positions.solve(trial, start=state)) - here) / h
        step = np.linalg.lstsq(jac, -error, rcond=None)[0]
        limit = np.array([math.radians(10) if p.angular else 0.1 * size for p in parameters])
        step *= min(1.0, float(np.min(limit / np.maximum(np.abs(step), 1e-300))))
        values = values + step
        state = positions.solve(values, start=state)
    raise UnreachableError(
        f"the moving centre could not be brought to R* = ({target[0]:.6g}, {target[1]:.6g}) "
        f"(λ = {lam:g}): the iteration does not converge")


def _score(robot: Robot, name: str, states: State) -> Array | float:
    """Measure ``name`` at states.

    -inf where it is undefined or an actuator leaves its range.
    """
    values = np.atleast_1d(robot.evaluate_states(states, measures=[name]).values[name])
    values = np.where(np.isfinite(values), values, -np.inf)
    return values if states.batched else float(values[0])


def _maximize(before: Analysis, name: str, jacobian_length: float,
              cross: bool = False) -> Reconfiguration:
    from scipy.optimize import minimize_scalar

    robot = before.robot
    positions = robot.positions
    warning = maximizing_warning(name)
    warnings = (warning,) if warning else ()
    if len(robot.redundant) == 1:
        sweep = robot.self_motion(before.state)
        low, high = _reachable_interval(sweep)
        arc = robot.arc(before.state, sweep=sweep)
        if not cross:   # inside the singularity-free arc only
            low, high = max(low, arc.low), min(high, arc.high)
        candidates = np.flatnonzero((sweep.values >= low) & (sweep.values <= high))
        if not candidates.size:
            raise UnreachableError(
                "the configuration to start from has an actuator outside its range ("
                + "; ".join(before.out_of_range) + "): there is no reachable stretch of the "
                "self-motion to maximise over")
        scores = _score(robot, name, sweep.states[candidates])
        best = int(candidates[int(np.argmax(scores))])
        lo = sweep.values[max(best - 1, int(candidates[0]))]
        hi = sweep.values[min(best + 1, int(candidates[-1]))]
        parameter = sweep.parameter
        base = sweep.states[best]

        def negative(value: float) -> float:
            return -float(_score(robot, name, positions.solve([value], start=base,
                                                              parameters=(parameter,))))

        value, highest = float(sweep.values[best]), float(np.max(scores))
        if hi > lo:
            found = minimize_scalar(negative, bounds=(float(lo), float(hi)), method="bounded",
                                    options={"xatol": 1e-10})
            if -found.fun >= highest:
                value, highest = float(found.x), float(-found.fun)
        # The ends of the declared ranges are candidates too: a measure that grows towards
        # one is largest there, between the last sample in range and the first out.
        # Inside the arc they are its ends marked "range" (the arc has found them); past
        # singularities (cross) the first each way of the sweep.
        ends = (robot.motion.range_ends(sweep, positions.values(before.state, robot.redundant))
                if cross else [end for end, why in ((arc.low, arc.low_end),
                                                    (arc.high, arc.high_end)) if why == "range"])
        for end in ends:
            if end is None:
                continue
            nearest = int(np.argmin(np.abs(sweep.values - end)))
            try:
                there = positions.solve([end], start=sweep.states[nearest],
                                        parameters=(parameter,))
            except UnreachableError:
                continue
            score = float(_score(robot, name, there))
            if positions.in_range(there) and score > highest:
                value, highest, base = end, score, sweep.states[nearest]
        state = positions.solve([value], start=base, parameters=(parameter,))
        return _finish(before, state, f"maximize={name}", jacobian_length,
                       crossed=arc.crossed(value), arc=arc, warnings=warnings)

    # Several parameters: random samples over the box around the current values first.
    parameters = robot.redundant
    start = positions.values(before.state, parameters)
    size = robot.mechanism.size
    half = np.array([math.pi if p.angular else 0.5 * size for p in parameters])
    lows, highs = start - half, start + half
    for k, p in enumerate(parameters):   # within the range, and near enough to reach
        bounds = positions.range_of(p)
        if bounds is not None and not p.angular:
            lows[k], highs[k] = max(lows[k], bounds[0]), min(highs[k], bounds[1])
            if lows[k] > highs[k]:
                raise UnreachableError(
                    f"{p.name} is {p.format(start[k])}, and its range "
                    f"[{p.format(bounds[0])}, {p.format(bounds[1])}] lies beyond what the "
                    "robot can reach from here: nothing to maximise over")
    # Samples over the box, then rounds of samples around the top in a shrinking box: every
    # round one batch of the pipeline (no sequential solves), so the work is bounded.
    rng = np.random.default_rng(0)
    best_value, best_state = start, before.state
    best_score = _score(robot, name, before.state)
    samples = lows + rng.random((256, len(start))) * (highs - lows)
    radius = (highs - lows) / 4
    for _ in range(8):
        sampled = robot.evaluate(redundant=samples, start=best_state, measures=[name])
        scored = np.where(np.isfinite(sampled.values[name]), sampled.values[name], -np.inf)
        top = [int(k) for k in np.argsort(-scored)[:8] if scored[k] > best_score]
        # reached without passing a singularity from the start: the top checked first,
        # alone (it usually is), the others only if it is not
        if top and not cross and not _free_of_singularities(robot, before.state,
                                                             samples[top[:1]])[0]:
            rest = top[1:]
            free = _free_of_singularities(robot, before.state, samples[rest]) if rest else ()
            top = [k for k, ok in zip(rest, free, strict=True) if ok]
        if top:
            k = top[0]
            best_value, best_state, best_score = samples[k], sampled.state(k), scored[k]
        samples = np.clip(best_value + rng.uniform(-1, 1, (64, len(start))) * radius,
                          lows, highs)
        radius = radius / 2
    return _finish(before, best_state, f"maximize={name}", jacobian_length,
                   crossed=_crossings(robot, before.state, best_value), warnings=warnings)


def _path_signs(robot: Robot, start: State, targets: Array) -> Array:
    """Return the singularity function's signs along straight paths from ``start`` to targets.

    The paths are straight in the redundant parameters, the platform held, one to each target
    ``(N, r)``, sampled every half degree (or 0.5% of the size) of the largest change:
    ``(N, K)``, NaN where the path cannot be assembled.
    """
    positions = robot.positions
    begin = positions.values(start, robot.redundant)
    unit = np.array([math.radians(0.5) if p.angular else 0.005 * robot.mechanism.size
                     for p in robot.redundant])
    count = int(min(2000, max(8, np.ceil(np.max(np.abs(targets - begin) / unit)))))
    fractions = np.linspace(0.0, 1.0, count + 1)
    path = begin[None, None, :] + fractions[None, :, None] * (targets[:, None, :] - begin)
    states, ok = positions.solve_batch(path.reshape(-1, len(begin)), start=start)
    signs = np.sign(robot.singularity_function(positions.points(states),
                                               positions.axes(states)))
    signs[~ok] = np.nan
    return signs.reshape(len(targets), count + 1)


def _free_of_singularities(robot: Robot, start: State, targets: Array) -> Array:
    """Which targets the straight path from ``start`` reaches without crossing one."""
    signs = _path_signs(robot, start, np.atleast_2d(targets))
    return (signs == signs[:, :1]).all(axis=1)


def _crossings(robot: Robot, start: State, target: Array) -> int:
    """Count the singularities the straight path from ``start`` to ``target`` crosses.

    The sign changes of the singularity function along it, at the path's resolution.
    """
    signs = _path_signs(robot, start, np.atleast_2d(np.asarray(target, dtype=np.float64)))[0]
    signs = signs[np.isfinite(signs) & (signs != 0)]
    return int((np.diff(signs) != 0).sum())


def lambda_step(robot: Robot | Mechanism, lam: float, *, state: State | None = None,
                d: Array | None = None, fixed: Iterable[str | int] | None = None,
                move: Iterable[str | int] | None = None, iterations: int = 20) -> State:
    """One control-loop step of the λ method from a nearby configuration.

    The local root of f = (R - S)·d / |d|² - λ by Newton's method, its derivative taken
    along the self-motion's tangent, starting at ``state`` (no global search; use
    :func:`avoid` for that).

    Parameters
    ----------
    robot : Robot or Mechanism
        A robot with one redundant parameter.
    lam : float
        The factor λ of the gap: the moving centre goes to S + λ d.
    state : State, optional
        Where to start (default: the file's configuration).
    d : ndarray, shape (2,), optional
        The vector to scale (default: R - S at ``state``).
    fixed, move : collection of str or int, optional
        The fixed and moving centres by the links their sub-mechanisms remove (default:
        as :func:`analyze` picks them).
    iterations : int
        At most this many Newton steps.

    Returns
    -------
    State
        The configuration where f vanishes.

    Raises
    ------
    NoRedundancyError
        If the robot does not have exactly one redundant parameter.
    UnreachableError
        If the iteration does not settle.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> moved = lambda_step(robot, 1.1)       # R pushed 10% further from S
    >>> bool(robot.positions.platform_pose(moved)[0] == 8.0)
    True
    """
    robot = as_robot(robot)
    positions = robot.positions
    state = robot.initial if state is None else state
    if len(robot.redundant) != 1:
        raise NoRedundancyError(f"lambda_step needs exactly one redundant parameter; "
                                f"{robot.mechanism.name} has {len(robot.redundant)}")
    if fixed is not None and move is not None:   # named: no analysis needed to pick them
        fixed_group = robot.singularity.group_of(fixed)
        moving_group = robot.singularity.group_of(move)
    else:
        chosen = analyze(robot, state=state, fixed=fixed, move=move)
        if chosen.fixed_group is None or chosen.moving_group is None:
            raise NoRedundancyError(f"no centre to move: {chosen.d_undefined}")
        fixed_group, moving_group = chosen.fixed_group, chosen.moving_group
    h = 1e-6 if robot.redundant[0].angular else 1e-6 * robot.mechanism.size

    def gaps(trial: State) -> tuple[Array, Array]:
        """R - S at ``trial`` and its rate along the self-motion, in one batch."""
        points, axes = positions.points(trial), positions.axes(trial)
        rates, axis_rates = robot.self_motion_rates(trial, points, axes)
        batch = np.stack([points, points + h * rates[..., 0]])
        turned = np.stack([axes, axes + h * axis_rates[..., 0]])
        centres = robot.frame.canonical_world(robot.centres_local(batch, turned))
        gap = centres[:, moving_group, :2] - centres[:, fixed_group, :2]
        return gap[0], (gap[1] - gap[0]) / h

    if d is not None:
        settled = robot.motion.compiled_lambda_step(lam, state, np.asarray(d, dtype=np.float64),
                                        fixed_group, moving_group)
        if settled is not None:
            return settled
    here, slope = gaps(state)
    d = here if d is None else np.asarray(d, dtype=np.float64)
    scale = float(d @ d)
    value = float(positions.values(state, robot.redundant)[0])
    f1 = float(here @ d) / scale - lam
    current = state
    for _ in range(iterations):
        # The centres are as accurate as the assembly, about 1e-11 of the size: f cannot be
        # driven much below 1e-9.
        if abs(f1) < 1e-9 * (1 + abs(lam)):
            return current
        derivative = float(slope @ d) / scale
        if derivative == 0 or not math.isfinite(derivative):
            break
        step = f1 / derivative
        value -= step
        if abs(step) < 1e-13:
            break
        current = positions.solve([value], start=current)
        here, slope = gaps(current)
        f1 = float(here @ d) / scale - lam
    if abs(f1) < 1e-8 * (1 + abs(lam)):
        return current
    raise UnreachableError(f"the λ step did not settle near the current configuration "
                           f"(residual {f1:.3g}); use avoid() for a global search")
