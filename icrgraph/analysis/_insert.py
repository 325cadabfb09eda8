"""Samples inserted where a plan cannot be certified between two of its samples.

The check between samples (:mod:`icrgraph.analysis._certify`) follows the straight move of
pose and redundancy from one sample to the next. Where that move leaves an actuator's
range, comes too near a leg's singularity or cannot be shown clear, a global plan gets a
sample in the middle: the pose half-way, and the redundancy chosen among the values that
keep the rate limit on both halves (each half within half the interval's rate), of the
singularity function's sign at both ends, the best by the plan's own ranking value. The
halves are checked again, up to :data:`ROUNDS` times.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from icrgraph._types import Array
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._plans import Plan
from icrgraph.kinematics._state import State

__all__ = ["ROUNDS", "insert_samples"]

#: The most rounds of insertion (each halves the intervals still uncertified).
ROUNDS = 3
#: Redundancy values tried per parameter at an inserted sample.
VALUES = 17


def insert_samples(plan: Plan, score: Callable[[State], tuple[Array, Array]]) -> Plan:
    """Insert samples between the samples of ``plan`` that the check between samples cannot clear.

    Parameters
    ----------
    plan : Plan
        A plan of a global method.
    score : callable
        ``score(states)`` gives each configuration's ranking value (``-inf`` or NaN where it
        cannot be used) and the singularity function's sign.

    Returns
    -------
    Plan
        ``plan`` itself where it is certified or no interval could be split, else the plan
        with the samples inserted (its path, states, rates and notes; ``meta["inserted"]``
        lists the samples inserted, by their index in the new plan).
    """
    for _ in range(ROUNDS):
        certificate = plan.certificate
        if certificate.certified:
            break
        bad = [k for k, why in enumerate(certificate.reasons)
               if why and why != "a sample is not assembled"]
        middles = {k: m for k in bad if (m := _middle(plan, k, score)) is not None}
        if not middles:
            break
        plan = _with(plan, middles)
    return plan


def _middle(plan: Plan, k: int, score: Callable[[State], tuple[Array, Array]]
            ) -> State | None:
    """Return the best configuration half-way between samples ``k`` and ``k + 1`` (or None)."""
    robot = plan.robot
    params = robot.redundant
    a, b = plan.redundant[k], plan.redundant[k + 1]
    # each half within half the interval's rate: the middle's window
    half = plan.rate[k] / 2
    low, high = np.maximum(a, b) - half, np.minimum(a, b) + half
    if (low > high + 1e-12).any():
        return None
    count = VALUES if len(params) == 1 else 5
    axes = [np.linspace(lo, hi, count) if hi > lo else np.array([lo])
            for lo, hi in zip(low, high, strict=True)]
    targets = np.array(list(itertools.product(*axes)), dtype=np.float64)
    pose = plan.path.along([k], [0.5])[0]
    start = plan.states[np.full(len(targets), k)]
    found, ok = robot.positions.solve_batch(targets, poses=np.repeat(pose[None], len(targets), 0),
                                            start=start, max_step=math.radians(1))
    if not ok.any():
        return None
    rows = np.flatnonzero(ok)
    values, signs = score(found[rows])
    ends = plan.signs[[k, k + 1]]
    usable = np.isfinite(values) & (signs == ends[0]) & (signs == ends[1]) & (signs != 0)
    if not usable.any():
        return None
    best = int(rows[np.flatnonzero(usable)[np.argmax(values[usable])]])
    return found[[best]]


def _with(plan: Plan, middles: dict[int, State]) -> Plan:
    """Return ``plan`` with ``middles`` inserted after their samples (``meta["inserted"]``)."""
    poses, times = plan.path.poses, plan.path.times
    z, platform, new_poses, new_times, rates, marks = [], [], [], [], [], []
    old = set(plan.meta.get("inserted", ()))
    for k in range(len(plan)):
        z.append(plan.states.z[k])
        platform.append(plan.states.platform[k])
        new_poses.append(poses[k])
        marks.append(k in old)
        if times is not None:
            new_times.append(times[k])
        if k == len(plan) - 1:
            break
        if k in middles:
            middle = middles[k]
            z.append(middle.z[0])
            platform.append(middle.platform[0])
            new_poses.append(plan.path.along([k], [0.5])[0])
            marks.append(True)
            if times is not None:
                new_times.append((times[k] + times[k + 1]) / 2)
            rates += [plan.rate[k] / 2, plan.rate[k] / 2]
        else:
            rates.append(plan.rate[k])
    path = PlatformPath(np.array(new_poses), None if times is None else np.array(new_times),
                        plan.path.source)
    now = [i for i, m in enumerate(marks) if m]
    note = (f"{len(now)} sample(s) inserted where the move between two samples could not be "
            "certified (half-way, each half within half the rate limit): samples "
            + ", ".join(str(i) for i in now[:12]) + (", ..." if len(now) > 12 else ""))
    notes = (*(n for n in plan.notes if "sample(s) inserted" not in n), note)
    return replace(plan, path=path, states=State(np.array(z), np.array(platform)),
                   rate=np.array(rates), notes=notes, meta={**plan.meta, "inserted": tuple(now)})
