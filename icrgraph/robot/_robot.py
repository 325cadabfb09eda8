"""The robot model and its one pipeline.

One immutable object holding what every analysis of a robot needs, and the one pipeline that places,
reconfigures and measures it.

A :class:`Robot` is built once from a :class:`~icrgraph.model.Mechanism` (in the manner of
pinocchio's Model, kept apart from the states and results computed on it). It holds the
position model, the sub-mechanisms with their closure plans and centre groups, the compiled
centre kernel, the actuator ranges and one **reference frame**, the robot's own, from its
file's configuration. Every measure of every configuration, before and after a
reconfiguration, across a map or the design variants of a sweep, is taken in that frame, so
that values compare.

:meth:`Robot.evaluate` is the pipeline: platform poses and redundant parameters in, an
:class:`Evaluation` out, with the centres, every measure, a validity mask and the reason for
each invalid configuration. ``analyze``, ``avoid``, maps, the self-motion, sweeps and the
benchmark all go through it.

Examples
--------
>>> import icrgraph
>>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
>>> robot.groups, robot.kinematic_redundancy, robot.actuation_redundancy
(3, 1, 0)
>>> result = robot.evaluate()                       # the file's configuration
>>> round(float(result["distance"]), 4)
1.5073
>>> batch = robot.evaluate([[8, 6, 0], [8.5, 6, 0]], [[140], [150]], degrees=True)
>>> batch.valid
array([ True,  True])
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any

from icrgraph._delegation import delegate, shared
from icrgraph.geometry import Frame
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._core import RobotCore
from icrgraph.robot._evaluator import Evaluator
from icrgraph.robot._jacobians import Jacobians
from icrgraph.robot._motion import Motion

__all__ = ["CACHE_SIZE", "Robot"]


class Robot(RobotCore):
    """A robot's model: built once from a mechanism, immutable, evaluated on any batch.

    Parameters
    ----------
    mechanism : Mechanism
        The robot at its reference configuration. It needs a platform held by two or more
        joints.
    frame : Frame, optional
        The reference frame of the measures (default: the robot's own, from the joints of
        ``mechanism``). Design variants of one robot share the frame of the original.
    max_removed : int, optional
        Bound on the links a sub-mechanism removes.

    Raises
    ------
    NoPlatformError
        If the mechanism has no platform, a platform held by a single joint, or no
        mobility-1 sub-mechanism.

    Attributes
    ----------
    evaluator : Evaluator
        Places and measures states (:meth:`evaluate`, :meth:`measure`).
    jacobians : Jacobians
        The locked constraint matrix, the singularity function, the Jacobian indices.
    motion : Motion
        The self-motion and its arcs.

    Examples
    --------
    >>> import icrgraph
    >>> robot = Robot(icrgraph.load("3rpr"))
    >>> [robot.singularity.group_label(g) for g in range(robot.groups)]
    ['without 2', 'without 3', 'without 4']
    """

    def __init__(self, mechanism: Mechanism, *, frame: Frame | None = None,
                 max_removed: int | None = None) -> None:
        super().__init__(mechanism, frame=frame, max_removed=max_removed)
        evaluator, jacobians = Evaluator(self), Jacobians(self)
        parts = {"evaluator": evaluator, "jacobians": jacobians,
                 "motion": Motion(self, evaluator, jacobians)}
        for name, value in parts.items():
            object.__setattr__(self, name, value)

    evaluator: Evaluator
    jacobians: Jacobians
    motion: Motion

    @classmethod
    def of(cls, mechanism: Mechanism, *, frame: Frame | None = None) -> Robot:
        """Return the robot of ``mechanism``, built once and reused.

        The last :data:`CACHE_SIZE` robots are kept, by mechanism and frame;
        :meth:`clear_cache` empties the cache.

        Parameters
        ----------
        mechanism : Mechanism
            The robot's file.
        frame : Frame, optional
            The frame of its measures (default: its own; a design variant takes the
            original's, see :meth:`variant`).

        Returns
        -------
        Robot
            The model, built once per mechanism and frame.

        Examples
        --------
        >>> import icrgraph
        >>> m = icrgraph.load("baron2018-rpr")
        >>> icrgraph.Robot.of(m) is Robot.of(m)
        True
        """
        key = (mechanism, None if frame is None else
               (frame.centre.tobytes(), frame.scale.tobytes()))
        robot = _ROBOTS.get(key)
        if robot is None:
            robot = cls(mechanism, frame=frame)
            _ROBOTS[key] = robot
            while len(_ROBOTS) > CACHE_SIZE:
                _ROBOTS.popitem(last=False)
        else:
            _ROBOTS.move_to_end(key)
        return robot

    @staticmethod
    def clear_cache() -> int:
        """Empty the cache of :meth:`of`; return how many robots it held.

        Returns
        -------
        int
            The robots dropped.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("3rpr"))
        >>> Robot.clear_cache() >= 1, Robot.of(robot.mechanism) is robot
        (True, False)
        """
        held = len(_ROBOTS)
        _ROBOTS.clear()
        return held

    def variant(self, mechanism: Mechanism) -> Robot:
        """Return a design variant, measured in this robot's frame.

        The same topology, other joint positions.

        Parameters
        ----------
        mechanism : Mechanism
            The same topology with other joint positions.

        Returns
        -------
        Robot
            Its model, in this robot's frame (so that measures compare).

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> m = robot.mechanism
        >>> robot.variant(m.with_configuration(m.points * 1.1)).groups
        3
        """
        return Robot.of(mechanism, frame=self.frame)

    def prepare(self, work: int) -> None:
        """Load the compiled kernels this robot's batches run, where ``work`` makes them pay.

        Placing, solving, measuring and the locked determinant; a kernel is loaded (compiled
        once per machine) only for at least :data:`~icrgraph.backend._config.LOAD_AT`
        configurations of work, and never where the numpy backend is chosen.

        Parameters
        ----------
        work : int
            How many configurations the computation ahead evaluates, in all.

        Examples
        --------
        >>> import icrgraph
        >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
        >>> robot.prepare(10)          # too little work: nothing is loaded
        """
        from icrgraph.backend._launch import NEWTON, POINTS, prepare
        from icrgraph.backend._programs import determinant_kernel

        prepare([NEWTON, POINTS, determinant_kernel(self.locked_chain), self.compiled], work)

    # what the parts hold and do, offered here
    free_chain = shared[Any]("jacobians")
    legs = shared[Any]("jacobians")
    leg_distances = delegate("jacobians", Jacobians.leg_distances)
    trace = shared[Any]("evaluator")

    @property
    def kernel(self) -> Any:
        """The robot's traced centre program, :attr:`trace` (icrgraph 0.2's name; deprecated)."""
        import warnings

        warnings.warn("Robot.kernel is now Robot.trace (a kernel is the backend's compiled "
                      "function)", DeprecationWarning, stacklevel=2)
        return self.trace

    place = delegate("evaluator", Evaluator.place)
    evaluate = delegate("evaluator", Evaluator.evaluate)
    evaluate_states = delegate("evaluator", Evaluator.evaluate_states)
    measure = delegate("evaluator", Evaluator.measure)
    compiled = shared[Any]("evaluator")
    lambda_kernel = shared[Any]("motion")
    centres_local = delegate("evaluator", Evaluator.centres_local)
    self_motion = delegate("motion", Motion.self_motion)
    centre_speeds = delegate("motion", Motion.centre_speeds)
    speeds_at = delegate("motion", Motion.speeds_at)
    self_motion_rates = delegate("motion", Motion.self_motion_rates)
    locked_chain = shared[Any]("jacobians")
    singularity_function = delegate("jacobians", Jacobians.singularity_function)
    arc = delegate("motion", Motion.arc)
    no_redundancy = delegate("motion", Motion.no_redundancy)
    jacobian = delegate("jacobians", Jacobians.jacobian)
    jacobian_at = delegate("jacobians", Jacobians.jacobian_at)


#: How many robots :meth:`Robot.of` keeps, the least recently used dropped first.
CACHE_SIZE = 64
# The one cache of icrgraph keyed by a mechanism: what every command and analysis of one
# file shares. Robot.clear_cache() empties it.
_ROBOTS: OrderedDict[tuple[Any, ...], Robot] = OrderedDict()

