"""How far each configuration of a plan is from a singularity along its self-motion.

A plan's clearance says how far the platform-base centres are from coinciding; its *margin*
says how much error of the redundancy it stands: the distance, along the self-motion (each
redundant parameter moved alone, the pose and the other parameters held), to the nearest
configuration where the singularity function changes sign or the robot stops assembling.
It is what a controller that misses its redundancy target by a little risks, and it is the
same for every planner, whatever index it maximises, so it compares them fairly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from icrgraph._types import Array
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__ = ["MARGIN_STEPS", "Margins", "margin_reach", "self_motion_margins"]

#: The steps each side of a configuration at which its self-motion is followed.
MARGIN_STEPS = 20


def margin_reach(robot: Robot) -> Array:
    """Return how far each redundant parameter's self-motion is followed: 10°, or 10% of the size.

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot.

    Returns
    -------
    ndarray, shape (r,)
        Radians for an angle, the file's units for a length.

    Examples
    --------
    >>> import icrgraph, math
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> round(math.degrees(float(margin_reach(robot)[0])), 6)
    10.0
    """
    return np.array([math.radians(10) if p.angular else 0.1 * robot.mechanism.size
                     for p in robot.redundant], dtype=np.float64)


@dataclass(frozen=True)
class Margins:
    """The distance to the nearest singularity along the self-motion, per sample and side.

    Attributes
    ----------
    below, above : ndarray, shape (N, r)
        Per redundant parameter, the distance down and up its self-motion (radians or
        lengths), ``reach`` where none lies within it, 0 at a configuration that is itself
        singular or not assembled.
    reach : ndarray, shape (r,)
        How far each was followed.
    """

    below: Array
    above: Array
    reach: Array

    @property
    def smallest(self) -> Array:
        """The margin of each sample ``(N,)``: its nearest singularity, in reach units.

        Each distance divided by its parameter's reach, so that an angle and a length compare
        (1: none within reach along any parameter).
        """
        scaled = np.minimum(self.below, self.above) / self.reach[None]
        return np.asarray(scaled.min(axis=1), dtype=np.float64)

    def distance(self) -> Array:
        """Return each sample's smallest distance along any parameter ``(N,)``, in its unit."""
        return np.asarray(np.minimum(self.below, self.above).min(axis=1), dtype=np.float64)


def self_motion_margins(robot: Robot, states: State, *, reach: Array | None = None,
                        steps: int = MARGIN_STEPS) -> Margins:
    """Follow each configuration's self-motion both ways to its nearest singularity.

    Each redundant parameter is moved alone, the pose and the others held, by continuation
    in ``steps`` equal steps up to ``reach`` each side, every configuration solved from the
    one before (so the branch is kept). The nearest singularity is where the singularity
    function first changes sign, placed by linear interpolation between the two
    configurations that bracket it (an error of second order in the step), or the last
    configuration that assembles, where the next does not.

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot.
    states : State
        The configurations ``(N, ...)``.
    reach : ndarray, shape (r,), optional
        How far to follow each parameter (default :func:`margin_reach`).
    steps : int
        Steps each side.

    Returns
    -------
    Margins
        The distances below and above.

    Examples
    --------
    >>> import icrgraph, math
    >>> from icrgraph.kinematics import State
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> m = self_motion_margins(robot, State.stack([robot.initial]), reach=[math.radians(60)])
    >>> [round(math.degrees(float(v)), 1) for v in (m.below[0, 0], m.above[0, 0])]
    [34.5, 17.8]
    """
    positions = robot.positions
    params = robot.redundant
    r, N = len(params), len(states)
    reach = margin_reach(robot) if reach is None else np.asarray(reach, dtype=np.float64)
    below, above = np.zeros((N, r)), np.zeros((N, r))
    ok = np.isfinite(states.z).all(axis=1)
    if not ok.any() or not r:
        return Margins(below, above, reach)
    live = np.flatnonzero(ok)
    base = states[live]
    f0 = robot.singularity_function(positions.points(base), positions.axes(base))
    s0 = np.sign(f0)
    values = positions.values(base, params)
    n = len(live)
    # both sides of every configuration in one march: rows [0, n) go down, [n, 2n) up
    both = State(np.concatenate([base.z, base.z]), np.concatenate([base.platform,
                                                                   base.platform]))
    side = np.repeat([-1.0, 1.0], n)
    s2, f2, v2 = np.tile(s0, 2), np.tile(f0, 2), np.tile(values, (2, 1))
    for a in range(r):
        found = _march(robot, both, v2, f2, s2, side, a, reach[a] / steps, steps)
        found = np.where(np.isnan(found), reach[a], found)
        below[live, a], above[live, a] = found[:n], found[n:]
    return Margins(below, above, reach)


def _march(robot: Robot, start: State, values: Array, f0: Array, s0: Array, side: Array,
           a: int, h: float, steps: int) -> Array:
    """Follow parameter ``a`` from each of ``start`` by ``side * h`` a step, to a sign change.

    The distance to each one's first (NaN where none within ``steps``; 0 where the start is
    singular).
    """
    positions = robot.positions
    n = len(start)
    current, previous = start, None
    f_prev = f0.copy()
    found = np.where(s0 == 0, 0.0, np.nan)
    for i in range(1, steps + 1):
        open_ = np.isnan(found)
        if not open_.any():
            break
        targets = values.copy()
        targets[:, a] += side * h * i
        moved, assembled = positions.solve_batch(targets, start=current, max_step=h,
                                                 previous=previous)
        f = np.full(n, np.nan)
        if assembled.any():
            good = np.flatnonzero(assembled)
            part = moved[good]
            f[good] = robot.singularity_function(positions.points(part), positions.axes(part))
        lost = open_ & ~(assembled & np.isfinite(f))
        found[lost] = h * (i - 1)
        flip = open_ & ~lost & (np.sign(f) != s0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = f_prev[flip] / (f_prev[flip] - f[flip])
        found[flip] = h * (i - 1 + np.clip(np.nan_to_num(t, nan=1.0), 0.0, 1.0))
        # the marched ones go on from their new configuration, the others stay
        keep = np.isnan(found)
        z = np.where(keep[:, None], moved.z, current.z)
        platform = np.where(keep[:, None], moved.platform, current.platform)
        previous, current = current, State(z, platform)
        f_prev = np.where(keep, f, f_prev)
    return found
