"""Compile every kernel of the compiled backend now: ``icrgraph cache --warm``.

The kernels are shared by every robot (:mod:`icrgraph.backend._kernels`), so this is paid once
per machine (and again only when icrgraph's kernel source changes). Each kernel is compiled
by the path a user's computation takes, on a bundled mechanism, so that the compiled forms are
the very ones later calls load.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np

from icrgraph.backend._cache import KERNELS
from icrgraph.backend._config import LOAD_AT, available
from icrgraph.backend._launch import LAMBDA, NEWTON, prepare
from icrgraph.errors import BackendError

__all__ = ["warm"]


def _paths() -> list[tuple[str, Callable[[], object]]]:
    """Return each kernel's name and a computation that runs it."""
    from icrgraph.analysis._analysis import analyze
    from icrgraph.analysis._avoidance import lambda_step
    from icrgraph.icr._plan import icr_plan
    from icrgraph.kinematics._jacobian import velocity_jacobian
    from icrgraph.kinematics._state import PLACE_COMPILED_AT, State
    from icrgraph.model._library import load
    from icrgraph.robot._robot import Robot

    robot = Robot(load("baron2018-rpr"))
    m = robot.mechanism
    points = np.repeat(m.points[None], 4, axis=0)
    axes = np.broadcast_to(m.axes, points.shape)
    positions = robot.positions

    @contextmanager
    def compiled_positions() -> Iterator[None]:
        positions.backend = "numba"
        try:
            yield
        finally:
            positions.backend = "auto"

    def newton() -> object:
        with compiled_positions():
            values = positions.values(robot.initial, robot.redundant)[None]
            return positions.solve_batch(values, poses=positions.platform_pose(robot.initial)[None])

    def placed() -> object:   # a batch large enough for the compiled placement
        z, platform = positions.as_batch(robot.initial)
        with compiled_positions():
            return positions.points(State(np.repeat(z, PLACE_COMPILED_AT, axis=0),
                                          np.repeat(platform, PLACE_COMPILED_AT, axis=0)))

    def step() -> object:
        prepare([LAMBDA, NEWTON], LOAD_AT)
        return lambda_step(robot, 1.05, d=analyze(robot).d)   # R pushed 5% further from S

    return [
        ("centres and measures", lambda: robot.measure(points, axes, backend="numba")),
        ("velocity check", lambda: robot.measure(points, axes, check=True, backend="numba")),
        ("a plan's centres", lambda: icr_plan(m, without=[4]).evaluate(points, axes,
                                                                       backend="numba")),
        ("determinant", lambda: robot.singularity_function(points, axes, backend="numba")),
        ("direct Jacobian", lambda: velocity_jacobian(m, points, axes, redundant=robot.redundant,
                                                      backend="numba")),
        ("Newton", newton),
        ("joint placement", placed),
        ("the λ step", step),
    ]


def warm() -> list[tuple[str, float]]:
    """Compile (or load from the cache) every kernel of the compiled backend.

    Returns
    -------
    list of (str, float)
        Each kernel's name and the CPU seconds its compile (or load) took in this process.

    Raises
    ------
    BackendError
        If numba cannot be imported, the backend is ``numpy``, or the cache folder cannot be
        written.

    Examples
    --------
    >>> names = [name for name, _ in warm()]      # seconds the first time, then a load
    >>> names[0]
    'centres and measures'
    """
    if not available():
        raise BackendError("the compiled backend is not available: numba cannot be imported "
                           "(pip install numba), or ICRGRAPH_BACKEND=numpy is set")
    KERNELS.load()
    times = []
    for name, run in _paths():
        start = time.process_time()
        run()
        times.append((name, time.process_time() - start))
    return times
