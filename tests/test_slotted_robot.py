"""A robot with pin-in-slot legs (the bundled slotted-3rpr) against computations written here.

With the levers and the carriage locked, pin i of the platform may only move along slot i:
the platform twist (ω, vx, vy) has n_i · v(p_i) = 0, n_i the slot's normal and
v(p) = (vx - ω p_y, vy + ω p_x). Two such rows (a sub-mechanism: one lever removed) leave one
twist, whose centre is ICR(base, platform); three are singular (the forward-kinematic
singularity) where their determinant vanishes, where the three normals through the pins
meet in one point.
"""

from __future__ import annotations

import numpy as np

import icrgraph
from icrgraph.analysis._analysis import analyze
from icrgraph.analysis._avoidance import avoid
from icrgraph.kinematics._jacobian import velocity_jacobian
from icrgraph.kinematics._legs import leg_distances
from icrgraph.model._mechanism import Mechanism
from icrgraph.robot._robot import Robot

NAME = "slotted-3rpr"
LEVERS = {"3": ("A1", "S1"), "4": ("A2", "S2"), "5": ("A3", "S3")}


def _rows(points, axes, m, slots):
    """The rows n_i · v(p_i) of the slots named, at one configuration."""
    rows = []
    for name in slots:
        j = m.joint_index(name)
        u = axes[j] / np.linalg.norm(axes[j])
        n, p = np.array([-u[1], u[0]]), points[j]
        rows.append([-n[0] * p[1] + n[1] * p[0], n[0], n[1]])
    return np.array(rows)


def _centre(points, axes, m, slots):
    """ICR(base, platform) with the platform held by two slots: the twist's centre."""
    twist = np.linalg.svd(_rows(points, axes, m, slots))[2][-1]
    w, vx, vy = twist
    return np.array([-vy, vx]) / w


def test_its_topology_by_hand():
    info = icrgraph.topology(icrgraph.load(NAME))
    # free: L = 6, J = 7, F = 4 (D, A1, A2, A3) + 3 x 2 (slots) = 10 -> 10 - 3 (7 - 6 + 1) = 4
    assert info.mobility_free == 10 - 3 * (7 - 6 + 1) == 4
    assert info.kinematic_redundancy == 1
    removed = sorted(s.removed for s in icrgraph.submechanisms(icrgraph.load(NAME)))
    assert removed == [("2", "3"), ("4",), ("5",)]


def test_the_platform_centres_along_the_self_motion_are_the_slot_normals_meets():
    robot = Robot.of(icrgraph.load(NAME))
    m = robot.mechanism
    rng = np.random.default_rng(3)
    pose = robot.positions.platform_pose(robot.initial)
    poses = pose + rng.uniform(-1, 1, (40, 3)) * np.array([0.6, 0.6, 0.15])
    redundant = rng.uniform(-2.5, 2.5, (40, 1))
    result = robot.evaluate(poses, redundant)
    assert result.valid.sum() > 30
    # the legs each sub-mechanism keeps, by the levers it removes
    kept = {("4",): ("S1", "S3"), ("5",): ("S1", "S2"), ("2", "3"): ("S2", "S3")}
    for removed, legs in kept.items():
        group = robot.singularity.group_of(removed)
        for k in np.flatnonzero(result.valid):
            expected = _centre(result.points[k], result.axes[k], m, legs)
            h = result.centres[k, group]
            np.testing.assert_allclose(h[:2] / h[2], expected, atol=1e-8 * m.size)
    # the pins are on their slots
    for k in np.flatnonzero(result.valid):
        for pivot, slot in LEVERS.values():
            a, p = result.points[k, m.joint_index(pivot)], result.points[k, m.joint_index(slot)]
            u = result.axes[k, m.joint_index(slot)]
            assert abs(u[0] * (p - a)[1] - u[1] * (p - a)[0]) < 1e-9 * m.size


def _singular_file(t):
    """The robot with its pins on the circles whose diameters join each pivot to
    Q = (5, 4): every slot normal through its pin passes through Q (Thales)."""
    m = icrgraph.load(NAME)
    q = np.array([5.0, 4.0])
    lines = m.to_yaml().splitlines()
    for (pivot, slot), angle in zip(LEVERS.values(), t, strict=True):
        a = np.array(m.joint(pivot).at)
        centre, radius = (a + q) / 2, np.linalg.norm(q - a) / 2
        p = centre + radius * np.array([np.cos(angle), np.sin(angle)])
        k = next(i for i, line in enumerate(lines) if line.startswith(f"  {slot}:"))
        lever = m.joint(slot).links[0]
        lines[k] = (f"  {slot}: {{type: slot, links: [{lever}, 6], "
                    f"at: [{float(p[0])!r}, {float(p[1])!r}], "
                    f"axis: [{float((p - a)[0])!r}, {float((p - a)[1])!r}]}}")
    text = "\n".join(lines) + "\n"
    return Mechanism.from_yaml(text)


def test_a_constructed_forward_singularity_reads_d_zero_and_det_zero():
    m = _singular_file([1.0, 2.2, -1.3])
    assert all(j.at != icrgraph.load(NAME).joint(j.name).at for j in m.joints if j.type == "slot")
    rows = _rows(m.points, m.axes, m, ["S1", "S2", "S3"])
    assert abs(np.linalg.det(rows)) < 1e-12   # singular, by the test's own rows
    found = analyze(m)
    centres = found.centres[:, :2] / found.centres[:, 2:]
    np.testing.assert_allclose(centres, [[5.0, 4.0]] * 3, atol=1e-9 * m.size)
    assert found.evaluation.values["projective"][0] < 1e-9
    assert abs(found.jacobian.determinant) < 1e-9
    # and away from it, both read as regular
    regular = analyze(icrgraph.load(NAME))
    assert regular.evaluation.values["projective"][0] > 0.1
    assert abs(np.linalg.det(_rows(regular.robot.mechanism.points, regular.robot.mechanism.axes,
                                   regular.robot.mechanism, ["S1", "S2", "S3"]))) > 0.1


def test_the_distance_and_the_determinant_vanish_together():
    # pin 3 moved off its Thales circle by a shift: near the singularity both the distance
    # and the determinant of the test's rows go to zero like the shift, in a fixed ratio
    near = _singular_file([1.0, 2.2, -1.3])
    robot = Robot(near)
    values, dets = [], []
    for shift in (1e-3, 1e-5, 1e-7):
        points = near.points.copy()
        points[near.joint_index("S3")] += shift * np.array([0.6, 0.8])
        values.append(robot.measure(points).values["distance"][0])
        dets.append(abs(np.linalg.det(_rows(points, near.axes, near, ["S1", "S2", "S3"]))))
    values, dets = np.array(values), np.array(dets)
    np.testing.assert_allclose(values[1:] / values[:-1], 1e-2, rtol=2e-2)
    np.testing.assert_allclose(values / dets, values[-1] / dets[-1], rtol=2e-2)


def test_its_legs_reach_the_inverse_singularity_with_the_pin_at_the_pivot():
    m = icrgraph.load(NAME)
    robot = Robot(m)
    got = leg_distances(m, robot.redundant)
    # a slot through its lever's pivot: the distance is the pin's from the pivot
    expected = [np.linalg.norm(np.subtract(m.joint(s).at, m.joint(a).at))
                for a, s in LEVERS.values()]
    np.testing.assert_allclose(got, expected, rtol=1e-12)
    points = m.points.copy()
    points[m.joint_index("S2")] = m.points[m.joint_index("A2")]
    distance = leg_distances(m, robot.redundant, points)
    assert distance[1] == 0 and (distance[[0, 2]] > 0.1 * m.size).all()
    assert np.isnan(velocity_jacobian(m, points)).all()   # the direct Jacobian: undefined


def test_the_redundancy_moves_the_centres_apart_with_the_platform_held():
    m = icrgraph.load(NAME)
    done = avoid(m, maximize="projective")
    before, after = done.before, done.after
    assert after.evaluation.values["projective"][0] > before.evaluation.values["projective"][0]
    assert done.pose_change < 1e-9 * m.size
    moved = done.mechanism
    for pivot, slot in LEVERS.values():   # each pin still on its lever's slot
        a, p, u = (np.array(moved.joint(pivot).at), np.array(moved.joint(slot).at),
                   np.array(moved.joint(slot).axis))
        assert abs(u[0] * (p - a)[1] - u[1] * (p - a)[0]) < 1e-9 * m.size
