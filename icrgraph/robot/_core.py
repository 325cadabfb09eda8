"""The data of a robot: its mechanism, structure, position model, centres and frame."""

from __future__ import annotations

from typing import Any

from icrgraph.errors import ImmutableError, NoPlatformError, UndefinedMeasureError
from icrgraph.geometry import Frame
from icrgraph.icr._plan import check_bodies
from icrgraph.kinematics._parameters import Parameter
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import State
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._submechanisms import SingularityModel
from icrgraph.structure._chain import free_chain
from icrgraph.structure._topology import Topology, topology

__all__ = ["RobotCore"]



class RobotCore:
    """The data of a robot and what follows from it directly.

    The mechanism, its structure, the position model, the sub-mechanisms' centres and the one
    frame every measure is taken in; :class:`~icrgraph.robot.Robot` adds the parts that
    evaluate, differentiate and move it. Immutable.

    Parameters
    ----------
    mechanism : Mechanism
        The robot at its reference configuration.
    frame : Frame, optional
        The reference frame of the measures (default: the robot's own).
    max_removed : int, optional
        Bound on the links a sub-mechanism removes.

    Attributes
    ----------
    mechanism : Mechanism
        The robot at its reference configuration.
    platform : str
        The platform link's name.
    structure : Topology
        Its topology.
    positions : PositionModel
        Its position model.
    singularity : SingularityModel
        Its sub-mechanisms and their platform centres.
    frame : Frame
        The frame of every measure.

    Raises
    ------
    NoPlatformError
        If the mechanism has no platform, a platform held by a single joint, or no
        mobility-1 sub-mechanism.
    TooLargeError
        If its sub-mechanisms have more bodies than an ICR plan is built for.

    Examples
    --------
    >>> import icrgraph
    >>> core = RobotCore(icrgraph.load("3rpr"))
    >>> core.groups, core.kinematic_redundancy
    (3, 0)
    """

    def __init__(self, mechanism: Mechanism, *, frame: Frame | None = None,
                 max_removed: int | None = None) -> None:
        m = mechanism
        platform = m.require_platform("a robot's analysis compares the centres of its platform")
        held = m.joints_of(platform)
        if len(held) < 2:
            raise NoPlatformError(
                f"{m.name}: the platform {m.platform!r} is held by "
                f"{'one joint, ' + held[0].name if held else 'no joint'}: a point "
                "end-effector, free to turn about it, so its orientation is no task freedom "
                "and no sub-mechanism moves it. icrgraph analyses a platform link held by two "
                "or more joints: make the platform a link that carries the end-effector's "
                "joints (for a five-bar, one of the two distal links)")
        # the limit icr_plan has, said before the sub-mechanisms are searched (which takes
        # minutes at that size), not after
        # (a sub-mechanism removes a link at least)
        check_bodies(len(free_chain(m).bodies) - 1, f"each sub-mechanism of {m.name}")
        structure = topology(m, max_removed=max_removed)
        values = {
            "mechanism": m,
            "platform": platform,
            "structure": structure,
            "positions": PositionModel(m),
            "singularity": SingularityModel.build(m, found=structure.submechanisms),
            "frame": frame if frame is not None else Frame.of(m.points),
        }
        for name, value in values.items():
            object.__setattr__(self, name, value)

    mechanism: Mechanism
    platform: str
    structure: Topology
    positions: PositionModel
    singularity: SingularityModel
    frame: Frame

    def __setattr__(self, name: str, value: Any) -> None:
        raise ImmutableError("a Robot is immutable; build another one")

    def __repr__(self) -> str:
        return (f"<Robot {self.mechanism.name!r}: {len(self.singularity.submechanisms)} "
                f"sub-mechanisms, {self.groups} distinct centres, kinematic redundancy "
                f"{self.kinematic_redundancy}, actuation redundancy "
                f"{self.actuation_redundancy}>")

    @property
    def groups(self) -> int:
        """The number of distinct platform centres."""
        return len(self.singularity.groups)

    def require_centres(self, why: str) -> None:
        """Refuse a robot with fewer than two distinct platform centres, saying what needs them.

        Parameters
        ----------
        why : str
            What the ICR measures are needed for ("the dp method plans on one").

        Raises
        ------
        UndefinedMeasureError
            If every mobility-1 sub-mechanism gives the same ICR(ground, platform) (or there
            is none): the measures compare two or more.

        Examples
        --------
        >>> import icrgraph
        >>> icrgraph.Robot.of(icrgraph.load("baron2018-rpr")).require_centres("the example")
        """
        if self.groups >= 2:
            return
        raise UndefinedMeasureError(
            f"{self.mechanism.name} has {'one' if self.groups else 'no'} distinct platform "
            "centre: its mobility-1 sub-mechanisms give the same ICR(ground, platform) "
            f"(icrgraph info lists them), so the ICR measures, which compare two or more, are "
            f"undefined, and {why}. Its Jacobian indices still apply (icrgraph analyze shows "
            "them; icrgraph plan --method jacobian plans on 1/cond(J))")

    @property
    def redundant(self) -> tuple[Parameter, ...]:
        """The redundant parameters: one per freedom of the self-motion."""
        return self.positions.redundant

    @property
    def actuators(self) -> tuple[Parameter, ...]:
        """The actuated joint variables."""
        return self.positions.actuators

    @property
    def kinematic_redundancy(self) -> int:
        """The dimension of the self-motion with the platform held."""
        return self.structure.kinematic_redundancy

    @property
    def actuation_redundancy(self) -> int:
        """How many more actuators than freedoms."""
        return self.structure.actuation_redundancy

    @property
    def initial(self) -> State:
        """The state of the file's configuration."""
        return self.positions.initial

    @property
    def scale(self) -> float:
        """The length unit of the robot's frame (its joints' root-mean-square spread)."""
        return float(self.frame.scale[0])
