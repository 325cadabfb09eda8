"""The paper's section 4 end to end: d, the λ = 3 reconfiguration, and the Jacobian, each
against a computation written here from the paper's geometry (not icrgraph's code)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import PAPER_JOINTS, meet_of_lines, paper_s_q_r
from scipy.optimize import brentq

import icrgraph
from icrgraph.analysis._analysis import analyze
from icrgraph.analysis._avoidance import avoid

P = {k: np.array(v, dtype=float) for k, v in PAPER_JOINTS.items()}


def turned(angle):
    """The paper's self-motion: the moving base (P4, P5) turned about P3."""
    c, s = math.cos(angle), math.sin(angle)
    rotation = np.array([[c, -s], [s, c]])
    out = dict(P)
    for name in ("P4", "P5"):
        out[name] = P["P3"] + rotation @ (P[name] - P["P3"])
    return out


@pytest.fixture(scope="module")
def paper_solution():
    """λ = 3 solved here: the turn of the moving base that puts R at S + 3 d (eq. 5-8)."""
    s, _, r = paper_s_q_r(P)
    d = r - s

    def f(angle):
        return (paper_s_q_r(turned(angle))[2] - s) @ d / (d @ d) - 3

    angle = brentq(f, math.radians(-12), 0.0, xtol=1e-15)   # a pole lies near -14.9 deg
    q = turned(angle)
    _, q_star, r_star = paper_s_q_r(q)
    return {"angle": angle, "joints": q, "Q": q_star, "R": r_star, "S": s, "d": d,
            "m46": (q["P6"][1] - q["P4"][1]) / (q["P6"][0] - q["P4"][0])}


@pytest.fixture(scope="module")
def reconfigured(robot):
    return avoid(robot, lam=3)


def test_d_matches_the_paper(robot):
    a = analyze(robot)
    np.testing.assert_allclose(a.d, [1.33, 0.89], atol=0.006)
    s, _, r = paper_s_q_r(P)
    np.testing.assert_allclose(a.d, r - s, rtol=1e-12)


def test_lambda_3_matches_the_papers_numbers(reconfigured):
    after = reconfigured.after
    joints = reconfigured.mechanism
    p4, p6 = np.array(joints.joint("P4").at), np.array(joints.joint("P6").at)
    m46 = (p6[1] - p4[1]) / (p6[0] - p4[0])
    assert m46 == pytest.approx(-0.124, abs=5e-4)                       # paper: -0.124
    q_star = icrgraph.instant_centres(joints, without=[4]).xy(2, 7)
    np.testing.assert_allclose(q_star, [10.48, 5.44], atol=0.005)       # paper: (10.48, 5.44)
    np.testing.assert_allclose(after.d, [4, 2.67], atol=0.005)          # paper: (4, 2.67)
    np.testing.assert_allclose(reconfigured.target, [12, 10], atol=0.005)  # paper: (12, 10)


def test_lambda_3_full_precision_against_an_independent_solution(reconfigured, paper_solution):
    new = reconfigured.mechanism
    for name in P:
        np.testing.assert_allclose(new.joint(name).at, paper_solution["joints"][name],
                                   atol=1e-9 * new.size)
    np.testing.assert_allclose(reconfigured.target, paper_solution["S"] + 3 * paper_solution["d"],
                               rtol=1e-12)
    np.testing.assert_allclose(reconfigured.after.d, 3 * paper_solution["d"], rtol=1e-9)


def test_platform_and_base_joints_are_unchanged(robot, reconfigured):
    for name in ("P1", "P2", "P3", "P6", "P7"):
        assert reconfigured.mechanism.joint(name).at == robot.joint(name).at
    assert reconfigured.pose_change < 1e-12 * robot.size


def test_spurious_roots_at_poles_are_rejected(reconfigured):
    # Between the samples of the self-motion, f = (R - S).d/|d|^2 - 3 changes sign where the
    # line P3-Q turns parallel to link 3 and R passes through infinity. Check each rejected
    # value is such a pole, with the paper's geometry: there the two lines are parallel.
    assert reconfigured.rejected
    for value in reconfigured.rejected:
        angle = value - math.atan2(*(P["P4"] - P["P3"])[::-1])
        q = turned(angle)
        qq = meet_of_lines(q["P4"], q["P6"], q["P5"], q["P7"])
        u, v = qq - q["P3"], q["P6"] - q["P1"]
        sine = (u[0] * v[1] - u[1] * v[0]) / (np.linalg.norm(u) * np.linalg.norm(v))
        assert abs(sine) < 1e-6


def hand_jacobian(q):
    """rho' = J [v_c, w, theta'] for the four RPR legs, written from the geometry."""
    centre = (q["P6"] + q["P7"]) / 2
    rows = []
    for base, tip, on_moving_base in (("P1", "P6", False), ("P2", "P7", False),
                                      ("P4", "P6", True), ("P5", "P7", True)):
        u = (q[tip] - q[base]) / np.linalg.norm(q[tip] - q[base])
        r = q[tip] - centre
        s = q[base] - q["P3"]
        rows.append([u[0], u[1], r[0] * u[1] - r[1] * u[0],
                     -(s[0] * u[1] - s[1] * u[0]) if on_moving_base else 0.0])
    return np.array(rows)


def test_jacobian_indices_against_the_hand_built_jacobian(reconfigured, paper_solution):
    for analysis, joints in ((reconfigured.before, P),
                             (reconfigured.after, paper_solution["joints"])):
        jac = hand_jacobian(joints)
        values = np.linalg.svd(jac, compute_uv=False)
        assert float(analysis.jacobian.determinant) == pytest.approx(np.linalg.det(jac),
                                                                     rel=1e-9)
        assert float(analysis.jacobian.reciprocal_condition) == pytest.approx(
            values[-1] / values[0], rel=1e-9)
    # As in the paper (1.094e-2 -> 2.118e-2), the reconfiguration raises 1/cond(J).
    before = float(reconfigured.before.jacobian.reciprocal_condition)
    after = float(reconfigured.after.jacobian.reciprocal_condition)
    assert after > 1.5 * before


def test_control_loop_lambda_step_from_a_nearby_configuration(robot, reconfigured):
    from icrgraph.analysis._avoidance import lambda_step

    positions = icrgraph.Robot.of(robot).positions
    solved = positions.values(reconfigured.after.state, reconfigured.after.redundant)
    near = positions.solve(solved + 0.03)
    # S (without 5) fixed, R (without 4) moving, named by their removed links.
    state = lambda_step(robot, 3.0, state=near, d=reconfigured.before.d, fixed=[5], move=[4])
    np.testing.assert_allclose(positions.values(state, positions.redundant), solved,
                               atol=1e-9)
