"""The robot model against an independent computation, for robots with 1 to 45 distinct
platform centres: every path (one configuration, a batch, the compiled kernel, the general
path, the pipeline from poses) gives the centres and measures that a velocity analysis
written here gives, and no call writes into its inputs.

The oracle: for each sub-mechanism, the rigid-body velocity constraints (pins shared,
actuators locked: actuated lengths rigid, actuated joints welded) are built here from the
joint positions, their null space taken by SVD, and ICR(ground, platform) read off the
platform's twist. The measures are then computed here from those centres.
"""

from __future__ import annotations

import itertools
from math import comb

import numpy as np
import pytest
from conftest import FIVEBAR as CONFTEST_FIVEBAR
from scipy.spatial import ConvexHull

import icrgraph
from icrgraph.bench import k_rpr
from icrgraph.robot._robot import Robot


def pinned(legs):
    """A platform pinned at C to a crank whose ground pivot O is actuated, with ``legs``
    RPR legs: one leg gives one sub-mechanism (G = 1), two give two (G = 2)."""
    lines = [f"name: pinned-{legs}", "ground: base", "platform: top", "links:", "  base: {}",
             "  crank: {}", "  top: {}"]
    lines += [f"  L{i}: {{actuated: length}}" for i in range(legs)]
    lines += ["joints:", "  O: {type: R, links: [base, crank], at: [0, 0], actuated: true}",
              "  C: {type: R, links: [crank, top], at: [1.5, 2.5]}"]
    for i, (a, b) in enumerate([((6.0, 0.5), (3.2, 3.1)), ((-3.0, 4.0), (2.1, 4.4))][:legs]):
        lines += [f"  A{i}: {{type: R, links: [base, L{i}], at: [{a[0]}, {a[1]}]}}",
                  f"  B{i}: {{type: R, links: [L{i}, top], at: [{b[0]}, {b[1]}]}}"]
    return icrgraph.Mechanism.from_yaml("\n".join(lines) + "\n")


SHARED_BASE = """name: shared-base-4rpr
ground: 1
platform: 6
links: {1: {}, 2: {actuated: length}, 3: {actuated: length}, 4: {actuated: length},
        5: {actuated: length}, 6: {}}
joints:
  A: {type: R, links: [1, 2, 3, 4], at: [0, 0]}
  A4: {type: R, links: [1, 5], at: [9, 1]}
  B1: {type: R, links: [2, 6], at: [3.5, 3.0]}
  B2: {type: R, links: [3, 6], at: [5.5, 2.4]}
  B3: {type: R, links: [4, 6], at: [5.0, 4.6]}
  B4: {type: R, links: [5, 6], at: [4.2, 5.2]}
"""

# The 3-PRRR with the third leg's slider taken out: two redundant freedoms.
TWO_REDUNDANT = icrgraph.load("3prrr").to_yaml().replace(
    "  4: {label: slider}\n", "").replace(
    "  S3: {type: P, links: [1, 4], at: [3, 5.196152422706632], axis: [-0.5, "
    "-0.8660254037844386], actuated: true, range: [-10, 0]}\n", "").replace(
    "R3: {type: R, links: [4, 7]", "R3: {type: R, links: [1, 7]").replace(
    "name: 3prrr", "name: 2prrr-rrr")


def robots():
    return {
        "pinned-1": pinned(1), "pinned-2": pinned(2),
        "baron2018-rpr": icrgraph.load("baron2018-rpr"),
        "shared-base-4rpr": icrgraph.Mechanism.from_yaml(SHARED_BASE),
        "4rpr": icrgraph.load("4rpr"), "5rpr": k_rpr(5), "6rpr": k_rpr(6),
        "3prrr": icrgraph.load("3prrr"),
        "2prrr-rrr": icrgraph.Mechanism.from_yaml(TWO_REDUNDANT),
    }


ROBOTS = robots()
GROUPS = {"pinned-1": 1, "pinned-2": 2, "baron2018-rpr": 3, "shared-base-4rpr": 4,
          "4rpr": 6, "5rpr": 10, "6rpr": 15, "3prrr": 3, "2prrr-rrr": 3}


# -- the oracle ---------------------------------------------------------------------------------

def oracle_centre(m, removed, points, axes):
    """ICR(ground, platform) of ``m`` without ``removed``, actuators locked, at ``points``,
    as a homogeneous 3-vector, by velocity analysis written here."""
    active = [link.name for link in m.links if link.name not in removed]
    parent = {name: name for name in active}

    def root(name):
        while parent[name] != name:
            name = parent[name]
        return name

    for joint in m.joints:          # a locked actuated joint welds its links
        members = [n for n in joint.links if n in parent]
        if joint.actuated and len(members) == 2:
            parent[root(members[1])] = root(members[0])
    bodies = sorted({root(n) for n in active}, key=lambda n: n != root(m.ground))
    index = {b: i for i, b in enumerate(bodies)}
    rows = []
    for j, joint in enumerate(m.joints):
        touched = list(dict.fromkeys(index[root(n)] for n in joint.links if n in parent))
        x, y = points[j]
        for other in touched[1:]:
            a, b = touched[0], other
            if joint.type == "R":   # the pin's velocity is the same in both bodies
                equations = [(-y, 1.0, 0.0), (x, 0.0, 1.0)]   # v(p) = v0 + w x p
            else:                   # a free slide: same angle, no velocity across the slide
                n = np.array([-axes[j][1], axes[j][0]])
                equations = [(1.0, 0.0, 0.0), (n[0] * -y + n[1] * x, n[0], n[1])]
            for coefficients in equations:
                row = np.zeros(3 * len(bodies))
                row[3 * b: 3 * b + 3] = coefficients
                row[3 * a: 3 * a + 3] = -np.array(coefficients)
                rows.append(row)
    matrix = np.array(rows)[:, 3:]          # the ground does not move
    vh = np.linalg.svd(matrix)[2]
    twist = np.concatenate([[0, 0, 0], vh[-1]])
    w, vx, vy = twist[3 * index[root(m.platform)]: 3 * index[root(m.platform)] + 3]
    return np.array([-vy, vx, w])


def frame_of(m):
    centre = m.points.mean(axis=0)
    return centre, np.sqrt(((m.points - centre) ** 2).sum(-1).mean())


def local(h, m):
    centre, scale = frame_of(m)
    out = np.array([(h[0] - centre[0] * h[2]) / scale, (h[1] - centre[1] * h[2]) / scale,
                    h[2]])
    return out / np.linalg.norm(out)


def oracle(m, points, axes):
    """The distinct centres (one per group of coinciding sub-mechanisms) and every measure,
    computed here."""
    subs = icrgraph.submechanisms(m)
    units = [local(oracle_centre(m, s.removed, points, axes), m) for s in subs]
    distinct = []
    for u in units:
        if all(np.linalg.norm(np.cross(u, v)) > 1e-7 for v in distinct):
            distinct.append(u)
    _, scale = frame_of(m)
    pairs = list(itertools.combinations(range(len(distinct)), 2))
    sines = [np.linalg.norm(np.cross(distinct[i], distinct[j])) for i, j in pairs]
    xy = [u[:2] / u[2] * scale for u in distinct]
    gaps = [np.linalg.norm(xy[i] - xy[j]) for i, j in pairs]
    out = {"groups": len(distinct), "units": distinct}
    if pairs:
        out.update(distance=min(gaps), spread=max(gaps), projective=min(sines),
                   projective_spread=max(sines))
        out["content"] = gaps[0] if len(xy) == 2 else ConvexHull(np.array(xy)).volume
    return out


def configurations(robot, count, seed):
    """Assembled configurations of ``robot`` near its file's: platform poses and redundant
    parameters at random, placed by the position model. (A robot whose platform has fewer
    than three freedoms cannot take any pose: None.)"""
    if robot.structure.task_freedom < 3:
        return None
    rng = np.random.default_rng(seed)
    positions = robot.positions
    pose = positions.platform_pose(robot.initial)
    size = robot.mechanism.size
    poses = pose + rng.uniform(-1, 1, (count, 3)) * [0.05 * size, 0.05 * size, 0.1]
    current = positions.values(robot.initial, robot.redundant)
    redundant = current + rng.uniform(-0.2, 0.2, (count, len(current)))
    result = robot.evaluate(poses, redundant if len(current) else None)
    assert result.valid.mean() > 0.5
    return result


# -- tests ---------------------------------------------------------------------------------------

def test_the_robots_have_the_centres_counted_here():
    assert {name: Robot(m).groups for name, m in ROBOTS.items()} == GROUPS
    for k in (4, 5, 6):   # a k-RPR keeps two legs in each sub-mechanism: C(k, 2) of them
        assert len(icrgraph.submechanisms(ROBOTS[f"{k}rpr" if k > 4 else "4rpr"])) == comb(k, 2)
    robot = Robot(ROBOTS["2prrr-rrr"])
    assert robot.kinematic_redundancy == 2 and len(robot.redundant) == 2


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow)
                                  if n in ("5rpr", "6rpr") else n for n in sorted(ROBOTS)])
def test_every_path_equals_the_oracle(name):   # (the largest two in the slow tier)
    m = ROBOTS[name]
    robot = Robot(m)
    result = configurations(robot, 24, seed=len(name))
    if result is None:   # any joint positions are a configuration of the same topology
        rng = np.random.default_rng(len(name))
        points = m.points + rng.uniform(-1, 1, (24, *m.points.shape)) * 0.05 * m.size
        axes = np.broadcast_to(m.axes, points.shape).copy()
        rows = np.arange(24)
    else:
        rows = np.flatnonzero(result.valid)
        points, axes = result.points[rows], result.axes[rows]
    points.flags.writeable = False
    axes.flags.writeable = False
    kept = points.copy(), axes.copy()
    batch = robot.measure(points, axes)
    kernel = robot.trace(points, axes)[0] if robot.trace is not None else None
    general = robot.singularity.distinct(points, axes)
    for k, row in enumerate(rows):
        expected = oracle(m, points[k], axes[k])
        assert expected["groups"] == robot.groups
        one = robot.measure(points[k], axes[k])
        paths = {"one": one.centres, "batch": batch.centres[k], "general": general[k]}
        if result is not None:
            paths["pipeline"] = result.centres[row]
        if kernel is not None:
            paths["kernel"] = robot.frame.to_world(kernel[k:k + 1])[0]
        for path, centres in paths.items():
            units = [local(h, m) for h in centres]
            for u in units:   # every centre is one of the oracle's, and the other way round
                assert min(np.linalg.norm(np.cross(u, v)) for v in expected["units"]) < 1e-8, \
                    (path, k)
            for v in expected["units"]:
                assert min(np.linalg.norm(np.cross(u, v)) for u in units) < 1e-8, (path, k)
        for measure in ("distance", "spread", "content", "projective", "projective_spread"):
            if robot.groups < 2:
                assert np.isnan(one[measure])
                assert "distinct platform centre" in one.undefined(measure)
                continue
            value = expected[measure]
            got_all = [one[measure], batch[measure][k]]
            if result is not None:
                got_all.append(result[measure][row])
            for got in got_all:
                assert got == pytest.approx(value, rel=1e-7, abs=1e-9 * m.size), (measure, k)
    np.testing.assert_array_equal(points, kept[0])
    np.testing.assert_array_equal(axes, kept[1])


def test_a_single_configuration_of_a_six_centre_robot():
    # The 4-RPR at its file's configuration: one configuration, six centres.
    m = icrgraph.load("4rpr")
    robot = Robot(m)
    points = np.array(m.points)
    points.flags.writeable = False
    one = robot.measure(points)
    expected = oracle(m, m.points, m.axes)
    assert one.centres.shape == (6, 3) and expected["groups"] == 6
    for measure in ("distance", "spread", "content", "projective", "projective_spread"):
        assert one[measure] == pytest.approx(expected[measure], rel=1e-9)
    # and against the sub-mechanism's own centres, as `icrgraph icr --without` gives them
    for sub in icrgraph.submechanisms(m):
        alone = icrgraph.instant_centres(m, without=sub.removed).xy(m.ground, m.platform)
        assert np.min(np.linalg.norm(one.centres[:, :2] - alone, axis=1)) < 1e-9 * m.size


def test_forty_five_centres():
    m = k_rpr(10)
    robot = Robot(m)
    assert robot.groups == comb(10, 2) == 45
    rng = np.random.default_rng(3)
    points = m.points + rng.normal(scale=0.01 * m.size, size=(6, *m.points.shape))
    batch = robot.measure(points)
    for k in range(len(points)):
        expected = oracle(m, points[k], m.axes)
        for measure in ("distance", "spread", "content", "projective"):
            assert batch[measure][k] == pytest.approx(expected[measure], rel=1e-7)


def test_the_pipeline_never_writes_into_its_inputs():
    robot = Robot.of(icrgraph.load("baron2018-rpr"))
    poses = np.array([[8.0, 6.0, 0.0], [8.2, 6.1, 0.05]])
    redundant = np.radians([[140.0], [150.0]])
    for array in (poses, redundant):
        array.flags.writeable = False
    result = robot.evaluate(poses, redundant)
    assert result.valid.all()
    again = robot.evaluate(np.array(poses), np.array(redundant))
    np.testing.assert_array_equal(result["distance"], again["distance"])


def test_invalid_rows_are_masked_with_a_reason_not_a_crash():
    m = icrgraph.load("4rpr")
    robot = Robot(m)
    pose = robot.positions.platform_pose(robot.initial)
    poses = np.array([pose, pose + np.array([0.3, 0.1, 0.0]), [np.nan, 0, 0],
                      pose + np.array([30.0, 0, 0])])
    result = robot.evaluate(poses)
    assert result.valid.tolist() == [True, True, False, False]
    assert "not finite" in result.reason(2)
    assert "outside its range" in result.reason(3) or "cannot be placed" in result.reason(3)
    assert np.isnan(result["distance"][2:]).all()
    assert "not finite" in result.undefined("distance", 2)


def test_measures_use_the_robots_frame_whatever_the_configuration():
    # The projective measure of one configuration does not depend on the batch it is in, nor
    # on the configuration the robot was built from: it is in the frame of the robot's file.
    m = icrgraph.load("3rpr")
    robot = Robot(m)
    result = configurations(robot, 8, seed=2)
    rows = np.flatnonzero(result.valid)
    for k in rows:
        expected = oracle(m, result.points[k], result.axes[k])
        assert result["projective"][k] == pytest.approx(expected["projective"], rel=1e-9)
        alone = robot.measure(result.points[k])
        assert alone["projective"] == pytest.approx(expected["projective"], rel=1e-9)


# -- an actuation-redundant robot ---------------------------------------------------------------

def test_the_4rpr_is_actuation_redundant_and_singular_where_its_legs_meet():
    m = icrgraph.load("4rpr")
    robot = Robot(m)
    assert (robot.kinematic_redundancy, robot.actuation_redundancy) == (0, 1)
    assert not robot.redundant and not robot.structure.warnings
    # Built to be singular: every leg line through one point X (the platform pins moved
    # along the lines from the base pins to X).
    x = np.array([5.2, 4.1])
    points = m.points.copy()
    for i, t in zip(range(1, 5), (0.45, 0.55, 0.5, 0.6), strict=True):
        a = m.points[m.joint_index(f"A{i}")]
        points[m.joint_index(f"B{i}")] = a + t * (x - a)
    singular = m.with_configuration(points)
    measured = robot.measure(points)
    for name in ("distance", "spread", "projective", "projective_spread"):
        assert measured[name] < 1e-9 * max(1.0, m.size), name
    np.testing.assert_allclose(measured.centres[:, :2], np.repeat(x[None], 6, axis=0),
                               atol=1e-9 * m.size)
    indices = icrgraph.jacobian_indices(singular)
    assert float(indices.reciprocal_condition) < 1e-9 and float(indices.volume) < 1e-9
    # The locked robot moves there (about X): the formula's -1 disagrees with the rank.
    t = icrgraph.topology(singular)
    assert t.mobility_locked == -1 and t.instantaneous_locked == 1
    assert any("formula gives -1" in w for w in t.warnings)
    # A little away from it, the spread grows with the distance of one leg from X.
    spreads = []
    for shift in (1e-3, 1e-2, 1e-1):
        moved = points.copy()
        moved[m.joint_index("B4")] += [shift, 0.0]
        spreads.append(robot.measure(moved)["spread"])
    assert 0 < spreads[0] < spreads[1] < spreads[2]


def test_three_legs_of_the_4rpr_meeting_are_not_its_singularity():
    # Three leg lines concurrent: the smallest projective distance vanishes (two leg-pair
    # centres meet), but the robot is not singular, and the spread says so.
    m = icrgraph.load("4rpr")
    x = np.array([5.2, 4.1])
    points = m.points.copy()
    for i, t in zip(range(1, 4), (0.45, 0.55, 0.5), strict=True):
        a = m.points[m.joint_index(f"A{i}")]
        points[m.joint_index(f"B{i}")] = a + t * (x - a)
    measured = Robot(m).measure(points)
    assert measured["projective"] < 1e-9 and measured["projective_spread"] > 0.1
    assert float(icrgraph.jacobian_indices(m.with_configuration(points)).volume) > 1e-3


# -- one frame before and after, and across design variants ----------------------------------------

def test_measures_after_avoid_are_in_the_robots_frame(robot):
    result = icrgraph.avoid(robot, maximize="projective")
    after = result.after
    expected = oracle(robot, after.evaluation.points[0], after.evaluation.axes[0])
    assert after.value("projective") == pytest.approx(expected["projective"], rel=1e-9)
    assert after.value("distance") == pytest.approx(expected["distance"], rel=1e-9)
    before = oracle(robot, robot.points, robot.axes)
    assert result.before.value("projective") == pytest.approx(before["projective"], rel=1e-9)
    assert after.robot is result.before.robot     # one robot, one frame


def test_every_sub_mechanism_centre_agrees_with_icr_without():
    # analyze against `icrgraph icr --without` for every sub-mechanism of every bundled
    # robot, at configurations away from the file's.
    for name in ("baron2018-rpr", "3rpr", "3rrr", "3prrr", "4rpr"):
        m = icrgraph.load(name)
        robot = Robot.of(m)
        result = configurations(robot, 6, seed=11)
        for k in np.flatnonzero(result.valid):
            analysis = icrgraph.analyze(robot, state=result.state(k))
            config = analysis.mechanism
            for s, sub in enumerate(robot.singularity.submechanisms):
                group = next(g for g, members in enumerate(robot.singularity.groups)
                             if s in members)
                alone = icrgraph.instant_centres(config, without=sub.removed)[
                    m.ground, m.platform]
                a, b = local(alone, m), local(analysis.centres[group], m)
                assert np.linalg.norm(np.cross(a, b)) < 1e-9, (name, sub.removed)


def test_a_map_of_the_4rpr_against_the_oracle():
    from icrgraph.analysis._maps import singularity_map

    m = icrgraph.load("4rpr")
    result = singularity_map(m, grid=7, measure="spread")
    reached = np.argwhere(np.isfinite(result.values))
    assert len(reached) > 10
    pose = Robot.of(m).positions.platform_pose(Robot.of(m).initial)
    tips = [m.joint_index(f"B{i}") for i in range(1, 5)]
    for i, j in reached[::3]:
        points = m.points.copy()    # the platform translated to the grid point
        points[tips] += np.array([result.xs[j], result.ys[i]]) - pose[:2]
        assert result.values[i, j] == pytest.approx(oracle(m, points, m.axes)["spread"],
                                                    rel=1e-8)


FIVEBAR = CONFTEST_FIVEBAR.replace("ground: 1\n", "ground: 1\nplatform: 4\n")


def test_a_fivebar_with_one_crank_locked_needs_no_edited_file(capsys):
    from icrgraph.cli import main

    m = icrgraph.Mechanism.from_yaml(FIVEBAR)
    centres = icrgraph.instant_centres(m, actuators=["A1"])   # A1 locked, A2 free
    assert centres.chain.grubler == 1 and centres.chain.actuators == "A1 locked, A2 free"
    # The oracle locks the actuated joints of a file: write one where only A1 is actuated.
    only_a1 = icrgraph.Mechanism.from_yaml(FIVEBAR.replace(
        "at: [4, 0], actuated: true", "at: [4, 0]"))
    expected = local(oracle_centre(only_a1, (), m.points, m.axes), m)
    assert np.linalg.norm(np.cross(local(centres["1", "4"], m), expected)) < 1e-12
    path = "fivebar.yaml"
    import pathlib
    import tempfile
    folder = pathlib.Path(tempfile.mkdtemp())
    (folder / path).write_text(FIVEBAR)
    assert main(["icr", str(folder / path), "--free", "A2"]) == 0
    assert "A1 locked, A2 free" in capsys.readouterr().out


def test_drawn_platform_centres_are_the_sub_mechanisms_centres():
    from icrgraph import plots as plotting

    m = icrgraph.load("4rpr")
    ax = plotting.plot_mechanism(m, platform_centres=True)
    stars = [a for a in ax.get_children() if a.get_gid() == "platform-centre"]
    drawn = np.array([[s.get_xdata()[0], s.get_ydata()[0]] for s in stars])
    assert len(drawn) == 6
    for sub in icrgraph.submechanisms(m):
        alone = icrgraph.instant_centres(m, without=sub.removed).xy(m.ground, m.platform)
        assert np.min(np.linalg.norm(drawn - alone, axis=1)) < 1e-9 * m.size
    import matplotlib.pyplot as plt
    plt.close("all")


def test_a_sweep_of_the_4rpr_against_the_oracle(tmp_path):
    from icrgraph.analysis._sweep import SweepSpec, run_sweep

    m = icrgraph.load("4rpr")
    spec = SweepSpec.from_dict({"mechanism": "4rpr", "measure": "spread", "chunk": 4,
                                "poses": {"x": [4.8, 5.125, 5.6], "y": [3.6, 4.0],
                                          "angle": [-10, -6.340192]}})
    values = run_sweep(spec, tmp_path / "run", progress=False)
    tips = [m.joint_index(f"B{i}") for i in range(1, 5)]
    centre = m.points[tips].mean(axis=0)
    direction = m.points[tips[1]] - m.points[tips[0]]
    file_angle = np.degrees(np.arctan2(direction[1], direction[0]))
    for index, (x, y, angle) in enumerate(itertools.product(*spec.poses.values())):
        turn = np.radians(angle - file_angle)
        rotation = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
        points = m.points.copy()
        points[tips] = (m.points[tips] - centre) @ rotation.T + [x, y]
        assert values[0, index, 0] == pytest.approx(oracle(m, points, m.axes)["spread"],
                                                    rel=1e-8)


def test_every_public_name_resolves():
    """icrgraph's lazy exports: each name in __all__ is found in the module it names."""
    for name in icrgraph.__all__:
        assert getattr(icrgraph, name) is not None, name


# -- how fast the centres move along the self-motion ------------------------------------------
def _paper_turned(p, angle):
    """The paper's self-motion by hand: the moving base (P4, P5) turned about P3."""
    c, s = np.cos(angle), np.sin(angle)
    out = dict(p)
    for name in ("P4", "P5"):
        x, y = p[name] - p["P3"]
        out[name] = p["P3"] + np.array([c * x - s * y, s * x + c * y])
    return out


def test_centre_speeds_are_the_papers_centres_rates_along_its_self_motion(robot):
    from conftest import paper_s_q_r

    r = Robot.of(robot)
    speeds = r.centre_speeds()
    centres = r.measure(robot.points).centres[:, :2]
    p = {j.name: np.array(j.at, dtype=float) for j in robot.joints}
    s, _, centre_r = paper_s_q_r(p)
    h = 1e-5   # radians of the base's turn, P3's redundant parameter
    rate = np.linalg.norm(paper_s_q_r(_paper_turned(p, h))[2]
                          - paper_s_q_r(_paper_turned(p, -h))[2]) / (2 * h)
    at_s = np.flatnonzero(np.linalg.norm(centres - s, axis=1) < 1e-9 * robot.size)
    at_r = np.flatnonzero(np.linalg.norm(centres - centre_r, axis=1) < 1e-9 * robot.size)
    assert len(at_s) == len(at_r) == 1
    assert speeds[at_s[0]] < 1e-6 * robot.size        # S: legs 3 and 4 do not move
    np.testing.assert_allclose(speeds[at_r[0]], rate, rtol=1e-6)
    assert rate > 1.0                                   # R moves: the check is not 0 = 0


def test_a_centre_at_infinity_moves_infinitely_fast(robot):
    # P2 moved so that leg 4 (P2-P7) is parallel to leg 3 (P1-P6), exactly: S at infinity
    points = np.array(robot.points, dtype=float)
    at = {j.name: k for k, j in enumerate(robot.joints)}
    points[at["P2"]] = points[at["P7"]] - 0.5 * (points[at["P6"]] - points[at["P1"]])
    r = Robot.of(robot.with_configuration(points))
    infinite = r.measure(r.mechanism.points).centres[:, 2] == 0
    assert infinite.sum() == 1                          # S, and only S
    speeds = r.centre_speeds()
    assert np.isinf(speeds[infinite]).all()
    assert np.isfinite(speeds[~infinite]).all() and (speeds[~infinite] > 0).all()


@pytest.mark.parametrize("shape", [(6, 6), (4, 7), (7, 4)])
def test_the_newton_step_is_the_pseudo_inverses(shape):
    """Square, more unknowns, more equations; generic, ill-conditioned and rank-deficient
    matrices in one batch: the step is numpy's -pinv(J) r (the normal equations' shortcut
    must hand the rows it would get wrong to the SVD)."""
    from icrgraph.kinematics._state import newton_step

    rng = np.random.default_rng(4)
    k, n = shape
    jac = rng.normal(size=(40, k, n))
    residual = rng.normal(size=(40, k))
    u, _, vt = np.linalg.svd(jac[:10], full_matrices=False)
    sigma = np.ones((10, min(k, n)))
    sigma[:, -1] = np.logspace(-3, -12, 10)          # condition numbers 1e3 to 1e12
    jac[:10] = u @ (sigma[..., None] * vt)
    jac[10, :, 0] = 0.0                               # a column of zeros
    if k > 1:
        jac[11, 1] = jac[11, 0]                       # two equal rows
    expected = -(np.linalg.pinv(jac) @ residual[..., None])[..., 0]
    found = newton_step(jac, residual)
    scale = np.linalg.norm(expected, axis=1, keepdims=True)
    assert (np.abs(found - expected) <= 1e-6 * scale + 1e-12).all()
