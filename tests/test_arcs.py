"""Singularity-safe reconfiguration: the singular configurations along the self-motion are
found as roots (not poles), the arc that holds the configuration is bounded by them, and
avoid stays inside it unless asked; the default measure sees singularities at infinity."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from conftest import meet_of_lines
from scipy.optimize import brentq

import icrgraph
from icrgraph.analysis._avoidance import avoid
from icrgraph.cli import main
from icrgraph.measures import DEFAULT_MEASURE, REGISTRY


def paper_points(robot, turn):
    """The paper's robot with its moving base turned by ``turn`` about P3 (written here)."""
    points = {j.name: np.array(j.at, dtype=float) for j in robot.joints}
    c, s = math.cos(turn), math.sin(turn)
    for name in ("P4", "P5"):
        points[name] = points["P3"] + np.array([[c, -s], [s, c]]) @ (points[name] - points["P3"])
    return points


def collinear(robot, turn):
    """The paper's singularity condition: S, Q and P3 on one line (R = S)."""
    p = paper_points(robot, turn)
    s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
    q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
    u, v = q - p["P3"], s - p["P3"]
    return (u[0] * v[1] - u[1] * v[0]) / (np.linalg.norm(u) * np.linalg.norm(v))


def independent_singularities(robot):
    """The turns of the moving base where the paper's robot is singular, from the paper's
    construction: sign changes of the collinearity that are true roots (not poles of Q)."""
    turns = np.radians(np.arange(-180, 180.01, 0.5))
    values = [collinear(robot, t) for t in turns]
    roots = []
    for a, b, fa, fb in zip(turns, turns[1:], values, values[1:], strict=False):
        if np.sign(fa) != np.sign(fb):
            root = brentq(lambda t: collinear(robot, t), a, b, xtol=1e-14)
            if abs(collinear(robot, root)) < 1e-9:
                roots.append(root)
    return roots


def test_the_arc_of_the_paper_robot_is_bounded_by_its_singularities(robot):
    arc = icrgraph.Robot.of(robot).arc()
    start = math.atan2(robot.joint("P4").at[1] - robot.joint("P3").at[1],
                       robot.joint("P4").at[0] - robot.joint("P3").at[0])
    roots = sorted(start + t for t in independent_singularities(robot))
    below = max(r for r in roots if r < start)
    above = min(r for r in roots if r > start)
    assert arc.low == pytest.approx(below, abs=1e-9) and arc.high == pytest.approx(above,
                                                                                   abs=1e-9)
    assert (arc.low_end, arc.high_end) == ("singularity", "singularity")
    assert math.degrees(arc.low) == pytest.approx(109.27, abs=0.01)    # the 109 deg
    assert math.degrees(arc.high) == pytest.approx(161.54, abs=0.01)   # and 160 deg
    for value in arc.singularities:                  # every one a singularity: det J = 0
        state = icrgraph.Robot.of(robot).positions.solve([value])
        assert abs(float(icrgraph.Robot.of(robot).jacobian(state).determinant)) < 1e-9


def test_poles_are_not_singularities(robot):
    # The λ residual changes sign at poles, where R passes through infinity: none of them is
    # in the arc's list of singularities.
    result = avoid(robot, lam=3)
    arc = result.arc
    assert result.rejected
    for pole in result.rejected:
        assert min(abs(pole - s) for s in arc.singularities) > math.radians(1)


@pytest.mark.parametrize(("name", "measure"), [("3prrr", "distance"),
                                              ("baron2018-rpr", "projective"),
                                              ("3rrr-redundant", "projective")])
def test_maximising_stays_in_its_arc(name, measure):
    m = icrgraph.load(name)
    result = avoid(m, maximize=measure)
    assert result.crossed == 0
    before, after = (float(a.jacobian.determinant) for a in (result.before, result.after))
    assert np.sign(before) == np.sign(after)        # the same side of every singularity
    if result.arc is not None:
        value = float(result.before.robot.positions.values(result.after.state,
                                                           result.after.redundant)[0])
        assert result.arc.contains(value)


def test_the_paper_robot_and_the_redundant_3rrr_would_cross_if_allowed():
    for name in ("baron2018-rpr", "3rrr-redundant"):
        crossing = avoid(icrgraph.load(name), maximize="projective", cross_singularities=True)
        assert crossing.crossed >= 1, name
        assert np.sign(float(crossing.before.jacobian.determinant)) != np.sign(
            float(crossing.after.jacobian.determinant)), name


def test_maximising_inside_the_arc_finds_the_best_there(robot):
    roots = independent_singularities(robot)
    below, above = max(r for r in roots if r < 0), min(r for r in roots if r > 0)
    turns = np.linspace(below, above, 2001)[1:-1]
    units = []
    for t in turns:
        p = paper_points(robot, t)
        s = meet_of_lines(p["P1"], p["P6"], p["P2"], p["P7"])
        q = meet_of_lines(p["P4"], p["P6"], p["P5"], p["P7"])
        r = meet_of_lines(p["P3"], q, p["P1"], p["P6"])
        t3 = meet_of_lines(p["P3"], q, p["P2"], p["P7"])
        units.append(min(np.linalg.norm(a - b) for a, b in ((s, r), (s, t3), (r, t3))))
    result = avoid(robot, maximize="distance")
    assert result.after.value("distance") >= max(units) - 1e-6


def test_only_measures_that_see_every_singularity_are_fit_for_maximizing(capsys):
    assert REGISTRY[DEFAULT_MEASURE].at_every_singularity
    assert main(["avoid", "--maximize", "distance", "--json"]) == 0
    captured = capsys.readouterr()
    assert "WARNING" in captured.err and "singularity at infinity" in captured.err
    assert main(["avoid", "--maximize"]) == 0
    assert "maximize=projective" in capsys.readouterr().out


def test_analyze_shows_the_arc(capsys):
    assert main(["analyze"]) == 0
    out = capsys.readouterr().out
    assert "singularity-free arc of P3" in out and "(ends: singularity, singularity)" in out


def test_the_default_measure_falls_to_zero_as_the_legs_turn_parallel():
    # 3-RPR configurations approaching all legs parallel (a singularity at infinity): the
    # default measure falls monotonically to 0 as det J does; the Euclidean distance grows.
    m = icrgraph.load("3rpr")
    robot = icrgraph.Robot.of(m)
    bases = [np.array(m.joint(n).at) for n in ("A1", "A2", "A3")]
    spreads = np.array([[0.0, 1.0], [1.0, -0.5], [-1.0, 0.7]])
    defaults, dets, distances = [], [], []
    for eps in (0.3, 0.1, 0.03, 0.01, 0.003, 0.001):
        points = m.points.copy()
        for k, (name, base) in enumerate(zip(("B1", "B2", "B3"), bases, strict=True)):
            direction = np.array([0.6, 0.8]) + eps * spreads[k]
            points[m.joint_index(name)] = base + 4.0 * direction / np.linalg.norm(direction)
        measured = robot.measure(points)
        defaults.append(measured[DEFAULT_MEASURE])
        distances.append(measured["distance"])
        dets.append(abs(float(icrgraph.jacobian_indices(m.with_configuration(points))
                              .determinant)))
    assert all(a > b for a, b in itertools.pairwise(defaults))
    assert all(a > b for a, b in itertools.pairwise(dets))
    assert defaults[-1] < 1e-2 and dets[-1] < 1e-2 * dets[0]
    assert distances[-1] > distances[0]           # the Euclidean measure is blind to it


RAIL = """name: rail-robot
ground: 1
platform: 6
links:
  1: {label: base}
  2: {label: carriage}
  3: {label: leg, actuated: length}
  4: {label: leg, actuated: length}
  5: {label: leg, actuated: length}
  6: {label: platform}
joints:
  S1: {type: P, links: [1, 2], at: [0, 0], axis: [1, 0], actuated: true, range: [-2, 5]}
  A1: {type: R, links: [2, 3], at: [0, 0]}
  A2: {type: R, links: [1, 4], at: [10, 0]}
  A3: {type: R, links: [1, 5], at: [5, 9]}
  B1: {type: R, links: [3, 6], at: [4, 4]}
  B2: {type: R, links: [4, 6], at: [6, 4]}
  B3: {type: R, links: [5, 6], at: [5.6, 5.5]}
"""


def _rail(tmp_path):
    path = tmp_path / "rail.yaml"
    path.write_text(RAIL)
    return icrgraph.Robot.of(icrgraph.load(str(path)))


def _scan(robot, low, high, count=701):
    """The clearance along the redundant slide, by continuation from the file's value (the
    same branch), written here from the position model's solve alone."""
    positions = robot.positions
    values = np.linspace(low, high, count)
    start = int(np.argmin(np.abs(values)))
    scores = np.full(count, np.nan)
    for order in (range(start, count), range(start, -1, -1)):
        state = robot.initial
        for k in order:
            state = positions.solve([values[k]], start=state)
            scores[k] = np.ravel(robot.evaluate_states(state, measures=[DEFAULT_MEASURE])
                                 .values[DEFAULT_MEASURE])[0]
    return values, scores


def test_a_declared_range_ends_the_arc_there_and_says_so(tmp_path):
    robot = _rail(tmp_path)
    arc = robot.arc()
    # the robot would slide on without a singularity: the range [-2, 5] ends it
    assert (arc.low_end, arc.high_end) == ("range", "range")
    assert arc.low == pytest.approx(-2, abs=1e-9) and arc.high == pytest.approx(5, abs=1e-9)


def test_maximizing_reaches_the_end_of_the_range_where_the_clearance_is_largest(tmp_path):
    robot = _rail(tmp_path)
    values, scores = _scan(robot, -2, 5)
    best = int(np.nanargmax(scores))
    assert values[best] == pytest.approx(5)   # the clearance grows to the end of the range
    result = avoid(robot, maximize=DEFAULT_MEASURE)
    reached = float(robot.positions.values(result.after.state, robot.redundant)[0])
    assert reached == pytest.approx(5, abs=1e-9)
    assert result.after.value(DEFAULT_MEASURE) >= np.nanmax(scores) - 1e-12


def test_the_planner_takes_the_range_end_as_a_node(tmp_path):
    from icrgraph.analysis import PlatformPath, plan_path

    robot = _rail(tmp_path)
    pose = robot.positions.platform_pose(robot.initial)
    path = PlatformPath(pose + np.zeros((4, 3)))   # the pose held: the redundancy is free
    plan = plan_path(robot, path, method="dp", grid=50)
    slides = robot.positions.values(plan.states, robot.redundant)[:, 0]
    assert np.all(slides >= -2 - 1e-9) and np.all(slides <= 5 + 1e-9)
    assert slides[-1] == pytest.approx(5, abs=1e-9)
