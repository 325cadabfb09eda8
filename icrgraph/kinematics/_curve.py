"""The configuration curve of a mobility-1 linkage, traced by arc length.

Driving a linkage by one joint variable stops where that variable turns back (a rocker at the
end of its swing): the curve goes on, but not as a function of it. Traced by its own arc length
(pseudo-arclength continuation: a step along the tangent, then Newton's method on the joint
equations and on the plane normal to the tangent), the curve passes those folds, and a closed
assembly branch is followed all the way round. Where the tangent is not one direction (a
singular configuration of the linkage, where branches cross) the trace stops and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from icrgraph._types import Array, Bools
from icrgraph.errors import UnreachableError
from icrgraph.kinematics._equations import null_basis
from icrgraph.kinematics._state import State

__all__ = ["Curve", "refine_on_curve", "step_length", "trace_curve"]

#: The largest step along the curve, in the model's frame (a fraction of the size, or radians).
STEP = 0.05
#: The most points a trace takes (a closed curve of length 100 sizes at the largest step).
MAX_POINTS = 5000


@dataclass(frozen=True)
class Curve:
    """A traced configuration curve.

    Attributes
    ----------
    states : list of State
        The configurations along it, in order, each a step (at most :data:`STEP`) from the last.
    tangents : ndarray, shape (len(states), n)
        The unit tangent at each, all oriented the same way along the curve.
    closed : bool
        Whether the trace came back to its start (the whole assembly branch).
    ends : tuple of str
        Why each end stopped, where it is not closed ("singular configuration", "no
        assembly", "the most points").

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> curve = trace_curve(PositionModel(icrgraph.load("fourbar"), driven=True))
    >>> curve.closed, curve.ends, curve.tangents.shape[0] == len(curve.states)
    (True, (), True)
    """

    states: list[State]
    tangents: Array
    closed: bool
    ends: tuple[str, ...]


def _tangent(model: object, state: State) -> Array | None:
    """Return the unit tangent at ``state``, or None where it is not one direction."""
    _, jac = model.equations.local_constraints(  # type: ignore[attr-defined]
        *model.placement.as_batch(state))  # type: ignore[attr-defined]
    return _null_direction(jac[0], len(np.atleast_1d(state.z)))


def _null_direction(jac: Array, unknowns: int) -> Array | None:
    """Return the unit direction the joint equations leave free (None: not one direction)."""
    basis = null_basis(jac, unknowns)
    return basis[:, 0] if basis.shape[1] == 1 else None


def _correct(model: object, z: Array, platform: Array, tangent: Array, anchor: Array,
             iterations: int = 12) -> tuple[Array, Array] | None:
    """Return the point of the curve on the plane through ``anchor`` normal to ``tangent``.

    Newton's method on the joint equations and the plane; None where it does not converge.
    """
    equations = model.equations  # type: ignore[attr-defined]
    for _ in range(iterations):
        residual, jac = equations.local_constraints(z[None], platform[None])
        residual, jac = residual[0], jac[0]
        system = np.vstack([jac, tangent[None]])
        right = np.concatenate([residual, [tangent @ (z - anchor)]])
        if not np.all(np.isfinite(system)) or not np.all(np.isfinite(right)):
            return None
        try:
            delta = np.linalg.solve(system, right)
        except np.linalg.LinAlgError:
            return None
        z = z - delta
        if np.linalg.norm(delta) <= 1e-10 and np.abs(residual).max() <= 1e-10:   # (unit frame)
            return z, jac   # (Newton's step this small: z is right to rounding)
    residual, jac = equations.local_constraints(z[None], platform[None])
    return (z, jac[0]) if np.abs(residual).max() <= 1e-10 else None


def trace_curve(model: object, start: State | None = None, *, step: float = STEP,
                max_points: int = MAX_POINTS) -> Curve:
    """Trace the configuration curve of a mobility-1 linkage through ``start``, both ways.

    Parameters
    ----------
    model : PositionModel
        The linkage's position model, driven (``PositionModel(m, driven=True)``).
    start : State, optional
        Where to start (default: the file's configuration).
    step : float
        The largest step, in the model's frame.
    max_points : int
        The most points.

    Returns
    -------
    Curve
        The states in order along the curve.

    Raises
    ------
    UnreachableError
        If the start is a singular configuration (its tangent is not one direction).

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> curve = trace_curve(PositionModel(icrgraph.load("fourbar"), driven=True))
    >>> curve.closed, len(curve.states) > 50
    (True, True)
    """
    start = model.initial if start is None else start  # type: ignore[attr-defined]
    first = _tangent(model, start)
    if first is None:
        raise UnreachableError("the configuration is singular (the linkage can move more than "
                               "one way there): no single curve to follow from it")
    ahead, end_ahead, closed = _walk(model, start, first, step, max_points)
    if closed:
        states = [start] + [s for s, _ in ahead]
        tangents = np.array([first] + [t for _, t in ahead])
        return Curve(states, tangents, True, ())
    behind, end_behind, _ = _walk(model, start, -first, step, max_points - len(ahead))
    states = [s for s, _ in reversed(behind)] + [start] + [s for s, _ in ahead]
    tangents = np.array([-t for _, t in reversed(behind)] + [first] + [t for _, t in ahead])
    return Curve(states, tangents, False, (end_behind, end_ahead))


def _walk(model: object, start: State, tangent: Array, step: float,
          max_points: int) -> tuple[list[tuple[State, Array]], str, bool]:
    """Step along the curve from ``start`` in the direction ``tangent``."""
    platform = np.asarray(start.platform, dtype=np.float64)
    z0 = np.asarray(start.z, dtype=np.float64)
    z, t, h = z0, tangent, step
    out: list[tuple[State, Array]] = []
    travelled = 0.0
    while len(out) < max_points:
        corrected = _correct(model, z + h * t, platform, t, z + h * t)
        turned = None if corrected is None else _null_direction(corrected[1], len(z0))
        if corrected is None or turned is None or np.linalg.norm(corrected[0] - z) > 2 * h:
            h /= 2
            if h < 1e-6 * step:
                return out, ("singular configuration" if corrected is not None else
                             "no assembly"), False
            continue
        found = corrected[0]
        if turned @ t < 0:
            turned = -turned
        travelled += float(np.linalg.norm(found - z))
        # back at the start (a body a whole turn on is where it was), from the side it left:
        # the whole closed branch
        back = step_length(model, start, State(found, platform))
        if travelled > 4 * step and back < 0.75 * h and turned @ tangent > 0:
            return out, "", True
        z, t = found, turned
        out.append((State(z, platform), t))
        h = min(step, 1.5 * h)
    return out, "the most points", False


def step_length(model: object, first: State, second: State) -> float:
    """Return the distance between two states of a curve, a body a whole turn on unmoved.

    The step a closed curve's last state takes back to its first (whose bodies' angles differ
    by whole turns) is a step like the others.
    """
    z0, z1 = np.asarray(first.z, dtype=np.float64), np.asarray(second.z, dtype=np.float64)
    gap = z1 - z0
    angular = _angular(model, len(z0))
    gap[angular] = (gap[angular] + math.pi) % (2 * math.pi) - math.pi
    return float(np.linalg.norm(gap))


def _angular(model: object, unknowns: int) -> Bools:
    """Which unknowns are angles (each moving body's turn, the third of its pose)."""
    moving = len(model.placement.body_slot)  # type: ignore[attr-defined]
    flags = np.zeros(unknowns, dtype=bool)
    flags[2:3 * moving:3] = True
    return flags


def refine_on_curve(model: object, state: State, tangent: Array, length: float,
                    sign: float, rate: object, iterations: int = 60) -> State:
    """Bisect the arc from ``state`` (tangent ``tangent``) of ``length`` for a root of ``rate``.

    ``rate(state, tangent)`` has the sign ``sign`` at ``state`` and the other at the arc's end;
    the state where it changes sign is returned (to about 1e-13 of the size along the arc).
    """
    platform = np.asarray(state.platform, dtype=np.float64)
    z0 = np.asarray(state.z, dtype=np.float64)
    low, high = 0.0, length
    best = state
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        corrected = _correct(model, z0 + middle * tangent, platform, tangent,
                             z0 + middle * tangent)
        if corrected is None:
            high = middle
            continue
        trial = State(corrected[0], platform)
        t = _null_direction(corrected[1], len(z0))
        if t is None:
            return trial
        if t @ tangent < 0:
            t = -t
        value = rate(trial, t)  # type: ignore[operator]
        if math.isfinite(value) and value * sign > 0:
            low = middle
        else:
            high, best = middle, trial
        if high - low <= 1e-13:
            break
    return best
