"""Instantaneous centres of rotation by circle-diagram (Aronhold–Kennedy) closure.

A plan is computed once from the topology of a mobility-1 chain: the primary centres given
by the joints, then each unknown centre ICR(i, j) as the meet of the lines
ICR(i, k)–ICR(k, j) and ICR(i, l)–ICR(l, j), with every usable third body kept as an
alternative. Where closure stalls (the double-butterfly eight-bar), one centre is taken from
velocity analysis and closure goes on. The plan is then evaluated on numbers (a batch of
configurations at once) or on sympy symbols (closed forms).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

import numpy as np
import numpy.typing as npt

from icrgraph.backend._compiled import one_blas_thread
from icrgraph.errors import IndeterminateCentreError, MobilityError, TooLargeError
from icrgraph.geometry import Frame, cartesian, join, unit
from icrgraph.model._joints import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import ActuatorChoice, Chain, kinematic_chain
from icrgraph.structure._velocity import (
    RANK_TOLERANCE,
    body_twists,
    centres_from_twists,
    null_space,
)

if TYPE_CHECKING:
    import networkx as nx

__all__ = [
    "BOUND",
    "FLAGS",
    "METHODS",
    "Centres",
    "ICRPlan",
    "PointAtInfinity",
    "Step",
    "closed_form",
    "icr_plan",
    "instant_centres",
    "velocity_centres",
]

Array = npt.NDArray[np.float64]
METHODS = ("joint", "kennedy", "velocity", "undefined")
JOINT, KENNEDY, VELOCITY, UNDEFINED = range(4)

MAX_ALTERNATIVES = 6
# The largest chain a plan is built for (its centres grow as the square of its bodies).
MAX_BODIES = 150

# The stated accuracy: an unflagged centre is within BOUND of the exact centre of the given
# coordinates, as the sine of the angle between the two as unit homogeneous vectors in the
# mechanism's frame (close to the distance as a fraction of its size, near it). Each centre
# carries an estimate of its error, propagated from rounding through every line and meet
# (or through the velocity null space's gap), times SAFETY; a Kennedy meet whose estimate
# passes TRY tries the other triangles, one that passes BOUND the velocity analysis, and a
# centre still above BOUND is flagged.
BOUND = 1e-8
TRY = 1e-11
SAFETY = 10.0
EPS = float(np.finfo(np.float64).eps)

# Why a centre is not a plain result (Centres.flags).
OK, INACCURATE, SINGULAR, REST, STILL, INVALID = range(6)
FLAGS = (
    "",
    f"ill-conditioned: its error may exceed {BOUND:g} of the mechanism's size",
    "the configuration is singular: the chain has more than one instantaneous motion, so "
    "this centre is not determined",
    "no relative motion: the two bodies never move relative to each other",
    "no relative motion at this instant",
    "the configuration is not valid: a coordinate is not finite, or a slide has no direction",
)


@dataclass(frozen=True)
class Step:
    """How one centre is found.

    From a joint, by Kennedy closure through third bodies ``via`` (best first; the first two are
    used unless ill-conditioned), by velocity analysis, as the centre of another pair ``same`` (two
    bodies at relative rest share every centre), or not at all (``"rest"``: the two bodies never
    move relative to each other).

    Examples
    --------
    >>> import icrgraph
    >>> icr_plan(icrgraph.load("fourbar")).step_for(1, 3).method
    'kennedy'
    """

    pair: tuple[int, int]
    method: Literal["joint", "kennedy", "velocity", "same", "rest"]
    via: tuple[int, ...] = ()
    source: int | None = None
    same: tuple[int, int] | None = None
    #: chain pairs whose primary centre is a line holding this centre (the normal of a pin
    #: in a slot): lines of the Kennedy meet given by the joints, used before ``via``
    lines: tuple[int, ...] = ()


def ordered_pair(a: int, b: int) -> tuple[int, int]:
    """Return the body pair ``{a, b}`` as its key ``(i, j)``, ``i < j``."""
    return (a, b) if a < b else (b, a)


def _same_line(pin: dict[tuple[int, int], int], i: int, j: int, k: int, m: int) -> bool:
    """Whether the Kennedy lines for ICR(i, j) through k and through m always coincide.

    They do where k and m share one pin with i, or with j.
    """
    for end in (i, j):
        a, b = pin.get(ordered_pair(end, k)), pin.get(ordered_pair(end, m))
        if a is not None and a == b:
            return True
    return False


def _rest_clusters(chain: Chain) -> list[int]:
    """For every body, the representative body of its cluster of bodies at relative rest.

    The representative is the lowest-numbered body; the clusters are found by velocity analysis at
    two generic configurations (random displacements of the mechanism's own): a property of the
    topology, not a coincidence.
    """
    m = chain.mechanism
    n = len(chain.bodies)
    rest = np.ones((n, n), dtype=bool)
    rng = np.random.default_rng(1987)
    for _ in range(2):
        points = m.points + rng.uniform(-0.1, 0.1, (1, *m.points.shape)) * m.size
        turn = rng.uniform(-0.3, 0.3, len(m.joints))
        c, s = np.cos(turn), np.sin(turn)
        axes = np.stack([c * m.axes[:, 0] - s * m.axes[:, 1],
                         s * m.axes[:, 0] + c * m.axes[:, 1]], axis=-1)[None]
        vh, dimension = null_space(chain, Frame(points).to_local(points), axes)
        if dimension[0] != 1:
            return list(range(n))   # not generically mobility 1: no clusters to trust
        twists = body_twists(chain, vh[:, -1, :])[0]
        gap = np.linalg.norm(twists[:, None, :] - twists[None, :, :], axis=-1)
        rest &= gap <= 1e-9 * max(float(gap.max()), 1e-300)
    return [int(np.flatnonzero(rest[b])[0]) for b in range(n)]


def _neighbours(n: int, known: set[tuple[int, int]]) -> list[set[int]]:
    """For each body, the bodies its centre with is known.

    A set intersection then gives the third bodies of a Kennedy triangle, instead of a scan of every
    body.
    """
    out: list[set[int]] = [set() for _ in range(n)]
    for i, j in known:
        out[i].add(j)
        out[j].add(i)
    return out


def _closable(near: list[set[int]], pair: tuple[int, int]) -> list[int]:
    """Return the third bodies k, in order, whose centres with both bodies of ``pair`` are known."""
    i, j = pair
    return sorted((near[i] & near[j]) - {i, j})


def _close(n: int, known: set[tuple[int, int]], unknown: list[tuple[int, int]],
           normals: dict[tuple[int, int], list[int]]) -> int:
    """Count how many of ``unknown`` closure reaches from ``known`` (both copied).

    ``normals`` gives the lines the joints put each centre on.
    """
    near, unknown, found = _neighbours(n, known), list(unknown), 0
    while True:
        new = [u for u in unknown
               if len(_closable(near, u)) + len(normals.get(u, ())) >= 2]
        if not new:
            return found
        for i, j in new:
            near[i].add(j)
            near[j].add(i)
        unknown = [u for u in unknown if u not in new]
        found += len(new)


@dataclass(frozen=True)
class ICRPlan:
    """The topology-only recipe that finds every centre of a mobility-1 chain.

    ``stalled`` lists the centres that closure from the joints alone could not reach (empty
    unless the linkage is indeterminate, like the double-butterfly eight-bar).

    Examples
    --------
    >>> import icrgraph
    >>> plan = icr_plan(icrgraph.load("baron2018-rpr"), without=[4])
    >>> print(plan.explain("1", "7"))
    ICR(1,7) = meet of line ICR(1,3)–ICR(3,7) and line ICR(1,2)–ICR(2,7)
    """

    chain: Chain
    steps: tuple[Step, ...]
    stalled: tuple[tuple[int, int], ...]

    @cached_property
    def rest(self) -> frozenset[tuple[int, int]]:
        """The body pairs that never move relative to each other (no centre)."""
        return frozenset(step.pair for step in self.steps if step.method == "rest")

    # -- reading the plan -------------------------------------------------------------------
    def name(self, pair: tuple[int, int]) -> str:
        """``ICR(a,b)``, the centre of a body pair named by its bodies.

        Parameters
        ----------
        pair : (int, int)
            Two bodies of the chain.

        Returns
        -------
        str
            ``ICR(a,b)`` by the bodies' names.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.icr_plan(icrgraph.load("fourbar")).name((0, 2))
        'ICR(1,3)'
        """
        a, b = (self.chain.bodies[i] for i in pair)
        return f"ICR({a},{b})"

    def step_for(self, a: str | int, b: str | int) -> Step:
        """Return the step that finds ICR(a, b).

        Parameters
        ----------
        a, b : str or int
            Two links.

        Returns
        -------
        Step
            The step that finds their centre.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.icr_plan(icrgraph.load("fourbar")).step_for(1, 3).method
        'kennedy'
        """
        key = self.chain.pair_of(a, b)
        return next(step for step in self.steps if step.pair == key)

    def explain(self, a: str | int, b: str | int) -> str:
        """One line saying how ICR(a, b) is found.

        Parameters
        ----------
        a, b : str or int
            Two links.

        Returns
        -------
        str
            How their centre is found, in words.

        Examples
        --------
        >>> import icrgraph
        >>> print(icrgraph.icr_plan(icrgraph.load("fourbar")).explain(1, 2))
        ICR(1,2) = joint O2 (pin)
        """
        step = self.step_for(a, b)
        i, j = step.pair
        if step.method == "joint":
            pair = self.chain.pairs[step.source]
            what = ("contact point, on the line of the profiles' centres" if pair.ratio
                    is not None else "pin" if pair.joint_kind.centre == "point"
                    else "slide (at infinity, normal to it)")
            return f"{self.name(step.pair)} = joint {pair.source} ({what})"
        if step.method == "velocity":
            return f"{self.name(step.pair)} = from velocity analysis (closure stalls)"
        if step.method == "rest":
            return (f"{self.name(step.pair)}: none (the two bodies never move relative to each "
                    "other)")
        if step.method == "same":
            return (f"{self.name(step.pair)} = {self.name(step.same)} (bodies at relative rest "
                    "share their centres)")
        lines = [self.chain.pairs[k].joint_kind.line_words.format(self.chain.pairs[k].source)
                 for k in step.lines]
        lines += [f"line {self.name(ordered_pair(i, k))}–{self.name(ordered_pair(k, j))}"
                  for k in step.via]
        return f"{self.name(step.pair)} = meet of {lines[0]} and {lines[1]}"

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table

        names = self.chain.bodies
        rows = [(self.name(s.pair), self.explain(names[s.pair[0]], names[s.pair[1]]))
                for s in self.steps]
        return html_table(f"ICR plan of {self.chain.describe()}: {len(self.steps)} centres",
                          rows, ("centre", "how"))

    def __str__(self) -> str:
        lines = [f"ICR plan of {self.chain.describe()}: {len(self.steps)} centres"]
        lines += ["  " + self.explain(*(self.chain.bodies[i] for i in s.pair)) for s in self.steps]
        if self.stalled:
            lines.append("  closure alone stalls on: " + ", ".join(map(self.name, self.stalled)))
        return "\n".join(lines)

    def circle_diagram(self) -> nx.Graph:
        """Build the circle diagram: bodies as nodes, one edge per centre, in the order found.

        Each edge has ``method`` (joint, kennedy, velocity), ``order`` and, for derived
        centres, ``triangles``: the two triangles (i, k, j) and (i, l, j) that gave it.

        Returns
        -------
        networkx.Graph
            Bodies as nodes, an edge per centre known, with how and in what order it is found.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.icr_plan(icrgraph.load("fourbar")).circle_diagram().number_of_edges()
        6
        """
        import networkx as nx

        graph = nx.Graph(name=self.chain.describe())
        graph.add_nodes_from(self.chain.bodies)
        names = self.chain.bodies
        for order, step in enumerate(self.steps):
            i, j = step.pair
            data: dict[str, Any] = {"method": step.method, "order": order}
            if step.method == "kennedy":
                data["triangles"] = tuple((names[i], names[k], names[j])
                                          for k in step.via[:max(0, 2 - len(step.lines))])
                data["alternatives"] = tuple(names[k] for k in step.via)
                if step.lines:
                    data["normals"] = tuple(self.chain.pairs[k].source for k in step.lines)
            if step.method == "joint":
                data["joint"] = self.chain.pairs[step.source].source
            graph.add_edge(names[i], names[j], **data)
        return graph

    # -- evaluation -------------------------------------------------------------------------
    def evaluate(self, points: npt.ArrayLike | None = None,
                 axes: npt.ArrayLike | None = None, *, check: bool = True,
                 backend: str = "auto") -> Centres:
        """Every centre at one configuration ``(joints, 2)`` or a batch ``(N, joints, 2)``.

        Parameters
        ----------
        points, axes : array_like, optional
            Joint positions and slide directions (default: the mechanism's own).
        check : bool
            Also run the velocity analysis of every configuration (one batched SVD), to flag
            singular configurations (more than one instantaneous motion) and bodies at rest
            relative to each other at that instant. Without it only ill-conditioned steps
            use velocity analysis.
        backend : {"auto", "numba", "numpy"}
            Where the plan's straight-line program runs (see
            :func:`~icrgraph.backend._compiled.choose`); compiled, every configuration whose centres
            are not all within the bound, or (with ``check``) whose velocity analysis is not
            plainly regular, is redone by the general path: the same results to rounding.

        Returns
        -------
        Centres
            The centres, how each was found, its estimated error and flags; the batch axis
            of the input is kept. Invalid rows (NaN, inf, a zero slide axis) are flagged,
            never raised.

        Examples
        --------
        >>> import icrgraph, numpy as np
        >>> m = icrgraph.load("fourbar")
        >>> plan = icrgraph.icr_plan(m)
        >>> plan.evaluate(np.stack([m.points, m.points + 1.0])).xy(1, 2)   # a batch of two
        array([[0., 0.],
               [1., 1.]])
        """
        single, batch, axes_batch = self.chain.mechanism.batch(points, axes)
        fast = self._compiled_evaluate(batch, axes_batch, check, backend)
        world, methods, error, flags, singular = (
            self._evaluate(batch, axes_batch, check) if fast is None else fast)
        if single:
            return Centres(self.chain, world[0], methods[0], self.rest, error[0], flags[0],
                           singular[0])
        return Centres(self.chain, world, methods, self.rest, error, flags, singular)

    @cached_property
    def program(self) -> Any:
        """Every centre's traced program and the kernel that runs it, or None.

        The program (:class:`~icrgraph.icr.CentreKernel` with ``every=True``, in the frame of
        the mechanism's own joints) runs in :data:`~icrgraph.backend._compiled.CENTRES` with each
        centre's error estimate; None where the plan has no compiled form (a step by velocity
        analysis).
        """
        from icrgraph.backend._compiled import CENTRES
        from icrgraph.icr._trace import CentreKernel

        m = self.chain.mechanism
        try:
            traced = CentreKernel([self], m.ground, m.ground, Frame.of(m.points), every=True)
        except ValueError:
            return None
        return traced, CENTRES

    def _compiled_evaluate(self, batch: Array, axes: Array, check: bool,
                           backend: str) -> tuple[Array, ...] | None:
        """Run :meth:`_evaluate` by the compiled program, or return None where it does not run.

        The configurations it cannot vouch for are redone by the general path.
        """
        from icrgraph.backend._compiled import (
            CHECK,
            LOAD_AT,
            batch_axes,
            choose,
            pair_tables,
            run_program,
        )

        n = len(batch)
        if backend == "numpy" or not n or (backend == "auto" and n < LOAD_AT
                                            and "program" not in self.__dict__):
            return None   # a small batch: not worth tracing the program
        found = self.program
        if found is None or choose(backend, n, found[1]) != "numba":
            return None
        tables = pair_tables([self.chain]) if check else None
        if check and (tables is None or choose(backend, n, CHECK) != "numba"):
            return None
        traced = found[0]
        pairs = len(self.chain.body_pairs)
        points = np.ascontiguousarray(batch, dtype=np.float64)
        turned, step = batch_axes(axes)
        local, redo, error = run_program(traced, points, axes, estimates=True)
        cx, cy = (float(c) for c in traced.centre)
        if check:
            doubtful = np.empty(n, dtype=np.bool_)
            head = (step, cx, cy, traced.scale, *tables, np.array([-1], dtype=np.int64),
                    1e3 * RANK_TOLERANCE, 1e6 * EPS)
            CHECK.launch(n, (points, turned, *head, doubtful))
            redo |= doubtful
        redo |= ~self._valid_rows(batch, axes)
        frame = Frame.of(self.chain.mechanism.points)
        with np.errstate(invalid="ignore", divide="ignore"):
            world = frame.canonical_world(local)
        methods = np.broadcast_to(self._methods, (n, pairs)).copy()
        flags = np.where(methods == UNDEFINED, REST, OK).astype(np.int8)
        world[:, methods[0] == UNDEFINED] = np.nan
        error[:, methods[0] == UNDEFINED] = 0.0
        singular = np.zeros(n, dtype=bool)
        rows = np.flatnonzero(redo)
        if rows.size:
            w, m, e, f, sg = self._evaluate(batch[rows], axes[rows], check)
            world[rows], methods[rows], error[rows], flags[rows], singular[rows] = w, m, e, f, sg
        return world, methods, error, flags, singular

    @cached_property
    def _methods(self) -> npt.NDArray[np.int8]:
        """How each centre is found by the plan's program (joint, Kennedy; undefined at rest).

        In the order of the chain's body pairs.
        """
        by_pair = {step.pair: step for step in self.steps}
        codes = {"joint": JOINT, "kennedy": KENNEDY, "rest": UNDEFINED, "velocity": VELOCITY}

        def code(pair: tuple[int, int]) -> int:
            step = by_pair[pair]
            return code(step.same) if step.method == "same" else codes[step.method]

        return np.array([code(p) for p in self.chain.body_pairs], dtype=np.int8)

    def centre(self, a: str | int, b: str | int, points: npt.ArrayLike | None = None,
               axes: npt.ArrayLike | None = None, *, flags: bool = False,
               check: bool = False) -> Any:
        """Evaluate ICR(a, b) alone, ``(3,)`` or ``(N, 3)``.

        Only the steps it depends on are evaluated (see :meth:`needed_for`). With ``flags=True``,
        also its flags (see :data:`FLAGS`), ``()`` or ``(N,)``; ``check`` as for :meth:`evaluate`.

        Parameters
        ----------
        a, b : str or int
            Two links.
        points, axes : array_like, optional
            A configuration or a batch (default: the file's).
        flags : bool
            Whether to return its flags too.
        check : bool
            Whether to add the velocity check (as for :meth:`evaluate`).

        Returns
        -------
        ndarray, shape (..., 3)
            Their centre, homogeneous, canonical (and its flags with ``flags``).

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.icr_plan(icrgraph.load("baron2018-rpr"), without=[4]).centre(1, 7).round(3)
        array([9.334, 8.223, 1.   ])
        """
        key = self.chain.pair_of(a, b)
        plan = self.needed_for([key])
        single, batch, axes_batch = plan.chain.mechanism.batch(points, axes)
        world, _, _, found, _ = plan._evaluate(batch, axes_batch, check)
        at = self.chain.position(*key)
        world, found = world[:, at], found[:, at]
        if single:
            world, found = world[0], found[0]
        return (world, found) if flags else world

    def _evaluate(self, batch: Array, axes: Array, check: bool) -> tuple[Array, ...]:
        """World centres, methods, error estimates, flags and the singular mask."""
        pairs = len(self.chain.body_pairs)
        n = len(batch)
        world = np.full((n, pairs, 3), np.nan)
        methods = np.full((n, pairs), UNDEFINED, dtype=np.int8)
        error = np.full((n, pairs), np.inf)
        flags = np.full((n, pairs), INVALID, dtype=np.int8)
        singular = np.zeros(n, dtype=bool)
        valid = self._valid_rows(batch, axes)
        rows = np.flatnonzero(valid)
        if rows.size:
            frame = Frame(batch[rows])
            h, m, e, f, sing = self._evaluate_local(frame.to_local(batch[rows]), axes[rows],
                                                    check)
            found = frame.canonical_world(h)
            for at, pin in self._pins:   # a pin's centre is the pin, exactly as given
                found[:, at, :2] = batch[rows, pin]
                found[:, at, 2] = 1.0
            found[m == UNDEFINED] = np.nan
            world[rows], methods[rows], error[rows], flags[rows] = found, m, e, f
            singular[rows] = sing
        return world, methods, error, flags, singular

    @cached_property
    def _pins(self) -> tuple[tuple[int, int], ...]:
        """The body pairs whose centre is a pin, as (pair index, joint index).

        The pair index is in :attr:`Chain.body_pairs`. A pin's centre is found by its joint, or
        is the same as one that is.
        """
        chain = self.chain
        by_pair = {step.pair: step for step in self.steps}
        out = []
        for step in self.steps:
            source = step
            while source.method == "same" and source.same in by_pair:
                source = by_pair[source.same]
            if source.method != "joint":
                continue
            pair = chain.pairs[source.source]
            if pair.joint_kind.centre == "point" and pair.ratio is None:
                out.append((chain.position(*step.pair), pair.point))
        return tuple(out)

    def _valid_rows(self, batch: Array, axes: Array) -> npt.NDArray[np.bool_]:
        """Return the configurations that can be evaluated.

        Those that are finite, with every slide used a direction.
        """
        ok = np.isfinite(batch).all(axis=(1, 2))
        slides = [p.axis_joint for p in self.chain.pairs if p.axis_joint is not None]
        if slides:
            turned = axes[:, slides]
            ok &= np.isfinite(turned).all(axis=(1, 2)) & (np.hypot(
                turned[..., 0], turned[..., 1]) > 0).all(axis=1)
        for pair in self.chain.pairs:   # a slide along two pins needs them apart
            if pair.axis_pins is not None:
                gap = batch[:, pair.axis_pins[1]] - batch[:, pair.axis_pins[0]]
                ok &= np.hypot(gap[:, 0], gap[:, 1]) > 0
        return ok

    def needed_for(self, pairs: Iterable[tuple[int, int]]) -> ICRPlan:
        """Cut the plan down to the steps that ``pairs`` depend on (cached).

        Parameters
        ----------
        pairs : iterable of (int, int)
            Body pairs whose centres are wanted.

        Returns
        -------
        ICRPlan
            The plan with only the steps they need.

        Examples
        --------
        >>> import icrgraph
        >>> plan = icrgraph.icr_plan(icrgraph.load("baron2018-rpr"), without=[4])
        >>> wanted = plan.chain.pair_of(1, 7)
        >>> len(plan.needed_for([wanted]).steps) < len(plan.steps)
        True
        """
        key = tuple(sorted(pairs))
        cache = self.__dict__.setdefault("_needed", {})
        if key in cache:
            return cache[key]
        by_pair = {step.pair: step for step in self.steps}
        keep: set[tuple[int, int]] = set()
        todo = list(key)
        while todo:
            pair = todo.pop()
            if pair in keep:
                continue
            keep.add(pair)
            step = by_pair[pair]
            if step.method == "kennedy":   # every alternative: it may be the better one
                i, j = step.pair
                for k in step.via:
                    todo += [ordered_pair(i, k), ordered_pair(k, j)]
            if step.method == "same":
                todo.append(step.same)
        steps = []
        for step in self.steps:
            if step.pair not in keep:
                continue
            if step.method == "kennedy":
                i, j = step.pair
                via = tuple(k for k in step.via
                            if ordered_pair(i, k) in keep and ordered_pair(k, j) in keep)
                step = Step(step.pair, "kennedy", via, lines=step.lines)
            steps.append(step)
        cache[key] = ICRPlan(self.chain, tuple(steps), self.stalled)
        return cache[key]

    def _evaluate_local(self, local: Array, axes: Array, check: bool) -> tuple[Array, ...]:
        """Evaluate valid configurations in the local frame.

        Unit homogeneous centres, methods, error estimates, flags and the singular mask.
        """
        chain = self.chain
        batch = local.shape[0]
        pairs = len(chain.body_pairs)
        h = np.zeros((batch, pairs, 3))
        methods = np.zeros((batch, pairs), dtype=np.int8)
        error = np.zeros((batch, pairs))
        flags = np.zeros((batch, pairs), dtype=np.int8)
        velocity = _Velocity(chain, local, axes)
        singular = velocity.all().singular if check else np.zeros(batch, dtype=bool)
        for step in self.steps:
            at = chain.position(*step.pair)
            if step.method == "joint":
                h[:, at], _ = unit(_primary(chain, step.source, local, axes))
                error[:, at] = SAFETY * EPS
                if check:   # two bodies pinned together but at rest: every point is a centre
                    flags[velocity.all().still[:, at], at] = STILL
                continue
            if step.method == "same":
                other = chain.position(*step.same)
                h[:, at], methods[:, at] = h[:, other], methods[:, other]
                error[:, at], flags[:, at] = error[:, other], flags[:, other]
                continue
            if step.method == "rest":
                methods[:, at], flags[:, at], error[:, at] = UNDEFINED, REST, 0.0
                continue
            if step.method == "velocity":
                found = velocity.all()
                h[:, at], error[:, at] = found.centres[:, at], found.error[:, at]
                methods[:, at] = VELOCITY
            else:
                normals = [_given_line(chain, k, local, axes) for k in step.lines]
                h[:, at], error[:, at] = _kennedy(chain, h, error, step, normals)
                methods[:, at] = KENNEDY
                rows = np.flatnonzero(~(error[:, at] <= BOUND))
                if rows.size:   # no triangle is well conditioned: velocity analysis
                    found = velocity.rows(rows)
                    better = found.error[:, at] < error[rows, at]
                    chosen = rows[better]
                    h[chosen, at] = found.centres[better, at]
                    error[chosen, at] = found.error[better, at]
                    methods[chosen, at] = VELOCITY
            flags[:, at] = np.where(error[:, at] <= BOUND, OK, INACCURATE)
            if check:
                found = velocity.all()
                flags[found.still[:, at], at] = STILL
                flags[singular, at] = SINGULAR
        methods[(flags == STILL) | (flags == SINGULAR)] = UNDEFINED
        return h, methods, error, flags, singular

    # -- closed forms -----------------------------------------------------------------------
    @cached_property
    def symbols(self) -> dict[str, Any]:
        """The sympy symbols of the joint coordinates.

        ``x_P1``, ``y_P1``, and for P joints the slide direction ``u_S``, ``v_S``.
        """
        import sympy

        table: dict[str, Any] = {}
        for joint in self.chain.mechanism.joints:
            table[f"x_{joint.name}"] = sympy.Symbol(f"x_{joint.name}", real=True)
            table[f"y_{joint.name}"] = sympy.Symbol(f"y_{joint.name}", real=True)
            if KINDS[joint.type].axis:
                table[f"u_{joint.name}"] = sympy.Symbol(f"u_{joint.name}", real=True)
                table[f"v_{joint.name}"] = sympy.Symbol(f"v_{joint.name}", real=True)
        return table

    def derivation(self, a: str | int, b: str | int, *, latex: bool = False
                   ) -> list[tuple[str, str]]:
        """Derive ICR(a, b) as the steps the plan takes to it, each centre named.

        As the paper's equations 2-4 write its S, Q and R: ``(centre, expression)`` pairs, in order.

        A joint's centre is its pin ``(x_J, y_J, 1)``, a slide's the direction at infinity
        normal to it ``(-v_J, u_J, 0)``; ``p × q`` is the line through two points and
        ``l × m`` the meet of two lines (homogeneous coordinates: see :meth:`symbolic` for
        the expanded form).

        Parameters
        ----------
        a, b : str or int
            Two links.
        latex : bool
            Whether to write LaTeX.

        Returns
        -------
        list of (str, str)
            Each centre the plan takes, named, and how it is found.

        Examples
        --------
        >>> import icrgraph
        >>> plan = icr_plan(icrgraph.load("baron2018-rpr"), without=[4])
        >>> plan.derivation("1", "7")[-1]
        ('ICR(1,7)', '(ICR(1,3) × ICR(3,7)) × (ICR(1,2) × ICR(2,7))')
        """
        key = self.chain.pair_of(a, b)
        joints = self.chain.mechanism.joints
        times = r" \times " if latex else " × "

        def name(pair: tuple[int, int]) -> str:
            i, j = (self.chain.bodies[k] for k in pair)
            return rf"\mathrm{{ICR}}({i},{j})" if latex else f"ICR({i},{j})"

        def symbol(letter: str, joint: str) -> str:
            return f"{letter}_{{{joint}}}" if latex else f"{letter}_{joint}"

        by_pair = {step.pair: step for step in self.steps}
        used: set[tuple[int, int]] = set()
        todo = [key]
        while todo:   # the centres the first two lines of each meet depend on
            pair = todo.pop()
            if pair in used:
                continue
            used.add(pair)
            step = by_pair[pair]
            if step.method == "kennedy":
                i, j = pair
                for k in step.via[:max(0, 2 - len(step.lines))]:
                    todo += [ordered_pair(i, k), ordered_pair(k, j)]
            elif step.method == "same":
                todo.append(step.same)
        out = []
        for step in self.steps:
            if step.pair not in used:
                continue
            if step.method == "joint":
                pair = self.chain.pairs[step.source]
                if pair.ratio is not None:
                    c1, c2 = (joints[k].name for k in pair.axis_pins)
                    r = f"{pair.ratio:.6g}"
                    text = (f"{c1} + {r} ({c2} - {c1}): the contact of {pair.source}, on the "
                            "line of its profiles' centres")
                elif pair.joint_kind.centre == "point":
                    j = joints[pair.point].name
                    text = f"({symbol('x', j)}, {symbol('y', j)}, 1): the pin {j}"
                elif pair.axis_pins is not None:
                    s1, s2 = (joints[k].name for k in pair.axis_pins)
                    text = (f"the direction normal to {s1}{s2} (at infinity): "
                            f"({symbol('y', s1)} - {symbol('y', s2)}, "
                            f"{symbol('x', s2)} - {symbol('x', s1)}, 0)")
                else:
                    j = joints[pair.axis_joint].name
                    text = (f"(-{symbol('v', j)}, {symbol('u', j)}, 0): the direction normal "
                            f"to the slide {j} (at infinity)")
            elif step.method == "kennedy":
                i, j = step.pair
                lines = [f"n_{self.chain.pairs[k].source}" for k in step.lines[:2]]
                lines += [f"({name(ordered_pair(i, k))}{times}{name(ordered_pair(k, j))})"
                          for k in step.via[:max(0, 2 - len(lines))]]
                text = times.join(lines)
                for k in step.lines[:2]:   # the given line, named first
                    pair = self.chain.pairs[k]
                    how, p, q = pair.joint_kind.line(pair)
                    pin, other = joints[p].name, joints[q].name
                    if how == "normal":
                        given = (f"({symbol('u', other)}, {symbol('v', other)}, "
                                f"-{symbol('u', other)} {symbol('x', pin)} - "
                                f"{symbol('v', other)} {symbol('y', pin)}): the normal to "
                                f"{pair.source}'s slot or face through {pin}")
                    else:
                        given = (f"({symbol('x', pin)}, {symbol('y', pin)}, 1){times}"
                                f"({symbol('x', other)}, {symbol('y', other)}, 1): the common "
                                f"normal of {pair.source}, through {pin} and {other}")
                    out.append((f"n_{pair.source}", given))
            elif step.method == "same":
                text = f"{name(step.same)} (the two bodies at relative rest share it)"
            else:
                text = "from velocity analysis (closure stalls here)"
            out.append((name(step.pair), text))
        return out

    def symbolic(self) -> dict[tuple[int, int], Any]:
        """Return sympy 3-vectors of every centre closure reaches, keyed by body pair.

        The same steps as :meth:`evaluate`, with the first two alternatives of each.

        Returns
        -------
        dict of (int, int) to sympy.Matrix
            The homogeneous closed form of every centre closure reaches.

        Examples
        --------
        >>> import icrgraph
        >>> forms = icrgraph.icr_plan(icrgraph.load("fourbar")).symbolic()
        >>> forms[(0, 1)].T
        Matrix([[x_O2, y_O2, 1]])
        """
        import sympy

        s = self.symbols
        joints = self.chain.mechanism.joints
        h: dict[tuple[int, int], Any] = {}
        for step in self.steps:
            if step.method == "joint":
                pair = self.chain.pairs[step.source]
                if pair.ratio is not None:   # a contact: on its centres' line, at the ratio
                    a, b = (joints[p].name for p in pair.axis_pins)
                    r = sympy.nsimplify(pair.ratio)
                    h[step.pair] = sympy.Matrix([
                        s[f"x_{a}"] + r * (s[f"x_{b}"] - s[f"x_{a}"]),
                        s[f"y_{a}"] + r * (s[f"y_{b}"] - s[f"y_{a}"]), 1])
                elif pair.joint_kind.centre == "point":
                    name = joints[pair.point].name
                    h[step.pair] = sympy.Matrix([s[f"x_{name}"], s[f"y_{name}"], 1])
                elif pair.axis_pins is not None:
                    a, b = (joints[p].name for p in pair.axis_pins)
                    dx = s[f"x_{b}"] - s[f"x_{a}"]
                    dy = s[f"y_{b}"] - s[f"y_{a}"]
                    h[step.pair] = sympy.Matrix([-dy, dx, 0])
                else:
                    name = joints[pair.axis_joint].name
                    h[step.pair] = sympy.Matrix([-s[f"v_{name}"], s[f"u_{name}"], 0])
            elif step.method == "kennedy":
                i, j = step.pair
                lines = []
                for k in step.lines[:2]:
                    pair = self.chain.pairs[k]
                    how, p, q = pair.joint_kind.line(pair)
                    name, other = joints[p].name, joints[q].name
                    if how == "normal":   # u (x - x_pin) + v (y - y_pin) = 0
                        u, v = s[f"u_{other}"], s[f"v_{other}"]
                        lines.append(sympy.Matrix([u, v, -u * s[f"x_{name}"]
                                                   - v * s[f"y_{name}"]]))
                    else:
                        lines.append(sympy.Matrix([s[f"x_{name}"], s[f"y_{name}"], 1]).cross(
                            sympy.Matrix([s[f"x_{other}"], s[f"y_{other}"], 1])))
                for k in step.via[:max(0, 2 - len(lines))]:
                    p, q = h.get(ordered_pair(i, k)), h.get(ordered_pair(k, j))
                    lines.append(None if p is None or q is None else p.cross(q))
                if None not in lines:
                    h[step.pair] = lines[0].cross(lines[1])
            elif step.method == "same" and step.same in h:
                h[step.pair] = h[step.same]
        return h


def _given_line(chain: Chain, k: int, local: Array, axes: Array) -> tuple[Array, Array]:
    """Return pair k's line-valued primary centre (unit) and its error.

    A normal through a point is as exact as its inputs; a join of two points loses what their
    closeness costs.
    """
    line, norm = unit(_primary(chain, k, local, axes))
    error = np.full(len(local), SAFETY * EPS)
    pair = chain.pairs[k]
    how, p, q = pair.joint_kind.line(pair)
    if how == "join":
        hp, hq = (np.hypot(np.hypot(local[:, i, 0], local[:, i, 1]), 1.0) for i in (p, q))
        with np.errstate(divide="ignore"):
            error *= np.maximum(1.0, hp * hq / norm)
    return line, error


def _primary(chain: Chain, source: int, local: Array, axes: Array) -> Array:
    pair = chain.pairs[source]
    return pair.joint_kind.primary(pair, chain, local, axes)


def _line(chain: Chain, h: Array, error: Array, i: int, k: int,
          j: int) -> tuple[Array, Array]:
    """Return the Kennedy line ICR(i, k)–ICR(k, j) as a unit vector, and its error estimate.

    The error is the ends' errors over the sine of the angle between them (their separation, near
    the mechanism), plus its own rounding.
    """
    a, b = chain.position(i, k), chain.position(k, j)
    line, sine = unit(join(h[:, a], h[:, b]))
    with np.errstate(divide="ignore", invalid="ignore"):
        return line, (error[:, a] + error[:, b]) / sine + SAFETY * EPS


def _meet(first: tuple[Array, Array], second: tuple[Array, Array]) -> tuple[Array, Array]:
    """Return the meet of two lines with their error estimates, and its own."""
    point, sine = unit(join(first[0], second[0]))
    with np.errstate(divide="ignore", invalid="ignore"):
        estimate = (first[1] + second[1]) / sine + SAFETY * EPS
    return point, np.where(np.isfinite(estimate), estimate, np.inf)


def _kennedy(chain: Chain, h: Array, error: Array, step: Step,
             normals: list[tuple[Array, Array]] | None = None) -> tuple[Array, Array]:
    """Meet the first two lines of ``step``; return the unit centres and their error estimates.

    The joints' ``normals`` come first, then the Kennedy lines; where the error estimate passes
    :data:`TRY`, the best-conditioned pair of all the alternatives is taken.
    """
    i, j = step.pair
    normals = normals or []
    first = (normals + [_line(chain, h, error, i, k, j)
                        for k in step.via[:max(0, 2 - len(normals))]])[:2]
    point, estimate = _meet(first[0], first[1])
    rows = np.flatnonzero(~(estimate <= TRY))
    if not rows.size or len(step.via) + len(normals) == 2:
        return point, estimate
    sub_h, sub_error = h[rows], error[rows]
    lines = [(line[rows], e[rows]) for line, e in normals]
    lines += [_line(chain, sub_h, sub_error, i, k, j) for k in step.via]
    best_point, best_estimate = point[rows], estimate[rows]
    for a, b in itertools.combinations(range(len(lines)), 2):
        candidate, candidate_estimate = _meet(lines[a], lines[b])
        better = candidate_estimate < best_estimate
        best_point = np.where(better[:, None], candidate, best_point)
        best_estimate = np.where(better, candidate_estimate, best_estimate)
    point[rows], estimate[rows] = best_point, best_estimate
    return point, estimate


@dataclass(frozen=True)
class _Found:
    """Velocity analysis of a batch.

    Unit centres, their error estimates, which pairs are at rest at that instant, and which
    configurations are singular.
    """

    centres: Array
    error: Array
    still: npt.NDArray[np.bool_]
    singular: npt.NDArray[np.bool_]


class _Velocity:
    """Velocity analysis on demand: of every configuration (once), or of some rows."""

    def __init__(self, chain: Chain, local: Array, axes: Array) -> None:
        self.chain, self.local, self.axes = chain, local, axes
        self._all: _Found | None = None

    def all(self) -> _Found:
        if self._all is None:
            self._all = _velocity_local(self.chain, self.local, self.axes)
        return self._all

    def rows(self, rows: npt.NDArray[np.intp]) -> _Found:
        if self._all is not None:
            a = self._all
            return _Found(a.centres[rows], a.error[rows], a.still[rows], a.singular[rows])
        return _velocity_local(self.chain, self.local[rows], self.axes[rows])


def _velocity_local(chain: Chain, local: Array, axes: Array) -> _Found:
    """Velocity-analysis centres in the local frame, with error estimates.

    The rounding of the null vector grows as the gap between the zero singular value and the next
    closes, and a centre's relative error as its bodies' relative twist is small.
    """
    matrix = chain.constraint_matrix(local, axes)
    n = len(local)
    if matrix.shape[-1] == 0:
        empty = np.zeros((n, len(chain.body_pairs), 3))
        return _Found(empty, np.zeros(empty.shape[:2]), np.zeros(empty.shape[:2], bool),
                      np.zeros(n, bool))
    _, values, vh = np.linalg.svd(matrix, full_matrices=True)
    unknowns = matrix.shape[-1]
    largest = np.maximum(values[:, :1], 1e-300)
    rank = (values > RANK_TOLERANCE * largest).sum(axis=-1)
    singular = unknowns - rank > 1
    # the smallest singular value of the constraints on the motion (the gap)
    gap = np.take_along_axis(values, np.clip(unknowns - 2, 0, values.shape[1] - 1)
                             * np.ones((n, 1), dtype=int), axis=1)[:, 0] / largest[:, 0]
    twists = body_twists(chain, vh[:, -1, :])
    centres = centres_from_twists(chain, twists)
    size = np.linalg.norm(centres, axis=-1)
    # At rest at this instant: a relative twist at the level of rounding. (A small but
    # real one gives a centre whose error estimate says how far to trust it.)
    still = size <= 1e3 * EPS * size.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        error = SAFETY * EPS / (gap[:, None] * size)
        unit_centres = centres / size[..., None]
    error = np.where(still | singular[:, None], np.inf, error)
    return _Found(np.where(still[..., None], 0.0, unit_centres), error, still, singular)


# -- public functions -----------------------------------------------------------------------

def _mobility_one_chain(mechanism: Mechanism, without: Iterable[str | int] | None,
                        actuators: ActuatorChoice) -> Chain:
    chain = kinematic_chain(mechanism, actuators=actuators, without=without)
    if chain.grubler == 1:
        return chain
    what = chain.describe()
    fixes = ["remove links (--without)"]
    if mechanism.actuators:
        fixes.append("lock some actuators (--lock NAMES) or free them (--free NAMES)")
    if mechanism.platform is not None:
        fixes.append(f"pick one of its mobility-1 sub-mechanisms (`icrgraph info "
                     f"{mechanism.name}` lists them)")
    raise MobilityError(
        f"{what} has mobility {chain.grubler}; instantaneous centres need a mobility-1 "
        f"mechanism: {'; '.join(fixes)}")


@one_blas_thread()
def icr_plan(
    mechanism: Mechanism | Chain,
    *,
    without: Iterable[str | int] | None = (),
    actuators: ActuatorChoice = "auto",
) -> ICRPlan:
    """Plan the closure of a mobility-1 mechanism, or of ``mechanism`` without some links.

    The plan depends on the topology only: build it once, evaluate it on any configuration.

    Parameters
    ----------
    mechanism : Mechanism or Chain
        The mechanism (or a chain already built from it).
    without : collection of str or int, optional
        Links removed: a sub-mechanism.
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked. The default locks them all when links are removed (the
        sub-mechanism of a robot) and frees them otherwise (a driven linkage); a collection
        of names locks those only (see :func:`~icrgraph.structure.locked_actuators`).

    Returns
    -------
    ICRPlan
        The steps that find every centre.

    Raises
    ------
    MobilityError
        If the chain does not have mobility 1; the message says what to change.
    TooLargeError
        If the chain has more bodies than :data:`MAX_BODIES`.

    Examples
    --------
    >>> import icrgraph
    >>> plan = icr_plan(icrgraph.load("fourbar"))
    >>> [step.method for step in plan.steps]
    ['joint', 'joint', 'joint', 'joint', 'kennedy', 'kennedy']
    """
    chain = (mechanism if isinstance(mechanism, Chain)
             else _mobility_one_chain(mechanism, without, actuators))
    if chain.grubler != 1:
        raise MobilityError(f"{chain.describe()} has mobility {chain.grubler}, not 1")
    n = len(chain.bodies)
    if n > MAX_BODIES:
        raise TooLargeError(
            f"{chain.describe()} has {n} bodies, so {n * (n - 1) // 2:,} centres: more than "
            f"the {MAX_BODIES * (MAX_BODIES - 1) // 2:,} of {MAX_BODIES} bodies that the plan "
            "is built for in bounded time. Analyse a sub-mechanism (--without) instead")
    # Bodies that never move relative to each other (a rigid sub-structure, such as a
    # triangle of links) form one cluster, and share every centre: closure works on one
    # representative body of each cluster.
    rep = _rest_clusters(chain)
    reps = sorted(set(rep))
    depth: dict[tuple[int, int], int] = {}
    steps: list[Step] = []
    # A pin shared by several bodies is the centre of every pair of them.
    pinned: dict[int, list[int]] = {}
    pin: dict[tuple[int, int], int] = {}   # body pair -> the joint whose pin is its centre
    # A pin in a slot puts its centre on a line (the normal to the slot through the pin):
    # one line of its meet, given.
    normals: dict[tuple[int, int], list[int]] = {}
    for index, pair in enumerate(chain.pairs):
        a, b = (rep[body] for body in pair.bodies)
        if a == b:
            continue
        keys = [ordered_pair(a, b)]
        centre = pair.joint_kind.centre
        if centre == "line":
            normals.setdefault(keys[0], []).append(index)
            continue
        if centre == "point":
            sharing = pinned.setdefault(pair.point, [a])
            keys = [ordered_pair(other, b) for other in sharing if other != b]
            sharing.append(b)
        for key in keys:
            if centre == "point":
                pin.setdefault(key, pair.point)
            if key not in depth:
                depth[key] = 0
                steps.append(Step(key, "joint", source=index))
    unknown = [(i, j) for i, j in chain.body_pairs
               if i in reps and j in reps and (i, j) not in depth]
    stalled: tuple[tuple[int, int], ...] = ()
    while unknown:
        known = set(depth)
        near = _neighbours(n, known)
        new = {u: _closable(near, u) for u in unknown}
        new = {u: ks for u, ks in new.items() if len(ks) + len(normals.get(u, ())) >= 2}
        if new:
            for (i, j), ks in new.items():
                given = normals.get((i, j), [])
                cost = sorted([0] * len(given) + [max(depth[ordered_pair(i, k)],
                                                      depth[ordered_pair(k, j)]) for k in ks])
                depth[(i, j)] = 1 + cost[1]
                steps.append(Step((i, j), "kennedy", tuple(ks), lines=tuple(given[:2])))
            unknown = [u for u in unknown if u not in new]
            continue
        if not stalled:
            stalled = tuple(unknown)
        seed = max(unknown, key=lambda u: _close(n, known | {u}, [v for v in unknown if v != u],
                                                 normals))
        depth[seed] = 0
        steps.append(Step(seed, "velocity"))
        unknown.remove(seed)
    for i, j in chain.body_pairs:   # pairs across clusters take their representatives' centre
        if rep[i] == rep[j]:
            steps.append(Step((i, j), "rest"))
        elif (i, j) not in depth:
            steps.append(Step((i, j), "same", same=ordered_pair(rep[i], rep[j])))
    # Every third body whose two centres come earlier is an alternative, shallowest first.
    # (As matrices over the bodies: one comparison a step, not a scan of every body.)
    order = np.full((n, n), len(steps) + 1)
    deep = np.zeros((n, n), dtype=np.int64)
    for index, step in enumerate(steps):
        order[step.pair], order[step.pair[::-1]] = index, index
    for (i, j), d in depth.items():
        deep[i, j] = deep[j, i] = d
    final = []
    for index, step in enumerate(steps):
        if step.method == "kennedy":
            i, j = step.pair
            ks = np.flatnonzero((order[i] < index) & (order[j] < index))
            ks = ks[(ks != i) & (ks != j)]
            worst = np.maximum(deep[i, ks], deep[ks, j])
            ks = [int(k) for k in ks[np.lexsort((ks, deep[i, ks] + deep[ks, j], worst))]]
            # Two third bodies that share one pin with i (or with j) give the same line
            # whatever the geometry (Kennedy on i, k, l): never pair them first.
            second = next((m for m in ks[1:] if not _same_line(pin, i, j, ks[0], m)), None)
            if second is not None:
                ks.remove(second)
                ks.insert(1, second)
            step = Step(step.pair, "kennedy", tuple(ks[:MAX_ALTERNATIVES]), lines=step.lines)
        final.append(step)
    return ICRPlan(chain=chain, steps=tuple(final), stalled=stalled)


@dataclass(frozen=True)
class Centres:
    """Instantaneous centres of every body pair of a chain, for one configuration or a batch.

    Attributes
    ----------
    chain : Chain
        The chain.
    homogeneous : ndarray, shape (..., pairs, 3)
        ``(x, y, 1)`` for a finite centre, a unit direction ``(dx, dy, 0)`` for a centre at
        infinity, NaN where there is none.
    methods : ndarray of int8, shape (..., pairs)
        Indices into :data:`METHODS`: how each was found.
    rest : frozenset of (int, int)
        The body pairs that never move relative to each other.
    error : ndarray, shape (..., pairs)
        Each centre's estimated error, as the sine of the angle to the exact centre (unit
        homogeneous vectors in the mechanism's frame; about the distance as a fraction of its
        size, near it). A centre is within :data:`BOUND` of the exact one or flagged.
    flags : ndarray of int8, shape (..., pairs)
        Indices into :data:`FLAGS`: 0 for a plain result, else why it is not.
    singular : ndarray of bool, shape (...)
        Configurations with more than one instantaneous motion (found only with
        ``check=True``).

    Examples
    --------
    >>> import icrgraph
    >>> found = icrgraph.instant_centres(icrgraph.load("slider-crank"), actuators="free")
    >>> found["1", "4"]                                   # the slide: at infinity, up
    array([0., 1., 0.])
    >>> found.method("2", "4"), found.flags.tolist()
    ('kennedy', [0, 0, 0, 0, 0, 0])
    """

    chain: Chain
    homogeneous: Array
    methods: npt.NDArray[np.int8]
    rest: frozenset[tuple[int, int]] = frozenset()
    error: Array | None = None
    flags: npt.NDArray[np.int8] | None = None
    singular: Any = False

    @property
    def pairs(self) -> tuple[tuple[str, str], ...]:
        """The body pairs, by name, in the order of :attr:`homogeneous`."""
        names = self.chain.bodies
        return tuple((names[i], names[j]) for i, j in self.chain.body_pairs)

    def _position(self, a: str | int, b: str | int) -> int:
        return self.chain.position(*self.chain.pair_of(a, b))

    def __getitem__(self, pair: tuple[str | int, str | int]) -> Array:
        """Homogeneous centre of two bodies (or links) by name: ``centres["1", "7"]``."""
        return self.homogeneous[..., self._position(*pair), :]

    def xy(self, a: str | int, b: str | int) -> Array:
        """Cartesian centre ``(..., 2)``; NaN where it is at infinity.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        ndarray, shape (..., 2)
            The centre's coordinates (NaN at infinity or where there is none).

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").xy(1, 2)
        array([0., 0.])
        """
        return cartesian(self.homogeneous[..., self._position(a, b), :])

    def at_infinity(self, a: str | int, b: str | int) -> npt.NDArray[np.bool_] | bool:
        """Whether ICR(a, b) is at infinity.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        bool or ndarray of bool
            Whether the centre is at infinity.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.instant_centres(icrgraph.load("slider-crank"), actuators="free")
        >>> found.at_infinity(1, 4)
        True
        """
        w = self.homogeneous[..., self._position(a, b), 2]
        return w == 0 if np.ndim(w) else bool(w == 0)

    def method(self, a: str | int, b: str | int) -> str | npt.NDArray[np.str_]:
        """How ICR(a, b) was found: ``joint``, ``kennedy``, ``velocity`` or ``undefined``.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        str or ndarray of str
            How it was found, a name of :data:`METHODS`.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").method(1, 3)
        'kennedy'
        """
        codes = self.methods[..., self._position(a, b)]
        names = np.array(METHODS)[codes]
        return str(names) if names.ndim == 0 else names

    def flag(self, a: str | int, b: str | int) -> str | npt.NDArray[np.str_]:
        """Why ICR(a, b) is not a plain result ('' where it is): see :data:`FLAGS`.

        Parameters
        ----------
        a, b : str or int
            The two links.

        Returns
        -------
        str or ndarray of str
            Why it is not a plain result, a name of :data:`FLAGS`.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").flag(1, 3)
        ''
        """
        if self.flags is None:
            return ""
        names = np.array(FLAGS)[self.flags[..., self._position(a, b)]]
        return str(names) if names.ndim == 0 else names

    def rows(self) -> list[dict[str, Any]]:
        """One dict per centre of a single configuration, for tables and JSON.

        Where it is, how it was found, its estimated error, and why it is undefined or flagged.

        Returns
        -------
        list of dict
            One per centre: its pair, how it was found, x and y or its direction, and its error.

        Raises
        ------
        ValueError
            If the centres are a batch, not a single configuration.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.instant_centres(icrgraph.load("fourbar"), actuators="free").rows()[0]["method"]
        'joint'
        """
        if self.homogeneous.ndim != 2:
            raise ValueError("rows() needs the centres of a single configuration")
        out = []
        count = len(self.pairs)
        flags = self.flags if self.flags is not None else np.zeros(count, dtype=np.int8)
        error = self.error if self.error is not None else np.zeros(count)
        for (a, b), h, code, flag, estimate in zip(self.pairs, self.homogeneous,
                                                   self.methods, flags, error, strict=True):
            row: dict[str, Any] = {"pair": [a, b], "method": METHODS[code]}
            if np.isnan(h).any():
                key = ordered_pair(self.chain.body_index[a], self.chain.body_index[b])
                why = FLAGS[flag] or ("no relative motion: the two bodies never move relative "
                                      "to each other" if key in self.rest else
                                      "undefined at this configuration")
                row.update(x=None, y=None, at_infinity=False, undefined={"x": why, "y": why})
            elif h[2] == 0:
                row.update(direction=[float(h[0]), float(h[1])], at_infinity=True)
            else:
                row.update(x=float(h[0]), y=float(h[1]), at_infinity=False)
            if not np.isnan(h).any():
                row["error"] = float(estimate) if np.isfinite(estimate) else None
                if row["error"] is None:
                    row.setdefault("undefined", {})["error"] = "no estimate"
            if flag == INACCURATE:
                row["flagged"] = FLAGS[flag]
            out.append(row)
        return out

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table, point_text

        title = f"centres of {self.chain.describe()}"
        if self.homogeneous.ndim != 2:
            return html_table(title, [("configurations", str(len(self.homogeneous))),
                                      ("centres each", str(len(self.pairs)))])
        flags = self.flags if self.flags is not None else np.zeros(len(self.pairs), np.int8)
        rows = [(f"{a},{b}", point_text(h), METHODS[code], FLAGS[flag])
                for (a, b), h, code, flag in zip(self.pairs, self.homogeneous, self.methods,
                                                 flags, strict=True)]
        return html_table(title, rows, ("pair", "centre", "how", "flag"))


def instant_centres(
    mechanism: Mechanism,
    points: npt.ArrayLike | None = None,
    axes: npt.ArrayLike | None = None,
    *,
    without: Iterable[str | int] | None = (),
    actuators: ActuatorChoice = "auto",
) -> Centres:
    """Find all instantaneous centres of a mobility-1 mechanism (or a sub-mechanism).

    A sub-mechanism is the mechanism ``without`` some links. At its own configuration, at ``points``
    ``(joints, 2)``, or at a batch ``(N, joints, 2)``.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism.
    points, axes : array_like, optional
        Joint positions and slide directions, ``(joints, 2)`` or a batch ``(N, joints, 2)``
        (default: the file's configuration).
    without : collection of str or int, optional
        Links removed (a sub-mechanism).
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked (see :func:`~icrgraph.structure.locked_actuators`).

    Returns
    -------
    Centres
        Every centre, how it was found, its error estimate and flags.

    Raises
    ------
    MobilityError
        If the chain has not mobility 1.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> instant_centres(robot, without=[5]).xy(1, 7).round(2)      # the paper's S
    array([8.  , 7.33])
    >>> instant_centres(robot, without=[4]).xy(2, 7).round(2)      # the paper's Q
    array([9.26, 6.71])
    """
    return icr_plan(mechanism, without=without, actuators=actuators).evaluate(points, axes)


def velocity_centres(
    mechanism: Mechanism | Chain,
    points: npt.ArrayLike | None = None,
    axes: npt.ArrayLike | None = None,
    *,
    without: Iterable[str | int] | None = (),
    actuators: ActuatorChoice = "auto",
) -> Centres:
    """Find the same centres from velocity analysis alone, with their error estimates.

    From the null space of the constraints; singular configurations and bodies at rest flagged.

    Parameters
    ----------
    mechanism : Mechanism or Chain
        The mechanism (or its chain).
    points, axes : array_like, optional
        Joint positions and slide directions, one configuration or a batch.
    without : collection of str or int, optional
        Links removed.
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked.

    Returns
    -------
    Centres
        Every centre, by the velocity analysis.

    Raises
    ------
    MobilityError
        If the chain does not have mobility 1 (as for :func:`icr_plan`).

    Examples
    --------
    >>> import icrgraph
    >>> velocity_centres(icrgraph.load("baron2018-rpr"), without=[5]).xy(1, 7).round(2)
    array([8.  , 7.33])
    """
    chain = (mechanism if isinstance(mechanism, Chain)
             else _mobility_one_chain(mechanism, without, actuators))
    single, batch, axes_batch = chain.mechanism.batch(points, axes)
    frame = Frame(batch)
    found = _velocity_local(chain, frame.to_local(batch), axes_batch)
    world = frame.canonical_world(found.centres)
    defined = ~found.still & ~found.singular[:, None]
    methods = np.where(defined, VELOCITY, UNDEFINED).astype(np.int8)
    flags = np.where(found.singular[:, None], SINGULAR, np.where(found.still, STILL, np.where(
        found.error <= BOUND, OK, INACCURATE))).astype(np.int8)
    world[~defined] = np.nan
    if single:
        return Centres(chain, world[0], methods[0], frozenset(), found.error[0], flags[0],
                       found.singular[0])
    return Centres(chain, world, methods, frozenset(), found.error, flags, found.singular)


class PointAtInfinity(NamedTuple):
    """A closed form at infinity: the homogeneous triple ``(x, y, 0)``.

    The centre is the point at infinity in the direction ``(x, y)`` (the normal of a slide, say).

    Attributes
    ----------
    x, y : sympy.Expr
        The direction.
    w : int
        0.

    Examples
    --------
    >>> import icrgraph
    >>> closed_form(icrgraph.load("slider-crank"), 1, 4)     # the slide's normal
    PointAtInfinity(x=-v_S, y=u_S, w=0)
    """

    x: Any
    y: Any
    w: Any


#: Largest symbolic centre (sympy operation count) that :func:`closed_form` cancels.
MAX_CANCEL = 1500


def closed_form(
    mechanism: Mechanism,
    a: str | int,
    b: str | int,
    *,
    without: Iterable[str | int] | None = (),
    actuators: ActuatorChoice = "auto",
) -> tuple[Any, Any] | PointAtInfinity:
    """Return the centre ICR(a, b) as sympy expressions of the joint coordinates.

    The symbols are ``x_J``, ``y_J`` for joint J and ``u_J``, ``v_J`` for the direction of
    a P joint's slide (see :attr:`ICRPlan.symbols`).

    Parameters
    ----------
    mechanism : Mechanism
        A mobility-1 mechanism, or one whose links ``without`` removed leave one.
    a, b : str or int
        The two links.
    without : collection of str or int, optional
        Links removed: a sub-mechanism (as for :func:`icr_plan`).
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked, as for :func:`icr_plan`.

    Returns
    -------
    tuple of sympy expressions, or PointAtInfinity
        ``(x, y)`` of a finite centre; a :class:`PointAtInfinity` ``(x, y, 0)`` for a centre
        that is at infinity whatever the configuration. Expressions are cancelled to one
        fraction while the cross products hold at most ``MAX_CANCEL`` operations; larger
        ones are left as the quotient of nested products (cancelling them can take
        minutes and gives tens of thousands of terms).

    Raises
    ------
    IndeterminateCentreError
        If closure cannot reach the centre (only velocity analysis finds it).
    IcrGraphError
        If ``a`` and ``b`` are one body, or the chain does not have mobility 1.

    Examples
    --------
    >>> import icrgraph
    >>> x, y = closed_form(icrgraph.load("fourbar"), 1, 3)
    >>> sorted(str(s) for s in x.free_symbols)[:4]
    ['x_A', 'x_B', 'x_O2', 'x_O4']
    >>> closed_form(icrgraph.load("slider-crank"), 1, 4)
    PointAtInfinity(x=-v_S, y=u_S, w=0)
    """
    import sympy

    plan = icr_plan(mechanism, without=without, actuators=actuators)
    step = plan.step_for(a, b)
    h = plan.symbolic().get(step.pair)
    if h is None:
        raise IndeterminateCentreError(
            f"{plan.name(step.pair)} of {plan.chain.describe()} is found by velocity analysis "
            "(closure stalls): it has no closed form by Kennedy closure")
    # Whether w vanishes identically, by exact evaluation at random rational points
    # (Schwartz-Zippel): expanding a deep chain of cross products can take minutes.
    rng = np.random.default_rng(0)
    symbols = sorted(h[2].free_symbols, key=str)
    at_infinity = all(
        h[2].subs({v: sympy.Rational(int(rng.integers(-10**6, 10**6)), 997)
                   for v in symbols}) == 0 for _ in range(3))
    small = sympy.count_ops(h) <= MAX_CANCEL
    tidy = sympy.cancel if small else (lambda e: e)
    if at_infinity:
        return PointAtInfinity(tidy(h[0]), tidy(h[1]), sympy.Integer(0))
    return tidy(h[0] / h[2]), tidy(h[1] / h[2])
