"""Checking a plan between its samples: det J's sign and the legs, by adaptive bisection.

Along each interval (the straight move of pose and redundancy from one sample to the next),
the singularity function (det J up to a positive factor) and the nearest leg's distance to
its inverse singularity are evaluated at the interval's samples and at the configurations the
plan checks between them (:meth:`Plan.fine_states`: solved once, for the clearance too), and
each stretch between two of them is *clear* when both values at its ends are
farther from zero than the function can move across it: ``min |f(a)|, |f(b)| > SAFETY × L ×
(b - a) / 2``, ``L`` the largest slope of ``f`` measured over the stretch and its two
neighbours. A stretch that is not clear is halved (every unclear stretch of the plan in one
batch of solves), down to :data:`DEPTH` halvings. A sign change of the singularity function,
a configuration that does not assemble or leaves an actuator's range, or a stretch still
unclear at the last depth leaves the interval uncertified, with the reason.

This is a check by refinement, not a proof: a slope measured from samples bounds the function
only where it varies no faster between them than it does about them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from icrgraph._types import Array, Bools, Indices
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__ = ["DEPTH", "SAFETY", "Certificate", "Interpolated", "certify", "nearest_leg"]

#: The most halvings of a stretch: the finest stretch is 1 / (BETWEEN × 2 ** DEPTH) of an
#: interval (:data:`Plan.BETWEEN` stretches to start with).
DEPTH = 7
#: How much farther from zero than the measured slope allows a stretch's ends must be.
SAFETY = 2.0


class Interpolated(Protocol):
    """What is checked: a plan's robot, its states, and the moves between them."""

    @property
    def robot(self) -> Robot:
        """The robot."""

    @property
    def states(self) -> State:
        """The states at the samples."""

    def __len__(self) -> int:
        """Return how many samples there are."""

    #: The stretches each interval is checked in before any halving.
    BETWEEN: int

    def along_states(self, k: Indices, t: Array, start: State) -> State:
        """Return the states at fraction ``t`` of the moves from samples ``k``."""

    def fine_states(self, intervals: Indices) -> State:
        """Return the samples and the configurations between them of ``intervals``."""


@dataclass(frozen=True)
class Certificate:
    """What the check between samples found, interval by interval.

    Attributes
    ----------
    clear : ndarray of bool, shape (samples - 1,)
        Whether each interval was shown clear.
    reasons : tuple of str
        Why each interval is not ('' where it is).
    nearest_leg : ndarray, shape (samples - 1,)
        The smallest distance of a leg from its inverse singularity over the configurations
        checked in each interval, its samples included (NaN where none has one).
    evaluations : int
        The configurations solved and evaluated for the check.
    finest : float
        The shortest stretch checked, as a fraction of an interval.
    """

    clear: Bools
    reasons: tuple[str, ...]
    nearest_leg: Array
    evaluations: int
    finest: float

    @property
    def certified(self) -> bool:
        """Whether every interval was shown clear."""
        return bool(self.clear.all())

    @property
    def reason(self) -> str:
        """The first interval that is not clear and why ('' for a certified plan)."""
        for k, why in enumerate(self.reasons):
            if why:
                return f"between samples {k} and {k + 1}: {why}"
        return ""


def certify(plan: Interpolated) -> Certificate:
    """Check between each two samples of ``plan`` that det J keeps its sign and no leg is met.

    Parameters
    ----------
    plan : Plan
        A plan (anything with its robot, states and :meth:`Plan.along_states`).

    Returns
    -------
    Certificate
        Each interval clear or not, with the reason.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath, plan_path
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> pose = robot.positions.platform_pose(robot.initial)
    >>> path = PlatformPath(pose + np.linspace(0, 0.2, 4)[:, None] * [1, 0, 0])
    >>> certify(plan_path(robot, path, method="fixed")).certified
    True
    """
    count = len(plan) - 1
    reasons = [""] * max(count, 0)
    if count < 1:
        return Certificate(np.ones(0, dtype=bool), (), np.zeros(0), 0, 1.0)
    ok = np.all(np.isfinite(plan.states.z), axis=1)
    for gap in np.flatnonzero(~(ok[:-1] & ok[1:])):
        reasons[gap] = "a sample is not assembled"
    intervals = np.flatnonzero(ok[:-1] & ok[1:])
    first = plan.BETWEEN
    # every interval's samples and the configurations between them, as the plan solved them
    k = np.repeat(intervals, first + 1)
    t = np.tile(np.arange(first + 1) / first, intervals.size)
    fine = plan.fine_states(intervals)
    values, good = _measured(plan, fine)
    z, platform = fine.z, fine.platform
    evaluations = len(k)
    legs = np.full(count, np.inf)
    np.fmin.at(legs, k, np.where(good, values[:, 1], np.nan))
    # stretches: (interval, t0, t1, f at t0 and t1 (2 functions), the state at t0), level by
    # level
    a = (np.arange(len(k)) % (first + 1)) < first
    stretch_k, t0, t1 = k[a], t[a], t[a] + 1.0 / first
    f0, f1 = values[a], values[np.flatnonzero(a) + 1]
    g0, g1 = good[a], good[np.flatnonzero(a) + 1]
    z0, p0 = z[a], platform[a]
    slope = _slopes(stretch_k, f0, f1, t1 - t0)
    finest = 1.0 / first
    for depth in range(DEPTH + 1):
        bad = ~(g0 & g1)
        for i in np.unique(stretch_k[bad]):
            reasons[i] = reasons[i] or ("a configuration between them does not assemble or "
                                        "leaves an actuator's range")
        sign = np.sign(f0[:, 0]) * np.sign(f1[:, 0])
        for i in np.unique(stretch_k[~bad & (sign < 0)]):
            reasons[i] = reasons[i] or "det J changes sign (a singularity is crossed)"
        near = np.minimum(np.abs(f0), np.abs(f1))
        width = (t1 - t0)[:, None]
        # a leg's distance that is undefined (no leg) does not hold a stretch back
        unclear = ~bad & (sign >= 0) & np.any(
            np.isfinite(near) & ~(near > SAFETY * slope * width / 2), axis=1)
        settled = np.array([bool(reasons[i]) for i in stretch_k], dtype=bool)
        unclear &= ~settled
        if not unclear.any():
            break
        if depth == DEPTH:
            for i in np.unique(stretch_k[unclear]):
                reasons[i] = reasons[i] or (
                    "det J or a leg's distance comes too near zero to be shown clear at "
                    f"1/{round(1 / finest)} of the interval")
            break
        rows = np.flatnonzero(unclear)
        mid = (t0[rows] + t1[rows]) / 2
        moved = plan.along_states(stretch_k[rows], mid, State(np.ascontiguousarray(z0[rows]),
                                                              np.ascontiguousarray(p0[rows])))
        fm, gm = _measured(plan, moved)
        evaluations += len(rows)
        np.fmin.at(legs, stretch_k[rows], np.where(gm, fm[:, 1], np.nan))
        finest = float((t1[rows] - t0[rows]).min()) / 2
        stretch_k = np.concatenate([stretch_k[rows], stretch_k[rows]])
        t0, t1 = np.concatenate([t0[rows], mid]), np.concatenate([mid, t1[rows]])
        f0, f1 = np.concatenate([f0[rows], fm]), np.concatenate([fm, f1[rows]])
        g0, g1 = np.concatenate([g0[rows], gm]), np.concatenate([gm, g1[rows]])
        kept = np.all(np.isfinite(moved.z), axis=1, keepdims=True)   # else as this one started
        z0 = np.concatenate([z0[rows], np.where(kept, moved.z, z0[rows])])
        p0 = np.concatenate([p0[rows], np.where(kept, moved.platform, p0[rows])])
        slope = np.maximum(_slopes(stretch_k, f0, f1, t1 - t0),
                           np.concatenate([slope[rows], slope[rows]]))
    clear = np.array([not why for why in reasons], dtype=bool)
    return Certificate(clear, tuple(reasons), np.where(np.isfinite(legs), legs, np.nan),
                       evaluations, finest)


def _measured(plan: Interpolated, state: State) -> tuple[Array, Bools]:
    """Return the singularity function and the nearest leg's distance ``(K, 2)`` of ``state``.

    With whether each configuration assembles within the ranges.
    """
    robot = plan.robot
    good: Bools = np.all(np.isfinite(state.z), axis=1)
    values = np.full((len(state), 2), np.nan)
    rows = np.flatnonzero(good)
    if rows.size:
        part = state[rows]
        points, axes = robot.positions.points(part), robot.positions.axes(part)
        values[rows, 0] = robot.singularity_function(points, axes)
        values[rows, 1] = nearest_leg(robot, points, axes)
        inside = np.asarray(robot.positions.in_range(part), dtype=bool)
        good[rows] = inside & np.isfinite(values[rows, 0])
    return values, good


def _slopes(k: Indices, f0: Array, f1: Array, width: Array) -> Array:
    """Each stretch's slope ``(S, 2)``, the largest of its own and its neighbours' in order."""
    own = np.abs(f1 - f0) / width[:, None]
    own = np.where(np.isfinite(own), own, 0.0)
    out = own.copy()
    same_before = np.r_[False, k[1:] == k[:-1]]
    out[1:] = np.where(same_before[1:, None], np.maximum(out[1:], own[:-1]), out[1:])
    same_after = np.r_[k[:-1] == k[1:], False]
    out[:-1] = np.where(same_after[:-1, None], np.maximum(out[:-1], own[1:]), out[:-1])
    return out


def nearest_leg(robot: Robot, points: Array, axes: Array) -> Array:
    """Return the nearest leg's distance to an inverse-kinematic singularity ``(N,)``.

    NaN where no leg has a geometric distance or the configuration is undefined.
    """
    with warnings.catch_warnings():   # a row of NaN stays NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.asarray(np.nanmin(robot.leg_distances(points, axes), axis=-1))
