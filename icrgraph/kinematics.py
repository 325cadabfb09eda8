"""Position kinematics: self-motion and inverse kinematics with the platform pose given.

Every rigid link (every link but the actuated lengths) is a body with a pose ``(tx, ty, θ)``
relative to the mechanism's own configuration, so a body point at ``p`` in that configuration
is at ``R(θ) p + t``. Pins then keep their distances by construction; an actuated length is
the distance between its two pins, free to change. Joints give the equations: the bodies
sharing a pin agree on where it is; a slide keeps its two bodies' relative angle and the
slider's point on the guide's line. With the platform pose given, what is left is the
self-motion, of dimension the degree of redundancy; fixing the redundant parameters makes
the system square, and it is solved by Newton's method with continuation from the current
configuration, so the assembly branch found is the one continuous with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
import numpy.typing as npt

from .errors import IcrGraphError
from .model import Joint, Mechanism

__all__ = [
    "Parameter",
    "PositionModel",
    "State",
    "UnreachableError",
]

Array = npt.NDArray[np.float64]


class UnreachableError(IcrGraphError, ValueError):
    """A pose or parameter value that the mechanism cannot reach; the message says why."""


@dataclass(frozen=True)
class Parameter:
    """A joint variable: an R joint's angle, a P joint's slide, or an actuated link's length.

    ``kind`` is ``"angle"`` (radians), ``"slide"`` or ``"length"``; ``name`` is the joint's
    (or the link's) name.
    """

    name: str
    kind: Literal["angle", "slide", "length"]

    @property
    def angular(self) -> bool:
        return self.kind == "angle"

    def format(self, value: float) -> str:
        if self.angular:
            return f"{math.degrees(value):.6g} deg"
        return f"{value:.6g}"


@dataclass(frozen=True)
class State:
    """Where every body is: the unknowns ``z`` and the platform's pose ``(tx, ty, θ)``,
    both relative to the model's reference configuration."""

    z: Array
    platform: Array


def _rotate(theta: float, p: Array) -> Array:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * p[0] - s * p[1], s * p[0] + c * p[1]])


def _perp(v: Array) -> Array:
    return np.array([-v[1], v[0]])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class PositionModel:
    """Position kinematics of ``mechanism`` about its own configuration.

    Examples
    --------
    >>> import icrgraph, math
    >>> robot = icrgraph.load("baron2018-rpr")
    >>> model = PositionModel(robot)
    >>> [p.name for p in model.redundant]       # derived: the moving base's pivot
    ['P3']
    >>> moved = model.solve([math.radians(-10)])   # rotate the moving base by -10 degrees
    >>> model.points(moved)[robot.joint_index("P6")]   # the platform does not move
    array([6., 6.])
    """

    def __init__(self, mechanism: Mechanism) -> None:
        if mechanism.platform is None:
            raise IcrGraphError(f"{mechanism.name} names no platform: position kinematics "
                                "with the platform pose given need one (add platform: LINK)")
        self.mechanism = mechanism
        m = mechanism
        self.rigid = [link.name for link in m.links if link.actuated != "length"]
        self.fixed = {m.ground, m.platform}
        moving = [name for name in self.rigid if name not in self.fixed]
        self.body_slot = {name: 3 * i for i, name in enumerate(moving)}
        offset = 3 * len(moving)
        self.owner: dict[int, str | None] = {}
        self.free_slot: dict[int, int] = {}
        rigid = set(self.rigid)
        for j, joint in enumerate(m.joints):
            if joint.type == "P":
                self.owner[j] = joint.links[1]   # a point of the slider
                continue
            owners = [name for name in joint.links if name in rigid]
            # A pin on the ground or the platform is where that body puts it, exactly.
            owners.sort(key=lambda name: name not in self.fixed)
            self.owner[j] = owners[0] if owners else None
            if not owners:
                self.free_slot[j] = offset
                offset += 2
        self.unknowns = offset
        self.reference = np.array(m.points)
        self.reference_axes = np.array(m.axes)
        pins = m.pins_of(m.platform)
        self._platform_pins = [m.joint_index(p.name) for p in pins]
        self.platform_reference = (self.reference[self._platform_pins].mean(axis=0)
                                   if pins else np.zeros(2))
        self.platform_angle = 0.0
        if len(pins) >= 2:
            d = self.reference[self._platform_pins[1]] - self.reference[self._platform_pins[0]]
            self.platform_angle = math.atan2(d[1], d[0])
        self.initial = State(np.zeros(self.unknowns), np.zeros(3))

    # -- bodies and points ----------------------------------------------------------------
    def _pose(self, state: State, body: str) -> tuple[Array, float, int | None]:
        if body == self.mechanism.ground:
            return np.zeros(2), 0.0, None
        if body == self.mechanism.platform:
            return state.platform[:2], float(state.platform[2]), None
        k = self.body_slot[body]
        return state.z[k : k + 2], float(state.z[k + 2]), k

    def _body_point(self, state: State, body: str, p: Array) -> tuple[Array, Array]:
        """World position of the body point at ``p`` (reference) and its Jacobian (2, n)."""
        t, theta, k = self._pose(state, body)
        rp = _rotate(theta, p)
        jac = np.zeros((2, self.unknowns))
        if k is not None:
            jac[0, k] = jac[1, k + 1] = 1.0
            jac[:, k + 2] = _perp(rp)
        return rp + t, jac

    def _joint_point(self, state: State, j: int) -> tuple[Array, Array]:
        owner = self.owner[j]
        if owner is None:
            k = self.free_slot[j]
            jac = np.zeros((2, self.unknowns))
            jac[0, k] = jac[1, k + 1] = 1.0
            return self.reference[j] + state.z[k : k + 2], jac
        return self._body_point(state, owner, self.reference[j])

    def points(self, state: State) -> Array:
        """Joint positions ``(joints, 2)``."""
        return np.array([self._joint_point(state, j)[0] for j in range(len(self.owner))])

    def axes(self, state: State) -> Array:
        """Slide directions ``(joints, 2)`` (zero rows for R joints)."""
        out = np.zeros_like(self.reference)
        for j, joint in enumerate(self.mechanism.joints):
            if joint.type == "P":
                _, theta, _ = self._pose(state, joint.links[0])
                out[j] = _rotate(theta, self.reference_axes[j])
        return out

    def configuration(self, state: State) -> Mechanism:
        """The mechanism in ``state``, as a new :class:`Mechanism`."""
        return self.mechanism.with_configuration(self.points(state), self.axes(state))

    # -- joint variables ------------------------------------------------------------------
    @cached_property
    def parameters(self) -> tuple[Parameter, ...]:
        """Every joint variable, joints at the ground first, then the others, then the
        actuated lengths; the order in which redundant parameters are sought."""
        m = self.mechanism
        at_ground = [j for j in m.joints if m.ground in j.links]
        others = [j for j in m.joints if m.ground not in j.links]
        found = [Parameter(j.name, "angle" if j.type == "R" else "slide")
                 for j in (*at_ground, *others)]
        found += [Parameter(link.name, "length") for link in m.links if link.actuated]
        return tuple(found)

    @cached_property
    def actuators(self) -> tuple[Parameter, ...]:
        m = self.mechanism
        out = [Parameter(link.name, "length") for link in m.links if link.actuated]
        out += [Parameter(j.name, "angle" if j.type == "R" else "slide")
                for j in m.joints if j.actuated]
        return tuple(out)

    def _direction(self, state: State, link: str, joint: Joint) -> tuple[float, Array]:
        """Angle of ``link`` seen from ``joint``, and its Jacobian (n,)."""
        m = self.mechanism
        if link in self.rigid:
            _, theta, k = self._pose(state, link)
            jac = np.zeros(self.unknowns)
            if k is not None:
                jac[k + 2] = 1.0
            return theta + self._reference_direction(link, joint), jac
        a, b = (m.joint_index(p.name) for p in m.pins_of(link))
        here = m.joint_index(joint.name)
        start, end = (a, b) if here == a else (b, a)
        p, jp = self._joint_point(state, start)
        q, jq = self._joint_point(state, end)
        d = q - p
        norm2 = float(d @ d)
        jac = (d[0] * (jq[1] - jp[1]) - d[1] * (jq[0] - jp[0])) / norm2
        return math.atan2(d[1], d[0]), jac

    def _reference_direction(self, link: str, joint: Joint) -> float:
        m = self.mechanism
        if link == m.ground:
            return 0.0
        here = np.array(joint.at)
        for other in m.joints_of(link):
            if other.name != joint.name and other.type == "R":
                d = np.array(other.at) - here
                if math.hypot(*d) > 1e-12 * m.size:
                    return math.atan2(d[1], d[0])
        for other in m.joints_of(link):
            if other.type == "P" and other.axis is not None:
                return math.atan2(other.axis[1], other.axis[0])
        return 0.0

    def value(self, state: State, parameter: Parameter) -> tuple[float, Array]:
        """A joint variable's value and its Jacobian (n,) with respect to ``z``."""
        m = self.mechanism
        if parameter.kind == "length":
            a, b = (m.joint_index(p.name) for p in m.pins_of(parameter.name))
            p, jp = self._joint_point(state, a)
            q, jq = self._joint_point(state, b)
            d = q - p
            length = float(math.hypot(*d))
            return length, (d / length) @ (jq - jp)
        joint = m.joint(parameter.name)
        if joint.type == "R":
            first, jf = self._direction(state, joint.links[0], joint)
            second, js = self._direction(state, joint.links[1], joint)
            return second - first, js - jf
        guide, slider = joint.links
        j = m.joint_index(joint.name)
        a = self.reference[j]
        ps, jps = self._body_point(state, slider, a)
        origin, jo = self._body_point(state, guide, np.zeros(2))
        _, theta, k = self._pose(state, guide)
        u = _rotate(theta, self.reference_axes[j])
        w = ps - origin
        jac = u @ (jps - jo)
        if k is not None:
            jac[k + 2] += w @ _perp(u)
        return float(w @ u), jac

    def values(self, state: State, parameters: Sequence[Parameter]) -> Array:
        return np.array([self.value(state, p)[0] for p in parameters])

    def actuator_values(self, state: State) -> Array:
        return self.values(state, self.actuators)

    # -- constraints ------------------------------------------------------------------------
    def constraints(self, state: State) -> tuple[Array, Array]:
        """Residuals of the joint equations and their Jacobian with respect to ``z``."""
        m = self.mechanism
        rigid = set(self.rigid)
        rows: list[Array] = []
        jacs: list[Array] = []
        for j, joint in enumerate(m.joints):
            if joint.type == "R":
                owners = [name for name in joint.links if name in rigid]
                if len(owners) < 2:
                    continue
                p, jp = self._body_point(state, owners[0], self.reference[j])
                for other in owners[1:]:
                    q, jq = self._body_point(state, other, self.reference[j])
                    rows.append(q - p)
                    jacs.append(jq - jp)
                continue
            guide, slider = joint.links
            _, thg, kg = self._pose(state, guide)
            _, ths, ks = self._pose(state, slider)
            jac = np.zeros((2, self.unknowns))
            if ks is not None:
                jac[0, ks + 2] += 1.0
            if kg is not None:
                jac[0, kg + 2] -= 1.0
            a = self.reference[j]
            ps, jps = self._body_point(state, slider, a)
            pg, jpg = self._body_point(state, guide, a)
            normal = _rotate(thg, _perp(self.reference_axes[j]))
            w = ps - pg
            jac[1] = normal @ (jps - jpg)
            if kg is not None:
                jac[1, kg + 2] += w @ _perp(normal)
            rows.append(np.array([ths - thg, float(w @ normal)]))
            jacs.append(jac)
        if not rows:
            return np.zeros(0), np.zeros((0, self.unknowns))
        return np.concatenate(rows), np.concatenate(jacs)

    def tangent(self, state: State) -> Array:
        """A basis ``(n, r)`` of the self-motion at ``state`` (platform fixed)."""
        _, jac = self.constraints(state)
        if jac.shape[0] == 0:
            return np.eye(self.unknowns)
        _, s, vh = np.linalg.svd(jac)
        scale = s[0] if len(s) else 1.0
        rank = int((s > 1e-9 * max(scale, 1e-300)).sum())
        return vh[rank:].T

    @cached_property
    def redundant(self) -> tuple[Parameter, ...]:
        """The redundant parameters: named in the file (``redundant:``), or else the first
        joint variables, ground joints first, that move independently under the
        self-motion."""
        m = self.mechanism
        basis = self.tangent(self.initial)
        r = basis.shape[1]
        if m.redundant:
            named = []
            for name in m.redundant:
                match = [p for p in self.parameters if p.name == name]
                named.append(match[0])
            rows = np.array([self.value(self.initial, p)[1] for p in named]) @ basis
            if len(named) != r or (r and np.linalg.matrix_rank(rows, tol=1e-9) < r):
                raise IcrGraphError(
                    f"{m.name}: the file names redundant parameters {list(m.redundant)}, but "
                    f"the self-motion has {r} freedom(s) and these do not span it; name {r} "
                    "joint(s) or actuated link(s) whose variables change independently")
            return tuple(named)
        chosen: list[Parameter] = []
        rows: list[Array] = []
        for parameter in self.parameters:
            if len(chosen) == r:
                break
            row = self.value(self.initial, parameter)[1] @ basis
            trial = np.array([*rows, row])
            if np.linalg.matrix_rank(trial, tol=1e-7 * max(1.0, np.abs(trial).max())) > len(rows):
                chosen.append(parameter)
                rows.append(row)
        return tuple(chosen)

    # -- solving -------------------------------------------------------------------------------
    def _newton(self, state: State, parameters: Sequence[Parameter], targets: Array,
                iterations: int = 30) -> State | None:
        z = state.z.copy()
        tolerance = 1e-11 * self.mechanism.size
        for _ in range(iterations):
            current = State(z, state.platform)
            residual, jac = self.constraints(current)
            extra = [self.value(current, p) for p in parameters]
            if extra:
                gaps = np.array([v - t for (v, _), t in zip(extra, targets, strict=True)])
                gaps = np.array([_wrap(g) if p.angular else g
                                 for g, p in zip(gaps, parameters, strict=True)])
                residual = np.concatenate([residual, gaps])
                jac = np.vstack([jac, np.array([d for _, d in extra])])
            if residual.size == 0 or np.abs(residual).max() < tolerance:
                return current
            step = np.linalg.lstsq(jac, -residual, rcond=None)[0]
            z = z + step
            if not np.isfinite(z).all():
                return None
        current = State(z, state.platform)
        residual, _ = self.constraints(current)
        return current if residual.size == 0 or np.abs(residual).max() < 1e3 * tolerance else None

    def platform_state(self, pose: Sequence[float]) -> Array:
        """Platform body pose ``(tx, ty, θ)`` from a platform pose ``(x, y, φ)``: the centroid
        of the platform's pins and the direction from its first pin to its second."""
        x, y, phi = pose
        theta = phi - self.platform_angle
        t = np.array([x, y]) - _rotate(theta, self.platform_reference)
        return np.array([t[0], t[1], theta])

    def platform_pose(self, state: State) -> Array:
        """The platform pose ``(x, y, φ)`` of ``state``."""
        t, theta = state.platform[:2], float(state.platform[2])
        centre = _rotate(theta, self.platform_reference) + t
        return np.array([centre[0], centre[1], self.platform_angle + theta])

    def solve(self, targets: Sequence[float], *, pose: Sequence[float] | None = None,
              start: State | None = None, parameters: Sequence[Parameter] | None = None,
              max_step: float = math.radians(5)) -> State:
        """Inverse kinematics: the state with the platform at ``pose`` (default: where it is)
        and the redundant ``parameters`` at ``targets``, continuous with ``start``.

        The path from ``start`` is followed in steps (at most ``max_step`` radians, or as
        much of the mechanism's size for lengths), each corrected by Newton's method; a step
        that fails is halved. Raises :class:`UnreachableError` where the path cannot go on.
        """
        parameters = tuple(self.redundant if parameters is None else parameters)
        start = self.initial if start is None else start
        targets = np.asarray(targets, dtype=np.float64)
        if targets.shape != (len(parameters),):
            raise ValueError(f"expected {len(parameters)} target(s) for "
                             f"{[p.name for p in parameters]}, got {targets.shape}")
        begin_values = self.values(start, parameters)
        begin_pose = start.platform
        end_pose = begin_pose if pose is None else self.platform_state(pose)
        gaps = np.array([_wrap(t - v) if p.angular else t - v
                         for t, v, p in zip(targets, begin_values, parameters, strict=True)])
        size = self.mechanism.size
        scales = np.array([max_step if p.angular else max_step * size for p in parameters])
        pose_gap = end_pose - begin_pose
        spans = [*(np.abs(gaps) / scales), *(np.abs(pose_gap[:2]) / (max_step * size)),
                 abs(pose_gap[2]) / max_step]
        steps = max(1, math.ceil(max(spans, default=0)))
        state, done, fraction = start, 0.0, 1.0 / steps
        while done < 1.0 - 1e-12:
            nxt = min(1.0, done + fraction)
            trial = State(state.z, begin_pose + nxt * pose_gap)
            solved = self._newton(trial, parameters, begin_values + nxt * gaps)
            if solved is None:
                fraction /= 2
                if fraction < 1e-4 / steps:
                    reached = ", ".join(
                        f"{p.name} = {p.format(v)}" for p, v in
                        zip(parameters, begin_values + done * gaps, strict=True))
                    raise UnreachableError(
                        f"{self.mechanism.name} cannot be assembled past {reached}"
                        + (" with the platform moved" if pose is not None else "")
                        + ": the target is out of reach (a link would have to stretch, or "
                        "the path crosses a singularity of the self-motion)")
                continue
            state, done = solved, nxt
            fraction = min(1.0 / steps, fraction * 2)
        return state

    def out_of_range(self, state: State) -> list[str]:
        """Why ``state`` leaves an actuator range (empty if it does not)."""
        m = self.mechanism
        reasons = []
        for parameter, value in zip(self.actuators, self.actuator_values(state), strict=True):
            holder = m.link(parameter.name) if parameter.kind == "length" else (
                m.joint(parameter.name))
            if holder.range is None:
                continue
            low, high = holder.range
            if parameter.angular:
                value = low + (value - low) % (2 * math.pi)
            if not low - 1e-9 <= value <= high + 1e-9:
                what = "length" if parameter.kind == "length" else parameter.kind
                reasons.append(
                    f"{parameter.name} {what} {parameter.format(value)} is outside its range "
                    f"[{parameter.format(low)}, {parameter.format(high)}]")
        return reasons
