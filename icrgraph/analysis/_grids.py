"""Grids of the redundancy at one platform pose: their bounds, neighbours, and every node solved."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from icrgraph._memo import memo
from icrgraph._types import Array, Indices
from icrgraph.analysis._plans import (
    MAX_GRID_NODES,
)
from icrgraph.errors import IcrGraphError, InternalError
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__: list[str] = []   # the planners' own: nothing here is public



# -- grids of the redundancy ---------------------------------------------------------------
@dataclass(frozen=True)
class Grid:
    parameters: tuple[Parameter, ...]
    axes: tuple[Array, ...]
    wrap: tuple[bool, ...]
    steps: Array
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @memo
    def values(self) -> Array:
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def describe(self) -> str:
        parts = []
        for p, a, step, w in zip(self.parameters, self.axes, self.steps, self.wrap,
                                 strict=True):
            f = math.degrees if p.angular else float
            unit = " deg" if p.angular else ""
            parts.append(f"{p.name}: {len(a)} values, step {f(step):.4g}{unit}"
                         + (" (a full turn)" if w else
                            f", from {f(a[0]):.4g} to {f(a[-1]):.4g}{unit}"))
        return "redundancy grid " + "; ".join(parts)

    def neighbours(self) -> list[Indices]:
        """For each axis and direction, the flat index of each node's neighbour (-1 none)."""
        shape = self.shape
        index = np.arange(int(np.prod(shape))).reshape(shape)
        out = []
        for a in range(len(shape)):
            for d in (-1, 1):
                moved = np.roll(index, -d, axis=a)
                if not self.wrap[a]:
                    edge = [slice(None)] * len(shape)
                    edge[a] = slice(-1, None) if d == 1 else slice(0, 1)
                    moved[tuple(edge)] = -1
                out.append(moved.ravel())
        return out


def grid_bounds(robot: Robot, state: State, k: int) -> tuple[float, float, bool]:
    """Return the interval of redundant parameter ``k`` to grid, and whether it wraps."""
    p = robot.redundant[k]
    positions = robot.positions
    bounds = positions.range_of(p)
    if bounds is not None:
        return float(bounds[0]), float(bounds[1]), False
    if p.angular:
        here = float(positions.values(state, robot.redundant)[k])
        return here - math.pi, here + math.pi, True
    sweep = robot.self_motion(state, which=k)
    return float(sweep.values[0]), float(sweep.values[-1]), False


def redundancy_grid(robot: Robot, state: State, rate: Array,
                    counts: Sequence[int] | Indices | None) -> Grid:
    r = len(robot.redundant)
    here = robot.positions.values(state, robot.redundant)
    if counts is None:
        counts = [360] if r == 1 else [max(3, int(MAX_GRID_NODES ** (1 / r)))] * r
    counts = [int(c) for c in counts]
    if len(counts) == 1 and r > 1:
        counts = counts * r
    if len(counts) != r or min(counts) < 2 or math.prod(counts) > max(MAX_GRID_NODES, 100_000):
        raise IcrGraphError(f"the redundancy grid needs 2 or more values for each of the "
                            f"{r} redundant parameter(s), at most "
                            f"{max(MAX_GRID_NODES, 100_000):,} in all; got {counts}")
    axes, wraps, steps = [], [], []
    for k in range(r):
        low, high, wrap = grid_bounds(robot, state, k)
        span = high - low
        n = counts[k]
        step = span / n if wrap else span / (n - 1)
        if r > 1:   # several parameters: the grid's step is the rate, so neighbours connect
            step = min(step, float(rate[k]))
            wrap = wrap and step * n >= 2 * math.pi - 1e-12
        offsets = np.arange(n) - n // 2
        values = here[k] + step * offsets
        if not wrap:   # anchored at the current value, clipped to the interval
            values = here[k] + step * np.arange(math.ceil((low - here[k]) / step - 1e-9),
                                                math.floor((high - here[k]) / step + 1e-9) + 1)
            if len(values) > n:
                centre = int(np.argmin(np.abs(values - here[k])))
                lo = max(0, min(centre - n // 2, len(values) - n))
                values = values[lo: lo + n]
            if len(values) < 2:
                values = np.array([low, high])
                step = high - low
            elif robot.positions.range_of(robot.redundant[k]) is not None:
                # the ends of the declared range are nodes: a clearance largest at an end is
                # found there, not a fraction of a step short of it
                tiny = 1e-9 * step
                ends = [low] if values[0] - low > tiny and values[0] - step < low + tiny else []
                tail = [high] if high - values[-1] > tiny and values[-1] + step > high - tiny \
                    else []
                values = np.concatenate([ends, values, tail])
        axes.append(values)
        wraps.append(bool(wrap))
        steps.append(step)
    return Grid(tuple(robot.redundant), tuple(axes), tuple(wraps), np.array(steps))


def solve_grid(robot: Robot, grid: Grid, start: State, pose: Array | None,
                base: State | None) -> State:
    """Solve states at every grid node.

    From ``base`` (one state per node, the previous sample) moved to ``pose``, or all from
    ``start``; nodes that fail are reached from solved neighbours, layer by layer.
    """
    positions = robot.positions
    targets = grid.values
    n = len(targets)
    if base is None:
        states, ok = positions.solve_batch(targets, start=start)
    else:
        if pose is None:
            raise InternalError("solve_grid: a base to move needs the pose to move it to")
        states = State(base.z.copy(), base.platform.copy())
        ok = np.all(np.isfinite(base.z), axis=1)
        rows = np.flatnonzero(ok)
        if rows.size:
            moved, done = positions.solve_batch(targets[rows], poses=pose[None], start=base[rows])
            states.z[rows] = moved.z
            states.platform[rows] = moved.platform
            ok[rows[~done]] = False
        states.platform[:] = positions.platform_state(pose)
    neighbours = grid.neighbours()
    for _ in range(max(grid.shape) + 1):
        missing = np.flatnonzero(~ok)
        if not missing.size:
            break
        source = np.full(n, -1)
        for nb in neighbours:
            candidate = nb[missing]
            good = (candidate >= 0) & (source[missing] < 0)
            good[good] &= ok[candidate[good]]
            source[missing[good]] = candidate[good]
        rows = np.flatnonzero(source >= 0)
        if not rows.size:
            break
        moved, done = positions.solve_batch(targets[rows], start=states[source[rows]])
        states.z[rows[done]] = moved.z[done]
        ok[rows[done]] = True
        # a node that fails from every solved neighbour is not tried again
        if not done.any():
            break
    states.z[~ok] = np.nan
    return states
