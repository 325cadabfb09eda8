"""The sub-mechanisms a robot's distance to singularity compares.

Baron, Philippides & Rojas 2018, sections 2 and 3.

Each mobility-1 sub-mechanism of a robot has a centre ICR(ground, platform). At a forward
kinematic singularity they all coincide, so how far apart they are measures how far the robot
is from one. Sub-mechanisms that always share their centre (for the paper's robot, those
without 5, without 6 and without 2, 5, 6 all give S) are grouped: the measures
(:mod:`icrgraph.measures`) are taken over the distinct centres.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from icrgraph._types import Array
from icrgraph.errors import NoPlatformError, UnknownNameError
from icrgraph.geometry import Frame
from icrgraph.icr._plan import ICRPlan, icr_plan
from icrgraph.model._mechanism import Mechanism
from icrgraph.structure._topology import SubMechanism, submechanisms

__all__ = ["SingularityModel"]



@dataclass(frozen=True)
class SingularityModel:
    """The mobility-1 sub-mechanisms of a robot and their closure plans.

    Also which of them share their platform centre. Built once from the topology; evaluated on any
    configuration or batch.

    Attributes
    ----------
    mechanism : Mechanism
        The robot.
    submechanisms : tuple of SubMechanism
        Its mobility-1 sub-mechanisms.
    plans : tuple of ICRPlan
        Their closure plans, one each.
    groups : tuple of tuple of int
        The sub-mechanisms that share one platform centre, one tuple per distinct centre.

    Examples
    --------
    >>> import icrgraph
    >>> SingularityModel.build(icrgraph.load("baron2018-rpr")).groups
    ((0,), (1,), (2, 3, 4))
    """

    mechanism: Mechanism
    submechanisms: tuple[SubMechanism, ...]
    plans: tuple[ICRPlan, ...]
    groups: tuple[tuple[int, ...], ...]

    @classmethod
    def build(cls, mechanism: Mechanism, *, max_removed: int | None = None,
              found: Sequence[SubMechanism] | None = None) -> SingularityModel:
        """Plans for every mobility-1 sub-mechanism, grouped by shared centre.

        Two sub-mechanisms are grouped when their centres coincide at the mechanism's
        configuration and at a few random displacements of it: a property of the topology
        (such as two sub-mechanisms that keep the same two legs), not a coincidence.

        Parameters
        ----------
        mechanism : Mechanism
            The robot.
        max_removed : int, optional
            Bound on the links a sub-mechanism removes (see :func:`submechanisms`).
        found : sequence of SubMechanism, optional
            The sub-mechanisms, if already enumerated.

        Raises
        ------
        NoPlatformError
            If the mechanism names no platform, or has no mobility-1 sub-mechanism.

        Examples
        --------
        >>> import icrgraph
        >>> model = SingularityModel.build(icrgraph.load("baron2018-rpr"))
        >>> len(model.submechanisms)
        5
        """
        mechanism.require_platform("singularity measures compare the platform's centres")
        subs = tuple(found) if found is not None else submechanisms(
            mechanism, max_removed=max_removed)
        if not subs:
            raise NoPlatformError(
                f"{mechanism.name} has no mobility-1 sub-mechanism (links removed so that the "
                "rest, actuators locked, moves with one freedom and has no dangling link): "
                "the geometric distance to singularity compares the platform centres of "
                "such sub-mechanisms. Check that the platform is held by the legs, and that "
                "the actuators make the robot rigid when locked (`icrgraph info`)")
        plans = tuple(icr_plan(mechanism, without=s.removed, actuators="locked") for s in subs)
        rng = np.random.default_rng(20180625)
        base = mechanism.points
        trials = np.concatenate([
            base[None],
            base + rng.uniform(-1, 1, (3, *base.shape)) * 0.1 * mechanism.size,
        ])
        centres = np.stack([_platform_centre(p, trials) for p in plans], axis=1)
        local = Frame(trials).to_local_homogeneous(centres)          # (trials, subs, 3)
        with np.errstate(invalid="ignore", divide="ignore"):
            unit = local / np.linalg.norm(local, axis=-1, keepdims=True)
            # the projective distance of every pair, at every trial, in one product
            sines = np.linalg.norm(np.cross(unit[:, :, None], unit[:, None, :]), axis=-1)
        same = (sines < 1e-9).all(axis=0)                            # (subs, subs)
        groups: list[list[int]] = []
        for s in range(len(subs)):
            for group in groups:
                if same[group[0], s]:
                    group.append(s)
                    break
            else:
                groups.append([s])
        return cls(mechanism, subs, plans, tuple(tuple(g) for g in groups))

    def centres(self, points: npt.ArrayLike | None = None,
                axes: npt.ArrayLike | None = None) -> Array:
        """ICR(ground, platform) of every sub-mechanism, ``(..., submechanisms, 3)``.

        Parameters
        ----------
        points, axes : array_like, optional
            A configuration or a batch (default: the file's).

        Returns
        -------
        ndarray, shape (..., subs, 3)
            Every sub-mechanism's ICR(ground, platform).

        Examples
        --------
        >>> import icrgraph
        >>> model = SingularityModel.build(icrgraph.load("baron2018-rpr"))
        >>> model.centres().shape
        (5, 3)
        """
        single, batch, axes_batch = self.mechanism.batch(points, axes)
        out = np.stack([_platform_centre(p, batch, axes_batch) for p in self.plans], axis=1)
        return out[0] if single else out

    def group_label(self, group: int) -> str:
        """Name the sub-mechanisms that share distinct centre ``group``, as ``without 5 = ...``.

        Parameters
        ----------
        group : int
            A distinct centre.

        Returns
        -------
        str
            The sub-mechanisms that share it.

        Examples
        --------
        >>> import icrgraph
        >>> model = SingularityModel.build(icrgraph.load("baron2018-rpr"))
        >>> model.group_label(2)
        'without 5 = without 6 = without 2, 5, 6'
        """
        return " = ".join(self.submechanisms[s].label for s in self.groups[group])

    def distinct(self, points: npt.ArrayLike | None = None,
                 axes: npt.ArrayLike | None = None, *, flags: bool = False,
                 check: bool = False) -> Any:
        """Compute ICR(ground, platform) of each distinct centre (group), ``(..., groups, 3)``.

        By the general path (every alternative of every Kennedy step, velocity analysis where none
        is well conditioned), in world coordinates. With ``flags=True``, also each centre's flags
        ``(..., groups)`` (see :data:`~icrgraph.icr.FLAGS`); with ``check=True`` a sub-mechanism at
        a singular configuration of its own is flagged.

        Parameters
        ----------
        points, axes : array_like, optional
            A configuration or a batch.
        flags : bool
            Whether to return the flags too.
        check : bool
            Whether to add the velocity check.

        Returns
        -------
        ndarray, shape (..., groups, 3)
            The distinct centres (and flags).

        Examples
        --------
        >>> import icrgraph
        >>> model = SingularityModel.build(icrgraph.load("baron2018-rpr"))
        >>> model.distinct().shape
        (3, 3)
        """
        single, batch, axes_batch = self.mechanism.batch(points, axes)
        m = self.mechanism
        platform = m.require_platform("the distinct centres are the platform's")
        found = [self.plans[g[0]].centre(m.ground, platform, batch, axes_batch, flags=True,
                                         check=check) for g in self.groups]
        if found:
            out = np.stack([f[0] for f in found], axis=1)
            marks = np.stack([f[1] for f in found], axis=1)
        else:
            out, marks = np.zeros((len(batch), 0, 3)), np.zeros((len(batch), 0), np.int8)
        if single:
            out, marks = out[0], marks[0]
        return (out, marks) if flags else out

    def group_of(self, removed: Iterable[str | int]) -> int:
        """Return the group holding the sub-mechanism without exactly the links ``removed``.

        Parameters
        ----------
        removed : iterable of str or int
            The links a sub-mechanism removes.

        Returns
        -------
        int
            The distinct centre it belongs to.

        Raises
        ------
        UnknownNameError
            If no mobility-1 sub-mechanism removes exactly those links.

        Examples
        --------
        >>> import icrgraph
        >>> model = SingularityModel.build(icrgraph.load("baron2018-rpr"))
        >>> model.group_of([4])
        1
        """
        key = tuple(sorted(str(r) for r in removed))
        for g, members in enumerate(self.groups):
            if any(tuple(sorted(self.submechanisms[s].removed)) == key for s in members):
                return g
        names = ", ".join("{" + ", ".join(s.removed) + "}" for s in self.submechanisms)
        raise UnknownNameError(
            f"no mobility-1 sub-mechanism of {self.mechanism.name} is without exactly "
            f"{{{', '.join(key)}}}; they are without {names}")


def _platform_centre(plan: ICRPlan, points: Array, axes: npt.ArrayLike | None = None) -> Array:
    m = plan.chain.mechanism
    return plan.centre(m.ground, m.require_platform("the centre is the platform's"), points,
                       axes)
