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

Each kind is found as roots along the linkage's whole configuration curve, traced by its arc
length (:func:`~icrgraph.kinematics.trace_curve`: through the folds where a joint variable
turns back, round a closed assembly branch): every step is a bracket of each rate, and a sign
change is refined by bisection along the arc. A drive by one variable would stop where that
variable turns back and miss the roots beyond.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import IcrGraphError
from icrgraph.icr._plan import icr_plan
from icrgraph.kinematics._curve import Curve, refine_on_curve, step_length, trace_curve
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import State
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




def io_singularities(mechanism: Mechanism, *, input: str | None = None,
                     output: str | None = None) -> tuple[IOSingularity, ...]:
    """Find where the output of a mobility-1 linkage locks or its input stalls.

    Parameters
    ----------
    mechanism : Mechanism
        A linkage of mobility 1 with its actuators free.
    input : str, optional
        The input joint (default: the actuated one).
    output : str, optional
        The output joint (default: the last joint at the ground other than the input).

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
    at_ground = [p for p in model.parameters if p.at_joint
                 and m.ground in m.joint(p.name).links and p.name != p_in.name]
    p_out = pick(output, at_ground[::-1], "output")
    if p_out.name == p_in.name:
        raise IcrGraphError(f"the input and the output are both {p_in.name}: name two joints")
    plan = icr_plan(m, actuators="free")
    curve = trace_curve(model)
    found: list[IOSingularity] = []
    # each rate along the curve, once: a root of one is checked against the other
    rates = {p.name: [_rate(model, s, p, t) for s, t in zip(curve.states, curve.tangents,
                                                           strict=True)] for p in (p_in, p_out)}
    for zero, other, kind in ((p_out, p_in, "output locked"), (p_in, p_out, "input stalls")):
        _roots(m, model, plan, curve, (zero, rates[zero.name]), (other, rates[other.name]),
               kind, (p_in, p_out), found)
    # one configuration found twice (both sides of a bracket) is one singularity
    unique: list[IOSingularity] = []
    for s in found:
        if not any(t.kind == s.kind and np.abs(t.points - s.points).max() <= 1e-7 * m.size
                   for t in unique):
            unique.append(s)
    return tuple(sorted(unique, key=lambda s: s.kind != "output locked"))


def _roots(m: Mechanism, model: PositionModel, plan: object, curve: Curve,
           zero: tuple[Parameter, list[float]], other: tuple[Parameter, list[float]],
           kind: str, ends: tuple[Parameter, Parameter], found: list[IOSingularity]) -> None:
    """Find where the rate of ``zero`` along the curve changes sign, refined, into ``found``.

    Every step of the traced curve is a bracket; a closed curve's last step joins its first
    state. A root where ``other``'s rate vanishes too is no input–output singularity (the
    ratio of the two stays finite: two geared joints at a limit of the motion), and is left.
    """
    (variable, rates), (partner, others) = zero, other

    def rate(state: State, tangent: Array) -> float:
        return _rate(model, state, variable, tangent)

    states, tangents = curve.states, curve.tangents
    typical = max((abs(r) for r in others if math.isfinite(r)), default=0.0)
    steps = list(range(len(states) - 1)) + ([len(states) - 1] if curve.closed else [])
    for k in steps:
        nxt = (k + 1) % len(states)
        a, b = rates[k], rates[nxt]
        if not (math.isfinite(a) and math.isfinite(b)) or a * b > 0 or a == 0:
            continue
        length = step_length(model, states[k], states[nxt])
        root = refine_on_curve(model, states[k], tangents[k], length, math.copysign(1.0, a),
                               rate)
        tangent = model.tangent(root)[:, 0]
        if abs(_rate(model, root, partner, tangent / np.linalg.norm(tangent))) <= 1e-6 * typical:
            continue
        found.append(_describe(m, model, plan, root, kind, *ends))


def _describe(m: Mechanism, model: PositionModel, plan: object, state: State, kind: str,
              p_in: Parameter, p_out: Parameter) -> IOSingularity:
    points, axes = model.points(state), model.axes(state)
    value_in, value_out = (float(model.values(state, [p])[0]) for p in (p_in, p_out))
    words, gap = "", math.nan
    ends = [m.joint(p.name).links if p.at_joint else () for p in (p_in, p_out)]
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
