"""Pictures: the mechanism with its centres, circle diagrams, before/after, singularity maps.

Every ``plot_*`` function draws on ``ax`` (a new figure if none) and returns the Axes, so
figures compose. Plotting draws; it does not compute: maps and curves come from
:mod:`icrgraph.analysis`, analyses from :mod:`icrgraph.analysis`. matplotlib is imported only
here, and the Agg backend is used when no display is available.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import sys
import weakref
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from icrgraph.geometry import convex_hull
from icrgraph.icr._plan import ICRPlan, icr_plan
from icrgraph.measures import measure
from icrgraph.model._kinds import KINDS
from icrgraph.model._mechanism import Mechanism

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from icrgraph.analysis._avoidance import Analysis, Reconfiguration
    from icrgraph.analysis._maps import SelfMotionCurve, SingularityMap
    from icrgraph.analysis._planning import Plan

__all__ = [
    "animate_plan",
    "animate_self_motion",
    "animation_suffixes",
    "plot_before_after",
    "plot_circle_diagram",
    "plot_mechanism",
    "plot_plan_clearance",
    "plot_plan_path",
    "plot_plans",
    "plot_self_motion",
    "plot_singularity_map",
    "save",
    "style",
    "svg",
]

Array = npt.NDArray[np.float64]
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
LINK_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                "#7f7f7f", "#bcbd22", "#17becf"]


def _pyplot() -> Any:
    import matplotlib

    if not os.environ.get("DISPLAY") and "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _figsize(width: float, height: float) -> tuple[float, float]:
    """Size a figure drawn ``width`` by ``height`` inches on screen for the current style.

    A style (such as "paper") that sets a figure size scales every figure by its width over
    icrgraph's one-panel width (7 in), as :func:`_fs` scales the type: the layout stays the
    screen's.
    """
    import matplotlib

    size = matplotlib.rcParams["figure.figsize"]
    if list(size) == list(matplotlib.rcParamsDefault["figure.figsize"]):
        return width, height
    return width * size[0] / 7, height * size[0] / 7


def _fs(points: float) -> float:
    """Scale a font size of ``points`` on screen (10-point type) to the current style's type."""
    import matplotlib

    return points * matplotlib.rcParams["font.size"] / 10


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    _, ax = _pyplot().subplots(figsize=_figsize(7, 5.5))
    return ax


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
    ax = _axes(ax)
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
            _label(ax, link.name, anchor, (0, 7), ha="center", fontsize=_fs(8), color=colour,
                   fontweight="bold", bbox={"boxstyle": "round,pad=0.15", "fc": "white",
                                            "ec": colour, "lw": 0.6, "alpha": 0.85})
    for joint in m.joints:
        draw = _DRAWINGS.get(joint.type)
        if draw is not None:
            draw(ax, m, joint)
    size = m.size
    for joint in ground_pins:
        _draw_ground(ax, np.array(joint.at), size)
    shown = [j for j in m.joints if KINDS[j.type].centre not in ("direction", "none")]  # pins
    ax.plot(*points[[m.joint_index(j.name) for j in shown]].T, "o", ms=7, mfc="white",
            mec="black", mew=1.4, zorder=5, gid="joints", linestyle="none")
    driven = [j for j in m.joints if j.actuated and j.name not in removed]
    if driven:   # a driven joint: a ring about it (a slide's block is drawn shaded)
        ax.plot(*np.array([j.at for j in driven]).T, "o", ms=13, mfc="none", mec="#b2182b",
                mew=1.6, zorder=5, gid="actuated", linestyle="none")
    if labels:
        for joint in m.joints:
            _label(ax, joint.name, joint.at, (6, -11), fontsize=_fs(8), color="0.25")
    infinite: list[tuple[Array, str]] = []
    lines: list[tuple[Array, Array]] = []
    if centres:
        plan = icr_plan(m, without=tuple(removed), actuators=actuators)
        found, lines = _draw_centres(ax, plan, kennedy_lines)
        infinite += found
    if platform_centres:
        infinite += _draw_platform_centres(ax, m, analysis)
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
        m.name + (f" without {', '.join(sorted(removed))}" if removed else "")), fontsize=_fs(10))
    for p, q in lines:   # whole lines, clipped to the view (a centre at infinity too)
        a = p[:2] / p[2] if p[2] != 0 else None
        b = q[:2] / q[2] if q[2] != 0 else None
        if a is None and b is None:
            continue
        start, end = (a, b) if a is not None and b is not None else (
            (a, a + q[:2]) if a is not None else (b, b + p[:2]))
        ax.axline(start, end, color="0.45", lw=0.8, ls=":", zorder=1, gid="kennedy-line")
    _draw_infinite(ax, infinite)
    if legend:
        _legend(ax)
    _declutter(ax)
    return ax


def _label(ax: Axes, text: str, xy: Any, offset: tuple[float, float], **style: Any) -> Any:
    """Write ``text`` at ``offset`` points from ``xy``, with a leader line for when it is moved.

    The line shows where :func:`_declutter` places the label far from its point.
    """
    style.setdefault("bbox", {"boxstyle": "square,pad=0.1", "fc": "none", "ec": "none"})
    label = ax.annotate(text, xy, textcoords="offset points", xytext=offset,
                        arrowprops={"arrowstyle": "-", "lw": 0.5, "color": "0.55",
                                    "shrinkA": 0, "shrinkB": 2}, **style)
    label.arrow_patch.set_visible(False)
    return label


def _legend(ax: Axes) -> None:
    """Draw a legend of what was drawn (by the artists' gids), below the drawing."""
    from matplotlib.lines import Line2D

    drawn = {a.get_gid() for a in ax.get_children()}
    entries = [
        ("joints", Line2D([], [], ls="none", marker="o", ms=7, mfc="white", mec="black"),
         "joint"),
        ("actuated", Line2D([], [], ls="none", marker="o", ms=11, mfc="none", mec="#b2182b",
                            mew=1.6), "driven joint"),
        ("centres", Line2D([], [], ls="none", marker="x", ms=6, mew=1.5, color="#b2182b"),
         "centre ICR(i,j)"),
        ("platform-centre", Line2D([], [], ls="none", marker="*", ms=11, mfc="gold",
                                   mec="black"), "ICR(ground, platform) of a sub-mechanism"),
        ("vector-d", Line2D([], [], color="#b2182b", lw=1.8), "d"),
        ("kennedy-line", Line2D([], [], color="0.45", lw=0.8, ls=":"), "Kennedy line"),
        ("infinite-centre", Line2D([], [], color="#2166ac", lw=1.5, marker=">", ms=5),
         "centre at infinity or far (its direction)"),
    ]
    handles = [(h, text) for gid, h, text in entries if gid in drawn]
    if len(handles) < 2:
        return
    ax.legend([h for h, _ in handles], [t for _, t in handles], loc="upper center",
              bbox_to_anchor=(0.5, 0.0), borderaxespad=4.8, ncol=min(3, len(handles)),
              fontsize=_fs(7), frameon=False, handlelength=2.2)


#: Each label's offset as drawn, before :func:`_declutter` moved it.
_HOME: weakref.WeakKeyDictionary[Any, tuple[float, float]] = weakref.WeakKeyDictionary()


def _declutter(ax: Axes) -> None:
    """Place the labels and the summary box so that they cover no label, marker or ground.

    The labels are annotations in offset points. In the order drawn, each keeps its offset if it
    is clear of the ones placed before it, else the offset on rings about its point (8
    directions, rings 9 points apart) where what it covers and how far it strays weigh least.
    Drawn lines (links, bars, guides, outlines, arrows) are obstacles as well as labels, markers
    and the ground. A label placed three rings or more from its point shows its leader line. A
    summary box (a text of gid ``"info"``) then takes the corner of the axes where it covers
    least, or, where none is clear, a place below the drawing.
    """
    figure = ax.figure
    infos = [t for t in ax.texts if t.get_gid() == "info"]
    texts = [t for t in ax.texts if t.get_visible() and t.get_text() and t not in infos
             and getattr(t, "anncoords", None) == "offset points"]
    if len(texts) < 2 and not infos:
        return
    figure.draw_without_rendering()   # the layout as drawn: the equal aspect applied
    renderer = figure.canvas.get_renderer()
    angles = np.radians(np.arange(0, 360, 45))
    obstacles = _obstacles(ax, renderer, skip=texts + infos)

    def covered(box: Any) -> float:
        """Return the weighted area of ``box`` that obstacles and placed labels cover."""
        o = obstacles
        w = np.minimum(box.x1, o[:, 2]) - np.maximum(box.x0, o[:, 0])
        h = np.minimum(box.y1, o[:, 3]) - np.maximum(box.y0, o[:, 1])
        return float((np.clip(w, 0, None) * np.clip(h, 0, None) * o[:, 4]).sum())

    def place(box: Any) -> None:
        nonlocal obstacles
        obstacles = np.vstack([obstacles, [box.x0, box.y0, box.x1, box.y1, 1.0]])

    for text in texts:
        # the offset it was drawn at, not where an earlier pass (before the layout) put it
        base = _HOME.setdefault(text, tuple(float(v) for v in text.xyann))
        candidates = [(0, base)] + [
            (ring, (base[0] + r * math.cos(a), base[1] + r * math.sin(a)))
            for ring, r in enumerate(np.arange(9.0, 120.0, 9.0), start=1) for a in angles]
        best = None
        for ring, offset in candidates:
            text.xyann = offset
            box = _text_box(text, renderer).expanded(1.06, 1.12)
            cover = covered(box)
            # each ring out costs 1% of the label's area: a label crosses a little of a
            # marker rather than stray far from it
            cost = cover + 0.01 * ring * box.width * box.height
            if best is None or cost < best[0]:
                best = (cost, offset, box, ring)
            if cover == 0:   # the nearest clear place: any further out costs more
                break
        text.xyann = best[1]
        place(best[2])
        if text.arrow_patch is not None:   # far from its point: a line to it
            text.arrow_patch.set_visible(best[3] >= 3)
    corners = [(0.02, 0.02, "left", "bottom"), (0.98, 0.02, "right", "bottom"),
               (0.02, 0.98, "left", "top"), (0.98, 0.98, "right", "top")]
    for info in infos:
        best = None
        for x, y, ha, va in corners:
            _anchor(info, "axes fraction", (x, y), ha, va)
            box = _text_box(info, renderer).expanded(1.1, 1.25)
            cost = covered(box)
            if best is None or cost < best[0]:
                best = (cost, (x, y, ha, va), box)
        if best[0] > 0:   # no corner is clear: below the drawing, under its legend
            below = ax.get_legend() or ax.xaxis.label
            _anchor(info, below, (0.5, 0.0), "center", "top", offset=(0, -4))
        else:
            x, y, ha, va = best[1]
            _anchor(info, "axes fraction", (x, y), ha, va)
            place(best[2])


def _obstacles(ax: Axes, renderer: Any, skip: Sequence[Any]) -> Array:
    """Return what a label must not cover, as rows ``(x0, y0, x1, y1, weight)`` in pixels.

    The markers (joints, centres), the ground, every drawn line (bars, guides, outlines of
    slides, slots, profiles and rollers, the arrows of d and of far centres) as boxes every
    few pixels along it, and the texts that stay where they are (all but ``skip``).
    """
    per_point = ax.figure.dpi / 72.0
    rows: list[tuple[float, ...]] = []

    def trace(xy: Array, half: float) -> None:
        for a, b in itertools.pairwise(xy):
            count = int(np.hypot(*(b - a)) // (4 * half)) + 2
            rows.extend((x - half, y - half, x + half, y + half, 2.0)
                        for x, y in np.linspace(a, b, count))

    for patch in ax.patches:
        gid = str(patch.get_gid())
        if gid == "ground":   # a label beside a pivot, not on its hatching
            box = patch.get_window_extent(renderer)
            rows.append((box.x0, box.y0, box.x1, box.y1, 1.0))
        if gid == "ground" or gid.split(":")[0] in ("slide", "slot", "profile", "roller"):
            path = patch.get_transform().transform_path(patch.get_path())
            for polygon in path.to_polygons(closed_only=False):
                trace(polygon, 1.5 * per_point)
    for text in ax.texts:
        if text.get_gid() in ("vector-d", "infinite-centre") and text.arrow_patch is not None:
            for polygon in text.arrow_patch.get_path().to_polygons(closed_only=False):
                trace(polygon, 1.5 * per_point)
        elif text not in skip and text.get_visible() and text.get_text():
            box = _text_box(text, renderer)   # a text that stays put (a far centre's)
            rows.append((box.x0, box.y0, box.x1, box.y1, 1.0))
    for line in ax.lines:
        xy = ax.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
        if line.get_marker() not in (None, "None", "none", ""):   # joints, centres
            half = 0.5 * line.get_markersize() * per_point
            rows += [(x - half, y - half, x + half, y + half, 1.0) for x, y in xy]
        if line.get_linestyle() not in ("None", "none", "", " ") and line.get_gid() != (
                "kennedy-line") and len(xy) > 1:
            trace(xy, max(0.5 * line.get_linewidth() * per_point, 1.0))   # a bar
    return np.array(rows, dtype=np.float64).reshape(-1, 5)


def _text_box(text: Any, renderer: Any) -> Any:
    """Return the box of a text's letters where it is now, without a leader line."""
    from matplotlib.text import Annotation, Text

    if isinstance(text, Annotation):
        text.update_positions(renderer)
    return Text.get_window_extent(text, renderer)


def _anchor(info: Any, coords: Any, xy: tuple[float, float], ha: str, va: str,
            offset: tuple[float, float] = (0, 0)) -> None:
    info.xycoords = coords
    info.xy = xy
    info.xyann = offset
    info.set_horizontalalignment(ha)
    info.set_verticalalignment(va)


def _draw_ground(ax: Axes, at: Array, size: float) -> None:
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
        ax.add_patch(_pyplot().Circle(np.array(m.joint(pin).at), abs(radius), fill=False,
                                      lw=1.2, ls="-" if radius > 0 else "--", color="0.3",
                                      gid=f"profile:{joint.name}"))


def _draw_cam(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a cam: its profile and the follower's roller.

    The profile is a circle, or a stretch of flat face about the contact.
    """
    at, r = np.array(joint.at), joint.radius or 0.0
    p = np.array(m.joint(joint.profile).at)
    style = {"color": "0.3", "lw": 1.4, "gid": f"profile:{joint.name}"}
    if joint.profile_radius is not None:
        ax.add_patch(_pyplot().Circle(p, joint.profile_radius, fill=False, **style))
    else:
        u = np.array(joint.axis) / math.hypot(*joint.axis)
        n = np.array([-u[1], u[0]])
        contact = at - float(n @ (at - p)) * n   # the foot of the roller's centre
        reach = 0.15 * m.size
        ax.plot(*np.array([contact - reach * u, contact + reach * u]).T, **style)
    if r > 0:
        ax.add_patch(_pyplot().Circle(at, r, fill=False, color="0.3", lw=1.2,
                                      gid=f"roller:{joint.name}"))


def _draw_point(ax: Axes, m: Mechanism, joint: Any) -> None:
    """Draw a point of a link: a small cross."""
    ax.plot(*joint.at, "+", color="0.25", ms=7, mew=1.2, zorder=5, gid=f"point:{joint.name}")


# How each joint kind is drawn beyond its pin (the kinds with nothing more are not here).
_DRAWINGS = {"P": _draw_slide, "slot": _draw_slot, "rolling": _draw_profiles,
             "gear": _draw_profiles, "cam": _draw_cam, "point": _draw_point}


def _centre_label(plan: ICRPlan, pair: tuple[int, int]) -> str:
    a, b = (plan.chain.bodies[i] for i in pair)
    return f"{a},{b}"


def _draw_centres(ax: Axes, plan: ICRPlan, kennedy_lines: bool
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
            infinite.append((h[:2], _centre_label(plan, (i, j))))
            continue
        if ((h[:2] < lo) | (h[:2] > hi)).any():   # far off: an arrow its way, as at infinity
            infinite.append((h[:2] - middle, f"{_centre_label(plan, (i, j))} at "
                             f"({h[0]:.4g}, {h[1]:.4g})"))
            continue
        finite.append(h[:2])
        _label(ax, _centre_label(plan, (i, j)), h[:2], (4, 4), fontsize=_fs(7),
               color="#b2182b")
    if finite:
        ax.plot(*np.array(finite).T, "x", color="#b2182b", ms=6, mew=1.5, zorder=6,
                gid="centres", linestyle="none")
    lines: list[tuple[Array, Array]] = []
    if kennedy_lines and target is not None:
        needed = plan.needed_for([tuple(sorted(target))])
        for step in needed.steps:
            if step.method != "kennedy":
                continue
            i, j = step.pair
            for k in step.via[:2]:
                p = result[plan.chain.bodies[i], plan.chain.bodies[k]]
                q = result[plan.chain.bodies[k], plan.chain.bodies[j]]
                if not (np.isnan(p).any() or np.isnan(q).any()):
                    lines.append((p, q))
    return infinite, lines


def _draw_platform_centres(ax: Axes, m: Mechanism,
                           analysis: Analysis | None) -> list[tuple[Array, str]]:
    if analysis is None:
        from icrgraph.analysis._avoidance import analyze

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
        _label(ax, f"ICR({m.ground},{m.platform}) {label}{role}", h[:2], (7, 5),
               fontsize=_fs(7))
    if analysis.fixed_group is not None and analysis.moving_group is not None:
        a, b = centres[analysis.fixed_group], centres[analysis.moving_group]
        if a[2] != 0 and b[2] != 0:
            ax.annotate("", xy=b[:2], xytext=a[:2], gid="vector-d",
                        arrowprops={"arrowstyle": "-|>", "color": "#b2182b", "lw": 1.8})
            mid = (a[:2] + b[:2]) / 2
            _label(ax, "d", mid, (-10, 2), color="#b2182b", fontsize=_fs(10),
                   fontweight="bold")
    return infinite


def _draw_infinite(ax: Axes, items: list[tuple[Array, str]]) -> None:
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
        _label(ax, text, tail, (0, 0), fontsize=_fs(7), color="#2166ac",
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
    ax = _axes(ax)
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
            ax.annotate(str(data["order"]), mid, fontsize=_fs(6), color="0.35", ha="center")
    ax.plot(*xy.T, "o", ms=22, mfc="white", mec="black", zorder=5, linestyle="none",
            gid="bodies")
    for name, p in zip(chain.bodies, xy, strict=True):
        ax.annotate(name, p, ha="center", va="center", fontsize=_fs(8), zorder=6)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.axis("off")
    title = "circle diagram of " + chain.describe()
    if goal is not None:
        title += f"\n{plan.explain(chain.bodies[goal[0]], chain.bodies[goal[1]])}"
    ax.set_title(title, fontsize=_fs(8))
    return ax


def _summary(analysis: Analysis) -> str:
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
        _, axes = _pyplot().subplots(1, 2, figsize=_figsize(12, 5.2))
    for ax, analysis, name in ((axes[0], result.before, "original"),
                               (axes[1], result.after, f"after {result.method}")):
        plot_mechanism(analysis.mechanism, ax,
                       platform_centres=True, analysis=analysis,
                       title=f"{result.before.mechanism.name}: {name}")
        ax.annotate(_summary(analysis), (0.02, 0.02), xycoords="axes fraction",
                    textcoords="offset points", xytext=(0, 0), fontsize=_fs(8), va="bottom",
                    bbox={"fc": "white", "ec": "0.6", "alpha": 0.9}, gid="info",
                    annotation_clip=False)
        _declutter(ax)
    lims = np.array([axes[0].get_xlim(), axes[1].get_xlim()])
    ylims = np.array([axes[0].get_ylim(), axes[1].get_ylim()])
    for ax in axes:
        ax.set_xlim(lims[:, 0].min(), lims[:, 1].max())
        ax.set_ylim(ylims[:, 0].min(), ylims[:, 1].max())
    return axes


# -- singularity maps ---------------------------------------------------------------------------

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
    ax = _axes(ax)
    plt = _pyplot()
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
    ax.set_title(f"{result.mechanism.name}: {label}\n{where}, {mode}", fontsize=_fs(9))
    return ax


def plot_toggles(mechanism: Mechanism, found: Sequence[Any], ax: Any = None) -> Any:
    """Draw a linkage at each of its input-output singularities, one panel each.

    The singularities of :func:`~icrgraph.analysis.io_singularities`, with the centres that
    coincide there (the centre of the input and output links, and the pivot it reaches) marked;
    returns the array of Axes (``ax``: as many Axes to draw on, default a new figure).
    """
    plt = _pyplot()
    count = max(1, len(found))
    if ax is None:
        figure, grid = plt.subplots(1, count, figsize=_figsize(4.2 * count, 3.8), squeeze=False)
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
            ax.legend(fontsize=_fs(7), loc="best", title="coinciding", title_fontsize=_fs(7))
        from icrgraph.analysis._avoidance import degrees

        value = singularity.input_value
        shown_value = (f"{degrees(value):.4g} deg" if singularity.input.angular
                       else f"{value:.4g}")
        ax.set_title(f"{singularity.kind}: {singularity.input.name} = {shown_value}\n"
                     f"{singularity.centres}", fontsize=_fs(9))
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
    """
    ax = _axes(ax)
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
    ax.legend(fontsize=_fs(8), loc="best")
    ax.set_title(f"centrodes of ICR({a},{b}), {curve.input.name} driven (view: the linkage "
                 f"± 1.5 its size)", fontsize=_fs(9))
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
    ax = _axes(ax)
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
                 "configuration)", fontsize=_fs(9))
    return ax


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
    ax = _axes(ax)
    plans = list(plans)
    first = plans[0]
    times = first.path.times
    xs = times if times is not None else np.arange(len(first))
    for plan in plans:
        values = np.where(np.isfinite(plan.values), plan.values, 0.0)
        colour = METHOD_COLOURS.get(plan.method)
        ax.plot(xs, values, lw=1.5, color=colour, gid=f"clearance-{plan.method}",
                label=f"{plan.method} (min {plan.smallest[0]:.3g}"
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
    ax.legend(fontsize=_fs(7), loc="best")
    ax.set_title(f"{first.robot.mechanism.name}: clearance along the path (x: a singularity "
                 "crossed)", fontsize=_fs(9))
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
    ax = _axes(ax)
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
                 fontsize=_fs(9))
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
    plt = _pyplot()
    plans = list(plans)
    axes = plt.subplots(1, 2, figsize=_figsize(12, 4.8))[1] if ax is None else np.ravel(ax)
    plot_plan_clearance(plans, axes[0])
    plot_plan_path(plans, background, axes[1])
    return axes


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
        raise ValueError("the plan has no assembled sample to draw")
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
    from icrgraph.analysis._avoidance import analyze, as_robot, degrees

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
    plt = _pyplot()
    figure, ax = plt.subplots(figsize=_figsize(5.5, 4.5))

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
        ax.set_title(title_of(k), fontsize=_fs(9))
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
            writer = FFMpegWriter(fps=fps)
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

    Raises
    ------
    OutputPathError
        If the file cannot be written there (or exists, without ``overwrite``), or its
        format cannot be written on this machine (MP4 without ffmpeg).
    """
    from icrgraph._files import check_outputs

    check_outputs([path], overwrite=overwrite, suffixes=[animation_suffixes()])
    plt = _pyplot()
    m = curve.mechanism
    a, b = curve.pair
    count = len(curve.values)
    picks = [int(k) for k in np.unique(np.linspace(0, count - 1, min(frames, count))
                                       .round().astype(int))]
    pins = [m.joint_index(p.name) for p in m.pins_of(b)][:2]
    lo, hi = m.points.min(axis=0) - 1.5 * m.size, m.points.max(axis=0) + 1.5 * m.size
    figure, ax = plt.subplots(figsize=_figsize(5.5, 4.5))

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
                     "moving: dashed)", fontsize=_fs(9))
        figure.tight_layout()

    try:
        _write_frames(figure, draw, picks, path, duration)
    finally:
        plt.close(figure)


def save(ax_or_axes: Any, path: str | os.PathLike[str], *, overwrite: bool = False,
         dpi: int = 130) -> None:
    """Save the figure holding ``ax_or_axes``, cropped to what is drawn.

    PNG, SVG or PDF by the file's suffix, with a margin of 0.04 in.

    The path is checked first (:func:`~icrgraph._files.check_outputs`): an existing file is
    kept unless ``overwrite``. The image is written to a temporary file beside it and moved
    into place, so no half-written file is left.

    Parameters
    ----------
    ax_or_axes : Axes or sequence of Axes
        Any Axes of the figure.
    path : str or path-like
        The file (.png, .svg or .pdf).
    overwrite : bool
        Whether to replace an existing file.
    dpi : int
        Dots per inch of a PNG.

    Raises
    ------
    OutputPathError
        If the file cannot be written there.

    Examples
    --------
    >>> import icrgraph, pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "fourbar.svg"
    >>> save(plot_mechanism(icrgraph.load("fourbar")), target)
    >>> target.read_text().startswith("<?xml")
    True
    """
    from icrgraph._files import check_outputs, write_with

    check_outputs([path], overwrite=overwrite, suffixes=[FIGURE_SUFFIXES])
    first = np.ravel(ax_or_axes)[0] if isinstance(ax_or_axes, (list, tuple, np.ndarray)) else (
        ax_or_axes)
    figure = first.figure
    figure.tight_layout()
    for ax in figure.axes:   # the layout moved the points: labels apart again
        _declutter(ax)
    fmt = os.path.splitext(str(path))[1].lower().lstrip(".")
    write_with(path, lambda temporary: figure.savefig(temporary, dpi=dpi, format=fmt,
                                                      bbox_inches="tight", pad_inches=0.04))
    _pyplot().close(figure)


#: Figure styles: ``screen`` (the default look) and ``paper`` (a journal column: serif, small
#: type, thin lines: every figure at 0.8 of its screen size, one panel 5.6 in wide, with 8-point
#: type, so that the layout is the screen's), as matplotlib rcParams.
STYLES: dict[str, dict[str, Any]] = {
    "screen": {},
    "paper": {"font.family": "serif", "font.size": 8, "lines.linewidth": 1.0,
              "axes.linewidth": 0.6, "figure.figsize": (5.6, 4.4), "savefig.dpi": 300},
}


@contextlib.contextmanager
def style(name: str) -> Any:
    """Draw in style ``name`` of :data:`STYLES` inside a ``with`` block.

    Parameters
    ----------
    name : {"screen", "paper"}
        The style.

    Yields
    ------
    None

    Raises
    ------
    IcrGraphError
        If there is no such style.

    Examples
    --------
    >>> import icrgraph
    >>> with style("paper"):
    ...     ax = plot_mechanism(icrgraph.load("fourbar"))
    >>> ax.xaxis.label.get_fontfamily()
    ['serif']
    """
    import matplotlib

    if name not in STYLES:
        from icrgraph.errors import IcrGraphError

        raise IcrGraphError(f"unknown style {name!r}; the styles are: {', '.join(STYLES)}")
    with matplotlib.rc_context(STYLES[name]):
        yield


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
    ax.figure.savefig(buffer, format="svg")
    _pyplot().close(ax.figure)
    return buffer.getvalue()
