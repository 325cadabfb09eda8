"""Figures of plans: the clearance along each, and the paths over a singularity map."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from icrgraph.analysis._maps import SingularityMap
from icrgraph.analysis._plans import Plan
from icrgraph.measures import measure
from icrgraph.plots._analyses import plot_singularity_map
from icrgraph.plots._base import (
    axes_or_new,
    figure_size,
    font_size,
    load_pyplot,
)
from icrgraph.plots._mechanism import plot_mechanism

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = ["METHOD_COLOURS", "plot_plan_clearance", "plot_plan_path", "plot_plans"]


METHOD_COLOURS = {"fixed": "#7f7f7f", "lambda": "#9467bd", "gradient": "#ff7f0e",
                  "dp": "#1f77b4", "jacobian": "#d62728", "between": "#1f77b4"}


def plot_plan_clearance(plans: Iterable[Plan], ax: Axes | None = None) -> Axes:
    """Draw the clearance along the path for each plan on one Axes.

    The clearance asked for is a dashed line and the singular level (0) a solid one; a cross marks
    each crossed singularity.

    Parameters
    ----------
    plans : iterable of Plan
        Plans on one path.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> from icrgraph.analysis import plan_path
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> ax = plot_plan_clearance([plan_path(robot, path, method="fixed")])
    >>> len(ax.lines) >= 1
    True
    """
    ax = axes_or_new(ax)
    plans = list(plans)
    first = plans[0]
    times = first.path.times
    xs = times if times is not None else np.arange(len(first))
    for plan in plans:
        # undefined where singular (0), but a stretch never assembled is left out, not drawn
        # as a clearance of 0
        values = np.where(np.isfinite(plan.values), plan.values, 0.0)
        if plan.failed is not None:
            values[plan.failed:] = np.nan
        colour = METHOD_COLOURS.get(plan.method)
        ax.plot(xs, values, lw=1.5, color=colour, gid=f"clearance-{plan.method}",
                label=f"{plan.method} ({plan.failure})" if plan.failure else
                f"{plan.method} (min {plan.smallest[0]:.3g}"
                + (f", crosses {plan.crossed}" if plan.crossed else "") + ")")
        signs = plan.signs
        flips = np.flatnonzero((signs[1:] != signs[:-1]) & (signs[1:] != 0) & (signs[:-1] != 0))
        if flips.size:
            ax.plot(xs[flips], values[flips], "x", color=colour, ms=8, mew=2)
    ax.axhline(0.0, color="black", lw=0.8)
    ax.axhline(first.clearance, color="black", lw=0.8, ls="--",
               label=f"clearance asked ({first.clearance:g})")
    entry = measure(first.measure)
    ax.set_xlabel("time (s)" if times is not None else "sample")
    ax.set_ylabel(entry.label(first.robot.groups, first.robot.mechanism.units))
    ax.set_ylim(bottom=-0.02 * max(1e-12, float(np.nanmax([np.nanmax(
        np.where(np.isfinite(p.values), p.values, 0.0)) for p in plans]))))
    ax.legend(fontsize=font_size(7), loc="best")
    ax.set_title(f"{first.robot.mechanism.name}: clearance along the path (x: a singularity "
                 "crossed)", fontsize=font_size(9))
    return ax


def plot_plan_path(plans: Iterable[Plan], background: SingularityMap | None = None,
                   ax: Axes | None = None) -> Axes:
    """Draw the platform path (its pins' centroid) of each plan, with the robot at the first sample.

    Over a singularity map if one is given.

    Parameters
    ----------
    plans : iterable of Plan
        Plans on one path.
    background : SingularityMap, optional
        A map to draw under it.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> from icrgraph.analysis import plan_path
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> ax = plot_plan_path([plan_path(robot, path, method="fixed")])
    >>> len(ax.lines) >= 1
    True
    """
    ax = axes_or_new(ax)
    plans = list(plans)
    if background is not None:
        plot_singularity_map(background, ax, draw_mechanism=False)
    first = plans[0]
    seen = set()
    for plan in plans:
        key = plan.path.poses.tobytes()
        if key in seen:
            continue
        seen.add(key)
        xy = plan.path.poses[:, :2]
        ax.plot(xy[:, 0], xy[:, 1], "-", color="white" if background is not None else "black",
                lw=2.2, gid="path")
        ax.plot(xy[:, 0], xy[:, 1], "-", color=METHOD_COLOURS.get(plan.method, "#1f77b4"),
                lw=1.2)
        ax.plot(*xy[0], "o", color="black", ms=5)
        ax.plot(*xy[-1], "s", color="black", ms=5)
    k = 0
    if np.isfinite(first.states.z[k]).all():
        plot_mechanism(first.robot.positions.configuration(first.states[k]), ax,
                       labels=False, title="")
    ax.set_title(f"{first.robot.mechanism.name}: the platform path (o start, square end)",
                 fontsize=font_size(9))
    ax.set_aspect("equal", adjustable="box")
    return ax


def plot_plans(plans: Iterable[Plan], background: SingularityMap | None = None,
               ax: Any = None) -> Any:
    """Draw two panels: :func:`plot_plan_clearance` and :func:`plot_plan_path`.

    Returns the two Axes (``ax``: a pair to draw on, default a new figure).

    Parameters
    ----------
    plans : iterable of Plan
        Plans on one path.
    background : SingularityMap, optional
        A map under the path.
    ax : pair of matplotlib.axes.Axes, optional
        Where to draw.

    Returns
    -------
    ndarray of matplotlib.axes.Axes
        The two Axes.

    Examples
    --------
    >>> import icrgraph, numpy as np
    >>> from icrgraph.analysis import PlatformPath
    >>> from icrgraph.analysis import plan_path
    >>> robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    >>> path = PlatformPath(robot.positions.platform_pose(robot.initial) + np.zeros((3, 3)))
    >>> len(plot_plans([plan_path(robot, path, method="fixed")]))
    2
    """
    plt = load_pyplot()
    plans = list(plans)
    axes = plt.subplots(1, 2, figsize=figure_size(12, 4.8))[1] if ax is None else np.ravel(ax)
    plot_plan_clearance(plans, axes[0])
    plot_plan_path(plans, background, axes[1])
    return axes
