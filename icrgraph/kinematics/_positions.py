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

from typing import Any

from icrgraph._delegation import delegate, shared
from icrgraph.kinematics._equations import Equations
from icrgraph.kinematics._placement import Placement
from icrgraph.kinematics._solver import Solver
from icrgraph.kinematics._tables import NewtonTables
from icrgraph.kinematics._variables import Variables
from icrgraph.model._mechanism import Mechanism

__all__ = ["PositionModel"]


class PositionModel:
    """Position kinematics of ``mechanism`` about its own configuration.

    Made of five parts, each a class of its own with one concern: :attr:`placement` (the state
    layout and where it puts every body and point), :attr:`variables` (joint variables and
    ranges), :attr:`equations` (the position equations, the self-motion's tangent, velocities),
    :attr:`tables` (the equations as data for the compiled kernel) and :attr:`solver` (Newton's
    method with continuation). The model offers the parts' methods as its own.

    Parameters
    ----------
    mechanism : Mechanism
        The mechanism (a robot: its platform is held).
    driven : bool
        Whether the model drives a linkage by its joint variables (no platform held).

    Attributes
    ----------
    placement : Placement
        Bodies, points and the state layout.
    variables : Variables
        Joint variables and ranges.
    equations : Equations
        The position equations.
    tables : NewtonTables
        The equations for the compiled kernel.
    solver : Solver
        Newton's method with continuation.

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

    def __init__(self, mechanism: Mechanism, *, driven: bool = False) -> None:
        self.placement = Placement(mechanism, driven=driven)
        self.variables = Variables(self.placement)
        self.equations = Equations(self.placement, self.variables)
        self.tables = NewtonTables(self.placement, self.variables)
        self.solver = Solver(self.placement, self.variables, self.equations, self.tables)

    # what the parts hold, offered here
    mechanism = shared[Any]("placement")
    held = shared[Any]("placement")
    rigid = shared[Any]("placement")
    fixed = shared[Any]("placement")
    body_slot = shared[Any]("placement")
    owner = shared[Any]("placement")
    free_slot = shared[Any]("placement")
    unknowns = shared[Any]("placement")
    reference = shared[Any]("placement")
    origin = shared[Any]("placement")
    size = shared[Any]("placement")
    reference_axes = shared[Any]("placement")
    platform_reference = shared[Any]("placement")
    platform_world = shared[Any]("placement")
    platform_angle = shared[Any]("placement")
    initial = shared[Any]("placement")
    backend = shared[Any]("placement", writable=True)
    centre = shared[Any]("placement")
    scale = shared[Any]("placement")
    axis_tables = shared[Any]("tables")
    parameters = shared[Any]("variables")
    actuators = shared[Any]("variables")
    redundant = shared[Any]("equations")
    # what the parts do, offered here
    as_batch = staticmethod(Placement.as_batch)
    pose = delegate("placement", Placement.pose)
    body_point = delegate("placement", Placement.body_point)
    joint_point = delegate("placement", Placement.joint_point)
    in_body_frame = delegate("placement", Placement.in_body_frame)
    points = delegate("placement", Placement.points)
    axes = delegate("placement", Placement.axes)
    configuration = delegate("placement", Placement.configuration)
    value = delegate("variables", Variables.value)
    values = delegate("variables", Variables.values)
    actuator_values = delegate("variables", Variables.actuator_values)
    constraints = delegate("equations", Equations.constraints)
    tangent = delegate("equations", Equations.tangent)
    velocities = delegate("equations", Equations.velocities)
    body_code = delegate("placement", Placement.body_code)
    newton_tables = delegate("tables", NewtonTables.newton_tables)
    parameter = delegate("variables", Variables.parameter)
    drive = delegate("solver", Solver.drive)
    solve_batch = delegate("solver", Solver.solve_batch)
    platform_state = delegate("solver", Solver.platform_state)
    platform_pose = delegate("solver", Solver.platform_pose)
    solve = delegate("solver", Solver.solve)
    range_of = delegate("variables", Variables.range_of)
    in_range = delegate("variables", Variables.in_range)
    out_of_range = delegate("variables", Variables.out_of_range)
