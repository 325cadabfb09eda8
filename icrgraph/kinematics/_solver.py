"""Solving a position model: Newton's method with continuation, the platform held."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Bools
from icrgraph.errors import ArgumentError, UnreachableError
from icrgraph.geometry import wrap
from icrgraph.kinematics._equations import Equations
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._placement import Placement
from icrgraph.kinematics._state import MAX_STEPS, State, newton_step
from icrgraph.kinematics._tables import NewtonTables
from icrgraph.kinematics._variables import Variables

__all__ = ["Solver"]



class Solver:
    """Newton's method with continuation on a position model: platform held, parameters driven.

    The assembly branch found is the one continuous with the starting state.

    Attributes
    ----------
    placement : Placement
        The model's placement.
    variables : Variables
        The model's variables.
    equations : Equations
        The model's equations.
    tables : NewtonTables
        The model's tables.

    Examples
    --------
    >>> import icrgraph
    >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
    >>> type(model.solver).__name__
    'Solver'
    """

    def __init__(self, placement: Placement, variables: Variables, equations: Equations,
                 tables: NewtonTables) -> None:
        self.placement = placement
        self.variables = variables
        self.equations = equations
        self.tables = tables

    def _newton_batch(self, z: Array, platform: Array, parameters: Sequence[Parameter],
                      targets: Array, iterations: int = 15) -> tuple[Array, Bools]:
        """Run Newton's method on every element at once; return ``z`` and which converged.

        Compiled where :func:`~icrgraph.backend._launch.choose` says so, with the configurations
        whose step it cannot take (a singular Jacobian) redone here.
        """
        from icrgraph.backend._launch import NEWTON, choose

        tables = self.tables.newton_tables(parameters)
        if tables is not None and choose(self.placement.backend, len(z), NEWTON) == "numba":
            kind, slot, reference, rows, data, wraps = tables
            start = z
            z = np.array(z, dtype=np.float64, order="C")
            platform = np.ascontiguousarray(platform, dtype=np.float64)
            if targets.shape != (len(z), len(parameters)):
                targets = np.broadcast_to(targets, (len(z), len(parameters)))
            targets = np.ascontiguousarray(targets, dtype=np.float64)
            status = np.empty(len(z), dtype=np.int8)
            tolerance = 1e-11 * self.placement.size
            head = (kind, slot, reference, rows, data)
            NEWTON.launch(len(z), (z, platform, *head, targets, wraps, tolerance, iterations,
                                   status))
            if status.min(initial=0) < 0:
                again = np.flatnonzero(status < 0)
                z[again], redone = self._newton_numpy(start[again], platform[again],
                                                      parameters, targets[again], iterations)
                status[again] = redone
            return z, status == 1
        return self._newton_numpy(z, platform, parameters, targets, iterations)

    def _newton_numpy(self, z: Array, platform: Array, parameters: Sequence[Parameter],
                      targets: Array, iterations: int = 15) -> tuple[Array, Bools]:
        """Newton's method on every element at once, in numpy (the reference)."""
        z = z.copy()
        tolerance = 1e-11 * self.placement.size
        active = np.ones(len(z), dtype=bool)
        done = np.zeros(len(z), dtype=bool)
        angular = np.array([p.angular for p in parameters], dtype=bool)
        for _ in range(iterations):
            rows = np.flatnonzero(active)
            if rows.size == 0:
                break
            zz, pp = z[rows], platform[rows]
            residual, jac = self.equations.local_constraints(zz, pp)
            if parameters:
                extra = [self.variables.local_value(zz, pp, p) for p in parameters]
                gaps = np.stack([v for v, _ in extra], axis=-1) - targets[rows]
                gaps = np.where(angular, (gaps + math.pi) % (2 * math.pi) - math.pi, gaps)
                residual = np.concatenate([residual, gaps], axis=1)
                jac = np.concatenate([jac, np.stack([d for _, d in extra], axis=1)], axis=1)
            converged = np.abs(residual).max(axis=1) < tolerance if residual.shape[1] else (
                np.ones(len(rows), dtype=bool))
            done[rows[converged]] = True
            active[rows[converged]] = False
            going = ~converged
            if not going.any():
                break
            step = newton_step(jac[going], residual[going])
            moved = rows[going]
            z[moved] += step
            bad = ~np.isfinite(z[moved]).all(axis=1)
            active[moved[bad]] = False
        if active.any():   # ran out of iterations: accept what is close enough
            rows = np.flatnonzero(active)
            residual, _ = self.equations.local_constraints(z[rows], platform[rows])
            close = (np.abs(residual).max(axis=1) < 1e3 * tolerance if residual.shape[1]
                     else np.ones(len(rows), dtype=bool))
            done[rows[close]] = True
        return z, done

    def _newton(self, state: State, parameters: Sequence[Parameter], targets: Array,
                iterations: int = 15) -> State | None:
        z, platform = self.placement.as_batch(state)
        z, ok = self._newton_batch(z, platform, parameters, np.atleast_2d(targets), iterations)
        return State(z[0], platform[0]) if ok[0] else None

    def drive(self, parameter: Parameter, values: npt.ArrayLike, *,
              start: State | None = None) -> tuple[Array, list[State]]:
        """Drive the linkage along ``values`` of ``parameter``; return values and states reached.

        The other variables as the motion takes them, each state by continuation from the one
        before, until one cannot be reached.

        Parameters
        ----------
        parameter : Parameter
            The variable driven.
        values : array_like
            Its values, in order.
        start : State, optional
            Where to start (default: the file's configuration).

        Returns
        -------
        tuple
            The values reached and their states.

        Raises
        ------
        UnreachableError
            If not even the first value can be reached.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("fourbar"), driven=True)
        >>> crank = model.parameter("O2")
        >>> here = float(model.values(model.initial, [crank])[0])
        >>> reached, states = model.drive(crank, here + np.radians([0, 10, 20]))
        >>> len(states)
        3
        """
        values = np.asarray(values, dtype=np.float64).reshape(-1)
        states: list[State] = []
        state = self.placement.initial if start is None else start
        for value in values:
            try:
                state = self.solve([value], start=state, parameters=[parameter],
                                   max_step=math.radians(2))
            except UnreachableError:
                if not states:
                    raise
                break
            states.append(state)
        return values[:len(states)], states

    def solve_batch(self, targets: npt.ArrayLike, *, poses: npt.ArrayLike | None = None,
                    start: State | None = None, parameters: Sequence[Parameter] | None = None,
                    max_step: float = math.radians(5), previous: State | None = None
                    ) -> tuple[State, Bools]:
        """Solve the inverse kinematics of a batch; return the states and which assembled.

        ``targets`` ``(N, r)`` and platform ``poses`` ``(N, 3)`` (default: where the platform is),
        each reached from ``start`` along a straight path in a common number of steps. The states
        that did not assemble are NaN.

        With ``previous``, the sample before ``start`` on a continuation (batched like it),
        each is first solved from the secant prediction ``2 start - previous``, where Newton's
        method needs a couple of iterations and no intermediate steps; where that does not
        converge, or converges farther from the prediction than half the way from
        ``previous`` to ``start`` (the error of a secant step is of second order: farther
        is another branch, or a previous off the continuation), it is solved from
        ``start``.

        Parameters
        ----------
        targets : array_like, shape (N, r)
            The values of ``parameters`` (radians for angles).
        poses : array_like, shape (N, 3), optional
            Platform poses (default: where the platform is).
        start : State, optional
            Where each is reached from (default: the file's configuration).
        parameters : sequence of Parameter, optional
            The variables set (default: the redundant parameters).
        max_step : float
            The largest step of an angle (radians; 5% of the size for a length).
        previous : State, optional
            The sample before ``start``, for the secant prediction.

        Returns
        -------
        tuple of (State, ndarray of bool)
            The states (NaN where not assembled) and which assembled.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> states, ok = model.solve_batch([[math.radians(140)], [math.radians(150)]])
        >>> ok.tolist()
        [True, True]
        """
        placement = self.placement
        parameters = tuple(self.equations.redundant if parameters is None else parameters)
        start = placement.initial if start is None else start
        if previous is not None:
            z0, p0 = placement.as_batch(start)
            z1, _ = placement.as_batch(previous)
            guess = State(2 * z0 - z1, p0)
            found, ok = self.solve_batch(targets, poses=poses, start=guess,
                                         parameters=parameters, max_step=max_step)
            with np.errstate(invalid="ignore"):
                ok &= (np.abs(found.z - guess.z).max(axis=1, initial=0.0)
                       <= 0.5 * np.abs(z0 - z1).max(axis=1, initial=0.0))
            if not ok.all():
                rows = np.flatnonzero(~ok)
                count = len(found.z)
                wide = State(np.broadcast_to(z0, (count, placement.unknowns))[rows],
                             np.broadcast_to(p0, (count, 3))[rows])
                given = np.asarray(targets, dtype=np.float64).reshape(-1, len(parameters))
                again, good = self.solve_batch(
                    np.broadcast_to(given, (count, len(parameters)))[rows],
                    poses=None if poses is None else np.broadcast_to(
                        np.asarray(poses, dtype=np.float64).reshape(-1, 3), (count, 3))[rows],
                    start=wide, parameters=parameters, max_step=max_step)
                found.z[rows], found.platform[rows], ok[rows] = again.z, again.platform, good
            return found, ok
        targets = (np.asarray(targets, dtype=np.float64).reshape(-1, len(parameters))
                   / self.variables.unit(parameters) if parameters else np.zeros((1, 0)))
        z0, p0 = placement.as_batch(start)
        count = max(len(targets), len(z0),
                    0 if poses is None else len(np.asarray(poses).reshape(-1, 3)))
        targets = np.broadcast_to(targets, (count, len(parameters)))
        z0 = np.broadcast_to(z0, (count, placement.unknowns)).copy()
        p0 = np.broadcast_to(p0, (count, 3)).copy()
        end_pose = p0 if poses is None else self.platform_state(
            np.asarray(poses, dtype=float).reshape(-1, 3))
        begin = self.variables.local_values(z0, p0, parameters)
        angular = np.array([p.angular for p in parameters], dtype=bool)
        gaps = targets - begin
        gaps = np.where(angular, (gaps + math.pi) % (2 * math.pi) - math.pi, gaps)
        size = placement.size
        scales = np.where(angular, max_step, max_step * size)
        pose_gap = end_pose - p0
        spans = [np.abs(gaps) / scales if gaps.size else np.zeros((count, 1)),
                 np.abs(pose_gap[:, :2]) / (max_step * size), np.abs(pose_gap[:, 2:]) / max_step]
        spans = [np.nan_to_num(s, nan=np.inf) for s in spans]
        need = np.max(np.concatenate([np.atleast_2d(s).reshape(count, -1) for s in spans],
                                     axis=1), axis=1, initial=0.0)
        # A start that did not assemble (NaN) cannot go anywhere; a target farther than
        # MAX_STEPS steps of the continuation is not followed (it would never end).
        z = z0
        ok = np.all(np.isfinite(z0), axis=1) & np.all(np.isfinite(begin), axis=1)
        ok &= need <= MAX_STEPS
        steps = max(1, math.ceil(float(np.max(need[ok], initial=0.0))))
        before = None   # the step before: each step after the first starts from the line
        # through the last two (the path is straight and its steps short: the error is of
        # second order), and where Newton's method does not settle from there, from the last
        for step in range(1, steps + 1):
            f = step / steps
            rows = np.flatnonzero(ok)
            if rows.size == 0:
                break
            poses_now, targets_now = p0[rows] + f * pose_gap[rows], begin[rows] + f * gaps[rows]
            seed = z[rows] if before is None else 2 * z[rows] - before[rows]
            zz, good = self._newton_batch(seed, poses_now, parameters, targets_now)
            if before is not None and not good.all():
                retry = np.flatnonzero(~good)
                zz[retry], good[retry] = self._newton_batch(
                    z[rows[retry]], poses_now[retry], parameters, targets_now[retry])
            before = z.copy()
            z[rows] = zz
            ok[rows[~good]] = False
        z[~ok] = np.nan
        return State(z, end_pose), ok

    def platform_state(self, pose: npt.ArrayLike) -> Array:
        """Platform body pose ``(tx, ty, θ)`` from a platform pose ``(x, y, φ)``.

        The pose is the centroid of the platform's pins and the direction from its first pin to its
        second. Poses ``(N, 3)`` give ``(N, 3)``.

        Parameters
        ----------
        pose : array_like
            A platform pose ``(x, y, φ)``, or ``(N, 3)``.

        Returns
        -------
        ndarray
            The held body's pose, its change from the file's configuration.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.platform_state([8.0, 6.0, 0.0])         # where the file has it
        array([0., 0., 0.])
        """
        placement = self.placement
        pose = np.asarray(pose, dtype=np.float64)
        p = placement.platform_reference
        if pose.ndim == 1:   # one pose: the same arithmetic on numbers
            theta = float(pose[2]) - placement.platform_angle
            hx = p[0] + (float(pose[0]) - placement.platform_world[0]) / placement.scale
            hy = p[1] + (float(pose[1]) - placement.platform_world[1]) / placement.scale
            c, s = math.cos(theta), math.sin(theta)
            return np.array([hx - (c * p[0] - s * p[1]), hy - (s * p[0] + c * p[1]), theta])
        x, y, phi = pose[..., 0], pose[..., 1], pose[..., 2]
        theta = phi - placement.platform_angle
        hx = p[0] + (x - placement.platform_world[0]) / placement.scale
        hy = p[1] + (y - placement.platform_world[1]) / placement.scale
        c, s = np.cos(theta), np.sin(theta)
        return np.stack([hx - (c * p[0] - s * p[1]), hy - (s * p[0] + c * p[1]), theta],
                        axis=-1)

    def platform_pose(self, state: State) -> Array:
        """Return the platform pose ``(x, y, φ)`` of ``state`` (``(N, 3)`` for a batch).

        Parameters
        ----------
        state : State
            One configuration or a batch.

        Returns
        -------
        ndarray
            The platform pose ``(x, y, φ)``, or ``(N, 3)``.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> model.platform_pose(state)
        array([8., 6., 0.])
        """
        placement = self.placement
        _, platform = placement.as_batch(state)
        theta = platform[:, 2]
        c, s = np.cos(theta), np.sin(theta)
        p = placement.platform_reference
        centre = np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1) + platform[:, :2]
        out = np.column_stack([placement.platform_world + placement.scale * (
            centre - placement.platform_reference), placement.platform_angle + theta])
        return out if state.z.ndim == 2 else out[0]

    def solve(self, targets: npt.ArrayLike, *, pose: Sequence[float] | None = None,
              start: State | None = None, parameters: Sequence[Parameter] | None = None,
              max_step: float = math.radians(5), degrees: bool = False) -> State:
        """Solve the inverse kinematics, continuous with ``start``.

        The state with the platform at ``pose`` (default: where it is) and the redundant
        ``parameters`` at ``targets``.

        The path from ``start`` is followed in steps (at most ``max_step`` radians, or as
        much of the mechanism's size for lengths), each corrected by Newton's method; a step
        that fails is halved.

        Parameters
        ----------
        targets : sequence of float
            Values of ``parameters`` (default: the redundant parameters).
        pose : (x, y, φ), optional
            The platform pose (see :meth:`platform_state`).
        start : State, optional
            Where to start (default: the model's reference configuration).
        parameters : sequence of Parameter, optional
            The joint variables ``targets`` are for.
        max_step : float
            The largest step of the continuation, radians.
        degrees : bool
            Whether the angles in ``targets`` and ``pose`` are in degrees.

        Returns
        -------
        State
            The configuration reached.

        Raises
        ------
        UnreachableError
            Where the path cannot go on.
        ValueError
            If ``targets`` is not one value per redundant parameter.

        Examples
        --------
        >>> import icrgraph, math
        >>> model = icrgraph.kinematics.PositionModel(icrgraph.load("baron2018-rpr"))
        >>> state = model.initial
        >>> moved = model.solve([math.radians(140)])
        >>> round(math.degrees(float(model.values(moved, model.redundant)[0])), 6)
        140.0
        """
        placement = self.placement
        variables = self.variables
        parameters = tuple(self.equations.redundant if parameters is None else parameters)
        start = placement.initial if start is None else start
        wanted = np.array(targets, dtype=np.float64)
        if degrees:
            angular = np.array([p.angular for p in parameters], dtype=bool)
            if wanted.shape == angular.shape:
                wanted[angular] = np.radians(wanted[angular])
            if pose is not None:
                pose = (pose[0], pose[1], math.radians(pose[2]))
        if wanted.shape != (len(parameters),):
            raise ArgumentError(f"expected {len(parameters)} target(s) for "
                                f"{[p.name for p in parameters]}, got {wanted.shape}")
        wanted = wanted / variables.unit(parameters)
        begin_values = variables.local_values(*placement.as_batch(start), parameters)[0]
        begin_pose = start.platform
        end_pose = begin_pose if pose is None else self.platform_state(pose)
        gaps = np.array([wrap(t - v) if p.angular else t - v
                         for t, v, p in zip(wanted, begin_values, parameters, strict=True)])
        size = placement.size
        scales = np.array([max_step if p.angular else max_step * size for p in parameters])
        pose_gap = end_pose - begin_pose
        spans = [*(np.abs(gaps) / scales), *(np.abs(pose_gap[:2]) / (max_step * size)),
                 abs(pose_gap[2]) / max_step]
        far = max(spans, default=0)
        if not far <= MAX_STEPS:
            raise UnreachableError(
                f"{placement.mechanism.name}: the target is {far:.3g} continuation steps away "
                f"(more than {MAX_STEPS}, of {math.degrees(max_step):.3g} degrees or "
                f"{max_step:.3g} of the size each): too far from the start to follow")
        steps = max(1, math.ceil(far))
        state, done, fraction = start, 0.0, 1.0 / steps
        while done < 1.0 - 1e-12:
            nxt = min(1.0, done + fraction)
            trial = State(state.z, begin_pose + nxt * pose_gap)
            solved = self._newton(trial, parameters, begin_values + nxt * gaps)
            if solved is None:
                fraction /= 2
                if fraction < 1e-2 / steps:
                    reached = ", ".join(
                        f"{p.name} = {p.format(v)}" for p, v in zip(
                            parameters, (begin_values + done * gaps) * variables.unit(parameters),
                            strict=True))
                    raise UnreachableError(
                        f"{placement.mechanism.name} cannot be assembled past {reached}"
                        + (" with the platform moved" if pose is not None else "")
                        + ": the target is out of reach (a link would have to stretch, or "
                        "the path crosses a singularity of the self-motion)")
                continue
            state, done = solved, nxt
            fraction = min(1.0 / steps, fraction * 2)
        return state
