"""The local planners of :func:`~icrgraph.analysis.plan_path`: a step rule at every sample.

Each follows the path one sample at a time, from the configuration of the sample before, with
one position solve a sample (two for λ): ``fixed`` holds the redundancy, ``gradient`` climbs the
clearance's gradient, ``lambda`` puts the moving centre at S + λ d. A rule is a small class of
:class:`Controller`; :func:`plan_local` is the loop they share.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import ClassVar

import numpy as np

from icrgraph._types import Array
from icrgraph.analysis._plans import Plan, Request
from icrgraph.errors import IcrGraphError, NoRedundancyError
from icrgraph.geometry import wrap
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot

__all__ = ["CONTROLLERS", "Controller", "plan_local"]

Progress = Callable[[int, int, str], None]


def local_step(robot: Robot, state: State, targets: Array, pose: Array) -> State | None:
    """Move to ``pose`` with the redundancy at ``targets``, from ``state``; None if it fails."""
    moved, ok = robot.positions.solve_batch(targets[None], poses=pose[None], start=state)
    return moved[0] if ok[0] else None


def sign_at(robot: Robot, state: State) -> float:
    """Return the sign of the singularity function at ``state`` (0 where it is undefined)."""
    positions = robot.positions
    return float(np.sign(np.nan_to_num(robot.singularity_function(
        positions.points(state)[None], positions.axes(state)[None])[0])))


class Controller:
    """The step rule of a local planner: the pose moves, and the rule moves the redundancy.

    Parameters
    ----------
    first : State
        The configuration at the first sample.
    rates : ndarray, shape (samples - 1, r)
        The largest change of each redundant parameter per step.
    request : Request
        What the plan is asked for (robot, path, measure, clearance).
    lam : float
        The λ of the lambda method.
    """

    #: the planner's name in :data:`~icrgraph.analysis.PLANNERS`
    name: ClassVar[str]

    def __init__(self, first: State, rates: Array, request: Request, lam: float) -> None:
        self.robot, self.rates, self.request = request.robot, rates, request

    def propose(self, state: State, here: Array, k: int) -> Array | None:
        """Return the redundancy to move to with the pose at sample ``k`` (None: hold it)."""
        return None

    def adjust(self, moved: State, here: Array, pose: Array, k: int) -> State:
        """Return the configuration at sample ``k`` after the pose move ``moved``."""
        return moved

    def notes(self) -> list[str]:
        """Return what the plan's notes say of the rule."""
        return []


class Fixed(Controller):
    """Hold the redundancy at its starting value: the baseline."""

    name = "fixed"


class Gradient(Controller):
    """Climb the clearance's gradient, by a step adapted per parameter.

    The step grows while the gradient keeps its sign and halves when it flips; the gradient
    is taken from the last configuration, so the pose move is in the same solve.
    """

    name = "gradient"

    def __init__(self, first: State, rates: Array, request: Request, lam: float) -> None:
        super().__init__(first, rates, request, lam)
        params = self.robot.redundant
        self.eta = rates[0] / 4
        self.last = np.zeros(len(params))
        size = self.robot.mechanism.size
        self.h = np.array([1e-6 if p.angular else 1e-6 * size for p in params])

    def propose(self, state: State, here: Array, k: int) -> Array | None:
        g = _gradient(self.robot, state, self.request.measure, self.h)
        if not (np.isfinite(g).all() and np.any(g != 0)):
            return None
        flip = np.sign(g) * np.sign(self.last)
        eta = np.where(flip > 0, self.eta * 1.2, np.where(flip < 0, self.eta * 0.5, self.eta))
        self.eta = np.clip(eta, self.rates[k - 1] * 1e-4, self.rates[k - 1])
        self.last = g
        result: Array = here + np.sign(g) * self.eta
        return result


class Lambda(Controller):
    """The paper's λ method at every sample, never across a singularity (one parameter)."""

    name = "lambda"

    def __init__(self, first: State, rates: Array, request: Request, lam: float) -> None:
        super().__init__(first, rates, request, lam)
        robot = self.robot
        if len(robot.redundant) != 1:
            raise NoRedundancyError(f"the lambda method moves one redundant parameter; "
                                    f"{robot.mechanism.name} has {len(robot.redundant)}")
        self.lam = lam
        self.held = robot.positions.values(first, robot.redundant)
        self.angular = np.array([p.angular for p in robot.redundant])
        self.sign = sign_at(robot, first)

    def adjust(self, moved: State, here: Array, pose: Array, k: int) -> State:
        robot = self.robot
        target = _lambda_target(robot, moved, self.held, pose, self.lam, here)
        gap = target - here
        gap = np.where(self.angular, wrap(gap), gap)
        gap = np.clip(gap, -self.rates[k - 1], self.rates[k - 1])
        stepped = local_step(robot, moved, here + gap, pose) if np.any(gap != 0) else moved
        if stepped is not None and self.sign != 0 and sign_at(robot, stepped) != self.sign:
            stepped = None            # the λ step would cross: hold instead
        return stepped if stepped is not None else moved

    def notes(self) -> list[str]:
        return [f"λ = {self.lam:g} at every sample, d from the fixed-redundancy configuration"]


#: The local planners, by name, in the order :data:`~icrgraph.analysis.PLANNERS` lists them.
CONTROLLERS: dict[str, type[Controller]] = {c.name: c for c in (Fixed, Lambda, Gradient)}


def plan_local(first: State, rates: Array, rule: Controller, progress: Progress | None,
               request: Request) -> Plan:
    """Follow the path sample by sample with the step rule ``rule``.

    Where a sample cannot be assembled the plan stops there (its ``failed``).
    """
    robot, path = request.robot, request.path
    positions = robot.positions
    params = robot.redundant
    K = len(path)
    z = np.full((K, first.z.shape[0]), np.nan)
    platform = np.full((K, 3), np.nan)
    z[0], platform[0] = first.z, first.platform
    state = first
    failed = None
    kept = 0
    notes = [f"rate limit per step: {describe_rate(params, rates)}"]
    for k in range(1, K):
        pose = path.poses[k]
        here = positions.values(state, params)
        targets = rule.propose(state, here, k)
        nxt = None if targets is None else local_step(robot, state, targets, pose)
        if nxt is None:   # the pose move alone (fixed; or the step does not assemble)
            nxt = local_step(robot, state, here, pose)
        if nxt is None:
            failed = k
            break
        moved = rule.adjust(nxt, here, pose, k)
        if not positions.in_range(moved):
            # the rule's step leaves an actuator's range: hold the redundancy instead, where
            # that stays inside (else the plan goes on out of range, and says so)
            held = nxt if targets is None else local_step(robot, state, here, pose)
            if held is not None and positions.in_range(held) and (
                    sign_at(robot, held) == sign_at(robot, state)):
                moved = held
                kept += 1
        state = moved
        z[k], platform[k] = state.z, state.platform
        if progress is not None and (k % 50 == 0 or k == K - 1):
            progress(k, K - 1, f"{rule.name} plan")
    if failed is not None:
        pose = path.poses[failed]
        notes.append(f"could not be assembled at sample {failed} (pose {pose[0]:.6g}, "
                     f"{pose[1]:.6g}, {math.degrees(pose[2]):.6g} deg): followed no further")
    notes += rule.notes()
    if kept:
        notes.append(f"the redundancy held at {kept} sample(s) where the {rule.name} step would "
                     "leave an actuator's range")
    plan = Plan(states=State(z, platform), method=rule.name, notes=tuple(notes), failed=failed,
                **request.fields())
    if plan.out_of_range.size:
        plan = replace(plan, notes=(*plan.notes, f"outside an actuator's range from sample "
                                                 f"{int(plan.out_of_range[0])}"))
    return plan


def describe_rate(params: tuple[Parameter, ...] | list[Parameter], rates: Array) -> str:
    """Say the rate limit per step of each redundant parameter, in words."""
    parts = []
    for k, p in enumerate(params):
        low, high = float(rates[:, k].min()), float(rates[:, k].max())
        f = math.degrees if p.angular else float
        unit = " deg" if p.angular else ""
        parts.append(f"{p.name} {f(low):.4g}{unit}" if high - low <= 1e-12 * high else
                     f"{p.name} {f(low):.4g} to {f(high):.4g}{unit}")
    return ", ".join(parts)


def _lambda_target(robot: Robot, state: State, held: Array, pose: Array, lam: float,
                   here: Array) -> Array:
    """Return the redundant parameter that puts the moving centre at S + λ d.

    d is the gap R - S the robot has at this pose with the redundancy ``held``, its centres'
    roles chosen there as :func:`~icrgraph.analysis.analyze` chooses them; ``here`` if there
    is none. The step is the compiled one (``compiled_lambda_step``) where its kernel is
    loaded, whose Newton iteration not settling means no root near; else Newton's method in
    Python (:func:`~icrgraph.analysis.lambda_step`).
    """
    from icrgraph.analysis._analysis import centre_roles
    from icrgraph.analysis._avoidance import lambda_step
    from icrgraph.backend._launch import choose

    fixed_state = local_step(robot, state, held, pose)
    if fixed_state is None:
        return here
    positions = robot.positions
    points, axes = positions.points(fixed_state), positions.axes(fixed_state)
    try:
        centres = robot.frame.canonical_world(robot.centres_local(points[None], axes[None]))[0]
        fixed, moving = centre_roles(robot, robot.speeds_at(fixed_state, points, axes), centres)
    except (IcrGraphError, np.linalg.LinAlgError):
        return here
    if fixed is None or moving is None:
        return here
    d = centres[moving, :2] - centres[fixed, :2]
    if not (np.isfinite(d).all() and float(d @ d) > 0):
        return here
    try:
        moved = robot.motion.compiled_lambda_step(lam, state, d, fixed, moving)
        if moved is None:
            kernel = robot.lambda_kernel
            if kernel is not None and choose("auto", 1, kernel) == "numba":
                return here   # the compiled Newton did not settle: no root near
            model = robot.singularity
            first = [model.submechanisms[model.groups[g][0]].removed for g in (fixed, moving)]
            moved = lambda_step(robot, lam, state=state, d=d, fixed=first[0], move=first[1])
    except (IcrGraphError, np.linalg.LinAlgError):
        return here
    return positions.values(moved, robot.redundant)


def _gradient(robot: Robot, state: State, name: str, h: Array) -> Array:
    """Differentiate the clearance by the redundant parameters at ``state``, the pose held.

    Central differences along the analytic joint rates of the self-motion (no position solve).
    """
    positions = robot.positions
    rates, axis_rates = positions.velocities(state)
    points, axes = positions.points(state), positions.axes(state)
    r = rates.shape[-1]
    batch = np.concatenate([points + s * h[i] * rates[..., i][None]
                            for i in range(r) for s in (1.0, -1.0)])
    turned = np.concatenate([axes + s * h[i] * axis_rates[..., i][None]
                             for i in range(r) for s in (1.0, -1.0)])
    norm = np.linalg.norm(turned, axis=-1, keepdims=True)
    turned = np.divide(turned, norm, out=turned.copy(), where=norm > 0)   # R joints: zero
    values = robot.measure(batch, turned, measures=[name]).values[name].reshape(r, 2)
    result: Array = (values[:, 0] - values[:, 1]) / (2 * h)
    return result
