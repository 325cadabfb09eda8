"""Animations, written atomically: a plan, a self-motion, a centrode rolling."""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np

from icrgraph._types import Array
from icrgraph.analysis._plans import Plan
from icrgraph.errors import ArgumentError
from icrgraph.plots._base import (
    figure_size,
    font_size,
    load_pyplot,
)
from icrgraph.plots._mechanism import plot_mechanism

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes


__all__ = ["animate_centrode", "animate_plan", "animate_self_motion", "animation_suffixes"]


def animation_suffixes() -> tuple[str, ...]:
    """Return the animation formats this machine can write.

    GIF always (through pillow), MP4 where ffmpeg is on the path.

    Returns
    -------
    tuple of str
        The suffixes this machine can write.

    Examples
    --------
    >>> ".gif" in animation_suffixes()
    True
    """
    import shutil

    return (".gif", ".mp4") if shutil.which("ffmpeg") else (".gif",)


def animate_plan(plan: Plan, path: str | os.PathLike[str], *, frames: int = 60,
                 duration: float = 6.0, overwrite: bool = False) -> None:
    """Write an animation of the robot along a plan, atomically.

    With its platform-base centres and d at each frame: a GIF (through pillow), or an MP4 where
    ffmpeg exists.

    Parameters
    ----------
    plan : Plan
        The plan.
    path : str or path-like
        A .gif (or .mp4 where ffmpeg exists).
    frames : int
        How many frames.
    duration : float
        Seconds.
    overwrite : bool
        Whether to replace an existing file.

    Raises
    ------
    OutputPathError
        If the file cannot be written there (or exists, without ``overwrite``), or its
        format cannot be written on this machine (MP4 without ffmpeg).
    ValueError
        If no sample of the plan is assembled.

    Examples
    --------
    >>> import icrgraph, numpy as np, pathlib, tempfile
    >>> from icrgraph.analysis import PlatformPath
    >>> from icrgraph.analysis import plan_path
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "plan.gif"
    >>> animate_plan(plan_path(robot, path, method="fixed"), target, frames=3)
    >>> target.stat().st_size > 0
    True
    """
    from icrgraph._files import check_outputs

    check_outputs([path], overwrite=overwrite, suffixes=[animation_suffixes()])
    count = len(plan)
    ok = np.flatnonzero(np.isfinite(plan.states.z).all(axis=1))
    assembled = set(ok.tolist())
    picks = [int(k) for k in np.unique(np.linspace(0, count - 1, min(frames, count))
                                       .round().astype(int)) if k in assembled]
    if not picks:
        raise ArgumentError("the plan has no assembled sample to draw")
    xy = plan.path.poses[:, :2]

    def path_drawn(ax: Axes, k: int) -> None:
        ax.plot(xy[:, 0], xy[:, 1], ":", color="0.4", lw=1)

    _animate_analyses(plan.evaluation.points[ok], picks, plan.analysis,
                      lambda k: f"{plan.robot.mechanism.name}, {plan.method}: sample {k}, "
                                f"{plan.measure} {plan.values[k]:.3g}",
                      path, duration, legend=True, extra=path_drawn)


def animate_self_motion(robot: Any, path: str | os.PathLike[str], *, frames: int = 60,
                        duration: float = 6.0, overwrite: bool = False) -> None:
    """Write an animation of a robot along its self-motion, atomically.

    The platform held, the first redundant parameter moving over its reachable range inside the
    actuator ranges, with its sub-mechanisms' platform centres and d at each frame: a GIF (through
    pillow), or an MP4 where ffmpeg exists.

    Parameters
    ----------
    robot : Robot or Mechanism
        A kinematically redundant robot.
    path : str or path-like
        A .gif (or .mp4 where ffmpeg exists).
    frames : int
        At most this many frames.
    duration : float
        Seconds.
    overwrite : bool
        Whether to replace an existing file.

    Raises
    ------
    OutputPathError
        If the file cannot be written there (or exists, without ``overwrite``).
    NoRedundancyError
        If the robot has no self-motion.

    Examples
    --------
    >>> import icrgraph, pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "self-motion.gif"
    >>> animate_self_motion(icrgraph.load("baron2018-rpr"), target, frames=4)
    >>> from PIL import Image
    >>> Image.open(target).n_frames
    4
    """
    from icrgraph._files import check_outputs
    from icrgraph.analysis._analysis import analyze, as_robot, degrees

    check_outputs([path], overwrite=overwrite, suffixes=[animation_suffixes()])
    robot = as_robot(robot)
    sweep = robot.self_motion()
    usable = np.flatnonzero(sweep.in_range & np.isfinite(sweep.states.z).all(axis=1))
    picks = usable[np.unique(np.linspace(0, len(usable) - 1, min(frames, len(usable)))
                             .round().astype(int))].tolist()
    parameter = sweep.parameter

    def title(k: int) -> str:
        value = sweep.values[k]
        shown = f"{degrees(value):.4g} deg" if parameter.angular else f"{value:.4g}"
        return f"{robot.mechanism.name}, the platform held: {parameter.name} = {shown}"

    _animate_analyses(robot.positions.points(sweep.states[usable]), picks,
                      lambda k: analyze(robot, state=sweep.states[k]), title, path, duration)


def _animate_analyses(points: Array, keys: list[int], analysis_of: Any, title_of: Any,
                      path: str | os.PathLike[str], duration: float, *, legend: bool = False,
                      extra: Any = None) -> None:
    """Animate the robot of ``analysis_of(k)`` with its platform centres and d, a frame per key.

    In one view that holds every joint of ``points`` ``(N, joints, 2)``; ``extra(ax, k)`` draws more
    on each frame.
    """
    lo, hi = np.nanmin(points, axis=(0, 1)), np.nanmax(points, axis=(0, 1))
    pad = 0.15 * float(max(hi - lo))
    plt = load_pyplot()
    figure, ax = plt.subplots(figsize=figure_size(5.5, 4.5))

    def draw(k: int) -> None:
        ax.clear()
        analysis = analysis_of(k)
        plot_mechanism(analysis.mechanism, ax, labels=False, platform_centres=True,
                       analysis=analysis, title="", legend=legend)
        if extra is not None:
            extra(ax, k)
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(title_of(k), fontsize=font_size(9))
        figure.tight_layout()

    try:
        _write_frames(figure, draw, keys, path, duration)
    finally:
        plt.close(figure)


def _write_frames(figure: Any, draw: Any, keys: list[int], path: str | os.PathLike[str],
                  duration: float) -> None:
    """Draw ``figure`` with ``draw(k)`` for each of ``keys`` and write the frames to ``path``.

    A GIF through pillow, or an MP4 through ffmpeg; atomically.
    """
    from icrgraph._files import write_with

    fps = max(1.0, len(keys) / duration)
    if os.path.splitext(str(path))[1].lower() == ".mp4":
        from matplotlib.animation import FFMpegWriter

        def write(temporary: str) -> None:
            writer = FFMpegWriter(fps=round(fps))
            with writer.saving(figure, temporary, dpi=110):
                for k in keys:
                    draw(k)
                    writer.grab_frame()
    else:
        from PIL import Image

        images = []
        for k in keys:
            draw(k)
            figure.canvas.draw()
            images.append(Image.fromarray(np.asarray(figure.canvas.buffer_rgba())).convert(
                "P", palette=Image.Palette.ADAPTIVE))

        def write(temporary: str) -> None:
            images[0].save(temporary, format="GIF", save_all=True, append_images=images[1:],
                           duration=max(20, int(1000 / fps)), loop=0)
    write_with(path, write)


def animate_centrode(curve: Any, path: str | os.PathLike[str], *, frames: int = 60,
                     duration: float = 6.0, overwrite: bool = False) -> None:
    """Write an animation of a :class:`~icrgraph.analysis.Centrode`, atomically.

    The linkage driven, the fixed centrode, and the moving centrode carried with its link, rolling
    on it; a GIF (through pillow), or an MP4 where ffmpeg exists.

    Parameters
    ----------
    curve : Centrode
        What :func:`~icrgraph.analysis.centrode` traced.
    path : str or PathLike
        The file (``.gif``, or ``.mp4`` where ffmpeg exists).
    frames : int
        At most this many frames.
    duration : float
        Its length in seconds.
    overwrite : bool
        Whether to replace an existing file.

    Raises
    ------
    OutputPathError
        If the file cannot be written there (or exists, without ``overwrite``), or its
        format cannot be written on this machine (MP4 without ffmpeg).

    Examples
    --------
    >>> import icrgraph, pathlib, tempfile
    >>> curve = icrgraph.analysis.centrode(icrgraph.load("fourbar"), "1", "3",
    ...                                    values=[0, 60, 120], degrees=True)
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "centrode.gif"
    >>> animate_centrode(curve, out, frames=3)
    >>> out.stat().st_size > 0
    True
    """
    from icrgraph._files import check_outputs

    check_outputs([path], overwrite=overwrite, suffixes=[animation_suffixes()])
    plt = load_pyplot()
    m = curve.mechanism
    a, b = curve.pair
    count = len(curve.values)
    picks = [int(k) for k in np.unique(np.linspace(0, count - 1, min(frames, count))
                                       .round().astype(int))]
    pins = [m.joint_index(p.name) for p in m.pins_of(b)][:2]
    lo, hi = m.points.min(axis=0) - 1.5 * m.size, m.points.max(axis=0) + 1.5 * m.size
    figure, ax = plt.subplots(figsize=figure_size(5.5, 4.5))

    def draw(k: int) -> None:
        ax.clear()
        points = curve.points[k]
        plot_mechanism(m.with_configuration(points, curve.axes[k]), ax, labels=False,
                       title="")
        ax.plot(*curve.fixed.T, color="#1f77b4", lw=1.4)
        if len(pins) == 2:   # the moving centrode where its link is now (a rigid motion)
            was, now = m.points[pins], points[pins]
            turn = (math.atan2(*(now[1] - now[0])[::-1])
                    - math.atan2(*(was[1] - was[0])[::-1]))
            c, s = math.cos(turn), math.sin(turn)
            carried = (curve.moving - was[0]) @ np.array([[c, s], [-s, c]]) + now[0]
            ax.plot(*carried.T, color="#d62728", lw=1.4, ls="--")
        ax.plot(*curve.world[:k + 1].T, color="black", lw=0.8)
        ax.plot(*curve.world[k], "x", color="black", ms=8, mew=2)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(f"{m.name}: ICR({a},{b}), {curve.input.name} driven (fixed: solid, "
                     "moving: dashed)", fontsize=font_size(9))
        figure.tight_layout()

    try:
        _write_frames(figure, draw, picks, path, duration)
    finally:
        plt.close(figure)
