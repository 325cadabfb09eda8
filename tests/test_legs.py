"""Inverse-kinematic (leg) singularities against closed forms and the Jacobian."""

from __future__ import annotations

import numpy as np

import icrgraph
from icrgraph.kinematics._jacobian import jacobian_indices, velocity_jacobian
from icrgraph.kinematics._legs import leg_distances, legs
from icrgraph.kinematics._positions import PositionModel
from icrgraph.robot._robot import Robot
from icrgraph.structure._chain import free_chain


def _line_distance(p, a, b):
    """Distance of point p from the line through a and b, written out."""
    d = b - a
    return abs(d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0])) / np.hypot(*d)


def _meet(p1, p2, q1, q2):
    h = np.cross(np.cross([*p1, 1.0], [*p2, 1.0]), np.cross([*q1, 1.0], [*q2, 1.0]))
    return h[:2] / h[2]


def test_rrr_and_rpr_legs_by_their_closed_forms():
    m = icrgraph.load("3rrr")
    p = {j.name: np.array(j.at) for j in m.joints}
    got = leg_distances(m, PositionModel(m).redundant)
    expected = [_line_distance(p[f"B{i}"], p[f"A{i}"], p[f"C{i}"]) for i in (1, 2, 3)]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    m = icrgraph.load("3rpr")   # an RPR leg reaches it only at zero length
    got = leg_distances(m, PositionModel(m).redundant)
    lengths = [np.linalg.norm(np.subtract(*(m.points[m.joint_index(j.name)]
                                            for j in m.pins_of(str(k))))) for k in (2, 3, 4)]
    np.testing.assert_allclose(got, lengths, rtol=1e-12)


def test_a_3rrr_leg_built_straight_is_inverse_singular_and_not_direct_singular():
    m = icrgraph.load("3rrr")
    points = m.points.copy()
    a, b, c = (m.joint_index(n) for n in ("A1", "B1", "C1"))
    points[b] = 0.5 * (points[a] + points[c])
    distance = leg_distances(m, PositionModel(m).redundant, points)
    assert distance[0] < 1e-12 * m.size and (distance[1:] > 0.05 * m.size).all()
    for method in ("direct", "nullspace"):   # the inverse Jacobian loses rank: J is undefined
        assert np.isnan(velocity_jacobian(m, points, method=method)).all()
    robot = Robot(m)
    evaluation = robot.measure(points)
    assert evaluation.values["projective"][0] > 1e-3   # the direct kind: far from it
    assert abs(float(robot.singularity_function(points[None], m.axes[None])[0])) > 1e-6


def test_a_3rrr_with_concurrent_distal_lines_reads_the_other_way():
    m = icrgraph.load("3rrr")
    points = m.points.copy()
    j = {n: m.joint_index(n) for n in ("B1", "C1", "B2", "C2", "B3", "C3")}
    meet = _meet(points[j["B1"]], points[j["C1"]], points[j["B2"]], points[j["C2"]])
    # C3 moved along its distal line direction so that B3-C3 passes through the meet
    b3 = points[j["B3"]]
    direction = (meet - b3) / np.linalg.norm(meet - b3)
    points[j["C3"]] = b3 + np.linalg.norm(points[j["C3"]] - b3) * direction
    distance = leg_distances(m, PositionModel(m).redundant, points)
    assert (distance > 0.05 * m.size).all()
    indices = jacobian_indices(m, points)
    regular = jacobian_indices(m)
    assert np.isfinite(indices.determinant)
    assert abs(float(indices.determinant)) < 1e-9 * abs(float(regular.determinant))
    robot = Robot(m)
    assert robot.measure(points).values["projective"][0] < 1e-9


def test_prr_legs_are_singular_with_the_distal_link_normal_to_the_slide():
    # 3-PRRR, its base slides held (the redundancy): each leg is an RR dyad from the slider's
    # pin to the platform; distance of the elbow from the line of its end pins
    m = icrgraph.load("3prrr")
    found = legs(m, PositionModel(m).redundant)
    assert all(leg.geometric for leg in found) and len(found) == 3
    got = leg_distances(m, PositionModel(m).redundant)
    p = m.points
    pairs = free_chain(m).pairs
    for k, leg in enumerate(found):
        first, middle, last = (pairs[c].point for c in leg.centres)
        assert np.isclose(got[k], _line_distance(p[middle], p[first], p[last]), rtol=1e-12)


def test_analyze_reports_both_kinds(capsys):
    from icrgraph.cli import main

    assert main(["analyze", "3rrr"]) == 0
    out = capsys.readouterr().out
    assert "leg 2, 5: to inverse singularity" in out
    assert main(["analyze", "3rrr", "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert len(data["inverse"]["legs"]) == 3 and data["inverse"]["nearest"] > 0


def test_maps_of_the_inverse_kind_and_of_both():
    from icrgraph.analysis._maps import singularity_map
    from icrgraph.errors import IcrGraphError

    robot = Robot(icrgraph.load("3rrr"))
    inverse = singularity_map(robot, grid=12, kind="inverse")
    direct = singularity_map(robot, grid=12, measure="distance")
    both = singularity_map(robot, grid=12, kind="both")   # (a length: distance, by default)
    reachable = np.isfinite(inverse.values)
    assert reachable.sum() > 5
    # each grid point placed again here, its legs measured from its joints
    gx, gy = np.meshgrid(inverse.xs, inverse.ys)
    pose = robot.positions.platform_pose(robot.initial)
    poses = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, pose[2])])
    placed = robot.evaluate(poses, measures=["distance"])
    expected = np.array([np.min(leg_distances(robot.mechanism, robot.redundant, p, a))
                         if ok else np.nan for p, a, ok in
                         zip(placed.points, placed.axes, placed.valid, strict=True)])
    np.testing.assert_allclose(inverse.values.ravel(), expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(both.values, np.fmin(direct.values, inverse.values),
                               rtol=1e-12)
    try:
        singularity_map(robot, grid=4, kind="both", measure="projective")
    except IcrGraphError as error:
        assert "not a length" in str(error)
    else:
        raise AssertionError("--type both with a measure that is not a length")
