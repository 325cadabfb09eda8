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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .chain import kinematic_chain
from .geometry import Frame
from .kinematics import Parameter
from .model import Mechanism
from .velocity import body_twists, null_space

__all__ = ["JacobianIndices", "jacobian_indices", "velocity_jacobian"]

Array = npt.NDArray[np.float64]


def _world_twists(frame: Frame, twists: Array) -> Array:
    """Body twists ``(N, k, bodies, 3)`` from the local frame to world coordinates."""
    scale = frame.scale[:, None, None]
    cx, cy = frame.centre[:, 0, None, None], frame.centre[:, 1, None, None]
    omega = twists[..., 0]
    vx = scale * twists[..., 1] + omega * cy
    vy = scale * twists[..., 2] - omega * cx
    return np.stack([omega, vx, vy], axis=-1)


def velocity_jacobian(
    mechanism: Mechanism,
    points: npt.ArrayLike | None = None,
    axes: npt.ArrayLike | None = None,
    *,
    redundant: Sequence[Parameter] = (),
    reference: npt.ArrayLike | None = None,
    length: float = 1.0,
) -> Array:
    """``J`` with q̇ = J ẋ, shape ``(..., actuators, 3 + len(redundant))``.

    Outputs, in order: the velocity ``(vx, vy)`` of the platform point ``reference``
    (default: the centroid of the platform's pins), ``L ω``, then the redundant rates
    (times ``L`` for angles). Rows follow :attr:`Mechanism.actuators` (angular ones times L).
    """
    m = mechanism
    chain = kinematic_chain(m, actuators="free")
    single, batch, axes_batch = m.batch(points, axes)
    unit_axes = axes_batch / np.maximum(np.linalg.norm(axes_batch, axis=-1, keepdims=True),
                                        1e-300)
    frame = Frame(batch)
    vh, dimension = null_space(chain, frame.to_local(batch), axes_batch)
    k = int(dimension.max()) if dimension.size else 0
    basis = vh[:, vh.shape[1] - k:, :]                       # (N, k, unknowns)
    twists = _world_twists(frame, body_twists_batch(chain, basis))   # (N, k, bodies, 3)

    def rate(parameter: Parameter) -> Array:
        """The parameter's rate along each basis motion, ``(N, k)``."""
        if parameter.kind == "length":
            ends = [p.name for p in m.pins_of(parameter.name)]
            a = chain.body_index[f"{parameter.name}@{ends[0]}"]
            b = chain.body_index[f"{parameter.name}@{ends[1]}"]
            pa, pb = (m.joint_index(e) for e in ends)
            u = batch[:, pb] - batch[:, pa]
            u = u / np.linalg.norm(u, axis=-1, keepdims=True)
            dv = twists[:, :, b, 1:] - twists[:, :, a, 1:]
            return (dv * u[:, None, :]).sum(-1)
        joint = m.joint(parameter.name)
        a, b = (chain.body_of(link) for link in joint.links[:2])
        if parameter.kind == "angle":
            return twists[:, :, b, 0] - twists[:, :, a, 0]
        u = unit_axes[:, m.joint_index(joint.name)]
        dv = twists[:, :, b, 1:] - twists[:, :, a, 1:]
        return (dv * u[:, None, :]).sum(-1)

    platform = chain.body_of(m.platform)
    pins = [m.joint_index(p.name) for p in m.pins_of(m.platform)]
    centre = (batch[:, pins].mean(axis=1) if reference is None
              else np.broadcast_to(np.asarray(reference, dtype=np.float64), (len(batch), 2)))
    omega = twists[:, :, platform, 0]
    vx = twists[:, :, platform, 1] - omega * centre[:, None, 1]
    vy = twists[:, :, platform, 2] + omega * centre[:, None, 0]
    outputs = [vx, vy, length * omega]
    outputs += [rate(p) * (length if p.angular else 1.0) for p in redundant]
    actuators = [Parameter(a.name, "length") if not hasattr(a, "type") else
                 Parameter(a.name, "angle" if a.type == "R" else "slide") for a in m.actuators]
    rows = [rate(p) * (length if p.angular else 1.0) for p in actuators]
    q = np.stack(rows, axis=1)       # (N, actuators, k)
    x = np.stack(outputs, axis=1)    # (N, outputs, k)
    with np.errstate(all="ignore"):
        try:
            jac = q @ np.linalg.pinv(x) if x.shape[1] != x.shape[2] else (
                np.linalg.solve(np.swapaxes(x, 1, 2), np.swapaxes(q, 1, 2)).swapaxes(1, 2))
        except np.linalg.LinAlgError:
            jac = np.full((len(batch), q.shape[1], x.shape[1]), np.inf)
    return jac[0] if single else jac


def body_twists_batch(chain: object, basis: Array) -> Array:
    """Body twists ``(N, k, bodies, 3)`` of each of the ``k`` basis motions."""
    n, k, unknowns = basis.shape
    flat = body_twists(chain, basis.reshape(n * k, unknowns))  # type: ignore[arg-type]
    return flat.reshape(n, k, *flat.shape[1:])


@dataclass(frozen=True)
class JacobianIndices:
    """Determinant and reciprocal condition number of :func:`velocity_jacobian`."""

    determinant: Array
    reciprocal_condition: Array
    length: float
    reference: str


def jacobian_indices(mechanism: Mechanism, points: npt.ArrayLike | None = None,
                     axes: npt.ArrayLike | None = None, *,
                     redundant: Sequence[Parameter] = (), length: float = 1.0) -> JacobianIndices:
    """det J and 1/cond(J) = σ_min/σ_max (2-norm), for one configuration or a batch.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.kinematics import PositionModel
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> indices = jacobian_indices(robot, redundant=PositionModel(robot).redundant)
    >>> bool(indices.reciprocal_condition > 0)
    True
    """
    jac = velocity_jacobian(mechanism, points, axes, redundant=redundant, length=length)
    batch = jac[None] if jac.ndim == 2 else jac
    with np.errstate(all="ignore"):
        finite = np.isfinite(batch).all(axis=(-2, -1))
        safe = np.where(finite[:, None, None], batch, 0.0)
        values = np.linalg.svd(safe, compute_uv=False)
        rcn = np.where(finite, values[:, -1] / np.maximum(values[:, 0], 1e-300), 0.0)
        square = batch.shape[-1] == batch.shape[-2]
        det = np.where(finite, np.linalg.det(safe), np.inf) if square else np.full(
            len(batch), np.nan)
    if jac.ndim == 2:
        det, rcn = det[0], rcn[0]
    return JacobianIndices(det, rcn, length, "centroid of the platform's pins")
