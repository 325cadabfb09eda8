"""The compiled backend: one module of numba kernels, compiled once per machine.

Every kernel is in :mod:`icrgraph.backend._kernels`, ordinary source; none is generated per
robot. A robot's centres are its traced program (:class:`~icrgraph.icr.Program`: op codes
over registers) given to :data:`CENTRES` as data, which runs it over blocks of configurations
and computes the registry's measures in the same pass; the determinant, the velocity check and
the direct Jacobian read a chain's pairs from tables (:func:`pair_tables`), Newton's method a
position model's equations (:meth:`~icrgraph.kinematics.PositionModel.newton_tables`). So a new
robot, or an edit of a file, compiles nothing.

The kernels release the GIL: a large batch is cut into one range of configurations a thread
(Python threads, so nothing of numba's threading layers: sweeps fork process pools safely), a
small one runs in the calling thread.

The module is written to a cache folder (``ICRGRAPH_CACHE_DIR``, else
``$XDG_CACHE_HOME/icrgraph/kernels`` or ``~/.cache/icrgraph/kernels``), named by the hash of
its source, and its functions are compiled with ``cache=True``: the first use on a machine
compiles each (``icrgraph cache --warm`` compiles them all at once), every later process loads
the machine code. The numpy path is the reference, and the fallback where numba is absent, the
cache folder cannot be written, or the backend is ``numpy`` (:data:`config`, or
``ICRGRAPH_BACKEND=numpy``, read at each call).

With ``backend="auto"`` a batch of at least :data:`LOAD_AT` configurations takes the compiled
path, and so does any batch once its kernel is loaded in the process or prepared for a long
computation (:func:`prepare`); a small batch never imports numba, so one configuration never
waits for a compiler.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.backend._launch import (
    CENTRES,
    DETERMINANT,
    Kernel,
)
from icrgraph.errors import ArgumentError, InternalError

__all__ = [
    "CompiledMeasures",
    "batch_axes",
    "determinant_kernel",
    "locked_determinant",
    "pair_tables",
    "program_arguments",
    "run_program",
]


# -- the one module of kernels --------------------------------------------------------------------




def batch_axes(axes: npt.ArrayLike) -> tuple[Array, int]:
    """Slide directions for a kernel, and the step of their batch index.

    One set broadcast to the batch is passed once (step 0), not copied for every configuration.

    Parameters
    ----------
    axes : array_like
        Slide directions, one configuration (joints, 2) or a batch (N, joints, 2).

    Returns
    -------
    tuple of (ndarray, int)
        The directions, contiguous, and the batch stride (0 for one set shared by every
        configuration).

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> axes = np.broadcast_to(icrgraph.load("slider-crank").axes, (5, 4, 2))
    >>> batch_axes(axes)[1]                   # one set, shared: not copied
    0
    """
    axes = np.asarray(axes, dtype=np.float64)
    if axes.ndim == 3 and axes.strides[0] == 0:
        return np.ascontiguousarray(axes[:1]), 0
    return np.ascontiguousarray(axes), 1


def run_program(kernel: Any, points: Array, axes: Array | None, *, estimates: bool = False,
                measures: bool = False, bound: float | None = None
                ) -> tuple[npt.NDArray[Any], ...]:
    """Run the traced program of ``kernel`` (a CentreTrace) on ``points``, compiled.

    Parameters
    ----------
    kernel : CentreTrace
        The traced program, with its frame.
    points : ndarray, shape (N, joints, 2)
        Joint positions.
    axes : ndarray, optional
        Slide directions, one set (broadcast) or one per configuration.
    estimates : bool
        Whether to return each centre's error estimate ``(N, G)`` too.
    measures : bool
        Whether to return the registry's measures ``(M, N)`` too (NaN where redone).
    bound : float, optional
        The error estimate above which a configuration is redone (default: the trace's,
        :data:`~icrgraph.icr.BOUND`); a smaller one where the inputs' rounding is larger than
        the trace's estimates count (far from the frame's origin).

    Returns
    -------
    tuple of ndarray
        The centres ``(N, G, 3)`` (unit homogeneous, in the frame), the redo mask ``(N,)``,
        then the estimates and the measures where asked.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> found, redo = run_program(robot.trace, robot.mechanism.points[None], None)
    >>> found.shape, redo.tolist()
    ((1, 3, 3), [False])
    """
    from icrgraph.measures import REGISTRY

    points = np.ascontiguousarray(points, dtype=np.float64)
    n, p = len(points), kernel.program
    slides = bool(kernel.slides and axes is not None)
    if slides and axes is not None:
        turned, step = batch_axes(axes)
    else:
        turned, step = np.zeros((1, kernel.joints, 2)), 0
    groups = len(p.results)
    out = np.empty((n, groups, 3))
    redo = np.empty(n, dtype=np.bool_)
    errors = np.empty((n, groups) if estimates else (0, groups))
    values = np.empty((n, len(REGISTRY)) if measures else (0, len(REGISTRY)))
    cx, cy = (float(c) for c in kernel.centre)
    arguments = program_arguments(kernel)
    if bound is not None:
        arguments = (*arguments[:-1], float(bound))
    head = (step, slides, cx, cy, kernel.scale, *arguments, p.block)
    tail = (estimates, values, measures, kernel.scale)
    CENTRES.launch(n, (points, turned, *head, out, redo, errors, *tail))
    found: tuple[npt.NDArray[Any], ...] = (out, redo)
    if estimates:
        found += (errors,)
    if measures:
        found += (values.T,)
    return found


class CompiledMeasures:
    """A robot's centres and measures, compiled in one pass.

    The robot's traced program runs as data in :data:`CENTRES`, shared by every robot and
    compiled once per machine; the measures are computed in the same pass.

    Parameters
    ----------
    kernel : CentreTrace
        The traced program of the centres.
    measures : sequence of Measure
        The registry entries computed with them (the whole registry, in its order).

    Attributes
    ----------
    kernel : CentreTrace
        The traced program.
    measures : tuple of Measure
        The measures, in the order of the rows of the values.

    Notes
    -----
    ``kernel(points, axes)`` returns the centres ``(N, G, 3)`` (unit homogeneous, in the
    robot's frame), the measures ``(M, N)`` (NaN where redone) and the redo mask ``(N,)``,
    exactly as the numpy path of :class:`~icrgraph.icr.CentreTrace` followed by the
    registry's vectorised functions on the rows it keeps.

    Examples
    --------
    >>> import icrgraph
    >>> type(icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).compiled).__name__
    'CompiledMeasures'
    """

    def __init__(self, kernel: Any, measures: Sequence[Any]) -> None:
        from icrgraph.measures import REGISTRY

        if [m.name for m in measures] != list(REGISTRY):
            raise ArgumentError("the compiled measures are the registry's, in its order")
        self.kernel = kernel
        self.measures = tuple(measures)

    @property
    def loaded(self) -> bool:
        """Whether the compiled code is loaded in this process."""
        return CENTRES.loaded

    @property
    def prepared(self) -> bool:
        """Whether a long computation asked for it (:func:`prepare`): :data:`CENTRES`'s."""
        return CENTRES.prepared

    @prepared.setter
    def prepared(self, value: bool) -> None:
        CENTRES.prepared = value

    def cached(self) -> bool:
        """Whether compiled code of this kernel is on disk (no compiler needed to load it).

        Returns
        -------
        bool
            Whether its compiled code is on disk.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> isinstance(robot.compiled.cached(), bool)
        True
        """
        return CENTRES.loaded or CENTRES.cached()

    def load(self) -> None:
        """Load (or compile) the kernel now.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> callable(robot.compiled.load)
        True
        """
        run_program(self.kernel, np.zeros((0, self.kernel.joints, 2)), None, measures=True)

    def __call__(self, points: Array, axes: Array | None = None, *, bound: float | None = None
                 ) -> tuple[Array, Array, npt.NDArray[np.bool_]]:
        """Compute centres, measures and the redo mask of joint positions ``(N, joints, 2)``.

        Centres ``(N, G, 3)``, measures ``(M, N)`` (one row per measure, in the order of
        :attr:`measures`; NaN where redone) and the redo mask ``(N,)``, with slide directions
        ``axes`` (one set for all, broadcast, or one per configuration), redone above ``bound``
        (see :func:`run_program`). The inputs are never written.
        """
        centres, redo, values = run_program(self.kernel, points, axes, measures=True,
                                            bound=bound)
        return centres, values, redo

    def centres(self, points: Array, axes: Array | None = None, *, bound: float | None = None
                ) -> tuple[Array, npt.NDArray[np.bool_]]:
        """Compute the centres and the redo mask alone (see :meth:`__call__`).

        Parameters
        ----------
        points : ndarray, shape (N, joints, 2)
            Joint positions.
        axes : ndarray, optional
            Slide directions.
        bound : float, optional
            The error estimate above which a row is redone (see :func:`run_program`).

        Returns
        -------
        tuple of ndarray
            The centres ``(N, G, 3)`` and which rows it could not vouch for.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.compiled.centres(robot.mechanism.points[None])[0].shape
        (1, 3, 3)
        """
        centres, redo = run_program(self.kernel, points, axes, bound=bound)
        return centres, redo


def pair_tables(chains: Sequence[Any]) -> tuple[npt.NDArray[np.int64], ...] | None:
    """Write the pairs of ``chains`` as the tables of :data:`CHECK` and :data:`DIRECT`.

    Kind (0 R, 1 P, 2 slot), bodies, pin, slide ends, axis joint, and each chain's first pair, its
    constraint rows and its bodies; None where a pair is of another kind.

    Parameters
    ----------
    chains : sequence of Chain
        The chains.

    Returns
    -------
    tuple of ndarray or None
        The tables, None where a pair has no compiled form.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> tables = pair_tables([kinematic_chain(icrgraph.load("fourbar"), actuators="free")])
    >>> tables[0].tolist()               # four pins: kind 0
    [0, 0, 0, 0]
    """
    kinds, bodies, point, ends, joint, first, rows, count = [], [], [], [], [], [0], [], []
    for chain in chains:
        for p in chain.pairs:
            if p.joint_kind.compiled is None:
                return None
            kinds.append(p.joint_kind.compiled)
            bodies.append(p.bodies)
            point.append(-1 if p.point is None else p.point)
            ends.append((-1, -1) if p.axis_pins is None else p.axis_pins)
            joint.append(-1 if p.axis_joint is None else p.axis_joint)
        first.append(len(kinds))
        rows.append(chain.row_starts[-1])
        count.append(len(chain.bodies))
    def as_int(values: Any, shape: tuple[int, ...] = (-1,)) -> npt.NDArray[np.int64]:
        return np.array(values, dtype=np.int64).reshape(shape)

    return (as_int(kinds), as_int(bodies, (-1, 2)), as_int(point), as_int(ends, (-1, 2)),
            as_int(joint), as_int(first), as_int(rows), as_int(count))


def determinant_kernel(chain: Any) -> Kernel | None:
    """Return the compiled determinant of ``chain``'s constraint matrices, where it has one.

    See :func:`locked_determinant`: :data:`DETERMINANT` where the matrix is square and of R and P
    rows, else None.

    Parameters
    ----------
    chain : Chain
        A chain of R and P pairs.

    Returns
    -------
    Kernel or None
        The compiled determinant, None where the matrix is not square or has other kinds.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.structure import kinematic_chain
    >>> determinant_kernel(kinematic_chain(icrgraph.load("3rpr"), actuators="locked")) is None
    False
    """
    size = 3 * (len(chain.bodies) - 1)
    if any(p.joint_kind.compiled not in (0, 1) for p in chain.pairs):
        return None   # the kernel writes R and P rows only
    if chain.row_starts[-1] != size or not size:
        return None
    return DETERMINANT


def locked_determinant(chain: Any, points: Array, axes: Array, centre: Array,
                       scale: float) -> Array:
    """Compute det of ``chain``'s square velocity-constraint matrix, compiled.

    At configurations ``(N, joints, 2)`` in the frame of ``centre`` and ``scale``: the values of
    ``np.linalg.det(chain.constraint_matrix(local, axes))`` to rounding.

    Parameters
    ----------
    chain : Chain
        The locked chain.
    points, axes : ndarray, shape (N, joints, 2)
        Joint positions and slide directions.
    centre : ndarray, shape (2,)
        The frame's centre.
    scale : float
        The frame's scale.

    Returns
    -------
    ndarray, shape (N,)
        The determinants.

    Raises
    ------
    ValueError
        If the matrix is not square.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.structure import kinematic_chain
    >>> m = icrgraph.load("3rpr")
    >>> chain = kinematic_chain(m, actuators="locked")
    >>> value = locked_determinant(chain, m.points[None], m.axes[None], m.points.mean(0), m.size)
    >>> value.shape, bool(value[0] != 0)
    ((1,), True)
    """
    kernel = determinant_kernel(chain)
    if kernel is None:
        raise ArgumentError("the constraint matrix is not square: it has no determinant")
    points = np.ascontiguousarray(points, dtype=np.float64)
    axes, step = batch_axes(axes)
    out = np.empty(len(points))
    tables = pair_tables([chain])
    if tables is None:   # determinant_kernel has checked the kinds
        raise InternalError("a pair of the chain has no compiled form")
    if len(points):
        rest = (*tables[:5], 3 * (len(chain.bodies) - 1))
        cx, cy, scale = float(centre[0]), float(centre[1]), float(scale)
        kernel.launch(len(points), (points, axes, step, cx, cy, scale, *rest, out))
    return out


def program_arguments(kernel: Any) -> tuple[Any, ...]:
    """Return the arguments by which the kernels read the traced program of ``kernel``.

    Parameters
    ----------
    kernel : CentreTrace
        The traced program.

    Returns
    -------
    tuple
        Op codes, registers, constants, results, their checks, the error estimates and the
        bound, as :data:`CENTRES` and :data:`LAMBDA` both take them.

    Examples
    --------
    >>> import icrgraph
    >>> len(program_arguments(icrgraph.Robot.of(icrgraph.load("3rpr")).trace))
    11
    """
    p = kernel.program
    return (p.code, p.dst, p.lhs, p.rhs, p.const_reg, p.const_val, p.registers, p.results,
            p.checked, p.errors, float(kernel.bound))


