"""A closed form from ``derive`` is the centre, or it is refused: never a wrong formula.

The oracle is velocity analysis (the null space of the constraint Jacobian, not Kennedy's
construction) at assembled configurations: the robots' placed by their position model at
random poses and redundancy, the linkages' driven through their input, and a Jansen leg written
for the test from its published lengths, whose ICR(1,8) every construction reaches only through
lines that are one line whatever the configuration, or through ICR(1,7), which closure does not
reach: a formula there was once printed as "x = 0, y = 0".
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from conftest import four_bar, four_bar_assembles, random_four_bars
from hypothesis import assume

import icrgraph
from icrgraph.errors import IcrGraphError, IndeterminateCentreError
from icrgraph.geometry import Frame
from icrgraph.icr._plan import icr_plan
from icrgraph.icr._solve import PointAtInfinity, closed_form, velocity_centres
from icrgraph.structure._topology import submechanisms


def _circles(p, r1, q, r2, pick):
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = math.dist(p, q)
    a = (r1 * r1 - r2 * r2 + d * d) / (2 * d)
    h = math.sqrt(r1 * r1 - a * a)
    m = p + a * (q - p) / d
    n = np.array([-(q - p)[1], (q - p)[0]]) / d
    return pick(m + h * n, m - h * n)


def jansen(crank: float = 0.7) -> str:
    """A Jansen leg at crank angle ``crank``, assembled from the holy numbers."""
    up = lambda a, b: a if a[1] > b[1] else b          # noqa: E731
    down = lambda a, b: a if a[1] < b[1] else b        # noqa: E731
    left = lambda a, b: a if a[0] < b[0] else b        # noqa: E731
    origin, B = np.zeros(2), np.array([-38.0, -7.8])
    A = 15 * np.array([math.cos(crank), math.sin(crank)])
    C = _circles(A, 50, B, 41.5, up)
    D = _circles(A, 61.9, B, 39.3, down)
    E = _circles(B, 40.1, C, 55.8, left)
    F = _circles(E, 39.4, D, 36.7, left)
    G = _circles(F, 65.7, D, 49.0, down)
    at = lambda p: f"[{float(p[0])!r}, {float(p[1])!r}]"   # noqa: E731
    return f"""name: jansen
ground: 1
platform: 8
links: {{1: {{}}, 2: {{}}, 3: {{}}, 4: {{}}, 5: {{}}, 6: {{}}, 7: {{}}, 8: {{}}}}
joints:
  O: {{type: R, links: [1, 2], at: {at(origin)}, actuated: true}}
  A: {{type: R, links: [2, 3, 4], at: {at(A)}}}
  B: {{type: R, links: [1, 5, 6], at: {at(B)}}}
  C: {{type: R, links: [3, 5], at: {at(C)}}}
  D: {{type: R, links: [4, 6, 8], at: {at(D)}}}
  E: {{type: R, links: [5, 7], at: {at(E)}}}
  F: {{type: R, links: [7, 8], at: {at(F)}}}
  G: {{type: point, links: [8], at: {at(G)}}}
"""


def _assembled(m, count=6):
    """Assembled configurations of ``m`` (points, axes) and whether it is a robot."""
    if m.platform is not None and icrgraph.topology(m).kinematic_redundancy:
        robot = icrgraph.Robot.of(m)
        rng = np.random.default_rng(3)
        pose = robot.positions.platform_pose(robot.initial)
        poses = pose + rng.uniform(-1, 1, (count, 3)) * [0.03 * m.size, 0.03 * m.size, 0.05]
        redundant = robot.positions.values(robot.initial, robot.redundant) + rng.uniform(
            -0.1, 0.1, (count, len(robot.redundant)))
        states, ok = robot.positions.solve_batch(redundant, poses=poses)
        states = states[np.flatnonzero(ok)]
        return robot.positions.points(states), robot.positions.axes(states)
    from icrgraph.analysis._centrodes import drive_linkage

    model, _, _, states = drive_linkage(m, count=count)
    return model.points(states), model.axes(states)


def _evaluate(plan, form, points, axes):
    """The closed form at each configuration, as unit homogeneous vectors in the frame."""
    m = plan.chain.mechanism
    frame = Frame.of(m.points)
    local = frame.to_local(points)
    values = {}
    for name, symbol in plan.symbols.items():
        joint = m.joint_index(name[2:])
        values[symbol] = (local[:, joint, "xy".index(name[0])] if name[0] in "xy"
                          else axes[:, joint, "uv".index(name[0])])
    exprs = ([form.x, form.y, 0] if isinstance(form, PointAtInfinity)
             else [form[0], form[1], 1])
    symbols = list(values)
    f = sympy.lambdify(symbols, exprs, modules="numpy")
    out = np.array([np.broadcast_to(np.asarray(c, float), len(points))
                    for c in f(*[values[s] for s in symbols])]).T
    return out / np.linalg.norm(out, axis=1, keepdims=True)


#: the cases of seconds each (their formulas are long): run with the slow checks
_LONG = {"stephenson-sixbar", "watt-sixbar", "baron2018-rpr"}


def _cases():
    out = []
    for name in ("fourbar", "slider-crank", "inverted-slider-crank", "offset-slider-crank",
                 "quick-return", "stephenson-sixbar", "watt-sixbar", "baron2018-rpr",
                 "3rrr-redundant", "slotted-3rpr"):
        m = icrgraph.load(name)
        marks = [pytest.mark.slow] if name in _LONG else []
        if m.platform is not None and icrgraph.topology(m).kinematic_redundancy:
            out += [pytest.param(name, s.removed, id=f"{name}-without-{'-'.join(s.removed)}",
                                 marks=marks) for s in submechanisms(m)]
        else:
            out.append(pytest.param(name, (), id=name, marks=marks))
    return out


def _check(m, without):
    plan = icr_plan(m, without=without)
    points, axes = _assembled(m)
    assert len(points) >= 2
    frame = Frame.of(m.points)
    exact = velocity_centres(m, points, axes, without=without)
    given = refused = 0
    for i, j in plan.chain.body_pairs:
        a, b = plan.chain.bodies[i], plan.chain.bodies[j]
        if (i, j) in plan.rest:
            continue
        try:
            form = closed_form(m, a.split("+")[0].split("@")[0], b.split("+")[0].split("@")[0],
                               without=without)
        except IndeterminateCentreError:
            refused += 1
            continue
        except IcrGraphError:
            continue   # bodies that are parts of one link
        given += 1
        found = _evaluate(plan, form, points, axes)
        truth = frame.to_local_homogeneous(exact.homogeneous[:, plan.chain.position(i, j)])
        truth = truth / np.linalg.norm(truth, axis=1, keepdims=True)
        ok = (exact.flags[:, plan.chain.position(i, j)] == 0) & np.isfinite(truth).all(axis=1)
        sine = np.linalg.norm(np.cross(found[ok], truth[ok]), axis=1)
        assert ok.any() and sine.max() < 1e-7, (m.name, without, a, b, sine.max())
    return given, refused


@pytest.mark.parametrize(("name", "without"), _cases())
def test_every_closed_form_is_the_centre_by_velocity_analysis(name, without):
    given, _ = _check(icrgraph.load(name), without)
    assert given > 0


def test_a_jansen_leg_refuses_the_closed_forms_closure_cannot_give(tmp_path, capsys):
    path = tmp_path / "jansen.yaml"
    path.write_text(jansen())
    m = icrgraph.load(str(path))
    for pair in ((1, 8), (1, 7)):   # the two that once printed "x = 0, y = 0"
        with pytest.raises(IndeterminateCentreError, match="no closed form by Kennedy"):
            closed_form(m, *pair)
    # derive refuses them, with --steps too (which printed its steps and exited 0)
    from icrgraph.cli import main

    for extra in ([], ["--steps"]):
        assert main(["derive", str(path), "1,8", *extra]) == 2
        out, err = capsys.readouterr()
        assert not out and "no closed form by Kennedy closure" in err
    # and one it gives is the centre: ICR(1,3), two Kennedy steps deep
    plan = icr_plan(m)
    points, axes = _assembled(m)
    exact = velocity_centres(m, points, axes)
    k = plan.chain.position(*plan.chain.pair_of(1, 3))
    truth = Frame.of(m.points).to_local_homogeneous(exact.homogeneous[:, k])
    found = _evaluate(plan, closed_form(m, 1, 3), points, axes)
    truth = truth / np.linalg.norm(truth, axis=1, keepdims=True)
    assert np.linalg.norm(np.cross(found, truth), axis=1).max() < 1e-7


@pytest.mark.slow
def test_a_jansen_leg_gets_closed_forms_that_hold_and_refusals_where_closure_cannot(tmp_path):
    path = tmp_path / "jansen.yaml"
    path.write_text(jansen())
    given, refused = _check(icrgraph.load(str(path)), ())
    assert given >= 15 and refused >= 2


@pytest.mark.slow
@random_four_bars
def test_on_random_four_bars_each_closed_form_is_the_unflagged_numeric_centre(dims, crank, up):
    """For a four-bar of random proportions assembled at a random crank angle (and at two angles
    beside it, each assembled by construction on the same branch), every closed form derive
    gives equals the centre by velocity analysis wherever that is unflagged (a four-bar's six
    centres all have one)."""
    a, b, c, d = dims
    angles = [crank, crank + 0.7, crank - 0.9]
    assume(all(four_bar_assembles(dims, angle) for angle in angles))
    mechanisms = [four_bar(a, b, c, d, angle, up) for angle in angles]
    m = mechanisms[0]
    plan = icr_plan(m)
    points = np.stack([x.points for x in mechanisms])
    axes = np.stack([x.axes for x in mechanisms])
    exact = velocity_centres(m, points, axes)
    frame = Frame.of(m.points)
    compared = 0
    for i, j in plan.chain.body_pairs:
        form = closed_form(m, plan.chain.bodies[i], plan.chain.bodies[j])
        found = _evaluate(plan, form, points, axes)
        truth = frame.to_local_homogeneous(exact.homogeneous[:, plan.chain.position(i, j)])
        truth = truth / np.linalg.norm(truth, axis=1, keepdims=True)
        ok = (exact.flags[:, plan.chain.position(i, j)] == 0) & np.isfinite(truth).all(axis=1)
        if ok.any():
            sine = np.linalg.norm(np.cross(found[ok], truth[ok]), axis=1)
            assert sine.max() < 1e-7, (dims, crank, up, i, j, sine.max())
            compared += 1
    assert compared == 6
