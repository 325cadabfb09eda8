"""A mechanism in, its centres out: the functions most work on centres starts from.

Each builds the plan of the mobility-1 chain (``icr_plan``) and evaluates it on numbers
(``instant_centres``), takes the centres from a velocity analysis instead
(``velocity_centres``, the independent check), or on sympy symbols (``closed_form``).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from icrgraph.errors import IndeterminateCentreError, InternalError
from icrgraph.geometry import Frame
from icrgraph.icr._centres import Centres
from icrgraph.icr._numeric import velocity_local
from icrgraph.icr._plan import icr_plan, mobility_one_chain
from icrgraph.icr._steps import (
    BOUND,
    INACCURATE,
    OK,
    SINGULAR,
    STILL,
    UNDEFINED,
    VELOCITY,
    How,
)
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import ActuatorChoice, Chain

__all__ = ["MAX_CANCEL", "PointAtInfinity", "closed_form", "instant_centres", "symbolic_centre",
           "velocity_centres"]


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
             else mobility_one_chain(mechanism, without, actuators))
    single, batch, axes_batch = chain.mechanism.batch(points, axes)
    frame = Frame(batch)
    found = velocity_local(chain, frame.to_local(batch), axes_batch)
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
    _, h = symbolic_centre(plan, a, b)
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


def symbolic_centre(plan: Any, a: str | int, b: str | int) -> tuple[Any, Any]:
    """Return the step that finds ICR(a, b) and its homogeneous closed form, checked.

    Parameters
    ----------
    plan : ICRPlan
        The plan.
    a, b : str or int
        The two links.

    Returns
    -------
    tuple
        The plan's step for the pair and the closed form ``(x, y, w)`` (sympy), which agrees
        with the numeric centre where that is unflagged.

    Raises
    ------
    IndeterminateCentreError
        If closure gives the centre no closed form (or one that disagrees with the numbers).

    Examples
    --------
    >>> import icrgraph
    >>> step, h = symbolic_centre(icrgraph.icr_plan(icrgraph.load("fourbar")), 1, 3)
    >>> len(h)
    3
    """
    step = plan.step_for(a, b)
    h = plan.symbolic().get(step.pair)
    if h is None:
        raise IndeterminateCentreError(
            f"{plan.name(step.pair)} of {plan.chain.describe()} has no closed form by Kennedy "
            "closure: " + ("it is found by velocity analysis (closure stalls)"
                           if step.method is How.VELOCITY else
                           "every construction of it passes through a centre closure does not "
                           "reach (found by velocity analysis), or meets two lines that are one "
                           "line whatever the configuration")
            + "; its numeric value is still found (icrgraph icr)")
    _check_against_numbers(plan, step, h)
    return step, h


#: How far the closed form may differ from the numeric centre (sine of the angle between the
#: two as unit homogeneous vectors in the mechanism's frame, as the centres' BOUND).
CLOSED_FORM_AGREES = 1e-6


def _check_against_numbers(plan: Any, step: Any, h: Any) -> None:
    """Evaluate the closed form ``h`` where the numeric centre is known; refuse a mismatch.

    At the file's configuration and at random displacements of it (the constructions are
    functions of the coordinates), in the mechanism's frame: where the numeric centre is
    unflagged, the two must be the same point.
    """
    import sympy

    m = plan.chain.mechanism
    symbols = plan.symbols
    frame = Frame.of(m.points)
    rng = np.random.default_rng(7)
    points = np.concatenate([m.points[None], m.points + rng.uniform(
        -0.05, 0.05, (4, *m.points.shape)) * m.size])
    turn = rng.uniform(-0.2, 0.2, (4, len(m.joints)))
    axes = np.concatenate([m.axes[None], np.stack([
        np.cos(turn) * m.axes[:, 0] - np.sin(turn) * m.axes[:, 1],
        np.sin(turn) * m.axes[:, 0] + np.cos(turn) * m.axes[:, 1]], axis=-1)])
    found = plan.evaluate(points, axes)
    flags = found.flags if found.flags is not None else np.zeros(found.homogeneous.shape[:2])
    position = plan.chain.position(*step.pair)
    local = frame.to_local(points)
    names = list(symbols)
    values = []
    for name in names:   # each symbol's values in the frame (directions as they are)
        kind, joint = name[0], m.joint_index(name[2:])
        values.append(local[:, joint, "xy".index(kind)] if kind in "xy"
                      else axes[:, joint, "uv".index(kind)])
    form = sympy.lambdify([symbols[n] for n in names], list(h), modules="numpy")
    vectors = np.array([np.broadcast_to(np.asarray(c, dtype=np.float64), len(points))
                        for c in form(*values)]).T
    numeric = frame.to_local_homogeneous(found.homogeneous[:, position])
    for k in range(len(points)):
        if flags[k, position] != 0 or not np.all(np.isfinite(numeric[k])):
            continue
        u, v = vectors[k], numeric[k]
        norms = np.linalg.norm(u) * np.linalg.norm(v)
        if not norms > 0 or np.linalg.norm(np.cross(u, v)) > CLOSED_FORM_AGREES * norms:
            raise InternalError(
                f"the closed form of {plan.name(step.pair)} of {plan.chain.describe()} does not "
                f"agree with its numeric value at {'the file' if k == 0 else 'a displaced'} "
                "configuration: it is not given (please report this with the file)")
