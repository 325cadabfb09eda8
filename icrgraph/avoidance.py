"""Singularity analysis of a robot and its reconfiguration through the redundancy.

:func:`analyze` gathers, for one configuration, the platform centres of every mobility-1
sub-mechanism, which of them move under the self-motion, the paper's vector d, every measure
and the Jacobian indices. :func:`avoid` moves the redundant parameter(s), the platform pose
held fixed, either to push the chosen moving centre to R* = S + λ d (the paper's method,
generalised) or to maximise a measure over the reachable range.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from .errors import IcrGraphError
from .geometry import canonical
from .jacobian import JacobianIndices, jacobian_indices
from .kinematics import Parameter, PositionModel, State, UnreachableError
from .model import Mechanism
from .singularity import Measures, SingularityModel

__all__ = ["Analysis", "Reconfiguration", "analyze", "avoid", "lambda_step",
           "sweep_self_motion"]

Array = npt.NDArray[np.float64]
MEASURES = ("distance", "content", "projective", "spread")


@dataclass(frozen=True)
class Analysis:
    """Singularity analysis of one configuration of a robot (see :func:`analyze`)."""

    mechanism: Mechanism
    model: SingularityModel
    positions: PositionModel
    state: State
    measures: Measures
    sensitivity: Array            # per distinct centre: speed along the self-motion
    fixed_group: int | None
    moving_group: int | None
    jacobian: JacobianIndices
    length: float

    @property
    def moving(self) -> Array:
        return self.sensitivity > 1e-6 * self.mechanism.size

    @property
    def d(self) -> Array:
        """The vector from the fixed centre to the moving one (NaN if undefined)."""
        if self.fixed_group is None or self.moving_group is None:
            return np.full(2, np.nan)
        a = canonical(self.measures.centres[self.fixed_group])
        b = canonical(self.measures.centres[self.moving_group])
        if a[2] == 0 or b[2] == 0:
            return np.full(2, np.inf)
        return b[:2] - a[:2]

    @property
    def redundant(self) -> tuple[Parameter, ...]:
        return self.positions.redundant

    def to_dict(self) -> dict[str, Any]:
        model, m = self.model, self.mechanism
        groups = []
        for g, members in enumerate(model.groups):
            h = canonical(self.measures.centres[g])
            groups.append({
                "submechanisms": [list(model.submechanisms[s].removed) for s in members],
                "at_infinity": bool(h[2] == 0),
                ("direction" if h[2] == 0 else "centre"): [float(h[0]), float(h[1])],
                "moves_with_redundancy": bool(self.moving[g]),
                "speed": float(self.sensitivity[g]),
                "role": "fixed" if g == self.fixed_group else
                        "moving" if g == self.moving_group else "",
            })
        pose = self.positions.platform_pose(self.state)
        return {
            "mechanism": m.name,
            "platform_pose": {"x": float(pose[0]), "y": float(pose[1]),
                              "angle_deg": degrees(float(pose[2]))},
            "redundant": {p.name: _edge(p, v) for p, v in zip(
                self.redundant, self.positions.values(self.state, self.redundant), strict=True)},
            "actuators": {p.name: _edge(p, v) for p, v in zip(
                self.positions.actuators, self.positions.actuator_values(self.state),
                strict=True)},
            "centres": groups,
            "d": [float(v) for v in self.d],
            "measures": {
                "distance": float(self.measures.distance),
                "spread": float(self.measures.spread),
                "content": float(self.measures.content),
                "projective": float(self.measures.projective),
                "characteristic_length": self.length,
                "relative": {
                    "distance": float(self.measures.relative),
                    "spread": float(self.measures.spread) / self.length,
                    # a length for two centres, an area for more
                    "content": float(self.measures.content)
                    / self.length ** (1 if len(self.model.groups) == 2 else 2),
                },
            },
            "jacobian": {
                "determinant": float(self.jacobian.determinant),
                "reciprocal_condition": float(self.jacobian.reciprocal_condition),
                "length": self.jacobian.length,
                "reference_point": self.jacobian.reference,
            },
        }


def degrees(value: float) -> float:
    """An angle as users read it: degrees in (-180, 180]."""
    return 0.0 - ((-math.degrees(value) + 180.0) % 360.0 - 180.0)


def _edge(parameter: Parameter, value: float) -> float:
    return degrees(value) if parameter.angular else float(value)


def _group_of(model: SingularityModel, removed: Iterable[str | int] | None) -> int | None:
    if removed is None:
        return None
    key = tuple(sorted(str(r) for r in removed))
    for g, members in enumerate(model.groups):
        if any(tuple(sorted(model.submechanisms[s].removed)) == key for s in members):
            return g
    names = ", ".join("{" + ", ".join(s.removed) + "}" for s in model.submechanisms)
    raise IcrGraphError(f"no mobility-1 sub-mechanism of {model.mechanism.name} is without "
                        f"exactly {{{', '.join(key)}}}; they are without {names}")


def _measures_and_speeds(model: SingularityModel, positions: PositionModel, state: State,
                         length: float | None) -> tuple[Measures, Array]:
    """The measures at ``state`` and the speed of each distinct centre along the
    self-motion (length per radian or per unit length of the redundant parameters, the norm
    over them), by central differences along its tangent: one batch of 1 + 2r."""
    points, axes = positions.points(state), positions.axes(state)
    if positions.redundant:
        rates, axis_rates = positions.velocities(state)
    else:
        rates = axis_rates = np.zeros((*points.shape, 0))
    h = 1e-6 * positions.mechanism.size
    r = rates.shape[-1]
    steps = np.concatenate([np.moveaxis(rates, -1, 0), -np.moveaxis(rates, -1, 0)]) * h
    turns = np.concatenate([np.moveaxis(axis_rates, -1, 0),
                            -np.moveaxis(axis_rates, -1, 0)]) * h
    batch = np.concatenate([points[None], points + steps])
    measures = model.measures(batch, np.concatenate([axes[None], axes + turns]),
                              length=length, fast=True)
    if r == 0:
        return measures[0], np.zeros(len(model.groups))
    moved = canonical(measures.centres[1:])
    with np.errstate(invalid="ignore"):
        gap = moved[:r, :, :2] - moved[r:, :, :2]
        speed = np.sqrt((gap ** 2).sum(axis=(0, 2))) / (2 * h)
    at_infinity = (moved[..., 2] == 0).any(axis=0)
    return measures[0], np.where(at_infinity, np.inf, np.nan_to_num(speed, nan=np.inf))


@lru_cache(maxsize=64)
def _models(mechanism: Mechanism) -> tuple[PositionModel, SingularityModel]:
    return PositionModel(mechanism), SingularityModel.build(mechanism)


def analyze(mechanism: Mechanism, *, state: State | None = None,
            positions: PositionModel | None = None, model: SingularityModel | None = None,
            fixed: Iterable[str | int] | None = None, move: Iterable[str | int] | None = None,
            length: float | None = None, jacobian_length: float = 1.0) -> Analysis:
    """Singularity analysis of ``mechanism`` (at ``state`` of its position model).

    The fixed centre (default: the first distinct centre that does not move under the
    self-motion) and the moving one (default: the one the redundancy moves fastest) may be
    named by a sub-mechanism's removed links.

    Examples
    --------
    >>> import icrgraph
    >>> a = analyze(icrgraph.load("baron2018-rpr"))
    >>> a.d.round(2)                   # the paper's d = R - S
    array([1.33, 0.89])
    """
    if positions is None or model is None:
        cached_positions, cached_model = _models(mechanism)
        positions, model = positions or cached_positions, model or cached_model
    state = state or positions.initial
    measures, sensitivity = _measures_and_speeds(model, positions, state, length)
    moving = sensitivity > 1e-6 * mechanism.size
    fixed_group = _group_of(model, fixed)
    moving_group = _group_of(model, move)
    if fixed_group is None:
        still = [g for g in range(len(model.groups)) if not moving[g] and g != moving_group]
        fixed_group = still[0] if still else None
    if moving_group is None:
        candidates = [g for g in range(len(model.groups)) if moving[g] and g != fixed_group]
        moving_group = max(candidates, key=lambda g: sensitivity[g]) if candidates else None
    if fixed_group is None and moving_group is not None:
        # Nothing stays put: measure from the nearest other centre.
        others = [g for g in range(len(model.groups)) if g != moving_group]
        centres = canonical(measures.centres)
        fixed_group = min(others, key=lambda g: float(np.hypot(
            *(centres[g, :2] - centres[moving_group, :2]))))
    indices = jacobian_indices(positions.configuration(state), redundant=positions.redundant,
                               length=jacobian_length)
    return Analysis(mechanism, model, positions, state, measures, sensitivity, fixed_group,
                    moving_group, indices, measures.length)


# -- the self-motion swept ---------------------------------------------------------------------

@dataclass(frozen=True)
class Sweep:
    """Configurations along a one-parameter self-motion, continuous with the start."""

    values: Array                 # (K,) redundant parameter
    states: tuple[State, ...]
    in_range: Array               # (K,) bool: every actuator inside its range
    start: int                    # index of the starting configuration


def sweep_self_motion(positions: PositionModel, state: State, *, which: int = 0,
                      step: float | None = None, span: float | None = None) -> Sweep:
    """Follow the self-motion both ways from ``state`` along redundant parameter ``which``
    (any others held), until it cannot be assembled, or a full turn (angles), or ``span``
    (lengths and slides)."""
    if not positions.redundant:
        raise IcrGraphError(f"{positions.mechanism.name} has no self-motion to sweep")
    parameter = positions.redundant[which]
    size = positions.mechanism.size
    if step is None:
        step = math.radians(1.0) if parameter.angular else 0.01 * size
    if span is None:
        span = math.pi if parameter.angular else 2.0 * size
    here = positions.values(state, positions.redundant)
    start_value = float(here[which])
    count = int(span / step)
    offsets = np.arange(1, count + 1) * step
    line = np.concatenate([start_value - offsets, start_value + offsets])
    targets = np.repeat(here[None], len(line), axis=0)
    targets[:, which] = line
    # Every sample follows the straight path from the start: the same branch a step-by-step
    # sweep would follow, computed for all samples at once.
    batch, ok = positions.solve_batch(targets, start=state,
                                      max_step=min(step, math.radians(5)) if parameter.angular
                                      else min(step, 0.05 * size))
    sides = []
    for side in (slice(0, count), slice(count, 2 * count)):
        good = ok[side]
        reach = int(np.argmin(good)) if not good.all() else count
        rows = np.arange(side.start, side.start + reach)
        sides.append([(float(line[i]), State(batch.z[i], batch.platform[i])) for i in rows])
    ordered = [*reversed(sides[0]), (start_value, state), *sides[1]]
    values = np.array([v for v, _ in ordered])
    states = tuple(s for _, s in ordered)
    in_range = positions.in_range(State(np.stack([s.z for s in states]),
                                        np.stack([s.platform for s in states])))
    return Sweep(values, states, in_range, len(sides[0]))


# -- reconfiguration ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Reconfiguration:
    """The result of :func:`avoid`: the analyses before and after and the new mechanism."""

    before: Analysis
    after: Analysis
    mechanism: Mechanism
    method: str
    target: Array | None = None                 # R* (λ method)
    rejected: tuple[float, ...] = field(default=())   # spurious roots (poles) rejected
    alternatives: tuple[float, ...] = field(default=())  # other genuine roots

    @property
    def pose_change(self) -> float:
        a = self.before.positions.platform_pose(self.before.state)
        b = self.after.positions.platform_pose(self.after.state)
        return float(np.abs(a - b).max())

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"method": self.method, "before": self.before.to_dict(),
                               "after": self.after.to_dict(),
                               "platform_pose_change": self.pose_change}
        if self.target is not None:
            out["target"] = [float(v) for v in self.target]
        parameter = self.before.redundant[0] if len(self.before.redundant) == 1 else None
        if parameter is not None:
            out["rejected_poles"] = [_edge(parameter, v) for v in self.rejected]
            out["other_roots"] = [_edge(parameter, v) for v in self.alternatives]
        return out


def avoid(mechanism: Mechanism, *, lam: float | None = None,
          maximize: Literal["distance", "content", "projective", "spread"] | None = None,
          fixed: Iterable[str | int] | None = None, move: Iterable[str | int] | None = None,
          jacobian_length: float = 1.0) -> Reconfiguration:
    """Reconfigure a redundant robot, platform pose fixed, away from singularity.

    With ``lam`` (λ > 1), the moving centre goes to R* = S + λ d: the redundant parameter is
    the root of f = (R - S)·d / |d|² - λ nearest the current configuration along the
    self-motion and inside the actuator ranges (sign changes at poles, where a centre passes
    through infinity, are rejected). With ``maximize``, the measure is maximised over the
    reachable range: a global sweep first, then a local refinement.

    Examples
    --------
    >>> import icrgraph
    >>> result = avoid(icrgraph.load("baron2018-rpr"), lam=3)
    >>> result.after.d.round(2)                     # the paper's d* = (4, 2.67)
    array([4.  , 2.67])
    """
    if (lam is None) == (maximize is None):
        raise IcrGraphError("give either a λ (--lambda) or a measure to maximise (--maximize)")
    positions = PositionModel(mechanism)
    if not positions.redundant:
        raise IcrGraphError(
            f"{mechanism.name} has no kinematic redundancy (its self-motion with the platform "
            "fixed is a single configuration): there is nothing to reconfigure. "
            f"`icrgraph analyze {mechanism.name}` still gives its distance to singularity")
    model = SingularityModel.build(mechanism)
    before = analyze(mechanism, positions=positions, model=model, fixed=fixed, move=move,
                     jacobian_length=jacobian_length)
    if lam is not None:
        return _avoid_lambda(before, float(lam), jacobian_length)
    if maximize not in MEASURES:
        raise IcrGraphError(f"unknown measure {maximize!r}; choose one of {', '.join(MEASURES)}")
    return _maximize(before, maximize, jacobian_length)


def _finish(before: Analysis, state: State, method: str, jacobian_length: float,
            **extra: Any) -> Reconfiguration:
    positions = before.positions
    reasons = positions.out_of_range(state)
    if reasons:
        raise UnreachableError("the reconfiguration leaves the actuator ranges: "
                               + "; ".join(reasons))
    new = positions.configuration(state)
    after = analyze(new, model=SingularityModel(new, before.model.submechanisms,
                                                before.model.plans, before.model.groups),
                    fixed=before.model.submechanisms[before.model.groups[before.fixed_group][0]]
                    .removed if before.fixed_group is not None else None,
                    move=before.model.submechanisms[before.model.groups[before.moving_group][0]]
                    .removed if before.moving_group is not None else None,
                    length=before.length, jacobian_length=jacobian_length)
    return Reconfiguration(before, after, new, method, **extra)


def _pair_gap(before: Analysis, positions: PositionModel, state: State) -> Array:
    """Moving centre minus fixed centre at ``state`` (homogeneous difference aware)."""
    centres = canonical(before.model.centres(positions.points(state), positions.axes(state)))
    fixed = centres[before.model.groups[before.fixed_group][0]]
    moving = centres[before.model.groups[before.moving_group][0]]
    if fixed[2] == 0 or moving[2] == 0:
        return np.full(2, np.inf)
    return moving[:2] - fixed[:2]


def _avoid_lambda(before: Analysis, lam: float, jacobian_length: float) -> Reconfiguration:
    if not lam > 1:
        raise IcrGraphError(f"λ must be greater than 1 to move the centres apart; got {lam}")
    if before.moving_group is None or before.fixed_group is None:
        raise IcrGraphError("no centre moves with the redundancy: λ cannot move it")
    d0 = before.d
    if not np.isfinite(d0).all() or float(d0 @ d0) == 0:
        raise IcrGraphError(f"d = {d0} cannot be scaled: the centres are at infinity or "
                            "coincide (the robot is at a singularity)")
    positions = before.positions
    fixed_centre = canonical(before.measures.centres[before.fixed_group])[:2]
    target = fixed_centre + lam * d0
    if len(positions.redundant) > 1:
        return _lambda_newton(before, lam, d0, target, jacobian_length)

    def residual(state: State) -> float:
        gap = _pair_gap(before, positions, state)
        return float(gap @ d0 / (d0 @ d0) - lam)

    sweep = sweep_self_motion(positions, before.state)
    values = np.array([residual(s) for s in sweep.states])
    genuine: list[tuple[float, State]] = []
    rejected: list[float] = []
    for i in range(len(values) - 1):
        a, b = values[i], values[i + 1]
        if not (np.isfinite(a) and np.isfinite(b)) or np.sign(a) == np.sign(b):
            continue
        root, state = _refine(positions, sweep, i, residual)
        scale = 1.0 + lam
        if abs(residual(state)) > 1e-8 * scale:
            rejected.append(root)     # a pole: the residual changes sign through infinity
        else:
            genuine.append((root, state))
    start_value = sweep.values[sweep.start]
    reachable = _reachable_interval(sweep)
    inside = [(v, s) for v, s in genuine if reachable[0] <= v <= reachable[1]]
    parameter = positions.redundant[0]
    if not inside:
        where = "; ".join(f"{parameter.name} = {parameter.format(v)} ("
                          + ("; ".join(positions.out_of_range(s)) or "beyond an unreachable "
                             "stretch") + ")" for v, s in genuine)
        raise UnreachableError(
            f"no configuration reachable from the current one puts the moving centre at "
            f"R* = ({target[0]:.6g}, {target[1]:.6g}) (λ = {lam:g})"
            + (f": the solutions {where} lie outside the actuator ranges" if genuine else
               ": the self-motion never takes it there"))
    best_value, best_state = min(inside, key=lambda vs: abs(vs[0] - start_value))
    others = tuple(v for v, _ in genuine if v != best_value)
    return _finish(before, best_state, f"lambda={lam:g}", jacobian_length, target=target,
                   rejected=tuple(rejected), alternatives=others)


def _reachable_interval(sweep: Sweep) -> tuple[float, float]:
    """The stretch of the sweep around the start where every actuator is in range."""
    low = high = sweep.start
    if not sweep.in_range[sweep.start]:
        return (math.inf, -math.inf)
    while low > 0 and sweep.in_range[low - 1]:
        low -= 1
    while high < len(sweep.values) - 1 and sweep.in_range[high + 1]:
        high += 1
    return float(sweep.values[low]), float(sweep.values[high])


def _refine(positions: PositionModel, sweep: Sweep, i: int, residual: Any) -> tuple[float, State]:
    """Brent's method between samples i and i + 1 of the sweep, states by continuation."""
    from scipy.optimize import brentq

    parameter = positions.redundant[0]
    base = sweep.states[i]

    def at(value: float) -> State:
        return positions.solve([value], start=base, parameters=(parameter,))

    def f(value: float) -> float:
        return residual(at(value))

    try:
        root = brentq(f, float(sweep.values[i]), float(sweep.values[i + 1]), xtol=1e-14,
                      rtol=4 * np.finfo(float).eps, maxiter=200)
    except (ValueError, RuntimeError):
        root = float(sweep.values[i])
    return float(root), at(float(root))


def _lambda_newton(before: Analysis, lam: float, d0: Array, target: Array,
                   jacobian_length: float) -> Reconfiguration:
    """Several redundant parameters: the smallest change (Gauss–Newton, minimum norm) that
    makes the moving centre minus the fixed one equal λ d."""
    positions = before.positions
    parameters = positions.redundant
    state = before.state
    values = positions.values(state, parameters)
    goal = lam * d0
    size = positions.mechanism.size
    for _ in range(60):
        gap = _pair_gap(before, positions, state)
        error = gap - goal
        # The centres are only as accurate as the assembly (Newton to 1e-11 of the size).
        if np.linalg.norm(error) < 1e-8 * size:
            return _finish(before, state, f"lambda={lam:g}", jacobian_length, target=target)
        jac = np.zeros((2, len(parameters)))
        for k, p in enumerate(parameters):
            h = 1e-6 if p.angular else 1e-6 * size
            trial = values.copy()
            trial[k] += h
            jac[:, k] = (_pair_gap(before, positions, positions.solve(trial, start=state))
                         - gap) / h
        step = np.linalg.lstsq(jac, -error, rcond=None)[0]
        limit = np.array([math.radians(10) if p.angular else 0.1 * size for p in parameters])
        step *= min(1.0, float(np.min(limit / np.maximum(np.abs(step), 1e-300))))
        values = values + step
        state = positions.solve(values, start=state)
    raise UnreachableError(
        f"the moving centre could not be brought to R* = ({target[0]:.6g}, {target[1]:.6g}) "
        f"(λ = {lam:g}): the iteration does not converge")


def _maximize(before: Analysis, measure: str, jacobian_length: float) -> Reconfiguration:
    from scipy.optimize import minimize, minimize_scalar

    positions = before.positions
    model = before.model

    def score(state: State) -> float:
        value = float(getattr(model.measures(positions.points(state), positions.axes(state)),
                              measure))
        return value if np.isfinite(value) else -math.inf

    if len(positions.redundant) == 1:
        sweep = sweep_self_motion(positions, before.state)
        low, high = _reachable_interval(sweep)
        candidates = [i for i, v in enumerate(sweep.values) if low <= v <= high]
        scores = np.array([score(sweep.states[i]) for i in candidates])
        best = candidates[int(np.argmax(scores))]
        lo = sweep.values[max(best - 1, candidates[0])]
        hi = sweep.values[min(best + 1, candidates[-1])]
        parameter = positions.redundant[0]
        base = sweep.states[best]

        def negative(value: float) -> float:
            state = positions.solve([value], start=base, parameters=(parameter,))
            return -score(state) if not positions.out_of_range(state) else math.inf

        if hi > lo:
            found = minimize_scalar(negative, bounds=(float(lo), float(hi)), method="bounded",
                                    options={"xatol": 1e-10})
            value = float(found.x) if -found.fun >= scores.max() else float(sweep.values[best])
        else:
            value = float(sweep.values[best])
        state = positions.solve([value], start=base, parameters=(parameter,))
        return _finish(before, state, f"maximize={measure}", jacobian_length)

    # Several parameters: random samples over the box around the current values first.
    parameters = positions.redundant
    start = positions.values(before.state, parameters)
    size = positions.mechanism.size
    half = np.array([math.pi if p.angular else 0.5 * size for p in parameters])
    lows, highs = start - half, start + half
    for k, p in enumerate(parameters):
        bounds = positions.range_of(p)
        if bounds is not None:
            lows[k], highs[k] = bounds
    rng = np.random.default_rng(0)
    samples = lows + rng.random((256, len(start))) * (highs - lows)
    batch, ok = positions.solve_batch(samples, start=before.state)
    ok &= positions.in_range(batch)
    best_value, best_state, best_score = start, before.state, score(before.state)
    if ok.any():
        rows = np.flatnonzero(ok)
        found = getattr(model.measures(positions.points(batch)[rows],
                                       positions.axes(batch)[rows]), measure)
        found = np.where(np.isfinite(found), found, -np.inf)
        k = int(np.argmax(found))
        if found[k] > best_score:
            i = rows[k]
            best_value, best_state, best_score = samples[i], State(batch.z[i],
                                                                   batch.platform[i]), found[k]

    def negative_many(values: Sequence[float]) -> float:
        try:
            state = positions.solve(np.asarray(values), start=best_state)
        except UnreachableError:
            return math.inf
        return -score(state) if not positions.out_of_range(state) else math.inf

    found = minimize(negative_many, best_value, method="Nelder-Mead",
                     bounds=list(zip(lows, highs, strict=True)),
                     options={"xatol": 1e-8, "fatol": 1e-10, "maxiter": 120})
    if np.isfinite(found.fun) and -found.fun >= best_score:
        best_state = positions.solve(found.x, start=best_state)
    return _finish(before, best_state, f"maximize={measure}", jacobian_length)


def lambda_step(mechanism: Mechanism, lam: float, *, state: State | None = None,
                d: Array | None = None, fixed: int | None = None, moving: int | None = None,
                iterations: int = 20) -> State:
    """One control-loop step of the λ method from a nearby configuration: the local root of
    f = (R - S)·d / |d|² - λ by Newton's method, its derivative taken along the self-motion's
    tangent, starting at ``state`` (no global search; use :func:`avoid` for that). ``d`` is
    the vector to scale (default: R - S at ``state``); ``fixed`` and ``moving`` index the
    distinct centres (default: as :func:`analyze` picks them).

    Raises :class:`UnreachableError` if the iteration does not settle; the robot needs one
    redundant parameter.
    """
    positions, model = _models(mechanism)
    state = state or positions.initial
    if len(positions.redundant) != 1:
        raise IcrGraphError("lambda_step needs exactly one redundant parameter")
    if fixed is None or moving is None:
        chosen = analyze(mechanism, state=state)
        fixed = chosen.fixed_group if fixed is None else fixed
        moving = chosen.moving_group if moving is None else moving
    kernel = model.kernel
    h = 1e-6 * mechanism.size

    def gaps(trial: State) -> tuple[Array, Array]:
        """R - S at ``trial`` and a small step along the self-motion, in one batch."""
        rates, axis_rates = positions.velocities(trial)
        points, axes = positions.points(trial), positions.axes(trial)
        batch = np.stack([points, points + h * rates[..., 0]])
        turned = np.stack([axes, axes + h * axis_rates[..., 0]])
        centres = kernel(batch, turned)[0]
        gap = centres[:, moving, :2] - centres[:, fixed, :2]
        return gap[0], (gap[1] - gap[0]) / h

    here, slope = gaps(state)
    if d is None:
        d = here
    scale = float(d @ d)
    value = float(positions.values(state, positions.redundant)[0])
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
