"""The steps of an ICR plan: how each centre is found, and the bound it is found to.

A plan (:class:`~icrgraph.icr.ICRPlan`) is a list of steps over the body pairs of a chain; the
walks over it, numeric (``_numeric``), symbolic (``_symbolic``) and traced for the
compiled backend (``_trace``), read the steps and the constants here.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Any, Self

import numpy as np

from icrgraph._memo import memo
from icrgraph._types import Array, Bools, Codes
from icrgraph.errors import InternalError, UnknownNameError
from icrgraph.structure._chain import Chain

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["BOUND", "FLAGS", "METHODS", "Evaluated", "How", "Step", "Steps", "input_inflation"]


#: What an evaluation of a plan gives: centres (N, pairs, 3), method codes, error estimates,
#: flags (N, pairs), and the singular mask (N,).
Evaluated = tuple[Array, Codes, Array, Codes, Bools]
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



def input_inflation(points: Array, scale: Array | float) -> Array:
    """Return how much the rounding of the coordinates as given grows each error estimate.

    A coordinate ``x`` of the world is known to ``EPS |x|``; in a frame of unit ``scale`` that
    is ``EPS |x| / scale``, which far from the origin (a four-bar at 1e11) is larger than every
    rounding of the arithmetic after it. The estimates, propagated from a rounding of their
    inputs of ``SAFETY EPS``, are linear in it: scaled by ``1 + max |x| / scale`` they bound it.

    Parameters
    ----------
    points : ndarray, shape (N, joints, 2)
        The joints' world coordinates (a non-finite one counts as 0).
    scale : float or ndarray, shape (N,)
        The unit of the frame the centres are computed in.

    Returns
    -------
    ndarray, shape (N,)
        The factor, at least 1.

    Examples
    --------
    >>> import numpy as np
    >>> input_inflation(np.array([[[1e9, 0.0], [1e9 + 2, 0.0]]]), 2.0).tolist()
    [500000002.0]
    """
    with np.errstate(invalid="ignore", over="ignore"):
        finite = np.where(np.isfinite(points), points, 0.0)
        reach = np.max(np.abs(finite), axis=(1, 2), initial=0.0)
        out = 1.0 + np.nan_to_num(reach / scale, nan=0.0, posinf=0.0)
    return np.asarray(out, dtype=np.float64)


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


class How(StrEnum):
    """How a step finds its centre (a string: ``How.KENNEDY == "kennedy"``).

    Attributes
    ----------
    JOINT : str
        The primary centre a joint gives (a pin, or the point at infinity normal to a slide).
    KENNEDY : str
        The meet of two lines through known centres (Aronhold–Kennedy).
    VELOCITY : str
        From velocity analysis, where closure stalls.
    SAME : str
        The centre of another pair (two bodies at relative rest share every centre).
    REST : str
        None: the two bodies never move relative to each other.

    Examples
    --------
    >>> How.KENNEDY == "kennedy", [h.value for h in How]
    (True, ['joint', 'kennedy', 'velocity', 'same', 'rest'])
    """

    JOINT = "joint"
    KENNEDY = "kennedy"
    VELOCITY = "velocity"
    SAME = "same"
    REST = "rest"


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
    >>> icrgraph.icr_plan(icrgraph.load("fourbar")).step_for(1, 3).method
    <How.KENNEDY: 'kennedy'>
    """

    pair: tuple[int, int]
    method: How
    via: tuple[int, ...] = ()
    source: int | None = None
    same: tuple[int, int] | None = None
    #: chain pairs whose primary centre is a line holding this centre (the normal of a pin
    #: in a slot): lines of the Kennedy meet given by the joints, used before ``via``
    lines: tuple[int, ...] = ()

    @property
    def joint(self) -> int:
        """The index of the chain pair whose joint gives the centre (a ``JOINT`` step)."""
        if self.source is None:
            raise InternalError(f"step {self.pair} ({self.method}) has no joint")
        return self.source

    @property
    def twin(self) -> tuple[int, int]:
        """The pair whose centre this one is (a ``SAME`` step)."""
        if self.same is None:
            raise InternalError(f"step {self.pair} ({self.method}) has no twin pair")
        return self.same


def ordered_pair(a: int, b: int) -> tuple[int, int]:
    """Return the body pair ``{a, b}`` as its key ``(i, j)``, ``i < j``."""
    return (a, b) if a < b else (b, a)


def depended_on(steps: Iterable[Step], pairs: Iterable[tuple[int, int]],
                via: Callable[[Step], Iterable[int]] | None = None) -> set[tuple[int, int]]:
    """Return the pairs whose centres those of ``pairs`` are built from, ``pairs`` included.

    A Kennedy step needs the two centres through each third body of ``via(step)`` (all of
    ``step.via`` unless told), a same-centre step its twin.
    """
    by_pair = {step.pair: step for step in steps}
    keep: set[tuple[int, int]] = set()
    todo = list(pairs)
    while todo:
        pair = todo.pop()
        if pair in keep:
            continue
        keep.add(pair)
        step = by_pair[pair]
        if step.method is How.KENNEDY:
            i, j = step.pair
            for k in (step.via if via is None else via(step)):
                todo += [ordered_pair(i, k), ordered_pair(k, j)]
        elif step.method is How.SAME:
            todo.append(step.twin)
    return keep


@dataclass(frozen=True)
class Steps:
    """The steps of a plan over the body pairs of a chain, and how to read them.

    The base of :class:`~icrgraph.icr.ICRPlan`, which adds the walks that evaluate them.
    ``stalled`` lists the centres that closure from the joints alone could not reach.

    Attributes
    ----------
    chain : Chain
        The mobility-1 chain.
    steps : tuple of Step
        One a body pair, in the order they are taken.
    stalled : tuple of (int, int)
        The pairs closure stalled on (found by velocity analysis).

    Examples
    --------
    >>> import icrgraph
    >>> plan = icrgraph.icr_plan(icrgraph.load("fourbar"))
    >>> isinstance(plan, Steps), len(plan.steps)
    (True, 6)
    """

    chain: Chain
    steps: tuple[Step, ...]
    stalled: tuple[tuple[int, int], ...]
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    @memo
    def rest(self) -> frozenset[tuple[int, int]]:
        """The body pairs that never move relative to each other (no centre)."""
        return frozenset(step.pair for step in self.steps if step.method is How.REST)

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

        Raises
        ------
        UnknownNameError
            If a link is not in the chain, or the plan was cut (:meth:`needed_for`) to steps
            that do not find this centre.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.icr_plan(icrgraph.load("fourbar")).step_for(1, 3).method
        <How.KENNEDY: 'kennedy'>
        """
        key = self.chain.pair_of(a, b)
        for step in self.steps:
            if step.pair == key:
                return step
        raise UnknownNameError(f"{self.name(key)} is not in this plan: it was cut to the centres "
                               "others need (needed_for); ask the whole plan")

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
        if step.method is How.JOINT:
            pair = self.chain.pairs[step.joint]
            what = ("contact point, on the line of the profiles' centres" if pair.ratio
                    is not None else "pin" if pair.joint_kind.centre == "point"
                    else "slide (at infinity, normal to it)")
            return f"{self.name(step.pair)} = joint {pair.source} ({what})"
        if step.method is How.VELOCITY:
            return f"{self.name(step.pair)} = from velocity analysis (closure stalls)"
        if step.method is How.REST:
            return (f"{self.name(step.pair)}: none (the two bodies never move relative to each "
                    "other)")
        if step.method is How.SAME:
            return (f"{self.name(step.pair)} = {self.name(step.twin)} (bodies at relative rest "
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

        graph: nx.Graph[str] = nx.Graph(name=self.chain.describe())
        graph.add_nodes_from(self.chain.bodies)
        names = self.chain.bodies
        for order, step in enumerate(self.steps):
            i, j = step.pair
            data: dict[str, Any] = {"method": step.method, "order": order}
            if step.method is How.KENNEDY:
                data["triangles"] = tuple((names[i], names[k], names[j])
                                          for k in step.via[:max(0, 2 - len(step.lines))])
                data["alternatives"] = tuple(names[k] for k in step.via)
                if step.lines:
                    data["normals"] = tuple(self.chain.pairs[k].source for k in step.lines)
            if step.method is How.JOINT:
                data["joint"] = self.chain.pairs[step.joint].source
            graph.add_edge(names[i], names[j], **data)
        return graph

    def needed_for(self, pairs: Iterable[tuple[int, int]]) -> Self:
        """Cut the plan down to the steps that ``pairs`` depend on (cached).

        Parameters
        ----------
        pairs : iterable of (int, int)
            Body pairs whose centres are wanted.

        Returns
        -------
        ICRPlan
            The plan with only the steps they need (of the type of this one).

        Examples
        --------
        >>> import icrgraph
        >>> plan = icrgraph.icr_plan(icrgraph.load("baron2018-rpr"), without=[4])
        >>> wanted = plan.chain.pair_of(1, 7)
        >>> len(plan.needed_for([wanted]).steps) < len(plan.steps)
        True
        """
        key = tuple(sorted(pairs))
        cache = self._memo.setdefault("needed_for", {})   # by the pairs asked for
        if key in cache:
            return cache[key]
        keep = depended_on(self.steps, key)   # every alternative: it may be the better one
        steps = []
        for step in self.steps:
            if step.pair not in keep:
                continue
            if step.method is How.KENNEDY:
                i, j = step.pair
                via = tuple(k for k in step.via
                            if ordered_pair(i, k) in keep and ordered_pair(k, j) in keep)
                step = Step(step.pair, How.KENNEDY, via, lines=step.lines)
            steps.append(step)
        cache[key] = replace(self, steps=tuple(steps))
        return cache[key]
