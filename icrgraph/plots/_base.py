"""What every figure shares: pyplot, sizes and type in the style, labels kept clear, saving."""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import sys
import weakref
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from icrgraph._types import Array

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure



__all__ = ["FIGURE_SUFFIXES", "LINK_COLOURS", "save", "style"]


FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
LINK_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
                "#7f7f7f", "#bcbd22", "#17becf"]


def load_pyplot() -> Any:
    import matplotlib

    if not os.environ.get("DISPLAY") and "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_size(width: float, height: float) -> tuple[float, float]:
    """Size a figure drawn ``width`` by ``height`` inches on screen for the current style.

    A style (such as "paper") that sets a figure size scales every figure by its width over
    icrgraph's one-panel width (7 in), as :func:`font_size` scales the type: the layout stays the
    screen's.
    """
    import matplotlib

    size = matplotlib.rcParams["figure.figsize"]
    if list(size) == list(matplotlib.rcParamsDefault["figure.figsize"]):
        return width, height
    return width * size[0] / 7, height * size[0] / 7


def font_size(points: float) -> float:
    """Scale a font size of ``points`` on screen (10-point type) to the current style's type."""
    import matplotlib

    return points * matplotlib.rcParams["font.size"] / 10


def axes_or_new(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    _, ax = load_pyplot().subplots(figsize=figure_size(7, 5.5))
    return ax


def root_figure(ax: Axes) -> Figure:
    """Return the figure an axes is drawn in (the top one, for an axes in a subfigure)."""
    from matplotlib.figure import Figure

    figure = ax.figure
    while not isinstance(figure, Figure):
        figure = figure.figure
    return figure


def place_label(ax: Axes, text: str, xy: Any, offset: tuple[float, float], **style: Any) -> Any:
    """Write ``text`` at ``offset`` points from ``xy``, with a leader line for when it is moved.

    The line shows where :func:`declutter` places the label far from its point.
    """
    style.setdefault("bbox", {"boxstyle": "square,pad=0.1", "fc": "none", "ec": "none"})
    label = ax.annotate(text, xy, textcoords="offset points", xytext=offset,
                        arrowprops={"arrowstyle": "-", "lw": 0.5, "color": "0.55",
                                    "shrinkA": 0, "shrinkB": 2}, **style)
    if label.arrow_patch is not None:
        label.arrow_patch.set_visible(False)
    return label


def add_legend(ax: Axes) -> None:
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
              fontsize=font_size(7), frameon=False, handlelength=2.2)


def declutter(ax: Axes) -> None:
    """Place the labels and the summary box so that they cover no label, marker or ground.

    The labels are annotations in offset points. In the order drawn, each keeps its offset if it
    is clear of the ones placed before it, else the offset on rings about its point (8
    directions, rings 9 points apart) where what it covers and how far it strays weigh least.
    Drawn lines (links, bars, guides, outlines, arrows) are obstacles as well as labels, markers
    and the ground. A label placed three rings or more from its point shows its leader line. A
    summary box (a text of gid ``"info"``) then takes the corner of the axes where it covers
    least, or, where none is clear, a place below the drawing.
    """
    from matplotlib.text import Annotation

    figure = root_figure(ax)
    infos = [t for t in ax.texts if t.get_gid() == "info"]
    texts = [t for t in ax.texts if isinstance(t, Annotation) and t.get_visible()
             and t.get_text() and t not in infos and t.anncoords == "offset points"]
    if len(texts) < 2 and not infos:
        return
    figure.draw_without_rendering()   # the layout as drawn: the equal aspect applied
    renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]  # (Agg's canvas)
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
        x0, y0 = text.xyann
        base = _HOME.setdefault(text, (float(x0), float(y0)))
        candidates = [(0, base)] + [
            (ring, (base[0] + r * math.cos(a), base[1] + r * math.sin(a)))
            for ring, r in enumerate(np.arange(9.0, 120.0, 9.0), start=1) for a in angles]
        least, where, held, far = math.inf, base, None, 0
        for ring, offset in candidates:
            text.xyann = offset
            box = _text_box(text, renderer).expanded(1.06, 1.12)
            cover = covered(box)
            # each ring out costs 1% of the label's area: a label crosses a little of a
            # marker rather than stray far from it
            cost = cover + 0.01 * ring * box.width * box.height
            if held is None or cost < least:
                least, where, held, far = cost, offset, box, ring
            if cover == 0:   # the nearest clear place: any further out costs more
                break
        text.xyann = where
        place(held)
        if text.arrow_patch is not None:   # far from its point: a line to it
            text.arrow_patch.set_visible(far >= 3)
    corners = [(0.02, 0.02, "left", "bottom"), (0.98, 0.02, "right", "bottom"),
               (0.02, 0.98, "left", "top"), (0.98, 0.98, "right", "top")]
    for info in infos:
        scored = []
        for corner in corners:
            _anchor(info, "axes fraction", corner[:2], *corner[2:])
            box = _text_box(info, renderer).expanded(1.1, 1.25)
            scored.append((covered(box), corners.index(corner), box))
        cost, k, box = min(scored, key=lambda s: s[:2])
        if cost > 0:   # no corner is clear: below the drawing, under its legend
            below = ax.get_legend() or ax.xaxis.label
            _anchor(info, below, (0.5, 0.0), "center", "top", offset=(0, -4))
        else:
            x, y, ha, va = corners[k]
            _anchor(info, "axes fraction", (x, y), ha, va)
            place(box)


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
                trace(np.asarray(polygon, dtype=np.float64), 1.5 * per_point)
    for text in ax.texts:
        arrow = getattr(text, "arrow_patch", None)   # an annotation's
        if text.get_gid() in ("vector-d", "infinite-centre") and arrow is not None:
            for polygon in arrow.get_path().to_polygons(closed_only=False):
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
    >>> save(icrgraph.plots.plot_mechanism(icrgraph.load("fourbar")), target)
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
        declutter(ax)
    fmt = os.path.splitext(str(path))[1].lower().lstrip(".")
    write_with(path, lambda temporary: figure.savefig(temporary, dpi=dpi, format=fmt,
                                                      bbox_inches="tight", pad_inches=0.04))
    load_pyplot().close(figure)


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
    ...     ax = icrgraph.plots.plot_mechanism(icrgraph.load("fourbar"))
    >>> ax.xaxis.label.get_fontfamily()
    ['serif']
    """
    import matplotlib

    if name not in STYLES:
        from icrgraph.errors import IcrGraphError

        raise IcrGraphError(f"unknown style {name!r}; the styles are: {', '.join(STYLES)}")
    with matplotlib.rc_context(STYLES[name]):  # type: ignore[arg-type]  # (keys checked by tests)
        yield


#: Each label's offset as drawn, before :func:`declutter` moved it.
_HOME: weakref.WeakKeyDictionary[Any, tuple[float, float]] = weakref.WeakKeyDictionary()


#: Figure styles: ``screen`` (the default look) and ``paper`` (a journal column: serif, small
#: type, thin lines: every figure at 0.8 of its screen size, one panel 5.6 in wide, with 8-point
#: type, so that the layout is the screen's), as matplotlib rcParams.
STYLES: dict[str, dict[str, Any]] = {
    "screen": {},
    "paper": {"font.family": "serif", "font.size": 8, "lines.linewidth": 1.0,
              "axes.linewidth": 0.6, "figure.figsize": (5.6, 4.4), "savefig.dpi": 300},
}
