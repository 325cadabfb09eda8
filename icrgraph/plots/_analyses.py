"""Figures of analyses: before and after, maps, toggles, centrodes, self-motion curves."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from icrgraph.analysis._analysis import Analysis
from icrgraph.analysis._avoidance import Reconfiguration
from icrgraph.analysis._maps import SelfMotionCurve, SingularityMap
from icrgraph.icr._plan import icr_plan
from icrgraph.measures import measure
from icrgraph.model._mechanism import Mechanism
from icrgraph.plots._base import (
    axes_or_new,
    declutter,
    figure_size,
    font_size,
    load_pyplot,
)
from icrgraph.plots._mechanism import plot_mechanism

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

__all__ = [
    "plot_before_after",
    "plot_centrode",
    "plot_self_motion",
    "plot_singularity_map",
    "plot_toggles",
]


def summary_text(analysis: Analysis) -> str:
    from icrgraph._report import text

    length = analysis.robot.mechanism.size
    distance = analysis.value("distance")
    lines = [f"smallest distance {text(distance, digits=4)} "
             f"({text(distance / length, digits=3)} of {text(length, digits=4)})"]
    d = analysis.d
    if d is not None:
        lines.append(f"|d| = {text(np.hypot(*d), digits=4)}, d = ({text(d[0], digits=3)}, "
                     f"{text(d[1], digits=3)})")
    jac = analysis.jacobian
    line = f"1/cond(J) = {text(jac.reciprocal_condition, digits=4)}"
    if jac.square:
        line += f", det J = {float(jac.determinant):.4g}"
    lines.append(line)
    return "\n".join(lines)


def plot_before_after(result: Reconfiguration, ax: Any = None) -> Any:
    """Draw the original and reconfigured robot side by side (the paper's Fig. 3).

    With the sub-mechanisms' platform centres, d and the measures on each panel.

    Parameters
    ----------
    result : Reconfiguration
        What :func:`~icrgraph.analysis.avoid` returned.
    ax : pair of matplotlib.axes.Axes, optional
        Where to draw (default: a new figure of two).

    Returns
    -------
    ndarray of matplotlib.axes.Axes
        The two Axes, before and after.

    Examples
    --------
    >>> import icrgraph
    >>> axes = plot_before_after(icrgraph.avoid(icrgraph.load("baron2018-rpr"), lam=2.0))
    >>> len(axes)
    2
    """
    axes = ax
    if axes is None:
        _, axes = load_pyplot().subplots(1, 2, figsize=figure_size(12, 5.2))
    for ax, analysis, name in ((axes[0], result.before, "original"),
                               (axes[1], result.after, f"after {result.method}")):
        plot_mechanism(analysis.mechanism, ax,
                       platform_centres=True, analysis=analysis,
                       title=f"{result.before.mechanism.name}: {name}")
        ax.annotate(summary_text(analysis), (0.02, 0.02), xycoords="axes fraction",
                    textcoords="offset points", xytext=(0, 0), fontsize=font_size(8), va="bottom",
                    bbox={"fc": "white", "ec": "0.6", "alpha": 0.9}, gid="info",
                    annotation_clip=False)
        declutter(ax)
    lims = np.array([axes[0].get_xlim(), axes[1].get_xlim()])
    ylims = np.array([axes[0].get_ylim(), axes[1].get_ylim()])
    for ax in axes:
        ax.set_xlim(lims[:, 0].min(), lims[:, 1].max())
        ax.set_ylim(ylims[:, 0].min(), ylims[:, 1].max())
    return axes


def plot_singularity_map(result: SingularityMap, ax: Axes | None = None, *,
                         draw_mechanism: bool = True) -> Axes:
    """Draw a map of :func:`~icrgraph.analysis.singularity_map`.

    Colours with a colour bar in the measure's unit, unreachable points left blank, and the
    near-singular curves as a contour.

    Parameters
    ----------
    result : SingularityMap
        The map.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    draw_mechanism : bool
        Whether to draw the robot at its file configuration over the map.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.analysis import singularity_map
    >>> ax = plot_singularity_map(singularity_map(icrgraph.load("3rpr"), grid=12))
    >>> ax.get_xlabel().startswith("x")
    True
    """
    ax = axes_or_new(ax)
    plt = load_pyplot()
    masked = np.ma.masked_invalid(result.values)
    finite = result.values[np.isfinite(result.values)]
    top = float(np.percentile(finite, 98)) if finite.size else 1.0
    mesh = ax.pcolormesh(result.xs, result.ys, masked, shading="auto", cmap="viridis",
                         vmin=0.0, vmax=top)
    entry = measure(result.measure)
    label = entry.meaning
    # the scale: linear from 0, clipped at the 98th percentile (so that a few large values
    # do not wash out the rest), the colour bar extended to say so
    clipped = bool(finite.size) and float(finite.max()) > top
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    # beside the map and as tall as it (the map keeps its equal aspect)
    cax = make_axes_locatable(ax).append_axes("right", size="4%", pad=0.12)
    bar = plt.colorbar(mesh, cax=cax, extend="max" if clipped else "neither")
    text = entry.label(result.robot.groups, result.mechanism.units)
    if result.kind != "direct":
        unit = result.mechanism.units or "length"
        label = ("the nearest leg's distance to an inverse-kinematic singularity"
                 if result.kind == "inverse" else
                 f"the smaller of {result.measure} and the legs' inverse distance")
        text = f"{'inverse distance' if result.kind == 'inverse' else 'both'} ({unit})"
    bar.set_label(text + (f"\nclipped at the 98th percentile, {top:.3g}" if clipped else ""))
    if finite.size:
        # the near-singular curve at 2% of the scale, on the field refined 4 times (cubic)
        # and masked where unreachable: whole curves, not the grid's fragments
        from scipy.ndimage import zoom

        filled = np.where(np.isfinite(result.values), result.values, 0.0)
        fine = zoom(filled, 4, order=3)
        reach = zoom(np.isfinite(result.values).astype(float), 4, order=1) > 0.5
        xs = np.linspace(result.xs[0], result.xs[-1], fine.shape[1])
        ys = np.linspace(result.ys[0], result.ys[-1], fine.shape[0])
        with contextlib.suppress(ValueError):   # no contour at this level
            ax.contour(xs, ys, np.ma.masked_where(~reach, fine), levels=[0.02 * top],
                       colors="white", linewidths=0.8)
    if draw_mechanism:
        plot_mechanism(result.mechanism, ax, labels=False, title="", legend=False)
    ax.set_xlim(result.xs[0], result.xs[-1])
    ax.set_ylim(result.ys[0], result.ys[-1])
    mode = ("redundancy as in the file" if result.mode == "fixed"
            else "redundancy chosen for the largest value at each point")
    turns = [math.degrees(a) for a in result.orientations]
    where = (f"platform at {turns[0]:.4g} deg" if len(turns) == 1 else
             f"worst over platform angles {min(turns):.4g} to {max(turns):.4g} deg")
    ax.set_title(f"{result.mechanism.name}: {label}\n{where}, {mode}", fontsize=font_size(9))
    return ax


def plot_toggles(mechanism: Mechanism, found: Sequence[Any], ax: Any = None) -> Any:
    """Draw a linkage at each of its input-output singularities, one panel each.

    The singularities of :func:`~icrgraph.analysis.io_singularities`, with the centres that
    coincide there (the centre of the input and output links, and the pivot it reaches) marked.

    Parameters
    ----------
    mechanism : Mechanism
        The linkage.
    found : sequence of IOSingularity
        What :func:`~icrgraph.analysis.io_singularities` found.
    ax : sequence of Axes, optional
        As many Axes to draw on (default: a new figure).

    Returns
    -------
    ndarray of Axes
        One panel a singularity.

    Examples
    --------
    >>> import icrgraph
    >>> m = icrgraph.load("fourbar")
    >>> found = icrgraph.analysis.io_singularities(m)
    >>> len(plot_toggles(m, found)) == len(found)
    True
    """
    plt = load_pyplot()
    count = max(1, len(found))
    if ax is None:
        figure, grid = plt.subplots(1, count, figsize=figure_size(4.2 * count, 3.8), squeeze=False)
        axes = grid[0]
    else:
        axes = np.ravel(ax)
        figure = axes[0].figure
    m = mechanism
    for ax, singularity in zip(axes, found, strict=False):
        shown = m.with_configuration(singularity.points)
        plot_mechanism(shown, ax, labels=False, title="", legend=False)
        ends = [m.joint(p.name).links for p in (singularity.input, singularity.output)]
        if singularity.centres and all(m.ground in e for e in ends):
            x, y = (next(link for link in e if link != m.ground) for e in ends)
            centres = icr_plan(shown, actuators="free").evaluate(check=False)
            pivot = x if singularity.kind == "output locked" else y
            for a, b, marker in ((x, y, "x"), (m.ground, pivot, "o")):
                xy = centres.xy(a, b)
                if np.isfinite(xy).all():
                    ax.plot(*xy, marker, ms=11, mfc="none", mew=2, color="#d62728",
                            label=f"ICR({a},{b})", linestyle="none")
            ax.legend(fontsize=font_size(7), loc="best", title="coinciding",
            title_fontsize=font_size(7))
        from icrgraph.analysis._analysis import degrees

        value = singularity.input_value
        shown_value = (f"{degrees(value):.4g} deg" if singularity.input.angular
                       else f"{value:.4g}")
        ax.set_title(f"{singularity.kind}: {singularity.input.name} = {shown_value}\n"
                     f"{singularity.centres}", fontsize=font_size(9))
        ax.set_aspect("equal", adjustable="box")
    for ax in axes[len(found):]:
        ax.set_axis_off()
    figure.tight_layout()
    return axes


def plot_centrode(curve: Any, ax: Axes | None = None) -> Axes:
    """Draw a :class:`~icrgraph.analysis.Centrode` with the mechanism.

    The fixed centrode (in the frame of its first link) and the moving one (in the frame of its
    second), each as that link sits in the file's configuration, with the mechanism there; the two
    touch at the file's centre.

    Parameters
    ----------
    curve : Centrode
        What :func:`~icrgraph.analysis.centrode` traced.
    ax : Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    Axes
        The drawing.

    Examples
    --------
    >>> import icrgraph
    >>> curve = icrgraph.analysis.centrode(icrgraph.load("fourbar"), "1", "3")
    >>> plot_centrode(curve).get_title() != ""
    True
    """
    ax = axes_or_new(ax)
    a, b = curve.pair
    m = curve.mechanism
    plot_mechanism(m, ax=ax, labels=False)
    ax.plot(*curve.fixed.T, color="#1f77b4", lw=1.6, label=f"fixed centrode (frame of {a})",
            gid="fixed")
    ax.plot(*curve.moving.T, color="#d62728", lw=1.6, ls="--",
            label=f"moving centrode (frame of {b})", gid="moving")
    ax.plot(*curve.world[0], "x", color="black", ms=8, mew=2, label=f"ICR({a},{b}) here")
    # the neighbourhood of the linkage: a centrode that runs off to infinity is cut there
    lo, hi = m.points.min(axis=0) - 1.5 * m.size, m.points.max(axis=0) + 1.5 * m.size
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.legend(fontsize=font_size(8), loc="best")
    ax.set_title(f"centrodes of ICR({a},{b}), {curve.input.name} driven (view: the linkage "
                 f"± 1.5 its size)", fontsize=font_size(9))
    return ax


def plot_self_motion(curve: SelfMotionCurve, ax: Axes | None = None) -> Axes:
    """Draw a curve of :func:`~icrgraph.analysis.self_motion_curve`.

    The measure along the self-motion, with 1/cond(J) on a second axis, the two indices side by
    side.

    Parameters
    ----------
    curve : SelfMotionCurve
        The curve.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes of the measure (1/cond(J) is on its twin).

    Examples
    --------
    >>> import icrgraph
    >>> from icrgraph.analysis import self_motion_curve
    >>> ax = plot_self_motion(self_motion_curve(icrgraph.load("baron2018-rpr")))
    >>> len(ax.lines) >= 1
    True
    """
    ax = axes_or_new(ax)
    parameter = curve.parameter
    xs = np.degrees(curve.values) if parameter.angular else curve.values
    ys = np.where(np.isfinite(curve.measured), curve.measured, np.nan)
    entry = measure(curve.measure)
    ax.plot(xs, ys, color="#1f77b4", lw=1.6, label=curve.measure, gid="measure")
    outside = ~curve.in_range
    if outside.any():
        ax.plot(xs[outside], ys[outside], ".", color="0.6", ms=3, label="actuators out of range")
    ax.axvline(xs[curve.start], color="0.3", lw=0.8, ls="--")
    finite = ys[np.isfinite(ys)]
    if finite.size:
        ax.set_ylim(0, float(np.percentile(finite, 97)) * 1.1)
    ax.set_xlabel(f"{parameter.name} ({'deg' if parameter.angular else 'length'})")
    ax.set_ylabel(entry.label(curve.robot.groups, curve.robot.mechanism.units),
                  color="#1f77b4")
    twin = ax.twinx()
    twin.plot(xs, curve.rcn, color="#d62728", lw=1.2, gid="rcn")
    twin.set_ylabel("1/cond(J)", color="#d62728")
    twin.set_ylim(0, None)
    ax.set_title(f"{curve.robot.mechanism.name}: along the self-motion (dashed: the file's "
                 "configuration)", fontsize=font_size(9))
    return ax
