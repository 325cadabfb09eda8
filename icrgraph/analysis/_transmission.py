"""Input–output singularities of a mobility-1 linkage.

Where the output locks or the input stalls.

With one input and one output joint variable, the linkage's single motion drives both at
rates q̇_in and q̇_out. Where q̇_out vanishes the output is *locked* (a four-bar's rocker at
the end of its swing: the crank and the coupler in line, ICR(2,4) at the crank's ground
pivot); where q̇_in vanishes the input *stalls* (it cannot drive the linkage on: the coupler
and the rocker in line, ICR(2,4) at the rocker's pivot). For joints at the ground the two
are coincidences of centres: ICR(x, y) of the input and output links is a point of both, so
its velocity ω_x (ICR(x, y) − ICR(g, x))^⊥ = ω_y (ICR(x, y) − ICR(g, y))^⊥ (the
angular-velocity-ratio theorem): ω_y = 0 where ICR(x, y) reaches the input's ICR(g, x), and
ω_x = 0 where it reaches the output's ICR(g, y).

Each kind is found as roots: the linkage is driven by the other variable (the input for
output locks, the output for input stalls) over its range, the sign changes of the rate
bracketed and refined by bisection.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError
from icrgraph.icr._plan import icr_plan
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import Parameter, State
from icrgraph.model._mechanism import Mechanism

__all__ = ["IOSingularity", "io_singularities"]



@dataclass(frozen=True)
class IOSingularity:
    """One input–output singularity.

    Attributes
    ----------
    kind : str
        ``"output locked"`` (q̇_out = 0) or ``"input stalls"`` (q̇_in = 0).
    input, output : Parameter
        The two joint variables.
    input_value, output_value : float
        Their values there (radians, or file units).
    centres : str
        The centres that coincide, in words (empty where a joint is not at the ground).
    gap : float
        Their distance there, a check of the root (NaN without ``centres``).
    points : ndarray, shape (joints, 2)
        The joint positions there.

    Examples
    --------
    >>> import icrgraph
    >>> io_singularities(icrgraph.load("fourbar"))[0].kind
    'output locked'
    """

    kind: str
    input: Parameter
    output: Parameter
    input_value: float
    output_value: float
    centres: str
    gap: float
    points: Array


def _rate(model: PositionModel, state: State, parameter: Parameter, tangent: Array) -> float:
    return float(model.value(state, parameter)[1] @ tangent)


def _ratio(model: PositionModel, state: State, driver: Parameter, other: Parameter) -> float:
    """q̇_other / q̇_driver along the linkage's motion at ``state``."""
    tangent = model.tangent(state)
    if tangent.shape[1] != 1:
        return math.nan
    rate = _rate(model, state, driver, tangent[:, 0])
    return _rate(model, state, other, tangent[:, 0]) / rate if rate else math.nan


def io_singularities(mechanism: Mechanism, *, input: str | None = None,
                     output: str | None = None, samples: int = 721) -> tuple[IOSingularity, ...]:
    """Find where the output of a mobility-1 linkage locks or its input stalls.

    Parameters
    ----------
    mechanism : Mechanism
        A linkage of mobility 1 with its actuators free.
    input : str, optional
        The input joint (default: the actuated one).
    output : str, optional
        The output joint (default: the last joint at the ground other than the input).
    samples : int
        Samples of each drive over a turn (an angle) or over ± the size (a length or slide).

    Returns
    -------
    tuple of IOSingularity
        Output locks first, then input stalls, each in the order the drive meets them.

    Raises
    ------
    IcrGraphError
        If the linkage has not mobility 1, or a joint is not one of its joint variables.

    Examples
    --------
    >>> import icrgraph, math
    >>> found = io_singularities(icrgraph.load("fourbar"))
    >>> sorted(round(math.degrees(s.input_value) % 360, 2) for s in found
    ...        if s.kind == "output locked")        # the crank angles at the two toggles
    [26.38, 226.57]
    >>> found[0].centres
    'ICR(2,4) at ICR(1,2)'
    """
    m = mechanism
    icr_plan(m, actuators="free")   # checks mobility 1
    model = PositionModel(m, driven=True)
    def pick(name: str | None, default: list[Parameter], role: str) -> Parameter:
        if name is None:
            if not default:
                raise IcrGraphError(f"{m.name}: name the {role} joint (--{role} JOINT)")
            return default[0]
        return model.parameter(name)

    p_in = pick(input, list(model.actuators) or list(model.parameters), "input")
    at_ground = [p for p in model.parameters if p.kind != "length"
                 and m.ground in m.joint(p.name).links and p.name != p_in.name]
    p_out = pick(output, at_ground[::-1], "output")
    if p_out.name == p_in.name:
        raise IcrGraphError(f"the input and the output are both {p_in.name}: name two joints")
    plan = icr_plan(m, actuators="free")
    found: list[IOSingularity] = []
    for driver, other, kind in ((p_in, p_out, "output locked"), (p_out, p_in, "input stalls")):
        here = float(model.values(model.initial, [driver])[0])
        reach = 2 * math.pi if driver.angular else 2 * m.size
        for side in (1.0, -1.0):   # both ways: a driver that cannot turn stops at its ends
            values, states = model.drive(driver, here + side * np.linspace(0, reach, samples))
            _roots(m, model, plan, driver, other, kind, p_in, p_out, values, states, found)
    # one configuration found twice (both ways, or a turn apart) is one singularity
    unique: list[IOSingularity] = []
    for s in found:
        if not any(t.kind == s.kind and np.abs(t.points - s.points).max() <= 1e-7 * m.size
                   for t in unique):
            unique.append(s)
    return tuple(sorted(unique, key=lambda s: s.kind != "output locked"))


def _roots(m: Mechanism, model: PositionModel, plan: object, driver: Parameter,
           other: Parameter, kind: str, p_in: Parameter, p_out: Parameter,
           values: Array, states: list[State], found: list[IOSingularity]) -> None:
    """Find the sign changes of q̇_other along a drive, refined by bisection, into ``found``."""
    ratios = [_ratio(model, s, driver, other) for s in states]
    for k in range(len(states) - 1):
        a, b = ratios[k], ratios[k + 1]
        if not (math.isfinite(a) and math.isfinite(b)) or a * b > 0 or a == b:
            continue
        low, high, state = values[k], values[k + 1], states[k]
        for _ in range(60):   # bisection on the driver: the rate's sign at each midpoint
            middle = 0.5 * (low + high)
            trial = model.solve([middle], start=state, parameters=[driver])
            if _ratio(model, trial, driver, other) * a > 0:
                low, state = middle, trial
            else:
                high = middle
            if abs(high - low) <= 1e-13 * max(1.0, abs(middle)):
                break
        root = model.solve([0.5 * (low + high)], start=state, parameters=[driver])
        found.append(_describe(m, model, plan, root, kind, p_in, p_out))


def _describe(m: Mechanism, model: PositionModel, plan: object, state: State, kind: str,
              p_in: Parameter, p_out: Parameter) -> IOSingularity:
    points, axes = model.points(state), model.axes(state)
    value_in, value_out = (float(model.values(state, [p])[0]) for p in (p_in, p_out))
    words, gap = "", math.nan
    ends = [m.joint(p.name).links if p.kind != "length" else () for p in (p_in, p_out)]
    if all(len(e) == 2 and m.ground in e for e in ends):
        x, y = (next(link for link in e if link != m.ground) for e in ends)
        pivot = x if kind == "output locked" else y
        # without the velocity check: at the root one link is at rest relative to the ground
        centres = plan.evaluate(points, axes, check=False)   # type: ignore[attr-defined]
        a, b = centres.xy(x, y), centres.xy(m.ground, pivot)
        gap = float(np.hypot(*(a - b)))
        first, second = sorted((x, y), key=m.link_index)
        words = f"ICR({first},{second}) at ICR({m.ground},{pivot})"
    return IOSingularity(kind, p_in, p_out, value_in, value_out, words, gap, points)
