"""Planning from one platform pose to another: the path is chosen as well as the redundancy."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from icrgraph._types import Array, Bools
from icrgraph.analysis._grids import Grid, redundancy_grid, solve_grid
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._planning import Progress, check_inverse, place_start
from icrgraph.analysis._plans import (
    MAX_CONFIGURATIONS,
    Plan,
    unwrap,
)
from icrgraph.analysis._scores import scores_of
from icrgraph.errors import IcrGraphError, NoPlanError, NoRedundancyError
from icrgraph.kinematics._state import State
from icrgraph.measures import DEFAULT_MEASURE
from icrgraph.measures import measure as lookup
from icrgraph.robot._robot import Robot

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["plan_between"]


# -- point to point ------------------------------------------------------------------------
def plan_between(robot: Robot, a: Sequence[float], b: Sequence[float], *, clearance: float,
                 measure: str = DEFAULT_MEASURE, steps: int = 12, width: int = 4,
                 turns: int = 2, redundancy: int | None = None, margin: float = 0.25,
                 degrees: bool = False, inverse_clearance: float | None = None,
                 progress: Progress | None = None) -> Plan:
    """Plan a platform path from pose A to pose B and a redundancy trajectory along it.

    With clearance at least ``clearance`` everywhere, the redundancy free at both ends.

    The search runs on a lattice of poses: ``steps`` intervals from A to B (and a quarter
    as many beyond each end), ``2 * width + 1`` lines across (spaced as the steps), and
    ``2 * turns + 1`` orientations about the straight interpolation (spaced as its steps),
    times a grid of ``redundancy`` values of each redundant parameter. Configurations are
    placed by continuation from A's; a node with clearance below ``clearance`` is dropped;
    neighbours (one step in one coordinate) of the same singularity sign are joined, and
    networkx finds the shortest path (in platform travel, angles times the size).

    Parameters
    ----------
    robot : Robot
        A kinematically redundant robot, at the configuration to start from.
    a, b : (x, y, φ)
        The two poses.
    clearance : float
        The smallest clearance allowed, in the measure's unit.
    measure : str
        The clearance's measure.
    steps, width, turns : int
        The lattice of poses (see above).
    redundancy : int, optional
        Values of each redundant parameter (default 36 for one, 6 each for several).
    margin : float
        How far the lattice reaches beyond A and B, as a fraction of A-B.
    degrees : bool
        Whether φ is in degrees.
    inverse_clearance : float, optional
        The smallest distance of every leg from its inverse-kinematic singularity (file
        units): nearer nodes are dropped.
    progress : callable, optional
        Called as ``progress(done, total, label)``.

    Returns
    -------
    Plan
        With method ``"between"``; its path is the poses found.

    Raises
    ------
    NoPlanError
        If no path exists on the lattice (the message states the lattice and clearance).
    UnreachableError
        If A cannot be reached from the robot's configuration.
    NoRedundancyError
        If the robot has no kinematic redundancy.
    IcrGraphError
        If the lattice or the inverse clearance is not one the planner can use.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> a = robot.positions.platform_pose(robot.initial)
    >>> plan = plan_between(robot, a, a + [1, 0, 0], clearance=0.1, steps=4, width=1,
    ...                     turns=0)
    >>> plan.meets, plan.method
    (True, 'between')
    """
    import networkx as nx

    lookup(measure)
    if not robot.redundant:
        raise NoRedundancyError(robot.no_redundancy())
    robot.require_centres(f"a path between two poses is planned on its {measure} clearance")
    check_inverse(robot, inverse_clearance)
    pa, pb = (np.array(p, dtype=np.float64) for p in (a, b))
    if degrees:
        pa[2], pb[2] = math.radians(pa[2]), math.radians(pb[2])
    if not (np.isfinite(pa).all() and np.isfinite(pb).all()):
        raise IcrGraphError("the poses must be finite numbers x,y,phi")
    size = robot.mechanism.size
    lattice = _Lattice.between(pa, pb, size, steps, margin, width, turns)
    poses, shape, P = lattice.poses, lattice.shape, len(lattice.poses)
    extra, length, step, spacing, turn = (lattice.extra, lattice.length, lattice.step,
                                          lattice.spacing, lattice.turn)
    first = place_start(robot, PlatformPath(pa[None].repeat(2, 0)), None)
    rate = np.array([math.pi if p.angular else size for p in robot.redundant])
    if redundancy is None:
        redundancy = 36 if len(robot.redundant) == 1 else 6
    grid = redundancy_grid(robot, first, rate, [redundancy] * len(robot.redundant))
    n = len(grid.values)
    if P * n > MAX_CONFIGURATIONS:
        raise IcrGraphError(
            f"the lattice of {shape[0]} × {shape[1]} × {shape[2]} poses times {n} redundancy "
            f"values is {P * n:,} configurations, more than {MAX_CONFIGURATIONS:,}: use "
            "fewer redundancy values (redundancy=, --grid), or fewer steps")
    unknowns = first.z.shape[0]
    z = np.full((P, n, unknowns), np.nan)
    platform = np.full((P, n, 3), np.nan)
    home = int(np.ravel_multi_index((extra, width, turns), shape))
    states = solve_grid(robot, grid, first, None, None)
    z[home], platform[home] = states.z, states.platform
    _continue_over(robot, grid, first, poses, shape, home, z, platform, progress)
    flat = State(z.reshape(P * n, unknowns), platform.reshape(P * n, 3))
    values, signs = (a.reshape(P, n) for a in scores_of(robot, flat, measure,
                                                      inverse_clearance))
    keep = (values >= clearance) & (signs != 0)
    graph = _clear_graph(grid, poses, shape, keep, signs, size)
    goal = int(np.ravel_multi_index((extra + steps, width, turns), shape))
    sources = [(home, int(g)) for g in np.flatnonzero(keep[home])]
    targets = {(goal, int(g)) for g in np.flatnonzero(keep[goal])}
    resolution = (f"a lattice of {shape[0]} × {shape[1]} × {shape[2]} poses (steps "
                  f"{length * step:.4g} along, {spacing:.4g} across, "
                  f"{math.degrees(turn):.4g} deg) × {grid.describe()}")
    route = None
    if sources and targets:
        graph.add_node("A")
        graph.add_node("B")
        graph.add_edges_from(("A", s, {"weight": 0.0}) for s in sources)
        graph.add_edges_from((t, "B", {"weight": 0.0}) for t in targets)
        try:   # the nodes between A and B are (pose, grid node) pairs
            route = cast("list[tuple[int, int]]",
                         nx.shortest_path(graph, "A", "B", weight="weight")[1:-1])
        except nx.NetworkXNoPath:
            route = None
    if not route:
        raise NoPlanError(
            f"no path of {robot.mechanism.name} from A to B keeps the clearance ({measure}) "
            f"at or above {clearance:g}"
            + ("" if inverse_clearance is None else
               f" and {inverse_clearance:g} from the legs' singularities")
            + f" on {resolution}"
            + ("" if sources else ": A itself has no configuration that clear")
            + ("" if targets else ": B has no configuration that clear, reachable from A")
            + "; ask for less clearance, or a finer or wider lattice")
    chosen = State(np.stack([z[p, g] for p, g in route]),
                   np.stack([platform[p, g] for p, g in route]))
    found_path = PlatformPath(poses[[p for p, _ in route]], None, "plan_between")
    rates = np.abs(np.diff(unwrap(robot.positions.values(chosen, robot.redundant),
                                   robot.redundant), axis=0))
    limit = np.broadcast_to(np.maximum(rates.max(axis=0, initial=0.0), grid.steps),
                            (max(len(route) - 1, 1), len(robot.redundant)))
    return Plan(robot=robot, path=found_path, method="between", measure=measure,
                clearance=float(clearance), states=chosen, rate=np.array(limit),
                notes=(resolution, f"{len(route)} nodes on the path found"),
                inverse_clearance=inverse_clearance)


@dataclass(frozen=True)
class _Lattice:
    """Poses around the segment from A to B: along it, across it and turned."""

    poses: Array
    shape: tuple[int, int, int]
    extra: int
    length: float
    step: float
    spacing: float
    turn: float

    @classmethod
    def between(cls, pa: Array, pb: Array, size: float, steps: int, margin: float,
                width: int, turns: int) -> _Lattice:
        along = pb - pa
        length = float(np.hypot(along[0], along[1]))
        if length < 1e-9 * size and abs(along[2]) < 1e-12:
            raise IcrGraphError("A and B are the same pose: there is nothing to plan")
        across = (np.array([-along[1], along[0], 0.0]) / length if length > 1e-9 * size
                  else np.array([0.0, 1.0, 0.0]))
        step = 1.0 / steps
        extra = max(0, round(margin * steps))
        s_values = np.arange(-extra, steps + extra + 1) * step
        spacing = max(length, 0.1 * size) * step
        t_values = np.arange(-width, width + 1) * spacing
        turn = max(abs(float(along[2])) * step, math.radians(2))
        w_values = np.arange(-turns, turns + 1) * turn
        lattice = np.array([(s, t, w) for s in s_values for t in t_values for w in w_values])
        poses = pa[None] + lattice[:, :1] * along[None] + lattice[:, 1:2] * across[None]
        poses[:, 2] += lattice[:, 2]
        shape = (len(s_values), len(t_values), len(w_values))
        return cls(poses, shape, extra, length, step, spacing, turn)


def _continue_over(robot: Robot, grid: Grid, first: State, poses: Array,
                   shape: tuple[int, int, int], home: int, z: Array, platform: Array,
                   progress: Progress | None) -> None:
    """Solve every node of the lattice by continuation, breadth first from A (in place)."""
    P = len(poses)
    index = np.arange(P).reshape(shape)
    done = np.zeros(P, dtype=bool)
    done[home] = True
    frontier = [home]
    solved = 1
    while frontier:
        nxt: list[int] = []
        for node in frontier:
            i = np.unravel_index(node, shape)
            for axis in range(3):
                for d in (-1, 1):
                    j = list(i)
                    j[axis] += d
                    if not 0 <= j[axis] < shape[axis]:
                        continue
                    other = int(index[tuple(j)])
                    if done[other]:
                        continue
                    done[other] = True
                    base = State(z[node], platform[node])
                    found = solve_grid(robot, grid, first, poses[other], base)
                    z[other], platform[other] = found.z, found.platform
                    nxt.append(other)
                    solved += 1
        frontier = nxt
        if progress is not None:
            progress(solved, P, "between: configurations")


def _clear_graph(grid: Grid, poses: Array, shape: tuple[int, int, int], keep: Bools,
                 signs: Array, size: float) -> nx.Graph[Any]:
    """Build the graph of the clear nodes: redundancy moves at a pose, pose moves with it held."""
    import networkx as nx

    P = len(poses)
    index = np.arange(P).reshape(shape)
    graph: nx.Graph[Any] = nx.Graph()
    nb = grid.neighbours()
    weight_r = 1e-3 * size
    for p in range(P):
        good = np.flatnonzero(keep[p])
        graph.add_nodes_from((p, int(g)) for g in good)
        for m in nb:   # redundancy moves at one pose
            other = m[good]
            ok = (other >= 0)
            ok[ok] &= keep[p, other[ok]] & (signs[p, other[ok]] == signs[p, good[ok]])
            graph.add_edges_from(((p, int(g)), (p, int(o)), {"weight": weight_r})
                                 for g, o in zip(good[ok], other[ok], strict=True))
        i = np.unravel_index(p, shape)
        for axis in range(3):   # pose moves, the redundancy held
            j = list(i)
            j[axis] += 1
            if j[axis] >= shape[axis]:
                continue
            q = int(index[tuple(j)])
            both = np.flatnonzero(keep[p] & keep[q] & (signs[p] == signs[q]))
            travel = float(np.hypot(*(poses[q, :2] - poses[p, :2])) + size * abs(
                poses[q, 2] - poses[p, 2]))
            graph.add_edges_from(((p, int(g)), (q, int(g)), {"weight": travel}) for g in both)
    return graph
