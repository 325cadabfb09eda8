"""Singularity analysis of a robot at one configuration (:func:`analyze`).

For one configuration: the platform centres of every mobility-1 sub-mechanism, which of them
move under the self-motion, the paper's vector d, every measure and the Jacobian indices, on a
:class:`~icrgraph.robot.Robot` (or a mechanism, whose robot is built once and cached). The
fixed and the moving centre are named, everywhere, by the links their sub-mechanism removes
(``fixed=[5], move=[4]`` for the paper's S and R).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._memo import memo
from icrgraph._report import number, point_text, text
from icrgraph._types import Array
from icrgraph.errors import ArgumentError, NoRedundancyError
from icrgraph.kinematics._jacobian import JacobianIndices
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._state import State
from icrgraph.measures import REGISTRY
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._results import Arc, Evaluation
from icrgraph.robot._robot import Robot

__all__ = ["Analysis", "analyze", "as_robot", "degrees"]




def as_robot(robot: Robot | Mechanism) -> Robot:
    """``robot`` itself, or the (cached) robot of a mechanism.

    Parameters
    ----------
    robot : Robot or Mechanism
        A robot, or a mechanism to model (built once, cached).

    Returns
    -------
    Robot
        The robot model.

    Examples
    --------
    >>> import icrgraph
    >>> as_robot(icrgraph.load("3rpr")).groups
    3
    """
    return robot if isinstance(robot, Robot) else Robot.of(robot)


def degrees(value: float) -> float:
    """Return an angle as users read it: degrees in (-180, 180], never -0.

    Parameters
    ----------
    value : float
        Radians.

    Returns
    -------
    float
        Degrees, rounded so that printing shows no noise digits.

    Examples
    --------
    >>> import math
    >>> degrees(math.pi / 3)
    60.0
    """
    return 0.0 - ((-math.degrees(value) + 180.0) % 360.0 - 180.0)


def edge_value(parameter: Parameter, value: float) -> float:
    """Return a joint variable as files and users give it: degrees for angles."""
    return degrees(value) if parameter.angular else float(value)


def value_text(parameter: Parameter, value: float) -> str:
    """Return a joint variable as users read it: degrees, marked, for angles."""
    return text(edge_value(parameter, value)) + (" deg" if parameter.angular else "")


@dataclass(frozen=True)
class Analysis:
    """Singularity analysis of one configuration of a robot (see :func:`analyze`).

    Attributes
    ----------
    robot : Robot
        The robot analysed.
    state : State
        Its configuration.
    evaluation : Evaluation
        The centres and every measure there (actuator ranges not applied: see
        :attr:`out_of_range`).
    speeds : ndarray, shape (G,)
        How fast each distinct centre moves along the self-motion.
    fixed_group, moving_group : int or None
        The distinct centres the paper's d goes from and to.
    jacobian : JacobianIndices
        The Jacobian indices there.
    out_of_range : tuple of str
        Why an actuator is outside its range, if any is.

    Examples
    --------
    >>> import icrgraph
    >>> found = icrgraph.analyze(icrgraph.load("baron2018-rpr"))
    >>> found.fixed_group, found.moving_group, len(found.centres)
    (2, 1, 3)
    """

    robot: Robot
    state: State
    evaluation: Evaluation
    speeds: Array
    fixed_group: int | None
    moving_group: int | None
    jacobian: JacobianIndices
    out_of_range: tuple[str, ...] = ()
    #: the values of its memos (icrgraph._memo), outside equality, hashing and the repr
    _memo: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def mechanism(self) -> Mechanism:
        """The robot's mechanism in this configuration."""
        return self.robot.positions.configuration(self.state)

    def rows(self) -> list[tuple[str, str]]:
        """Describe the configuration as ``(label, value)`` rows.

        As ``icrgraph analyze`` prints them (and a notebook shows them).

        Returns
        -------
        list of (str, str)
            Each quantity and its value, as `icrgraph analyze` prints them.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.analyze(icrgraph.load("baron2018-rpr"))
        >>> found.rows()[0]
        ('platform pose', '(8, 6), 0 deg')
        """
        robot, positions = self.robot, self.robot.positions
        m = robot.mechanism
        unit = m.units or ""
        rows: list[tuple[str, str]] = []
        pose = positions.platform_pose(self.state)
        rows.append(("platform pose", f"({text(pose[0])}, {text(pose[1])}), "
                                      f"{text(degrees(pose[2]))} deg"))
        for p, v in zip(robot.redundant, positions.values(self.state, robot.redundant),
                        strict=True):
            rows.append((f"redundant {p.name} ({p.kind})", value_text(p, v)))
        for p, v in zip(robot.actuators, positions.actuator_values(self.state), strict=True):
            rows.append((f"actuator {p.name} ({p.kind})", value_text(p, v)))
        for reason in self.out_of_range:
            rows.append(("out of range", reason))
        for g in range(robot.groups):
            role = self.role(g)
            rows.append((f"ICR({m.ground},{m.platform}) {robot.singularity.group_label(g)}"
                         + (f" ({role})" if role else ""), point_text(self.centres[g])))
        d = self.d
        rows.append(("d = moving - fixed", f"({text(d[0])}, {text(d[1])}), |d| = "
                     f"{text(float(np.hypot(*d)))}" if d is not None else
                     f"undefined ({self.d_undefined})"))
        length = m.size
        for name, entry in REGISTRY.items():
            value = self.value(name)
            why = self.evaluation.undefined(name)
            shown = entry.unit(robot.groups, unit or "length")
            line = text(value, why) + ("" if shown == "1" or why else f" {shown}")
            power = entry.power(robot.groups)
            if power and not why:   # relative to the size s (the Jacobian has its own L)
                line += (f" ({text(value / length ** power)} of "
                         f"{'s' if power == 1 else 's²'}, size s = {text(length)})")
            rows.append((name, line))
        if self.linkage:
            rows.append(("a linkage", "mobility 1, no redundancy: its platform moves as its "
                         "input drives it, so there is no J and no legs (icrgraph toggles: "
                         "where its input stalls or its output locks)"))
            return rows
        jac = self.jacobian
        if jac.square:
            rows.append(("det J", text(float(jac.determinant), jac.undefined("determinant"))))
        else:
            rows.append((f"√det(JᵀJ), J {jac.shape[0]}×{jac.shape[1]}",
                         text(float(jac.volume), jac.undefined("volume"))))
        rows.append(("1/cond(J)", text(float(jac.reciprocal_condition),
                                       jac.undefined("reciprocal_condition"))))
        for links, distance in zip(self.legs, self.inverse, strict=True):
            rows.append((f"leg {', '.join(links)}: to inverse singularity",
                         text(distance, "no geometric distance (J's existence decides)")
                         + ("" if not np.isfinite(distance) else f" {unit or 'length'}")))
        return rows

    def _repr_html_(self) -> str:
        from icrgraph._report import html_table

        return html_table(f"{self.robot.mechanism.name}: analysis", self.rows())

    @memo
    def legs(self) -> tuple[tuple[str, ...], ...]:
        """The links of each leg, the platform and the redundancy held.

        See :func:`~icrgraph.kinematics.legs`.
        """
        return tuple(leg.links for leg in self.robot.legs)

    @memo
    def inverse(self) -> Array:
        """Distance of each leg from its inverse-kinematic singularity ``(legs,)``.

        In the file's units, NaN for a leg with no geometric distance: with the platform and the
        redundancy held, the leg's three primary centres are collinear there (see
        :mod:`icrgraph.kinematics`).
        """
        positions = self.robot.positions
        return self.robot.leg_distances(positions.points(self.state),
                                        positions.axes(self.state))

    @memo
    def arcs(self) -> tuple[Arc, ...]:
        """The singularity-free arcs of the self-motion holding this configuration.

        One along each redundant parameter (the others held); none without kinematic redundancy.
        """
        return tuple(self.robot.arc(self.state, which=k)
                     for k in range(len(self.robot.redundant)))

    @property
    def centres(self) -> Array:
        """The distinct centres ``(G, 3)``, world coordinates, canonical."""
        return self.evaluation.centres

    @property
    def moving(self) -> npt.NDArray[np.bool_]:
        """Which distinct centres move with the redundancy."""
        return self.speeds > 1e-6 * self.robot.mechanism.size

    @property
    def redundant(self) -> tuple[Parameter, ...]:
        """The robot's redundant parameters."""
        return self.robot.redundant

    def value(self, name: str) -> float:
        """Measure ``name`` at this configuration.

        NaN where undefined; see :meth:`Evaluation.undefined`.

        Parameters
        ----------
        name : str
            A measure of the registry.

        Returns
        -------
        float
            Its value here (NaN where undefined).

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.analyze(icrgraph.load("baron2018-rpr"))
        >>> round(found.value("distance"), 4)
        1.5073
        """
        return self.evaluation[name]

    @property
    def linkage(self) -> bool:
        """Whether the mechanism is a linkage of mobility 1, not a robot (no J, no legs)."""
        structure = self.robot.structure
        return structure.kinematic_redundancy == 0 and structure.instantaneous_free <= 1

    @property
    def d_groups(self) -> tuple[int, int]:
        """The groups of the fixed and of the moving centre, between which d runs.

        Raises
        ------
        NoRedundancyError
            If no centre moves with the redundancy (or there are fewer than two).
        """
        if self.fixed_group is None or self.moving_group is None:
            raise NoRedundancyError(f"no centre moves with the redundancy: {self.d_undefined}")
        return self.fixed_group, self.moving_group

    @property
    def d_undefined(self) -> str:
        """Why the paper's d does not exist here ('' if it does)."""
        if self.fixed_group is None or self.moving_group is None:
            if self.robot.groups < 2:
                return "the robot has fewer than two distinct platform centres"
            return "no centre moves with the redundancy (the robot has no kinematic redundancy)"
        ends = self.centres[[self.fixed_group, self.moving_group]]
        if np.isnan(ends).any():
            return "a centre is undefined at this configuration"
        if (ends[:, 2] == 0).any():
            return "a centre is at infinity, so the vector between them is infinite"
        return ""

    @property
    def d(self) -> Array | None:
        """The vector from the fixed centre to the moving one (the paper's d).

        None where it does not exist (see :attr:`d_undefined`).
        """
        if self.d_undefined:
            return None
        fixed, moving = self.d_groups
        return self.centres[moving, :2] - self.centres[fixed, :2]

    def role(self, group: int) -> str:
        """Return ``"fixed"``, ``"moving"`` or ``""``.

        Parameters
        ----------
        group : int
            A distinct centre.

        Returns
        -------
        str
            ``moving``, ``fixed`` or empty.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.analyze(icrgraph.load("baron2018-rpr"))
        >>> found.role(found.moving_group), found.role(found.fixed_group)
        ('moving', 'fixed')
        """
        return "fixed" if group == self.fixed_group else (
            "moving" if group == self.moving_group else "")

    def to_dict(self) -> dict[str, Any]:
        """Return plain data for JSON.

        Undefined values are None, their reasons under ``"undefined"`` (keyed by the path of the
        value).

        Returns
        -------
        dict
            Plain data, undefined numbers null with their reason.

        Examples
        --------
        >>> import icrgraph
        >>> found = icrgraph.analyze(icrgraph.load("baron2018-rpr"))
        >>> sorted(found.to_dict())[:3]
        ['actuators', 'centres', 'characteristic_length']
        """
        robot, positions = self.robot, self.robot.positions
        undefined: dict[str, str] = {}
        groups = []
        for g, members in enumerate(robot.singularity.groups):
            h = self.centres[g]
            entry: dict[str, Any] = {
                "submechanisms": [list(robot.singularity.submechanisms[s].removed)
                                  for s in members],
                "at_infinity": bool(h[2] == 0),
                "moves_with_redundancy": bool(self.moving[g]),
                "speed": number(self.speeds[g], f"centres[{g}].speed",
                                "the centre is at infinity", undefined),
                "role": self.role(g),
            }
            key = "direction" if h[2] == 0 else "centre"
            entry[key] = [number(v, f"centres[{g}].{key}", "the centre is undefined here",
                                 undefined) for v in h[:2]]
            groups.append(entry)
        pose = positions.platform_pose(self.state)
        d = self.d
        if d is None:
            undefined["d"] = self.d_undefined
        measures, relative = {}, {}
        length = robot.mechanism.size
        for name, m in REGISTRY.items():
            value = self.evaluation.values[name][0]
            why = self.evaluation.undefined(name)
            measures[name] = number(value, f"measures.{name}", why, undefined)
            power = m.power(robot.groups)
            relative[name] = number(value / length ** power, f"relative.{name}", why,
                                    undefined)
        jac = self.jacobian
        return {
            "mechanism": robot.mechanism.name,
            "platform_pose": {"x": float(pose[0]), "y": float(pose[1]),
                              "angle_deg": degrees(float(pose[2]))},
            "redundant": {p.name: edge_value(p, v) for p, v in zip(
                self.redundant, positions.values(self.state, self.redundant), strict=True)},
            "actuators": {p.name: edge_value(p, v) for p, v in zip(
                positions.actuators, positions.actuator_values(self.state), strict=True)},
            "out_of_range": list(self.out_of_range),
            "redundancy": {"kinematic": robot.kinematic_redundancy,
                           "actuation": robot.actuation_redundancy},
            "centres": groups,
            "d": None if d is None else [float(v) for v in d],
            "measures": measures,
            "units": {name: m.unit(robot.groups, robot.mechanism.units or "length")
                      for name, m in REGISTRY.items()},
            "characteristic_length": length,
            "relative": relative,
            "jacobian": (number(math.nan, "jacobian", "a linkage of mobility 1: its platform "
                                "moves as its input drives it, so there is no J", undefined)
                         if self.linkage else jac.to_dict(undefined)),
            "inverse": {"legs": [] if self.linkage else [
                {"links": list(links),
                 "distance": number(v, f"inverse.legs[{k}].distance",
                                    "the leg has no geometric distance (not two bodies joined "
                                    "by R and P joints): J's existence decides", undefined)}
                for k, (links, v) in enumerate(zip(self.legs, self.inverse, strict=True))],
                "nearest": number(float(np.nanmin(self.inverse)) if np.isfinite(
                    self.inverse).any() and not self.linkage else math.nan, "inverse.nearest",
                    "a linkage has no legs" if self.linkage else
                    "no leg has a geometric distance", undefined)},
            "undefined": undefined,
        }


def centre_roles(robot: Robot, speeds: Array, centres: Array, fixed: int | None = None,
                 moving: int | None = None) -> tuple[int | None, int | None]:
    """Choose the fixed centre S and the moving one R, unless given.

    The fixed one is the first that does not move and the moving one the one the redundancy
    moves fastest; where nothing stays put, the fixed one is the centre nearest the moving one.

    Parameters
    ----------
    robot : Robot
        The robot.
    speeds : ndarray, shape (groups,)
        How fast each distinct centre moves per unit of the redundancy
        (:meth:`Robot.speeds_at <icrgraph.robot.Robot.speeds_at>`).
    centres : ndarray, shape (groups, 3)
        The distinct centres (homogeneous, world frame).
    fixed, moving : int, optional
        A role already given.

    Returns
    -------
    tuple of (int or None, int or None)
        The fixed and the moving group (None where there is none).

    Examples
    --------
    >>> import icrgraph
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> a = analyze(robot)
    >>> centre_roles(robot, a.speeds, a.centres) == (a.fixed_group, a.moving_group)
    True
    """
    groups = range(robot.groups)
    still = speeds <= 1e-6 * robot.mechanism.size
    given = fixed is not None
    if fixed is None:
        fixed = next((g for g in groups if still[g] and g != moving), None)
    if moving is None:
        candidates = [g for g in groups if not still[g] and g != fixed]
        moving = max(candidates, key=lambda g: speeds[g]) if candidates else None
    if moving is None and not given:
        fixed = None   # no d without a moving centre: no roles either
    others = [g for g in groups if g != moving]
    if fixed is None and moving is not None and others:
        # Nothing stays put: measure from the nearest other centre.
        fixed = min(others, key=lambda g: float(np.nan_to_num(np.hypot(
            *(centres[g, :2] - centres[moving, :2])), nan=np.inf)))
    return fixed, moving


def analyze(robot: Robot | Mechanism, *, state: State | None = None,
            fixed: Iterable[str | int] | None = None, move: Iterable[str | int] | None = None,
            jacobian_length: float = 1.0) -> Analysis:
    """Singularity analysis of a robot at ``state`` (default: its file's configuration).

    Parameters
    ----------
    robot : Robot or Mechanism
        The robot.
    state : State, optional
        A configuration of its position model.
    fixed, move : collection of str or int, optional
        The fixed and the moving centre, each named by the links its sub-mechanism removes
        (default: the first centre that does not move under the self-motion, and the one the
        redundancy moves fastest).
    jacobian_length : float
        The characteristic length of the Jacobian's angular entries.

    Returns
    -------
    Analysis
        Centres, their speeds, d, every measure and the Jacobian indices.

    Raises
    ------
    UnknownNameError
        If ``fixed`` or ``move`` names no sub-mechanism.
    ArgumentError
        If ``fixed`` and ``move`` name the same centre.

    Examples
    --------
    >>> import icrgraph
    >>> a = analyze(icrgraph.load("baron2018-rpr"))
    >>> a.d.round(2)                   # the paper's d = R - S
    array([1.33, 0.89])
    """
    robot = as_robot(robot)
    state = robot.initial if state is None else state
    positions = robot.positions
    points, axes = positions.points(state), positions.axes(state)
    evaluation = robot.measure(points, axes, check=True)
    speeds = robot.speeds_at(state, points, axes)
    fixed_group = None if fixed is None else robot.singularity.group_of(fixed)
    moving_group = None if move is None else robot.singularity.group_of(move)
    if fixed_group is not None and fixed_group == moving_group:
        named = [", ".join(map(str, links or ())) for links in (fixed, move)]
        raise ArgumentError(
            f"the fixed and the moving centre are the same centre (the sub-mechanisms without "
            f"{named[0]} and without {named[1]} share it): name two different centres, or "
            "leave one out")
    fixed_group, moving_group = centre_roles(robot, speeds, evaluation.centres, fixed_group,
                                             moving_group)
    return Analysis(robot, state, evaluation, speeds, fixed_group, moving_group,
                    robot.jacobian_at(points, axes, length=jacobian_length),
                    tuple(positions.out_of_range(state)))
