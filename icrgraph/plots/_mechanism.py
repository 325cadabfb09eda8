"""Pictures: the mechanism with its centres, circle diagrams, before/after, singularity maps.

Every ``plot_*`` function draws on ``ax`` (a new figure if none) and returns the Axes, so
figures compose. Plotting draws; it does not compute: maps and curves come from
:mod:`icrgraph.analysis`, analyses from :mod:`icrgraph.analysis`. matplotlib is imported only
here, and the Agg backend is used when no display is available.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from icrgraph._types import Array
from icrgraph.geometry import convex_hull
from icrgraph.icr._plan import ICRPlan, icr_plan
from icrgraph.icr._steps import How
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism
from icrgraph.plots._base import (
    LINK_COLOURS,
    add_legend,
    axes_or_new,
    declutter,
    font_size,
    load_pyplot,
    place_label,
    root_figure,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from icrgraph.analysis._analysis import Analysis

__all__ = ["plot_circle_diagram", "plot_mechanism", "svg"]



def plot_mechanism(
    mechanism: Mechanism,
    ax: Axes | None = None,
    *,
    centres: bool = False,
    without: Iterable[str | int] = (),
    kennedy_lines: bool = False,
    platform_centres: bool = False,
    analysis: Analysis | None = None,
    labels: bool = True,
    title: str | None = None,
    actuators: Any = "auto",
    legend: bool = True,
) -> Axes:
    """Draw the mechanism.

    Bars, plates for links of three or more pins, actuated lengths as cylinder and rod, pins as
    circles, slides as blocks on their guides, the ground hatched.

    ``centres`` adds every centre of the mechanism (or of the sub-mechanism ``without``
    links) and ``kennedy_lines`` the lines that located ICR(ground, platform);
    ``platform_centres`` adds ICR(ground, platform) of every mobility-1 sub-mechanism and the
    paper's vector d (from ``analysis`` if given). Centres at infinity are arrows at the
    border pointing their way.

    Parameters
    ----------
    mechanism : Mechanism
        What to draw, at its own configuration.
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    centres : bool
        Whether to add every centre (see above).
    without : collection of str or int
        The sub-mechanism whose centres ``centres`` draws.
    kennedy_lines, platform_centres : bool
        What else to add (see above).
    analysis : Analysis, optional
        The analysis whose centres and d ``platform_centres`` draws.
    labels : bool
        Whether to name the links and joints.
    title : str, optional
        The title (default: the mechanism's name).
    actuators : {"auto", "free", "locked"} or collection of str
        Which actuators are locked for ``centres``.
    legend : bool
        Whether to add a legend of every marker and line drawn (below the drawing).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on. Labels are moved apart so that none overlaps another; Kennedy
        lines are drawn whole across the view (clipped to it), also through centres at
        infinity, which are arrows at the border in their exact direction.

    Examples
    --------
    >>> import icrgraph
    >>> ax = plot_mechanism(icrgraph.load("fourbar"), centres=True)
    >>> ax.get_title()
    'fourbar'
    """
    ax = axes_or_new(ax)
    m = mechanism
    removed = {str(w) for w in without}
    points = m.points
    ground_pins = [j for j in m.pins_of(m.ground)]
    for k, link in enumerate(m.links):
        if link.name == m.ground or link.name in removed:
            continue
        colour = LINK_COLOURS[k % len(LINK_COLOURS)]
        pins = np.array([j.at for j in m.joints_of(link.name)
                         if KINDS[j.type].outlines(j.links, link.name)])
        carried = [j for j in m.joints_of(link.name) if KINDS[j.type].carries(j.links, link.name)]
        anchor = pins.mean(axis=0) if len(pins) else np.array((carried or
                                                                m.joints_of(link.name))[0].at)
        if link.actuated == "length" and len(pins) == 2:
            a, b = pins
            ax.plot(*np.array([a, a + 0.62 * (b - a)]).T, color=colour, lw=7, alpha=0.45,
                    solid_capstyle="butt", gid=f"link:{link.name}")
            ax.plot(*np.array([a + 0.38 * (b - a), b]).T, color=colour, lw=2.2,
                    gid=f"link:{link.name}")
        elif len(pins) >= 3:
            hull = convex_hull(pins)
            ax.fill(*hull.T, color=colour, alpha=0.25, gid=f"link:{link.name}")
            ax.plot(*np.vstack([hull, hull[:1]]).T, color=colour, lw=2)
        elif len(pins) == 2:
            ax.plot(*pins.T, color=colour, lw=3.5, solid_capstyle="round",
                    gid=f"link:{link.name}")
        if labels:
            place_label(ax, link.name, anchor, (0, 7), ha="center", fontsize=font_size(8),
                        color=colour, fontweight="bold",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": colour,
                              "lw": 0.6, "alpha": 0.85})
    for joint in m.joints:
        draw = _DRAWINGS.get(joint.type)
        if draw is not None:
            draw(ax, m, joint)
    size = m.size
    for joint in ground_pins:
        draw_ground(ax, np.array(joint.at), size)
    shown = [j for j in m.joints if KINDS[j.type].centre not in ("direction", "none")]  # pins
    ax.plot(*points[[m.joint_index(j.name) for j in shown]].T, "o", ms=7, mfc="white",
            mec="black", mew=1.4, zorder=5, gid="joints", linestyle="none")
    driven = [j for j in m.joints if j.actuated and j.name not in removed]
    if driven:   # a driven joint: a ring about it (a slide's block is drawn shaded)
        ax.plot(*np.array([j.at for j in driven]).T, "o", ms=13, mfc="none", mec="#b2182b",
                mew=1.6, zorder=5, gid="actuated", linestyle="none")
    if labels:
        for joint in m.joints:
            place_label(ax, joint.name, joint.at, (6, -11), fontsize=font_size(8), color="0.25")
    infinite: list[tuple[Array, str]] = []
    lines: list[tuple[Array, Array]] = []
    if centres:
        plan = icr_plan(m, without=tuple(removed), actuators=actuators)
        found, lines = draw_centres(ax, plan, kennedy_lines)
        infinite += found
    if platform_centres:
        infinite += draw_platform_centres(ax, m, analysis)
    # The view: the joints and whatever was drawn near them, with a margin; limits set
    # here so that arrows for far centres can sit at its border.
    ax.relim()
    ax.autoscale_view()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    pad = 0.08 * m.size
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"x{f' ({m.units})' if m.units else ''}")
    ax.set_ylabel(f"y{f' ({m.units})' if m.units else ''}")
    ax.set_title(title if title is not None else (
        m.name + (f" without {', '.join(sorted(removed))}" if removed else "")),
        fontsize=font_size(10))
    for p, q in lines:   # whole lines, clipped to the view (a centre at infinity too)
        if p[2] == 0 and q[2] == 0:
            continue
        if p[2] != 0 and q[2] != 0:
            start, end = p[:2] / p[2], q[:2] / q[2]
        elif p[2] != 0:   # through p, along the direction of q at infinity
            start = p[:2] / p[2]
            end = start + q[:2]
        else:
            start = q[:2] / q[2]
            end = start + p[:2]
        ax.axline((float(start[0]), float(start[1])), (float(end[0]), float(end[1])),
                  color="0.45", lw=0.8, ls=":", zorder=1, gid="kennedy-line")
    draw_infinite(ax, infinite)
    if legend:
        add_legend(ax)
    declutter(ax)
    return ax


def draw_ground(ax: Axes, at: Array, size: float) -> None:
    s = 0.035 * size
    triangle = at + s * np.array([[0, 0], [-1, -1.4], [1, -1.4]])
    ax.fill(*triangle.T, facecolor="white", edgecolor="black", lw=1, zorder=3, gid="ground")
    ax.fill(*(at + s * np.array([[-1.6, -1.4], [1.6, -1.4], [1.6, -2.0], [-1.6, -2.0]])).T,
            facecolor="none", edgecolor="black", hatch="////", lw=0.8, zorder=3,
            gid="ground")


def _draw_slide(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a slide: a block on its dashed guide (hatched when the guide is the ground)."""
    import matplotlib.patches as patches
    import matplotlib.transforms as transforms

    size, on_ground = m.size, joint.links[0] == m.ground
    u = np.array(joint.axis) / math.hypot(*joint.axis)
    at = np.array(joint.at)
    reach = 0.35 * size
    ax.plot(*np.array([at - reach * u, at + reach * u]).T, color="black", lw=1, ls="--",
            zorder=2)
    if on_ground:   # a guide fixed to the frame: hatched along one side
        n = np.array([-u[1], u[0]]) * 0.035 * size
        strip = np.array([at - reach * u - n, at + reach * u - n,
                          at + reach * u - 2 * n, at - reach * u - 2 * n])
        ax.fill(*strip.T, facecolor="none", edgecolor="black", hatch="////", lw=0.6,
                zorder=2, gid="ground")
    w, h = 0.09 * size, 0.05 * size
    block = patches.Rectangle((-w / 2, -h / 2), w, h, facecolor="0.85", edgecolor="black",
                              lw=1.2, zorder=4, gid=f"slide:{joint.name}")
    angle = math.degrees(math.atan2(u[1], u[0]))
    block.set_transform(transforms.Affine2D().rotate_deg(angle).translate(*at) + ax.transData)
    ax.add_patch(block)


def _draw_slot(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a slot: an open outline along its axis, about the pin."""
    size = m.size
    u = np.array(joint.axis) / math.hypot(*joint.axis)
    n = np.array([-u[1], u[0]]) * 0.025 * size
    at, reach = np.array(joint.at), 0.12 * size
    outline = np.array([at - reach * u + n, at + reach * u + n, at + reach * u - n,
                        at - reach * u - n, at - reach * u + n])
    ax.fill(*outline.T, facecolor="white", edgecolor="black", lw=1.1, zorder=4,
            gid=f"slot:{joint.name}")


def _draw_profiles(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a rolling contact's or gear mesh's two circles (dashed: internal)."""
    for pin, radius in zip(joint.centres or (), joint.radii or (), strict=True):
        ax.add_patch(load_pyplot().Circle(np.array(m.joint(pin).at), abs(radius), fill=False,
                                      lw=1.2, ls="-" if radius > 0 else "--", color="0.3",
                                      gid=f"profile:{joint.name}"))


def _draw_cam(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a cam: its profile and the follower's roller.

    The profile is a circle, or a stretch of flat face about the contact.
    """
    at, r = np.array(joint.at), joint.radius or 0.0
    p = np.array(m.joint(joint.profile).at)
    style: dict[str, Any] = {"color": "0.3", "lw": 1.4, "gid": f"profile:{joint.name}"}
    if joint.profile_radius is not None:
        ax.add_patch(load_pyplot().Circle(p, joint.profile_radius, fill=False, **style))
    else:
        u = np.array(joint.axis) / np.hypot(*np.array(joint.axis))
        n = np.array([-u[1], u[0]])
        contact = at - float(n @ (at - p)) * n   # the foot of the roller's centre
        reach = 0.15 * m.size
        ax.plot(*np.array([contact - reach * u, contact + reach * u]).T, **style)
    if r > 0:
        ax.add_patch(load_pyplot().Circle(at, r, fill=False, color="0.3", lw=1.2,
                                      gid=f"roller:{joint.name}"))


def _draw_point(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a point of a link: a small cross."""
    ax.plot(*joint.at, "+", color="0.25", ms=7, mew=1.2, zorder=5, gid=f"point:{joint.name}")


# How each joint kind is drawn beyond its pin (the kinds with nothing more are not here).
_DRAWINGS = {"P": _draw_slide, "slot": _draw_slot, "rolling": _draw_profiles,
             "gear": _draw_profiles, "cam": _draw_cam, "point": _draw_point}


def centre_label(plan: ICRPlan, pair: tuple[int, int]) -> str:
    a, b = (plan.chain.bodies[i] for i in pair)
    return f"{a},{b}"


def draw_centres(ax: Axes, plan: ICRPlan, kennedy_lines: bool
                  ) -> tuple[list[tuple[Array, str]], list[tuple[Array, Array]]]:
    """Draw every finite centre near the joints as a cross and its label.

    Returns the far and infinite ones (to be drawn as arrows), and with ``kennedy_lines`` the pairs
    of centres whose lines located ICR(ground, platform).
    """
    m = plan.chain.mechanism
    result = plan.evaluate()
    target = (plan.chain.body_of(m.ground), plan.chain.body_of(m.platform)) if (
        m.platform is not None and m.platform in plan.chain.body_index) else None
    finite, infinite = [], []
    lo, hi = m.points.min(axis=0) - m.size, m.points.max(axis=0) + m.size
    middle = m.points.mean(axis=0)
    for (i, j), h in zip(plan.chain.body_pairs, result.homogeneous, strict=True):
        if np.isnan(h).any():
            continue
        if h[2] == 0:
            infinite.append((h[:2], centre_label(plan, (i, j))))
            continue
        if ((h[:2] < lo) | (h[:2] > hi)).any():   # far off: an arrow its way, as at infinity
            infinite.append((h[:2] - middle, f"{centre_label(plan, (i, j))} at "
                             f"({h[0]:.4g}, {h[1]:.4g})"))
            continue
        finite.append(h[:2])
        place_label(ax, centre_label(plan, (i, j)), h[:2], (4, 4), fontsize=font_size(7),
               color="#b2182b")
    if finite:
        ax.plot(*np.array(finite).T, "x", color="#b2182b", ms=6, mew=1.5, zorder=6,
                gid="centres", linestyle="none")
    lines: list[tuple[Array, Array]] = []
    if kennedy_lines and target is not None:
        needed = plan.needed_for([(min(target), max(target))])
        for step in needed.steps:
            if step.method is not How.KENNEDY:
                continue
            i, j = step.pair
            for k in step.via[:2]:
                p = result[plan.chain.bodies[i], plan.chain.bodies[k]]
                q = result[plan.chain.bodies[k], plan.chain.bodies[j]]
                if not (np.isnan(p).any() or np.isnan(q).any()):
                    lines.append((p, q))
    return infinite, lines


def draw_platform_centres(ax: Axes, m: Mechanism,
                           analysis: Analysis | None) -> list[tuple[Array, str]]:
    if analysis is None:
        from icrgraph.analysis._analysis import analyze

        analysis = analyze(m)
    centres = analysis.centres
    infinite = []
    for g, h in enumerate(centres):
        label = analysis.robot.singularity.group_label(g)
        role = " (fixed)" if g == analysis.fixed_group else (
            " (moving)" if g == analysis.moving_group else "")
        if h[2] == 0:
            infinite.append((h[:2], label))
            continue
        ax.plot(*h[:2], "*", ms=13, mfc="gold", mec="black", zorder=7, gid="platform-centre")
        place_label(ax, f"ICR({m.ground},{m.platform}) {label}{role}", h[:2], (7, 5),
               fontsize=font_size(7))
    if analysis.fixed_group is not None and analysis.moving_group is not None:
        a, b = centres[analysis.fixed_group], centres[analysis.moving_group]
        if a[2] != 0 and b[2] != 0:
            ax.annotate("", xy=b[:2], xytext=a[:2], gid="vector-d",
                        arrowprops={"arrowstyle": "-|>", "color": "#b2182b", "lw": 1.8})
            mid = (a[:2] + b[:2]) / 2
            place_label(ax, "d", mid, (-10, 2), color="#b2182b", fontsize=font_size(10),
                   fontweight="bold")
    return infinite


def draw_infinite(ax: Axes, items: list[tuple[Array, str]]) -> None:
    """Centres at infinity: an arrow at the border of the view, pointing their way."""
    if not items:
        return
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
    half = np.array([(x1 - x0) / 2, (y1 - y0) / 2])
    for k, (direction, label) in enumerate(items):
        d = np.asarray(direction) / np.hypot(*direction)
        t = min(half[0] / max(abs(d[0]), 1e-12), half[1] / max(abs(d[1]), 1e-12)) * 0.92
        # Side by side along the border, so that arrows pointing alike stay readable.
        side = np.array([-d[1], d[0]]) * (k - (len(items) - 1) / 2) * 0.25 * half.min()
        tip = centre + t * d + side
        text = label if " at (" in label else f"{label} at ∞"
        tail = tip - 0.2 * t * d
        ax.annotate("", xy=tip, xytext=tail,
                    arrowprops={"arrowstyle": "-|>", "color": "#2166ac", "lw": 1.5},
                    gid="infinite-centre")
        # its label at the tail, where the placer may move it (two far centres alike)
        place_label(ax, text, tail, (0, 0), fontsize=font_size(7), color="#2166ac",
               ha="right" if d[0] > 0.3 else "left" if d[0] < -0.3 else "center",
               va="top" if d[1] > 0.3 else "bottom" if d[1] < -0.3 else "center",
               gid="infinite-label")


def plot_circle_diagram(plan: ICRPlan | Mechanism, ax: Axes | None = None, *,
                        without: Iterable[str | int] = (),
                        target: tuple[str | int, str | int] | None = None) -> Axes:
    """Draw the circle diagram, as in the paper's Fig. 2.

    Bodies on a circle, centres known from the joints as solid chords, derived centres dashed and
    numbered in the order found, the sought centre (default ICR(ground, platform)) dotted with its
    two triangles shaded.

    Parameters
    ----------
    plan : ICRPlan or Mechanism
        The plan (or a mechanism, planned ``without`` links).
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new figure).
    without : collection of str or int
        Links removed, for a mechanism.
    target : (str or int, str or int), optional
        The sought centre's two links.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> import icrgraph
    >>> ax = plot_circle_diagram(icrgraph.load("baron2018-rpr"), without=[4])
    >>> len(ax.texts) > 0
    True
    """
    ax = axes_or_new(ax)
    if isinstance(plan, Mechanism):
        plan = icr_plan(plan, without=tuple(without))
    chain = plan.chain
    n = len(chain.bodies)
    angles = np.pi / 2 - 2 * np.pi * np.arange(n) / n
    xy = np.column_stack([np.cos(angles), np.sin(angles)])
    m = chain.mechanism
    if target is None and m.platform is not None and m.platform in chain.body_index:
        target = (m.ground, m.platform)
    goal = tuple(sorted((chain.body_of(target[0]), chain.body_of(target[1])))) if target else None
    graph = plan.circle_diagram()
    if goal is not None:
        data = graph.edges[chain.bodies[goal[0]], chain.bodies[goal[1]]]
        for triangle in data.get("triangles", ()):
            corners = xy[[chain.body_index[v] for v in triangle]]
            ax.fill(*corners.T, color="#fddbc7", alpha=0.6, zorder=0, gid="triangle")
    for u, v, data in graph.edges(data=True):
        a, b = xy[chain.body_index[u]], xy[chain.body_index[v]]
        pair = tuple(sorted((chain.body_index[u], chain.body_index[v])))
        if pair == goal:
            ax.plot(*np.array([a, b]).T, ls=":", lw=2.2, color="#b2182b", gid="sought")
            continue
        if data["method"] == "joint":
            ax.plot(*np.array([a, b]).T, color="black", lw=1.6, gid="known")
        else:
            style = "--" if data["method"] == "kennedy" else "-."
            ax.plot(*np.array([a, b]).T, ls=style, color="0.5", lw=1, gid="derived")
            mid = (a + b) / 2
            ax.annotate(str(data["order"]), mid, fontsize=font_size(6), color="0.35", ha="center")
    ax.plot(*xy.T, "o", ms=22, mfc="white", mec="black", zorder=5, linestyle="none",
            gid="bodies")
    for name, p in zip(chain.bodies, xy, strict=True):
        ax.annotate(name, p, ha="center", va="center", fontsize=font_size(8), zorder=6)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.axis("off")
    title = "circle diagram of " + chain.describe()
    if goal is not None:
        title += f"\n{plan.explain(chain.bodies[goal[0]], chain.bodies[goal[1]])}"
    ax.set_title(title, fontsize=font_size(8))
    return ax


# -- singularity maps ---------------------------------------------------------------------------


def svg(mechanism: Mechanism) -> str:
    """Draw the mechanism as SVG text (for notebooks).

    Parameters
    ----------
    mechanism : Mechanism
        What to draw.

    Returns
    -------
    str
        The SVG text.

    Examples
    --------
    >>> import icrgraph
    >>> "<svg" in svg(icrgraph.load("fourbar"))
    True
    """
    import io

    ax = plot_mechanism(mechanism)
    buffer = io.StringIO()
    figure = root_figure(ax)
    figure.savefig(buffer, format="svg")
    load_pyplot().close(figure)
    return buffer.getvalue()
