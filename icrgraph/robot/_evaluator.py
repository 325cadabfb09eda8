"""Evaluating a robot on a batch: place, measure, and the compiled centres it runs."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Indices
from icrgraph.icr._steps import input_inflation
from icrgraph.kinematics._state import State
from icrgraph.measures import REGISTRY, CentreSet, measure
from icrgraph.robot._core import RobotCore
from icrgraph.robot._results import (
    ILL_CONDITIONED,
    NOT_FINITE,
    NOT_PLACED,
    NOT_RECONFIGURED,
    OUT_OF_RANGE,
    VALID,
    Evaluation,
    unit_rows,
)

if TYPE_CHECKING:
    from icrgraph.icr._trace import CentreTrace

__all__ = ["Evaluator"]



class Evaluator:
    """A robot's evaluation: placing states, measuring them, the compiled centres.

    Every configuration is measured in the robot's one frame, by the compiled kernel where
    it runs and the general path where it flags a configuration.

    Attributes
    ----------
    robot : RobotCore
        The robot (its data).

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> type(robot.evaluator).__name__
    'Evaluator'
    """

    def __init__(self, robot: RobotCore) -> None:
        self.robot = robot

    @cached_property
    def trace(self) -> CentreTrace | None:
        """The compiled centres (:class:`~icrgraph.icr.CentreTrace`).

        None where a plan cannot compile.
        """
        robot = self.robot
        from icrgraph.icr._trace import CentreTrace

        plans = [robot.singularity.plans[g[0]] for g in robot.singularity.groups]
        try:
            return CentreTrace(plans, robot.mechanism.ground, robot.platform, robot.frame)
        except ValueError:
            return None

    def _targets(self, values: npt.ArrayLike | None, width: int, degrees: bool,
                 angular: Sequence[bool]) -> Array | None:
        if values is None:
            return None
        out = np.array(values, dtype=np.float64)
        out = out.reshape(-1, width) if width else out.reshape(-1, 0)
        if degrees:
            out[:, np.asarray(angular, dtype=bool)] = np.radians(
                out[:, np.asarray(angular, dtype=bool)])
        return out

    def place(self, poses: npt.ArrayLike | None = None, redundant: npt.ArrayLike | None = None,
              *, start: State | None = None, degrees: bool = False,
              previous: State | None = None) -> tuple[State, npt.NDArray[np.int8]]:
        """Place the platform and set the redundancy: states and reason codes.

        The platform is moved from ``start`` (default: the file's configuration) to each
        pose along a straight path, its redundant parameters held; then the redundant
        parameters go to their targets with the platform held. The assembly branch is the
        one continuous with the start.

        Parameters
        ----------
        poses : array_like, shape (N, 3) or (3,), optional
            Platform poses ``(x, y, φ)``: the centroid of its pins and the direction from its
            first pin to its second (default: where it is).
        redundant : array_like, shape (N, r) or (r,), optional
            Values of the redundant parameters (default: as they are).
        start : State, optional
            Where to start from, one state or a batch.
        degrees : bool
            Whether the angles given (φ and angular redundant parameters) are in degrees.
        previous : State, optional
            The samples before ``start`` on a continuation (batched like it): the first
            solve from ``start`` is predicted from both (see
            :meth:`~icrgraph.kinematics.PositionModel.solve_batch`).

        Returns
        -------
        states : State
            A batch of states (NaN where not placed).
        codes : ndarray of int8, shape (N,)
            Why each configuration is invalid, as an index into :data:`REASONS` (0: valid).

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> states, codes = robot.place([[8.0, 6.0, 0.0]], [[135.0]], degrees=True)
        >>> codes.tolist()                              # 0: placed
        [0]
        """
        robot = self.robot
        positions = robot.positions
        parameters = robot.redundant
        angular = [p.angular for p in parameters]
        pose_rows = self._targets(poses, 3, degrees, [False, False, True])
        targets = self._targets(redundant, len(parameters), degrees, angular)
        start = start if start is not None else robot.initial
        count = max(len(start), len(pose_rows) if pose_rows is not None else 1,
                    len(targets) if targets is not None else 1)
        z0, p0 = positions.as_batch(start)
        state = State(np.broadcast_to(z0, (count, z0.shape[1])).copy(),
                      np.broadcast_to(p0, (count, 3)).copy())
        before = None
        if previous is not None:
            z1, p1 = positions.as_batch(previous)
            before = State(np.broadcast_to(z1, (count, z1.shape[1])),
                           np.broadcast_to(p1, (count, 3)))
        codes = np.zeros(count, dtype=np.int8)
        for given in (pose_rows, targets):
            if given is not None:
                bad = ~np.isfinite(np.broadcast_to(given, (count, given.shape[1]))).all(axis=1)
                codes[bad] = NOT_FINITE
        if pose_rows is not None:
            current = positions.values(state, parameters)
            ok = codes == VALID
            rows = np.flatnonzero(ok)
            placed, done = positions.solve_batch(
                current[rows], poses=np.broadcast_to(pose_rows, (count, 3))[rows],
                start=state[rows], previous=None if before is None else before[rows])
            before = None
            state.z[rows], state.platform[rows] = placed.z, placed.platform
            codes[rows[~done]] = NOT_PLACED
        if targets is not None and parameters:
            rows = np.flatnonzero(codes == VALID)
            moved, done = positions.solve_batch(
                np.broadcast_to(targets, (count, len(parameters)))[rows], start=state[rows],
                previous=None if before is None else before[rows])
            state.z[rows], state.platform[rows] = moved.z, moved.platform
            codes[rows[~done]] = NOT_RECONFIGURED
        rows = np.flatnonzero(codes == VALID)
        if rows.size:
            inside = positions.in_range(state[rows])
            codes[rows[~inside]] = OUT_OF_RANGE
        invalid = codes != VALID
        state.z[invalid] = np.nan
        state.platform[invalid] = np.nan
        return state, codes

    def evaluate(self, poses: npt.ArrayLike | None = None,
                 redundant: npt.ArrayLike | None = None, *,
                 measures: Iterable[str] | None = None, start: State | None = None,
                 degrees: bool = False, previous: State | None = None) -> Evaluation:
        """Place, reconfigure, mask and measure: the robot's one pipeline.

        Parameters
        ----------
        poses : array_like, shape (N, 3) or (3,), optional
            Platform poses ``(x, y, φ)``, as for :meth:`place`. With neither poses nor
            redundant parameters, the configuration of ``start`` (default: the file's) is
            measured.
        redundant : array_like, shape (N, r) or (r,), optional
            Values of the redundant parameters (default: as they are).
        measures : iterable of str, optional
            Names in :data:`~icrgraph.measures.REGISTRY` (default: all).
        start : State, optional
            Where to start from, one state or a batch.
        degrees : bool
            Whether the angles given (φ and angular redundant parameters) are in degrees.
        previous : State, optional
            The samples before ``start`` on a continuation, as for :meth:`place`.

        Returns
        -------
        Evaluation
            One configuration if ``poses`` and ``redundant`` are single (or absent), else a
            batch.

        Raises
        ------
        UnknownNameError
            If a measure is unknown.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> found = robot.evaluate([[8.0, 6.0, 0.0]])
        >>> found.valid.tolist(), found["distance"].round(4).tolist()
        ([True], [1.5073])
        """
        single = all(v is None or np.ndim(v) <= 1 for v in (poses, redundant)) and (
            start is None or not start.batched)
        state, codes = self.place(poses, redundant, start=start, degrees=degrees,
                                  previous=previous)
        return self._measured(state, codes, measures, single)

    def evaluate_states(self, states: State, *,
                        measures: Iterable[str] | None = None) -> Evaluation:
        """Measure configurations already placed by the position model (one or a batch).

        Those outside the actuator ranges are masked.

        Parameters
        ----------
        states : State
            Configurations placed by :attr:`positions`.
        measures : iterable of str, optional
            The measures (default: all).

        Returns
        -------
        Evaluation
            The centres and measures, invalid where an actuator is out of range.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> round(float(robot.evaluate_states(robot.initial)["projective"]), 4)
        0.2018
        """
        single = not states.batched
        batch = states if states.batched else State(states.z[None], states.platform[None])
        codes = np.zeros(len(batch), dtype=np.int8)
        finite = np.isfinite(batch.z).all(axis=1) & np.isfinite(batch.platform).all(axis=1)
        codes[~finite] = NOT_PLACED
        rows = np.flatnonzero(finite)
        if rows.size:
            codes[rows[~self.robot.positions.in_range(batch[rows])]] = OUT_OF_RANGE
        return self._measured(batch, codes, measures, single)

    def measure(self, points: npt.ArrayLike, axes: npt.ArrayLike | None = None, *,
                measures: Iterable[str] | None = None, check: bool = False,
                backend: str = "auto") -> Evaluation:
        """Measure joint positions ``(joints, 2)`` or ``(N, joints, 2)`` given directly.

        No placement and no range check: any geometry with the robot's topology. With ``check=True``
        each configuration also has the velocity check of every sub-mechanism (slower: the general
        path), which finds those at singular configurations of their own. ``backend`` is ``"auto"``,
        ``"numba"`` or ``"numpy"`` (see :func:`~icrgraph.backend._launch.choose`): the results are
        the same.

        Parameters
        ----------
        points : array_like
            Joint positions, ``(joints, 2)`` or ``(N, joints, 2)``.
        axes : array_like, optional
            Slide directions (default: the file's).
        measures : iterable of str, optional
            The measures (default: all).
        check : bool
            Whether to add the velocity check of every sub-mechanism.
        backend : {"auto", "numba", "numpy"}
            Where the centres are computed.

        Returns
        -------
        Evaluation
            The centres and measures.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.measure(robot.mechanism.points).values["distance"].round(4).tolist()
        [1.5073]
        """
        single, batch, axes_batch = self.robot.mechanism.batch(points, axes)
        # codes None: the inputs' finiteness is checked where it is cheapest (after the
        # compiled kernel, only on the configurations it could not do)
        return self._evaluate(batch, axes_batch, None, None, measures, single, check,
                              backend)

    def _measured(self, states: State, codes: npt.NDArray[np.int8],
                  measures: Iterable[str] | None, single: bool) -> Evaluation:
        points = self.robot.positions.points(states)
        axes = self.robot.positions.axes(states)
        return self._evaluate(points, axes, codes, states, measures, single)

    def _evaluate(self, points: Array, axes: Array, codes: npt.NDArray[np.int8] | None,
                  states: State | None, measures: Iterable[str] | None,
                  single: bool, check: bool = False, backend: str = "auto") -> Evaluation:
        robot = self.robot
        names = list(REGISTRY) if measures is None else list(dict.fromkeys(measures))
        chosen = [measure(name) for name in names]
        n = len(points)
        # With the check, the compiled path runs where the compiled check does too: the
        # configurations it flags (a sub-mechanism singular, or its platform at rest) go to
        # the general path, which flags them as before.
        compiled = (self._compiled(backend, n) if n and (not check or self._checkable(
            backend, n)) else None)
        unchecked = codes is None
        if codes is None:
            codes = np.zeros(n, dtype=np.int8)
            if compiled is None:
                codes[~np.isfinite(points).all(axis=(1, 2))] = NOT_FINITE
        valid = codes == VALID
        rows = np.flatnonzero(valid)
        everything = rows.size == n

        def take(array: Array, at: npt.NDArray[np.intp]) -> Array:
            return array if at is rows and everything else array[at]

        flagged = np.zeros(n, dtype=bool)
        if compiled is not None:
            found, measured, redo = compiled(take(points, rows), take(axes, rows),
                                             bound=self.bound_for(take(points, rows)))
            at = {m.name: k for k, m in enumerate(compiled.measures)}
            if everything:   # the common case: the kernel's arrays are the results
                local, values = found, {m.name: measured[at[m.name]] for m in chosen}
            else:
                local = np.full((n, robot.groups, 3), np.nan)
                local[rows] = found
                values = {m.name: np.full(n, np.nan) for m in chosen}
                for m in chosen:
                    values[m.name][rows] = measured[at[m.name]]
            rest = rows[redo]
            if check:
                doubtful = self._check(take(points, rows), take(axes, rows))
                if doubtful.size:
                    rest = np.union1d(rest, rows[doubtful])
            if unchecked and rest.size:   # not finite numbers: not for the general path
                bad = ~np.isfinite(points[rest]).all(axis=(1, 2))
                codes[rest[bad]], local[rest[bad]] = NOT_FINITE, np.nan
                rest = rest[~bad]
            if rest.size:
                local[rest], flagged[rest] = self._general_local(points[rest], axes[rest],
                                                                 check)
        else:
            local = np.full((n, robot.groups, 3), np.nan)
            values = {m.name: np.full(n, np.nan) for m in chosen}
            rest = rows
            if rows.size:
                local[rows], flagged[rows] = self.centres_local(
                    take(points, rows), take(axes, rows), flags=True, check=check,
                    backend="numpy")
        good = rest[~flagged[rest]]
        if good.size:
            shared = CentreSet(local if good.size == n else local[good], robot.scale)
            with np.errstate(invalid="ignore"):
                for m in chosen:
                    values[m.name][good] = m(shared)
        codes = codes.copy()
        codes[valid & flagged] = ILL_CONDITIONED
        return Evaluation(self.robot, local, values, codes == VALID, codes, points, axes, states,
                          single)

    @cached_property
    def compiled(self) -> Any:
        """The compiled centres and measures (``CompiledMeasures``, of the backend).

        None where the plans have no compiled form; built on first use, compiled (or loaded from the
        cache) on its first call.
        """
        from icrgraph.backend._programs import CompiledMeasures

        return None if self.trace is None else CompiledMeasures(self.trace, list(REGISTRY.values()))

    @cached_property
    def _check_tables(self) -> tuple[npt.NDArray[np.int64], ...] | None:
        """The distinct centres' sub-mechanisms as the tables of the compiled velocity check.

        The tables of :data:`~icrgraph.backend._launch.CHECK`, or None where one has a pair it
        does not write.
        """
        from icrgraph.backend._programs import pair_tables

        singularity = self.robot.singularity
        chains = [singularity.plans[g[0]].chain for g in singularity.groups]
        tables = pair_tables(chains)
        if tables is None:
            return None
        platform = np.array([c.body_of(self.robot.platform) for c in chains],
                            dtype=np.int64)
        return (*tables, platform)

    def _checkable(self, backend: str, size: int) -> bool:
        from icrgraph.backend._launch import CHECK, choose

        return (self._check_tables is not None and choose(backend, size, CHECK) == "numba"
                and self._compiled(backend, size) is not None)

    def _check(self, points: Array, axes: Array) -> Indices:
        """Find where a sub-mechanism is not plainly regular, by the compiled check.

        It may be at a singular configuration of its own, or its platform at rest: the general
        path's velocity check decides.
        """
        from icrgraph.backend._launch import CHECK
        from icrgraph.backend._programs import batch_axes

        points = np.ascontiguousarray(points, dtype=np.float64)
        axes, step = batch_axes(axes)
        doubtful = np.empty(len(points), dtype=np.bool_)
        head = (step, *self._check_head)
        CHECK.launch(len(points), (points, axes, *head, doubtful))
        return np.flatnonzero(doubtful)

    @cached_property
    def _check_head(self) -> tuple[Any, ...]:
        from icrgraph.icr._steps import EPS
        from icrgraph.structure._velocity import RANK_TOLERANCE

        frame = self.robot.frame
        # a thousand times wider than the general path's bounds on each side
        tables = self._check_tables or ()   # (read where _checkable has found them)
        return (float(frame.centre[0, 0]), float(frame.centre[0, 1]), float(frame.scale[0]),
                *tables, 1e3 * RANK_TOLERANCE, 1e6 * EPS)

    def _compiled(self, backend: str, size: int) -> Any:
        """Return the compiled kernel if ``backend`` runs a batch of ``size`` there, else None.

        ``backend`` as for :func:`~icrgraph.backend._launch.choose`.
        """
        from icrgraph.backend._config import LOAD_AT
        from icrgraph.backend._launch import CENTRES, choose

        if backend == "numpy":
            return None
        if backend == "auto" and size < LOAD_AT and not (CENTRES.loaded or CENTRES.prepared):
            return None   # a small batch would not load it (nor trace the robot's program)
        if choose(backend, size, self.compiled) == "numba" and self.compiled is not None:
            return self.compiled
        return None

    def bound_for(self, points: Array) -> float | None:
        """Return the traced program's bound, smaller where the inputs' rounding grows estimates.

        Parameters
        ----------
        points : ndarray, shape (N, joints, 2)
            The configurations the program is to run on.

        Returns
        -------
        float or None
            The error estimate above which a configuration is redone: the bound over the
            factor by which the coordinates' rounding grows the estimates; None near the
            origin, where the program's estimates hold as they are (as the general path's,
            :func:`~icrgraph.icr._steps.input_inflation`).

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> f"{robot.evaluator.bound_for(m.points[None]):.2g}"         # its joints up to 16 away
        '2.6e-09'
        >>> f"{robot.evaluator.bound_for(m.points[None] + 1e6):.2g}"   # a million away
        '5.8e-14'
        """
        trace = self.trace
        if trace is None or not len(points):
            return None
        # two reductions over the batch, no copy of it (a million configurations: 112 MB each)
        with np.errstate(invalid="ignore"):
            reach = max(float(np.nanmax(points)), -float(np.nanmin(points)))
        if not np.isfinite(reach):   # an infinite coordinate: its row is invalid, not far
            reach = float(input_inflation(points, 1.0).max()) - 1.0
        inflation = 1.0 + reach / trace.scale
        return None if inflation <= 2.0 else trace.bound / inflation

    def _general_local(self, points: Array, axes: Array, check: bool
                       ) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Centres in the frame by the general path, and which are flagged."""
        world, marks = self.robot.singularity.distinct(points, axes, flags=True, check=check)
        flagged = (marks != 0).any(axis=-1) if marks.size else np.zeros(len(points), bool)
        return unit_rows(self.robot.frame.to_local_homogeneous(world)), flagged

    def centres_local(self, points: Array, axes: Array, *, flags: bool = False,
                      check: bool = False, backend: str = "auto") -> Any:
        """Compute the distinct centres ``(N, G, 3)`` of joint positions ``(N, joints, 2)``.

        As unit homogeneous vectors in the robot's frame: by the compiled kernel (numba, or its
        numpy form: ``backend`` as for :func:`~icrgraph.backend._launch.choose`), with the
        configurations it flags redone by the general path. With ``flags=True``, also which
        configurations have a centre that is ill-conditioned even there ``(N,)``; with
        ``check=True`` every configuration takes the general path with its velocity check, which
        also flags a sub-mechanism at a singular configuration of its own.

        Parameters
        ----------
        points, axes : ndarray, shape (N, joints, 2)
            Configurations.
        flags : bool
            Whether to return each centre's flags too.
        check : bool
            Whether to add the velocity check.
        backend : {"auto", "numba", "numpy"}
            Where they are computed.

        Returns
        -------
        ndarray, shape (N, G, 3)
            The centres (and their flags with ``flags``).

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> robot.centres_local(m.points[None], m.axes[None]).shape
        (1, 3, 3)
        """
        kernel = self.trace
        compiled = None if check else self._compiled(backend, len(points))
        if compiled is not None:
            local, redo = compiled.centres(points, axes, bound=self.bound_for(points))
        elif kernel is not None and not check:
            local, redo = kernel(points, axes, bound=self.bound_for(points))
        else:
            local, redo = np.empty((len(points), self.robot.groups, 3)), np.ones(len(points), bool)
        flagged = np.zeros(len(points), dtype=bool)
        if redo.any():
            rows = np.flatnonzero(redo)
            local[rows], flagged[rows] = self._general_local(points[rows], axes[rows], check)
        return (local, flagged) if flags else local
