"""Instantaneous centres of rotation by circle-diagram (Aronhold–Kennedy) closure.

A plan is computed once from the topology of a mobility-1 chain: the primary centres given
by the joints, then each unknown centre ICR(i, j) as the meet of the lines
ICR(i, k)–ICR(k, j) and ICR(i, l)–ICR(l, j), with every usable third body kept as an
alternative. Where closure stalls (the double-butterfly eight-bar), one centre is taken from
velocity analysis and closure goes on. The plan is then evaluated on numbers (a batch of
configurations at once) or on sympy symbols (closed forms).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from icrgraph._memo import memo
from icrgraph._types import Array, Bools, Codes
from icrgraph.backend._config import one_blas_thread
from icrgraph.errors import MobilityError, TooLargeError
from icrgraph.geometry import Frame
from icrgraph.icr._centres import Centres
from icrgraph.icr._numeric import evaluate_local
from icrgraph.icr._steps import (
    BOUND,
    EPS,
    INACCURATE,
    INVALID,
    JOINT,
    KENNEDY,
    MAX_ALTERNATIVES,
    MAX_BODIES,
    OK,
    REST,
    UNDEFINED,
    VELOCITY,
    Evaluated,
    How,
    Step,
    Steps,
    input_inflation,
    ordered_pair,
)
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import ActuatorChoice, Chain, kinematic_chain
from icrgraph.structure._velocity import (
    RANK_TOLERANCE,
    body_twists,
    null_space,
)

if TYPE_CHECKING:
    pass

__all__ = ["ICRPlan", "icr_plan"]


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
class ICRPlan(Steps):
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
            :func:`~icrgraph.backend._launch.choose`); compiled, every configuration whose centres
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
        self._add_input_rounding(batch, error, flags)
        if single:
            return Centres(self.chain, world[0], methods[0], self.rest, error[0], flags[0],
                           singular[0])
        return Centres(self.chain, world, methods, self.rest, error, flags, singular)

    @memo
    def program(self) -> Any:
        """Every centre's traced program and the kernel that runs it, or None.

        The program (:class:`~icrgraph.icr.CentreTrace` with ``every=True``, in the frame of
        the mechanism's own joints) runs in :data:`~icrgraph.backend._launch.CENTRES` with each
        centre's error estimate; None where the plan has no compiled form (a step by velocity
        analysis).
        """
        from icrgraph.backend._launch import CENTRES
        from icrgraph.icr._trace import CentreTrace

        m = self.chain.mechanism
        try:
            traced = CentreTrace([self], m.ground, m.ground, Frame.of(m.points), every=True)
        except ValueError:
            return None
        return traced, CENTRES

    def _compiled_evaluate(self, batch: Array, axes: Array, check: bool,
                           backend: str) -> Evaluated | None:
        """Run :meth:`_evaluate` by the compiled program, or return None where it does not run.

        The configurations it cannot vouch for are redone by the general path.
        """
        from icrgraph.backend._config import LOAD_AT
        from icrgraph.backend._launch import CHECK, choose
        from icrgraph.backend._programs import batch_axes, pair_tables, run_program

        n = len(batch)
        if backend == "numpy" or not n or (backend == "auto" and n < LOAD_AT
                                            and not ICRPlan.program.known(self)):
            return None   # a small batch: not worth tracing the program
        found = self.program
        if found is None or choose(backend, n, found[1]) != "numba":
            return None
        tables = pair_tables([self.chain]) if check else ()
        if tables is None or (check and choose(backend, n, CHECK) != "numba"):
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

    @memo
    def _methods(self) -> npt.NDArray[np.int8]:
        """How each centre is found by the plan's program (joint, Kennedy; undefined at rest).

        In the order of the chain's body pairs.
        """
        by_pair = {step.pair: step for step in self.steps}
        codes = {How.JOINT: JOINT, How.KENNEDY: KENNEDY, How.REST: UNDEFINED,
                 How.VELOCITY: VELOCITY}

        def code(pair: tuple[int, int]) -> int:
            step = by_pair[pair]
            return code(step.twin) if step.method is How.SAME else codes[step.method]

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
        world, _, error, found, _ = plan._evaluate(batch, axes_batch, check)
        plan._add_input_rounding(batch, error, found)
        at = self.chain.position(*key)
        world, found = world[:, at], found[:, at]
        if single:
            world, found = world[0], found[0]
        return (world, found) if flags else world

    def _evaluate(self, batch: Array, axes: Array, check: bool) -> Evaluated:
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

    def _add_input_rounding(self, batch: Array, error: Array, flags: Codes) -> None:
        """Add to each estimate the rounding the coordinates carry as given, in place.

        A coordinate ``x`` of the world is known to ``EPS |x|``; in the mechanism's frame
        (its joints' centre, its size as the unit) that is ``EPS |x| / size``, which a
        mechanism far from the origin (a four-bar at 1e11) makes larger than every rounding
        of the arithmetic after it. The estimates of the steps, propagated from a rounding of
        their inputs of ``SAFETY EPS``, scale with it (they are linear in it: scaling every
        seed by ``1 + |x| / size`` is an upper bound); a centre it takes past the bound is
        flagged. A pin's centre is the pin as given: exact.
        """
        with np.errstate(invalid="ignore", over="ignore"):
            frame = Frame(np.where(np.isfinite(batch), batch, 0.0))
        inflation = input_inflation(batch, frame.scale)
        if not np.any(inflation > 2.0):   # near the origin: the estimates hold as they are
            return
        pinned = np.zeros(error.shape[1], dtype=bool)
        pinned[[at for at, _ in self._pins]] = True
        grown = np.where(pinned, error, error * inflation[:, None])
        error[:] = grown
        flags[(flags == OK) & ~(error <= BOUND)] = INACCURATE

    @memo
    def _pins(self) -> tuple[tuple[int, int], ...]:
        """The body pairs whose centre is a pin, as (pair index, joint index).

        The pair index is in :attr:`Chain.body_pairs`. A pin's centre is found by its joint, or
        is the same as one that is.
        """
        chain = self.chain
        by_pair = {step.pair: step for step in self.steps}
        out: list[tuple[int, int]] = []
        for step in self.steps:
            source = step
            while source.method is How.SAME and source.same in by_pair:
                source = by_pair[source.twin]
            if source.method is not How.JOINT:
                continue
            pair = chain.pairs[source.joint]
            if pair.joint_kind.centre == "point" and pair.ratio is None:
                out.append((chain.position(*step.pair), pair.pin))
        return tuple(out)

    def _valid_rows(self, batch: Array, axes: Array) -> npt.NDArray[np.bool_]:
        """Return the configurations that can be evaluated.

        Those that are finite, with every slide used a direction.
        """
        ok: Bools = np.asarray(np.isfinite(batch).all(axis=(1, 2)))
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

    def _evaluate_local(self, local: Array, axes: Array, check: bool) -> Evaluated:
        return evaluate_local(self, local, axes, check)

    # -- closed forms -----------------------------------------------------------------------
    @memo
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
        from icrgraph.icr._symbolic import derivation

        return derivation(self, a, b, latex)

    def symbolic(self) -> dict[tuple[int, int], Any]:
        """Return sympy 3-vectors of every centre closure reaches, keyed by body pair.

        The same steps as :meth:`evaluate`. Of the lines each Kennedy step may meet (the
        joints' given lines, then those through the third bodies, best first), the first two
        that are not the same line whatever the coordinates are taken: each line and meet is
        also evaluated at a generic point of the coordinates (random values of every symbol),
        where two lines that always coincide meet in the zero vector. A centre no such pair
        reaches is left out (closure does not give it).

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
        from icrgraph.icr._symbolic import symbolic

        return symbolic(self)


# -- public functions -----------------------------------------------------------------------

def check_bodies(n: int, what: str) -> None:
    """Refuse a chain of ``n`` bodies beyond :data:`MAX_BODIES`, before any work on it.

    Parameters
    ----------
    n : int
        Its bodies.
    what : str
        What it is, for the message.

    Raises
    ------
    TooLargeError
        If ``n`` is more than :data:`MAX_BODIES`.

    Examples
    --------
    >>> check_bodies(10, "a four-bar")
    """
    if n > MAX_BODIES:
        raise TooLargeError(
            f"{what} has {n} bodies, so {n * (n - 1) // 2:,} centres: more than the "
            f"{MAX_BODIES * (MAX_BODIES - 1) // 2:,} of {MAX_BODIES} bodies that an ICR plan is "
            "built for in bounded time. Analyse a sub-mechanism (--without) instead")


def mobility_one_chain(mechanism: Mechanism, without: Iterable[str | int] | None,
                        actuators: ActuatorChoice) -> Chain:
    chain = kinematic_chain(mechanism, actuators=actuators, without=without)
    if chain.grubler == 1:
        return chain
    what = chain.describe()
    fixes: list[tuple[str, str]] = []
    free = [a.name for a in mechanism.actuators if a.name not in chain.locked]
    if chain.grubler > 1:   # fewer freedoms: hold inputs, or take a sub-mechanism
        if free:
            fixes.append(("--lock", f"hold some of its actuators (--lock NAMES: of "
                                    f"{', '.join(free)})"))
        if mechanism.platform is not None:
            fixes.append(("--without", "take one of its mobility-1 sub-mechanisms (--without "
                                       "LINKS; `icrgraph info` of this mechanism lists them)"))
    else:   # more freedoms: free held inputs, or remove links
        if chain.locked:
            fixes.append(("--free", f"free some of its held actuators (--free NAMES: of "
                                    f"{', '.join(chain.locked)})"))
        fixes.append(("--without", "remove links (--without LINKS): a structure moves once a "
                                   "link is taken out"))
    raise MobilityError(
        f"{what} has mobility {chain.grubler}; instantaneous centres need a mobility-1 "
        "mechanism", fixes)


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
    >>> [str(step.method) for step in plan.steps]
    ['joint', 'joint', 'joint', 'joint', 'kennedy', 'kennedy']
    """
    chain = (mechanism if isinstance(mechanism, Chain)
             else mobility_one_chain(mechanism, without, actuators))
    if chain.grubler != 1:
        raise MobilityError(f"{chain.describe()} has mobility {chain.grubler}, not 1")
    n = len(chain.bodies)
    check_bodies(n, chain.describe())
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
            sharing = pinned.setdefault(pair.pin, [a])
            keys = [ordered_pair(other, b) for other in sharing if other != b]
            sharing.append(b)
        for key in keys:
            if centre == "point":
                pin.setdefault(key, pair.pin)
            if key not in depth:
                depth[key] = 0
                steps.append(Step(key, How.JOINT, source=index))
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
                steps.append(Step((i, j), How.KENNEDY, tuple(ks), lines=tuple(given[:2])))
            unknown = [u for u in unknown if u not in new]
            continue
        if not stalled:
            stalled = tuple(unknown)
        seed = max(unknown, key=lambda u: _close(n, known | {u}, [v for v in unknown if v != u],
                                                 normals))
        depth[seed] = 0
        steps.append(Step(seed, How.VELOCITY))
        unknown.remove(seed)
    for i, j in chain.body_pairs:   # pairs across clusters take their representatives' centre
        if rep[i] == rep[j]:
            steps.append(Step((i, j), How.REST))
        elif (i, j) not in depth:
            steps.append(Step((i, j), How.SAME, same=ordered_pair(rep[i], rep[j])))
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
        if step.method is How.KENNEDY:
            i, j = step.pair
            found = np.flatnonzero((order[i] < index) & (order[j] < index))
            found = found[(found != i) & (found != j)]
            worst = np.maximum(deep[i, found], deep[found, j])
            ks = [int(k) for k in
                  found[np.lexsort((found, deep[i, found] + deep[found, j], worst))]]
            # Two third bodies that share one pin with i (or with j) give the same line
            # whatever the geometry (Kennedy on i, k, l): never pair them first.
            second = next((m for m in ks[1:] if not _same_line(pin, i, j, ks[0], m)), None)
            if second is not None:
                ks.remove(second)
                ks.insert(1, second)
            step = Step(step.pair, How.KENNEDY, tuple(ks[:MAX_ALTERNATIVES]), lines=step.lines)
        final.append(step)
    return ICRPlan(chain=chain, steps=tuple(final), stalled=stalled)


