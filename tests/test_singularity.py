"""Singularity measures and the Jacobian at configurations built to be singular, the
self-motion, reconfiguration of another redundant robot, and bad requests."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import meet_of_lines, paper_s_q_r, six
from scipy.optimize import brentq

import icrgraph
from icrgraph.analysis._analysis import analyze
from icrgraph.analysis._avoidance import avoid
from icrgraph.cli import main
from icrgraph.errors import UnreachableError
from icrgraph.kinematics._jacobian import jacobian_indices, velocity_jacobian
from icrgraph.kinematics._positions import PositionModel
from icrgraph.kinematics._state import State
from icrgraph.robot._robot import Robot


def pin_distances(m, points):
    out = []
    for link in m.links:
        if link.actuated:
            continue
        pins = [m.joint_index(j.name) for j in m.pins_of(link.name)]
        out += [np.linalg.norm(points[a] - points[b]) for a, b in itertools.combinations(pins, 2)]
    return np.array(out)


@pytest.mark.parametrize("name", ["baron2018-rpr", "3prrr"])
def test_self_motion_keeps_platform_and_rigid_links(name):
    m = icrgraph.load(name)
    model = PositionModel(m)
    start = model.values(model.initial, model.redundant)
    rng = np.random.default_rng(1)
    pins = [m.joint_index(j.name) for j in m.pins_of(m.platform)]
    reference = pin_distances(m, m.points)
    for _ in range(5):
        scale = np.array([0.3 if p.angular else 0.05 * m.size for p in model.redundant])
        target = start + rng.uniform(-1, 1, len(start)) * scale
        state = model.solve(target, start=model.initial)
        points = model.points(state)
        np.testing.assert_allclose(points[pins], m.points[pins], atol=1e-9 * m.size)
        np.testing.assert_allclose(pin_distances(m, points), reference, atol=1e-9 * m.size)
        np.testing.assert_allclose(model.values(state, model.redundant), target,
                                   atol=1e-9 * m.size)


def test_inverse_kinematics_moves_the_platform_and_reports_the_unreachable():
    m = icrgraph.load("3prrr")
    model = PositionModel(m)
    pose = model.platform_pose(model.initial) + np.array([0.3, -0.2, 0.1])
    state = model.solve(model.values(model.initial, model.redundant), pose=pose)
    np.testing.assert_allclose(model.platform_pose(state), pose, atol=1e-9 * m.size)
    np.testing.assert_allclose(pin_distances(m, model.points(state)), pin_distances(m, m.points),
                               atol=1e-9 * m.size)
    far = model.platform_pose(model.initial) + np.array([40.0, 0.0, 0.0])
    with pytest.raises(UnreachableError, match="cannot be assembled"):
        model.solve(model.values(model.initial, model.redundant), pose=far)


# -- constructed singular configurations -------------------------------------------------------

def turned(robot, angle):
    points = robot.points.copy()
    c, s = math.cos(angle), math.sin(angle)
    p3 = points[robot.joint_index("P3")]
    for name in ("P4", "P5"):
        j = robot.joint_index(name)
        points[j] = p3 + np.array([[c, -s], [s, c]]) @ (points[j] - p3)
    return points


def collinearity(robot, angle):
    """Cross product of Q - P3 and S - P3, from the paper's construction."""
    q = {n: turned(robot, angle)[robot.joint_index(n)] for n in robot.joint_names}
    s = meet_of_lines(q["P1"], q["P6"], q["P2"], q["P7"])
    big_q = meet_of_lines(q["P4"], q["P6"], q["P5"], q["P7"])
    u, v = big_q - q["P3"], s - q["P3"]
    return (u[0] * v[1] - u[1] * v[0]) / np.linalg.norm(u)


def test_paper_robot_singular_where_s_q_and_p3_are_collinear(robot):
    angles = np.radians(np.arange(-180, 181, 2.0))
    values = [collinearity(robot, a) for a in angles]
    singular = []
    for a, b, fa, fb in zip(angles, angles[1:], values, values[1:], strict=False):
        if np.sign(fa) != np.sign(fb):
            root = brentq(lambda t: collinearity(robot, t), a, b, xtol=1e-15)
            if abs(collinearity(robot, root)) < 1e-9:    # not a pole of Q
                singular.append(root)
    assert singular
    model = Robot.of(robot)
    redundant = PositionModel(robot).redundant
    regular = jacobian_indices(robot, redundant=redundant)
    assert model.measure(robot.points)["distance"] > 1.0
    assert abs(float(regular.determinant)) > 1.0
    for angle in singular:
        points = turned(robot, angle)
        measures = model.measure(points)
        assert measures["distance"] < 1e-6 * robot.size
        assert measures["spread"] < 1e-6 * robot.size     # all three centres coincide
        assert measures["projective_spread"] < 1e-6
        det = float(jacobian_indices(robot, points, redundant=redundant).determinant)
        assert abs(det) < 1e-6 * abs(float(regular.determinant))


def rpr_with_platform(base, pins):
    m = icrgraph.load("3rpr")
    points = m.points.copy()
    for name, point in zip(("B1", "B2", "B3"), pins, strict=True):
        points[m.joint_index(name)] = point
    return m.with_configuration(points)


def test_3rpr_concurrent_and_parallel_legs_are_singular():
    m = icrgraph.load("3rpr")
    base = [np.array(m.joint(n).at) for n in ("A1", "A2", "A3")]
    model = Robot.of(m)
    regular = model.measure(m.points)
    det = float(jacobian_indices(m).determinant)
    assert regular["distance"] > 0.5 and abs(det) > 1e-2
    meet = np.array([5.2, 3.1])
    concurrent = rpr_with_platform(base, [a + f * (meet - a) for a, f in
                                          zip(base, (0.55, 0.6, 0.7), strict=True)])
    parallel = rpr_with_platform(base, [a + np.array([0.3, 3.0]) * f for a, f in
                                        zip(base, (1.0, 1.2, -0.4), strict=True)])
    for singular in (concurrent, parallel):
        measures = model.measure(singular.points)
        assert measures["distance"] < 1e-9 * m.size
        assert measures["projective"] < 1e-9
        assert abs(float(jacobian_indices(singular).determinant)) < 1e-9 * abs(det)
    centres = model.measure(parallel.points).centres
    assert (centres[:, 2] == 0).all()     # all three at infinity, in one direction


def test_points_at_infinity_with_two_parallel_legs_are_not_singular():
    m = icrgraph.load("3rpr")
    base = [np.array(m.joint(n).at) for n in ("A1", "A2", "A3")]
    pins = [base[0] + [0.5, 3.0], base[1] + [-1.0, 6.0], base[2] + [0.0, -3.0]]
    pins[1] = base[1] + np.array([0.5, 3.0]) * 1.3       # legs 1 and 2 parallel, 3 not
    mech = rpr_with_platform(base, pins)
    measures = Robot.of(m).measure(mech.points)
    assert np.isfinite(measures["distance"]) and measures["distance"] > 0.1
    assert abs(float(jacobian_indices(mech).determinant)) > 1e-3


# -- another redundant robot --------------------------------------------------------------------

def test_lambda_on_the_3prrr_stays_on_its_side_of_the_singularities():
    m = icrgraph.load("3prrr")
    result = avoid(m, lam=1.5)
    np.testing.assert_allclose(result.after.d, 1.5 * result.before.d, atol=1e-7 * m.size)
    assert result.crossed == 0
    assert np.sign(float(result.after.jacobian.determinant)) == np.sign(
        float(result.before.jacobian.determinant))
    # Doubling d needs a configuration beyond a singularity: refused unless asked for, and
    # then det J has changed sign.
    with pytest.raises(UnreachableError, match="beyond a singularity"):
        avoid(m, lam=2)
    crossing = avoid(m, lam=2, cross_singularities=True)
    assert crossing.crossed >= 1
    assert np.sign(float(crossing.after.jacobian.determinant)) != np.sign(
        float(crossing.before.jacobian.determinant))


def test_lambda_on_the_3prrr_doubles_the_gap_and_keeps_the_pose():
    m = icrgraph.load("3prrr")
    result = avoid(m, lam=2, cross_singularities=True)
    np.testing.assert_allclose(result.after.d, 2 * result.before.d, atol=1e-7 * m.size)
    assert result.pose_change < 1e-9 * m.size
    assert not result.after.out_of_range
    for name in ("C1", "C2", "C3"):
        np.testing.assert_allclose(result.mechanism.joint(name).at, m.joint(name).at,
                                   atol=1e-9 * m.size)


def test_maximize_on_the_3prrr_improves_within_ranges():
    m = icrgraph.load("3prrr")
    result = avoid(m, maximize="projective")
    assert result.after.value("projective") > result.before.value("projective")
    assert result.pose_change < 1e-9 * m.size
    assert not result.after.out_of_range


def smallest_gap(robot, angle):
    q = {n: turned(robot, angle)[robot.joint_index(n)] for n in robot.joint_names}
    s = meet_of_lines(q["P1"], q["P6"], q["P2"], q["P7"])
    big_q = meet_of_lines(q["P4"], q["P6"], q["P5"], q["P7"])
    r = meet_of_lines(q["P3"], big_q, q["P1"], q["P6"])
    # without 3: legs 4, 5, 6: ICR(2,7) is Q again; ICR(1,7) on P3-Q and on link 4
    t = meet_of_lines(q["P3"], big_q, q["P2"], q["P7"])
    return min(np.linalg.norm(s - r), np.linalg.norm(s - t), np.linalg.norm(r - t))


def test_maximize_on_the_paper_robot_finds_the_global_best(robot):
    angles = np.radians(np.arange(-180, 180, 0.25))
    best = max(smallest_gap(robot, a) for a in angles)
    result = avoid(robot, maximize="distance")
    assert result.after.value("distance") >= best - 1e-6
    positions = result.before.robot.positions
    turn = (float(positions.values(result.after.state, result.after.redundant)[0])
            - float(positions.values(result.before.state, result.before.redundant)[0]))
    assert smallest_gap(robot, turn) == pytest.approx(result.after.value("distance"), rel=1e-9)


# -- bad requests ---------------------------------------------------------------------------------

RANGED = icrgraph.load("baron2018-rpr").to_yaml().replace(
    "5: {label: leg, actuated: length}", "5: {label: leg, actuated: length, range: [2.5, 3.5]}")


@pytest.mark.parametrize(("args", "message"), [
    (["--lambda", "1"], "greater than 1"),
    (["--lambda", "0.5"], "greater than 1"),
    (["3rpr", "--lambda", "2"], "no kinematic redundancy"),
    (["3prrr", "--lambda", "50"], "cannot be assembled"),
    (["RANGED", "--lambda", "3"], "outside the actuator ranges"),
])
def test_bad_requests_exit_2_and_write_nothing(tmp_path, capsys, args, message):
    ranged = tmp_path / "ranged.yaml"
    ranged.write_text(RANGED)
    args = [str(ranged) if a == "RANGED" else a for a in args]
    output = tmp_path / "out.yaml"
    assert main(["avoid", *args, "-o", str(output)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not output.exists()


def test_existing_output_is_not_overwritten(tmp_path, capsys):
    output = tmp_path / "out.yaml"
    output.write_text("keep me")
    assert main(["avoid", "--lambda", "3", "-o", str(output)]) == 2
    assert "exists" in capsys.readouterr().err
    assert output.read_text() == "keep me"
    assert main(["avoid", "--lambda", "3", "-o", str(output), "--overwrite"]) == 0
    assert icrgraph.Mechanism.from_yaml(output).joint("P6").at == (6.0, 6.0)


def test_analyze_command(capsys):
    assert main(["analyze"]) == 0
    out = capsys.readouterr().out
    s, _, r = paper_s_q_r()
    d = r - s
    assert "without 4 (moving)" in out and f"({six(r[0])}, {six(r[1])})" in out
    assert "without 5 = without 6 = without 2, 5, 6 (fixed)" in out
    assert f"({six(s[0])}, {six(s[1])})" in out
    assert f"({six(d[0])}, {six(d[1])})" in out


def test_analysis_relative_measures(robot):
    data = analyze(robot).to_dict()
    s, _, r = paper_s_q_r()
    assert data["relative"]["distance"] == pytest.approx(data["measures"]["distance"]
                                                         / robot.size)
    # content of three centres is an area: relative to the size squared
    assert data["relative"]["content"] == pytest.approx(data["measures"]["content"]
                                                        / robot.size ** 2)
    assert data["d"] == pytest.approx(list(r - s), rel=1e-12)


def test_redundant_parameter_named_in_the_file_gives_the_same_reconfiguration(robot):
    # Leg 6's length parametrises the same self-motion as the moving base's angle at P3.
    named = icrgraph.Mechanism.from_yaml(robot.to_yaml().replace(
        "platform: 7\n", "platform: 7\nredundant: [6]\n"))
    assert [p.name for p in PositionModel(named).redundant] == ["6"]
    by_angle, by_length = avoid(robot, lam=3), avoid(named, lam=3)
    for name in ("P4", "P5"):
        np.testing.assert_allclose(by_length.mechanism.joint(name).at,
                                   by_angle.mechanism.joint(name).at, atol=1e-8 * robot.size)


def test_a_redundant_parameter_that_does_not_move_is_refused(robot):
    # Leg 3's angle at P1 is fixed once the platform is: it cannot parametrise the self-motion.
    named = icrgraph.Mechanism.from_yaml(robot.to_yaml().replace(
        "platform: 7\n", "platform: 7\nredundant: [P1]\n"))
    with pytest.raises(icrgraph.IcrGraphError, match="do not span"):
        _ = PositionModel(named).redundant




@pytest.mark.parametrize("name", ["baron2018-rpr", "3prrr", "3rrr-redundant"])
def test_self_motion_is_the_branch_a_sweep_step_by_step_follows(name):
    # Independently of the secant prediction: each sample solved by solve() from the one
    # before it, in small steps; the links keep their lengths and the platform stays put.
    m = icrgraph.load(name)
    robot = Robot(m)
    sweep = robot.self_motion(step=np.radians(2.0))
    model = robot.positions
    pins = [m.joint_index(j.name) for j in m.pins_of(m.platform)]
    for side in (-1, 1):
        state = model.initial
        index = sweep.start
        while 0 <= index + side < len(sweep.values):
            index += side
            held = model.values(model.initial, model.redundant)   # the others stay put
            held[0] = sweep.values[index]
            state = model.solve(held, start=state, max_step=np.radians(0.5))
            mine = model.points(sweep.states[index])
            np.testing.assert_allclose(mine, model.points(state), atol=1e-8 * m.size)
            np.testing.assert_allclose(mine[pins], m.points[pins], atol=1e-9 * m.size)
            np.testing.assert_allclose(pin_distances(m, mine), pin_distances(m, m.points),
                                       atol=1e-9 * m.size)


def test_a_prediction_off_the_branch_is_solved_again_from_the_start():
    # previous on the far side (the prediction points away from the target) or jittered:
    # the result must still be the solution continuous with start.
    m = icrgraph.load("3rrr-redundant")
    model = PositionModel(m)
    here = model.values(model.initial, model.redundant)
    target = here + 0.3
    plain, ok = model.solve_batch(target[None], start=model.initial)
    assert ok.all()
    rng = np.random.default_rng(3)
    wrong = [plain] + [State(model.initial.z + rng.normal(scale=0.05, size=model.unknowns),
                             model.initial.platform) for _ in range(10)]
    for previous in wrong:
        predicted, good = model.solve_batch(target[None], start=model.initial,
                                            previous=previous)
        assert good.all()
        np.testing.assert_allclose(model.points(predicted), model.points(plain),
                                   atol=1e-8 * m.size)


def _with_platforms():
    import pathlib

    names = sorted(p.stem for p in (pathlib.Path(__file__).parents[1] / "mechanisms").glob(
        "*.yaml"))
    return [n for n in names if icrgraph.load(n).platform is not None]


@pytest.mark.parametrize("name", _with_platforms())
def test_the_direct_jacobian_equals_the_null_space_one(name):
    # Two independent factorisations: [A; X] solved by LU, against Q N (X N)^+ over the
    # SVD null space of A.
    from icrgraph.kinematics._jacobian import velocity_jacobian

    m = icrgraph.load(name)
    redundant = PositionModel(m).redundant
    rng = np.random.default_rng(5)
    points = m.points + rng.normal(scale=0.02 * m.size, size=(40, *m.points.shape))
    axes = np.broadcast_to(m.axes, points.shape)
    direct = velocity_jacobian(m, points, axes, redundant=redundant)
    reference = velocity_jacobian(m, points, axes, redundant=redundant, method="nullspace")
    assert np.array_equal(np.isnan(direct), np.isnan(reference))
    scale = np.nanmax(np.abs(reference)) if np.isfinite(reference).any() else 1.0
    np.testing.assert_allclose(direct, reference, rtol=0, atol=1e-10 * scale)


def test_the_jacobian_does_not_exist_at_a_leg_stretched_straight():
    # 3-RRR, elbow B1 on the segment A1-C1: with the platform held the elbow can still move,
    # so the outputs do not determine the motion (an inverse-kinematic singularity).
    from icrgraph.kinematics._jacobian import velocity_jacobian

    m = icrgraph.load("3rrr")
    points = m.points.copy()
    a, b, c = (m.joint_index(n) for n in ("A1", "B1", "C1"))
    for offset, exists in ((0.0, False), (1e-3, True)):
        points[b] = 0.5 * (points[a] + points[c]) + offset * m.size
        for method in ("direct", "nullspace"):
            jac = velocity_jacobian(m, points, method=method)
            assert np.isfinite(jac).all() == exists
    with pytest.raises(icrgraph.IcrGraphError, match="as many outputs as freedoms"):
        velocity_jacobian(icrgraph.load("fourbar"), method="direct")


@pytest.mark.parametrize("name", ["slider-crank", "offset-slider-crank"])
def test_a_slider_platform_s_jacobian_against_the_closed_form(name):
    # q' = J (vx, vy, w) of the slider: vy and w never move, so J is (1 / (dx/dθ), 0, 0),
    # with x = r cos θ + sqrt(l² - (r sin θ - e)²) for a crank r, rod l and offset e
    m = icrgraph.load(name)
    p = {j.name: np.array(j.at) for j in m.joints}
    o, a, b = p["O2"], p["A"], p["B"]
    r, rod = np.linalg.norm(a - o), np.linalg.norm(b - a)
    theta, e = math.atan2(*(a - o)[::-1]), b[1] - o[1]
    s = r * math.sin(theta) - e
    slope = -r * math.sin(theta) - s * r * math.cos(theta) / math.sqrt(rod * rod - s * s)
    jac = velocity_jacobian(m)
    np.testing.assert_allclose(jac, [[1 / slope, 0.0, 0.0]], atol=1e-12)
    assert float(jacobian_indices(m).volume) == pytest.approx(abs(1 / slope), rel=1e-12)
