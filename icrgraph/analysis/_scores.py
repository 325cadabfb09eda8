"""Scoring configurations for the planners: a clearance, the singularity function's sign, J.

The clearance of a configuration is a measure of the registry (or 1/cond(J) for the jacobian
method), ``-inf`` where it cannot be used; with ``legs``, the smaller of it and the nearest
leg's distance to its inverse singularity in the robot's unit frame.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.analysis._certify import nearest_leg
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__ = ["JACOBIAN", "both_kinds", "plan_jacobian", "scores_and_legs", "scores_of"]

#: The clearance name of the jacobian method.
JACOBIAN = "reciprocal_condition"
_CHUNK = 50_000


def plan_jacobian(robot: Robot, states: State) -> Any:
    from icrgraph.kinematics._jacobian import JacobianIndices

    ok = np.flatnonzero(np.isfinite(states.z).all(axis=1))
    count = len(states)
    det, rc, vol = (np.full(count, np.nan) for _ in range(3))
    shape: tuple[int, int] = (0, 0)
    reference, length = "", 1.0
    for block in np.array_split(ok, max(1, math.ceil(len(ok) / _CHUNK))):
        if block.size == 0:
            continue
        found = robot.jacobian(states[block])
        det[block] = found.determinant
        rc[block] = found.reciprocal_condition
        vol[block] = found.volume
        shape, reference, length = found.shape, found.reference, found.length
    return JacobianIndices(det, rc, vol, shape, length, reference)


def scores_of(robot: Robot, states: State, name: str | None = None,
              inverse: float | None = None, *, legs: bool = False) -> tuple[Array, Array]:
    """Score every state by clearance ``name`` and sign its singularity function.

    The clearance is ``-inf`` where undefined, unassembled or out of range, and NaN with ``inverse``
    where nearer than that to a leg's singularity (none asked: all ``-inf``); the sign is 0 where
    not assembled. The joint positions are computed once per block.

    With ``legs``, the clearance is the smaller of the two kinds: the measure (the forward kind)
    and the nearest leg's distance to its inverse singularity in the robot's unit frame (the
    file's length over the frame's scale, the length the ICR measures are scaled by).
    """
    values, signs, _ = scores_and_legs(robot, states, name, inverse, legs=legs)
    return values, signs


def scores_and_legs(robot: Robot, states: State, name: str | None = None,
                    inverse: float | None = None, *, legs: bool = False
                    ) -> tuple[Array, Array, Array]:
    """Return :func:`scores_of`, with the measure alone (the forward kind) as a third array.

    Without ``legs``, the first and the third are the same.
    """
    positions = robot.positions
    values = np.full(len(states), -np.inf)
    forward = np.full(len(states), -np.inf)
    signs = np.zeros(len(states))
    ok = np.flatnonzero(np.isfinite(states.z).all(axis=1))
    # small blocks: the constraint matrices of one block stay in cache
    for block in np.array_split(ok, max(1, math.ceil(len(ok) / 8192))):
        if not block.size:
            continue
        part = states[block]
        points, axes = positions.points(part), positions.axes(part)
        signs[block] = np.sign(np.nan_to_num(robot.singularity_function(points, axes)))
        if name is None:
            continue
        if name == JACOBIAN:
            found = np.asarray(robot.jacobian(part).reciprocal_condition)
        else:
            found = robot.measure(points, axes, measures=[name]).values[name]
        found = np.where(positions.in_range(part), found, np.nan)
        found = np.where(np.isfinite(found), found, -np.inf)
        nearest = (nearest_leg(robot, points, axes)
                   if inverse is not None or legs else None)
        if inverse is not None and nearest is not None:
            # too near a leg's singularity: not a node to use (NaN)
            near = ~(nearest >= inverse)
            found = np.where(near & np.isfinite(found), np.nan, found)
        forward[block] = found
        values[block] = found if nearest is None or not legs else both_kinds(robot, found,
                                                                              nearest)
    return values, signs, forward


def both_kinds(robot: Robot, forward: Array, nearest: Array) -> Array:
    """Return the smaller of the forward kind and the nearest leg's distance, in the unit frame.

    ``forward`` (a measure, in the robot's unit frame) where it or the leg's distance (the
    file's length, divided by the frame's scale) is not finite: a state that cannot be used
    stays so, and a robot without a geometric leg keeps its measure.
    """
    legs = nearest / robot.jacobians.mechanism_frame[2]
    return np.asarray(np.where(np.isfinite(forward) & np.isfinite(legs),
                               np.minimum(forward, legs), forward), dtype=np.float64)
