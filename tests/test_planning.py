"""Planning the redundancy along a platform path and between two poses.

The planner's output is checked from what it writes, by computations made here:
- the platform-base centres, recomputed from the written joint positions by line meets
  (the paper's equations 2-4: S, R, and the centre without leg 3 the same way);
- the clearance from them, in the robot's unit frame;
- the pose, from the platform's pins; the rate limit, from the written redundant parameter;
- no crossed singularity: the sign of det J (the Jacobian module, not the planner's
  singularity function) and the singularity-free arc of the start.
"""

from __future__ import annotations

import csv
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import PAPER_JOINTS, meet_of_lines

import icrgraph
from icrgraph.analysis._between import plan_between
from icrgraph.analysis._bottleneck import bottleneck_path
from icrgraph.analysis._paths import PlatformPath
from icrgraph.analysis._plan_files import write_plans
from icrgraph.analysis._planning import plan_path
from icrgraph.cli import main
from icrgraph.errors import NoPlanError, PathFileError
from icrgraph.robot._robot import Robot

DOCS_PATH = Path(__file__).resolve().parents[1] / "docs" / "planning-path.yaml"
CLEARANCE = 0.1


@pytest.fixture(scope="module")
def paper():
    return Robot.of(icrgraph.load("baron2018-rpr"))


@pytest.fixture(scope="module")
def docs_path():
    return PlatformPath.read(DOCS_PATH)


@pytest.fixture(scope="module")
def plans(paper, docs_path):
    return {m: plan_path(paper, docs_path, method=m, clearance=CLEARANCE)
            for m in ("fixed", "gradient", "dp")}


def frame_of_file():
    """The robot's unit frame, from the file's joints: centroid and RMS distance."""
    points = np.array(list(PAPER_JOINTS.values()), dtype=float)
    centre = points.mean(axis=0)
    return centre, math.sqrt(((points - centre) ** 2).sum(axis=1).mean())


def projective(centres, frame):
    """The smallest sine between the centres as unit 3-vectors in the unit frame."""
    centre, scale = frame
    units = []
    for x, y in centres:
        v = np.array([(x - centre[0]) / scale, (y - centre[1]) / scale, 1.0])
        units.append(v / np.linalg.norm(v))
    return min(np.linalg.norm(np.cross(a, b)) for a, b in itertools.combinations(units, 2))


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_fixed_redundancy_runs_through_a_singularity(plans):
    fixed = plans["fixed"]
    assert fixed.crossed >= 1
    assert fixed.smallest[0] < 0.01          # about 0 where it crosses
    assert not fixed.meets
    # det J (the Jacobian module) changes sign along it too
    det = np.asarray(fixed.jacobian.determinant)
    assert (np.sign(det[1:]) != np.sign(det[:-1])).any()


def test_planner_output_checked_from_the_written_joints(plans, paper, docs_path, tmp_path):
    dp = plans["dp"]
    assert dp.meets
    written = write_plans([dp], tmp_path / "plan.yaml")
    rows = read_csv(written[1])
    assert len(rows) == len(docs_path)
    frame = frame_of_file()
    size = paper.mechanism.size
    signs = set()
    previous = None
    for k, row in enumerate(rows):
        joints = {name: (float(row[f"{name}.x"]), float(row[f"{name}.y"]))
                  for name in PAPER_JOINTS}
        p = {n: np.array(v) for n, v in joints.items()}
        s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
        q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
        r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])   # without leg 4 (the paper's R)
        t = meet_of_lines(p["P3"], q, p["P2"], p["P7"])   # without leg 3
        clear = projective([s, r, t], frame)
        assert clear >= CLEARANCE, k
        assert clear == pytest.approx(float(row["projective"]), rel=1e-6, abs=1e-9)
        # the pose: the centroid of the platform's pins and the direction P6 -> P7
        x, y, phi = docs_path.poses[k]
        centroid = (p["P6"] + p["P7"]) / 2
        angle = math.atan2(*(p["P7"] - p["P6"])[::-1])
        assert abs(centroid[0] - x) <= 1e-9 * size and abs(centroid[1] - y) <= 1e-9 * size
        assert abs(math.remainder(angle - phi, 2 * math.pi)) <= 1e-9
        # the rate limit (5 degrees per sample by default) and continuity of every joint
        value = float(row["redundant.P3"])
        if previous is not None:
            assert abs(value - previous[0]) <= 5 + 1e-9
            jump = max(np.hypot(*(p[n] - previous[1][n])) for n in p)
            assert jump <= 0.1 * size
        previous = (value, p)
        signs.add(math.copysign(1.0, float(row["det_J"])))
        # the inverse kind: an RPR leg's distance is its length, from the joints written
        legs = [("P1", "P6"), ("P2", "P7"), ("P4", "P6"), ("P5", "P7")]
        nearest = min(np.hypot(*(p[b] - p[a])) for a, b in legs)
        assert float(row["inverse_distance"]) == pytest.approx(nearest, rel=1e-9)
    assert len(signs) == 1                      # det J never changes sign: nothing crossed
    assert dp.summary()["smallest_inverse_distance"] == pytest.approx(
        min(float(row["inverse_distance"]) for row in rows), rel=1e-12)
    # ... and the first configuration is in the singularity-free arc the robot is in
    start, _ = paper.place(docs_path.poses[0])
    arc = paper.arc(start[0])
    first = math.radians(float(rows[0]["redundant.P3"]))
    assert arc.contains(arc.value + math.remainder(first - arc.value, 2 * math.pi))


def test_the_local_methods_are_reported_honestly(plans):
    for plan in plans.values():
        summary = plan.summary()
        assert summary["meets"] == (plan.smallest[0] >= CLEARANCE and plan.crossed == 0
                                    and plan.failed is None)
    assert plans["dp"].smallest[0] > plans["gradient"].smallest[0]


def test_bottleneck_matches_brute_force():
    rng = np.random.default_rng(7)
    for trial in range(40):
        K, n = 4, 5
        window = int(rng.integers(0, 3))
        clearance = rng.random((K, n))
        clearance[rng.random((K, n)) < 0.15] = -np.inf
        sign = np.where(rng.random((K, n)) < 0.8, 1, -1)
        wrap = bool(trial % 2)
        best = -math.inf
        for seq in itertools.product(range(n), repeat=K):
            steps = [abs(a - b) if not wrap else min(abs(a - b), n - abs(a - b))
                     for a, b in itertools.pairwise(seq)]
            if max(steps) > window:
                continue
            if any(sign[k][seq[k]] != sign[k + 1][seq[k + 1]] for k in range(K - 1)):
                continue
            best = max(best, min(clearance[k][seq[k]] for k in range(K)))
        path, value = bottleneck_path(clearance, sign, [window], wrap=[wrap])
        assert value == best
        if math.isfinite(best):
            assert min(clearance[k][path[k][0]] for k in range(K)) == best
            for k in range(K - 1):
                gap = abs(path[k][0] - path[k + 1][0])
                assert (min(gap, n - gap) if wrap else gap) <= window
                assert sign[k][path[k][0]] == sign[k + 1][path[k + 1][0]]
        else:
            assert path == []


def test_dp_is_never_worse_than_the_baseline_on_its_grid(paper, docs_path):
    short = PlatformPath(docs_path.poses[40:80], None, "part")
    dp = plan_path(paper, short, method="dp", grid=90, refine=0)
    fixed = plan_path(paper, short, method="fixed")
    assert dp.smallest[0] >= fixed.smallest[0]


def test_rate_per_second_with_times(paper):
    path = PlatformPath.from_waypoints([[8, 6, 0], [6, 5, 0]], samples=30, duration=3.0)
    plan = plan_path(paper, path, method="dp", rate=math.radians(20), per_second=True,
                     grid=120)
    steps = np.abs(np.diff(plan.redundant[:, 0]))
    assert (steps <= math.radians(20) * 0.1 * (1 + 1e-9)).all()
    with pytest.raises(icrgraph.IcrGraphError, match="times"):
        plan_path(paper, PlatformPath.from_waypoints([[8, 6, 0], [6, 5, 0]], samples=3),
                  rate=1.0, per_second=True)


def run(args):
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def test_cli_plan_writes_csv_yaml_and_summary(tmp_path):
    out = tmp_path / "plan.yaml"
    code, text, err = run(["plan", "baron2018-rpr", str(DOCS_PATH), "--clearance", "0.1",
                           "--method", "dp", "-o", str(out)])
    assert code == 0, err
    assert "dp" in text and "yes" in text
    import yaml

    data = yaml.safe_load(out.read_text())
    summary = data["methods"]["dp"]["summary"]
    assert summary["meets"] and summary["smallest_clearance"] >= 0.1
    assert summary["singularities_crossed"] == 0
    assert len(read_csv(tmp_path / "plan.csv")) == 200


@pytest.mark.parametrize("extra, why", [
    (["--clearance", "0.99"], "clearance"),
    (["--clearance", "0.1", "--method", "fixed"], "does not meet"),
])
def test_cli_no_plan_exits_2_and_writes_nothing(tmp_path, extra, why):
    out = tmp_path / "plan.yaml"
    code, _, err = run(["plan", "baron2018-rpr", str(DOCS_PATH), *extra, "-o", str(out),
                        "--plot", str(tmp_path / "p.png")])
    assert code == 2
    assert why in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_cli_outside_the_workspace_and_no_redundancy(tmp_path):
    # the paper's legs have no range (any length): give them one, so the workspace ends
    ranged = tmp_path / "ranged.yaml"
    ranged.write_text(icrgraph.bundled_path("baron2018-rpr").read_text().replace(
        "actuated: length}", "actuated: length, range: [1, 12]}"))
    far = tmp_path / "far.yaml"
    far.write_text("waypoints: [[8, 6, 0], [30, 6, 0]]\nsamples: 20\n")
    code, _, err = run(["plan", str(ranged), str(far), "-o", str(tmp_path / "o.yaml")])
    assert code == 2 and "workspace" in err and "Traceback" not in err
    code, _, err = run(["plan", "3rpr", str(far), "-o", str(tmp_path / "o.yaml")])
    assert code == 2 and "redundancy" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["far.yaml", "ranged.yaml"]


def test_path_files_are_validated_with_every_problem_located(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("waypoints:\n  - [8, 6, 0]\n  - [8, x, 0]\ninterpolation: spline\n"
                   "samples: 1\nextra: 1\n")
    with pytest.raises(PathFileError) as error:
        PlatformPath.read(bad)
    text = str(error.value)
    assert "4 problems" in text and ":3:" in text and "spline" in text
    csvfile = tmp_path / "bad.csv"
    csvfile.write_text("t,x,y,phi\n0,8,6,0\n0,8,6,nan\n")
    with pytest.raises(PathFileError) as error:
        PlatformPath.read(csvfile)
    assert ":3:" in str(error.value)
    good = tmp_path / "good.csv"
    good.write_text("t,x,y,phi\n0,8,6,0\n1,8.5,6,10\n")
    path = PlatformPath.read(good)
    assert path.times.tolist() == [0.0, 1.0]
    assert path.poses[1, 2] == pytest.approx(math.radians(10))
    back = tmp_path / "back.yaml"
    path.to_yaml(back)
    again = PlatformPath.read(back)
    assert np.allclose(again.poses, path.poses) and np.allclose(again.times, path.times)


def test_a_path_csv_reads_a_bom_and_locates_each_bad_cell_to_its_line_and_column(tmp_path):
    csvfile = tmp_path / "path.csv"
    # a spreadsheet's byte-order mark; a quoted cell over two lines moves the rows after it
    csvfile.write_bytes('\ufeffx,y,phi\n8,6,0\n"8.1",6,abc\n"8,\n2",6,0\n8.3,6,q\n'
                        .encode("utf-8"))
    with pytest.raises(PathFileError) as error:
        PlatformPath.read(csvfile)
    text = str(error.value)
    assert "bad.csv" not in text and ":3:9: phi is 'abc'" in text
    assert ":4:1: x is '8,\\n2'" in text and ":6:7: phi is 'q'" in text
    csvfile.write_bytes("\ufeffx,y,phi\n8,6,0\n8.1,6,5\n".encode("utf-8"))
    assert PlatformPath.read(csvfile).poses[1].tolist() == pytest.approx(
        [8.1, 6, math.radians(5)])


def test_cubic_waypoints_pass_through_every_waypoint():
    points = [[0, 0, 0], [1, 1, 10], [2, 0, 20], [3, 1, 0]]
    path = PlatformPath.from_waypoints(points, interpolation="cubic", samples=301,
                                       times=[0, 1, 2, 3])
    for t, (x, y, phi) in zip([0, 1, 2, 3], points, strict=True):
        k = int(np.argmin(np.abs(path.times - t)))
        assert path.poses[k, :2] == pytest.approx([x, y], abs=1e-12)
        assert path.poses[k, 2] == pytest.approx(math.radians(phi), abs=1e-12)


SLIDING_PIVOT = """\
name: sliding-pivot
title: the paper's robot with its moving base on a slide instead of a pivot
ground: 1
platform: 7
links:
  1: {}
  2: {}
  3: {actuated: length}
  4: {actuated: length}
  5: {actuated: length}
  6: {actuated: length}
  7: {}
joints:
  P1: {type: R, links: [1, 3], at: [0, 2]}
  P2: {type: R, links: [1, 4], at: [16, 2]}
  P3: {type: P, links: [1, 2], at: [9, 1], axis: [1, 0], actuated: true}
  P4: {type: R, links: [2, 5], at: [3.05, 5.36]}
  P5: {type: R, links: [2, 6], at: [14.47, 1.70]}
  P6: {type: R, links: [3, 5, 7], at: [6, 6]}
  P7: {type: R, links: [4, 6, 7], at: [10, 6]}
"""


@pytest.mark.parametrize("name", ["3prrr", "3rrr-redundant", "sliding-pivot"])
def test_other_robots_plan_with_no_change(name, tmp_path):
    if name == "sliding-pivot":
        file = tmp_path / "sliding.yaml"
        file.write_text(SLIDING_PIVOT)
        robot = Robot.of(icrgraph.load(str(file)))
    else:
        robot = Robot.of(icrgraph.load(name))
    pose = robot.positions.platform_pose(robot.initial)
    size = robot.mechanism.size
    path = PlatformPath.from_waypoints([pose, pose + np.array([0.05 * size, 0.03 * size, 0.05])],
                                       samples=12, degrees=False)
    fixed = plan_path(robot, path, method="fixed")
    plan = plan_path(robot, path, method="dp", clearance=0.0)
    # dp ranks by both kinds: never below the baseline by the smaller of the two
    assert plan.meets and plan.combined.min() >= fixed.combined.min() - 1e-12
    if name == "3rrr-redundant":   # the measure alone: never below it by the measure
        forward = plan_path(robot, path, method="dp", clearance=0.0, kinds="forward")
        assert forward.smallest[0] >= fixed.smallest[0] - 1e-12
    assert plan.pose_error < 1e-9
    assert plan.rate_ok and plan.crossed == 0


def test_point_to_point(paper):
    plan = plan_between(paper, (8, 6, 0), (6.5, 5, 0), clearance=0.2, steps=6, width=2,
                        turns=1, redundancy=36, degrees=True)
    assert plan.meets and plan.smallest[0] >= 0.2
    assert np.allclose(plan.path.poses[0], [8, 6, 0])
    assert np.allclose(plan.path.poses[-1], [6.5, 5, 0])
    # the platform is where the path says at every node
    assert plan.pose_error < 1e-9
    with pytest.raises(NoPlanError, match="lattice"):
        plan_between(paper, (8, 6, 0), (6.5, 5, 0), clearance=0.999, steps=4, width=1,
                     turns=0, redundancy=12, degrees=True)


def test_cli_animation_formats(tmp_path):
    import shutil

    code, _, err = run(["plan", "baron2018-rpr", str(DOCS_PATH), "--animate",
                        str(tmp_path / "a.mp4")])
    if shutil.which("ffmpeg") is None:
        assert code == 2 and "ffmpeg" in err and ".gif" in err
    assert not (tmp_path / "a.mp4").exists() or code == 0
    short = tmp_path / "short.yaml"
    short.write_text("waypoints: [[8, 6, 0], [7.8, 5.9, 2]]\nsamples: 4\n")
    code, _, err = run(["plan", "baron2018-rpr", str(short), "--animate",
                        str(tmp_path / "a.gif")])
    assert code == 0, err
    from PIL import Image

    with Image.open(tmp_path / "a.gif") as image:
        assert image.n_frames == 4


def test_cli_plan_json_is_strict_and_files_hold_no_nan(tmp_path):
    import json

    short = tmp_path / "short.yaml"
    short.write_text("waypoints: [[8, 6, 0], [7.8, 5.9, 2]]\nsamples: 5\n")
    out = tmp_path / "p.yaml"
    code, text, err = run(["plan", "baron2018-rpr", str(short), "--method", "all", "--json",
                           "-o", str(out)])
    assert code == 0, err

    def refuse(constant):
        raise AssertionError(f"{constant} in JSON")

    data = json.loads(text, parse_constant=refuse)
    assert set(data["methods"]) == {"fixed", "lambda", "gradient", "dp", "jacobian"}
    assert data["written"] == [str(out), str(tmp_path / "p.csv")]
    body = out.read_text()
    assert ".nan" not in body.lower() and ".inf" not in body.lower()


def test_cli_progress_on_request(tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text("waypoints: [[8, 6, 0], [7.8, 5.9, 2]]\nsamples: 30\n")
    code, _, err = run(["plan", "baron2018-rpr", str(short), "--progress"])
    assert code == 0 and "dp: configurations [" in err and "30/30" in err
    code, _, err = run(["plan", "baron2018-rpr", str(short)])
    assert code == 0 and "[" not in err     # not a terminal, not asked: no bar


def test_cli_rate_refused_in_the_users_units(tmp_path):
    code, _, err = run(["plan", "baron2018-rpr", str(DOCS_PATH), "--rate", "-1"])
    assert code == 2 and "--rate -1" in err and "degrees" in err


# -- the inverse kind kept as well ----------------------------------------------------------
def _leg_lengths(row):
    """The paper's four RPR legs' lengths, from the joints a plan wrote: an RPR leg meets
    its inverse-kinematic singularity only at zero length."""
    p = {name: np.array([float(row[f"{name}.x"]), float(row[f"{name}.y"])])
         for name in PAPER_JOINTS}
    return [float(np.hypot(*(p[b] - p[a])))
            for a, b in (("P1", "P6"), ("P2", "P7"), ("P4", "P6"), ("P5", "P7"))]


def test_an_inverse_clearance_is_kept_from_the_written_joints(paper, docs_path, plans,
                                                               tmp_path):
    # the dp plan of the projective clearance alone shortens a leg of the moving base below
    # 0.2 (it nears the inverse kind); asked to keep 0.2, every written leg is longer
    free = [min(_leg_lengths(row)) for row in read_csv(write_plans(
        [plans["dp"]], tmp_path / "free.yaml")[1])]
    assert min(free) < 0.2
    for method in ("dp", "jacobian"):
        kept = plan_path(paper, docs_path, method=method, clearance=0.005,
                         inverse_clearance=0.2)
        assert kept.meets and kept.inverse_ok and kept.inverse_clearance == 0.2
        rows = read_csv(write_plans([kept], tmp_path / f"{method}.yaml")[1])
        lengths = np.array([min(_leg_lengths(row)) for row in rows])
        assert lengths.min() >= 0.2 - 1e-9
        np.testing.assert_allclose(lengths, kept.inverse, rtol=1e-9)
        assert kept.summary()["inverse_clearance_required"] == 0.2
    # the local methods report it: the fixed redundancy keeps the file's moving base
    fixed = plan_path(paper, docs_path, method="fixed", inverse_clearance=0.5)
    assert fixed.inverse_ok == bool(np.nanmin(fixed.inverse) >= 0.5)
    assert not fixed.meets


def test_an_inverse_clearance_too_large_is_refused_with_the_reason(paper, docs_path, capsys):
    # legs 3 and 4 stand on the fixed base: no redundancy lengthens them, and the path
    # brings one to 0.37
    with pytest.raises(NoPlanError, match="inverse-kinematic"):
        plan_path(paper, docs_path, method="dp", clearance=0.0, inverse_clearance=1.0)
    from icrgraph.cli import main

    assert main(["plan", "baron2018-rpr", "docs/planning-path.yaml",
                 "--inverse-clearance", "-1"]) == 2
    assert "inverse clearance" in capsys.readouterr().err


def test_point_to_point_keeps_an_inverse_clearance():
    robot = Robot(icrgraph.load("3rrr-redundant"))
    pose = robot.positions.platform_pose(robot.initial)
    a, b = pose, pose + np.array([1.0, 0.5, 0.0])
    free = plan_between(robot, a, b, clearance=0.02, steps=6, width=2, turns=1)
    wanted = 0.9 * float(np.nanmin(free.inverse)) + 0.1 * 1.5
    kept = plan_between(robot, a, b, clearance=0.02, steps=6, width=2, turns=1,
                        inverse_clearance=wanted)
    assert kept.meets and (kept.inverse >= wanted).all()
    # the RRR legs' elbows from the lines of their end pins, computed here (the redundant
    # A1 held welds crank 2 to the base: that leg runs B1, D1, C1)
    m = robot.mechanism
    points = kept.evaluation.points
    nearest = np.full(len(points), np.inf)
    for a, b, c in (("B1", "D1", "C1"), ("A2", "B2", "C2"), ("A3", "B3", "C3")):
        pa, pb, pc = (points[:, m.joint_index(n)] for n in (a, b, c))
        d = pc - pa
        gap = np.abs(d[:, 0] * (pb - pa)[:, 1] - d[:, 1] * (pb - pa)[:, 0]) / np.hypot(*d.T)
        nearest = np.minimum(nearest, gap)
    assert nearest.min() >= wanted - 1e-9
    np.testing.assert_allclose(nearest, kept.inverse, rtol=1e-9)


def test_a_plan_that_crosses_twice_between_two_samples_is_said_to_cross():
    """Two samples on one side of the paper robot's singularities at P3 = 161.5 and 218.6 deg,
    the redundancy moving from 150 to 230 deg between them: both samples have the same sign
    of the singularity function and a clearance of 0.03 or more, but the straight move between
    them crosses two singularities. The plan crosses twice and its clearance is 0."""
    from icrgraph.analysis._plans import Plan

    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    sweep = robot.self_motion()
    values = np.degrees(sweep.values) % 360
    picks = [int(np.argmin(np.abs(values - target))) for target in (150.0, 230.0)]
    states = sweep.states[np.array(picks)]
    pose = robot.positions.platform_pose(robot.initial)
    plan = Plan(robot=robot, path=PlatformPath(np.stack([pose, pose])), method="fixed",
                measure="projective", clearance=0.0, states=states,
                rate=np.array([[math.pi]]))
    assert plan.signs[0] == plan.signs[1] != 0          # the samples alone see no crossing
    assert np.all(plan.values > 0.03)
    assert plan.crossed == 2
    assert plan.smallest == (0.0, 0)
    assert not plan.meets
    assert "det J changes sign" in plan.certificate.reason   # the check of det J sees it too


def test_a_plan_that_stops_short_says_failed_not_clearance_zero(tmp_path, capsys):
    from icrgraph.analysis._plans import Plan

    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    pose = robot.positions.platform_pose(robot.initial)
    z = np.stack([robot.initial.z] * 3)
    z[2] = np.nan
    states = icrgraph.kinematics.State(z, np.stack([robot.initial.platform] * 3))
    plan = Plan(robot=robot, path=PlatformPath(np.stack([pose] * 3)), method="gradient",
                measure="projective", clearance=0.0, states=states,
                rate=np.full((2, 1), 0.1), failed=2)
    assert plan.failure == "failed: not assembled at sample 2, and followed no further"
    assert plan.summary()["failure"] == plan.failure and not plan.meets
    from icrgraph.plots import plot_plans

    axes = plot_plans([plan])
    label = next(line.get_label() for ax in np.ravel(axes) for line in ax.get_lines()
                 if line.get_gid() == "clearance-gradient")
    assert "failed: not assembled at sample 2" in label and "min 0" not in label


def _two_sample_plan(robot, states, poses, cls=None):
    from icrgraph.analysis._plans import Plan

    return (cls or Plan)(robot=robot, path=PlatformPath(np.stack(poses)), method="fixed",
                         measure="projective", clearance=0.0, states=states,
                         rate=np.array([[math.pi]]))


def test_the_smallest_clearance_between_samples_is_the_dips_minimum():
    """The paper robot with P3 held at 200 deg and its platform turned from +0.05 to +0.65 rad:
    the clearance dips to 0.24100 about 0.47 of the way, between the configurations checked
    between the samples. The plan's smallest clearance is that minimum, against a dense scan of
    the same move (2001 configurations, each solved by continuation)."""
    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    pose = robot.positions.platform_pose(robot.initial)
    p3 = math.radians(200)
    a, b = pose + np.array([0, 0, 0.05]), pose + np.array([0, 0, 0.65])
    sa = robot.positions.solve([p3], pose=list(a),
                               start=robot.positions.solve([p3], pose=list(pose)))
    sb = robot.positions.solve([p3], pose=list(b), start=sa)
    states = icrgraph.kinematics.State(np.stack([sa.z, sb.z]), np.stack([sa.platform,
                                                                        sb.platform]))
    plan = _two_sample_plan(robot, states, [a, b])
    dense, state = [], sa
    for t in np.linspace(0, 1, 2001):
        state = robot.positions.solve([p3], pose=list(a + t * (b - a)), start=state)
        dense.append(state)
    scanned = robot.evaluate_states(icrgraph.kinematics.State(
        np.stack([s.z for s in dense]), np.stack([s.platform for s in dense])),
        measures=["projective"])
    values = np.asarray(scanned.values["projective"])
    assert 0.2 < values.min() < values[[0, -1]].min() - 0.02   # a dip inside, not at a sample
    assert plan.crossed == 0
    assert plan.smallest[0] == pytest.approx(values.min(), rel=1e-7)
    assert plan.smallest[0] < np.nanmin(plan.between[0]) - 1e-5   # below the three checked


def test_a_crossing_and_its_return_between_checked_configurations_is_found_by_the_search():
    """With one configuration checked between two samples (at P3 = 225 deg, past the paper
    robot's singularities at 161.5 and 218.6 deg), the samples at 150 and 300 deg and it have one
    sign; the search for the clearance's minimum meets the other sign between them: the plan
    crosses twice and its clearance is 0."""
    from dataclasses import dataclass

    from icrgraph.analysis._plans import Plan

    @dataclass(frozen=True)
    class Sparse(Plan):
        BETWEEN = 2

    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    sweep = robot.self_motion()
    values = np.degrees(sweep.values) % 360
    picks = [int(np.argmin(np.abs(values - target))) for target in (150.0, 300.0)]
    pose = robot.positions.platform_pose(robot.initial)
    plan = _two_sample_plan(robot, sweep.states[np.array(picks)], [pose, pose], Sparse)
    assert plan.signs[0] == plan.signs[1] == plan.between[1][0, 0] != 0
    assert plan.dips[1][0] and plan.crossed == 2 and plan.smallest == (0.0, 0)
    assert not plan.certificate.certified   # halving finds the sign change between them too


def _paper_joints_by_hand(x, y, phi, p3_deg, reference):
    """The paper robot's joints ``(N, name) -> (N, 2)`` from its pose and P3, written out: the
    moving base turns P4 and P5 about P3 (from where they are at the angle ``reference[0]``,
    ``reference[1]`` and ``reference[2]``), the platform's pins are 2 either side of its
    centroid along its direction."""
    base = np.array(PAPER_JOINTS["P3"], dtype=float)
    turn = np.radians(p3_deg - reference[0])
    c, s = np.cos(turn), np.sin(turn)
    joints = {"P1": np.broadcast_to(PAPER_JOINTS["P1"], (len(x), 2)),
              "P2": np.broadcast_to(PAPER_JOINTS["P2"], (len(x), 2))}
    for name, at in (("P4", reference[1]), ("P5", reference[2])):
        r = np.asarray(at, dtype=float) - base
        joints[name] = base + np.stack([c * r[0] - s * r[1], s * r[0] + c * r[1]], axis=-1)
    along = 2 * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    centre = np.stack([x, y], axis=-1)
    joints["P6"], joints["P7"] = centre - along, centre + along
    return joints


def _det_by_hand(p):
    """det J of the paper robot from its joints: each leg's unit direction against the
    platform's twist at its centroid and the moving base's turn about P3."""
    centre = (p["P6"] + p["P7"]) / 2
    rows = []
    for a, b, base in (("P1", "P6", False), ("P2", "P7", False), ("P4", "P6", True),
                       ("P5", "P7", True)):
        u = p[b] - p[a]
        u = u / np.linalg.norm(u, axis=-1, keepdims=True)
        r = p[b] - centre
        s = p[a] - np.array(PAPER_JOINTS["P3"], dtype=float)
        turn = u[:, 0] * -r[:, 1] + u[:, 1] * r[:, 0]
        moving = -(u[:, 0] * -s[:, 1] + u[:, 1] * s[:, 0]) if base else np.zeros(len(u))
        rows.append(np.stack([u[:, 0], u[:, 1], turn, moving], axis=-1))
    return np.linalg.det(np.stack(rows, axis=1))


def test_a_certified_plan_keeps_det_j_and_its_legs_at_1000_sub_steps_of_every_interval(
        plans, tmp_path):
    """The dp plan on the docs path is certified between its samples; re-checked from the CSV
    it writes, by the robot's geometry written out here (the straight move of pose and P3
    between samples, 1000 sub-steps each, joints and det J by hand): det J never changes sign
    and no leg's length comes near zero. The fixed plan, which crosses, is not certified."""
    dp = plans["dp"]
    assert dp.certificate.certified and dp.summary()["certified"] is True
    assert not plans["fixed"].certificate.certified
    assert "det J changes sign" in plans["fixed"].certificate.reason
    rows = read_csv(write_plans([dp], tmp_path / "plan.yaml")[1])
    x, y, phi, p3 = (np.array([float(r[c]) for r in rows])
                     for c in ("x", "y", "phi_deg", "redundant.P3"))
    phi = np.radians(phi)
    reference = (p3[0], *([float(rows[0][f"{n}.x"]), float(rows[0][f"{n}.y"])]
                          for n in ("P4", "P5")))
    here = _paper_joints_by_hand(x, y, phi, p3, reference)
    for name in ("P4", "P5", "P6", "P7"):   # the construction is the robot's, at the samples
        written = np.array([[float(r[f"{name}.x"]), float(r[f"{name}.y"])] for r in rows])
        np.testing.assert_allclose(here[name], written, atol=1e-9 * 16)
    t = np.linspace(0, 1, 1001)[:-1]
    k = np.repeat(np.arange(len(rows) - 1), len(t))
    f = np.tile(t, len(rows) - 1)
    turn = np.remainder(phi[k + 1] - phi[k] + math.pi, 2 * math.pi) - math.pi
    joints = _paper_joints_by_hand(x[k] + f * (x[k + 1] - x[k]), y[k] + f * (y[k + 1] - y[k]),
                                   phi[k] + f * turn, p3[k] + f * (p3[k + 1] - p3[k]),
                                   reference)
    det = _det_by_hand(joints)
    assert np.all(np.sign(det) == np.sign(det[0])) and np.abs(det).min() > 0
    legs = [("P1", "P6"), ("P2", "P7"), ("P4", "P6"), ("P5", "P7")]
    shortest = min(np.hypot(*(joints[b] - joints[a]).T).min() for a, b in legs)
    assert shortest > 0.01   # the dp plan keeps its legs at least 0.044 long (docs)
    # the legs' distance reported between samples: what the checks met, the samples included
    between = dp.summary()["smallest_inverse_distance_between"]
    assert shortest <= between + 1e-9 and between <= dp.summary()["smallest_inverse_distance"]
    assert between == pytest.approx(shortest, rel=0.05)


def test_a_leg_through_zero_between_two_clean_samples_is_not_certified():
    """The paper robot with P3 held, its platform moved so that P6 passes over P4 halfway
    between two samples (each about 0.6 from it: leg 5's length is |0.8 + 0.4 t - 1| times
    the move, zero at t = 1/2, by the arithmetic of the move alone). Neither sample is near a
    singularity; the check between them says it is not clear."""
    robot = icrgraph.Robot.of(icrgraph.load("baron2018-rpr"))
    pose = robot.positions.platform_pose(robot.initial)
    p3 = robot.positions.values(robot.initial, robot.redundant)
    move = np.array([3.05 - 6.0, 5.36 - 6.0, 0.0])   # P6 onto P4, the platform turned not
    a = robot.positions.solve(p3, pose=list(pose + 0.8 * move))
    b = robot.positions.solve(p3, pose=list(pose + 1.2 * move), start=a)
    states = icrgraph.kinematics.State(np.stack([a.z, b.z]), np.stack([a.platform, b.platform]))
    plan = _two_sample_plan(robot, states, [pose + 0.8 * move, pose + 1.2 * move])
    assert np.all(plan.values > 0.1) and np.all(plan.inverse > 0.5)   # clean samples
    assert not plan.certificate.certified and not plan.summary()["certified"]
    assert plan.summary()["certificate"].startswith("between samples 0 and 1")
