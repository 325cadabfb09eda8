"""A robot's self-motion: the direction it moves, the centres' speeds, its arcs."""

from __future__ import annotations

import math
from functools import cached_property
from typing import Any

import numpy as np

from icrgraph._types import Array
from icrgraph.errors import NoRedundancyError, UnreachableError
from icrgraph.geometry import canonical
from icrgraph.kinematics._state import State
from icrgraph.robot._core import RobotCore
from icrgraph.robot._evaluator import Evaluator
from icrgraph.robot._jacobians import Jacobians
from icrgraph.robot._results import MAX_REFINED, SINGULAR_RCOND, Arc, SelfMotion, bracketed_root

__all__ = ["Motion"]



class Motion:
    """A robot's self-motion: its direction, the centres' speeds, the singularity-free arc.

    Attributes
    ----------
    robot : RobotCore
        The robot (its data).
    evaluator : Evaluator
        The robot's evaluator.
    jacobians : Jacobians
        The robot's jacobians.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> type(robot.motion).__name__
    'Motion'
    """

    def __init__(self, robot: RobotCore, evaluator: Evaluator, jacobians: Jacobians) -> None:
        self.robot = robot
        self.evaluator = evaluator
        self.jacobians = jacobians

    @cached_property
    def lambda_kernel(self) -> Any:
        """The compiled λ step (:data:`~icrgraph.backend._launch.LAMBDA`, shared by every robot).

        None where the centres have no compiled form.
        """
        from icrgraph.backend._launch import LAMBDA

        return None if self.evaluator.trace is None else LAMBDA

    def self_motion(self, state: State | None = None, *, which: int = 0,
                    step: float | None = None, span: float | None = None) -> SelfMotion:
        """Follow the self-motion both ways from ``state`` along redundant parameter ``which``.

        Any others held, until it cannot be assembled, or half a turn each way (angles), or ``span``
        each way (lengths and slides, default twice the size).

        Parameters
        ----------
        state : State, optional
            Where to start (default: the file's configuration).
        which : int
            The redundant parameter followed.
        step : float, optional
            The step (default 1 degree, or 1% of the size).
        span : float, optional
            How far each way.

        Returns
        -------
        SelfMotion
            The values, states and range flags along it.

        Raises
        ------
        NoRedundancyError
            If the robot has no kinematic redundancy.

        Examples
        --------
        >>> import icrgraph
        >>> sweep = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).self_motion()
        >>> sweep.parameter.name, len(sweep.values)
        ('P3', 361)
        """
        robot = self.robot
        positions = robot.positions
        if not robot.redundant:
            raise NoRedundancyError(self.no_redundancy())
        state = robot.initial if state is None else state
        parameter = robot.redundant[which]
        size = robot.mechanism.size
        if step is None:
            step = math.radians(1.0) if parameter.angular else 0.01 * size
        if span is None:
            span = math.pi if parameter.angular else 2.0 * size
        here = positions.values(state, robot.redundant)
        start_value = float(here[which])
        count = int(span / step)
        # radians for an angle, a fraction of the size for a length (as solve_batch reads it)
        max_step = min(step, math.radians(5)) if parameter.angular else 0.05
        # Both ways at once, each sample solved from the two before it (a secant prediction,
        # see solve_batch: a couple of Newton iterations a sample): the branch a sweep step by
        # step follows, a side stopping where it can no longer be assembled.
        sides = [-1.0, 1.0]
        found: list[list[State]] = [[], []]
        current = State(np.stack([state.z, state.z]), np.stack([state.platform] * 2))
        previous = None
        for k in range(1, count + 1):
            targets = np.repeat(here[None], len(sides), axis=0)
            targets[:, which] = [start_value + side * k * step for side in sides]
            batch, ok = positions.solve_batch(targets, start=current, max_step=max_step,
                                              previous=previous)
            for row, side in enumerate(sides):
                if ok[row]:
                    found[side > 0].append(State(batch.z[row], batch.platform[row]))
            previous = current
            if not ok.all():
                sides = [side for side, good in zip(sides, ok, strict=True) if good]
                if not sides:
                    break
                batch = State(batch.z[ok], batch.platform[ok])
                previous = State(previous.z[ok], previous.platform[ok])
            current = batch
        reach = [len(found[0]), len(found[1])]
        ordered = [*found[0][::-1], state, *found[1]]
        states = State(np.stack([s.z for s in ordered]), np.stack([s.platform for s in ordered]))
        values = start_value + step * np.arange(-reach[0], reach[1] + 1)
        inside = np.asarray(positions.in_range(states))
        return SelfMotion(parameter, values, states, inside, reach[0])

    def centre_speeds(self, state: State | None = None) -> Array:
        """Measure how fast each distinct centre moves along the self-motion at ``state``.

        Length per radian (or per unit length) of the redundant parameters, the norm over them;
        infinite for a centre at infinity, zero without redundancy. By central differences along the
        self-motion's tangent, in one batch of 1 + 2r configurations.

        Parameters
        ----------
        state : State, optional
            The configuration (default: the file's).

        Returns
        -------
        ndarray, shape (G,)
            Each distinct centre's speed along the self-motion.

        Examples
        --------
        >>> import icrgraph
        >>> speeds = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).centre_speeds()
        >>> speeds.shape, bool((speeds >= 0).all())
        ((3,), True)
        """
        robot = self.robot
        positions = robot.positions
        state = robot.initial if state is None else state
        if not robot.redundant:
            return np.zeros(robot.groups)
        return self.speeds_at(state, positions.points(state), positions.axes(state))

    def speeds_at(self, state: State, points: Array, axes: Array) -> Array:
        """Run :meth:`centre_speeds` of a state given by its joint positions and slide directions.

        One configuration.

        Parameters
        ----------
        state : State
            One configuration.
        points, axes : ndarray, shape (joints, 2)
            Its joint positions and slide directions.

        Returns
        -------
        ndarray, shape (G,)
            The centres' speeds.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> p = robot.positions
        >>> robot.speeds_at(robot.initial, p.points(robot.initial), p.axes(robot.initial)).shape
        (3,)
        """
        robot = self.robot
        if not robot.redundant:
            return np.zeros(robot.groups)
        rates, axis_rates = self.self_motion_rates(state, points, axes)
        h = self._speed_steps
        steps = rates.transpose(2, 0, 1) * h[:, None, None]          # (r, joints, 2)
        turns = axis_rates.transpose(2, 0, 1) * h[:, None, None]
        local = self.evaluator.centres_local(np.concatenate([points + steps, points - steps]),
                                   np.concatenate([axes + turns, axes - turns]))
        # canonical in the frame, where the centres are decided finite or not; a difference
        # of world points is the frame's difference scaled
        found = canonical(local)
        at_infinity = (found[..., 2] == 0).any(axis=0)
        r = len(h)
        gap = (found[:r, :, :2] - found[r:, :, :2]) * (robot.scale / (2 * h[:, None, None]))
        speed = np.sqrt((gap ** 2).sum(axis=(0, 2)))
        return np.where(at_infinity | ~np.isfinite(speed), np.inf, speed)

    @cached_property
    def _speed_steps(self) -> Array:
        """The steps of the central differences of :meth:`centre_speeds`.

        1e-6 radians, or 1e-6 of the size for a length, of each redundant parameter.
        """
        return np.array([1e-6 if p.angular else 1e-6 * self.robot.mechanism.size
                         for p in self.robot.redundant])

    def self_motion_rates(self, state: State, points: Array, axes: Array
                           ) -> tuple[Array, Array]:
        """How the joints and slide directions move along the self-motion.

        Per unit of each redundant parameter (see :meth:`PositionModel.velocities`): from the
        compiled direct Jacobian's body twists where it is loaded (its columns for the redundant
        outputs are the self-motion, the platform still), else from the position model.

        Parameters
        ----------
        state : State
            One configuration.
        points, axes : ndarray, shape (joints, 2)
            Its joint positions and slide directions.

        Returns
        -------
        tuple of ndarray
            The joints' and the directions' rates, ``(joints, 2, r)`` each.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> p = robot.positions
        >>> moves, turns = robot.self_motion_rates(robot.initial, p.points(robot.initial),
        ...                                       p.axes(robot.initial))
        >>> moves.shape
        (7, 2, 1)
        """
        jacobians = self.jacobians
        found = jacobians.direct_twists(points, axes)
        if found is None or not np.isfinite(found[1]).all():
            return self.robot.positions.velocities(state)
        r = len(self.robot.redundant)
        columns = found[1][0, :, 3:3 + r]                              # (unknowns, r)
        twists = np.concatenate([np.zeros((1, 3, r)), columns.reshape(-1, 3, r)])
        cx, cy, scale = jacobians.mechanism_frame
        omega = twists[:, 0]
        vx = scale * twists[:, 1] + omega * cy     # the velocity of the world origin
        vy = scale * twists[:, 2] - omega * cx
        body, guide = jacobians.joint_bodies
        w = omega[body]
        rates = np.stack([vx[body] - w * points[:, 1:2], vy[body] + w * points[:, 0:1]],
                         axis=1)                                        # (joints, 2, r)
        spin = np.stack([-axes[:, 1], axes[:, 0]], axis=-1)
        return rates, spin[:, :, None] * omega[guide][:, None, :]

    def arc(self, state: State | None = None, *, which: int = 0,
            sweep: SelfMotion | None = None) -> Arc:
        """Find the singularity-free arc of the self-motion that holds ``state``.

        Along redundant parameter ``which``.

        The singular configurations are found as roots: sign changes of
        :meth:`singularity_function` along the sampled self-motion, each refined within
        its bracket by the Illinois method (so a pole, where one centre passes through
        infinity while the others do not, is never taken for one: the function has no
        poles).

        Parameters
        ----------
        state : State, optional
            The configuration (default: the file's).
        which : int
            The redundant parameter.
        sweep : SelfMotion, optional
            A sweep already followed from ``state``.

        Returns
        -------
        Arc
            Its ends, what ends them, and the margins.

        Raises
        ------
        NoRedundancyError
            If the robot has no self-motion.

        Examples
        --------
        >>> import icrgraph
        >>> arc = icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).arc()
        >>> arc.low_end, arc.high_end
        ('singularity', 'singularity')
        """
        robot = self.robot
        jacobians = self.jacobians
        state = robot.initial if state is None else state
        positions = robot.positions
        if not robot.redundant:
            raise NoRedundancyError(self.no_redundancy())
        # Scale-free test of the configuration itself (the constraint matrix is in the unit
        # frame): a singular configuration has an empty arc, and sweeping it is wasted work.
        matrix = jacobians.locked_matrix(positions.points(state)[None],
                                     positions.axes(state)[None])
        if matrix.shape[-1] and (not np.isfinite(matrix).all() or np.linalg.cond(
                matrix[0]) * SINGULAR_RCOND > 1):
            value = float(positions.values(state, robot.redundant)[which])
            return Arc(robot.redundant[which], value, value, value, "singular", "singular",
                       (value,))
        sweep = self.self_motion(state, which=which) if sweep is None else sweep
        values = jacobians.singularity_function(positions.points(sweep.states),
                                           positions.axes(sweep.states))
        others = positions.values(state, robot.redundant)

        def at(value: float, base: int) -> float:
            found = self._along(sweep, others, which, value, base)
            if found is None:
                return math.nan
            return float(jacobians.singularity_function(positions.points(found)[None],
                                                   positions.axes(found)[None])[0])

        here = float(sweep.values[sweep.start])
        brackets = [i for i in range(len(values) - 1)
                    if np.isfinite(values[i]) and np.isfinite(values[i + 1])
                    and values[i] * values[i + 1] < 0]
        exact = [float(sweep.values[i]) for i in range(len(values))
                 if values[i] == 0 and i != sweep.start]
        below = [i for i in brackets if sweep.values[i + 1] <= here]
        above = [i for i in brackets if sweep.values[i] >= here]
        # The ends of the arc are refined always; the other roots only while few (a sweep
        # with hundreds of sign changes is a degenerate robot, and each root costs solves).
        refine = set(brackets) if len(brackets) <= MAX_REFINED else (
            set(below[-1:]) | set(above[:1]))
        roots: list[float] = list(exact)
        for i in brackets:
            a, b = float(sweep.values[i]), float(sweep.values[i + 1])
            if i not in refine:
                roots.append(0.5 * (a + b))
                continue
            roots.append(bracketed_root(lambda v, i=i: at(v, i), a, b, values[i],
                                        values[i + 1]))
        lower = [r for r in roots if r < here]
        upper = [r for r in roots if r > here]
        full = sweep.parameter.angular and len(sweep.values) > 2 * 179
        low_end = "singularity" if lower else ("turn" if full else "assembly")
        high_end = "singularity" if upper else ("turn" if full else "assembly")
        low = max(lower) if lower else float(sweep.values[0])
        high = min(upper) if upper else float(sweep.values[-1])
        # an actuator's declared range may end the arc first: there, exactly
        cut_low, cut_high = self.range_ends(sweep, others, which)
        if cut_low is not None and cut_low > low:
            low, low_end = cut_low, "range"
        if cut_high is not None and cut_high < high:
            high, high_end = cut_high, "range"
        return Arc(sweep.parameter, here, low, high, low_end, high_end, tuple(sorted(roots)))

    def _along(self, sweep: SelfMotion, others: Array, which: int, value: float,
               base: int) -> State | None:
        """Solve the self-motion at ``value`` of parameter ``which`` from sample ``base``.

        The other redundant parameters held at ``others``; None where it does not assemble.
        """
        targets = np.array(others, dtype=np.float64)
        targets[which] = value
        try:
            return self.robot.positions.solve(targets, start=sweep.states[base])
        except UnreachableError:
            return None

    def range_ends(self, sweep: SelfMotion, others: Array, which: int = 0
                   ) -> tuple[float | None, float | None]:
        """Find where the actuators' declared ranges end the self-motion around its start.

        The first value below and above the start where an actuator leaves its range,
        bisected between the samples of ``sweep`` that bracket it (to 1e-12 of the parameter's
        unit); None on a side that stays in range.

        Parameters
        ----------
        sweep : SelfMotion
            The sampled self-motion.
        others : ndarray
            The values of every redundant parameter at the start (the others held).
        which : int
            The parameter swept.

        Returns
        -------
        tuple of float or None
            The lower and the upper end.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> sweep = robot.self_motion()
        >>> robot.motion.range_ends(sweep, robot.positions.values(robot.initial, robot.redundant))
        (None, None)
        """
        positions = self.robot.positions
        inside = sweep.in_range
        start = sweep.start
        if not inside[start]:
            return None, None

        def within(value: float, base: int) -> bool:
            found = self._along(sweep, others, which, value, base)
            return found is not None and bool(positions.in_range(found))

        def edge(good: int, bad: int) -> float:
            a, b = float(sweep.values[good]), float(sweep.values[bad])
            for _ in range(80):   # bisection: in range at a, out at b
                middle = 0.5 * (a + b)
                if within(middle, good):
                    a = middle
                else:
                    b = middle
                if abs(b - a) <= 1e-12 * max(1.0, abs(a)):
                    break
            return a

        low = high = None
        k = start
        while k > 0 and inside[k - 1]:
            k -= 1
        if k > 0:
            low = edge(k, k - 1)
        k = start
        while k < len(inside) - 1 and inside[k + 1]:
            k += 1
        if k < len(inside) - 1:
            high = edge(k, k + 1)
        return low, high

    def no_redundancy(self) -> str:
        """Why the robot has no self-motion, in words (for messages).

        Returns
        -------
        str
            The message.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("3rpr"))
        >>> robot.no_redundancy().startswith("3rpr has no kinematic")
        True
        """
        robot = self.robot
        m = robot.mechanism
        text = (f"{m.name} has no kinematic redundancy: with its platform held it cannot "
                "move (its self-motion is a single configuration), so there is nothing to "
                "reconfigure")
        if robot.actuation_redundancy:
            text += (f". It is actuation-redundant instead ({len(robot.actuators)} actuators "
                     f"for {robot.structure.instantaneous_free} freedoms): the extra actuators "
                     "over-constrain it, they do not add a motion")
        return text + f"; `icrgraph analyze {m.name}` still gives its distance to singularity"

    def compiled_lambda_step(self, lam: float, state: State, d: Array,
                             fixed_group: int, moving_group: int) -> State | None:
        """Take a λ step in one compiled call (:attr:`lambda_kernel`).

        The local root of ``(R - S)·d / |d|² = λ`` along the self-motion, from ``state``, for a
        robot with one redundant parameter; :func:`~icrgraph.analysis.lambda_step` takes it this
        way where it can and the general way otherwise, which says why it could not.

        Parameters
        ----------
        lam : float
            The target λ.
        state : State
            The start, one configuration.
        d : ndarray, shape (2,)
            The paper's vector d, in the robot's frame.
        fixed_group, moving_group : int
            The centre groups of S and R.

        Returns
        -------
        State or None
            The configuration reached; None where the kernel is not loaded, the robot's equations
            have no compiled form, or the iteration does not settle.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> a = icrgraph.analyze(robot)
        >>> out = robot.motion.compiled_lambda_step(1.5, robot.initial, a.d, 0, 1)
        >>> out is None or out.z.shape == robot.initial.z.shape
        True
        """
        from icrgraph.backend._launch import choose
        from icrgraph.backend._programs import program_arguments

        robot = self.robot
        kernel = self.lambda_kernel
        positions = robot.positions
        tables = positions.newton_tables(robot.redundant)
        if kernel is None or tables is None or choose("auto", 1, kernel) != "numba":
            return None
        kind, slot, reference, rows, data, wraps = tables
        turned, guides, u0 = positions.axis_tables
        z = np.array(state.z, dtype=np.float64)
        platform = np.ascontiguousarray(state.platform, dtype=np.float64)
        parameter = robot.redundant[0]
        unit = 1.0 if parameter.angular else positions.scale
        value = float(positions.values(state, robot.redundant)[0]) / unit
        delta = 1e-6 if parameter.angular else 1e-6 * positions.size
        largest = math.radians(5) if parameter.angular else 0.05 * positions.size
        out = np.zeros(3)
        trace = self.evaluator.trace
        if trace is None:
            return None
        cx, cy = (float(c) for c in trace.centre)
        arguments = program_arguments(trace)
        bound = self.evaluator.bound_for(robot.mechanism.points[None])
        if bound is not None:   # far from the origin: the coordinates' rounding counts
            arguments = (*arguments[:-1], bound)
        kernel.call(z, platform, kind, slot, reference, rows, data, wraps,
                    1e-11 * positions.size, 15, np.ascontiguousarray(robot.mechanism.points),
                    positions.scale, turned, guides, u0, cx, cy, trace.scale,
                    *arguments, bool(trace.slides), moving_group,
                    fixed_group, float(d[0]), float(d[1]), float(lam), value, delta,
                    1e-9 * (1 + abs(lam)), largest, 20, out)
        return State(z, state.platform) if out[2] == 1.0 else None
