"""Jacobian indices, for comparison with the geometric measures.

The velocity map is built from the model for any robot. Over the free motions of the robot
(the null space of its velocity constraints, actuators free), the actuator rates q̇ and the
outputs ẋ, the platform twist (velocity of its reference point, angular velocity) followed by
the rates of the redundant parameters, are both linear in the same coordinates α:
q̇ = Q α and ẋ = X α. The Jacobian is ``J = Q X⁻¹`` (q̇ = J ẋ), independent of the basis
chosen for the null space. It is singular (det J = 0) exactly where, actuators locked, the
platform can still move: the forward kinematic singularity the paper avoids.

Its determinant and reciprocal condition number depend on units: with a characteristic
length L, angular outputs (and angular actuator rates) are multiplied by L so that every
entry is a length rate (the default, L = 1, leaves them in the file's units and radians).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array, Values
from icrgraph.errors import IcrGraphError
from icrgraph.geometry import Frame
from icrgraph.kinematics._parameters import Parameter
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._chain import Chain, free_chain
from icrgraph.structure._velocity import body_twists, null_space

__all__ = ["CHUNK", "JacobianIndices", "jacobian_indices", "velocity_jacobian"]


#: Configurations a Jacobian batch takes at a time (its working memory is about 20 kB a
#: configuration: the null space of the chain's constraints).
CHUNK = 2048


def _world_twists(frame: Frame, twists: Array) -> Array:
    """Body twists ``(N, k, bodies, 3)`` from the local frame to world coordinates."""
    scale = frame.scale[:, None, None]
    cx, cy = frame.centre[:, 0, None, None], frame.centre[:, 1, None, None]
    omega = twists[..., 0]
    vx = scale * twists[..., 1] + omega * cy
    vy = scale * twists[..., 2] - omega * cx
    return np.stack([omega, vx, vy], axis=-1)


def _svd(matrices: Array) -> tuple[Array, Array, Array]:
    """Batched thin SVD, NaN for a matrix where LAPACK does not converge.

    Where it does not converge on a matrix (extreme or pathological entries), that matrix's factors
    are NaN instead of the batch failing.
    """
    try:
        return np.linalg.svd(matrices, full_matrices=False)
    except np.linalg.LinAlgError:
        n, r, c = matrices.shape
        k = min(r, c)
        u, s, vt = np.full((n, r, k), np.nan), np.full((n, k), np.nan), np.full((n, k, c), np.nan)
        for i in range(n):
            with contextlib.suppress(np.linalg.LinAlgError):
                u[i], s[i], vt[i] = np.linalg.svd(matrices[i], full_matrices=False)
        return u, s, vt


def velocity_jacobian(
    mechanism: Mechanism,
    points: npt.ArrayLike | None = None,
    axes: npt.ArrayLike | None = None,
    *,
    redundant: Sequence[Parameter] = (),
    reference: npt.ArrayLike | None = None,
    length: float = 1.0,
    method: str = "auto",
    backend: str = "auto",
    chain: Chain | None = None,
    tables: tuple[Any, ...] | None = None,
) -> Array:
    """``J`` with q̇ = J ẋ, shape ``(..., actuators, 3 + len(redundant))``.

    Outputs, in order: the velocity ``(vx, vy)`` of the platform point ``reference``
    (default: the centroid of the platform's pins), ``L ω``, then the redundant rates
    (times ``L`` for angles). Rows follow :attr:`Mechanism.actuators` (angular ones times L).

    ``method`` is ``"direct"``: the constraints stacked with the outputs, ``[A; X] t =
    [0; ẋ]``, solved for the body twists t of unit outputs, then ``J = Q t`` (one LU
    factorisation a configuration; it needs as many outputs as the chain has freedoms);
    ``"nullspace"``: J = Q N (X N)⁺ over a null-space basis N of A from its SVD (any chain);
    or ``"auto"``, the direct one where it applies. Where the outputs do not determine the
    motion (relative to the factorisation, below 1e-12 of the largest pivot row), J is NaN.
    The direct form runs compiled where ``backend`` (see :func:`~icrgraph.backend._launch.choose`)
    says so: the same numbers to rounding.

    Parameters
    ----------
    mechanism : Mechanism
        The robot.
    points, axes : array_like, optional
        Joint positions and slide directions, one configuration or a batch (default: the
        file's).
    redundant : sequence of Parameter
        The redundant parameters whose rates are outputs too.
    reference : array_like, optional
        The platform point whose velocity is output, per configuration or one for all.
    length : float
        The characteristic length L that scales the angular entries.
    method : {"auto", "direct", "nullspace"}
        How J is solved (see above).
    backend : {"auto", "numba", "numpy"}
        Where the direct form runs.
    chain : Chain, optional
        The chain with the actuators free (default: built here; a robot passes its own).
    tables : tuple, optional
        The compiled direct form's tables, :func:`direct_tables` (default: written here).

    Returns
    -------
    ndarray, shape (..., actuators, 3 + len(redundant))
        J, NaN where the outputs do not determine the motion (an inverse singularity).

    Raises
    ------
    IcrGraphError
        If ``method`` is unknown, or ``"direct"`` where the outputs are not as many as the
        freedoms.

    Examples
    --------
    >>> import icrgraph
    >>> velocity_jacobian(icrgraph.load("3rpr")).shape
    (3, 3)
    """
    if method not in ("auto", "direct", "nullspace"):
        raise IcrGraphError(f"method must be 'auto', 'direct' or 'nullspace', not {method!r}")
    m = mechanism
    single, batch, axes_batch = m.batch(points, axes)
    if len(batch) > CHUNK:
        # In chunks: the matrices of a chunk are what takes the memory
        given = None if reference is None else np.asarray(reference, dtype=np.float64)
        parts = []
        for start in range(0, len(batch), CHUNK):
            part = slice(start, start + CHUNK)
            at = given[part] if given is not None and given.ndim == 2 else given
            parts.append(velocity_jacobian(m, batch[part], axes_batch[part],
                                           redundant=redundant, reference=at, length=length,
                                           method=method, backend=backend, chain=chain,
                                           tables=tables))
        return np.concatenate(parts)
    chain = chain if chain is not None else free_chain(m)
    outputs = 3 + len(redundant)
    unknowns = 3 * (len(chain.bodies) - 1)
    nothing = np.full((len(batch), len(m.actuators), outputs), np.nan)
    if not m.actuators:
        return nothing[0] if single else nothing
    if reference is None and method != "nullspace":
        compiled = direct_twists(m, batch, axes_batch, tuple(redundant), length, backend,
                                 chain=chain, tables=tables)
        if compiled is not None:
            jac = compiled[0]
            return jac[0] if single else jac
    frame = Frame(batch)
    local = frame.to_local(batch)
    rows = chain.row_starts[-1]
    if method == "direct" or (method == "auto" and rows + outputs == unknowns):
        if rows + outputs != unknowns:
            raise IcrGraphError(f"{m.name}: the direct Jacobian needs as many outputs as "
                                f"freedoms ({unknowns - rows}), not {outputs}")
        basis = np.broadcast_to(np.eye(unknowns), (len(batch), unknowns, unknowns))
        q, x = _rates(m, chain, batch, axes_batch, frame, basis, redundant, reference, length)
        stacked = np.concatenate([chain.constraint_matrix(local, axes_batch), x], axis=1)
        # Rows equilibrated: lengths and angles differ in scale by the mechanism's size
        with np.errstate(over="ignore", invalid="ignore"):
            norms = np.linalg.norm(stacked, axis=2, keepdims=True)
        norms = np.where((norms > 0) & np.isfinite(norms), norms, 1.0)
        finite = np.isfinite(stacked).all(axis=(1, 2)) & np.isfinite(q).all(axis=(1, 2))
        right = np.zeros((len(batch), unknowns, outputs))
        right[:, unknowns - outputs:, :] = np.eye(outputs)
        right /= norms
        twists = _solve(np.where(finite[:, None, None], stacked / norms, np.eye(unknowns)),
                        right)
        with np.errstate(invalid="ignore", over="ignore"):
            scaled = np.abs(twists * norms[:, unknowns - outputs:, 0][:, None, :]).max(
                axis=(1, 2))
            jac = q @ twists
        jac[~finite | ~(scaled <= 1e12)] = np.nan
        return jac[0] if single else jac
    vh, dimension = null_space(chain, local, axes_batch)
    k = int(dimension.max()) if dimension.size else 0
    if k == 0:   # nothing moves: no map
        return nothing[0] if single else nothing
    basis = vh[:, vh.shape[1] - k:, :]                       # (N, k, unknowns)
    q, x = _rates(m, chain, batch, axes_batch, frame, basis, redundant, reference, length)
    # J = Q X^+, row by row. Where X has not full column rank the outputs do not determine
    # the motion (an inverse-kinematic singularity, or too few outputs) and J does not
    # exist: NaN there.
    if x.shape[1] < x.shape[2] or x.shape[2] == 0:
        return nothing[0] if single else nothing
    # Rows equilibrated first: lengths and angles differ in scale by the mechanism's size,
    # which must not read as a loss of rank (X = D X~, and X~+ D^-1 is a left inverse of X).
    with np.errstate(over="ignore", invalid="ignore"):
        rows = np.linalg.norm(x, axis=2, keepdims=True)
    # An output that does not move with the chain (a slider platform's turn) is zero but for
    # rounding: it stays zero, not scaled up to a unit row of noise.
    largest = np.max(np.where(np.isfinite(rows), rows, 0.0), axis=1, keepdims=True)
    still = rows <= 1e-12 * largest
    x = np.where(still, 0.0, x)
    scales = np.where((rows > 0) & np.isfinite(rows) & ~still, rows, 1.0)
    finite = np.all(np.isfinite(x), axis=(1, 2)) & np.all(np.isfinite(q), axis=(1, 2))
    u, sigma, vt = _svd(np.where(finite[:, None, None], x / scales, 0.0))
    lost = ~finite | ~np.isfinite(sigma).all(axis=1) | (
        sigma[:, -1] <= 1e-12 * np.maximum(sigma[:, 0], 1e-300))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inverse = np.swapaxes(vt, -1, -2) @ (np.swapaxes(u, -1, -2) / sigma[:, :, None])
        jac = q @ (inverse / np.swapaxes(scales, 1, 2))
    jac[lost] = np.nan
    return jac[0] if single else jac


def direct_tables(mechanism: Mechanism, redundant: tuple[Parameter, ...], length: float,
                  chain: Chain | None = None) -> tuple[Any, ...] | None:
    """Write the free chain and its rates as the tables of the compiled direct Jacobian.

    The tables of :data:`~icrgraph.backend._launch.DIRECT`: the outputs' rates first, then the
    actuators'. Written anew at each call: a robot keeps its own
    (``robot.jacobians.direct_tables``).

    Parameters
    ----------
    mechanism : Mechanism
        The robot.
    redundant : tuple of Parameter
        The redundant parameters taken as outputs.
    length : float
        The characteristic length of the angular entries.
    chain : Chain, optional
        The chain with the actuators free (default: built here).

    Returns
    -------
    tuple or None
        The tables; None where the chain has a pair the kernel does not write, or the outputs
        are not as many as its freedoms.

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> tables = direct_tables(robot.mechanism, robot.redundant, 1.0)
    >>> tables is not None and int(tables[13]) == 4     # outputs: x, y, L ω, the redundancy
    True
    """
    from icrgraph.backend._programs import pair_tables

    m = mechanism
    chain = chain if chain is not None else free_chain(m)
    tables = pair_tables([chain])
    outputs = 3 + len(redundant)
    unknowns = 3 * (len(chain.bodies) - 1)
    if tables is None or chain.row_starts[-1] + outputs != unknowns or not m.actuators:
        return None
    platform_name = m.require_platform("the Jacobian maps the platform's velocity")
    platform = chain.body_of(platform_name)
    rows: list[tuple[int, int, int, int, int, float]] = [
        (3, 0, platform, -1, -1, 1.0), (4, 0, platform, -1, -1, 1.0),
        (5, 0, platform, -1, -1, length)]

    def rate(parameter: Parameter) -> tuple[int, int, int, int, int, float]:
        factor = length if parameter.angular else 1.0
        return (parameter.rate_code, *parameter.bodies(m, chain), *parameter.rate_pins(m), factor)

    rows += [rate(p) for p in redundant]
    rows += [rate(Parameter.of(a)) for a in m.actuators]
    table = np.array([r[:5] for r in rows], dtype=np.int64)
    pins = np.array([m.joint_index(p.name) for p in m.pins_of(platform_name)], dtype=np.int64)
    frame = Frame.of(m.points)
    head = (float(frame.centre[0, 0]), float(frame.centre[0, 1]), float(frame.scale[0]))
    return (*head, *tables[:5], np.int64(unknowns), np.ascontiguousarray(table[:, 0]),
            np.ascontiguousarray(table[:, 1:3]), np.ascontiguousarray(table[:, 3:5]),
            np.array([r[5] for r in rows], dtype=np.float64), np.int64(outputs), pins)


def direct_twists(mechanism: Mechanism, points: Array, axes: Array,
                  redundant: tuple[Parameter, ...], length: float = 1.0,
                  backend: str = "auto", *, chain: Chain | None = None,
                  tables: tuple[Any, ...] | None = None) -> tuple[Array, Array] | None:
    """Compute the direct Jacobian and the body twists of unit outputs, compiled.

    The Jacobian ``(N, actuators, outputs)`` and the twists ``(N, 3 (bodies - 1), outputs)`` (the
    free chain's bodies, in the frame of the mechanism's own joints,
    ``Frame.of(mechanism.points)``); None where ``backend`` says numpy or the chain has no compiled
    form. NaN where the outputs do not determine the motion.
    """
    from icrgraph.backend._launch import DIRECT, choose
    from icrgraph.backend._programs import batch_axes

    if choose(backend, len(points), DIRECT) != "numba":
        return None
    if tables is None:
        tables = direct_tables(mechanism, redundant, float(length), chain)
    if tables is None:
        return None
    points = np.ascontiguousarray(points, dtype=np.float64)
    axes, step = batch_axes(axes)
    n, unknowns = len(points), int(tables[8])
    outputs, actuators = int(tables[13]), len(tables[9]) - int(tables[13])
    jac = np.empty((n, actuators, outputs))
    twists = np.empty((n, unknowns, outputs))
    ok = np.empty(n, dtype=np.bool_)
    head = (step, *tables)
    DIRECT.launch(n, (points, axes, *head, jac, twists, ok))
    jac[~ok] = np.nan
    twists[~ok] = np.nan
    return jac, twists


def _solve(matrices: Array, right: Array) -> Array:
    """Batched solve; a matrix that is exactly singular gives NaN, not a failed batch."""
    try:
        solved = np.asarray(np.linalg.solve(matrices, right), dtype=np.float64)
        return solved
    except np.linalg.LinAlgError:
        out = np.full(right.shape, np.nan)
        for i in range(len(matrices)):
            with contextlib.suppress(np.linalg.LinAlgError):
                out[i] = np.linalg.solve(matrices[i], right[i])
        return out


def _rates(m: Mechanism, chain: Any, batch: Array, axes: Array, frame: Frame, basis: Array,
           redundant: Sequence[Parameter], reference: npt.ArrayLike | None,
           length: float) -> tuple[Array, Array]:
    """Actuator rates and outputs of the ``k`` motions of ``basis`` ``(N, k, unknowns)``.

    Rates ``Q`` ``(N, actuators, k)`` and outputs ``X`` ``(N, outputs, k)``.
    """
    unit_axes = axes / np.maximum(np.linalg.norm(axes, axis=-1, keepdims=True), 1e-300)
    twists = _world_twists(frame, body_twists_batch(chain, basis))   # (N, k, bodies, 3)

    def rate(parameter: Parameter) -> Array:
        """Return the parameter's rate along each basis motion, ``(N, k)``."""
        a, b = parameter.bodies(m, chain)
        weights = parameter.twist_weights(m, batch, unit_axes)
        return ((twists[:, :, b] - twists[:, :, a]) * weights[:, None, :]).sum(-1)

    platform_name = m.require_platform("the Jacobian maps the platform's velocity")
    platform = chain.body_of(platform_name)
    pins = [m.joint_index(p.name) for p in m.pins_of(platform_name)]
    centre = (batch[:, pins].mean(axis=1) if reference is None
              else np.broadcast_to(np.asarray(reference, dtype=np.float64), (len(batch), 2)))
    omega = twists[:, :, platform, 0]
    vx = twists[:, :, platform, 1] - omega * centre[:, None, 1]
    vy = twists[:, :, platform, 2] + omega * centre[:, None, 0]
    outputs = [vx, vy, length * omega]
    outputs += [rate(p) * (length if p.angular else 1.0) for p in redundant]
    actuators = [Parameter.of(a) for a in m.actuators]
    q = np.stack([rate(p) * (length if p.angular else 1.0) for p in actuators], axis=1)
    return q, np.stack(outputs, axis=1)


def body_twists_batch(chain: object, basis: Array) -> Array:
    """Body twists ``(N, k, bodies, 3)`` of each of the ``k`` basis motions."""
    n, k, unknowns = basis.shape
    flat = body_twists(chain, basis.reshape(n * k, unknowns))  # type: ignore[arg-type]
    return flat.reshape(n, k, *flat.shape[1:])


@dataclass(frozen=True)
class JacobianIndices:
    """Indices of :func:`velocity_jacobian` at one configuration or a batch.

    Attributes
    ----------
    determinant : ndarray
        det J, for a square J (NaN where J is not square or does not exist: see
        :meth:`undefined`).
    reciprocal_condition : ndarray
        1/cond(J) = σ_min / σ_max of the 2-norm singular values: defined for any shape.
    volume : ndarray
        √det(JᵀJ), the product of the singular values: |det J| for a square J, and the
        index that vanishes with rank for a tall one (an actuation-redundant robot).
    shape : tuple of int
        The shape of J: (actuators, platform freedoms + redundant parameters).
    length : float
        The characteristic length of the angular entries.
    reference : str
        The platform point whose velocity is the first output.

    Examples
    --------
    >>> import icrgraph
    >>> found = jacobian_indices(icrgraph.load("3rpr"))
    >>> round(float(found.determinant), 4), found.shape
    (1.8948, (3, 3))
    """

    determinant: Values
    reciprocal_condition: Values
    volume: Values
    shape: tuple[int, int]
    length: float
    reference: str

    @classmethod
    def of(cls, jac: npt.ArrayLike, length: float = 1.0) -> JacobianIndices:
        """Compute the indices of Jacobians ``(actuators, outputs)`` or ``(N, ...)``.

        The Jacobians of :func:`velocity_jacobian`, batched or not, NaN where J does not exist.

        Parameters
        ----------
        jac : array_like, shape (..., m, k)
            Jacobians.
        length : float
            The characteristic length they were taken with.

        Examples
        --------
        >>> import numpy as np
        >>> found = JacobianIndices.of(2 * np.eye(3))
        >>> round(float(found.determinant), 6), float(found.reciprocal_condition)
        (8.0, 1.0)
        """
        jac = np.asarray(jac, dtype=np.float64)
        if jac.ndim == 2 and jac.size and np.isfinite(jac).all():   # one: no batch to mask
            values = np.linalg.svd(jac, compute_uv=False)
            det = float(np.linalg.det(jac)) if jac.shape[0] == jac.shape[1] else math.nan
            rcn = float(values[-1] / max(values[0], 1e-300))
            return cls(np.float64(det), np.float64(rcn), np.float64(np.prod(values)),
                       jac.shape, length, "centroid of the platform's pins")
        batch = jac[None] if jac.ndim == 2 else jac
        rows, cols = batch.shape[-2:]
        if rows == 0 or cols == 0:
            none = np.full(len(batch), np.nan)
            if jac.ndim == 2:
                none = none[0]
            return cls(none, none, none, (rows, cols), length, "centroid of the platform's pins")
        finite = np.all(np.isfinite(batch), axis=(-2, -1))
        safe = np.where(finite[:, None, None], batch, 0.0)
        values = _svd(safe)[1]
        finite &= np.isfinite(values).all(axis=-1)
        values = np.nan_to_num(values)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(finite, values[:, -1] / np.maximum(values[:, 0], 1e-300), np.nan)
            product = np.where(finite, np.prod(values, axis=-1), np.nan)
        determinant = (np.where(finite, np.linalg.det(safe), np.nan) if rows == cols
                       else np.full(len(batch), np.nan))
        if jac.ndim == 2:
            return cls(determinant[0], ratio[0], product[0], (rows, cols), length,
                       "centroid of the platform's pins")
        return cls(determinant, ratio, product, (rows, cols), length,
                   "centroid of the platform's pins")

    @property
    def square(self) -> bool:
        """Whether J is square (so that det J exists)."""
        return self.shape[0] == self.shape[1]

    def undefined(self, name: str, index: int = 0) -> str:
        """Say why index ``name`` has no finite value at configuration ``index``.

        The empty string if it has one.

        Parameters
        ----------
        name : str
            An index.
        index : int
            The configuration.

        Returns
        -------
        str
            Why it is undefined there, or empty.

        Examples
        --------
        >>> import icrgraph
        >>> jacobian_indices(icrgraph.load("3rpr")).undefined("determinant")
        ''
        """
        value = np.atleast_1d(getattr(self, name))[index]
        if np.isfinite(value):
            return ""
        if self.shape[0] == 0:
            return "the robot has no actuators: there is no Jacobian"
        if name == "determinant" and not self.square:
            return (f"J is {self.shape[0]}×{self.shape[1]}, not square (more actuators than "
                    "outputs: actuation redundancy); use volume = √det(JᵀJ) or 1/cond(J)")
        return ("the outputs do not determine the motion here (an inverse-kinematic "
                "singularity, or redundant parameters that do not parametrise the "
                "self-motion): J does not exist")

    def to_dict(self, undefined: dict[str, str] | None = None,
                prefix: str = "jacobian") -> dict[str, Any]:
        """Plain data for one configuration.

        Reasons for missing values go to ``undefined``.

        Parameters
        ----------
        undefined : dict, optional
            Filled with the reasons of the nulls.
        prefix : str
            Where they are, for those reasons.

        Returns
        -------
        dict
            Plain data.

        Examples
        --------
        >>> import icrgraph
        >>> sorted(jacobian_indices(icrgraph.load("3rpr")).to_dict())[:2]
        ['determinant', 'length']
        """
        from icrgraph._report import number

        undefined = {} if undefined is None else undefined
        out: dict[str, Any] = {}
        for name in ("determinant", "reciprocal_condition", "volume"):
            out[name] = number(np.atleast_1d(getattr(self, name))[0], f"{prefix}.{name}",
                               self.undefined(name), undefined)
        out.update(shape=list(self.shape), length=self.length, reference_point=self.reference)
        return out


def jacobian_indices(mechanism: Mechanism, points: npt.ArrayLike | None = None,
                     axes: npt.ArrayLike | None = None, *,
                     redundant: Sequence[Parameter] | None = None,
                     length: float = 1.0, chain: Chain | None = None,
                     tables: tuple[Any, ...] | None = None) -> JacobianIndices:
    """Compute det J, 1/cond(J) = σ_min/σ_max (2-norm) and √det(JᵀJ).

    For one configuration or a batch.

    Parameters
    ----------
    mechanism : Mechanism
        The robot.
    points, axes : array_like, optional
        Joint positions and slide directions ``(joints, 2)`` or ``(N, joints, 2)`` (default:
        the mechanism's own).
    redundant : sequence of Parameter, optional
        The redundant parameters taken as outputs (default: the robot's, from its position
        model).
    length : float
        The characteristic length of the angular entries.
    chain : Chain, optional
        The chain with the actuators free (default: built here; a robot passes its own).
    tables : tuple, optional
        The compiled direct form's tables (default: written here).

    Returns
    -------
    JacobianIndices
        The indices; a value that does not exist is NaN, and
        :meth:`JacobianIndices.undefined` says why.

    Examples
    --------
    >>> import icrgraph
    >>> indices = jacobian_indices(icrgraph.load("baron2018-rpr"))
    >>> indices.shape, bool(indices.reciprocal_condition > 0)
    ((4, 4), True)
    """
    if redundant is None:
        from icrgraph.kinematics._positions import PositionModel

        redundant = PositionModel(mechanism).redundant
    jac = velocity_jacobian(mechanism, points, axes, redundant=redundant, length=length,
                            chain=chain, tables=tables)
    return JacobianIndices.of(jac, length)
