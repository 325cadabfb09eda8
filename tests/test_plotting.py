"""Every figure kind, rendered with Agg: a real image, not blank, with what must be drawn."""

from __future__ import annotations

import itertools

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest
from conftest import meet_of_lines

import icrgraph
from icrgraph import plots as plotting
from icrgraph.analysis import _maps as maps
from icrgraph.analysis._avoidance import avoid
from icrgraph.cli import main
from icrgraph.errors import IcrGraphError, MobilityError
from icrgraph.icr._plan import icr_plan

ROBOTS = ["baron2018-rpr", "3rpr", "3rrr", "3prrr"]


def saved(ax, path):
    plotting.save(ax, path)
    image = mpimg.imread(path)
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    assert image[..., :3].std() > 0.02, "the image is blank"
    return image


def _text_box(text, renderer):
    """The box of a text's letters as drawn (an annotation's leader line left out)."""
    from matplotlib.text import Annotation, Text

    if isinstance(text, Annotation):
        text.update_positions(renderer)
    return Text.get_window_extent(text, renderer)


def by_gid(ax, gid):
    return [artist for artist in ax.get_children() if artist.get_gid() == gid]


@pytest.mark.parametrize("name", icrgraph.bundled_names())
def test_every_bundled_mechanism_draws(name, tmp_path):
    m = icrgraph.load(name)
    try:
        icr_plan(m)
        with_centres = True
    except MobilityError:
        with_centres = False
    ax = plotting.plot_mechanism(m, centres=with_centres, kennedy_lines=with_centres)
    joints = by_gid(ax, "joints")[0]
    # pins, in slots too, contact points and cam followers (a point of one link is a cross)
    r_joints = [j for j in m.joints if j.type in ("R", "slot", "rolling", "gear", "cam")]
    assert len(joints.get_xdata()) == len(r_joints)          # one marker per pin
    np.testing.assert_allclose(np.column_stack([joints.get_xdata(), joints.get_ydata()]),
                               [j.at for j in r_joints])
    slides = [a for a in ax.patches if str(a.get_gid()).startswith("slide:")]
    assert len(slides) == sum(j.type == "P" for j in m.joints)
    for j in m.joints:   # a cam's profile about its centre, its roller about the follower
        if j.type == "cam" and j.profile_radius:
            (circle,) = [a for a in ax.patches if a.get_gid() == f"profile:{j.name}"]
            np.testing.assert_allclose(circle.center, m.joint(j.profile).at)
            assert circle.radius == j.profile_radius
        if j.type == "cam" and j.radius:
            (roller,) = [a for a in ax.patches if a.get_gid() == f"roller:{j.name}"]
            np.testing.assert_allclose(roller.center, j.at)
        if j.type == "point":
            assert by_gid(ax, f"point:{j.name}")
    assert by_gid(ax, "ground")
    saved(ax, tmp_path / f"{name}.png")
    # as written: no label lies across a link's bar or a slide's guide, nor on a joint, nor
    # on another label (far centres' labels included)
    assert _labels_on_lines(ax) == []
    assert _overlapping_labels(ax) == []


def _bars(ax, renderer):
    """Every drawn segment (links, bars, guides; not the Kennedy lines), in pixels."""
    out = []
    for line in ax.lines:
        if line.get_linestyle() in ("None", "none", "", " ") or line.get_gid() == "kennedy-line":
            continue
        xy = ax.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
        out += list(itertools.pairwise(xy))
    return out


def _labels_on_lines(ax):
    """The labels whose box a drawn segment, or a joint's centre, passes through."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(ax.figure).get_renderer()
    samples = [np.linspace(a, b, 200) for a, b in _bars(ax, renderer)]
    joints = by_gid(ax, "joints")
    if joints:
        samples.append(ax.transData.transform(
            np.column_stack([joints[0].get_xdata(), joints[0].get_ydata()])))
    points = np.vstack(samples) if samples else np.empty((0, 2))
    hit = []
    for t in ax.texts:
        if getattr(t, "anncoords", None) != "offset points" or t.get_gid() == "info":
            continue
        b = _text_box(t, renderer)
        inside = ((points[:, 0] > b.x0) & (points[:, 0] < b.x1) & (points[:, 1] > b.y0)
                  & (points[:, 1] < b.y1))
        if inside.any():
            hit.append(t.get_text())
    return hit


def test_centres_are_drawn_where_they_are(robot, tmp_path):
    ax = plotting.plot_mechanism(robot, centres=True, without=[4], kennedy_lines=True)
    drawn = by_gid(ax, "centres")[0]
    xy = np.column_stack([drawn.get_xdata(), drawn.get_ydata()])
    # The paper's R and Q, computed here from the joints.
    p = {j.name: np.array(j.at) for j in robot.joints}
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
    for point in (q, r):
        assert np.min(np.linalg.norm(xy - point, axis=1)) < 1e-9
    assert by_gid(ax, "kennedy-line")
    # ICR(3,6) is 66 units away: drawn as an arrow at the border, not squashing the view.
    assert any("3,6 at" in a.get_text() for a in by_gid(ax, "infinite-label"))
    assert ax.get_xlim()[0] > -20
    saved(ax, tmp_path / "centres.png")


def _arrow_of(ax, pair):
    """The arrows of a far centre ``pair``: those whose tail holds the label naming it."""
    tails = [label.xy for label in by_gid(ax, "infinite-label")
             if label.get_text().startswith(pair)]
    return [a for a in by_gid(ax, "infinite-centre")
            if any(np.allclose(a.xyann, tail) for tail in tails)]


def test_centre_at_infinity_is_an_arrow_its_way(tmp_path):
    ax = plotting.plot_mechanism(icrgraph.load("slider-crank"), centres=True)
    arrows = _arrow_of(ax, "1,4")
    assert len(arrows) == 1
    tip, tail = np.array(arrows[0].xy), np.array(arrows[0].xyann)
    direction = (tip - tail) / np.linalg.norm(tip - tail)
    np.testing.assert_allclose(direction, [0, 1], atol=1e-9)   # normal to the slide
    saved(ax, tmp_path / "slider.png")


@pytest.mark.parametrize("without", [[5], [4]])
def test_circle_diagram_of_the_papers_submechanisms(robot, without, tmp_path):
    plan = icr_plan(robot, without=without)
    ax = plotting.plot_circle_diagram(plan)
    joints = sum(s.method == "joint" for s in plan.steps)
    assert len(by_gid(ax, "known")) == joints
    assert len(by_gid(ax, "sought")) == 1
    assert len(by_gid(ax, "derived")) == len(plan.steps) - joints - 1
    assert len(by_gid(ax, "triangle")) == 2
    bodies = by_gid(ax, "bodies")[0]
    assert len(bodies.get_xdata()) == len(plan.chain.bodies)
    saved(ax, tmp_path / "circle.png")


def test_before_and_after(robot, tmp_path):
    result = avoid(robot, lam=3)
    axes = plotting.plot_before_after(result)
    assert len(axes) == 2
    for ax, analysis in zip(axes, (result.before, result.after), strict=True):
        stars = by_gid(ax, "platform-centre")
        assert len(stars) == 3
        drawn = np.array([[s.get_xdata()[0], s.get_ydata()[0]] for s in stars])
        np.testing.assert_allclose(np.sort(drawn, axis=0),
                                   np.sort(analysis.centres[:, :2], axis=0))
        assert by_gid(ax, "vector-d")
        assert any("1/cond(J)" in t.get_text() for t in ax.texts)
    saved(axes, tmp_path / "before-after.png")


def test_map_values_and_colour_bar(robot, tmp_path):
    result = maps.singularity_map(robot, grid=15, measure="distance")
    assert result.values.shape == (15, 15)
    # One grid point against the paper's construction: the platform moved to (x, y), the
    # moving base as in the file; S, R and T from line intersections.
    i, j = 4, 9
    shift = np.array([result.xs[j], result.ys[i]]) - np.array([8.0, 6.0])
    p = {k.name: np.array(k.at) for k in robot.joints}
    p["P6"], p["P7"] = p["P6"] + shift, p["P7"] + shift
    s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
    t = meet_of_lines(p["P3"], q, p["P2"], p["P7"])
    expected = min(np.linalg.norm(s - r), np.linalg.norm(s - t), np.linalg.norm(r - t))
    assert result.values[i, j] == pytest.approx(expected, rel=1e-8)
    ax = plotting.plot_singularity_map(result)
    mesh = next(c for c in ax.collections if hasattr(c, "get_clim") and c.get_array() is not None
                and c.get_array().size == 225)
    low, high = mesh.get_clim()
    assert low == 0 and high == pytest.approx(np.nanpercentile(result.values, 98))
    assert len(ax.figure.axes) == 2      # the map and its colour bar
    saved(ax, tmp_path / "map.png")


def test_map_masks_the_unreachable(tmp_path):
    m = icrgraph.load("3prrr")
    result = maps.singularity_map(m, grid=10)
    assert np.isnan(result.values).any() and np.isfinite(result.values).any()
    saved(plotting.plot_singularity_map(result), tmp_path / "3prrr-map.png")


@pytest.mark.parametrize("name", ROBOTS)
def test_maps_for_every_bundled_robot(name, tmp_path):
    m = icrgraph.load(name)
    fixed = maps.singularity_map(m, grid=8)
    best = maps.singularity_map(m, grid=8, mode="maximize", samples=6)
    both = np.isfinite(fixed.values) & np.isfinite(best.values)
    assert both.any()
    assert (best.values[both] >= fixed.values[both] - 1e-9).all()  # the file's value is a sample
    saved(plotting.plot_singularity_map(best), tmp_path / f"{name}.png")


@pytest.mark.parametrize("name", ROBOTS)
def test_self_motion_for_every_bundled_robot(name, tmp_path):
    m = icrgraph.load(name)
    if not icrgraph.PositionModel(m).redundant:
        with pytest.raises(IcrGraphError, match="no kinematic redundancy"):
            maps.self_motion_curve(m)
        return
    curve = maps.self_motion_curve(m)
    ax = plotting.plot_self_motion(curve)
    line = by_gid(ax, "measure")[0]
    np.testing.assert_allclose(line.get_ydata(), np.where(np.isfinite(curve.measured),
                                                          curve.measured, np.nan))
    twin = next(a for a in ax.figure.axes if a is not ax)
    assert [ln for ln in twin.get_lines() if ln.get_gid() == "rcn"]
    saved(ax, tmp_path / f"{name}-self.png")


def test_self_motion_curve_vanishes_with_the_jacobian(robot):
    curve = maps.self_motion_curve(robot)
    distance, rcn = curve.measured, curve.rcn
    lows = [i for i in range(1, len(distance) - 1)
            if distance[i] < distance[i - 1] and distance[i] < distance[i + 1]
            and distance[i] < 0.1]
    assert len(lows) >= 2
    for i in lows:   # where the centres meet, 1/cond(J) is near its own minimum
        assert rcn[i] < 0.1 * np.nanmax(rcn)


def test_repr_svg(robot):
    text = robot._repr_svg_()
    assert text.lstrip().startswith("<?xml") and "<svg" in text


def test_cli_figures(tmp_path, capsys):
    for args in (["plot"], ["plot", "--icr", "--without", "4"],
                 ["plot", "--circle-diagram", "--without", "5"],
                 ["plot", "--centres"], ["map", "--grid", "10"], ["map", "3rpr", "--grid", "8"],
                 ["self-motion"], ["avoid", "--lambda", "3", "--plot", "PLOT"]):
        path = tmp_path / f"{'-'.join(a.strip('-') for a in args if a != 'PLOT')}.svg"
        args = [str(path) if a == "PLOT" else a for a in args]
        extra = [] if "--plot" in args else ["-o", str(path)]
        assert main([*args, *extra]) == 0, args
        assert path.exists() and path.read_text().lstrip().startswith("<?xml")
    capsys.readouterr()
    plt.close("all")


def test_cli_figure_never_overwrites(tmp_path, capsys):
    path = tmp_path / "keep.png"
    path.write_bytes(b"mine")
    assert main(["plot", "-o", str(path)]) == 2
    assert "exists" in capsys.readouterr().err and path.read_bytes() == b"mine"
    assert main(["plot", "-o", str(tmp_path / "wrong.txt")]) == 2
    assert "must end in .png, .svg, .pdf" in capsys.readouterr().err


def test_map_over_a_sweep_of_orientations_is_the_worst_of_them(robot, tmp_path):
    angles = np.radians([-10.0, 0.0, 15.0])
    sweep = maps.singularity_map(robot, grid=9, orientation=angles)
    each = [maps.singularity_map(robot, grid=9, orientation=a).values for a in angles]
    np.testing.assert_array_equal(sweep.values, np.minimum.reduce(each))
    ax = plotting.plot_singularity_map(sweep)
    assert "worst over platform angles -10 to 15 deg" in ax.get_title()
    assert main(["map", "--grid", "6", "--orientation", "-10:15:3", "-o",
                 str(tmp_path / "negative.png")]) == 0
    saved(ax, tmp_path / "orientations.png")
    assert main(["map", "--grid", "6", "--orientation=-10:15:3", "-o",
                 str(tmp_path / "cli.png")]) == 0
    assert main(["map", "--orientation", "sideways", "-o", str(tmp_path / "x.png")]) == 2


# -- publication quality: checked from the artists -------------------------------------------
def _label_boxes(ax):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    # the figure as saved (save lays it out, places the labels, and closes it)
    renderer = FigureCanvasAgg(ax.figure).get_renderer()
    return [(t.get_text(), _text_box(t, renderer)) for t in ax.texts
            if t.get_visible() and t.get_text()]


def _overlapping_labels(ax):
    """The pairs of texts whose boxes overlap."""
    boxes = _label_boxes(ax)
    return [(a, b) for i, (a, p) in enumerate(boxes) for b, q in boxes[i + 1:]
            if min(min(p.x1, q.x1) - max(p.x0, q.x0), min(p.y1, q.y1) - max(p.y0, q.y0)) > 0]


def test_no_two_labels_overlap_on_the_papers_fig_1(robot, tmp_path):
    ax = plotting.plot_mechanism(robot, centres=True, without=[4], kennedy_lines=True)
    plotting.save(ax, tmp_path / "fig1.png")   # after the layout, as written
    assert len(_label_boxes(ax)) > 20
    assert _overlapping_labels(ax) == []


def test_labels_of_far_centres_alike_are_kept_apart(tmp_path):
    # the slider-crank's ICR(1,3) (far) and ICR(1,4) (at infinity) point the same way: their
    # labels at the arrows' tails overlapped before the placer could move them
    ax = plotting.plot_mechanism(icrgraph.load("slider-crank"), centres=True)
    plotting.save(ax, tmp_path / "far.png")
    names = [t.get_text() for t in by_gid(ax, "infinite-label")]
    assert any(n.startswith("1,3 at (") for n in names) and "1,4 at ∞" in names
    assert _overlapping_labels(ax) == []


def test_the_legend_names_every_marker_and_line_drawn(robot):
    ax = plotting.plot_mechanism(robot, centres=True, without=[4], kennedy_lines=True)
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert names == ["joint", "centre ICR(i,j)", "Kennedy line",
                     "centre at infinity or far (its direction)"]
    ax = plotting.plot_mechanism(icrgraph.load("fourbar"), platform_centres=False)
    assert "driven joint" in [t.get_text() for t in ax.get_legend().get_texts()]
    ax = plotting.plot_mechanism(robot, platform_centres=True)
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "ICR(ground, platform) of a sub-mechanism" in names and "d" in names


def test_driven_joints_are_drawn_apart_from_the_others():
    m = icrgraph.load("3rrr")
    ax = plotting.plot_mechanism(m)
    (ring,) = by_gid(ax, "actuated")
    np.testing.assert_allclose(np.column_stack([ring.get_xdata(), ring.get_ydata()]),
                               [j.at for j in m.joints if j.actuated])


def test_a_centre_at_infinity_points_its_true_way_and_keeps_its_kennedy_line():
    m = icrgraph.load("slider-crank")
    ax = plotting.plot_mechanism(m, centres=True, kennedy_lines=True)
    (arrow,) = _arrow_of(ax, "1,4")
    tip, tail = np.array(arrow.xy), np.array(arrow.xyann)
    drawn = (tip - tail) / np.linalg.norm(tip - tail)
    expected = icrgraph.instant_centres(m, actuators="free")["1", "4"][:2]   # (0, 1)
    angle = np.degrees(np.arccos(np.clip(abs(drawn @ expected), -1, 1)))
    assert angle < 1.0
    # the inverted slider-crank's ICR(1,3) is on the line through ICR(1,4) (the pivot O4)
    # and ICR(3,4), at infinity normal to the slide: drawn whole, through O4 that way
    m = icrgraph.load("inverted-slider-crank")
    ax = plotting.plot_mechanism(m, centres=True, kennedy_lines=True)
    o4 = np.array(m.joint("O4").at)
    way = icrgraph.instant_centres(m, actuators="free")["3", "4"][:2]
    found = []
    for line in by_gid(ax, "kennedy-line"):
        a, b = (np.array(xy, dtype=float) for xy in (line.get_xy1(), line.get_xy2()))
        d = (b - a) / np.linalg.norm(b - a)
        through = abs(d[0] * (o4 - a)[1] - d[1] * (o4 - a)[0]) < 1e-9 * m.size
        found.append(through and np.degrees(np.arccos(min(1.0, abs(d @ way)))) < 1.0)
    assert any(found)


def test_figures_are_cropped_to_what_is_drawn(robot, tmp_path):
    ax = plotting.plot_mechanism(robot, centres=True, without=[4], kennedy_lines=True)
    image = saved(ax, tmp_path / "crop.png")
    white = (image[..., :3] > 0.99).all(axis=-1)
    rows, cols = np.flatnonzero(~white.all(axis=1)), np.flatnonzero(~white.all(axis=0))
    # what is blank at the borders: a few pixels, not a third of the image
    assert rows[0] + (len(white) - 1 - rows[-1]) < 0.05 * len(white)
    assert cols[0] + (white.shape[1] - 1 - cols[-1]) < 0.05 * white.shape[1]


def test_a_label_moved_far_from_its_point_has_a_line_to_it(tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    ax = plotting.plot_mechanism(icrgraph.load("3prrr"), platform_centres=True)
    plotting.save(ax, tmp_path / "crowded.png")
    renderer = FigureCanvasAgg(ax.figure).get_renderer()
    far = near = 0
    for t in ax.texts:
        if t.arrow_patch is None or not t.get_text():   # (the arrow of d is no label)
            continue
        point = ax.transData.transform(t.xy)
        box = _text_box(t, renderer)
        gap = np.hypot(max(box.x0 - point[0], 0, point[0] - box.x1),
                       max(box.y0 - point[1], 0, point[1] - box.y1)) * 72 / ax.figure.dpi
        if t.arrow_patch.get_visible():
            far += 1
            # the path as drawn at this resolution (_text_box updated the positions)
            ends = t.arrow_patch.get_path().vertices[[0, -1]]
            # the line runs from the label's box to (2 points short of) its point
            assert min(np.hypot(*(ends - point).T)) * 72 / ax.figure.dpi < 3
        else:
            near += 1
            assert gap < 30, t.get_text()   # beside its point, within three rings
    assert far >= 1 and near >= 5


@pytest.mark.parametrize("style", ["screen", "paper"])
def test_the_summary_box_covers_no_joint_label_or_ground(robot, style, tmp_path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    with plotting.style(style):
        axes = plotting.plot_before_after(avoid(robot, lam=3))
        plotting.save(axes, tmp_path / "fig3.png")
    for ax in axes:
        renderer = FigureCanvasAgg(ax.figure).get_renderer()
        (info,) = by_gid(ax, "info")
        box = info.get_bbox_patch().get_window_extent(renderer)
        assert "smallest distance" in info.get_text()
        others = [_text_box(t, renderer) for t in ax.texts if t is not info
                  and t.get_text()] + [p.get_window_extent(renderer)
                                       for p in by_gid(ax, "ground")]
        for other in others:
            assert not box.overlaps(other)
        joints = ax.transData.transform(np.column_stack(
            [by_gid(ax, "joints")[0].get_xdata(), by_gid(ax, "joints")[0].get_ydata()]))
        assert not any(box.contains(x, y) for x, y in joints)


def test_the_paper_style_is_the_screen_layout_at_four_fifths(robot):
    result = avoid(robot, lam=3)
    sizes = {}
    for name in ("screen", "paper"):
        with plotting.style(name):
            one = plotting.plot_mechanism(robot, platform_centres=True)
            two = plotting.plot_before_after(result)
            label = next(t for t in one.texts if t.get_text() == "P1")
            sizes[name] = (one.figure.get_size_inches(), two[0].figure.get_size_inches(),
                           label.get_fontsize(), one.get_legend().get_texts()[0].get_fontsize())
    for screen, paper in zip(sizes["screen"], sizes["paper"], strict=True):
        np.testing.assert_allclose(paper, 0.8 * np.asarray(screen))
    np.testing.assert_allclose(sizes["paper"][0], [5.6, 4.4])


def test_the_paper_style_and_the_resolution_are_chosen(tmp_path):
    from PIL import Image

    with plotting.style("paper"):
        ax = plotting.plot_mechanism(icrgraph.load("fourbar"))
        plotting.save(ax, tmp_path / "paper.png", dpi=300)
    assert ax.xaxis.label.get_fontfamily() == ["serif"]
    with Image.open(tmp_path / "paper.png") as image:
        assert abs(image.info["dpi"][0] - 300) < 1
    with pytest.raises(icrgraph.IcrGraphError, match="styles are"), plotting.style("poster"):
        pass


def test_a_map_says_where_its_colour_scale_is_clipped():
    from icrgraph.analysis._maps import singularity_map

    robot = icrgraph.load("baron2018-rpr")
    found = singularity_map(robot, grid=30)
    ax = plotting.plot_singularity_map(found)
    bar = ax.collections[0].colorbar
    top = float(np.nanpercentile(found.values, 98))
    assert bar.extend == "max" and bar.vmax == pytest.approx(top)   # values above it exist
    assert "98th percentile" in bar.ax.get_ylabel()
    assert float(np.nanmax(found.values)) > top
    assert ax.get_legend() is None   # the robot over the map: no legend of its own


def test_every_figure_function_draws_on_the_axes_it_is_given():
    import matplotlib.pyplot as plt

    from icrgraph.analysis._transmission import io_singularities

    m = icrgraph.load("fourbar")
    found = io_singularities(m)
    _, axes = plt.subplots(1, len(found))
    assert list(plotting.plot_toggles(m, found, ax=axes)) == list(axes)
    _, ax = plt.subplots()
    assert plotting.plot_mechanism(m, ax=ax) is ax
    assert plotting.plot_circle_diagram(m, ax=ax) is ax
    plt.close("all")


@pytest.mark.slow
def test_the_self_motion_animates_with_the_platform_held(tmp_path):
    from PIL import Image

    from icrgraph.cli import main

    gif = tmp_path / "self-motion.gif"
    assert main(["self-motion", "baron2018-rpr", "-o", str(tmp_path / "curve.png"),
                 "--animate", str(gif)]) == 0
    with Image.open(gif) as image:
        assert image.n_frames > 30   # a frame per sample, up to 60, inside the ranges
    assert main(["self-motion", "baron2018-rpr", "-o", str(tmp_path / "c2.png"), "--animate",
                 str(tmp_path / "x.avi")]) == 2
    assert not (tmp_path / "c2.png").exists()   # refused before anything is written
